# The realtime stack on lossy links (issue 13, label `reliability`): three 60 s fault1 runs in a network
# namespace of the test's own with nftables dropping UDP (10 % twice, 30 %). Needs root (ip netns, nft);
# without them it is skipped (exit 77), never passed. DDS domains 202-204.
add_test(NAME reliability_lossy
         COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/lossy_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 202
                 ${CMAKE_CURRENT_BINARY_DIR}/work_lossy)
# A realtime run measures the loop against the wall clock: the machine to itself.
set_tests_properties(reliability_lossy PROPERTIES LABELS reliability TIMEOUT 360 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# Which QoS (stack.control_qos, mode) gives, and that the stack's readers match its writers. One process, domain 205.
add_executable(lossy_qos_tests ${CMAKE_CURRENT_LIST_DIR}/lossy_qos_test.cpp)
target_link_libraries(lossy_qos_tests PRIVATE auv_dds auv_tap auv_io Catch2::Catch2 auv_warnings)
add_test(NAME reliability_lossy_qos COMMAND lossy_qos_tests)
set_tests_properties(reliability_lossy_qos PROPERTIES LABELS reliability TIMEOUT 60)
