#!/usr/bin/env python3
"""bench/run.sh's last step: reads the raw outputs in its work folder and writes results.json
(exactly issue 10's keys; null where a measurement failed or its tool is missing) and results.md
(machine, every figure beside its target and floor, what limits it, the profiles, memory)."""
import argparse
import datetime
import json
import os
import platform
import re
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rss  # noqa: E402  (bench/rss.py: the per-process memory table)

# Issue 10's keys, in its order: results.json holds exactly these.
KEYS = [
    "control_step_ns_median", "plant_step_ns_median", "control_step_heap_allocations",
    "loop_rtt_us_median", "loop_rtt_us_p99", "ddsperf_rtt_us_median", "ddsperf_rtt_us_p99",
    "rt_1khz_period_error_us_p50", "rt_1khz_period_error_us_p99", "rt_1khz_period_error_us_max",
    "rt_1khz_misses", "rt_1khz_loaded_misses",
    "cyclictest_us_p50", "cyclictest_us_p99", "cyclictest_us_max", "rt_states_answered_fraction",
    "lockstep_realtime_factor", "offline_realtime_factor",
    "max_vehicles_100hz_no_miss", "cpu_percent_per_vehicle_100hz", "max_rss_mb",
]


def read(path):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            return f.read()
    except OSError:
        return None


def read_json(path):
    text = read(path)
    if text is None:
        return None
    try:
        return json.loads(text)
    except ValueError:
        return None


def rnd(x, digits=2):
    return None if x is None else round(float(x), digits)


class Results:
    def __init__(self, work):
        self.work = work
        self.values = {k: None for k in KEYS}
        self.why = {}  # key -> why it is null
        self.notes = {}  # group -> reason, from run.sh's notes.txt
        for line in (read(os.path.join(work, "notes.txt")) or "").splitlines():
            if "\t" in line:
                group, reason = line.split("\t", 1)
                self.notes.setdefault(group, reason)
        self.extra = {}  # figures for results.md only

    def set(self, key, value, why_null):
        self.values[key] = value
        if value is None:
            self.why[key] = why_null

    def path(self, name):
        return os.path.join(self.work, name)


def steps(r):
    j = read_json(r.path("bench_core.json"))
    medians, single = {}, {}  # the median aggregate; a single repetition's value when there is none
    if j:
        for b in j.get("benchmarks", []):
            unit = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[b.get("time_unit", "ns")]
            if b.get("aggregate_name") == "median":
                medians[b["run_name"]] = b["real_time"] * unit
            elif b.get("run_type") == "iteration":
                single[b["run_name"]] = b["real_time"] * unit
        for name, t in single.items():
            medians.setdefault(name, t)
        r.extra["bench_context"] = j.get("context", {})
    why = r.notes.get("core", "bench_core wrote no median")
    r.set("control_step_ns_median", rnd(medians.get("BM_ControllerStep"), 1), why)
    r.set("plant_step_ns_median", rnd(medians.get("BM_PlantStep"), 1), why)
    r.extra["rk4_ns_median"] = medians.get("BM_Rk4Only")
    r.extra["fdi_update_ns_median"] = medians.get("BM_MotionFdiUpdate")
    a = read_json(r.path("step_allocations.json"))
    if a and a.get("counting"):
        r.set("control_step_heap_allocations", a["allocations"], "")
        r.extra["allocation_steps"] = a["steps"]
    else:
        r.set("control_step_heap_allocations", None,
              r.notes.get("allocations", "step_allocations did not count (built with AddressSanitizer?)"))


DDSPERF_LINE = re.compile(r"size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us "
                          r"99% ([\d.]+)us max ([\d.]+)us cnt (\d+)")


def ddsperf_intervals(text):
    """ddsperf ping's 1 s lines (size, mean, min, 50%, 90%, 99%, max, cnt); the first holds discovery:
    it is left out when there are more."""
    lines = [m.groups() for m in DDSPERF_LINE.finditer(text)]
    return lines[1:] if len(lines) > 1 else lines


def interval_mean(lines, i):
    """The count-weighted mean of field i over the intervals: the run's figure."""
    cnt = [int(x[7]) for x in lines]
    return sum(float(x[i]) * c for x, c in zip(lines, cnt)) / sum(cnt)


