# A fleet on one domain (issue 10 item 5): three vehicles, each acting only on its own commands
# (label fleet, domain 198, realtime: runs alone; about 15 s of wall time). Needs
# add_subdirectory(fleet) in tests/CMakeLists.txt, inside if(TARGET auv_dds).
add_test(NAME fleet_no_cross_talk
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fleet_test.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} 198
                 ${CMAKE_CURRENT_BINARY_DIR}/work_fleet)
set_tests_properties(fleet_no_cross_talk PROPERTIES LABELS fleet RUN_SERIAL TRUE TIMEOUT 90)
