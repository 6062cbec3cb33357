# Tests of auv_bridge_core (label: bridge): the MAVLink 2 codec and the thruster calibration, and
# the codec against an independent implementation (node-mavlink, tests/bridge/peer/).
add_executable(bridge_tests test_main.cpp test_mavlink.cpp test_calibration.cpp)
target_link_libraries(bridge_tests PRIVATE auv_bridge_core auv_warnings Catch2::Catch2)
target_compile_definitions(bridge_tests PRIVATE AUV_TEST_BRIDGE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/bridge/config")
catch_discover_tests(bridge_tests PROPERTIES LABELS bridge)

add_executable(mavlink_vectors mavlink_vectors.cpp)
target_link_libraries(mavlink_vectors PRIVATE auv_bridge_core auv_warnings)
add_test(NAME bridge_mavlink_peer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/peer/run_peer.sh $<TARGET_FILE:mavlink_vectors>
                 ${PROJECT_SOURCE_DIR}/bridge/config/t200.yaml ${CMAKE_CURRENT_BINARY_DIR}/peer_work)
set_tests_properties(bridge_mavlink_peer PROPERTIES LABELS bridge TIMEOUT 400 SKIP_RETURN_CODE 77)

# The auv-bridge process's DDS-free parts: its lifecycle, its configuration and the mock device.
add_executable(bridge_node_tests test_main.cpp test_lifecycle.cpp test_bridge_config.cpp)
target_link_libraries(bridge_node_tests PRIVATE auv_bridge_config auv_warnings Catch2::Catch2)
target_compile_definitions(bridge_node_tests PRIVATE AUV_TEST_BRIDGE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/bridge/config")
catch_discover_tests(bridge_node_tests PROPERTIES LABELS bridge)
if(TARGET auv_nav_replay)
  add_executable(nav_track_tests test_main.cpp test_nav_track.cpp)
  target_link_libraries(nav_track_tests PRIVATE auv_nav_replay auv_warnings Catch2::Catch2)
  catch_discover_tests(nav_track_tests PROPERTIES LABELS bridge)
endif()

# The same controller binary in front of the bridge: an emulator stack run, then launch.sh --plant
# bridge with a mock device and that run's navigation replayed (its own DDS id, 233).
if(TARGET auv-bridge AND TARGET auv-nav)
  # Usage and input errors (exit 2, nothing started): no DDS traffic.
  add_test(NAME bridge_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bridge_cli.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work_cli)
  set_tests_properties(bridge_cli PROPERTIES LABELS bridge TIMEOUT 60)
  add_test(NAME bridge_same_controller
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bridge_same_controller.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                   233 ${CMAKE_CURRENT_BINARY_DIR}/work_same_controller)
  # Two realtime stacks measure against the wall clock: give them the machine.
  set_tests_properties(bridge_same_controller PROPERTIES LABELS "bridge;stack" TIMEOUT 300 RUN_SERIAL TRUE)
endif()
