# Reliability tests (label `reliability`): process faults on a running realtime stack (kill -9,
# SIGSTOP, respawn) and lossy links. Each case has its own DDS domain id and measures wall time, so
# each runs alone (RUN_SERIAL).
auv_add_script_cases(reliability ${CMAKE_CURRENT_SOURCE_DIR}/process_faults.sh reliability SERIAL CASES
  "kill_controller 227 240"
  "stop_controller 228 240"
  "kill_plant 229 240"
  "kill_faults_monitor 230 240")

include(${CMAKE_CURRENT_SOURCE_DIR}/lossy.cmake OPTIONAL)
