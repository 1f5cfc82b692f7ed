# libFuzzer targets, one per parser (docs/fuzzing.md, run by scripts/fuzz.sh). Configured only with
# -DMEMSNAV_FUZZ=ON and clang: the libraries get libFuzzer's coverage instrumentation through
# memsnav::sanitize (with MEMSNAV_SANITIZE=address;undefined for the sanitizers), each target links
# libFuzzer's main.
#
# The targets link one library of just the parsers and what they call (listed below), not the whole of
# memsnav::io/sim/core: it halves the instrumented compile, which is most of the fuzz pass's CI time. A
# parser that starts calling more shows up as an undefined symbol at link time: add its source here.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "MEMSNAV_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
target_compile_options(memsnav_sanitize INTERFACE -fsanitize=fuzzer-no-link
  -Wno-unknown-warning-option)  # the shared warning list names g++-only options

set(_core ${PROJECT_SOURCE_DIR}/src/core)
set(_io ${PROJECT_SOURCE_DIR}/src/io)
add_library(memsnav_fuzz_parsers STATIC
  ${_core}/legacy/params.cpp ${_core}/legacy/pipeline.cpp ${_core}/profile.cpp ${_core}/sample.cpp
  ${_core}/sensor/adc.cpp ${_core}/sensor/analog.cpp ${_core}/source.cpp ${_core}/speccheck/speccheck.cpp
  ${_core}/time_axis.cpp ${_core}/clipping.cpp ${_core}/nav/geodesy.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/error_model.cpp ${PROJECT_SOURCE_DIR}/src/sim/rng.cpp
  ${PROJECT_SOURCE_DIR}/src/sim/testbed_sim.cpp ${PROJECT_SOURCE_DIR}/src/sim/trajectory.cpp
  ${_io}/atomic_file.cpp ${_io}/calib_readers.cpp ${_io}/calibration_file.cpp ${_io}/channels.cpp
  ${_io}/data_dir.cpp ${_io}/legacy_folder.cpp ${_io}/line_reader.cpp ${_io}/parse.cpp
  ${_io}/profile_yaml.cpp ${_io}/scenario_yaml.cpp ${_io}/sink.cpp ${_io}/sources.cpp ${_io}/yaml_util.cpp
  ${_io}/speccheck_measurements.cpp ${_io}/table_reader.cpp ${_io}/channel_map.cpp ${_io}/reference.cpp
  ${_io}/rtklib_pos.cpp ${_io}/nav_config.cpp
  ${_io}/formats/csv.cpp ${_io}/formats/imu_tk.cpp ${_io}/formats/legacy.cpp ${_io}/formats/sim_source.cpp
  ${_io}/formats/pyshoe_mat.cpp ${_io}/formats/rtk.cpp ${_io}/formats/xio.cpp
  # the run store (rundb: and *.db in sources.cpp / sink.cpp), the device sources registered there, and the
  # telemetry decoder of the incident server
  ${_io}/run_store_read.cpp ${_io}/run_store_writer.cpp ${_io}/telemetry.cpp ${_io}/paced_source.cpp
  ${_io}/users.cpp ${_io}/source_spec.cpp ${_io}/retimed_source.cpp
  ${_core}/serial_protocol.cpp ${_io}/serial_port.cpp ${_io}/formats/serial_source.cpp
  ${_core}/devices/iio_scan.cpp ${_io}/devices/ads1x15.cpp ${_io}/devices/i2c_linux.cpp
  ${_io}/devices/iio_source.cpp ${_io}/devices/iio_libiio.cpp ${_io}/devices/iio_sysfs.cpp)
target_include_directories(memsnav_fuzz_parsers PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_features(memsnav_fuzz_parsers PUBLIC cxx_std_20)
target_compile_definitions(memsnav_fuzz_parsers PRIVATE MEMSNAV_VERSION="${PROJECT_VERSION}"
  MEMSNAV_DATA_RELDIR="${MEMSNAV_DATA_RELDIR}"
  # 512-byte read blocks instead of 256 KiB (src/io/line_reader.cpp): fuzz inputs of a few KiB then cross
  # block boundaries, and no input pays for zeroing the reader's buffer (with the 2 MiB buffer of 1 MiB
  # blocks, when this was measured: ~60 times faster executions).
  MEMSNAV_LINE_READER_CHUNK=512)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)  # PyShoe .mat (as in src/CMakeLists.txt)
pkg_check_modules(LIBIIO REQUIRED IMPORTED_TARGET libiio)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
target_link_libraries(memsnav_fuzz_parsers PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json memsnav::sanitize
  PRIVATE yaml-cpp fmt::fmt LibLZMA::LibLZMA FastFloat::fast_float PkgConfig::FFTW3 PkgConfig::MATIO Boost::headers
          PkgConfig::LIBIIO PkgConfig::SERIALPORT SQLite::SQLite3 ${CMAKE_DL_LIBS} Threads::Threads)
find_package(OpenSSL REQUIRED)  # PBKDF2 of the users file (as in src/CMakeLists.txt)
target_link_libraries(memsnav_fuzz_parsers PRIVATE OpenSSL::Crypto)

set(MEMSNAV_FUZZ_TARGETS csv_source table_reader legacy_folder imu_tk mpu6050 profile_yaml scenario_yaml
    spec_measurements calibration pyshoe_mat xio rtkimu rtklib_pos run_store serial_stream telemetry
    nav_config rtk_tag reference_csv users_file source_spec)
foreach(t ${MEMSNAV_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_main.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE MEMSNAV_FUZZ_TARGET=${t} MEMSNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(fuzz_${t} PRIVATE memsnav_fuzz_parsers)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  list(APPEND _fuzz_bins fuzz_${t})
endforeach()
add_custom_target(memsnav_fuzz DEPENDS ${_fuzz_bins})
