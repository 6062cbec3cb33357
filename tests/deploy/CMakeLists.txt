# deploy/launch.sh and the README's commands as a new user meets them (label `stack`). Each DDS case
# has its own domain id (219-221); the README case runs the README's own commands and so its realtime
# stack: give it the machine to itself.
set(_deploy_cases
  "usage 0 60"
  "pid_reuse 0 60"
  "tools_find_stack 219 180"
  "lockstep_progress 220 300"
  "readme 221 600")
foreach(_case IN LISTS _deploy_cases)
  separate_arguments(_parts UNIX_COMMAND "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _domain)
  list(GET _parts 2 _timeout)
  add_test(NAME deploy_${_name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deploy_test.sh ${_name} ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                   ${_domain} ${CMAKE_CURRENT_BINARY_DIR}/work_${_name})
  set_tests_properties(deploy_${_name} PROPERTIES LABELS stack TIMEOUT ${_timeout})
endforeach()
set_tests_properties(deploy_tools_find_stack deploy_readme PROPERTIES RUN_SERIAL TRUE)
include(${CMAKE_CURRENT_SOURCE_DIR}/systemd.cmake)