def round_trip(r):
    j = read_json(r.path("loop_rtt.json"))
    why = r.notes.get("loop_rtt", "loop_rtt wrote no figures")
    r.set("loop_rtt_us_median", rnd(j["rtt_us"]["p50"]) if j else None, why)
    r.set("loop_rtt_us_p99", rnd(j["rtt_us"]["p99"]) if j else None, why)
    r.extra["loop_rtt"] = j
    r.extra["loop_rtt_any_cpu"] = read_json(r.path("loop_rtt_any_cpu.json"))
    # ddsperf prints one line per second; the first holds discovery: leave it out when there are
    # more. The run's figure is the count-weighted mean of the intervals' quantiles.
    lines = ddsperf_intervals(read(r.path("ddsperf_ping.txt")) or "")
    w = ddsperf_intervals(read(r.path("ddsperf_ping_waitset.txt")) or "")
    if w:
        r.extra["ddsperf_waitset"] = {"p50": interval_mean(w, 3), "p99": interval_mean(w, 5)}
    why = r.notes.get("ddsperf", "ddsperf printed no round-trip line (did the pong match?)")
    if lines:
        r.set("ddsperf_rtt_us_median", rnd(interval_mean(lines, 3)), why)
        r.set("ddsperf_rtt_us_p99", rnd(interval_mean(lines, 5)), why)
        r.extra["ddsperf"] = {"intervals": len(lines), "roundtrips": sum(int(x[7]) for x in lines), "size": int(lines[0][0]),
                              "max_us": max(float(x[6]) for x in lines)}
    else:
        r.set("ddsperf_rtt_us_median", None, why)
        r.set("ddsperf_rtt_us_p99", None, why)


def parse_cyclictest(text):
    """cyclictest -h output: ([(µs, count)], max µs or None, overflows)."""
    hist = []
    for line in text.splitlines():
        m = re.match(r"^(\d+)\s+(\d+)", line)
        if m:
            hist.append((int(m.group(1)), int(m.group(2))))
    mx = re.search(r"# Max Latencies:\s+(\d+)", text)
    over = re.search(r"# Histogram Overflows:\s+(\d+)", text)
    return hist, int(mx.group(1)) if mx else None, int(over.group(1)) if over else 0


def cyclictest(r):
    # Loaded (stress-ng on every core): for results.md, beside the loaded controller run. A "miss" is
    # a wake-up later than one 1 ms period, as the controller counts its own.
    hist, mx, overflows = parse_cyclictest(read(r.path("cyclictest_loaded.txt")) or "")
    if hist:
        r.extra["cyclictest_loaded"] = {"samples": sum(c for _, c in hist) + overflows, "max": mx,
                                        "misses": sum(c for us, c in hist if us >= 1000) + overflows}
    text = read(r.path("cyclictest.txt")) or ""
    why = r.notes.get("cyclictest", "cyclictest printed no histogram")
    hist, mx, overflows = parse_cyclictest(text)
    total = sum(c for _, c in hist) + overflows
    if not hist or total == 0:
        for k in ("cyclictest_us_p50", "cyclictest_us_p99", "cyclictest_us_max"):
            r.set(k, None, why)
        return

    def quantile(q):
        want, seen = q * total, 0
        for us, c in hist:
            seen += c
            if seen >= want:
                return us
        return None  # in the overflow bin (beyond the histogram's range)

    over_why = "beyond the 10 000 µs histogram (overflow bin)"
    r.set("cyclictest_us_p50", quantile(0.5), over_why)
    r.set("cyclictest_us_p99", quantile(0.99), over_why)
    r.set("cyclictest_us_max", mx, why)
    r.extra["cyclictest"] = {"samples": total, "overflows": overflows,
                             "misses": sum(c for us, c in hist if us >= 1000) + overflows,
                             "fallback": (read(r.path("cyclictest.fallback")) or "").strip()}


