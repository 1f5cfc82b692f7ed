# One executable with subcommands. Each cmd_*.cpp registers itself (see command.hpp), so adding a
# subcommand is adding a file.
file(GLOB MEMSNAV_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(memsnav_cli ${MEMSNAV_CLI_SOURCES})
set_target_properties(memsnav_cli PROPERTIES OUTPUT_NAME memsnav RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(memsnav_cli PRIVATE memsnav::app memsnav::io memsnav::sim memsnav::core CLI11::CLI11 fmt::fmt
  memsnav::warnings memsnav::sanitize)
target_compile_definitions(memsnav_cli PRIVATE MEMSNAV_VERSION="${PROJECT_VERSION}")
# Batched build (memsnav_unity): each cmd_*.cpp keeps its helpers in its own `<name>_command` namespace,
# so that files compiled together never see each other's Opts, run() or registrar.
memsnav_unity(memsnav_cli BATCH 16)
