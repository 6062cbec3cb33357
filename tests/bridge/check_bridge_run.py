#!/usr/bin/env python3
"""Checks of bridge_same_controller: the bridge run used the emulator run's controller executable,
the bridge went disarmed -> armed -> running only by request, its ThrusterStatus carries commanded
thrust and no ground truth, the controller's commands reached the mock device as the calibration's
widths, and the scripted silence of the device was reported with the outputs neutral.

    check_bridge_run.py EMULATOR_RUN BRIDGE_RUN
"""
import csv
import math
import re
import sys

K = 8
UNCONFIGURED, DISARMED, ARMED, RUNNING, FAILSAFE = range(5)
STATE_NAMES = ["unconfigured", "disarmed", "armed", "running", "failsafe"]
failures = 0


def check(what, ok, detail=""):
    global failures
    print(("PASS " if ok else "FAIL ") + what + (f" ({detail})" if detail else ""))
    if not ok:
        failures += 1


def binaries(run):
    out = {}
    for line in open(f"{run}/binaries.txt"):
        name, path, sha, size = line.split()
        out[name] = (path, sha, size)
    return out


def state_of(cell):
    """device_state as the recorder writes it: a name or its number."""
    return int(cell) if cell.isdigit() else STATE_NAMES.index(cell)


def vec(row, prefix):
    return [float(row[f"{prefix}{i}"]) for i in range(1, K + 1)]


def valid(row, name, prefix):
    """True when the recorded sample carried this optional field (a *_valid column, or numbers in its cells)."""
    if name in row:
        return row[name] in ("1", "true", "True")
    return all(row[f"{prefix}{i}"] not in ("", "nan") for i in range(1, K + 1))


