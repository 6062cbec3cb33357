# Multi-process tests (label `stack`): the four processes on loopback through deploy/launch.sh.
# Each case has its own DDS domain id, so they may run in parallel with each other and the dds tests.

# A peer that publishes non-finite samples into a running stack (the rejects_nonfinite case).
add_executable(rogue_publisher rogue_publisher.cpp)
target_link_libraries(rogue_publisher PRIVATE auv_dds auv_warnings)
set_target_properties(rogue_publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# A recorder that stops acknowledging (the plant_sigterm case).
add_executable(stalled_reader stalled_reader.cpp)
target_link_libraries(stalled_reader PRIVATE auv_dds auv_warnings)
set_target_properties(stalled_reader PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
auv_add_script_cases(stack ${CMAKE_CURRENT_SOURCE_DIR}/stack_test.sh stack CASES
  "lockstep_fault1 211 300"
  "lockstep_after_adhoc 226 300"
  "lockstep_fault2 212 300"
  "lockstep_active_dead 216 300"
  "lockstep_fault1_lag 192 300"
  "lockstep_baselines 210 300"
  "lockstep_dead_pair 199 300"
  "realtime_healthy 213 180"
  "bad_config 214 60"
  "stop 215 120"
  "rejects_nonfinite 217 120"
  "plant_sigterm 222 240"
  "lockstep_fdi 213 300"
  "realtime_fdi_noise 215 240")
# lockstep_dead_pair shares domain 199 with multihost's clock-skew case, which runs alone (RUN_SERIAL): every id of
# 191-232 is taken. lockstep_fdi shares 213 with realtime_healthy, realtime_fdi_noise 215 with stop; all three
# of those run alone (RUN_SERIAL).
# A realtime run measures the loop against the wall clock: give it the machine to itself.
set_tests_properties(stack_realtime_healthy stack_realtime_fdi_noise stack_stop stack_rejects_nonfinite
                     PROPERTIES RUN_SERIAL TRUE)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/faults_tap.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/faults_tap.cmake)
endif()
