# deploy/systemd/ through `systemd-analyze verify` (label deploy; SKIPPED without the tool).
add_test(NAME deploy_systemd_verify
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/systemd_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work_systemd)
set_tests_properties(deploy_systemd_verify PROPERTIES LABELS deploy TIMEOUT 60 SKIP_RETURN_CODE 77)