def realtime(r):
    for load in ("unloaded", "loaded", "100hz"):
        j = read_json(r.path(f"rt_{load}.json"))
        why = r.notes.get(f"rt_{load}", f"auv-controller --timing-out wrote no {load} figures")
        if load == "unloaded":
            pe = (j or {}).get("period_error_us", {})
            r.set("rt_1khz_period_error_us_p50", pe.get("p50"), why)
            r.set("rt_1khz_period_error_us_p99", pe.get("p99"), why)
            r.set("rt_1khz_period_error_us_max", pe.get("max"), why)
            r.set("rt_1khz_misses", (j or {}).get("misses"), why)
        elif load == "100hz":  # the stack's own rate: the issue's 94 % was measured there
            r.set("rt_states_answered_fraction", (j or {}).get("states_answered_fraction"), why)
        else:
            r.set("rt_1khz_loaded_misses", (j or {}).get("misses"), why)
        r.extra[f"rt_{load}"] = j


def lockstep_offline(r):
    f = [float(x) for x in (read(r.path("lockstep_factors.txt")) or "").split()]
    r.set("lockstep_realtime_factor", rnd(statistics.median(f), 1) if f else None,
          r.notes.get("lockstep", "no lockstep run reported its factor"))
    r.extra["lockstep_factors"] = f
    r.extra["lockstep_any_cpu_factors"] = [float(x) for x in (read(r.path("lockstep_any_factors.txt")) or "").split()]
    cfg = read(r.path("offline1/config.yaml")) or ""
    m = re.search(r"^\s*duration_s:\s*([\d.]+)", cfg, re.M)
    duration = float(m.group(1)) if m else None
    wall = [int(x) * 1e-9 for x in (read(r.path("offline_wall_ns.txt")) or "").split()]
    why = r.notes.get("offline", "no offline run completed" if wall else "no offline run timed")
    if wall and duration:
        r.set("offline_realtime_factor", rnd(duration / statistics.median(wall), 0), why)
    else:
        r.set("offline_realtime_factor", None, why if wall else r.notes.get("offline", "no offline run timed"))
    r.extra["offline_wall_s"] = wall
    r.extra["duration_s"] = duration
    j = read_json(r.path("bench_offline.json"))
    bo, times = {}, {}
    for b in (j or {}).get("benchmarks", []):
        if "realtime_factor" in b:
            name = re.sub(r"/(process_time|real_time)", "", b["name"])  # the suffixes of the threaded runs
            bo[name] = b["realtime_factor"]
            if b.get("time_unit") == "ms":
                times[name] = {"wall_ms": b["real_time"], "cpu_ms": b["cpu_time"]}
    r.extra["bench_offline"] = bo
    r.extra["bench_offline_ms"] = times


def fleet(r):
    j = read_json(r.path("fleet.json"))
    why = r.notes.get("fleet", "bench/fleet.sh wrote no figures")
    r.set("max_vehicles_100hz_no_miss", (j or {}).get("max_vehicles_100hz_no_miss"), why)
    r.set("cpu_percent_per_vehicle_100hz", (j or {}).get("cpu_percent_per_vehicle_100hz"), why)
    r.extra["fleet"] = j


def memory(r):
    per = rss.per_process(read(r.path("rss.tsv")))
    r.extra["rss"] = per
    r.set("max_rss_mb", rnd(max(p["hwm_kb"] for p in per.values()) / 1024.0, 1) if per else None,
          r.notes.get("memory", "no stack process was sampled"))


PROFILE_INCLUSIVE = re.compile(r"^\s*([\d.]+)%\s+([\d.]+)%\s+(?:(\S+)\s+)?\[[.k]\]\s+(.*)$")
PROFILE_SHARE = re.compile(r"^\s*([\d.]+)%\s+(\S+)\s*$")


def parse_profile(text):
    """perf_top's output: {"process": {comm: %}, "inclusive": [(children %, self %, comm, symbol)]}."""
    p = {"process": {}, "inclusive": []}
    section = ""
    for line in text.splitlines():
        if not line.startswith(" "):
            section = line
            continue
        if section.startswith("by process"):
            m = PROFILE_SHARE.match(line)
            if m:
                p["process"][m.group(2)] = float(m.group(1))
        elif "inclusive" in section:
            m = PROFILE_INCLUSIVE.match(line)
            if m:
                p["inclusive"].append((float(m.group(1)), float(m.group(2)), m.group(3) or "", m.group(4)))
    return p


def inclusive(p, pattern, comm=None):
    """The largest inclusive share of a symbol matching pattern (in comm), or None."""
    hits = [c for c, _, cm, sym in p["inclusive"] if re.search(pattern, sym) and (comm is None or cm == comm)]
    return max(hits) if hits else None


