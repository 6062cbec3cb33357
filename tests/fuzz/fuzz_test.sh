#!/usr/bin/env bash
# ctest's fuzz cases (label fuzz), all through fuzz/run.sh:
#   fuzz_test.sh build  SRC FUZZ_BUILD              configure + build every target (clang-14, its own dir)
#   fuzz_test.sh run    SRC FUZZ_BUILD TARGET SECS  the committed corpus once, then SECS of fuzzing
#   fuzz_test.sh canary SRC FUZZ_BUILD WORK         the planted bug of fuzz_canary must fail the run,
#                                                   with its reproducer named and reproducing
# Exit 77 (ctest SKIP_RETURN_CODE) when clang-14 or libFuzzer (libclang-rt-14-dev) is missing.
set -euo pipefail
mode=$1 src=$2 build=$3
export AUV_FUZZ_BUILD_DIR=$build
run=(bash "$src/fuzz/run.sh")

# Skipped, never passed, without the compiler or the runtime: a probe links a fuzzer as run.sh would.
cxx=${AUV_FUZZ_CXX:-clang++-14}
if ! command -v "$cxx" >/dev/null || ! command -v "${AUV_FUZZ_CC:-clang-14}" >/dev/null; then
  echo "SKIP: $cxx or ${AUV_FUZZ_CC:-clang-14} not found (Debian: clang-14 libclang-rt-14-dev, deploy/install-deps.sh)"
  exit 77
fi
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' >"$probe/p.cpp"
if ! "$cxx" -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" 2>"$probe/err"; then
  echo "SKIP: $cxx cannot link a libFuzzer target (libclang-rt-14-dev missing?): $(head -n 1 "$probe/err")"
  exit 77
fi

case "$mode" in
  build)
    start=$(date +%s)
    FUZZ_TARGETS="fuzz_config fuzz_messages fuzz_replay_csv fuzz_mavlink fuzz_board fuzz_mcap fuzz_canary" "${run[@]}" --build
    echo "fuzz build: $build in $(($(date +%s) - start)) s"
    ;;
  run)
    target=$4 seconds=$5
    FUZZ_TARGETS=$target "${run[@]}" --no-build --regress
    FUZZ_TARGETS=$target "${run[@]}" --no-build "$seconds"
    ;;
  canary)
    work=$4
    rm -rf "$work"
    mkdir -p "$work"
    status=0
    AUV_FUZZ_CRASH_DIR="$work/crashes" FUZZ_TARGETS=fuzz_canary "${run[@]}" --no-build 30 >"$work/out" 2>&1 || status=$?
    cat "$work/out"
    [ "$status" -eq 1 ] || { echo "FAIL: fuzz/run.sh exited $status on a planted heap-buffer-overflow, not 1"; exit 1; }
    saved=$(sed -n 's/^fuzz fuzz_canary: reproducer: //p' "$work/out")
    [ -n "$saved" ] && [ -f "$saved" ] || { echo "FAIL: no reproducer path printed (or no such file: '$saved')"; exit 1; }
    [ "$(head -c 1 "$saved")" = '!' ] || { echo "FAIL: $saved is not the planted input"; exit 1; }
    if "$build/fuzz/fuzz_canary" "$saved" >"$work/repro" 2>&1; then
      echo "FAIL: $saved does not reproduce"; exit 1
    fi
    grep -q 'heap-buffer-overflow' "$work/repro" || { echo "FAIL: the reproducer did not give ASan's report"; exit 1; }
    echo "fuzz canary: failed as it must, reproducer $saved reproduces the heap-buffer-overflow"
    ;;
  *) echo "usage: fuzz_test.sh build|run|canary SRC FUZZ_BUILD ..." >&2; exit 2 ;;
esac
