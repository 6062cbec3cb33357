# Reliability tests (label `reliability`): process faults on a running realtime stack (kill -9,
# SIGSTOP, respawn) and lossy links. Each case has its own DDS domain id and measures wall time, so
# each runs alone (RUN_SERIAL).
set(_bin ${CMAKE_BINARY_DIR}/bin)
set(_process_cases
  "kill_controller 227 240"
  "stop_controller 228 240"
  "kill_plant 229 240"
  "kill_faults_monitor 230 240")
foreach(_case IN LISTS _process_cases)
  separate_arguments(_parts UNIX_COMMAND "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _domain)
  list(GET _parts 2 _timeout)
  add_test(NAME reliability_${_name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/process_faults.sh ${_name} ${_bin} ${PROJECT_SOURCE_DIR}
                   ${_domain} ${CMAKE_CURRENT_BINARY_DIR}/work_${_name})
  set_tests_properties(reliability_${_name} PROPERTIES LABELS reliability TIMEOUT ${_timeout} RUN_SERIAL TRUE)
endforeach()

include(${CMAKE_CURRENT_SOURCE_DIR}/lossy.cmake OPTIONAL)
