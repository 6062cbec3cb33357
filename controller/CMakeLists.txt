# auv_control_loop: the controller's loop without I/O (law, pacing, watchdog, failsafe, period
# statistics); no DDS, unit-tested with a fake clock in tests/controller.
add_library(auv_control_loop STATIC control_loop.cpp timing_figures.cpp)
target_include_directories(auv_control_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auv_control_loop PUBLIC auv_core auv_io auv_node PRIVATE auv_warnings)

# auv-controller: APISM-FTC behind the DDS topics.
add_executable(auv-controller main.cpp controller_node.cpp)
target_link_libraries(auv-controller PRIVATE auv_control_loop auv_dds auv_io auv_node CLI11::CLI11 spdlog::spdlog auv_warnings)
set_target_properties(auv-controller PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS auv-controller RUNTIME DESTINATION bin)
