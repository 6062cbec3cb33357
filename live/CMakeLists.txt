# auv_live: the Foxglove WebSocket server (foxglove.websocket.v1) and the static-file HTTP server on
# the same port, over plain POSIX sockets with one I/O thread. No DDS: auv-live feeds it.
# sha1/websocket/http/json are the protocol pieces without I/O (unit-tested alone, tests/live).
find_package(Threads REQUIRED)
add_library(auv_live STATIC src/sha1.cpp src/websocket.cpp src/http.cpp src/json.cpp src/foxglove_server.cpp)
add_library(auv::live ALIAS auv_live)
target_include_directories(auv_live PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(auv_live PUBLIC Threads::Threads PRIVATE spdlog::spdlog auv_warnings)
