# auv-nav: a navigation source (VehicleState out). `replay` publishes a recorded track; a real
# DVL/INS source would be another process publishing the same topic (bridge/README.md).
add_library(auv_nav_replay STATIC replay_file.cpp)
target_include_directories(auv_nav_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auv_nav_replay PUBLIC auv_core PRIVATE auv_warnings)
