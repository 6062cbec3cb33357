#!/usr/bin/env python3
"""Checks of bridge_same_controller's board phase: the controller executable is the emulator run's,
every frame reached the (fake) thruster board well formed, the bridge published what the board
measured (RPM, current, alive flags, the fault code of thruster 3) and a thrust estimated from the
RPM through the calibration, never ground truth, and Ê estimated from it; unplugging the board was reported (failsafe,
neutral, no thruster alive) and control resumed after the replug.

    check_board_run.py EMULATOR_RUN BOARD_RUN BOARD_SUMMARY_JSON CALIBRATION
"""
import csv
import json
import statistics
import sys

from check_bridge_run import K, binaries, check  # one check() and one binaries.txt reader for both phases
import check_bridge_run

FAULTED = 3          # --fault-thruster of the fake board
FAULT_CODE = 7       # --fault-code


def cells(row, prefix):
    return [row[f"{prefix}{i}"] for i in range(1, K + 1)]


def known(row, prefix):
    return all(c not in ("", "nan") for c in cells(row, prefix))


def main():
    emu, run, summary_path = sys.argv[1], sys.argv[2], sys.argv[3]
    be, bb = binaries(emu), binaries(run)
    check("the board run's controller is the emulator run's file", be["controller"][0] == bb["controller"][0])
    check("the board run's controller has the emulator run's sha256", be["controller"][1] == bb["controller"][1],
          bb["controller"][1][:16])
    check("no plant in the board run", "plant" not in bb and "bridge" in bb)

    summary = json.load(open(summary_path))
    check("the board checked many frames", summary["frames_checked"] > 300, f"{summary['frames_checked']} frames")
    check("no frame the board checked was malformed", summary["errors"] == 0, json.dumps(summary.get("error_kinds")))
    check("the board was unplugged once and plugged in again", summary.get("unplugs", 0) == 1,
          f"unplugs {summary.get('unplugs')}")

    rows = list(csv.DictReader(open(f"{run}/topics/thruster_status.csv")))
    check("thruster status was recorded", len(rows) > 300, f"{len(rows)} rows")
    check("no ground truth from a bridge: applied and effectiveness are always empty",
          all(all(c in ("", "nan") for c in cells(r, "applied") + cells(r, "e")) for r in rows))
    running = [r for r in rows if r["device_state"] == "running"]
    check("the bridge ran the board", len(running) > 300, f"{len(running)} running rows")
    measured = [r for r in running if known(r, "rpm") and known(r, "current") and known(r, "thruster_alive")]
    check("running, the board's RPM, current and alive flags are published", len(measured) >= 0.95 * len(running),
          f"{len(measured)} of {len(running)}")
    check("thruster 3's fault code and its not-alive flag come through, the others are alive and fault-free",
          all(r[f"fault_code{FAULTED}"] == str(FAULT_CODE) and r[f"thruster_alive{FAULTED}"] == "0" and
              all(r[f"thruster_alive{i}"] == "1" and r[f"fault_code{i}"] == "0" for i in range(1, K + 1) if i != FAULTED)
              for r in measured))
    # The thrust estimate is the RPM through the calibration: it follows what was commanded, to the
    # whole-µs width and int16 RPM quantisation, except where the slew limit or the curve's end holds it.
    errs = []
    for r in measured:
        if not known(r, "thrust"):
            continue
        for i in range(1, K + 1):
            c, t = float(r[f"commanded{i}"]), float(r[f"thrust{i}"])
            if abs(c) < 35.0:
                errs.append(abs(t - c))
    med = statistics.median(errs) if errs else float("inf")
    check("the thrust estimated from RPM follows the commanded thrust (median |error| < 0.5 N)", med < 0.5,
          f"median {med:.3f} N over {len(errs)} values")

    # Ê, the active allocation's telemetry estimator (the monitor runs the same one), works from what
    # the bridge publishes: the faulted thruster, whose board reports it not spinning, is seen lost.
    health = [r for r in csv.DictReader(open(f"{run}/topics/health_status.csv")) if r["e_hat1"] not in ("", "nan")]
    check("the monitor estimated Ê from the bridge's telemetry", len(health) > 10, f"{len(health)} samples")
    if health:
        e = [float(health[-1][f"e_hat{i}"]) for i in range(1, K + 1)]
        others = statistics.median(e[i] for i in range(K) if i != FAULTED - 1)
        check("Ê sees thruster 3 lost (< 0.1) and the others working (median > 0.9)",
              e[FAULTED - 1] < 0.1 and others > 0.9, " ".join(f"{x:.2f}" for x in e))

    # The intruding navigation sources were refused and counted (ControllerStatus.source_rejected).
    cs = list(csv.DictReader(open(f"{run}/topics/controller_status.csv")))
    rejected = int(cs[-1]["source_rejected"]) if cs else 0
    check("the controller counted the refused states of the intruding sources", rejected > 0, f"{rejected} refused")

    # The unplug: failsafe (device lost), neutral (nothing commanded), no thruster alive; then running again.
    states = [r["device_state"] for r in rows]
    lost = [i for i, r in enumerate(rows) if r["device_state"] == "failsafe" and r["failsafe"] == "1" and
            all(r[f"thruster_alive{j}"] == "0" for j in range(1, K + 1))]
    check("the unplugged board was reported: failsafe with no thruster alive", len(lost) > 0, f"{len(lost)} rows")
    check("nothing is commanded while the board is lost",
          all(all(float(c) == 0.0 for c in cells(rows[i], "commanded")) for i in lost))
    if lost:
        t0, t1 = float(rows[lost[0]]["t"]), float(rows[lost[-1]]["t"])
        check("the loss lasts about the unplug's 1 s", 0.6 <= t1 - t0 <= 2.5, f"{t1 - t0:.2f} s")
        check("control resumed after the replug", "running" in states[lost[-1]:])
    sys.exit(1 if check_bridge_run.failures else 0)


if __name__ == "__main__":
    main()
