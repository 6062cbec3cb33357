# DDS tests (label dds): conversion unit tests, in-process tests of auv::dds, and cross-process tests
# against dds_test_peer. Each test uses its own domain id, so they may run in parallel.

add_executable(dds_test_peer dds_test_peer.cpp)
target_link_libraries(dds_test_peer PRIVATE auv_dds auv_warnings)

add_executable(dds_tests
  test_main.cpp
  test_conversion.cpp
  test_msg_json.cpp
  test_local.cpp
  test_cross_process.cpp
)
target_link_libraries(dds_tests PRIVATE auv_dds auv_io Catch2::Catch2 auv_warnings)
target_compile_definitions(dds_tests PRIVATE
  AUV_DDS_TEST_PEER="$<TARGET_FILE:dds_test_peer>"
  AUV_DDS_TEST_CONFIG="${PROJECT_SOURCE_DIR}/deploy/cyclonedds-loopback.xml"
)
add_dependencies(dds_tests dds_test_peer)
auv_catch_discover_tests(dds_tests PROPERTIES LABELS dds TIMEOUT 60)
