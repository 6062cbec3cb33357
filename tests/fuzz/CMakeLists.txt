# The libFuzzer targets in the normal test run (label fuzz): built with clang-14 in their own
# directory (build/fuzz-build, ccache when present), each run over its committed corpus and then
# fuzzed for _fuzz_seconds; SKIPPED (exit 77) without clang-14 or libclang-rt-14-dev.
# RUN_SERIAL: a fuzzer keeps a core busy for its whole run, which would take that core from the
# realtime and timing-sensitive tests; serial, nothing shares the machine with them (docs/deployment.md
# gives what that costs).
set(_fuzz_seconds 30)
set(_fuzz_build ${CMAKE_BINARY_DIR}/fuzz-build)
set(_fuzz_test bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_test.sh)

add_test(NAME fuzz_build COMMAND ${_fuzz_test} build ${PROJECT_SOURCE_DIR} ${_fuzz_build})
set_tests_properties(fuzz_build PROPERTIES FIXTURES_SETUP fuzz_targets TIMEOUT 1800)
foreach(_target fuzz_config fuzz_messages fuzz_replay_csv fuzz_mavlink fuzz_board fuzz_mcap)
  add_test(NAME ${_target} COMMAND ${_fuzz_test} run ${PROJECT_SOURCE_DIR} ${_fuzz_build} ${_target} ${_fuzz_seconds})
  set_tests_properties(${_target} PROPERTIES FIXTURES_REQUIRED fuzz_targets TIMEOUT 180)
endforeach()
add_test(NAME fuzz_finds_crash
         COMMAND ${_fuzz_test} canary ${PROJECT_SOURCE_DIR} ${_fuzz_build} ${CMAKE_CURRENT_BINARY_DIR}/work_canary)
set_tests_properties(fuzz_finds_crash PROPERTIES FIXTURES_REQUIRED fuzz_targets TIMEOUT 120)
set_tests_properties(fuzz_build fuzz_config fuzz_messages fuzz_replay_csv fuzz_mavlink fuzz_board fuzz_mcap fuzz_finds_crash
                     PROPERTIES LABELS fuzz RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
