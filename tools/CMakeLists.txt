# memsnav-mcu-sim: a simulated microcontroller streaming the serial line protocol (tools/mcu_sim.cpp).
# Built into bin/ next to memsnav for the serial source's end-to-end tests and for demos; not installed.
add_executable(memsnav_mcu_sim mcu_sim.cpp)
set_target_properties(memsnav_mcu_sim PROPERTIES OUTPUT_NAME memsnav-mcu-sim RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(memsnav_mcu_sim PRIVATE memsnav::io memsnav::sim memsnav::core CLI11::CLI11
  memsnav::warnings memsnav::sanitize)
# The tests depend on memsnav_cli and find the simulator next to it.
add_dependencies(memsnav_cli memsnav_mcu_sim)
