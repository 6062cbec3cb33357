#!/usr/bin/env python3
"""README.md's Speed paragraph against the committed bench/results.md: each figure it quotes is the one
results.md gives, at the README's rounding. Exits 1 naming each one that differs."""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    md = open(os.path.join(ROOT, "bench", "results.md"), encoding="utf-8").read()
    readme = open(os.path.join(ROOT, "README.md"), encoding="utf-8").read()
    start = readme.index("**Speed**")
    speed = " ".join(readme[start:readme.index("`bench/README.md` says", start)].split())

    def row(key):
        for line in md.splitlines():
            if line.startswith("| `%s` |" % key):
                return [c.strip() for c in line.split("|")[1:-1]]
        sys.exit("bench/results.md: no row for %s" % key)

    def number(text):
        return float(re.search(r"\d[\d ]*(?:\.\d+)?", text).group(0).replace(" ", ""))

    def ratio(text, floor):
        return re.search(r"([\d.]+)× " + floor, text).group(1)

    offline = dict(re.findall(r"(BM_\w+(?:/recording:\d)?)/min_time:[\d.]+ (\d+)×", md))
    budget = re.search(r"a whole run with its files takes (\d+) ms of CPU.*?ends in less than \d+ ms \((\d+)×\)", md)
    lockstep_any = re.search(r"The same stack with stack\.lockstep_cpu any, in turn with those runs "
                             r".*?: ([\d., ×]+)\.", md)
    any_factors = [float(x) for x in re.findall(r"([\d.]+)×", lockstep_any.group(1))]
    rtt_any = float(re.search(r"The same with stack\.lockstep_cpu any \(each process wherever the kernel puts it\): "
                              r"p50 ([\d.]+)", md).group(1))
    ddsperf_p50 = number(row("ddsperf_rtt_us_median")[1])
    want = {
        "the run's date": re.search(r"Run started (\d{4}-\d\d-\d\d)", md).group(1),
        "controller step": "controller step %.2f µs" % (number(row("control_step_ns_median")[1]) / 1e3),
        "plant step": "plant RK4 step %d ns" % round(number(row("plant_step_ns_median")[1])),
        "heap allocations": "no heap allocation" if row("control_step_heap_allocations")[1] == "0" else "(nonzero)",
        "offline factor": "%d× real time as a process" % round(number(row("offline_realtime_factor")[1])),
        "bench_offline": "%s× in process and %s× without" % (offline["BM_OfflineFault1/recording:1"],
                                                           offline["BM_OfflineFault1/recording:0"]),
        "bare plant loop": "against %d× for the bare plant loop" % round(number(row("offline_realtime_factor")[3])),
        "simulation alone": "the simulation alone, on its one thread, runs at %s×" % offline["BM_SimulationOnly"],
        "CPU budget": "take %s ms of CPU, so no schedule of them on the two cores beats %s×" % budget.groups(),
        "lockstep factor": "lockstep fault1 run %d×" % round(number(row("lockstep_realtime_factor")[1])),
        "lockstep factor, any CPU": "%d× in turn with them wherever the kernel puts them" %
                                    round(sorted(any_factors)[len(any_factors) // 2]),
        "round trip, any CPU": "%.1f µs (%.1f×) on any CPU" % (rtt_any, rtt_any / ddsperf_p50),
        "round trip": "p50 %s µs, %s× ddsperf's" % (row("loop_rtt_us_median")[1].split()[0],
                                                    ratio(row("loop_rtt_us_median")[3], "ddsperf")),
        "realtime p99": "p99 %s µs, %s× cyclictest's" % (row("rt_1khz_period_error_us_p99")[1].split()[0],
                                                         ratio(row("rt_1khz_period_error_us_p99")[3], "cyclictest")),
        "fleet": "%s vehicles at 100 Hz" % row("max_vehicles_100hz_no_miss")[1],
    }
    bad = [(name, text) for name, text in want.items() if text not in speed]
    for name, text in bad:
        print("README.md's Speed paragraph: %s: expected %r (bench/results.md)" % (name, text))
    print("%d of %d figures as bench/results.md gives them" % (len(want) - len(bad), len(want)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
