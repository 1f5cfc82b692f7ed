# Google Benchmark target. Run: build/release/bin/memsnav_bench (prints throughput and ratios against
# baselines measured in the same run).
file(GLOB MEMSNAV_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(MEMSNAV_BENCH_SOURCES)
  add_executable(memsnav_bench ${MEMSNAV_BENCH_SOURCES})
  set_target_properties(memsnav_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  target_link_libraries(memsnav_bench PRIVATE memsnav::app memsnav::io memsnav::sim memsnav::core benchmark::benchmark benchmark::benchmark_main
    memsnav::warnings)
  target_compile_definitions(memsnav_bench PRIVATE MEMSNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MEMSNAV_SHARED_DATA_DIR="${MEMSNAV_SHARED_DATA_DIR}")
endif()
