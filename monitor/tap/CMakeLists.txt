# auv-tap: `ros2 topic`-style inspection of the stack's topics (list, echo, hz). Read-only: it never writes.
add_library(auv_tap STATIC topics.cpp sample_format.cpp rate_meter.cpp tap.cpp export.cpp)
target_include_directories(auv_tap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auv_tap PUBLIC auv_dds auv_node auv_monitor_lib spdlog::spdlog PRIVATE auv_warnings)

add_executable(auv-tap main.cpp)
target_link_libraries(auv-tap PRIVATE auv_tap auv_dds auv_node CLI11::CLI11 spdlog::spdlog auv_warnings)
set_target_properties(auv-tap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS auv-tap RUNTIME DESTINATION bin)
