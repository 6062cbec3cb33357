#!/usr/bin/env python3
"""Figures of a stack run split over two hosts, from its recorded topics (topics/*.csv), the plant's
log and what a reader on the plant's host saw. Prints each figure as `name value` and exits 1 when a
bound given on the command line is broken (fault_figures.py's conventions, whose helpers it uses).

  multihost_figures.py RUN link-pull PULL_NS BACK_NS --status FILE [--bound NAME=VALUE ...]
  multihost_figures.py RUN clock-skew [--bound NAME=VALUE ...]

link-pull: the link was down from PULL_NS to BACK_NS (CLOCK_REALTIME ns); FILE is what status_probe
printed on the plant's host across the pull.
clock-skew: one host's clock was off; the alarm the monitor raised, from the recorded health topic.
"""
import argparse
import json
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "tests", "reliability"))
from fault_figures import band_back_after, first, max_abs_eta_err, rows  # noqa: E402

# The alarm names and their bit order are the IDL layer's (kAlarmNames): read, never copied.
ALARM_HEADER = os.path.join(REPO, "idl", "include", "auv", "dds", "conversion.hpp")


def alarm_bit(name):
    """The HealthAlarm bit of that name; None (said on stderr) when the stack has no such alarm."""
    text = open(ALARM_HEADER).read()
    m = re.search(r"kAlarmNames\[[^\]]*\]\s*=\s*\{([^}]*)\}", text)
    names = re.findall(r'"([^"]*)"', m.group(1)) if m else []
    if name not in names:
        print("%s: no HealthAlarm named '%s' in kAlarmNames (%s)" % (ALARM_HEADER, name, ", ".join(names)), file=sys.stderr)
        return None
    return 1 << names.index(name)


def sim_time_at(states, wall_ns):
    """The plant's simulated time at a wall-clock instant: its last recorded state before it, run on."""
    before = [r for r in states if int(r["stamp_ns"]) <= wall_ns]
    if not before:
        return None
    return float(before[-1]["t"]) + (wall_ns - int(before[-1]["stamp_ns"])) * 1e-9


def plant_log_events(run):
    """(sim time, what) of the plant's failsafe transitions, from its log."""
    events = []
    for line in open(os.path.join(run, "logs", "plant.log"), errors="replace"):
        m = re.search(r"commands stale for more than [0-9.]+ s at t = ([0-9.]+) s: zero thrust", line)
        if m:
            events.append((float(m.group(1)), "failsafe"))
        m = re.search(r"commands arriving at t = ([0-9.]+) s: failsafe cleared", line)
        if m:
            events.append((float(m.group(1)), "cleared"))
    return events


def host_b_status(path):
    """(t, failsafe, max |applied|) of each ThrusterStatus line status_probe printed."""
    out = []
    for line in open(path, errors="replace"):
        m = re.match(r"t=([-+0-9.eE]+) failsafe=([01]) applied_max=([-+0-9.eE]+)$", line.strip())
        if m:
            out.append((float(m.group(1)), m.group(2) == "1", float(m.group(3))))
    return out


