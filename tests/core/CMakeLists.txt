# Unit tests of auv_core (label: core) and the closed-loop scenario tests (label: scenario).
add_executable(core_tests
  test_main.cpp
  test_kinematics.cpp
  test_rigid_body.cpp
  test_thrusters.cpp
  test_faults.cpp
  test_plant.cpp
  test_rbf.cpp
  test_controller.cpp
  test_baselines.cpp
  test_allocation.cpp
  test_metrics.cpp
  test_limits.cpp
  test_clock_offset.cpp
  test_effectiveness_estimator.cpp
  test_thruster_response.cpp
  test_lag_compensator.cpp
  test_covariance.cpp
)
target_link_libraries(core_tests PRIVATE auv_core Catch2::Catch2)
auv_catch_discover_tests(core_tests PROPERTIES LABELS core)

# Slow closed-loop runs in their own executable so ctest -j runs them beside the unit tests.
add_executable(scenario_tests test_scenarios.cpp test_scenario_thruster_response.cpp)
target_link_libraries(scenario_tests PRIVATE auv_core auv_io Catch2::Catch2)
auv_catch_discover_tests(scenario_tests PROPERTIES LABELS scenario)

# Fault detection and isolation from motion: its own binary, so the heap-allocation hook covers MotionFdi::update.
add_executable(fdi_tests test_motion_fdi.cpp)
target_link_libraries(fdi_tests PRIVATE auv_core auv_io Catch2::Catch2)
auv_catch_discover_tests(fdi_tests PROPERTIES LABELS core)
