# Monitor tests: the health evaluator's thresholds, the recorder and its segments (pure logic, no DDS),
# auv-tap's formatting, `list` QoS from discovery and `echo` timeout (in-process DDS on domains 223-225),
# the node's prompt health (in-process DDS, domain 206) and a monitor killed and restarted (processes,
# domain 207): run them in a netns.
add_executable(monitor_tests
  ${CMAKE_CURRENT_SOURCE_DIR}/../dds/test_main.cpp  # the DDS tests' main: loopback configuration
  test_health_evaluator.cpp
  test_fdi_tracker.cpp
  test_recorder.cpp
  test_monitor_node.cpp
  test_tap.cpp
)
target_link_libraries(monitor_tests PRIVATE auv_monitor_lib auv_tap Catch2::Catch2 auv_warnings)
target_compile_definitions(monitor_tests PRIVATE AUV_DDS_TEST_CONFIG="${PROJECT_SOURCE_DIR}/deploy/cyclonedds-loopback.xml")
auv_catch_discover_tests(monitor_tests PROPERTIES LABELS monitor TIMEOUT 60)

add_test(NAME tap_echo_timeout
         COMMAND ${CMAKE_COMMAND} -DTAP=$<TARGET_FILE:auv-tap>
                 -DCONFIG=${PROJECT_SOURCE_DIR}/deploy/cyclonedds-loopback.xml -P ${CMAKE_CURRENT_SOURCE_DIR}/tap_echo_timeout.cmake)
set_tests_properties(tap_echo_timeout PROPERTIES LABELS monitor TIMEOUT 60)

add_test(NAME monitor_restart
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/monitor_restart.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 207
                 ${CMAKE_CURRENT_BINARY_DIR}/work_monitor_restart)
set_tests_properties(monitor_restart PROPERTIES LABELS monitor TIMEOUT 120)
