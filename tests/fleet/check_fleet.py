#!/usr/bin/env python3
"""Checks a fleet's run folders (deploy/launch.sh --vehicles N --out RUN): no vehicle acted on another's command.

For each RUN/vehicle-K/run.mcap (exported with auv-tap): every sample of every topic is vehicle K's; each
thrust vector vehicle K's plant applied (ThrusterStatus.commanded, not all zero) is one of vehicle K's
recorded commands, and never one of another vehicle's (eight doubles equal by chance do not happen:
that is cross-talk); its states' seq rise strictly (a foreign or repeated sample would break them).
Prints one line per vehicle and a last line `cross_talk=C unmatched=U`; with --json FILE also writes them,
and each vehicle's misses up to its last state (the controller's loop overruns and state deadline misses,
from its ControllerStatus, and the plant's failsafe trips after its first command, from ThrusterStatus).
Optional per-vehicle expectations (the fleet test's scenarios):
  --dead K:T:FROM       vehicle K's thruster T applies 0 N from simulated time FROM on
  --stuck K:T:V:FROM    vehicle K's thruster T applies V N from FROM on
  --tracking M          every vehicle's mean position error over its last 2 s is below M (m), against its own reference
Exit 0 when every check holds, 1 otherwise.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def vec(row, prefix, n=8):
    return tuple(float(row[f"{prefix}{i}"]) for i in range(1, n + 1))


def vehicle_misses(topics):
    """The controller's counters when the vehicle's last state came, and the plant's failsafe trips."""
    states, status = topics["vehicle_state"], topics["controller_status"]
    t_last = float(states[-1]["t"]) if states else 0.0
    at = next((r for r in status if float(r["t"]) >= t_last), status[-1] if status else None)
    trips, commanded, failsafe = 0, False, False
    for s in topics["thruster_status"]:
        commanded = commanded or any(vec(s, "commanded"))
        now = s["failsafe"] not in ("0", "false")
        if commanded and now and not failsafe:
            trips += 1
        failsafe = now
    return {"loop_overruns": int(at["loop_overruns"]) if at else 0,
            "deadline_misses": int(at["deadline_misses"]) if at else 0, "failsafe_trips": trips}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run")
    ap.add_argument("--vehicles", type=int, required=True)
    ap.add_argument("--tap", required=True, help="the auv-tap executable")
    ap.add_argument("--dead", action="append", default=[])
    ap.add_argument("--stuck", action="append", default=[])
    ap.add_argument("--tracking", type=float)
    ap.add_argument("--json")
    a = ap.parse_args()
    failures = []
    data = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(1, a.vehicles + 1):
            vdir = os.path.join(a.run, f"vehicle-{k}")
            out = os.path.join(tmp, str(k))
            r = subprocess.run([a.tap, "export", os.path.join(vdir, "run.mcap"), "--csv", out],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if r.returncode != 0:
                failures.append(f"vehicle {k}: auv-tap export failed: {r.stderr.strip()}")
                continue
            topics = {t: rows(os.path.join(out, f"{t}.csv")) for t in
                      ("vehicle_state", "thruster_command", "thruster_status", "controller_status", "health_status")}
            ts_path = os.path.join(vdir, "timeseries.csv")
            data[k] = (topics, rows(ts_path) if os.path.exists(ts_path) else [])
    commands = {k: {vec(c, "u") for c in d[0]["thruster_command"]} for k, d in data.items()}
    cross_talk = unmatched = 0
    report = []
    for k, (topics, series) in sorted(data.items()):
        foreign = sum(1 for rs in topics.values() for r in rs if int(r["vehicle_id"]) != k)
        if foreign:
            failures.append(f"vehicle {k}: {foreign} samples of another vehicle in its recording")
        seqs = [int(r["seq"]) for r in topics["vehicle_state"]]
        if any(b <= a_ for a_, b in zip(seqs, seqs[1:])):
            failures.append(f"vehicle {k}: its states' seq do not rise strictly")
        gaps = sum(b - a_ - 1 for a_, b in zip(seqs, seqs[1:]))
        applied = mine = others = lost = 0
        for s in topics["thruster_status"]:
            u = vec(s, "commanded")
            if not any(u):
                continue  # nothing commanded yet, or the plant's failsafe
            applied += 1
            if u in commands[k]:
                mine += 1
            elif any(u in commands[j] for j in commands if j != k):
                others += 1
            else:
                lost += 1  # a command the plant had that the recording missed
        cross_talk += others + foreign
        unmatched += lost
        if others:
            failures.append(f"vehicle {k}: its plant applied {others} commands of other vehicles")
        if applied == 0 or mine == 0:
            failures.append(f"vehicle {k}: its plant applied none of its own commands")
        if lost > 0.01 * max(applied, 1):
            failures.append(f"vehicle {k}: {lost} of {applied} applied commands are not in its recording")
        err = None
        if series:
            t_end = float(series[-1]["t"])
            last = [r for r in series if float(r["t"]) >= t_end - 2.0]
            err = sum(math.sqrt(sum(float(r[c]) ** 2 for c in ("err_x", "err_y", "err_z"))) for r in last) / len(last)
            if a.tracking is not None and err >= a.tracking:
                failures.append(f"vehicle {k}: mean position error {err:.3f} m over its last 2 s (limit {a.tracking} m)")
        elif a.tracking is not None:
            failures.append(f"vehicle {k}: no timeseries.csv")
        misses = vehicle_misses(topics)
        counts = {t: len(rs) for t, rs in topics.items()}
        report.append({"vehicle": k, "samples": counts, "state_seq_gaps": gaps, "applied": applied,
                       "own": mine, "others": others, "unmatched": lost, "mean_position_error_m": err, **misses})
        print(f"vehicle {k}: " + ", ".join(f"{n} {t}" for t, n in counts.items()) +
              f"; state seq gaps {gaps}; applied {applied}: own {mine}, other vehicles' {others}, unmatched {lost}" +
              (f"; mean position error (last 2 s) {err:.4f} m" if err is not None else ""))
    for spec, stuck in [(s, False) for s in a.dead] + [(s, True) for s in a.stuck]:
        parts = spec.split(":")
        k, t = int(parts[0]), int(parts[1])
        value = float(parts[2]) if stuck else 0.0
        start = float(parts[-1])
        if k not in data:
            continue
        after = [s for s in data[k][0]["thruster_status"] if float(s["t"]) > start + 0.01]
        off = [s for s in after if abs(float(s[f"applied{t}"]) - value) > 1e-9]
        if not after or off:
            failures.append(f"vehicle {k}: thruster {t} should apply {value} N after {start} s: "
                            f"{len(off)} of {len(after)} samples do not")
        # The fault is this vehicle's only: another vehicle's thruster T does not sit at that value.
        for j in data:
            if j == k:
                continue
            same = [s for s in data[j][0]["thruster_status"] if float(s["t"]) > start + 0.01 and
                    abs(float(s[f"applied{t}"]) - value) <= 1e-9 and any(vec(s, "commanded"))]
            if same and len(same) > 0.5 * len(after):
                failures.append(f"vehicle {j}: thruster {t} sits at {value} N like vehicle {k}'s fault")
    print(f"cross_talk={cross_talk} unmatched={unmatched}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"vehicles": report, "cross_talk": cross_talk, "unmatched": unmatched}, f, indent=1)
    for m in failures:
        print("FAIL " + m)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