def pct(x):
    # The profile lists functions of 1 % inclusive or more: one not listed took less.
    return "< 1 %" if x is None else f"{x:.0f} %"


def offline_summary(p):
    json_part, csv_part = inclusive(p, r'OfflineRecording::write'), inclusive(p, r'TimeseriesWriter::write')
    writer = (json_part or 0) + (csv_part or 0)  # the writer thread's two jobs, disjoint
    recording, loop = inclusive(p, r'McapWriter::Impl::write_pending'), inclusive(p, r'Simulation::run')
    busiest = max((("the writer thread", writer), ("the recording's thread", recording or 0),
                   ("the simulation thread", loop or 0)), key=lambda x: x[1])[0]
    return ("Where the time goes (% of the process's samples, inclusive): the writer thread "
            f"{pct(writer or None)}, of which the JSON of run.mcap's samples (`OfflineRecording::write`) "
            f"{pct(json_part)} (ControllerStatus {pct(inclusive(p, r'append_json<auv_msgs_ControllerStatus'))}, "
            f"ThrusterStatus {pct(inclusive(p, r'append_json<auv_msgs_ThrusterStatus'))}) and timeseries.csv "
            f"{pct(csv_part)}; the recording's own thread (`McapWriter::Impl::write_pending`: each chunk's CRC, "
            f"zstd and write) {pct(recording)}, of which zstd {pct(inclusive(p, r'ZSTD_compressCCtx'))}; the "
            f"simulation thread (`Simulation::run`) {pct(loop)}, of which stepping the plant "
            f"{pct(inclusive(p, r'PlantSimulator::step'))}. A thread with nothing to do sleeps and takes no samples; "
            f"{busiest} is the busiest, and the CPU budget above bounds any schedule of the three. The plain plant "
            "loop above is the floor without any file.")


def offline_budget(times, duration, cores):
    """What bounds the offline factor, from bench_offline's times: the work of a whole run against the cores."""
    run = next((t for k, t in times.items() if k.startswith("BM_OfflineFault1/recording:1")), None)
    sim = next((t for k, t in times.items() if k.startswith("BM_SimulationOnly")), None)
    files = next((t for k, t in times.items() if k.startswith("BM_FilesOnly/recording:1")), None)
    if not (run and sim and files and duration and cores):
        return "No CPU budget: bench_offline reported no times."
    best = run["cpu_ms"] / cores
    target_ms = duration / 3000.0 * 1e3
    return (f"The bound, in CPU time (each run's process CPU, every thread): a whole run with its files takes "
            f"{run['cpu_ms']:.0f} ms of CPU for {run['wall_ms']:.0f} ms of wall time; the files alone "
            f"{files['cpu_ms']:.0f} ms; the simulation alone {sim['cpu_ms']:.0f} ms on its one thread. "
            f"On {cores} cores "
            f"no schedule of the run's work ends in less than {best:.0f} ms ({duration / best * 1e3:.0f}×). "
            f"3 000× leaves {target_ms:.0f} ms for the whole run: "
            + ("less than the simulation alone takes, so no way of writing the files reaches it."
               if sim["cpu_ms"] > target_ms else
               f"the files would have to cost at most {cores * target_ms - sim['cpu_ms']:.0f} ms of CPU."))


def lockstep_summary(p):
    shares = ", ".join(f"{k} {v:.0f} %" for k, v in p["process"].items())
    return ("Where the time goes (% of all samples): " + shares + " (recvUC: Cyclone's receive thread). "
            f"The controller's `dds_write` calls {pct(inclusive(p, r'^dds_write', 'auv-controller'))} "
            f"(the plant's {pct(inclusive(p, r'^dds_write', 'auv-plant'))}), the two spin-waits' `sched_yield` "
            f"{pct(inclusive(p, r'sched_yield', 'auv-controller'))} (controller) and "
            f"{pct(inclusive(p, r'sched_yield', 'auv-plant'))} (plant), the monitor's recording "
            f"{pct(inclusive(p, r'Recorder::flush', 'auv-monitor'))}. A control period costs the DDS round trip "
            "(state out, command back, each through the kernel's loopback and Cyclone's receive thread) plus two "
            "more writes per period (ThrusterStatus, ControllerStatus) that the monitor must receive and record; "
            "the plant and the controller on one CPU (stack.lockstep_cpu shared), the monitor and the fault service "
            "wherever the kernel puts them.")


