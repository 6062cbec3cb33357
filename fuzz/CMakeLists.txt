# libFuzzer targets (AUV_BUILD_FUZZ, clang): fuzz/run.sh builds and runs them; fuzz/README.md.
foreach(t config replay_csv)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE auv_sim_lib auv_io auv_warnings)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
if(TARGET auv_dds)
  add_executable(fuzz_messages fuzz_messages.cpp)
  target_link_libraries(fuzz_messages PRIVATE auv_dds auv_warnings)
  target_link_options(fuzz_messages PRIVATE -fsanitize=fuzzer)
endif()
# Every frame decoder of the hardware bridge: the MAVLink 2 streaming parser.
add_executable(fuzz_mavlink fuzz_mavlink.cpp)
target_link_libraries(fuzz_mavlink PRIVATE auv_bridge_core auv_warnings)
target_link_options(fuzz_mavlink PRIVATE -fsanitize=fuzzer)
# The harness's own test (a planted bug): tests/fuzz runs it and expects a failure.
add_executable(fuzz_canary fuzz_canary.cpp)
target_link_libraries(fuzz_canary PRIVATE auv_warnings)
target_link_options(fuzz_canary PRIVATE -fsanitize=fuzzer)
