# Benchmarks: they print their figures; no pass/fail thresholds (those would flake on a noisy VM).
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE auv_core benchmark::benchmark auv_warnings)
add_executable(bench_offline bench_offline.cpp)
target_link_libraries(bench_offline PRIVATE auv_sim_lib benchmark::benchmark spdlog::spdlog auv_warnings)
set_target_properties(bench_core bench_offline PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