def lockstep_budget(v, waitset):
    """Roughly what a lockstep period's work takes on the pair's one CPU, from the same run's ddsperf figures."""
    listener, hand_off = v.get("ddsperf_rtt_us_median"), (waitset or {}).get("p50")
    if not listener or not hand_off or not v.get("lockstep_realtime_factor"):
        return "No estimate of a lockstep period's floor: ddsperf or the lockstep run gave no figure."
    floor_us = hand_off + 4 * listener / 2
    period_us = 1e6 / (100.0 * v["lockstep_realtime_factor"])
    return (f"A period's work, roughly, on the pair's one CPU where it runs in series: a round trip with "
            f"a hand-off to the application thread at each end (ddsperf with waitset triggering, "
            f"p50 {hand_off:.1f} µs), "
            f"and the four samples of the period the monitor records (VehicleState, ThrusterCommand, ThrusterStatus, "
            f"ControllerStatus), each a send through the loopback, at half of ddsperf's listener round trip "
            f"({listener / 2:.1f} µs) each: about {floor_us:.0f} µs, {1e4 / floor_us:.0f}× at 100 Hz, "
            "before the plant's "
            f"steps and the control step. The stack's period: {period_us:.0f} µs. 200× leaves 50 µs.")


def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def fmt(v, unit=""):
    if v is None:
        return "**null**"
    if isinstance(v, float):
        v = f"{v:.3f}" if abs(v) < 1 else f"{v:,.1f}".replace(",", " ")
    return f"{v}{unit}"


def machine():
    cpu = "?"
    for line in (read("/proc/cpuinfo") or "").splitlines():
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    return {"nproc": os.cpu_count(), "cpu": cpu, "kernel": platform.release(), "arch": platform.machine()}


