# auv-monitor (health monitor + recorder) and auv-tap (topic tool).
add_library(auv_monitor_lib STATIC recorder.cpp run_results.cpp segment.cpp health_evaluator.cpp fdi_tracker.cpp
            monitor_node.cpp)
target_include_directories(auv_monitor_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(auv_monitor_lib PUBLIC auv_dds auv_io auv_node auv_run_recording PRIVATE auv_warnings)

add_executable(auv-monitor main.cpp)
target_link_libraries(auv-monitor PRIVATE auv_monitor_lib CLI11::CLI11 spdlog::spdlog auv_warnings)
set_target_properties(auv-monitor PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
install(TARGETS auv-monitor RUNTIME DESTINATION bin)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tap/CMakeLists.txt)
  add_subdirectory(tap)
endif()
