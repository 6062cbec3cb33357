#!/usr/bin/env bash
# fault1 (offline, the default controller apism) against emulated real thrusters (issue 11, item 5;
# docs/hardware-emulation.md): (a) the 0.15 s first-order lag with a 5 N dead band and ODIN's curve
# (deploy/scenarios/fault1-lag.yaml), and each effect alone; (b) sweeps of the lag (0..0.5 s, then
# bisection to 1 ms) finding where fault1 stops meeting the paper's figure, and of the dead band.
# Pass = the paper's figure as auv-report judges it: recovered within 15 s of the fault, then every
# |η̃ᵢ| <= 0.01 and |ν̃ᵢ| <= 0.01 (yaw rate <= 0.2). Prints tables; writes OUT/thruster_lag.json.
#   bench/thruster_lag.sh [--bin DIR (build/bin)] [--out DIR (bench/runs/thruster-lag-DATE)]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$repo/build/bin" out=""
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --bin|--out) [ $# -ge 2 ] || { echo "error: $1 needs a value" >&2; exit 2; } ;;
    *) echo "error: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  case "$1" in --bin) bin=$2 ;; --out) out=$2 ;; esac
  shift 2
done
[ -x "$bin/auv-sim" ] || { echo "error: no $bin/auv-sim (build it: cmake --build build --target auv-sim)" >&2; exit 2; }
[ -n "$out" ] || out="$repo/bench/runs/thruster-lag-$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$out"
python3 - "$repo" "$bin/auv-sim" "$out" <<'EOF'
import csv, json, os, subprocess, sys

repo, sim, out = sys.argv[1:4]
cal = os.path.join(repo, "bridge/config/odin-thruster.yaml")
fault1 = open(os.path.join(repo, "deploy/scenarios/fault1.yaml")).read()
EPS, YAW_BAND, RECOVERY_S = 0.01, 0.2, 15.0  # spec §4, as report/auv_report.py's paper_rows
REVERSE_LIMIT_N = -117.16                      # odin-thruster.yaml's full reverse
runs = {}


def run(name, lag=0.0, dead_band=0.0, curve=False):
    """fault1 with those thruster effects; the run's figures and the paper's verdict."""
    if name in runs:
        return runs[name]
    d = os.path.join(out, name)
    y = fault1.replace("scenario: fault1", "scenario: " + name) + (
        "plant:\n  thruster_response:\n    enabled: true\n    lag_s: %r\n    dead_band_n: %r\n"
        "    calibration: %s\n" % (lag, dead_band, cal if curve else "none"))
    path = d + ".yaml"
    open(path, "w").write(y)
    r = subprocess.run([sim, "run", "--scenario", path, "--out", d, "--quiet"], capture_output=True, text=True)
    m = json.load(open(os.path.join(d, "metrics.json")))
    eta, nu = m.get("max_abs_eta_error_after_recovery"), m.get("max_abs_nu_error_after_recovery")
    rec = m.get("recovery_time_s")
    ok = (r.returncode == 0 and m.get("valid", True) is not False and rec is not None and rec <= RECOVERY_S
          and eta is not None and nu is not None and all(abs(v) <= EPS for v in eta)
          and all(abs(v) <= (YAW_BAND if i == 5 else EPS) for i, v in enumerate(nu)))
    # What the band-breaking errors are after the transient (t >= 40 s), and the reverse demand.
    worst_eta = worst_nu = worst_yaw = 0.0
    below_reverse = samples = 0
    min_cmd = min_cmd_before = 0.0
    below_before = 0
    with open(os.path.join(d, "timeseries.csv")) as f:
        for row in csv.DictReader(f):
            t = float(row["t"])
            if t >= 40.0:
                worst_eta = max(worst_eta, *(abs(float(row["err_" + k])) for k in ("x", "y", "z", "phi", "theta", "psi")))
                worst_nu = max(worst_nu, *(abs(float(row["err_" + k])) for k in ("u", "v", "w", "p", "q")))
                worst_yaw = max(worst_yaw, abs(float(row["err_r"])))
            cmds = [float(row["cmd%d" % i]) for i in range(1, 9)]
            if t >= 20.0:
                samples += len(cmds)
                below_reverse += sum(c < REVERSE_LIMIT_N for c in cmds)
                min_cmd = min(min_cmd, *cmds)
            else:
                min_cmd_before = min(min_cmd_before, *cmds)
                below_before += sum(c < REVERSE_LIMIT_N for c in cmds)
    res = {"name": name, "lag_s": lag, "dead_band_n": dead_band, "calibration": "odin-thruster.yaml" if curve else None,
           "exit_status": r.returncode, "settle_time_s": m.get("settle_time_s"), "hold_until_s": m.get("hold_until_s"),
           "recovery_time_s": rec, "rms_position_error_m": m.get("rms_position_error_m"),
           "rms_attitude_error_rad": m.get("rms_attitude_error_rad"),
           "max_abs_pose_error_from_40s": worst_eta, "max_abs_velocity_error_from_40s": worst_nu,
           "max_abs_yaw_rate_error_from_40s": worst_yaw, "min_command_after_fault_n": min_cmd,
           "share_of_commands_beyond_reverse_limit_after_fault": below_reverse / samples if samples else None,
           "min_command_before_fault_n": min_cmd_before, "commands_beyond_reverse_limit_before_fault": below_before,
           "meets_paper_fault1_figure": bool(ok)}
    runs[name] = res
    return res