def markdown(r, a):
    v, e = r.values, r.extra
    mc = machine()
    out = ["# Performance against the floors (bench/run.sh)", ""]
    out.append(f"Machine: {mc['nproc']} cores, {mc['cpu']}, kernel {mc['kernel']} ({mc['arch']}). "
               f"Run started {a.started} ({'quick' if a.quick else 'full'} mode, {a.seconds} s, DDS domain {a.domain}). "
               "Every figure is measured beside its floor in this same run; on a shared VM the figures are noisy.")
    out += ["", "## Figures", "",
            "| key | value | target | floor / ratio | what limits it |", "|---|---|---|---|---|"]

    def row(key, unit, target, floor, limit):
        val = fmt(v[key], unit)
        if v[key] is None:
            why = r.why.get(key, "?")
            limit = why if why.startswith("not yet measured") else f"not measured: {why}"
        out.append(f"| `{key}` | {val} | {target} | {floor} | {limit} |")

    lr_med, lr_p99 = ratio(v["loop_rtt_us_median"], v["ddsperf_rtt_us_median"]), ratio(v["loop_rtt_us_p99"], v["ddsperf_rtt_us_p99"])
    rk4 = e.get("rk4_ns_median")
    plant_floor = 1e6 / v["plant_step_ns_median"] if v["plant_step_ns_median"] else None
    per_period_us = 1e6 / (100.0 * v["lockstep_realtime_factor"]) if v["lockstep_realtime_factor"] else None
    rt_p99_ratio = ratio(v["rt_1khz_period_error_us_p99"], v["cyclictest_us_p99"])
    row("control_step_ns_median", " ns", "≤ 2 000 ns", "—", "the law itself (RBF network, allocation): see bench_core")
    row("plant_step_ns_median", " ns", "≤ 300 ns", f"bare RK4 {fmt(rk4, ' ns')}", "four evaluations of the 6-DOF model per step")
    fdi_ns = e.get("fdi_update_ns_median")
    out.append(f"| motion estimator update (`--fdi`; not an issue key) | {fmt(rnd(fdi_ns, 1), ' ns')} | — | "
               f"{fmt(rnd(ratio(fdi_ns, v['control_step_ns_median']), 1), '×')} the control step | "
               "the 28-state Kalman filter's covariance, on the control thread in --active --fdi |")
    row("control_step_heap_allocations", "", "0", f"over {e.get('allocation_steps', '?')} steps", "operator new counted around the steps")
    row("loop_rtt_us_median", " µs", "≤ 1.5× ddsperf median", f"{fmt(lr_med, '×')} ddsperf",
        "Cyclone's own round trip plus the controller's take, step and two writes (command, status)")
    row("loop_rtt_us_p99", " µs", "≤ 2× ddsperf p99", f"{fmt(lr_p99, '×')} ddsperf",
        "scheduling of the 2 processes' threads on the one CPU they share")
    row("ddsperf_rtt_us_median", " µs", "(floor)", f"payload {e.get('ddsperf', {}).get('size', a.state_bytes)} B",
        "Cyclone over loopback, listener-triggered ping/pong")
    row("ddsperf_rtt_us_p99", " µs", "(floor)", "count-weighted mean of 1 s intervals", "as above")
    row("rt_1khz_period_error_us_p50", " µs", "—", f"cyclictest p50 {fmt(v['cyclictest_us_p50'], ' µs')}", "the kernel's timer wake-up")
    row("rt_1khz_period_error_us_p99", " µs", "≤ 1.5× cyclictest p99", f"{fmt(rt_p99_ratio, '×')} cyclictest", "the kernel's timer wake-up, VM stalls")
    row("rt_1khz_period_error_us_max", " µs", "—", f"cyclictest max {fmt(v['cyclictest_us_max'], ' µs')}", "VM stalls")
    row("rt_1khz_misses", "", "0 beyond cyclictest's", "—", "VM stalls (cyclictest's own late wake-ups: Real time below)")
    row("rt_1khz_loaded_misses", "", "0 beyond cyclictest's at the same load", "—", "stress-ng on every core")
    fb = e.get("cyclictest", {}).get("fallback")
    cyc_note = fb if fb else f"SCHED_FIFO 80, 1 kHz, {e.get('cyclictest', {}).get('samples', '?')} wake-ups, mlockall"
    row("cyclictest_us_p50", " µs", "(floor)", cyc_note, "the kernel and the hypervisor")
    row("cyclictest_us_p99", " µs", "(floor)", "", "the kernel and the hypervisor")
    row("cyclictest_us_max", " µs", "(floor)", "", "the hypervisor's stalls")
    row("rt_states_answered_fraction", "", "≥ 0.999", "—", "two unsynchronised clocks, VM stalls")
    row("lockstep_realtime_factor", "×", "≥ 200×",
        f"{fmt(per_period_us, ' µs')} per control period vs {fmt(v['ddsperf_rtt_us_median'], ' µs')} ddsperf",
        "see the lockstep profile below")
    row("offline_realtime_factor", "×", "≥ 3 000×", f"plain plant loop {fmt(plant_floor, '×')}", "see the offline profile below")
    row("max_vehicles_100hz_no_miss", "", "≥ 16", "—", "the cores: each vehicle's CPU share times N (A fleet, below)")
    row("cpu_percent_per_vehicle_100hz", " %", "(one core = 100 %)", "—",
        "one vehicle alone; in a fleet about the same per vehicle (own partitions)")
    row("max_rss_mb", " MB", "≤ 20 MB", "—", "per process below")

    out += ["", "## Round trip", ""]
    lj = e.get("loop_rtt")
    if lj:
        q = lj["rtt_us"]
        out.append(f"loop_rtt (bench/loop_rtt.cpp) played the plant against `auv-controller --mode lockstep` with the "
                   f"stack's topics and lockstep QoS: {lj['samples']} round trips after {lj['warmup']} untimed, "
                   f"{lj['timeouts']} lost; min {q['min']} µs, mean {q['mean']} µs, p50 {q['p50']}, p90 {q['p90']}, "
                   f"p99 {q['p99']}, max {q['max']} µs. VehicleState sample: {lj['state_sample_bytes']} B. "
                   "Both processes ran every thread on one CPU, as the stack's lockstep pair does "
                   "(stack.lockstep_cpu shared).")
    la = e.get("loop_rtt_any_cpu")
    if la:
        q = la["rtt_us"]
        out.append(f"The same with stack.lockstep_cpu any (each process wherever the kernel puts it): p50 {q['p50']}, "
                   f"p99 {q['p99']} µs. Alone, two processes on two cores may wake each other faster than one CPU "
                   "switches between them; beside the monitor they do not (the lockstep factor below).")
    d = e.get("ddsperf")
    if d:
        out.append(f"ddsperf ping/pong, size {d['size']}: {d['roundtrips']} round trips over {d['intervals']} intervals "
                   f"(the first left out), max {d['max_us']} µs.")
    dw = e.get("ddsperf_waitset")
    if dw:
        out.append(f"ddsperf with waitset triggering (each sample handed from Cyclone's receive thread to an application "
                   f"thread, as the stack's processes take theirs): p50 {dw['p50']:.1f} µs, p99 {dw['p99']:.1f} µs.")
    if v["loop_rtt_us_median"] is not None and v["ddsperf_rtt_us_median"] is not None:
        out.append(f"The loop's median exceeds Cyclone's listener round trip by "
                   f"{v['loop_rtt_us_median'] - v['ddsperf_rtt_us_median']:.1f} µs; the control step itself takes "
                   f"{fmt(v['control_step_ns_median'], ' ns')}. The rest is the two hand-offs per round trip from the receive "
                   "thread to the process's own loop (the plant's and the controller's yield-poll, then the waitset), "
                   "each a switch between threads on the one CPU, and the controller's ControllerStatus write.")
    out += ["", "## Real time", ""]
    c = e.get("cyclictest")
    if c:
        out.append(f"cyclictest -m -p 80 -i 1000 -l {a.cyclic_loops} -h 10000: {c['samples']} wake-ups, "
                   f"{c['overflows']} beyond 10 ms, {c['misses']} later than one period (1 ms). {c['fallback']}".rstrip())
    cl = e.get("cyclictest_loaded")
    if cl:
        out.append(f"The same beside stress-ng on every core: {cl['samples']} wake-ups, max {cl['max']} µs, "
                   f"{cl['misses']} later than one period: the floor of `rt_1khz_loaded_misses`.")
    for load, what in (("unloaded", f"1 kHz, {a.rt_seconds} s, unloaded"), ("loaded", f"1 kHz, {a.rt_seconds} s, "
                       "stress-ng on every core"), ("100hz", f"fault1 at 100 Hz, {a.rt_seconds} s")):
        j = e.get(f"rt_{load}")
        if j:
            out.append(f"- auv-controller --timing-out, {what}: `{json.dumps(j)}`")
        else:
            out.append(f"- {what}: {r.notes.get(f'rt_{load}', 'no figures')}")
    out += ["", "## Lockstep and offline", ""]
    if e.get("lockstep_factors"):
        out.append(f"Lockstep fault1, four processes (launch.sh), the plant's own loop figure: "
                   f"{', '.join(f'{x:g}×' for x in e['lockstep_factors'])}.")
        if e.get("lockstep_any_cpu_factors"):
            out.append(f"The same stack with stack.lockstep_cpu any, in turn with those runs (the plant and the "
                       f"controller wherever the kernel puts them, not on one shared CPU): "
                       f"{', '.join(f'{x:g}×' for x in e['lockstep_any_cpu_factors'])}.")
        out.append(lockstep_budget(v, e.get("ddsperf_waitset")))
    if e.get("offline_wall_s"):
        out.append(f"Offline `auv-sim run --scenario fault1` with its files ({e.get('duration_s')} s simulated), wall "
                   f"times incl. process start: {', '.join(f'{x * 1e3:.0f} ms' for x in e['offline_wall_s'])}.")
    if e.get("bench_offline"):
        out.append("bench_offline (in process): " + ", ".join(f"{k} {x:.0f}×" for k, x in e["bench_offline"].items()) + ".")
        out.append(offline_budget(e.get("bench_offline_ms") or {}, e.get("duration_s"), mc["nproc"]))
    if plant_floor:
        out.append(f"The floor: the true plant's step alone, {v['plant_step_ns_median']} ns per 1 ms step = {plant_floor:.0f}× "
                   f"(bare RK4 of the model: {fmt(rk4, ' ns')}).")
    for name, title, summary in (("perf_lockstep.txt", "Lockstep fault1 profile", lockstep_summary),
                                 ("perf_offline.txt", "Offline fault1 profile", offline_summary)):
        text = read(r.path(name))
        out += ["", f"### {title} (perf record, DWARF call graphs)", ""]
        if text and text.strip():
            out += [summary(parse_profile(text)), "", "```", text.rstrip(), "```"]
        else:
            out.append(f"No profile: {r.notes.get('perf', 'perf report was empty')}.")
    fl = e.get("fleet") or {}
    if fl.get("runs"):
        out += ["", "## A fleet", "",
                f"bench/fleet.sh: N vehicles at 100 Hz on one domain (launch.sh --vehicles N, each vehicle in its "
                f"own DDS partition; healthy with controller.seed K for vehicle K; realtime, "
                f"{fl.get('duration_s', '?')} s each), cyclictest at 100 Hz beside them, "
                + (f"both at SCHED_FIFO {fl['fifo_priority']} (each controller's and plant's thread, stack.realtime; "
                   "DDS's receive threads normal, dds_receive false). "
                   if fl.get("fifo_priority") else "both at normal priority. ")
                + "A miss is a loop overrun (a "
                "step's work longer than a period), a deadline miss of the vehicle's own states or a failsafe trip. "
                "Cross-talk compares the thrust each plant applied with every vehicle's recorded commands by value; "
                "each vehicle's RBF network starts from its own seed, so no two vehicles command the same thrust and "
                "the match is exact (unmatched: applied commands its recording lost). Each vehicle costs about the "
                "same whatever N (its samples reach only its own processes and the monitor), so N is bounded by the "
                "two cores: at N = 16 the processes take about 1.3 of them, and a step preempted for a period "
                "is an overrun.", "",
                "| N | misses | worst vehicle | overruns | deadline misses | failsafe trips | cyclictest late | "
                "CPU per vehicle | controllers / plants / monitor (% of a core) | cross-talk (unmatched) |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        for run in fl["runs"]:
            g = lambda k: run.get(k, "?")
            out.append(f"| {g('vehicles')} | {g('misses')} | {g('misses_max_per_vehicle')} | {g('loop_overruns')} | "
                       f"{g('deadline_misses')} | {g('failsafe_trips')} | {g('cyclictest_late_periods')} | "
                       f"{g('cpu_percent_per_vehicle')} % | {g('cpu_percent_controllers')} / {g('cpu_percent_plants')} / "
                       f"{g('cpu_percent_monitor')} | {g('cross_talk')} ({g('unmatched')}) |")
    out += ["", "## Memory", ""]
    per = e.get("rss", {})
    if per:
        out += [f"Realtime fault1 run of {a.rss_seconds} s (bench/memory.sh), each process sampled every second "
                "from /proc (the growth needs a minute of samples; a 1-hour run: `bench/memory.sh --seconds 3600`):",
                "", rss.table(per)]
    else:
        out.append(f"Not measured: {r.why.get('max_rss_mb', '?')}.")
    nulls = [k for k in KEYS if v[k] is None]
    if nulls:
        out += ["", "## Not measured", ""] + [f"- `{k}`: {r.why.get(k, '?')}" for k in nulls]
    return "\n".join(out) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--work", required=True)
    p.add_argument("--json", required=True)
    p.add_argument("--md", required=True)
    p.add_argument("--started", default=datetime.datetime.utcnow().isoformat())
    p.add_argument("--seconds", type=int, default=0)
    p.add_argument("--quick", type=int, default=0)
    p.add_argument("--domain", type=int, default=197)
    p.add_argument("--state-bytes", default="?")
    p.add_argument("--cyclic-loops", type=int, default=0)
    p.add_argument("--rt-seconds", type=int, default=0)
    p.add_argument("--rss-seconds", type=int, default=0)
    a = p.parse_args()
    r = Results(a.work)
    for f in (steps, round_trip, cyclictest, realtime, lockstep_offline, fleet, memory):
        try:
            f(r)
        except (KeyError, TypeError, ValueError, ZeroDivisionError) as ex:  # a malformed output: its keys stay null
            for k in KEYS:
                if r.values[k] is None and k not in r.why:
                    r.why[k] = f"{f.__name__}: could not read its output ({ex!r})"
    with open(a.json, "w", encoding="utf-8") as fh:
        json.dump({k: r.values[k] for k in KEYS}, fh, indent=2)
        fh.write("\n")
    md = markdown(r, a)
    with open(a.md, "w", encoding="utf-8") as fh:
        fh.write(md)
    print(md)


if __name__ == "__main__":
    main()
