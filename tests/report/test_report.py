#!/usr/bin/python3
"""Tests of auv-report (report/auv_report.py) on a short run folder.

Run: /usr/bin/python3 -B test_report.py --auv-report BUILD/bin/auv-report [--sim AUV_SIM]
     [--workdir DIR] [unittest args, e.g. a test class name]

With --sim (the auv-sim executable) the run folder is a real 25 s fault1 run; otherwise a
synthetic one written by make_synthetic_run() to the contract of docs/run-folder.md. SweepReport's
real sweep (auv-sim sweep) needs --sim and is skipped without it; its synthetic cases always run.
"""

import argparse
import csv
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import unittest

sys.dont_write_bytecode = True
HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.normpath(os.path.join(HERE, "..", "..", "report", "auv_report.py"))
sys.path.insert(0, os.path.dirname(SCRIPT))
import auv_report  # noqa: E402  (for the figure list and the number format)

OPTS = argparse.Namespace(auv_report=None, sim=None, workdir=None)
PNG_SIG = b"\x89PNG\r\n\x1a\n"
MIN_PNG_BYTES = 20 * 1024


# ----------------------------------------------------------------------------- synthetic runs

def make_synthetic_run(folder, scenario="fault1", controller="apism", duration=25.0, dt=0.01,
                       allocation="pseudo_inverse"):
    """A valid run folder (timeseries.csv + metrics.json per docs/run-folder.md).

    The signals are plausible (helix reference of spec §4, decaying errors, a bump at the
    fault), not a simulation; metrics.json carries fixed, recognisable values.
    """
    os.makedirs(folder, exist_ok=True)
    n = int(round(duration / dt)) + 1
    onset = None if scenario == "healthy" else 20.0
    eta0 = [0.5, -1.0, 0.5, 0.1, 0.2, 0.2]
    w = 0.05 * math.pi
    cols = (["t", "x", "y", "z", "phi", "theta", "psi", "xd", "yd", "zd", "phid", "thetad",
             "psid"] + ["err_" + c for c in ("x", "y", "z", "phi", "theta", "psi")]
            + ["u", "v", "w", "p", "q", "r"] + ["err_" + c for c in "uvwpqr"]
            + ["cmd%d" % i for i in range(1, 9)] + ["app%d" % i for i in range(1, 9)]
            + ["e%d" % i for i in range(1, 9)] + ["beta_hat"])
    lines = [",".join(cols)]
    for k in range(n):
        t = k * dt
        ref = [math.sin(w * t), -math.cos(w * t), 1 + 0.05 * t, 0.0,
               -math.atan(1 / math.pi), w * t]
        ref0 = [0.0, -1.0, 1.0, 0.0, -math.atan(1 / math.pi), 0.0]
        bump = 0.0
        if onset is not None and t >= onset:
            bump = 0.02 * (t - onset) * math.exp(-(t - onset) / 1.5)
        err = [(eta0[i] - ref0[i]) * math.exp(-0.6 * t) + 0.004 * math.sin(0.7 * t + i)
               + bump * (1 if i < 3 else 0.5) for i in range(6)]
        eta = [ref[i] + err[i] for i in range(6)]
        nu = [w * math.cos(w * t), w * math.sin(w * t), 0.05, 0.0, 0.0, w]
        nerr = [-0.6 * err[i] + 0.003 * math.cos(1.3 * t + i) for i in range(6)]
        nerr[5] += 0.05 * math.sin(3 * t)
        nu = [nu[i] + nerr[i] for i in range(6)]
        if scenario == "fault1" and onset is not None and t >= onset:
            e = [0.83, 1, 0.83, 1, 1, 1, 1, 1]
        elif scenario == "fault2" and onset is not None and t >= onset:
            e = [max(0.0, 1 - (t - onset) / 600)] * 8
        else:
            e = [1.0] * 8
        cmd = []
        for i in range(8):
            c = 30 * math.sin(w * t + i * math.pi / 4) + 400 * math.exp(-0.8 * t) * (-1) ** i
            c += 60 * bump / 0.02 * math.cos(2 * t + i)
            cmd.append(max(-150.0, min(150.0, c)))
        app = [e[i] * cmd[i] for i in range(8)]
        beta = 0.001 * t + 0.0002 * t * t
        row = [t] + eta + ref + err + nu + nerr + cmd + app + e + [beta]
        lines.append(",".join(repr(float(v)) for v in row))
    with open(os.path.join(folder, "timeseries.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    healthy = scenario == "healthy"
    metrics = {
        "scenario": scenario, "controller": controller, "duration_s": duration,
        "fault_onset_s": onset, "epsilon": 0.01,
        "settle_time_s": 7.8125, "hold_until_s": 20.17 if scenario == "fault1" else duration,
        "recovery_time_s": None if healthy else 3.4567,
        "max_abs_eta_error_after_recovery": None if healthy else
        [0.0041, 0.0052, 0.0033, 0.0021, 0.0024, 0.0030],
        "max_abs_nu_error_after_recovery": None if healthy else
        [0.0051, 0.0044, 0.0039, 0.0062, 0.0071, 0.0731],
        "rms_position_error_m": 0.0043219876, "rms_attitude_error_rad": 0.0031234567,
        "saturation_fraction": 0.0123, "chatter_sign_changes_per_s": 1.25,
        "beta_hat_end": 0.15, "allocation": allocation,
        "physical_limit_s": {"pseudo_inverse": 412.5 if scenario == "fault2" else None,
                             "minmax": 498.0 if scenario == "fault2" else None},
    }
    with open(os.path.join(folder, "metrics.json"), "w") as f:
        json.dump(metrics, f, indent=2)
    return folder


def make_run(folder, scenario="fault1", controller="apism", duration=25.0):
    """A real run from auv-sim when available, else a synthetic one."""
    if OPTS.sim:
        if os.path.exists(folder):
            shutil.rmtree(folder)
        cmd = [OPTS.sim, "run", "--scenario", scenario, "--controller", controller,
               "--out", folder, "--duration", str(duration)]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        if p.returncode != 0:
            raise RuntimeError("auv-sim failed (%d): %s\n%s" % (p.returncode, " ".join(cmd),
                                                                p.stderr))
        return folder
    return make_synthetic_run(folder, scenario, controller, duration)


# ----------------------------------------------------------------------------- sweeps

SWEEP_KEY = ("scenario", "controller", "allocation", "ftc", "lag_s", "sensor_noise")
SWEEP_HEADER = ("scenario,controller,allocation,ftc,lag_s,sensor_noise,seed,valid,settle_time_s,hold_until_s,"
                "recovery_time_s,pose_recovery_time_s,rms_position_error_m,rms_attitude_error_rad,"
                "saturation_fraction,fdi_detection_time_s,fdi_isolation_time_s,fdi_isolation_tight_time_s,"
                "fdi_max_error_after_onset,wall_s,skipped")
SWEEP_MD_HEADER = ("| scenario | controller | allocation | FTC | thrust lag | sensor noise | recovery after fault | "
                   "pose recovery | band held until | RMS position | RMS attitude | FDI isolation | diverged | "
                   "paper |")


def make_synthetic_sweep(folder, runs, skipped=()):
    """sweep.csv and sweep.md as auv-sim sweep writes them, for chosen numbers.

    runs: (scenario, controller, ftc, seed, pose recovery or None, rms position or None, fdi isolation or
    None), in the order of sweep.csv; a run whose rms is None diverged (valid 0, every metric null).
    skipped: (scenario, controller, ftc, seed, reason). The table's cells other than the combination, the
    pose-recovery "—" of a scenario without a fault and "diverged k/n" are not read by auv-report: filler.
    """
    os.makedirs(folder, exist_ok=True)

    def num(v):
        return "null" if v is None else repr(float(v))

    lines, combos = [SWEEP_HEADER], {}
    for sc, ctrl, ftc, seed, rec, rms, iso in runs:
        valid = 0 if rms is None else 1
        lines.append(",".join([sc, ctrl, "pseudo_inverse", ftc, "0", "0.001", str(seed), str(valid),
                               "null" if rms is None else "10", "null" if rms is None else "30", num(rec),
                               num(rec), num(rms), num(rms), num(0.01 if valid else None), "null", num(iso),
                               "null", "null", "0.020", ""]))
        combos.setdefault((sc, ctrl, ftc), []).append(valid)
    for sc, ctrl, ftc, seed, why in skipped:
        lines.append(",".join([sc, ctrl, "pseudo_inverse", ftc, "null", "null", str(seed), "0"]
                              + ["null"] * (len(SWEEP_HEADER.split(",")) - 10) + ["0", why]))
    with open(os.path.join(folder, "sweep.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    md = ["# Sweep: %d runs (%d combinations the configuration refuses skipped)" % (len(runs), len(skipped)), "",
          "Median [min, max] over the seeds.", "", SWEEP_MD_HEADER, "|" + "---|" * 14]
    for (sc, ctrl, ftc), valid in combos.items():
        fault = "—" if sc == "healthy" else "x"
        md.append("| %s | %s | pseudo_inverse | %s | 0 s | 0.001 | %s | %s | x | x | x | x | %d/%d | — |"
                  % (sc, ctrl, ftc, fault, fault, valid.count(0), len(valid)))
    with open(os.path.join(folder, "sweep.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    return folder


def expected_best_lines(csv_path, fault_scenarios):
    """sweep_report.md's "per scenario" lines, computed here from sweep.csv alone: fault scenarios by the
    median pose recovery over all seeds (never = inf), ties by median RMS position (diverged = inf), then
    sweep.csv's order; the others by median RMS position."""
    with open(csv_path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if not r["skipped"]]
    combos = {}
    for r in rows:
        combos.setdefault(tuple(r[k] for k in SWEEP_KEY), []).append(r)

    def num(v):
        return None if v == "null" else float(v)

    fmt = auv_report.fmt_num
    out = []
    for sc in dict.fromkeys(r["scenario"] for r in rows):
        cands = []
        for order, (key, rs) in enumerate(combos.items()):
            if key[0] != sc:
                continue
            rms = [num(r["rms_position_error_m"]) for r in rs]
            rms_med = statistics.median([math.inf if v is None else v for v in rms])
            rec = [num(r["pose_recovery_time_s"]) for r in rs]
            rec_med = statistics.median([math.inf if v is None else v for v in rec])
            rank = (rec_med, rms_med, order) if sc in fault_scenarios else (rms_med, order)
            cands.append((rank, key, rec_med, rec.count(None), len(rs), rms_med))
        _, key, rec_med, never, n, rms_med = min(cands)
        name = "`%s / %s / %s / lag %s s`" % (key[1], key[2], key[3], key[4])
        rms_text = "diverged" if math.isinf(rms_med) else fmt(rms_med * 1e3) + " mm"
        if sc in fault_scenarios:
            out.append("- **%s**: best pose recovery %s — median %s, never recovered %d/%d seeds (median RMS "
                       "position %s)" % (sc, name, "never" if math.isinf(rec_med) else fmt(rec_med) + " s",
                                        never, n, rms_text))
        else:
            out.append("- **%s** (no fault): best RMS position %s — median %s over %d seeds"
                       % (sc, name, rms_text, n))
    return out


def run_report(*args):
    exe = [OPTS.auv_report] if OPTS.auv_report else ["/usr/bin/python3", "-B", SCRIPT]
    return subprocess.run(exe + list(args), capture_output=True, text=True, timeout=300)


# ----------------------------------------------------------------------------- tests

class WorkDir(unittest.TestCase):
    def setUp(self):
        if OPTS.workdir:
            base = os.path.join(OPTS.workdir, type(self).__name__ + "." + self._testMethodName)
            if os.path.exists(base):
                shutil.rmtree(base)
            os.makedirs(base)
            self.work = base
        else:
            self.work = tempfile.mkdtemp(prefix="auv_report_test_")
            self.addCleanup(shutil.rmtree, self.work, True)


class ReportFromShortRun(WorkDir):
    def test_report_and_figures(self):
        run = make_run(os.path.join(self.work, "fault1_apism"), "fault1", "apism", 25.0)
        p = run_report(run)
        self.assertEqual(p.returncode, 0, "auv-report failed:\n" + p.stderr)
        report = os.path.join(run, "report.md")
        self.assertIn(os.path.abspath(report), p.stdout, "report path not printed")
        self.assertTrue(os.path.isfile(report), "report.md missing")
        for name in auv_report.FIGURE_FILES:
            path = os.path.join(run, name)
            self.assertTrue(os.path.isfile(path), name + " missing")
            with open(path, "rb") as f:
                data = f.read()
            self.assertEqual(data[:8], PNG_SIG, name + " is not a PNG")
            self.assertGreater(len(data), MIN_PNG_BYTES, name + " suspiciously small")
            self.assertIn(b"IEND", data[-12:], name + " truncated")
        with open(report, encoding="utf-8") as f:
            text = f.read()
        with open(os.path.join(run, "metrics.json")) as f:
            m = json.load(f)
        fmt = auv_report.fmt_num
        for key in ("settle_time_s", "hold_until_s", "recovery_time_s", "rms_position_error_m",
                    "rms_attitude_error_rad", "saturation_fraction", "beta_hat_end"):
            v = m.get(key)
            expect = "null" if v is None else fmt(v)
            self.assertRegex(text, r"\| %s \| %s" % (key, expect.replace(".", r"\.")),
                             "%s = %r not in report.md's table as %s" % (key, v, expect))
        self.assertIn("scenario `fault1`", text)
        self.assertIn("controller `apism`", text)
        self.assertIn("reaching term", text)
        self.assertIn("| recovery_time_s |", text)  # the paper comparison row
        self.assertRegex(text, r"\| (pass|\*\*FAIL\*\*|n/a[^|]*) \|")
        for name in auv_report.FIGURE_FILES:
            self.assertIn("](%s)" % name, text, "figure %s not embedded" % name)
        self.assertFalse(os.path.exists(os.path.join(os.path.dirname(SCRIPT), "__pycache__")),
                         "__pycache__ written into the source tree")


class SeveralRuns(WorkDir):
    """Synthetic only (fast): overlay auto-detection, fault2 physical limit, comparison."""

    def test_comparison_and_fault2(self):
        h = make_synthetic_run(os.path.join(self.work, "healthy_apism"), "healthy", "apism")
        f1 = make_synthetic_run(os.path.join(self.work, "fault1_paper"), "fault1", "apism-paper")
        f2 = make_synthetic_run(os.path.join(self.work, "fault2_apism"), "fault2", "apism",
                                duration=30.0)
        out = os.path.join(self.work, "cmp", "comparison.md")
        os.makedirs(os.path.dirname(out))
        p = run_report("--compare-out", out, "--no-figures", h, f1, f2)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertTrue(os.path.isfile(out))
        with open(out, encoding="utf-8") as f:
            cmp_text = f.read()
        self.assertIn("| scenario | apism | apism-paper |", cmp_text)
        self.assertIn("../fault2_apism/report.md", cmp_text)
        self.assertIn("Key metrics", p.stdout)
        for d in (h, f1, f2):
            self.assertIn(os.path.join(d, "report.md"), p.stdout)
        with open(os.path.join(f2, "report.md"), encoding="utf-8") as f:
            t2 = f.read()
        self.assertIn("Physical limit of the allocation", t2)
        self.assertIn("physical_limit_s[pseudo_inverse] (used) | 412.5 s", t2)
        self.assertIn("n/a (run ends at 30 s", t2)
        with open(os.path.join(f1, "report.md"), encoding="utf-8") as f:
            t1 = f.read()
        self.assertIn("Healthy reference overlaid", t1)
        self.assertIn("law exactly as written", t1)

    def test_default_compare_out(self):
        a = make_synthetic_run(os.path.join(self.work, "runs", "a"), "fault1", "apism", 22.0)
        b = make_synthetic_run(os.path.join(self.work, "runs", "b"), "fault1", "apism-paper",
                               22.0)
        p = run_report("--no-figures", a, b)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertTrue(os.path.isfile(os.path.join(self.work, "runs", "comparison.md")))


class Errors(WorkDir):
    def _expect_error(self, folder, needle):
        p = run_report(folder)
        self.assertNotEqual(p.returncode, 0, "expected a failure, got:\n" + p.stdout)
        self.assertIn(needle, p.stderr, "error message does not name %s:\n%s"
                      % (needle, p.stderr))
        self.assertNotIn("Traceback", p.stderr)
        return p

    def test_invalid_run_is_not_reported_as_results(self):
        # A run that blew up (auv-sim's "valid": false) must say so and compare nothing.
        d = make_synthetic_run(os.path.join(self.work, "run"), duration=3.0)
        path = os.path.join(d, "metrics.json")
        with open(path) as f:
            m = json.load(f)
        m["valid"] = False
        m["failure"] = {"time_s": 1.5, "reason": "state not finite at t = 1.5 s: nu[0] (u) = nan"}
        with open(path, "w") as f:
            json.dump(m, f)
        p = run_report(d, "--no-figures")
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(d, "report.md"), encoding="utf-8") as f:
            text = f.read()
        self.assertIn("This run is not valid: state not finite at t = 1.5 s", text)
        self.assertIn("No comparison: the run is not valid.", text)
        self.assertNotIn("Overall: **", text)

    def test_missing_metrics(self):
        d = make_synthetic_run(os.path.join(self.work, "run"), duration=3.0)
        os.remove(os.path.join(d, "metrics.json"))
        p = self._expect_error(d, os.path.join(d, "metrics.json"))
        self.assertIn("missing", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(d, "report.md")))

    def test_missing_folder(self):
        self._expect_error(os.path.join(self.work, "nope"), "no such run folder")

    def test_garbled_metrics(self):
        d = make_synthetic_run(os.path.join(self.work, "run"), duration=3.0)
        with open(os.path.join(d, "metrics.json"), "w") as f:
            f.write("{\"scenario\": \"fault1\", ")
        self._expect_error(d, os.path.join(d, "metrics.json"))

    def test_missing_timeseries(self):
        d = make_synthetic_run(os.path.join(self.work, "run"), duration=3.0)
        os.remove(os.path.join(d, "timeseries.csv"))
        self._expect_error(d, os.path.join(d, "timeseries.csv"))

    def test_garbled_timeseries(self):
        d = make_synthetic_run(os.path.join(self.work, "run"), duration=3.0)
        with open(os.path.join(d, "timeseries.csv"), "a") as f:
            f.write("1.0,abc,2\n")
        self._expect_error(d, os.path.join(d, "timeseries.csv"))

    def test_missing_column(self):
        d = make_synthetic_run(os.path.join(self.work, "run"), duration=3.0)
        path = os.path.join(d, "timeseries.csv")
        with open(path) as f:
            lines = f.read().splitlines()
        lines = [",".join(l.split(",")[:-1]) for l in lines]  # drop beta_hat
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        p = self._expect_error(d, path)
        self.assertIn("beta_hat", p.stderr)

    def test_help(self):
        p = run_report("--help")
        self.assertEqual(p.returncode, 0)
        self.assertIn("--compare-out", p.stdout)
        self.assertIn("--healthy", p.stdout)


class SweepReport(WorkDir):
    """auv-report --sweep: a real small sweep (needs --sim), synthetic sweeps for the ranking and the errors."""

    FIGS = ("sweep_recovery.png", "sweep_rms.png", "sweep_fdi.png")

    def _read(self, path):
        with open(path, encoding="utf-8") as f:
            return f.read()

    def _check_report(self, d, fault_scenarios):
        """sweep_report.md embeds sweep.md's table row for row and its best lines are ours; returns its lines."""
        lines = self._read(os.path.join(d, "sweep_report.md")).splitlines()
        table = [l for l in self._read(os.path.join(d, "sweep.md")).splitlines() if l.startswith("|")]
        self.assertGreater(len(table), 2, "sweep.md has no table")
        for row in table:
            self.assertIn(row, lines, "sweep.md's table row not embedded verbatim: " + row)
        self.assertEqual(sum(1 for l in lines if l.startswith("|---")), 1, "more than the one table")
        for want in expected_best_lines(os.path.join(d, "sweep.csv"), fault_scenarios):
            self.assertIn(want, lines, "per-scenario line missing or different; the report's:\n"
                          + "\n".join(l for l in lines if l.startswith("- **")))
        return lines

    def test_real_sweep(self):
        if not OPTS.sim:
            self.skipTest("no --sim (auv-sim) given: no real sweep")
        d = os.path.join(self.work, "sweep")
        cmd = [OPTS.sim, "sweep", "--out", d, "--scenarios", "healthy,fault1", "--controllers", "apism,pid",
               "--ftc", "passive,fdi", "--sensor-noise", "1e-3", "--seeds", "1,2", "--duration", "30"]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        self.assertEqual(p.returncode, 0, "auv-sim sweep failed: %s\n%s" % (" ".join(cmd), p.stderr))

        p = run_report("--sweep", d, "--no-figures")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(p.stdout.split(), [os.path.join(d, "sweep_report.md")])
        for name in self.FIGS:
            self.assertFalse(os.path.exists(os.path.join(d, name)), name + " written with --no-figures")
        self._check_report(d, {"fault1"})

        p = run_report("--sweep", d)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(p.stdout.split(), [os.path.join(d, n) for n in self.FIGS + ("sweep_report.md",)])
        for name in self.FIGS:
            with open(os.path.join(d, name), "rb") as f:
                data = f.read()
            self.assertEqual(data[:8], PNG_SIG, name + " is not a PNG")
            self.assertGreater(len(data), MIN_PNG_BYTES, name + " suspiciously small")
            self.assertIn(b"IEND", data[-12:], name + " truncated")
        lines = self._check_report(d, {"fault1"})
        for name in self.FIGS:
            self.assertIn("](%s)" % name, "\n".join(lines), "figure %s not linked" % name)
        with open(os.path.join(d, "sweep.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertIn("- rows in sweep.csv: %d — runs: %d (0 diverged), skipped: 0 (combinations the "
                      "configuration refuses)" % (len(rows), len(rows)), lines)
        self.assertIn("- seeds (2): 1, 2", lines)
        self.assertIn("- FTC modes (2): passive, fdi", lines)

    def test_ranking(self):
        """Never-recovered seeds count as infinitely late, ties go to the lower RMS, then to the first."""
        d = make_synthetic_sweep(os.path.join(self.work, "syn"), [
            # healthy: equal medians (the first wins); pid/fdi's one seed with an RMS (1 mm) does not win,
            # its other seed diverged
            ("healthy", "apism", "passive", 1, None, 0.004, None), ("healthy", "apism", "passive", 2, None, 0.006,
                                                                     None),
            ("healthy", "apism", "fdi", 1, None, 0.005, None), ("healthy", "apism", "fdi", 2, None, 0.005, None),
            ("healthy", "pid", "fdi", 1, None, 0.001, None), ("healthy", "pid", "fdi", 2, None, None, None),
            # fault1: apism/passive's median of the seeds that recovered (3 s) would win; over all seeds it
            # is 4 s, a tie with pid/passive, whose RMS is lower. apism/fdi: 1 of 3 recovered, at 1 s.
            ("fault1", "apism", "passive", 1, 2.0, 0.004, None), ("fault1", "apism", "passive", 2, 4.0, 0.004, None),
            ("fault1", "apism", "passive", 3, None, 0.004, None),
            ("fault1", "apism", "fdi", 1, 1.0, 0.002, 3.5), ("fault1", "apism", "fdi", 2, None, 0.002, None),
            ("fault1", "apism", "fdi", 3, None, 0.002, 1.25),
            ("fault1", "pid", "passive", 1, 4.0, 0.003, None), ("fault1", "pid", "passive", 2, 4.0, 0.003, None),
            ("fault1", "pid", "passive", 3, 5.0, 0.003, None),
            # dead-t1: nothing recovers; the lower RMS is named, with "never"
            ("dead-t1", "apism", "passive", 1, None, 0.07, None), ("dead-t1", "pid", "passive", 1, None, 0.2, None),
        ], skipped=[("fault1", "apism-paper", "active", 1, "fault1 (sweep case): refused")])
        p = run_report("--sweep", d)
        self.assertEqual(p.returncode, 0, p.stderr)
        lines = self._check_report(d, {"fault1", "dead-t1"})
        # The computation above and the script's agree; these pin what both must say.
        self.assertIn("- **healthy** (no fault): best RMS position `apism / pseudo_inverse / passive / lag 0 s` — "
                      "median 5 mm over 2 seeds", lines)
        self.assertIn("- **fault1**: best pose recovery `pid / pseudo_inverse / passive / lag 0 s` — median 4 s, "
                      "never recovered 0/3 seeds (median RMS position 3 mm)", lines)
        self.assertIn("- **dead-t1**: best pose recovery `apism / pseudo_inverse / passive / lag 0 s` — median "
                      "never, never recovered 1/1 seeds (median RMS position 70 mm)", lines)
        self.assertIn("- rows in sweep.csv: 18 — runs: 17 (1 diverged), skipped: 1 (combinations the "
                      "configuration refuses)", lines)
        self.assertIn("- skipped 1: fault1 (sweep case): refused", lines)
        self.assertIn("- controllers (3): apism, pid, apism-paper", lines)
        for name in self.FIGS:
            self.assertTrue(os.path.isfile(os.path.join(d, name)), name + " missing")

    def test_no_fdi_figure_without_fdi_runs(self):
        d = make_synthetic_sweep(os.path.join(self.work, "syn"), [
            ("fault1", "apism", "passive", 1, 2.0, 0.004, None), ("fault1", "pid", "active", 1, 0.0, 0.005, None)])
        with open(os.path.join(d, "sweep_fdi.png"), "wb") as f:
            f.write(PNG_SIG)  # an earlier sweep's, to be removed: it does not belong to this sweep.csv
        p = run_report("--sweep", d)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(p.stdout.split(), [os.path.join(d, n) for n in
                                            ("sweep_recovery.png", "sweep_rms.png", "sweep_report.md")])
        self.assertFalse(os.path.exists(os.path.join(d, "sweep_fdi.png")))
        self.assertIn("No FDI figure: no fault scenario ran with ftc = fdi.",
                      self._read(os.path.join(d, "sweep_report.md")))

    def _expect_error(self, args, needle, status=1):
        p = run_report(*args)
        self.assertEqual(p.returncode, status, "expected exit %d, got %d:\n%s%s"
                         % (status, p.returncode, p.stdout, p.stderr))
        self.assertIn(needle, p.stderr)
        self.assertNotIn("Traceback", p.stderr)
        return p

    def test_errors(self):
        empty = os.path.join(self.work, "empty")
        os.makedirs(empty)
        p = self._expect_error(["--sweep", empty], os.path.join(empty, "sweep.csv"))
        self.assertIn("missing", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(empty, "sweep_report.md")))
        self._expect_error(["--sweep", os.path.join(self.work, "nope")], "no such sweep folder")
        d = make_synthetic_sweep(os.path.join(self.work, "syn"), [
            ("fault1", "apism", "passive", 1, 2.0, 0.004, None), ("fault1", "apism", "passive", 2, 3.0, 0.004, None)])
        # usage errors (exit 2): --sweep with a run folder, with --healthy; neither --sweep nor a folder
        p = self._expect_error(["--sweep", d, d], "exclusive", status=2)
        self.assertIn("usage:", p.stderr)
        self._expect_error(["--sweep", d, "--healthy", d], "--healthy", status=2)
        self._expect_error([], "required", status=2)
        # sweep.md without sweep.csv's combinations, a garbled number, a row gone from sweep.csv
        csv_path, md_path = os.path.join(d, "sweep.csv"), os.path.join(d, "sweep.md")
        good_csv, good_md = self._read(csv_path), self._read(md_path)
        with open(md_path, "w") as f:
            f.write(good_md.replace("| apism |", "| smc |"))
        self._expect_error(["--sweep", d], md_path)
        with open(md_path, "w") as f:
            f.write(good_md)
        with open(csv_path, "w") as f:
            f.write(good_csv.replace("0.004", "abc", 1))
        p = self._expect_error(["--sweep", d], csv_path + ": line 2: column rms_position_error_m")
        with open(csv_path, "w") as f:
            f.write(good_csv.rstrip("\n").rsplit("\n", 1)[0] + "\n")
        self._expect_error(["--sweep", d], "1 in sweep.csv")
        os.remove(md_path)
        with open(csv_path, "w") as f:
            f.write(good_csv)
        self._expect_error(["--sweep", d], md_path)

    def test_help(self):
        p = run_report("--help")
        self.assertEqual(p.returncode, 0)
        self.assertIn("--sweep DIR", p.stdout)


def main():
    ap = argparse.ArgumentParser(add_help=False)
    ap.add_argument("--auv-report")
    ap.add_argument("--sim")
    ap.add_argument("--workdir")
    opts, rest = ap.parse_known_args()
    OPTS.auv_report, OPTS.sim, OPTS.workdir = opts.auv_report, opts.sim, opts.workdir
    if OPTS.sim and not os.path.exists(OPTS.sim):
        OPTS.sim = None
    print("auv-report: %s; run folder: %s" % (OPTS.auv_report or SCRIPT,
                                             "auv-sim " + OPTS.sim if OPTS.sim else "synthetic"))
    prog = unittest.main(argv=[sys.argv[0]] + rest, exit=False, verbosity=2)
    r = prog.result
    failed = len(r.failures) + len(r.errors)
    print("%d passed, %d failed" % (r.testsRun - failed - len(r.skipped), failed))
    return 0 if r.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
