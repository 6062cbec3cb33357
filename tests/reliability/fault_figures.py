#!/usr/bin/env python3
"""Figures of a process fault, measured from a stack's recorded topics (topics/*.csv) and the wall
time of the fault. Prints each figure on one line as `name value` (for the test's log and for
docs/reliability.md) and exits 1 when a bound given on the command line is broken.

  fault_figures.py RUN_DIR KIND FAULT_NS [END_NS] [--bound NAME=VALUE|FIGURE ...]

KIND: controller-kill | controller-stop | plant-kill. FAULT_NS: CLOCK_REALTIME ns of the fault
(kill or SIGSTOP); END_NS: of its end (SIGCONT), where there is one.
"""
import argparse
import csv
import os
import re
import sys


def rows(run, topic):
    path = os.path.join(run, "topics", topic + ".csv")
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def config_value(config, section_name, key):
    """A scalar key of a section of the run's resolved stack-config.yaml (which holds every key)."""
    section = None
    for line in open(config):
        if not line.startswith(" ") and line.rstrip().endswith(":"):
            section = line.strip()[:-1]
        elif section == section_name and line.strip().startswith(key + ":"):
            return float(line.split(":", 1)[1].split("#")[0])
    sys.exit("%s: no %s.%s" % (config, section_name, key))


def first(items, pred):
    return next((x for x in items if pred(x)), None)


def wake_late_s(status, z, window=100):
    """How late the plant woke for the step of status row z (s). Its steps are due at start + t on its monotonic
    clock, so stamp − t is that start plus each step's lateness; its least over the rows of the last second
    (every state period's, at 100 Hz) is the start."""
    i = status.index(z)
    offsets = [int(r["stamp_ns"]) - round(float(r["t"]) * 1e9) for r in status[max(0, i - window):i + 1]]
    return (offsets[-1] - min(offsets)) * 1e-9


def trip_command_age_s(run):
    """The newest command's age (s) at the plant's first failsafe trip, from its log; None if it logged none."""
    try:
        with open(os.path.join(run, "logs", "plant.log"), encoding="utf-8", errors="replace") as f:
            for line in f:
                m = re.search(r"zero thrust \(failsafe; the newest command was taken ([0-9.]+) ms before", line)
                if m:
                    return float(m.group(1)) * 1e-3
    except OSError:
        pass
    return None


def max_abs_eta_err(r):
    return max(abs(float(r["eta_err%d" % i])) for i in range(1, 7))