def main():
    emu, br = sys.argv[1], sys.argv[2]
    # 1. The very same controller executable: same file, same hash.
    be, bb = binaries(emu), binaries(br)
    check("the controller of both runs is the same file", be["controller"][0] == bb["controller"][0],
          f"{be['controller'][0]} vs {bb['controller'][0]}")
    check("the controller of both runs has the same sha256", be["controller"][1] == bb["controller"][1],
          f"{be['controller'][1][:16]}… vs {bb['controller'][1][:16]}…")
    check("the emulator run ran a plant and no bridge", "plant" in be and "bridge" not in be)
    check("the bridge run ran a bridge and a replay and no plant", "bridge" in bb and "nav" in bb and "plant" not in bb)

    # 2. The lifecycle, from the bridge's log: disarmed -> armed (by request) -> running.
    log = open(f"{br}/logs/bridge.log").read()
    transitions = re.findall(r"\] (\w+) → (\w+): (.*)", log)
    seq = [(a, b) for a, b, _ in transitions]
    print("  transitions: " + ", ".join(f"{a}→{b}" for a, b in seq))
    check("the first transitions are unconfigured→disarmed, disarmed→armed, armed→running",
          seq[:3] == [("unconfigured", "disarmed"), ("disarmed", "armed"), ("armed", "running")])
    arm_reason = next((r for a, b, r in transitions if b == "armed"), "")
    check("it armed on launch.sh's request", "arm requested by launch.sh" in arm_reason, arm_reason)
    check("the silent device tripped the failsafe", ("running", "failsafe") in seq and
          any("device not alive" in r for a, b, r in transitions if b == "failsafe"))
    check("it ran again once the device answered", seq.count(("failsafe", "running")) >= 1)
    check("it disarmed at the end", seq[-1][1] == "disarmed")

    # 3. ThrusterStatus: commanded thrust, no ground truth, the device's own view.
    rows = list(csv.DictReader(open(f"{br}/topics/thruster_status.csv")))
    check("ThrusterStatus was recorded", len(rows) > 100, f"{len(rows)} rows")
    states = [state_of(r["device_state"]) for r in rows]
    seen = []
    for s in states:
        if not seen or seen[-1] != s:
            seen.append(s)
    print("  recorded states: " + " ".join(STATE_NAMES[s] for s in seen))
    check("the recorded states go disarmed → armed → running", [s for s in seen if s != FAILSAFE][:3] ==
          [DISARMED, ARMED, RUNNING] or seen[:3] == [DISARMED, ARMED, RUNNING])
    commands = list(csv.DictReader(open(f"{br}/topics/thruster_command.csv")))
    first_armed = next((int(r["stamp_ns"]) for r, s in zip(rows, states) if s == ARMED), None)
    early = sum(1 for c in commands if first_armed is not None and int(c["stamp_ns"]) < first_armed)
    # Whether commands beat the arm request depends on start-up order; the unit tests make them arrive.
    print(f"  {early} commands were sent before the arm request took effect")
    check("it was disarmed first, and armed only by the request", states[0] == DISARMED and ARMED in states and
          all(s in (UNCONFIGURED, DISARMED) for s in states[:states.index(ARMED)]))
    check("no applied thrust (ground truth) in any bridge sample", not any(valid(r, "applied_valid", "applied") for r in rows))
    check("no effectiveness (ground truth) in any bridge sample",
          not any(valid(r, "effectiveness_valid", "e") for r in rows))
    not_running = [r for r, s in zip(rows, states) if s != RUNNING]
    check("commanded thrust is zero unless running", all(max(abs(x) for x in vec(r, "commanded")) == 0.0 for r in not_running))

    # 4. The controller's commands reached the device as the calibration's widths: every running
    # sample's commanded thrust is one the controller sent, and the thrust the mock reports back
    # (its output width through the calibration) is that thrust wherever the curve reaches it.
    sent = {tuple(vec(r, "u")) for r in commands}
    running = [r for r, s in zip(rows, states) if s == RUNNING]
    check("the bridge ran for a while", len(running) > 300, f"{len(running)} running samples")
    check("every running sample's commanded thrust is a command the controller sent",
          all(tuple(vec(r, "commanded")) in sent for r in running))
    check("every running sample has the device's thrust", all(valid(r, "thrust_valid", "thrust") for r in running))
    fwd = max(max(vec(r, "thrust")) for r in running)
    rev = min(min(vec(r, "thrust")) for r in running)
    exact = within = beyond = off = 0
    worst = 0.0
    for r in running:
        for c, t in zip(vec(r, "commanded"), vec(r, "thrust")):
            if rev < c < fwd:
                within += 1
                if abs(c - t) <= 1e-6:
                    exact += 1
                else:
                    worst = max(worst, abs(c - t))
            elif (c >= fwd and t == fwd) or (c <= rev and t == rev):
                beyond += 1
            else:
                off += 1
    print(f"  thrust vs command: {exact} of {within} within the curve equal to 1e-6 (worst other {worst:.3g} N), "
          f"{beyond} beyond it at the curve's end ({rev:.2f} .. {fwd:.2f} N), {off} neither")
    check("thrust within the curve comes back as commanded (the slew limit aside)", within > 0 and exact >= 0.9 * within)

    # 5. Every failsafe sample: neutral (nothing commanded), reported. The silent device's samples
    # (the device says no thruster answers) also carry no measured thrust, for the scripted 2 s.
    # Other failsafe samples are stale commands (this VM's stalls of the realtime controller).
    fs = [r for r, s in zip(rows, states) if s == FAILSAFE]
    check("failsafe samples say failsafe", len(fs) > 0 and all(r["failsafe"] in ("1", "true") for r in fs))
    check("failsafe samples: nothing commanded (neutral)", all(max(abs(x) for x in vec(r, "commanded")) == 0.0 for r in fs))
    dead = [r for r in rows if valid(r, "alive_valid", "thruster_alive") and
            all(r[f"thruster_alive{i}"] in ("0", "false") for i in range(1, K + 1))]
    check("the silence was recorded", len(dead) > 10, f"{len(dead)} samples with no thruster alive")
    check("while silent the bridge is in failsafe", all(state_of(r["device_state"]) == FAILSAFE for r in dead))
    check("while silent no thrust is measured", not any(valid(r, "thrust_valid", "thrust") for r in dead))
    check("while alive every thruster is reported alive", all(
        all(r[f"thruster_alive{i}"] in ("1", "true") for i in range(1, K + 1)) for r in rows if r not in dead))
    secs = (float(dead[-1]["t"]) - float(dead[0]["t"])) if dead else 0.0
    check("the silence lasted the scripted 2 s", 1.8 <= secs <= 2.3, f"{secs:.3f} s of navigation time")

    # 6. The navigation source: the emulator run's states, at their recorded times, with its id and its own seq.
    emu_rows = {r["t"]: r for r in csv.DictReader(open(f"{emu}/timeseries.csv"))}
    nav = list(csv.DictReader(open(f"{br}/topics/vehicle_state.csv")))
    cols = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
    check("the replayed states are the emulator run's, value for value",
          len(nav) > 500 and all(r["t"] in emu_rows and all(r[c] == emu_rows[r["t"]][c] for c in cols) for r in nav),
          f"{len(nav)} states")
    check("they carry the navigation source's id (stack.state_source_id = 1)", all(r["source_id"] == "1" for r in nav))
    seqs = [int(r["seq"]) for r in nav]
    # Best-effort in realtime: the writer sees the recorder matched before the recorder's side has
    # matched the writer, so the first tens of ms of samples may never reach it (seen: seq 17 first).
    check("their seq counts by one from the start (the recorder may join up to 0.5 s late)", seqs[0] <= 50 and
          all(b == a + 1 for a, b in zip(seqs, seqs[1:])), f"first {seqs[0]}")
    span_t = float(nav[-1]["t"]) - float(nav[0]["t"])
    span_wall = (int(nav[-1]["stamp_ns"]) - int(nav[0]["stamp_ns"])) * 1e-9
    check("they were published in real time", abs(span_wall - span_t) <= 0.05 * span_t,
          f"{span_t:.2f} s of track in {span_wall:.2f} s")

    print(f"{failures} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
