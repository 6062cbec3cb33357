# Background processes of the live test scripts (sourced): each started one is added to `pids` and
# killed at exit; wait_file waits for a file one of them writes.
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
