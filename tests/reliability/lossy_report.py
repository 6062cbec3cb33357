#!/usr/bin/env python3
"""What a stack run under packet loss lost and what it achieved, from its run folder.

  lossy_report.py RUN_DIR LABEL [--check-finite]

Prints one block: the metrics (recovery, hold, RMS), the plant's and controller's final counts
(logs), the sample gaps per recorded topic (seq columns of topics/*.csv), the controller's stale
refusals and zero-thrust failsafe rows (ControllerStatus). With --check-finite, exits 1 when a
thruster command or an applied thrust in the recording is not finite, or metrics.json is not valid.
"""
import csv
import json
import math
import re
import sys
from pathlib import Path

# Recorded topics with a per-writer sequence number (one writer per topic in a stack run).
SEQ_TOPICS = ["vehicle_state", "thruster_command", "thruster_status", "controller_status", "health_status"]


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def gaps(recorded):
    """(received, missing): sequence numbers never recorded between the first and the last."""
    seqs = sorted({int(r["seq"]) for r in recorded})
    if not seqs:
        return 0, 0
    return len(seqs), seqs[-1] - seqs[0] + 1 - len(seqs)


def last_line(path, pattern):
    found = ""
    try:
        for line in open(path, errors="replace"):
            if re.search(pattern, line):
                found = line
    except OSError:
        return ""
    return re.sub(r"^(\[[^]]*\] ){3}", "", found.strip())


def fmt(v, scale=1.0, unit=""):
    return "null" if v is None else f"{v * scale:.2f}{unit}"


def main():
    run, label = Path(sys.argv[1]), sys.argv[2]
    check_finite = "--check-finite" in sys.argv[3:]
    m = json.loads((run / "metrics.json").read_text())
    print(f"== {label}")
    print(f"  recovery {fmt(m.get('recovery_time_s'), unit=' s')}, hold until {fmt(m.get('hold_until_s'), unit=' s')}, "
          f"RMS position {fmt(m.get('rms_position_error_m'), 1000, ' mm')}, attitude "
          f"{fmt(m.get('rms_attitude_error_rad'), 1000, ' mrad')}, valid {m.get('valid', True)}")
    plant = last_line(run / "logs/plant.log", r"plant done")
    ctrl = last_line(run / "logs/controller.log", r"controller stopped")
    print(f"  plant: {plant or '(no final line)'}")
    print(f"  controller: {ctrl or '(no final line)'}")
    line = "  gaps (samples never recorded by the monitor):"
    for t in SEQ_TOPICS:
        p = run / "topics" / f"{t}.csv"
        if p.exists():
            got, missing = gaps(rows(p))
            line += f" {t} {missing}/{got + missing}"
    print(line)
    cs = rows(run / "topics/controller_status.csv") if (run / "topics/controller_status.csv").exists() else []
    stale = max((int(r["stale_rejected"]) for r in cs), default=0)
    # The rows after the plant's last state are the controller outliving the run (failsafe by design): not counted.
    states = rows(run / "topics/vehicle_state.csv") if (run / "topics/vehicle_state.csv").exists() else []
    end = max((float(r["t"]) for r in states), default=float("inf"))
    during = [r for r in cs if float(r["t"]) < end]
    failsafe_rows = sum(1 for r in during if r["zero_thrust_failsafe"] not in ("0", ""))
    print(f"  controller status: {stale} stale states refused, {failsafe_rows} of {len(during)} rows before the end "
          f"in zero-thrust failsafe")
    ts = run / "timeseries.csv"
    print(f"  timeseries rows: {sum(1 for _ in open(ts)) - 1 if ts.exists() else 0}")
    if not check_finite:
        return 0
    bad = []
    for t, cols in (("thruster_command", [f"u{i}" for i in range(1, 9)]),
                    ("thruster_status", [f"applied{i}" for i in range(1, 9)])):
        for r in rows(run / "topics" / f"{t}.csv"):
            if not all(math.isfinite(float(r[c])) for c in cols):
                bad.append(f"{t} seq {r['seq']}")
    if bad:
        print(f"  non-finite thrust recorded: {', '.join(bad[:5])} ({len(bad)} samples)")
    if m.get("valid", True) is not True:
        print(f"  metrics.json is not valid: {m.get('failure')}")
    return 1 if bad or m.get("valid", True) is not True else 0


if __name__ == "__main__":
    sys.exit(main())
