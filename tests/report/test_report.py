#!/usr/bin/python3
"""Tests of auv-report (report/auv_report.py) on a short run folder.

Run: /usr/bin/python3 -B test_report.py --auv-report BUILD/bin/auv-report [--sim AUV_SIM]
     [--workdir DIR] [unittest args, e.g. a test class name]

With --sim (the auv-sim executable) the run folder is a real 25 s fault1 run; otherwise a
synthetic one written by make_synthetic_run() to the contract of docs/run-folder.md.
"""

import argparse
import json
import math
import os
import shutil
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
