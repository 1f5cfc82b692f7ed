# Google Benchmark target. Run: build/release/bin/memsnav_bench (prints throughput and ratios against
# baselines measured in the same run).
file(GLOB MEMSNAV_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The incident load run is one long end-to-end measurement with its own main (below).
list(REMOVE_ITEM MEMSNAV_BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bench_incident.cpp)
if(MEMSNAV_BENCH_SOURCES)
  add_executable(memsnav_bench ${MEMSNAV_BENCH_SOURCES})
  set_target_properties(memsnav_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  target_link_libraries(memsnav_bench PRIVATE memsnav::app memsnav::io memsnav::sim memsnav::core benchmark::benchmark benchmark::benchmark_main
    memsnav::warnings)
  target_compile_definitions(memsnav_bench PRIVATE MEMSNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MEMSNAV_SHARED_DATA_DIR="${MEMSNAV_SHARED_DATA_DIR}")
endif()

# Incident command under load (docs/telemetry.md "Load"): a real mosquitto, app::serve in-process, N
# units at R Hz, the page's event stream. Run: build/release/bin/memsnav_bench_incident --units 100
# --rate 10 --duration 60. Reuses the test support's broker, scratch directory and HTTP client.
add_executable(memsnav_bench_incident ${CMAKE_CURRENT_SOURCE_DIR}/bench_incident.cpp)
set_target_properties(memsnav_bench_incident PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_include_directories(memsnav_bench_incident PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(memsnav_bench_incident PRIVATE memsnav::app memsnav::io memsnav::core benchmark::benchmark
  memsnav::warnings)