def link_pull(args, fig):
    run, k, e = args.run, args.pull_ns, args.back_ns
    states = rows(run, "vehicle_state")
    health = rows(run, "health_status")
    commands = rows(run, "thruster_command")
    cs = rows(run, "controller_status")
    t_pull = sim_time_at(states, k)
    fig["pull_sim_time_s"] = t_pull
    fig["link_down_s"] = (e - k) * 1e-9
    t_back = t_pull + (e - k) * 1e-9 if t_pull is not None else None
    before = [r for r in cs if t_pull is not None and t_pull - 3 <= float(r["t"]) <= t_pull]
    fig["max_pose_error_before_pull"] = max((max_abs_eta_err(r) for r in before), default=None)

    # The plant, alone on its host: its failsafe (log) and its ThrusterStatus (read on its host).
    events = plant_log_events(run)
    trip = first(events, lambda ev: ev[1] == "failsafe" and t_pull is not None and ev[0] >= t_pull)
    fig["plant_failsafe_after_pull_s"] = trip[0] - t_pull if trip else None
    cleared = first(events, lambda ev: ev[1] == "cleared" and trip is not None and ev[0] > trip[0])
    fig["plant_commands_applied_again_after_link_s"] = cleared[0] - t_back if cleared else None
    # Judged from the trip on: the first command timeout's worth of the pull still applies commands.
    status = host_b_status(args.status)
    during = [s for s in status if trip is not None and trip[0] <= s[0] < t_back]
    zeroed = [s for s in during if s[1]]
    fig["host_b_status_samples_during_pull"] = len(during)
    fig["host_b_failsafe_samples_during_pull"] = len(zeroed)
    fig["host_b_failsafe_applied_max_n"] = max((s[2] for s in zeroed), default=None)
    fig["host_b_failsafe_share_during_pull"] = len(zeroed) / len(during) if during else None

    # The monitor, on the other host: plant-lost on the health topic, then the plant back.
    lost_bit = alarm_bit("plant-lost") or 0
    lost = first(health, lambda r: int(r["stamp_ns"]) > k and r["plant_alive"] == "0" and int(r["alarms"]) & lost_bit)
    fig["monitor_plant_lost_after_s"] = (int(lost["stamp_ns"]) - k) * 1e-9 if lost else None
    alive = first(health, lambda r: int(r["stamp_ns"]) > e and r["plant_alive"] == "1")
    fig["monitor_plant_alive_after_link_s"] = (int(alive["stamp_ns"]) - e) * 1e-9 if alive else None

    # Control resumed: the first command answering a state the plant wrote after the link came back.
    new_states = {r["seq"] for r in states if int(r["stamp_ns"]) > e}
    ok = first(commands, lambda r: int(r["stamp_ns"]) > e and r["status"] == "ok" and r["state_seq"] in new_states)
    fig["control_resumed_after_link_s"] = (int(ok["stamp_ns"]) - e) * 1e-9 if ok else None
    back = band_back_after(cs, t_back, 0.01) if t_back is not None else None
    fig["pose_band_back_after_link_s"] = back - t_back if back is not None else None
    fig["max_pose_error_after_pull"] = max((max_abs_eta_err(r) for r in cs if t_pull is not None and float(r["t"]) > t_pull),
                                           default=None)


def clock_skew(args, fig):
    health = rows(args.run, "health_status")
    bit = alarm_bit("clock-skew")
    raised = [r for r in health if bit is not None and int(r["alarms"]) & bit]
    fig["health_samples"] = len(health)
    fig["health_samples_with_clock_skew"] = len(raised)
    fig["clock_skew_alarm_recorded"] = int(bool(raised))
    if raised:
        fig["clock_skew_message"] = raised[0]["message"]
    cs = rows(args.run, "controller_status")
    fig["stale_rejected_at_end"] = int(cs[-1]["stale_rejected"]) if cs else None
    fig["controller_failsafe_samples"] = sum(r["zero_thrust_failsafe"] == "1" for r in cs)
    path = os.path.join(args.run, "metrics.json")
    m = json.load(open(path)) if os.path.exists(path) else {}
    fig["settle_time_s"] = m.get("settle_time_s")
    fig["hold_until_s"] = m.get("hold_until_s")
    fig["rms_position_error_m"] = m.get("rms_position_error_m")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    sub = ap.add_subparsers(dest="kind", required=True)
    lp = sub.add_parser("link-pull")
    lp.add_argument("pull_ns", type=int)
    lp.add_argument("back_ns", type=int)
    lp.add_argument("--status", required=True, help="status_probe's output on the plant's host")
    sub.add_parser("clock-skew")
    for p in sub.choices.values():
        p.add_argument("--bound", action="append", default=[], help="NAME=VALUE: fail when figure NAME exceeds VALUE")
        p.add_argument("--at-least", action="append", default=[], help="NAME=VALUE: fail when figure NAME is below VALUE")
    args = ap.parse_args()
    fig = {}
    (link_pull if args.kind == "link-pull" else clock_skew)(args, fig)
    for name, v in fig.items():
        print("%s %s" % (name, "null" if v is None else ("%.4f" % v if isinstance(v, float) else v)))
    failed = False
    for b, above in [(b, False) for b in args.bound] + [(b, True) for b in args.at_least]:
        name, limit = b.split("=", 1)
        limit = fig[limit] if limit in fig else float(limit)
        v = fig.get(name)
        if v is None or (v < limit if above else v > limit):
            print("BOUND BROKEN %s = %s %s %s" % (name, v, "<" if above else ">", limit))
            failed = True
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
