#!/usr/bin/env bash
# fault1 against a first-order thrust lag of 0..0.5 s with a 5 N dead band and ODIN's curve (issue 12 item 4), for
# every controller mode, as it ships and in the robust mode (controller.lag_compensation with thrusters.lag_s set to
# the plant's lag, and the null-space dither of fdi.enabled). Prints a markdown table of the recovery (spec §5; the
# paper's fault1 figure is <= 15 s) and the RMS position error; writes OUT/lag_curve.json. About 20 s.
#   bench/lag_curve.sh [--bin DIR (build/bin)] [--out DIR (bench/runs/lag-curve-DATE)]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$repo/build/bin" out=""
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,6p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --bin|--out) [ $# -ge 2 ] || { echo "error: $1 needs a value" >&2; exit 2; } ;;
    *) echo "error: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  case "$1" in --bin) bin=$2 ;; --out) out=$2 ;; esac
  shift 2
done
[ -x "$bin/auv-sim" ] || { echo "error: no $bin/auv-sim (build it: cmake --build build --target auv-sim)" >&2; exit 2; }
[ -n "$out" ] || out="$repo/bench/runs/lag-curve-$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"
python3 - "$repo" "$bin/auv-sim" "$out" <<'PY'
import json, os, subprocess, sys

repo, sim, out = sys.argv[1:4]
cal = os.path.join(repo, "bridge/config/odin-thruster.yaml")
base = open(os.path.join(repo, "deploy/scenarios/fault1.yaml")).read()
LAGS = [0.0, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5]
MODES = ["apism", "apism-paper", "apism-no-rbf", "smc", "pid"]
RECOVERY_S = 15.0  # the paper's fault1 figure (spec §4)


def run(mode, lag, robust):
    name = "%s-%s-lag%g" % (mode, "robust" if robust else "shipped", lag)
    y = base.replace("scenario: fault1", "scenario: " + name)
    y += "plant:\n  thruster_response:\n    enabled: true\n    lag_s: %r\n    dead_band_n: 5\n    calibration: %s\n" % (
        lag, cal)
    if robust and lag > 0:  # no lag: nothing to compensate (the configuration refuses it), the dither alone
        y += "thrusters:\n  lag_s: %r\ncontroller:\n  lag_compensation:\n    enabled: true\n" % lag
    if robust:
        y += "fdi:\n  enabled: true\n"
    path = os.path.join(out, name + ".yaml")
    open(path, "w").write(y)
    d = os.path.join(out, name)
    r = subprocess.run([sim, "run", "--scenario", path, "--out", d, "--quiet", "--no-recording", "--controller", mode],
                       capture_output=True, text=True)
    if r.returncode not in (0, 3):
        sys.exit("auv-sim failed on %s: %s" % (path, r.stderr.strip().splitlines()[-1:]))
    m = json.load(open(os.path.join(d, "metrics.json")))
    return {"mode": mode, "robust": robust, "lag_s": lag, "recovery_time_s": m.get("recovery_time_s"),
            "pose_recovery_time_s": m.get("pose_recovery_time_s"),
            "rms_position_error_m": m.get("rms_position_error_m"),
            "valid": m.get("valid", True) is not False}


rows = [run(mode, lag, robust) for mode in MODES for robust in (False, True) for lag in LAGS]


def cell(r):
    rec, rms = r["recovery_time_s"], r["rms_position_error_m"]
    if not r["valid"]:
        return "lost"
    mark = "**" if rec is not None and rec <= RECOVERY_S else ""
    return "%s%s%s (%s mm)" % (mark, "never" if rec is None else "%.1f s" % rec, mark,
                               "?" if rms is None else "%.3g" % (rms * 1e3))


print("| controller | mode | " + " | ".join("%g s" % l for l in LAGS) + " |")
print("|---|---|" + "---|" * len(LAGS))
for mode in MODES:
    for robust in (False, True):
        rs = [r for r in rows if r["mode"] == mode and r["robust"] == robust]
        print("| %s | %s | %s |" % (mode, "robust" if robust else "as shipped", " | ".join(cell(r) for r in rs)))
print("\nrecovery after the 20 s fault (spec §5; bold: within the paper's 15 s) and RMS position error; 5 N dead band "
      "and ODIN's curve throughout")
json.dump({"lags_s": LAGS, "runs": rows}, open(os.path.join(out, "lag_curve.json"), "w"), indent=1)
print("wrote " + os.path.join(out, "lag_curve.json"))
PY
