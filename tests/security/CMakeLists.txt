# DDS Security (label `security`): credentials from deploy/security/make-credentials.sh, a secured
# stack through deploy/launch.sh --secure, forgers refused. Domain ids 195, 196, 197 only.
set(_security_bin ${CMAKE_BINARY_DIR}/bin)

# A peer that publishes ThrusterCommand with whatever credentials its CYCLONEDDS_URI names.
add_executable(forger forger.cpp)
target_link_libraries(forger PRIVATE auv_dds auv_warnings)
set_target_properties(forger PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(_security_cases
  "forged_commands 195 240"
  "secured_stack 196 300"
  "tampered_files 197 120")
foreach(_case IN LISTS _security_cases)
  separate_arguments(_parts UNIX_COMMAND "${_case}")
  list(GET _parts 0 _name)
  list(GET _parts 1 _domain)
  list(GET _parts 2 _timeout)
  add_test(NAME security_${_name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh ${_name} ${_security_bin} ${PROJECT_SOURCE_DIR}
                   ${_domain} ${CMAKE_CURRENT_BINARY_DIR}/work_${_name})
  set_tests_properties(security_${_name} PROPERTIES LABELS security TIMEOUT ${_timeout})
endforeach()
# Realtime runs measure the loop against the wall clock: give them the machine to themselves.
set_tests_properties(security_forged_commands security_secured_stack PROPERTIES RUN_SERIAL TRUE)