def fmt(v, f="%.3g"):
    return "null" if v is None else f % v


def table(rows, title):
    print("\n" + title)
    print("| case | lag s | dead band N | curve | settle s | hold until s | recovery s | max pose err (≥40 s) "
          "| max vel err (≥40 s) | paper fault1 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print("| %s | %g | %g | %s | %s | %s | %s | %s | %s | %s |" % (
            r["name"], r["lag_s"], r["dead_band_n"], "ODIN" if r["calibration"] else "ideal",
            fmt(r["settle_time_s"], "%.2f"), fmt(r["hold_until_s"], "%.1f"), fmt(r["recovery_time_s"], "%.2f"),
            fmt(r["max_abs_pose_error_from_40s"], "%.4f"), fmt(r["max_abs_velocity_error_from_40s"], "%.4f"),
            "pass" if r["meets_paper_fault1_figure"] else "FAIL"))


def sweep(label, grid, make, resolution):
    """Runs the grid; bisects between the last passing value before the first failure and it."""
    rows = [make(v) for v in grid]
    first_fail = next((i for i, r in enumerate(rows) if not r["meets_paper_fault1_figure"]), None)
    res = {"label": label, "grid": rows, "first_failing_grid_value": None, "last_passing_value": None,
           "first_failing_value": None, "monotone_on_grid": True, "bisection": []}
    if first_fail is None or first_fail == 0:
        res["first_failing_grid_value"] = None if first_fail is None else grid[0]
        return res
    res["first_failing_grid_value"] = grid[first_fail]
    res["monotone_on_grid"] = not any(r["meets_paper_fault1_figure"] for r in rows[first_fail:])
    lo, hi = grid[first_fail - 1], grid[first_fail]
    while hi - lo > resolution * 1.0001:
        mid = round((lo + hi) / 2 / resolution) * resolution
        if mid <= lo or mid >= hi:
            break
        r = make(mid)
        res["bisection"].append(r)
        if r["meets_paper_fault1_figure"]:
            lo = mid
        else:
            hi = mid
    res["last_passing_value"], res["first_failing_value"] = lo, hi
    return res


# (a) the issue's case and its parts.
cases = [run("ideal"), run("lag0.15", lag=0.15), run("deadband5", dead_band=5.0), run("curve", curve=True),
         run("lag0.15-curve", lag=0.15, curve=True), run("lag0.15-deadband5", lag=0.15, dead_band=5.0),
         run("deadband5-curve", dead_band=5.0, curve=True),
         run("lag0.15-deadband5-curve", lag=0.15, dead_band=5.0, curve=True)]
table(cases, "(a) fault1, apism: a 0.15 s lag and a 5 N dead band, with ODIN's curve (fault1-lag.yaml: the last row), and each alone")

# (b) the lag sweeps, and the dead band's.
grid = [0.0, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5]
lag_ideal = sweep("lag, ideal thrusters otherwise", grid, lambda v: run("lag%g" % v, lag=v), 0.001)
lag_curve = sweep("lag with ODIN's curve", grid, lambda v: run("lag%g-curve" % v, lag=v, curve=True), 0.001)
db_grid = [0.0, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0]
db_ideal = sweep("dead band, no lag, ideal curve", db_grid, lambda v: run("deadband%g" % v, dead_band=v), 0.05)
db_lag = sweep("dead band with the 0.15 s lag and ODIN's curve", db_grid,
               lambda v: run("lag0.15-deadband%g-curve" % v, lag=0.15, dead_band=v, curve=True), 0.05)
for s in (lag_ideal, lag_curve, db_ideal, db_lag):
    table(s["grid"] + s["bisection"], "(b) sweep of the " + s["label"])
    print("=> passes up to %s, fails from %s (first failing grid value %s; grid %s)" % (
        fmt(s["last_passing_value"], "%g"), fmt(s["first_failing_value"], "%g"), fmt(s["first_failing_grid_value"], "%g"),
        "monotone" if s["monotone_on_grid"] else "NOT monotone: a pass after the first failure"))

c, i = runs["curve"], runs["ideal"]
print("\nreverse side (%.2f N at 1100 µs) with ODIN's curve: after the fault %.3f %% of the commands ask beyond "
      "it (lowest %.1f N); before it, in the initial transient, %d thruster samples do (lowest %.1f N). "
      "Settle %s s, recovery %s s with the curve alone, against %s s and %s s ideal" % (
          REVERSE_LIMIT_N, 100 * (c["share_of_commands_beyond_reverse_limit_after_fault"] or 0),
          c["min_command_after_fault_n"], c["commands_beyond_reverse_limit_before_fault"],
          c["min_command_before_fault_n"], fmt(c["settle_time_s"], "%.2f"), fmt(c["recovery_time_s"], "%.2f"),
          fmt(i["settle_time_s"], "%.2f"), fmt(i["recovery_time_s"], "%.2f")))
json.dump({"scenario": "fault1", "controller": "apism", "calibration": cal,
           "pass_rule": "recovery_time_s <= 15 and max |eta~_i| <= 0.01, max |nu~_i| <= 0.01 (yaw rate <= 0.2) after it",
           "cases": cases, "sweeps": [lag_ideal, lag_curve, db_ideal, db_lag]},
          open(os.path.join(out, "thruster_lag.json"), "w"), indent=2)
print("\nruns and thruster_lag.json in " + out)
EOF
