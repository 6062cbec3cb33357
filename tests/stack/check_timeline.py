#!/usr/bin/python3
"""Checks from a stack run folder's recorded data that the fault timeline was whole everywhere:
   check_timeline.py RUN_DIR EVENTS
- the resolved config.yaml has EVENTS fault events (the scenario's timeline);
- topics/fault_command.csv (every FaultCommand the recorder saw) holds EVENTS distinct event ids,
  each announcing timeline_size EVENTS, each the config's event (thruster, kind, start);
- topics/thruster_status.csv (what the plant applied): before the first onset every thruster is at
  E = 1; in the last row every thruster an effectiveness or dead event has started on is below 1 and
  every other thruster is at 1. A plant missing an event would leave that thruster at 1.
Prints what it found; exits 1 on the first mismatch."""
import csv
import sys

import yaml

THRUSTERS = 8


def fail(msg):
    print("  timeline:", msg)
    sys.exit(1)


def thrusters_of(t):
    return list(range(1, THRUSTERS + 1)) if t in ("all", 0, "0") else [int(t)]


def main():
    run, want = sys.argv[1], int(sys.argv[2])
    events = yaml.safe_load(open(f"{run}/config.yaml")).get("faults") or []
    if len(events) != want:
        fail(f"config.yaml has {len(events)} fault events, expected {want}")
    rows = list(csv.DictReader(open(f"{run}/topics/fault_command.csv")))
    ids = sorted({int(r["event_id"]) for r in rows})
    sizes = {int(r["timeline_size"]) for r in rows}
    print(f"  timeline: config {len(events)} events; recorded event ids {ids}, timeline_size {sorted(sizes)}")
    if len(ids) != want or sizes != {want}:
        fail(f"recorded {len(ids)} events with timeline_size {sorted(sizes)}, expected {want}")
    recorded = sorted((str(r["thruster"]), r["kind"], float(r["start_s"])) for r in rows)
    configured = sorted((str(e["thruster"]) if e["thruster"] != "all" else "0", e["kind"], float(e["start_s"]))
                        for e in events)
    if recorded != configured:
        fail(f"recorded events {recorded} are not the config's {configured}")
    status = list(csv.DictReader(open(f"{run}/topics/thruster_status.csv")))
    if not status:
        fail("no ThrusterStatus recorded")
    first = min(float(e["start_s"]) for e in events) if events else float("inf")
    before = [r for r in status if float(r["t"]) < first]
    if any(float(r[f"e{i}"]) != 1.0 for r in before for i in range(1, THRUSTERS + 1)):
        fail(f"a thruster is below E = 1 before the first onset ({first} s)")
    last = status[-1]
    t_end = float(last["t"])
    hit = {i for e in events if e["kind"] in ("effectiveness", "dead") and float(e["start_s"]) < t_end
           for i in thrusters_of(e["thruster"])}
    e_end = {i: float(last[f"e{i}"]) for i in range(1, THRUSTERS + 1)}
    print(f"  timeline: plant's E at t = {t_end:g} s: " + " ".join(f"e{i}={v:g}" for i, v in e_end.items()))
    for i, v in e_end.items():
        if (i in hit) != (v < 1.0):
            fail(f"thruster {i}: E = {v:g} at the end, but it is {'' if i in hit else 'not '}in a started event")
    return 0


if __name__ == "__main__":
    sys.exit(main())
