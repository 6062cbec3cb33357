#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, ASan + UBSan) in build-fuzz/ and runs them.
#   fuzz/run.sh [SECONDS_PER_TARGET] [JOBS]   fuzz each target for SECONDS (default 30), JOBS targets at a
#                                             time (default 1); new crashes go to fuzz/crashes/<target>/
#   fuzz/run.sh --regress                     run each target once over its committed corpus (seconds)
#   fuzz/run.sh --build                       only configure and build the targets
#   fuzz/run.sh --no-build ...                run what is built (ctest's fuzz tests: one build, many runs)
# Exit status: 0 when no target crashed (or hung, or leaked), 1 otherwise. See fuzz/README.md.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${AUV_FUZZ_BUILD_DIR:-$root/build-fuzz}"
# FUZZ_TARGETS="fuzz_config ..." picks some of them; AUV_FUZZ_CRASH_DIR moves fuzz/crashes/.
read -r -a targets <<<"${FUZZ_TARGETS:-fuzz_config fuzz_messages fuzz_replay_csv fuzz_mavlink fuzz_board fuzz_mcap}"
crashes="${AUV_FUZZ_CRASH_DIR:-$root/fuzz/crashes}"
cc="${AUV_FUZZ_CC:-clang-14}" cxx="${AUV_FUZZ_CXX:-clang++-14}"

usage() { echo "usage: fuzz/run.sh [--no-build] [SECONDS_PER_TARGET [JOBS] | --regress] | --build" >&2; exit 2; }
mode=fuzz seconds=30 jobs=1 do_build=1
if [ "${1:-}" = --no-build ]; then do_build=0; shift; fi
case "${1:-}" in
  --regress) mode=regress; [ $# -eq 1 ] || usage ;;
  --build) mode=build; [ $# -eq 1 ] && [ $do_build = 1 ] || usage ;;
  -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  "") ;;
  *) [[ "$1" =~ ^[1-9][0-9]*$ ]] || usage; seconds=$1
     if [ $# -ge 2 ]; then [[ "$2" =~ ^[1-9][0-9]*$ ]] || usage; jobs=$2; fi
     [ $# -le 2 ] || usage ;;
esac

if [ $do_build = 1 ]; then
  for tool in "$cc" "$cxx"; do
    command -v "$tool" >/dev/null || { echo "fuzz/run.sh: $tool not found (deploy/install-deps.sh installs it)" >&2; exit 1; }
  done
  launcher=()
  if command -v ccache >/dev/null; then
    launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER="$cc" \
    -DCMAKE_CXX_COMPILER="$cxx" -DAUV_BUILD_FUZZ=ON -DAUV_BUILD_TESTS=OFF -DAUV_BUILD_BENCH=OFF \
    "${launcher[@]}" >/dev/null
  cmake --build "$build" -j"$(nproc)" --target "${targets[@]}" >/dev/null
fi
[ "$mode" = build ] && exit 0
for t in "${targets[@]}"; do
  [ -x "$build/fuzz/$t" ] || { echo "fuzz/run.sh: $build/fuzz/$t is not built (fuzz/run.sh --build)" >&2; exit 1; }
done

# Reports go to stderr of each target; stack traces are symbolized, leaks count as failures.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# The configuration target gets a dictionary: every key of docs/configuration.md (the field lists).
dict="$build/fuzz/config.dict"
{
  grep -o '^| `[^`]*`' "$root/docs/configuration.md" | sed 's/^| `//; s/`$//; s/\[i\]//g' | tr '.' '\n' | sort -u |
    sed 's/.*/"&:"/'
  printf '%s\n' '"faults:"' '"- "' '"{"' '"}"' '"["' '"]"' '", "' '": "' '"&a "' '"*a"' '"---"' '"..."' '"!!str "' \
    '"\x0A  "' '"true"' '"false"' '"null"' '"~"' '"1e308"' '".nan"' '".inf"' '"-1"' '"0x10"' '"all"'
} >"$dict"

status=0
log_dir="$build/fuzz/logs"
mkdir -p "$log_dir"
if [ "$mode" = regress ]; then
  for t in "${targets[@]}"; do
    files=("$root/fuzz/corpus/$t"/*)
    [ -e "${files[0]}" ] || { echo "fuzz regress $t: no committed corpus in fuzz/corpus/$t"; status=1; continue; }
    if "$build/fuzz/$t" -timeout=10 "${files[@]}" >"$log_dir/$t.regress.log" 2>&1; then
      echo "fuzz regress $t: ${#files[@]} inputs, ok"
    else
      echo "fuzz regress $t: FAILED (log: $log_dir/$t.regress.log)"; tail -n 30 "$log_dir/$t.regress.log"; status=1
      # Each input is announced before it runs ("Running: <path>"): the last one broke it.
      echo "fuzz regress $t: reproducer: $(sed -n 's/^Running: //p' "$log_dir/$t.regress.log" | tail -n 1)"
    fi
  done
  exit $status
fi

run_one() {
  local t=$1 extra=() seeds=()
  [ "$t" = fuzz_config ] && extra=(-dict="$dict")
  [ -d "$root/fuzz/corpus/$t" ] && seeds=("$root/fuzz/corpus/$t")
  mkdir -p "$crashes/$t" "$build/fuzz/corpus/$t"
  # New inputs go to build-fuzz/fuzz/corpus/<target> (first dir); the committed seeds are only read.
  if "$build/fuzz/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
      -artifact_prefix="$crashes/$t/" "${extra[@]}" "$build/fuzz/corpus/$t" "${seeds[@]}" \
      >"$log_dir/$t.log" 2>&1; then
    local execs rate
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log_dir/$t.log" | grep -o '[0-9]*$' || echo '?')
    rate=$(grep -o 'exec/s: *[0-9]*' "$log_dir/$t.log" | tail -n 1 | grep -o '[0-9]*$' || echo '?')
    echo "fuzz $t: ${seconds} s, ${execs} executions, ${rate} exec/s, no crash"
  else
    echo "fuzz $t: FAILED: a crash, hang or leak, or an error (log: $log_dir/$t.log)"
    grep -E 'ERROR|SUMMARY|runtime error|fuzz property broken|Seed:' "$log_dir/$t.log" | head -n 10
    # libFuzzer names the input it saved: "Test unit written to <path>" (crash-, leak-, timeout-).
    local saved
    saved=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log_dir/$t.log" | head -n 1)
    if [ -n "$saved" ]; then
      echo "fuzz $t: reproducer: $saved"
      echo "fuzz $t: reproduce with: $build/fuzz/$t $saved; once fixed: cp $saved fuzz/corpus/$t/regress_<what>"
    fi
    return 1
  fi
}

pids=()
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 1; done
  run_one "$t" &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit $status
