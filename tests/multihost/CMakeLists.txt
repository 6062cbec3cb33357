# The stack on two hosts (label `multihost`): two network namespaces joined by a veth pair, unicast
# discovery (deploy/make-dds-config.sh). Each case measures wall time on a realtime stack, so each
# runs alone (RUN_SERIAL); the domain ids (198-200) are this suite's, and the namespaces keep the
# cases from every other test anyway. Exit 77 (no namespaces allowed, or no DDS Security
# credentials script yet for the secured case) is a skip, never a pass.
# ThrusterStatus as the plant's own host sees it (link_pull: while host A cannot).
add_executable(status_probe status_probe.cpp)
target_link_libraries(status_probe PRIVATE auv_dds auv_node auv_warnings)
set_target_properties(status_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
auv_add_script_cases(multihost ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.sh multihost SERIAL SKIP77 CASES
  "fault1 198 200"
  "roundtrip 199 90"
  "link_pull 200 200"
  "secure_fault1 198 240"
  "clock_skew_ahead 199 150"
  "clock_skew_behind 200 150")
# deploy/make-dds-config.sh itself: its XML parsed back, its usage errors (no DDS, no namespace); and
# a machine that refuses namespaces (a stand-in `ip`): a case skips (77), never passes.
add_test(NAME multihost_dds_config
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dds_config_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work_dds_config)
set_tests_properties(multihost_dds_config PROPERTIES LABELS multihost TIMEOUT 60)
