# Tests of auv_bridge_core (label: bridge): the MAVLink 2 codec and the thruster calibration, and
# the codec against an independent implementation (node-mavlink, tests/bridge/peer/).
add_executable(bridge_tests test_main.cpp test_mavlink.cpp test_calibration.cpp test_rpm.cpp test_board_protocol.cpp
                            test_board_serial.cpp)
target_link_libraries(bridge_tests PRIVATE auv_bridge_core auv_warnings Catch2::Catch2)
target_compile_definitions(bridge_tests PRIVATE AUV_TEST_BRIDGE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/bridge/config"
                                               AUV_TEST_FAKE_BOARD="$<TARGET_FILE:fake_thruster_board>")
auv_catch_discover_tests(bridge_tests PROPERTIES LABELS bridge)

add_executable(mavlink_vectors mavlink_vectors.cpp)
target_link_libraries(mavlink_vectors PRIVATE auv_bridge_core auv_warnings)
add_test(NAME bridge_mavlink_peer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/peer/run_peer.sh $<TARGET_FILE:mavlink_vectors>
                 ${PROJECT_SOURCE_DIR}/bridge/config/t200.yaml ${CMAKE_CURRENT_BINARY_DIR}/peer_work)
set_tests_properties(bridge_mavlink_peer PROPERTIES LABELS bridge TIMEOUT 400 SKIP_RETURN_CODE 77)

# The UDP link and the MAVLink device (label bridge): their own binary, because it replaces
# operator new to count allocations (tests/support/allocation_counter.hpp, one file per binary).
add_executable(bridge_device_tests test_main.cpp test_udp_link.cpp test_mavlink_device.cpp)
target_link_libraries(bridge_device_tests PRIVATE auv_bridge_core auv_warnings Catch2::Catch2)
target_compile_definitions(bridge_device_tests PRIVATE AUV_TEST_BRIDGE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/bridge/config")
auv_catch_discover_tests(bridge_device_tests PROPERTIES LABELS bridge)

# The MAVLink device against node-mavlink playing the autopilot over UDP (tests/bridge/peer/).
add_executable(mavlink_autopilot_driver mavlink_autopilot_driver.cpp)
target_link_libraries(mavlink_autopilot_driver PRIVATE auv_bridge_core auv_warnings CLI11::CLI11)
# GCC 12 takes the counting operator new (malloc) for the builtin one once CLI11 is inlined: a false alarm.
target_compile_options(mavlink_autopilot_driver PRIVATE -Wno-mismatched-new-delete)
add_test(NAME bridge_mavlink_autopilot
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/peer/run_autopilot.sh $<TARGET_FILE:mavlink_autopilot_driver>
                 ${PROJECT_SOURCE_DIR}/bridge/config/t200.yaml ${CMAKE_CURRENT_BINARY_DIR}/autopilot_work)
set_tests_properties(bridge_mavlink_autopilot PROPERTIES LABELS bridge TIMEOUT 400 SKIP_RETURN_CODE 77)

# The thruster board (label bridge): a fake board on a pseudo-terminal (fake_thruster_board, also for
# the stack test) and the board's codec, serial link and device against it.
add_executable(fake_thruster_board fake_board.cpp)
target_link_libraries(fake_thruster_board PRIVATE auv_bridge_core auv_io util auv_warnings)
add_dependencies(bridge_tests fake_thruster_board)
add_executable(bridge_board_alloc_tests test_main.cpp test_board_alloc.cpp)
target_link_libraries(bridge_board_alloc_tests PRIVATE auv_bridge_core auv_warnings Catch2::Catch2)
auv_catch_discover_tests(bridge_board_alloc_tests PROPERTIES LABELS bridge)

# The auv-bridge process's DDS-free parts: its lifecycle, its configuration and the mock device.
add_executable(bridge_node_tests test_main.cpp test_lifecycle.cpp test_bridge_config.cpp)
target_link_libraries(bridge_node_tests PRIVATE auv_bridge_config auv_warnings Catch2::Catch2)
target_compile_definitions(bridge_node_tests PRIVATE AUV_TEST_BRIDGE_CONFIG_DIR="${PROJECT_SOURCE_DIR}/bridge/config")
auv_catch_discover_tests(bridge_node_tests PROPERTIES LABELS bridge)
if(TARGET auv_nav_replay)
  add_executable(nav_track_tests test_main.cpp test_nav_track.cpp)
  target_link_libraries(nav_track_tests PRIVATE auv_nav_replay auv_warnings Catch2::Catch2)
  auv_catch_discover_tests(nav_track_tests PROPERTIES LABELS bridge)
endif()

# The same controller binary in front of the bridge: an emulator stack run, then launch.sh --plant
# bridge with a mock device and that run's navigation replayed (its own DDS domain, 191: ids above
# 232 do not exist, 7400 + 250·d must fit in a port; 191-200 are below the dds tests' pid-derived 1-190).
if(TARGET auv-bridge AND TARGET auv-nav)
  # Usage and input errors (exit 2, nothing started): no DDS traffic.
  add_test(NAME bridge_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bridge_cli.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work_cli)
  set_tests_properties(bridge_cli PROPERTIES LABELS bridge TIMEOUT 60)
  # Every bridge configuration shipped in bridge/config validates (a calibration file is not one).
  add_test(NAME bridge_shipped_configs
           COMMAND bash -c "for f in mock board ardusub-udp; do \"$1\" check --bridge-config \"$2/$f.yaml\" || exit 1; done"
                   _ $<TARGET_FILE:auv-bridge> ${PROJECT_SOURCE_DIR}/bridge/config)
  set_tests_properties(bridge_shipped_configs PROPERTIES LABELS bridge TIMEOUT 60)
  add_test(NAME bridge_same_controller
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bridge_same_controller.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                   191 ${CMAKE_CURRENT_BINARY_DIR}/work_same_controller $<TARGET_FILE:fake_thruster_board>)
  # Two realtime stacks measure against the wall clock: give them the machine.
  set_tests_properties(bridge_same_controller PROPERTIES LABELS "bridge;stack" TIMEOUT 300 RUN_SERIAL TRUE)
endif()
