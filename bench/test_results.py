#!/usr/bin/env python3
"""ctest bench_results (about 1 s, no DDS): results.py on made-up raw outputs of bench/run.sh writes
exactly issue 10's keys, reads each tool's format (Google Benchmark's median, ddsperf's 1 s lines,
cyclictest's histogram, loop_rtt's JSON, the RSS samples), and leaves a key null with its reason in
results.md when its output is missing or malformed, never a number."""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import results  # noqa: E402

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def write(d, name, text):
    path = os.path.join(d, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def run(work):
    out_json, out_md = os.path.join(work, "r.json"), os.path.join(work, "r.md")
    subprocess.run([sys.executable, os.path.join(HERE, "results.py"), "--work", work, "--json", out_json,
                    "--md", out_md, "--quick", "1"], check=True, stdout=subprocess.DEVNULL)
    with open(out_json, encoding="utf-8") as f:
        j = json.load(f)
    with open(out_md, encoding="utf-8") as f:
        return j, f.read()


def full_fixture(d):
    bench = {"benchmarks": [
        {"name": "BM_ControllerStep", "run_name": "BM_ControllerStep", "run_type": "iteration", "real_time": 999.0, "time_unit": "ns"},
        {"name": "BM_ControllerStep_median", "run_name": "BM_ControllerStep", "run_type": "aggregate",
         "aggregate_name": "median", "real_time": 0.71, "time_unit": "us"},
        {"name": "BM_PlantStep_median", "run_name": "BM_PlantStep", "run_type": "aggregate", "aggregate_name": "median",
         "real_time": 270.0, "time_unit": "ns"},
        {"name": "BM_Rk4Only", "run_name": "BM_Rk4Only", "run_type": "iteration", "real_time": 250.0, "time_unit": "ns"},
    ]}
    write(d, "bench_core.json", json.dumps(bench))
    write(d, "step_allocations.json", '{"steps": 10000, "allocations": 0, "counting": true, "checksum": 1}\n')
    write(d, "loop_rtt.json", json.dumps({"samples": 100, "warmup": 10, "timeouts": 0, "commands_rejected": 0,
                                          "state_sample_bytes": 136, "wall_s": 1.0,
                                          "rtt_us": {"min": 20, "mean": 31, "p50": 30.5, "p90": 40, "p99": 80.25, "max": 900}}))
    # The first interval (discovery) is left out; the others are weighted by their counts: 50% = (10·1 + 20·3)/4.
    write(d, "ddsperf_ping.txt",
          "[1] 1.000  vm:2 size 136 mean 99us min 9us 50% 500.0us 90% 600us 99% 900.0us max 999us cnt 5\n"
          "[1] 1.000  rss:7.7MB vcsw:1 ivcsw:1 recvUC:1%+2%\n"
          "[1] 2.000  vm:2 size 136 mean 12us min 9us 50% 10.0us 90% 16us 99% 30.0us max 2000us cnt 1000\n"
          "[1] 3.000  vm:2 size 136 mean 12us min 9us 50% 20.0us 90% 16us 99% 50.0us max 2600us cnt 3000\n")
    # 100 wake-ups: 50 at 30 µs, 49 at 40 µs, 1 at 900 µs.
    write(d, "cyclictest.txt", "# /dev/cpu_dma_latency set to 0us\n# Histogram\n000030 000050\n000040 000049\n"
                               "000900 000001\n# Total: 000000100\n# Min Latencies: 00030\n# Max Latencies: 00900\n"
                               "# Histogram Overflows: 00000\n")
    # Loaded: 1 wake-up at 1.2 ms and 1 beyond the histogram are the 2 later than one period.
    write(d, "cyclictest_loaded.txt", "000030 000098\n001200 000001\n# Max Latencies: 12000\n# Histogram Overflows: 00001\n")
    write(d, "lockstep_factors.txt", "100\n60\n80\n")
    write(d, "lockstep_any_factors.txt", "70\n55\n")
    write(d, "loop_rtt_any_cpu.json", json.dumps({"samples": 100, "warmup": 10, "timeouts": 0,
                                                  "state_sample_bytes": 136,
                                                  "rtt_us": {"min": 20, "mean": 40, "p50": 35.5, "p90": 50, "p99": 99.5,
                                                             "max": 900}}))
    write(d, "ddsperf_ping_waitset.txt",
          "[1] 1.000  vm:2 size 136 mean 99us min 9us 50% 500.0us 90% 600us 99% 900.0us max 999us cnt 5\n"
          "[1] 2.000  vm:2 size 136 mean 26us min 19us 50% 25.0us 90% 30us 99% 40.0us max 200us cnt 1000\n")
    write(d, "offline1/config.yaml", "scenario:\n  duration_s: 150\n")
    write(d, "offline_wall_ns.txt", "100000000\n50000000\n75000000\n")
    write(d, "perf_offline.txt", "by process (% of all samples):\n  100.00%  auv-sim\n"
                                 "the project's functions, inclusive time: children %, self %:\n"
                                 "  29.77%  0.33%  [.] auv::record::McapWriter::Impl::write_pending\n"
                                 "  28.76%  0.00%  [.] auv::sim::(anonymous namespace)::OfflineRecording::write\n"
                                 "  25.75%  0.00%  [.] ZSTD_compressCCtx\n"
                                 "  19.40%  0.00%  [.] auv::Simulation::run\n"
                                 "  12.71%  0.67%  [.] auv::PlantSimulator::step\n"
                                 "  12.71%  0.33%  [.] auv::io::TimeseriesWriter::write\n")
    # bench_offline's JSON: the threaded runs carry the suffixes of process CPU time and real time.
    write(d, "bench_offline.json", json.dumps({"benchmarks": [
        {"name": "BM_OfflineFault1/recording:1/min_time:2.000/process_time/real_time", "real_time": 180.0,
         "cpu_time": 260.0, "time_unit": "ms", "realtime_factor": 833.3},
        {"name": "BM_SimulationOnly/min_time:2.000", "real_time": 55.0, "cpu_time": 54.0, "time_unit": "ms",
         "realtime_factor": 2727.3},
        {"name": "BM_FilesOnly/recording:1/min_time:2.000/process_time/real_time", "real_time": 136.0,
         "cpu_time": 200.0, "time_unit": "ms", "realtime_factor": 1102.9}]}))
    write(d, "rss.tsv", "1\tplant\t10240\t9000\n2\tplant\t12288\t9100\n1\tmonitor\t15360\t15000\n")
    write(d, "rt_unloaded.json", json.dumps({"periods": 10000, "period_error_us": {"p50": 40, "p99": 120, "max": 5000},
                                             "misses": 2, "states_seen": 1000, "states_answered": 500,
                                             "states_answered_fraction": 0.5}))
    write(d, "rt_100hz.json", json.dumps({"periods": 1000, "period_error_us": {"p50": 40, "p99": 120, "max": 5000},
                                          "misses": 0, "states_seen": 1000, "states_answered": 999,
                                          "states_answered_fraction": 0.999}))
    write(d, "rt_loaded.json", json.dumps({"period_error_us": {"p50": 50, "p99": 200, "max": 9000}, "misses": 7}))
    write(d, "fleet.json", json.dumps({"runs": [{"vehicles": 16, "misses": 1, "cyclictest_late_periods": 1}],
                                       "duration_s": 10, "fifo_priority": 80,
                                       "max_vehicles_100hz_no_miss": 16, "cpu_percent_per_vehicle_100hz": 12.5}))
    write(d, "notes.txt", "")


with tempfile.TemporaryDirectory() as d:
    full_fixture(d)
    j, md = run(d)
    check(list(j) == results.KEYS, f"keys are issue 10's, in order: {list(j)}")
    check(len(results.KEYS) == 21, "issue 10 lists 21 keys")
    expected = {
        "control_step_ns_median": 710.0, "plant_step_ns_median": 270.0, "control_step_heap_allocations": 0,
        "loop_rtt_us_median": 30.5, "loop_rtt_us_p99": 80.25, "ddsperf_rtt_us_median": 17.5, "ddsperf_rtt_us_p99": 45.0,
        "rt_1khz_period_error_us_p50": 40, "rt_1khz_period_error_us_p99": 120, "rt_1khz_period_error_us_max": 5000,
        "rt_1khz_misses": 2, "rt_1khz_loaded_misses": 7, "cyclictest_us_p50": 30, "cyclictest_us_p99": 40,
        "cyclictest_us_max": 900, "rt_states_answered_fraction": 0.999, "lockstep_realtime_factor": 80.0,
        "offline_realtime_factor": 2000.0, "max_vehicles_100hz_no_miss": 16, "cpu_percent_per_vehicle_100hz": 12.5,
        "max_rss_mb": 15.0,
    }
    for k, v in expected.items():
        check(j[k] == v, f"{k}: expected {v}, got {j[k]}")
    check("1.7×" in md, "results.md gives the loop's ratio to ddsperf (30.5 / 17.5 = 1.7×)")
    check("| plant | 12.0 MB | 8.8 → 8.8 → 8.9 MB | — | — | — | 2 |" in md, "results.md lists each process's peak RSS")
    check("max 12000 µs, 2 later than one period" in md, "results.md gives loaded cyclictest's misses")
    check("## Not measured" not in md, "nothing is reported missing when every output is there")
    check("BM_OfflineFault1/recording:1/min_time:2.000 833×, BM_SimulationOnly/min_time:2.000 2727×" in md,
          "results.md names bench_offline's runs without the threaded runs' suffixes")
    # 260 ms of CPU on the fixture machine's cores; 3 000× of 150 s is 50 ms, less than the simulation's 54 ms.
    cores = os.cpu_count()
    check(f"takes 260 ms of CPU for 180 ms of wall time; the files alone 200 ms; the simulation alone 54 ms" in md
          and f"On {cores} cores no schedule of the run's work ends in less than {260 / cores:.0f} ms "
              f"({150 / (260 / cores) * 1e3:.0f}×)" in md
          and "3 000× leaves 50 ms for the whole run: less than the simulation alone takes" in md,
          "results.md gives the offline run's CPU budget against the cores")
    # The writer thread is its two jobs together: 28.76 + 12.71 = 41 %, the busiest of the three.
    check("the writer thread 41 %, of which the JSON of run.mcap's samples (`OfflineRecording::write`) 29 %" in md
          and "timeseries.csv 13 %; the recording's own thread" in md and "zstd 26 %" in md
          and "the writer thread is the busiest" in md, "results.md's offline profile sums the writer thread's jobs")
    check("as the stack's lockstep pair does (stack.lockstep_cpu shared)" in md
          and "The same with stack.lockstep_cpu any (each process wherever the kernel puts it): "
              "p50 35.5, p99 99.5 µs" in md,
          "results.md gives the round trip on the pair's one CPU and on any CPU")
    check("The same stack with stack.lockstep_cpu any, in turn with those runs" in md
          and "kernel puts them, not on one "
          "shared CPU): 70×, 55×." in md, "results.md gives the lockstep factors on any CPU beside the stack's")
    # 25 µs (waitset round trip) + 4 × 17.5 / 2 µs = 60 µs, 167× at 100 Hz; the stack's 80× is 125 µs a period.
    check("p50 25.0 µs), and the four samples" in md and "(8.8 µs) each: about 60 µs, 167× at 100 Hz" in md
          and "The stack's period: 125 µs. 200× leaves 50 µs." in md, "results.md estimates a lockstep period's work")
    check("cyclictest at 100 Hz beside them, both at SCHED_FIFO 80" in md and "| 16 | 1 |" in md,
          "results.md says the fleet ran at SCHED_FIFO 80 and gives its runs")

with tempfile.TemporaryDirectory() as d:
    # Nothing measured but two reasons noted by run.sh, one output malformed.
    write(d, "notes.txt", "fleet\tnot yet measured: needs bench/fleet.sh --json FILE\nloop_rtt\tloop_rtt failed: boom\n")
    write(d, "bench_core.json", "{not json")
    j, md = run(d)
    check(list(j) == results.KEYS, "keys are issue 10's when nothing was measured")
    check(all(v is None for v in j.values()), f"every key null when nothing was measured: {j}")
    check("- `max_vehicles_100hz_no_miss`: not yet measured: needs bench/fleet.sh --json FILE" in md,
          "results.md gives run.sh's reason for a null")
    check("- `loop_rtt_us_median`: loop_rtt failed: boom" in md, "a failed tool's reason reaches results.md")
    check("- `control_step_ns_median`: bench_core wrote no median" in md, "a malformed output gives a reason")
    check("- `cyclictest_us_p99`: cyclictest printed no histogram" in md, "a missing output gives a reason")

with tempfile.TemporaryDirectory() as d:
    # cyclictest's p99 in the overflow bin: null, never the histogram's last bucket.
    write(d, "cyclictest.txt", "000030 000090\n# Max Latencies: 20000\n# Histogram Overflows: 00010\n")
    j, md = run(d)
    check(j["cyclictest_us_p50"] == 30 and j["cyclictest_us_p99"] is None and j["cyclictest_us_max"] == 20000,
          f"overflowed p99 is null: {j['cyclictest_us_p50']}, {j['cyclictest_us_p99']}, {j['cyclictest_us_max']}")
    check("overflow bin" in md, "the overflow is the reason given")

# The growth (bench/rss.py): from a tenth into the samples to the last, in MB per hour; none under a minute.
import rss  # noqa: E402
lines = [f"{t}\tplant\t20000\t{10000 + t}\t{5000 + t // 2}\n" for t in range(601)]  # 1 kB/s: 3.52 MB/h from 60 s
lines += [f"{t}\tmonitor\t20000\t15000\n" for t in range(601)] + [f"{t}\tfaults\t9000\t9000\n" for t in range(50)]
per = rss.per_process("".join(lines))
check(per["plant"]["settled_rss_kb"] == 10060 and per["plant"]["growth_mb_per_h"] == 3.52,
      f"a growing process's growth from its settled RSS: {per['plant']}")
check(per["plant"]["anon_growth_mb_per_h"] == 1.76, f"its heap's growth: {per['plant']}")
check(per["monitor"]["growth_mb_per_h"] == 0.0, f"a flat process grows 0: {per['monitor']}")
check(per["monitor"]["anon_growth_mb_per_h"] is None, f"no RssAnon column, no heap growth: {per['monitor']}")
check(per["faults"]["growth_mb_per_h"] is None, f"under a minute of samples no growth: {per['faults']}")
check("| plant | 19.5 MB | 9.8 → 9.8 → 10.4 MB | +3.52 MB/h | 4.9 → 5.2 MB | +1.76 MB/h | 601 |" in rss.table(per),
      rss.table(per))

print("bench_results:", "FAILED" if failures else "ok", f"({len(failures)} failure(s))")
sys.exit(1 if failures else 0)