def band_back_after(cs, t_from, band):
    """Simulated time after t_from from which every |η̃ᵢ| stays within band to the end; None if never."""
    after = [r for r in cs if float(r["t"]) > t_from and r["zero_thrust_failsafe"] == "0"]
    if not after:
        return None
    last_out = None
    for r in after:
        if max_abs_eta_err(r) > band:
            last_out = float(r["t"])
    if last_out is None:
        return float(after[0]["t"])
    tail = [float(r["t"]) for r in after if float(r["t"]) > last_out]
    return tail[0] if tail else None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("kind", choices=["controller-kill", "controller-stop", "plant-kill"])
    ap.add_argument("fault_ns", type=int)
    ap.add_argument("end_ns", type=int, nargs="?")
    ap.add_argument("--bound", action="append", default=[], help="NAME=VALUE: fail when figure NAME exceeds VALUE")
    args = ap.parse_args()
    k = args.fault_ns
    config = os.path.join(args.run, "stack-config.yaml")
    timeout_s = config_value(config, "stack", "command_timeout_s")
    max_age_s = config_value(config, "stack", "state_max_age_s")
    plant_hz = config_value(config, "rates", "plant_hz")
    fig = {}

    states = rows(args.run, "vehicle_state")
    status = rows(args.run, "thruster_status")
    health = rows(args.run, "health_status")
    commands = rows(args.run, "thruster_command")
    cs = rows(args.run, "controller_status")
    before = [r for r in states if int(r["stamp_ns"]) <= k]
    fig["fault_sim_time_s"] = float(before[-1]["t"]) if before else None

    if args.kind in ("controller-kill", "controller-stop"):
        z = first(status, lambda r: int(r["stamp_ns"]) > k and r["failsafe"] == "1")
        fig["zero_thrust_latency_s"] = (int(z["stamp_ns"]) - k) * 1e-9 if z else None
        # Judged at the step's due time: a VM that wakes the plant 10 µs late is the kernel's jitter (cyclictest's
        # floor, bench/), not a later failsafe.
        fig["plant_wake_late_s"] = wake_late_s(status, z) if z else None
        fig["zero_thrust_step_due_s"] = (fig["zero_thrust_latency_s"] - fig["plant_wake_late_s"]) if z else None
        if z:
            fig["zero_thrust_applied_max_n"] = max(abs(float(z["applied%d" % i])) for i in range(1, 9))
        lost = first(health, lambda r: int(r["stamp_ns"]) > k and r["controller_alive"] == "0")
        fig["controller_lost_latency_s"] = (int(lost["stamp_ns"]) - k) * 1e-9 if lost else None
        fig["command_timeout_s"] = timeout_s
        fig["zero_thrust_bound_s"] = timeout_s + 1.0 / plant_hz  # the bound: timeout plus one plant period
        # The plant judges the timeout from the newest command it took, which its log gives at the trip. A command
        # sent just before the kill is still delivered after it: from the kill, the step is due that much later.
        age = trip_command_age_s(args.run)
        fig["zero_thrust_command_age_s"] = age
        fig["last_command_taken_after_kill_s"] = (fig["zero_thrust_step_due_s"] - age
                                                  if z and age is not None else None)
    if args.kind == "controller-kill":
        back = band_back_after(cs, fig["fault_sim_time_s"], 0.01)
        fig["pose_band_back_after_s"] = back - fig["fault_sim_time_s"] if back is not None else None
        resumed = first(commands, lambda r: int(r["stamp_ns"]) > k and r["status"] == "ok")
        fig["commands_resumed_after_s"] = (int(resumed["stamp_ns"]) - k) * 1e-9 if resumed else None
    if args.kind == "controller-stop":
        end = args.end_ns
        during = [r for r in status if k < int(r["stamp_ns"]) < end]
        fig["thrust_zeroed_while_hung"] = int(any(r["failsafe"] == "1" for r in during))
        back = first(health, lambda r: int(r["stamp_ns"]) > end and r["controller_alive"] == "1")
        fig["controller_alive_again_after_s"] = (int(back["stamp_ns"]) - end) * 1e-9 if back else None
        # After SIGCONT every command must answer a state that was fresh when the command left.
        state_stamp = {r["seq"]: int(r["stamp_ns"]) for r in states}
        after = [r for r in commands if int(r["stamp_ns"]) > end and r["status"] == "ok"]
        ages = [(int(r["stamp_ns"]) - state_stamp[r["state_seq"]]) * 1e-9 for r in after if r["state_seq"] in state_stamp]
        fig["commands_after_resume"] = len(after)
        fig["stale_commands_after_resume"] = sum(a > max_age_s for a in ages)
        fig["oldest_state_answered_after_resume_s"] = max(ages) if ages else None
        resumed = first(after, lambda r: True)
        fig["commands_resumed_after_s"] = (int(resumed["stamp_ns"]) - end) * 1e-9 if resumed else None
    if args.kind == "plant-kill":
        zero = first(commands, lambda r: int(r["stamp_ns"]) > k and r["status"] == "no-fresh-state")
        fig["controller_zero_latency_s"] = (int(zero["stamp_ns"]) - k) * 1e-9 if zero else None
        if zero:
            fig["controller_zero_max_n"] = max(abs(float(zero["u%d" % i])) for i in range(1, 9))
        lost = first(health, lambda r: int(r["stamp_ns"]) > k and r["plant_alive"] == "0")
        fig["plant_lost_latency_s"] = (int(lost["stamp_ns"]) - k) * 1e-9 if lost else None
        # The new plant is a new writer whose sequence starts at 1 again: its first recorded state is
        # the first one after the kill numbered below the old plant's last. Not "seq 1" itself: the
        # state topic is best-effort in realtime, and a sample written before the monitor's reader
        # has matched the new writer is not recorded.
        old_last = int(before[-1]["seq"]) if before else 0
        restart = first([r for r in states if int(r["stamp_ns"]) > k], lambda r: int(r["seq"]) < old_last)
        fig["new_plant_first_state_after_s"] = (int(restart["stamp_ns"]) - k) * 1e-9 if restart else None
        if restart:
            new_seqs = {r["seq"] for r in states if int(r["stamp_ns"]) >= int(restart["stamp_ns"])}
            ok = first(commands, lambda r: int(r["stamp_ns"]) > int(restart["stamp_ns"]) and r["status"] == "ok"
                       and r["state_seq"] in new_seqs)
            fig["commands_resumed_after_new_plant_s"] = (
                (int(ok["stamp_ns"]) - int(restart["stamp_ns"])) * 1e-9 if ok else None)

    for name, v in fig.items():
        print("%s %s" % (name, "null" if v is None else ("%.4f" % v if isinstance(v, float) else v)))
    failed = False
    for b in args.bound:
        name, limit = b.split("=", 1)
        limit = fig[limit] if limit in fig else float(limit)  # a bound may name another figure
        v = fig.get(name)
        if v is None or v > limit:
            print("BOUND BROKEN %s = %s > %s" % (name, v, limit))
            failed = True
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
