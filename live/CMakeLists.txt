# auv_live: the Foxglove WebSocket server (foxglove.websocket.v1) and the static-file HTTP server on
# the same port, over plain POSIX sockets with one I/O thread. No DDS: auv-live feeds it.
# sha1/websocket/http (and io/json) are the protocol pieces without I/O (unit-tested alone, tests/live).
find_package(Threads REQUIRED)
add_library(auv_live STATIC src/sha1.cpp src/websocket.cpp src/http.cpp src/foxglove_server.cpp)
add_library(auv::live ALIAS auv_live)
target_include_directories(auv_live PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_live PUBLIC Threads::Threads PRIVATE auv_io spdlog::spdlog auv_warnings)

# auv-live: the stack's topics over that server, read as an observer (DDS), with the dashboard
# (live/dashboard) and the shipped faults (deploy/scenarios) a viewer may inject.
if(AUV_BUILD_DDS)
  add_library(auv_live_node STATIC live_node.cpp)
  target_include_directories(auv_live_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(auv_live_node PUBLIC auv_live auv_dds auv_faults auv_run_recording auv_node auv_io
                        PRIVATE auv_warnings)
  add_executable(auv-live main.cpp)
  target_link_libraries(auv-live PRIVATE auv_live_node CLI11::CLI11 spdlog::spdlog auv_warnings)
  target_compile_definitions(auv-live PRIVATE AUV_DASHBOARD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/dashboard"
                             AUV_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios")
  set_target_properties(auv-live PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  install(TARGETS auv-live RUNTIME DESTINATION bin)
endif()
