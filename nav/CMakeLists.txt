# auv-nav: a navigation source (VehicleState out). `replay` publishes a recorded track; a real
# DVL/INS source would be another process publishing the same topic (bridge/README.md).
add_library(auv_nav_replay STATIC replay_file.cpp)
target_include_directories(auv_nav_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auv_nav_replay PUBLIC auv_core PRIVATE auv_warnings)

add_executable(auv-nav main.cpp replay_node.cpp)
target_link_libraries(auv-nav PRIVATE auv_nav_replay auv_dds auv_io auv_node CLI11::CLI11 spdlog::spdlog auv_warnings)
set_target_properties(auv-nav PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS auv-nav RUNTIME DESTINATION bin)
