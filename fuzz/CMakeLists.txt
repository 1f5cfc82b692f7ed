# libFuzzer targets, one per parser (docs/fuzzing.md, run by scripts/fuzz.sh). Configured only with
# -DMEMSNAV_FUZZ=ON and clang: the libraries get libFuzzer's coverage instrumentation through
# memsnav::sanitize (with MEMSNAV_SANITIZE=address;undefined for the sanitizers), each target links
# libFuzzer's main. Only the io, sim and core libraries are needed.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "MEMSNAV_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
target_compile_options(memsnav_sanitize INTERFACE -fsanitize=fuzzer-no-link
  -Wno-unknown-warning-option)  # the shared warning list names g++-only options

set(MEMSNAV_FUZZ_TARGETS csv_source table_reader legacy_folder imu_tk mpu6050 profile_yaml scenario_yaml
    spec_measurements calibration)
foreach(t ${MEMSNAV_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_main.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE MEMSNAV_FUZZ_TARGET=${t} MEMSNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(fuzz_${t} PRIVATE memsnav::io memsnav::sim memsnav::core memsnav::warnings)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  list(APPEND _fuzz_bins fuzz_${t})
endforeach()
add_custom_target(memsnav_fuzz DEPENDS ${_fuzz_bins})
