# Tests of auv_record, the MCAP writer and reader (label: recording).
add_executable(record_tests test_main.cpp test_mcap.cpp)
target_link_libraries(record_tests PRIVATE auv_record auv_warnings Catch2::Catch2)
target_compile_definitions(record_tests PRIVATE AUV_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
auv_catch_discover_tests(record_tests PROPERTIES LABELS recording)

# Our files read by an independent implementation: the @mcap TypeScript packages (tests/record/peer/).
add_executable(write_sample_mcap write_sample_mcap.cpp)
target_link_libraries(write_sample_mcap PRIVATE auv_record auv_io auv_warnings)
add_test(NAME record_mcap_peer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/peer/run_peer.sh $<TARGET_FILE:write_sample_mcap>
                 ${CMAKE_CURRENT_BINARY_DIR}/peer_work)
set_tests_properties(record_mcap_peer PROPERTIES LABELS recording TIMEOUT 400 SKIP_RETURN_CODE 77)

# The writer's allocations, counted (tests/support/allocation_counter.hpp replaces operator new: its own binary).
add_executable(record_alloc_tests test_main.cpp test_mcap_alloc.cpp)
target_link_libraries(record_alloc_tests PRIVATE auv_record auv_warnings Catch2::Catch2)
target_compile_definitions(record_alloc_tests PRIVATE AUV_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
auv_catch_discover_tests(record_alloc_tests PROPERTIES LABELS recording)

# The committed fuzz seeds (fuzz/corpus/fuzz_mcap, besides the regress_* inputs the fuzzer found)
# are what write_sample_mcap --seeds writes today.
add_test(NAME record_fuzz_seeds
         COMMAND sh -c "d=$(mktemp -d) && \"$1\" --seeds \"$d\" && for f in \"$d\"/*; do cmp \"$f\" \"$2/\${f##*/}\" || s=1; done; rm -rf \"$d\"; exit \${s:-0}"
                 record_fuzz_seeds $<TARGET_FILE:write_sample_mcap> ${PROJECT_SOURCE_DIR}/fuzz/corpus/fuzz_mcap)
set_tests_properties(record_fuzz_seeds PROPERTIES LABELS recording)

# A run's recording end to end: auv-sim run's run.mcap, its exports, the @mcap reader, damage.
if(TARGET auv-sim AND TARGET auv-tap)
  add_test(NAME record_offline_run
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_recording.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/offline_run)
  set_tests_properties(record_offline_run PROPERTIES LABELS recording TIMEOUT 400)
endif()
