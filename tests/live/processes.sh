# Background processes of the live test scripts (sourced): each started one is added to `pids` and
# killed at exit; wait_file waits for a file one of them writes. And the two counts both scripts take
# of a recording's CSV export after the viewer asked for a dead T6.
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
wait_file() {  # file pid seconds: the file appears (non-empty) while pid lives
  local i
  for ((i = 0; i < $3 * 50; i++)); do
    [ -s "$1" ] && return 0
    kill -0 "$2" 2>/dev/null || return 1
    sleep 0.02
  done
  return 1
}
dead_events() {  # the dead-thruster events on T6 in an export's fault_command.csv
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } $c["kind"] == "dead" && $c["thruster"] == 6 { n++ }
           END { print n + 0 }' "$1"
}
dead_states() {  # ThrusterStatus samples of an export's thruster_status.csv with T6 at 0 and T1 whole
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next } $c["e6"] == 0 && $c["e1"] == 1 { n++ }
           END { print n + 0 }' "$1"
}
