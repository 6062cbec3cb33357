# Tests of auv_live (label: live): the protocol pieces (SHA-1, base64, frames, JSON, HTTP paths), the
# server over raw sockets in-process, and the server against the reference Foxglove client
# (@foxglove/ws-protocol, tests/live/peer/).
add_executable(live_tests test_main.cpp test_protocol.cpp test_server.cpp)
target_include_directories(live_tests PRIVATE ${PROJECT_SOURCE_DIR}/live/src)
target_link_libraries(live_tests PRIVATE auv_live auv_warnings Catch2::Catch2)
target_compile_definitions(live_tests PRIVATE AUV_TEST_LIVE_WWW="${CMAKE_CURRENT_SOURCE_DIR}/www")
catch_discover_tests(live_tests PROPERTIES LABELS live)

# The reference client: live_test_server (three channels, a static folder) against
# @foxglove/ws-protocol 0.8.0 + ws 8.23.2 (tests/live/peer/). Skipped (77) without node/npm.
add_executable(live_test_server live_test_server.cpp)
target_link_libraries(live_test_server PRIVATE auv_live auv_io auv_warnings CLI11::CLI11 spdlog::spdlog)
add_test(NAME live_foxglove_peer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/peer/run_peer.sh $<TARGET_FILE:live_test_server>
                 ${CMAKE_CURRENT_SOURCE_DIR}/www ${CMAKE_CURRENT_BINARY_DIR}/peer_work)
set_tests_properties(live_foxglove_peer PROPERTIES LABELS live TIMEOUT 400 SKIP_RETURN_CODE 77)
