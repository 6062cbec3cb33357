#!/usr/bin/env bash
# auv-sim sweep from the command line: a small grid writes both tables with a row per run, and a bad
# scenario name or controller is refused (exit 2) before any run. Usage: sweep_cli.sh AUV_SIM WORK_DIR
set -u
sim=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
fails=0
check() { local what=$1; shift; if "$@"; then echo "PASS $what"; else echo "FAIL $what"; fails=$((fails + 1)); fi; }

"$sim" sweep --out "$work/grid" --scenarios healthy,fault1 --controllers apism,pid --lags 0,0.2 --seeds 1,2 \
  --duration 25 --jobs 2 > "$work/out.txt" 2> "$work/err.txt"
check "a 16-run sweep exits 0" test $? -eq 0
check "it says where its tables are, and how long it took on how many threads" \
  grep -Eq "sweep: 16 runs, 0 skipped, in [0-9.]+ s on 2 threads: .*/grid/sweep.csv" "$work/out.txt"
check "sweep.csv has a header and 16 rows" test "$(wc -l < "$work/grid/sweep.csv")" -eq 17
check "sweep.md has one row per combination (8) under its header" \
  test "$(grep -c '^| \(healthy\|fault1\) |' "$work/grid/sweep.md")" -eq 8
check "progress is logged" grep -q "progress: 16 / 16 runs" "$work/err.txt"
"$sim" sweep --out "$work/fdi" --scenarios fault1 --controllers apism --ftc passive,active,fdi --sensor-noise 1e-3 \
  --seeds 1 --duration 30 --jobs 2 > "$work/fdi.txt" 2>&1
check "a sweep over the three FTC modes with sensor noise exits 0" test $? -eq 0
check "sweep.csv has one row per FTC mode" test "$(grep -c '^fault1,apism,pseudo_inverse,\(passive\|active\|fdi\),0,0.001,1,1,' "$work/fdi/sweep.csv")" -eq 3
"$sim" sweep --out "$work/bad3" --ftc telepathy > /dev/null 2>&1
check "an unknown FTC mode exits 2" test $? -eq 2
"$sim" sweep --out "$work/bad" --scenarios healthy,nosuch > /dev/null 2> "$work/bad.txt"
check "an unknown scenario exits 2" test $? -eq 2
check "and names it" grep -q "nosuch" "$work/bad.txt"
check "and writes nothing" test ! -e "$work/bad/sweep.csv"
"$sim" sweep --out "$work/bad2" --controllers lqr > /dev/null 2>&1
check "an unknown controller exits 2" test $? -eq 2
echo "$fails failed"
exit $((fails > 0))
