# PASS/FAIL lines and their tally for the test scripts (sourced).
passed=0 failed=0
check() {  # description, command...: runs the command, prints PASS or FAIL with the description
  local what=$1; shift
  if "$@"; then passed=$((passed + 1)); echo "PASS $what"; else failed=$((failed + 1)); echo "FAIL $what"; fi
}
checks_summary() {  # prints the tally; true when something passed and nothing failed
  echo "$passed passed, $failed failed"
  [ "$failed" -eq 0 ] && [ "$passed" -gt 0 ]
}
