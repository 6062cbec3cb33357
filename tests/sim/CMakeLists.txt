# Tests of the offline simulator's library (label: sim): the sweep's grid, its runs against direct
# runs, its tables; and the `auv-sim sweep` command line.
add_executable(sim_tests test_main.cpp test_sweep.cpp)
target_link_libraries(sim_tests PRIVATE auv_sim_lib Catch2::Catch2 auv_warnings)
auv_catch_discover_tests(sim_tests PROPERTIES LABELS sim TIMEOUT 120)

add_test(NAME sim_sweep_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli.sh $<TARGET_FILE:auv-sim>
                                    ${CMAKE_CURRENT_BINARY_DIR}/sweep_cli_work)
set_tests_properties(sim_sweep_cli PROPERTIES LABELS sim TIMEOUT 120)
