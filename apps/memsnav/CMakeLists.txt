# One executable with subcommands. Each cmd_*.cpp registers itself (see command.hpp), so adding a
# subcommand is adding a file.
file(GLOB MEMSNAV_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(memsnav_cli ${MEMSNAV_CLI_SOURCES})
set_target_properties(memsnav_cli PROPERTIES OUTPUT_NAME memsnav RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(memsnav_cli PRIVATE memsnav::app memsnav::io memsnav::sim memsnav::core CLI11::CLI11 fmt::fmt
  memsnav::warnings memsnav::sanitize)
target_compile_definitions(memsnav_cli PRIVATE MEMSNAV_VERSION="${PROJECT_VERSION}")
