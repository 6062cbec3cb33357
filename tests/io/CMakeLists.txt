# Tests of auv_io and auv-sim (label: io).
add_executable(io_tests test_main.cpp test_config.cpp test_config_fields.cpp test_run_folder.cpp
                        test_thruster_response_config.cpp)
target_link_libraries(io_tests PRIVATE auv_io auv_sim_lib Catch2::Catch2)
target_compile_definitions(io_tests PRIVATE
  AUV_TEST_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/deploy/scenarios"
  AUV_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp"
  AUV_TEST_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
auv_catch_discover_tests(io_tests PROPERTIES LABELS io)
# The memory test runs the auv-sim executable itself (its peak RSS, without the test's own).
target_compile_definitions(io_tests PRIVATE AUV_SIM_EXE="$<TARGET_FILE:auv-sim>")
add_dependencies(io_tests auv-sim)

# Prints docs/configuration.md from the field lists (io_tests checks the committed file equals it).
add_executable(config_reference config_reference.cpp)
target_link_libraries(config_reference PRIVATE auv_io auv_warnings)

# The auv-sim command line, driven by a CMake script.
if(TARGET auv-sim)
  add_test(NAME test_auv_sim_cli
           COMMAND ${CMAKE_COMMAND}
                   -DAUV_SIM=$<TARGET_FILE:auv-sim>
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_work
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/test_auv_sim_cli.cmake)
  set_tests_properties(test_auv_sim_cli PROPERTIES LABELS io TIMEOUT 120)
endif()

# Usage errors of every executable (those built here), driven by a CMake script.
if(TARGET auv-sim)
  add_test(NAME test_cli_usage
           COMMAND ${CMAKE_COMMAND}
                   -DBIN_DIR=$<TARGET_FILE_DIR:auv-sim>
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_usage_work
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_usage.cmake)
  set_tests_properties(test_cli_usage PROPERTIES LABELS io TIMEOUT 300)
endif()
