#!/usr/bin/env bash
# The process-level tests under AddressSanitizer + UBSan: configures and builds the `asan` preset
# (CMakePresets.json, build-asan/, RelWithDebInfo, ccache when present) and runs
#   ctest -L 'stack|controller|monitor|faults'
# (override with AUV_ASAN_LABELS; extra arguments go to ctest, e.g. -R stack_stop; AUV_ASAN_TARGETS
# builds only those targets instead of everything, to save time on a busy machine). Shutdown races,
# use-after-free and leaks in the four processes show here. Every process writes its sanitizer
# reports to build-asan/sanitizer-logs/ as well as failing its own test: any report there fails this
# script, even from a process whose exit status a test does not look at. Not part of .ci/run
# (see docs/deployment.md for its time). Run DDS tests in a network namespace of your own.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$repo/build-asan"
labels="${AUV_ASAN_LABELS:-stack|controller|monitor|faults}"
jobs=$(nproc 2>/dev/null || echo 2)
start=$(date +%s)

bash "$repo/deploy/install-deps.sh"
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cd "$repo"
cmake --preset asan "${launcher[@]}" >/dev/null
read -r -a targets <<<"${AUV_ASAN_TARGETS:-all}"
cmake --build --preset asan -j"$jobs" --target "${targets[@]}"
built=$(date +%s)

# detect_leaks: LeakSanitizer is on (ASan's default on Linux, said here so no environment turns it
# off); halt_on_error: the first report ends the process, so it cannot be missed in a long run.
logs="$build/sanitizer-logs"
rm -rf "$logs"
mkdir -p "$logs"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=1:log_path=$logs/asan}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:log_path=$logs/ubsan}"
status=0
ctest --preset asan -j"$jobs" -L "$labels" "$@" || status=$?
end=$(date +%s)

reports=("$logs"/*)
if [ -e "${reports[0]}" ]; then
  echo "test-asan: ${#reports[@]} sanitizer report(s) in $logs:"
  for r in "${reports[@]}"; do
    echo "--- $r"; grep -E 'ERROR|SUMMARY|runtime error' "$r" | head -n 5
  done
  status=1
fi
echo "test-asan: build $((built - start)) s, tests $((end - built)) s (labels '$labels'), status $status"
exit $status
