# DDS Security (label `security`): credentials from deploy/security/make-credentials.sh, a secured
# stack through deploy/launch.sh --secure, forgers refused. Domain ids 195, 196, 197 only.
# A peer that publishes ThrusterCommand with whatever credentials its CYCLONEDDS_URI names.
add_executable(forger forger.cpp)
target_link_libraries(forger PRIVATE auv_dds auv_warnings)
set_target_properties(forger PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

auv_add_script_cases(security ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh security CASES
  "forged_commands 195 240"
  "secured_stack 196 300"
  "tampered_files 197 240")
# Realtime runs measure the loop against the wall clock: give them the machine to themselves.
set_tests_properties(security_forged_commands security_secured_stack PROPERTIES RUN_SERIAL TRUE)
