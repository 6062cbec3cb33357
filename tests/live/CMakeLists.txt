# Tests of auv_live (label: live): the protocol pieces (SHA-1, base64, frames, JSON, HTTP paths), the
# server over raw sockets in-process, and the server against the reference Foxglove client
# (@foxglove/ws-protocol, tests/live/peer/).
add_executable(live_tests test_main.cpp test_protocol.cpp test_server.cpp)
target_include_directories(live_tests PRIVATE ${PROJECT_SOURCE_DIR}/live/src)
target_link_libraries(live_tests PRIVATE auv_live auv_warnings Catch2::Catch2)
target_compile_definitions(live_tests PRIVATE AUV_TEST_LIVE_WWW="${CMAKE_CURRENT_SOURCE_DIR}/www")
catch_discover_tests(live_tests PROPERTIES LABELS live)
