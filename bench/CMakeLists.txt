# Benchmarks: they print their figures; no pass/fail thresholds (those would flake on a noisy VM).
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE auv_core benchmark::benchmark auv_warnings)
add_executable(bench_offline bench_offline.cpp)
target_link_libraries(bench_offline PRIVATE auv_sim_lib benchmark::benchmark spdlog::spdlog auv_warnings)
set_target_properties(bench_core bench_offline PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
# bench/run.sh's tools: the heap allocations of N control steps, and the loop round trip over DDS.
add_executable(step_allocations step_allocations.cpp)
target_link_libraries(step_allocations PRIVATE auv_core auv_warnings)
add_executable(loop_rtt loop_rtt.cpp)
target_link_libraries(loop_rtt PRIVATE auv_dds auv_io auv_node CLI11::CLI11 spdlog::spdlog auv_warnings)
set_target_properties(step_allocations loop_rtt PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
# results.py on made-up raw outputs: the keys, each tool's format, nulls with reasons (no DDS, < 1 s).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME bench_results COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_results.py)
  set_tests_properties(bench_results PROPERTIES LABELS "bench" TIMEOUT 30)
  # README.md's Speed paragraph quotes the committed results.md: each figure as results.md gives it.
  add_test(NAME bench_readme_figures COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_readme.py)
  set_tests_properties(bench_readme_figures PROPERTIES LABELS "bench" TIMEOUT 30)
endif()
