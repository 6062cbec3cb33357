# The stack on two hosts (label `multihost`): two network namespaces joined by a veth pair, unicast
# discovery (deploy/make-dds-config.sh). Each case measures wall time on a realtime stack, so each
# runs alone (RUN_SERIAL); the domain ids (198-200) are this suite's, and the namespaces keep the
# cases from every other test anyway. Exit 77 (no namespaces allowed, or no DDS Security
# credentials script yet for the secured case) is a skip, never a pass.
set(_bin ${CMAKE_BINARY_DIR}/bin)
# ThrusterStatus as the plant's own host sees it (link_pull: while host A cannot).
add_executable(status_probe status_probe.cpp)
target_link_libraries(status_probe PRIVATE auv_dds auv_node auv_warnings)
set_target_properties(status_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(_multihost_cases
  "fault1 198 200"
  "roundtrip 199 90"
  "link_pull 200 200"
  "secure_fault1 198 240"
  "clock_skew_ahead 199 150"
  "clock_skew_behind 200 150")
foreach(_case IN LISTS _multihost_cases)
  separate_arguments(_parts UNIX_COMMAND "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _domain)
  list(GET _parts 2 _timeout)
  add_test(NAME multihost_${_name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.sh ${_name} ${_bin} ${PROJECT_SOURCE_DIR}
                   ${_domain} ${CMAKE_CURRENT_BINARY_DIR}/work_${_name})
  set_tests_properties(multihost_${_name} PROPERTIES LABELS multihost TIMEOUT ${_timeout} RUN_SERIAL TRUE
                       SKIP_RETURN_CODE 77)
endforeach()
# deploy/make-dds-config.sh itself: its XML parsed back, its usage errors (no DDS, no namespace).
add_test(NAME multihost_dds_config
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dds_config_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work_dds_config)
set_tests_properties(multihost_dds_config PROPERTIES LABELS multihost TIMEOUT 60)
