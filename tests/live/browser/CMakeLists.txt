# The built-in dashboard (live/dashboard) in headless Chromium (label browser): playwright-core drives
# Debian's Chromium against a fake auv-live built on @foxglove/ws-protocol's reference server, all
# pinned npm packages installed into the test's folder (install.sh). No DDS: no domain id, no
# network namespace needed. dashboard_check.mjs is the same check the stack's browser test runs.
add_test(NAME dashboard_fake_server
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fake_server.sh ${PROJECT_SOURCE_DIR}/live/dashboard
                 ${CMAKE_CURRENT_BINARY_DIR}/work_fake_server)
set_tests_properties(dashboard_fake_server PROPERTIES LABELS browser TIMEOUT 300 SKIP_RETURN_CODE 77)
