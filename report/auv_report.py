#!/usr/bin/python3
"""auv-report: figures and a Markdown report for ODIN APISM-FTC run folders.

Reads the run-folder contract of docs/run-folder.md (timeseries.csv + metrics.json), writes
the equivalents of the paper's Figures 4-11 as PNGs and a report.md into each run folder, and,
given several folders, one comparison table (scenarios x controller modes). With --sweep DIR it
reports on the grid of `auv-sim sweep --out DIR` instead (sweep.csv + sweep.md).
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

os.environ.setdefault("MPLBACKEND", "Agg")
sys.dont_write_bytecode = True

# Headless, whatever the environment says: select Agg before pyplot is imported.
import matplotlib  # noqa: E402

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

UMAX_N = 150.0
YAW_RATE_BAND = 0.2
PAPER_EPS = 0.01
PAPER_FAULT1_RECOVERY_S = 15.0
PAPER_FAULT2_HOLD_S = 95.0
PAPER_FAULT2_HOLD_TOL_S = 5.0  # "≈95 s": pass when hold_until_s >= 90 s
DPI = 120
SYMLOG_RATIO = 20.0  # error plots switch to a symlog axis beyond 20x the band

ETA = ["x", "y", "z", "phi", "theta", "psi"]
NU = ["u", "v", "w", "p", "q", "r"]
ETA_D = ["xd", "yd", "zd", "phid", "thetad", "psid"]
ERR_ETA = ["err_" + n for n in ETA]
ERR_NU = ["err_" + n for n in NU]
CMD = ["cmd%d" % i for i in range(1, 9)]
APP = ["app%d" % i for i in range(1, 9)]
EFF = ["e%d" % i for i in range(1, 9)]
REQUIRED_COLUMNS = (["t"] + ETA + ETA_D + ERR_ETA + NU + ERR_NU + CMD + APP + EFF
                    + ["beta_hat"])

ETA_LABELS = ["x", "y", "z", "φ", "θ", "ψ"]
ETA_UNITS = ["m", "m", "m", "rad", "rad", "rad"]
NU_LABELS = ["u", "v", "w", "p", "q", "r"]
NU_UNITS = ["m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"]

FIGURES = [
    ("path3d.png", "3-D path, desired and actual", "Fig. 4 / 8"),
    ("pose_errors.png", "Position and attitude errors η̃", "Fig. 5 / 9"),
    ("velocity_errors.png", "Velocity and angular-velocity errors ν̃", "Fig. 6 / 10"),
    ("thrusters.png", "Thruster outputs, commanded and applied", "Fig. 7 / 11"),
    ("effectiveness_beta.png", "Thruster effectiveness E(t) and β̂(t)", "(not in the paper)"),
]
FIGURE_FILES = [f[0] for f in FIGURES]

CONTROLLER_NOTES = {
    "apism": "`apism`: the paper's APISM-FTC law **plus the project's reaching term** "
             "τ5 = −M̄K3⁻¹Ks·s (not in the paper; spec §3).",
    "apism-paper": "`apism-paper`: the paper's APISM-FTC law exactly as written (spec §3), "
                   "without the project's reaching term.",
    "apism-no-rbf": "`apism-no-rbf` [baseline]: the paper's law without its RBF network (τ4 = 0).",
    "smc": "`smc` [baseline]: classic sliding mode with a fixed gain and a boundary layer.",
    "pid": "`pid` [baseline]: PID on the pose error with anti-windup and restoring compensation.",
}

FAULT_COLOR = "tab:red"
LIMIT_COLOR = "tab:purple"
HOLD_COLOR = "tab:green"


NUMERIC_KEYS = ["duration_s", "fault_onset_s", "epsilon", "settle_time_s", "hold_until_s",
                "recovery_time_s", "rms_position_error_m", "rms_attitude_error_rad",
                "saturation_fraction", "chatter_sign_changes_per_s", "beta_hat_end"]


class ReportError(Exception):
    """A problem with the input that the user must fix; printed without a traceback."""


# ----------------------------------------------------------------------------- formatting

def fmt_num(v):
    """The one number format of every table (the tests rely on it)."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return str(v).lower()
    if not isinstance(v, (int, float, np.floating, np.integer)):
        return str(v)
    if not math.isfinite(float(v)):
        return str(v)
    return "%.4g" % float(v)


def fmt_s(v, none="null (never)"):
    return none if v is None else fmt_num(v) + " s"


def controller_label(ctrl):
    if ctrl == "apism":
        return "apism (paper law + project reaching term)"
    if ctrl == "apism-paper":
        return "apism-paper (paper law as written)"
    if ctrl in ("apism-no-rbf", "smc", "pid"):
        return ctrl + " (baseline)"
    return str(ctrl)


# ----------------------------------------------------------------------------- loading

class Run:
    def __init__(self, folder, metrics, cols):
        self.folder = folder
        self.m = metrics
        self.c = cols
        self.scenario = str(metrics.get("scenario"))
        self.controller = str(metrics.get("controller"))

    @property
    def t(self):
        return self.c["t"]

    def get(self, key):
        return self.m.get(key)

    def label(self):
        return "%s / %s" % (self.scenario, self.controller)


def load_metrics(folder):
    path = os.path.join(folder, "metrics.json")
    if not os.path.isfile(path):
        raise ReportError("%s: missing (every run folder needs metrics.json, see "
                          "docs/run-folder.md)" % path)
    try:
        with open(path, encoding="utf-8") as f:
            m = json.load(f)
    except json.JSONDecodeError as e:
        raise ReportError("%s: not valid JSON (%s)" % (path, e)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError("%s: cannot be read (%s)" % (path, e)) from None
    if not isinstance(m, dict):
        raise ReportError("%s: expected a JSON object at the top level" % path)
    for key in ("scenario", "controller"):
        if not isinstance(m.get(key), str):
            raise ReportError("%s: key '%s' missing or not a string" % (path, key))
    for key in NUMERIC_KEYS:
        v = m.get(key)
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
            raise ReportError("%s: key '%s' must be a number or null, is %r" % (path, key, v))
    for key in ("max_abs_eta_error_after_recovery", "max_abs_nu_error_after_recovery"):
        v = m.get(key)
        if v is not None and not (isinstance(v, list) and len(v) == 6):
            raise ReportError("%s: key '%s' must be null or a list of 6 numbers" % (path, key))
    pl = m.get("physical_limit_s")
    if pl is not None and not isinstance(pl, dict):
        raise ReportError("%s: key 'physical_limit_s' must be an object "
                          "{\"pseudo_inverse\": t|null, \"minmax\": t|null}" % path)
    return m


def load_timeseries(folder):
    path = os.path.join(folder, "timeseries.csv")
    if not os.path.isfile(path):
        raise ReportError("%s: missing (every run folder needs timeseries.csv, see "
                          "docs/run-folder.md)" % path)
    try:
        with open(path, encoding="utf-8") as f:
            header = f.readline().strip()
            if not header:
                raise ReportError("%s: empty file (no header line)" % path)
            names = [h.strip() for h in header.split(",")]
            missing = [c for c in REQUIRED_COLUMNS if c not in names]
            if missing:
                raise ReportError("%s: header lacks column(s) %s" % (path, ", ".join(missing)))
            data = np.loadtxt(f, delimiter=",", ndmin=2, dtype=float)
    except ValueError as e:
        raise ReportError("%s: garbled data (%s)" % (path, e)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError("%s: cannot be read (%s)" % (path, e)) from None
    if data.shape[0] < 2:
        raise ReportError("%s: needs at least 2 data rows, has %d" % (path, data.shape[0]))
    if data.shape[1] != len(names):
        raise ReportError("%s: header has %d columns, data rows have %d"
                          % (path, len(names), data.shape[1]))
    cols = {n: data[:, i] for i, n in enumerate(names)}
    if not np.all(np.isfinite(cols["t"])) or np.any(np.diff(cols["t"]) <= 0):
        raise ReportError("%s: column t must be finite and strictly increasing" % path)
    return cols


def load_run(folder):
    if not os.path.isdir(folder):
        raise ReportError("%s: no such run folder" % folder)
    m = load_metrics(folder)
    cols = load_timeseries(folder)
    return Run(os.path.abspath(folder), m, cols)


# ----------------------------------------------------------------------------- figures

def _vlines(ax, run, show_hold=False):
    """Fault onset on every time plot; the allocation's physical limit when inside the run."""
    onset = run.get("fault_onset_s")
    if onset is not None:
        ax.axvline(onset, color=FAULT_COLOR, ls="--", lw=1.2, zorder=5,
                   label="fault onset %.4g s" % onset)
    lim = physical_limit(run)
    if lim is not None and lim <= run.t[-1]:
        ax.axvline(lim, color=LIMIT_COLOR, ls=":", lw=1.5, zorder=5,
                   label="physical limit (%s) %.4g s" % (run.get("allocation"), lim))
    hold = run.get("hold_until_s")
    if show_hold and hold is not None and hold < run.t[-1] - 1e-9:
        ax.axvline(hold, color=HOLD_COLOR, ls="-.", lw=1.2, zorder=5, label="hold_until %.4g s" % hold)


def _title(run, what, fig_ref):
    return "%s — %s\nscenario %s, controller %s" % (
        what, fig_ref, run.scenario, controller_label(run.controller))


def _zoom_start(run):
    """Start of the tracking phase the error plots are scaled to: the settle time, but never
    after the fault onset (the response to the fault must stay on scale)."""
    st = run.get("settle_time_s")
    t0 = float(st) if st is not None else min(10.0, 0.2 * float(run.t[-1]))
    onset = run.get("fault_onset_s")
    if onset is not None:
        t0 = min(t0, float(onset))
    return t0


def _legend_below(fig, axes):
    handles, labels, seen = [], [], set()
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in seen:
                seen.add(lab)
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 6), fontsize=9,
               frameon=True)


def fig_path3d(run, healthy, out):
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the projection)
    c = run.c
    fig = plt.figure(figsize=(9, 8))
    ax = fig.add_subplot(111, projection="3d")
    ax.plot(c["xd"], c["yd"], c["zd"], color="black", ls="--", lw=1.4, label="desired ηd")
    ax.plot(c["x"], c["y"], c["z"], color="tab:blue", lw=1.6,
            label="actual, %s run" % run.scenario)
    if healthy is not None:
        h = healthy.c
        ax.plot(h["x"], h["y"], h["z"], color="tab:orange", lw=0.9,
                label="actual, healthy run (%s)" % healthy.controller)
    ax.scatter([c["x"][0]], [c["y"][0]], [c["z"][0]], color="tab:blue", marker="o", s=30,
               label="start η0")
    onset = run.get("fault_onset_s")
    if onset is not None and onset <= run.t[-1]:
        i = int(np.searchsorted(run.t, onset))
        i = min(i, len(run.t) - 1)
        ax.scatter([c["x"][i]], [c["y"][i]], [c["z"][i]], color=FAULT_COLOR, marker="X", s=70,
                   label="fault onset (t = %.4g s)" % onset, depthshade=False)
    ax.set_xlabel("x north (m)")
    ax.set_ylabel("y east (m)")
    ax.set_zlabel("z down (m)")
    ax.invert_zaxis()  # NED: depth grows downwards
    ax.set_title(_title(run, "3-D path, desired vs. actual", "cf. Fig. 4 / 8"), fontsize=11)
    ax.legend(loc="upper left", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def _error_grid(run, healthy, names, labels, units, bands, what, fig_ref, out, symbol):
    t = run.t
    t0 = _zoom_start(run)
    fig, axes = plt.subplots(3, 2, figsize=(13, 9), sharex=True)
    order = [0, 1, 2, 3, 4, 5]  # left column: translation, right column: rotation
    for k in order:
        ax = axes[k % 3, k // 3]
        y = run.c[names[k]]
        band = bands[k]
        ax.axhspan(-band, band, color="tab:green", alpha=0.12,
                   label="tolerance band (± value in each title)")
        ax.plot(t, y, color="tab:blue", lw=1.3, label="%s run" % run.scenario)
        if healthy is not None:
            ax.plot(healthy.t, healthy.c[names[k]], color="tab:orange", lw=0.8,
                    label="healthy run (%s)" % healthy.controller, zorder=3)
        _vlines(ax, run, show_hold=(symbol == "η̃"))
        # Zoom on the tracking phase: the initial transient (up to the settle time) can be
        # 50x the band and would flatten everything that matters.
        sel = t >= t0
        peak_after = float(np.nanmax(np.abs(y[sel]))) if np.any(sel) else 0.0
        if healthy is not None:
            hs = healthy.t >= t0
            if np.any(hs):
                peak_after = max(peak_after, float(np.nanmax(np.abs(healthy.c[names[k]][hs]))))
        peak_all = float(np.nanmax(np.abs(y)))
        notes = []
        if math.isfinite(peak_after) and peak_after > SYMLOG_RATIO * band:
            # Lost control (e.g. fault2 late): a linear axis would flatten the band to a line.
            # Symlog keeps ±band linear and shows the divergence logarithmically.
            ax.set_yscale("symlog", linthresh=band, linscale=1.0)
            lim = 1.3 * peak_after
            notes.append("y symlog: linear within ±%g" % band)
        else:
            lim = max(2.5 * band, 1.15 * peak_after)
        if math.isfinite(lim) and lim > 0:
            ax.set_ylim(-lim, lim)
        if peak_all > lim:
            off = t[np.abs(y) > lim]
            notes.append("off-scale at t ≈ %.3g–%.3g s (peak %.3g %s)"
                         % (off[0], off[-1], peak_all, units[k]))
        if notes:
            ax.text(0.01, 0.97, "; ".join(notes), transform=ax.transAxes, fontsize=8,
                    va="top", ha="left", color="dimgray",
                    bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.8))
        ax.set_ylabel("%s %s (%s)" % (symbol, labels[k], units[k]))
        ax.set_title("%s_%s   band ±%g %s" % (symbol, labels[k], band, units[k]), fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(t[0], t[-1])
    for ax in axes[-1, :]:
        ax.set_xlabel("time t (s)")
    fig.suptitle(_title(run, what, fig_ref), fontsize=12)
    _legend_below(fig, axes.ravel())
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def fig_pose_errors(run, healthy, out):
    eps = run.get("epsilon") or PAPER_EPS
    _error_grid(run, healthy, ERR_ETA, ETA_LABELS, ETA_UNITS, [eps] * 6,
                "Position and attitude errors η̃ = η − ηd", "cf. Fig. 5 / 9", out, "η̃")


def fig_velocity_errors(run, healthy, out):
    eps = run.get("epsilon") or PAPER_EPS
    _error_grid(run, healthy, ERR_NU, NU_LABELS, NU_UNITS, [eps] * 5 + [YAW_RATE_BAND],
                "Velocity errors ν̃ = ν − ν_c (eq. 13)", "cf. Fig. 6 / 10", out, "ν̃")


def fig_thrusters(run, out):
    t = run.t
    fig, axes = plt.subplots(4, 2, figsize=(14, 10.5), sharex=True, sharey=True)
    for i in range(8):
        ax = axes[i % 4, i // 4]
        ax.plot(t, run.c[CMD[i]], color="tab:blue", lw=0.8, label="commanded u (after clipping)")
        ax.plot(t, run.c[APP[i]], color="tab:orange", lw=0.8, alpha=0.85,
                label="applied (delivered by the thruster)")
        ax.axhline(UMAX_N, color="black", ls="--", lw=1.0, label="±umax = ±150 N", zorder=5)
        ax.axhline(-UMAX_N, color="black", ls="--", lw=1.0, zorder=5)
        _vlines(ax, run)
        ax.set_ylim(-1.15 * UMAX_N, 1.15 * UMAX_N)
        ax.set_xlim(t[0], t[-1])
        kind = "horizontal" if i < 4 else "vertical"
        ax.set_title("T%d (%s)" % (i + 1, kind), fontsize=10)
        ax.set_ylabel("thrust (N)")
        ax.grid(True, alpha=0.3)
    for ax in axes[-1, :]:
        ax.set_xlabel("time t (s)")
    sat = run.get("saturation_fraction")
    extra = "" if sat is None else "  (saturation fraction %s)" % fmt_num(sat)
    fig.suptitle(_title(run, "Thruster outputs" + extra, "cf. Fig. 7 / 11"), fontsize=12)
    _legend_below(fig, axes.ravel())
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def fig_effectiveness_beta(run, out):
    t = run.t
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(12, 8), sharex=True)
    styles = ["-", "--", "-.", ":"]
    cmap = plt.get_cmap("tab10")
    for i in range(8):
        a1.plot(t, run.c[EFF[i]], color=cmap(i), ls=styles[i % 4], lw=1.4 + 0.3 * (i % 2),
                label="e%d (T%d)" % (i + 1, i + 1))
    _vlines(a1, run)
    a1.set_ylabel("effectiveness eᵢ (–; 1 healthy, 0 dead)")
    # Lines of equal value overlap: say at the right edge which thrusters sit at which value.
    groups = {}
    for i in range(8):
        groups.setdefault(round(float(run.c[EFF[i]][-1]), 3), []).append("e%d" % (i + 1))
    txt = "at t = %.4g s:  " % t[-1] + ";  ".join(
        "%s = %s" % (",".join(v), fmt_num(k)) for k, v in sorted(groups.items()))
    a1.text(0.99, 0.04, txt, transform=a1.transAxes, ha="right", va="bottom", fontsize=9,
            bbox=dict(boxstyle="round", fc="white", ec="0.7"))
    lo = float(np.nanmin([np.nanmin(run.c[e]) for e in EFF]))
    a1.set_ylim(min(0.0, lo) - 0.05, 1.08)
    a1.set_title("Thruster effectiveness E(t) = diag(e1..e8)", fontsize=10)
    a1.grid(True, alpha=0.3)
    a1.legend(loc="lower left", ncol=4, fontsize=9)
    a2.plot(t, run.c["beta_hat"], color="tab:brown", lw=1.3, label=r"$\hat\beta(t)$")
    _vlines(a2, run)
    a2.set_ylabel(r"$\hat\beta$ (generalized force: N, N·m)")
    a2.set_xlabel("time t (s)")
    a2.set_title(r"Adaptive robust gain $\hat\beta$ ($\hat\beta_{end}$ = %s)"
                 % fmt_num(run.get("beta_hat_end")),
                 fontsize=10)
    a2.grid(True, alpha=0.3)
    a2.legend(loc="upper left", fontsize=9)
    a2.set_xlim(t[0], t[-1])
    fig.suptitle(_title(run, r"Fault state E(t) and adaptive gain $\hat\beta$(t)",
                        "not a paper figure"), fontsize=12)
    fig.tight_layout()
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def write_figures(run, healthy):
    d = run.folder
    fig_path3d(run, healthy, os.path.join(d, "path3d.png"))
    fig_pose_errors(run, healthy, os.path.join(d, "pose_errors.png"))
    fig_velocity_errors(run, healthy, os.path.join(d, "velocity_errors.png"))
    fig_thrusters(run, os.path.join(d, "thrusters.png"))
    fig_effectiveness_beta(run, os.path.join(d, "effectiveness_beta.png"))


# ----------------------------------------------------------------------------- comparisons

def physical_limit(run):
    pl = run.get("physical_limit_s")
    alloc = run.get("allocation")
    if not isinstance(pl, dict) or alloc not in pl:
        return None
    return pl.get(alloc)


def _verdict(ok):
    return "pass" if ok else "**FAIL**"


def paper_rows(run):
    """Rows (metric, value, paper figure, verdict) for the comparisons the paper supports."""
    rows = []
    sc = run.scenario
    dur = float(run.get("duration_s") or run.t[-1])
    # fault1's variants (fault1-lag: emulated thruster lag and dead band) are judged by fault1's figure.
    if sc == "fault1" or sc.startswith("fault1-"):
        rec = run.get("recovery_time_s")
        onset = run.get("fault_onset_s")
        # A run that ends less than 15 s after the fault cannot fail "recovered within 15 s".
        too_short = (rec is None and onset is not None
                     and dur - float(onset) < PAPER_FAULT1_RECOVERY_S)
        na = "n/a (run ends %s s after the fault)" % fmt_num(dur - float(onset or 0))
        rows.append(("recovery_time_s", fmt_s(rec, "null (never recovered)"),
                     "≤ %g s after the fault" % PAPER_FAULT1_RECOVERY_S,
                     na if too_short else
                     _verdict(rec is not None and rec <= PAPER_FAULT1_RECOVERY_S)))
        me = run.get("max_abs_eta_error_after_recovery")
        mn = run.get("max_abs_nu_error_after_recovery")
        if me is None and mn is None:
            rows.append(("max |η̃ᵢ|, max |ν̃ᵢ| after recovery",
                         "null (never recovered)",
                         "≤ %g (yaw-rate error ≤ %g)" % (PAPER_EPS, YAW_RATE_BAND),
                         na if too_short else _verdict(False)))
            return rows
        for i in range(6):
            v = None if me is None else me[i]
            rows.append(("max |η̃_%s| after recovery" % ETA_LABELS[i],
                         "null" if v is None else "%s %s" % (fmt_num(v), ETA_UNITS[i]),
                         "≤ %g" % PAPER_EPS, _verdict(v is not None and abs(v) <= PAPER_EPS)))
        for i in range(6):
            v = None if mn is None else mn[i]
            band = YAW_RATE_BAND if i == 5 else PAPER_EPS
            rows.append(("max |ν̃_%s| after recovery" % NU_LABELS[i],
                         "null" if v is None else "%s %s" % (fmt_num(v), NU_UNITS[i]),
                         "≤ %g" % band, _verdict(v is not None and abs(v) <= band)))
    elif sc == "fault2":
        hold = run.get("hold_until_s")
        crit = "≈ %g s (pass if ≥ %g s: at least the paper's)" % (PAPER_FAULT2_HOLD_S,
                                             PAPER_FAULT2_HOLD_S - PAPER_FAULT2_HOLD_TOL_S)
        if hold is not None and hold >= dur - 1e-6 and dur < PAPER_FAULT2_HOLD_S:
            verdict = "n/a (run ends at %s s, before %g s)" % (fmt_num(dur), PAPER_FAULT2_HOLD_S)
        else:
            verdict = _verdict(hold is not None
                               and hold >= PAPER_FAULT2_HOLD_S - PAPER_FAULT2_HOLD_TOL_S)
        rows.append(("hold_until_s (|η̃ᵢ| ≤ ε without a break)",
                     fmt_s(hold, "null (never settled)"), crit, verdict))
        # "velocity errors ≤ 0.2 before 95 s": computed here from the time series.
        t = run.t
        t0 = _zoom_start(run)
        sel = (t >= t0) & (t <= PAPER_FAULT2_HOLD_S)
        if np.any(sel):
            v = max(float(np.nanmax(np.abs(run.c[n][sel]))) for n in ERR_NU)
            rows.append(("max |ν̃ᵢ| from %s s to %s s (from timeseries.csv)"
                         % (fmt_num(t0), fmt_num(min(PAPER_FAULT2_HOLD_S, float(t[sel][-1])))),
                         fmt_num(v) + " (m/s, rad/s)", "≤ 0.2 before 95 s", _verdict(v <= 0.2)))
    return rows


def overall_verdict(rows):
    vs = [r[3] for r in rows]
    if not vs:
        return "—"
    if any("FAIL" in v for v in vs):
        return "FAIL"
    if all(v == "pass" for v in vs):
        return "pass"
    if any(v == "pass" for v in vs):
        return "pass where comparable (some n/a)"
    return "n/a"


# ----------------------------------------------------------------------------- report.md

def _md_table(header, rows):
    esc = [str(h).replace("|", "\\|") for h in header]
    out = ["| " + " | ".join(esc) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c).replace("|", "\\|") for c in r) + " |")
    return "\n".join(out)


def metrics_rows(run):
    """The spec §5 metrics as (key, value) pairs, formatted with fmt_num."""
    m = run.m
    rows = []

    def add(key, unit=""):
        v = m.get(key)
        rows.append((key, "null" if v is None else fmt_num(v) + unit))

    add("duration_s", " s")
    add("fault_onset_s", " s")
    add("epsilon")
    add("settle_time_s", " s")
    add("hold_until_s", " s")
    add("recovery_time_s", " s")
    for key, labels, units in (("max_abs_eta_error_after_recovery", ETA_LABELS, ETA_UNITS),
                               ("max_abs_nu_error_after_recovery", NU_LABELS, NU_UNITS)):
        v = m.get(key)
        rows.append((key, "null" if v is None else ", ".join(
            "%s %s %s" % (labels[i], fmt_num(v[i]), units[i]) for i in range(6))))
    add("rms_position_error_m", " m")
    add("rms_attitude_error_rad", " rad")
    add("saturation_fraction")
    add("chatter_sign_changes_per_s", " /s")
    add("beta_hat_end")
    add("allocation")
    pl = m.get("physical_limit_s")
    if isinstance(pl, dict):
        rows.append(("physical_limit_s", ", ".join(
            "%s: %s" % (k, fmt_s(v, "null (not within the run)")) for k, v in pl.items())))
    return rows


def physical_limit_section(run):
    pl = run.get("physical_limit_s")
    if not isinstance(pl, dict):
        return None
    alloc = run.get("allocation")
    lim = physical_limit(run)
    hold = run.get("hold_until_s")
    dur = float(run.get("duration_s") or run.t[-1])
    lines = ["## Physical limit of the allocation", ""]
    lines.append("The fault's e(t)·umax can no longer supply the reference's need after the "
                 "*physical limit* of the allocation (spec §4). This run used allocation "
                 "**`%s`**." % alloc)
    lines.append("")
    rows = []
    for k, v in pl.items():
        rows.append(("physical_limit_s[%s]%s" % (k, " (used)" if k == alloc else ""),
                     fmt_s(v, "null (not within the run)")))
    rows.append(("hold_until_s", fmt_s(hold, "null (never settled)")))
    if lim is not None and hold is not None:
        rows.append(("hold_until_s / physical limit", "%s %%" % fmt_num(100.0 * hold / lim)))
        rows.append(("physical limit − hold_until_s", "%s s" % fmt_num(lim - hold)))
    elif lim is None and hold is not None:
        rows.append(("hold_until_s vs. limit",
                     "limit not reached within the run (%s s); held %s of %s s"
                     % (fmt_num(dur), fmt_s(hold), fmt_num(dur))))
    lines.append(_md_table(["figure", "value"], rows))
    lines.append("")
    if lim is not None and hold is not None:
        if hold >= lim - 1e-6:
            lines.append("The run held the pose band up to the physical limit of `%s`." % alloc)
        else:
            lines.append("The run lost the pose band %s s before the physical limit of `%s` "
                         "(%s %% of it)." % (fmt_num(lim - hold), alloc,
                                              fmt_num(100.0 * hold / lim)))
        lines.append("")
    return "\n".join(lines)


def write_report(run, healthy):
    d = run.folder
    rows = paper_rows(run)
    L = []
    L.append("# Run report — scenario `%s`, controller `%s`" % (run.scenario, run.controller))
    L.append("")
    L.append("Run folder: `%s`" % d)
    L.append("")
    note = CONTROLLER_NOTES.get(run.controller)
    L.append("> Controller modes: " + CONTROLLER_NOTES["apism"] + " " +
             CONTROLLER_NOTES["apism-paper"])
    if note is None:
        L.append(">")
        L.append("> This run's controller `%s` is neither of these." % run.controller)
    L.append("")
    if healthy is not None:
        L.append("Healthy reference overlaid in the figures: `%s` (controller `%s`)."
                 % (healthy.folder, healthy.controller))
        L.append("")
    failure = run.get("failure") if run.get("valid") is False else None
    if failure is not None:
        L.append("**This run is not valid: %s.** It was stopped at t = %s s; no figure below is a "
                 "result (metrics.json holds nulls)." % (failure.get("reason", "?"),
                                                         fmt_num(failure.get("time_s"))))
        L.append("")
    L.append("## Against the paper")
    L.append("")
    if rows and failure is None:
        L.append(_md_table(["metric", "this run", "paper", "pass/fail"], rows))
        L.append("")
        L.append("Overall: **%s**." % overall_verdict(rows))
        onset = run.get("fault_onset_s")
        dur = float(run.get("duration_s") or run.t[-1])
        if onset is not None and dur - onset < 30:
            L.append("")
            L.append("Caveat: the run ends %s s after the fault, so the after-recovery figures "
                     "cover only a short window." % fmt_num(dur - onset))
    elif failure is not None:
        L.append("No comparison: the run is not valid.")
    else:
        L.append("The paper reports no figure to compare for scenario `%s` "
                 "(it states acceptance figures for fault1 and fault2 only)." % run.scenario)
    L.append("")
    L.append("## Metrics (spec §5, from metrics.json)")
    L.append("")
    L.append(_md_table(["key", "value"], metrics_rows(run)))
    L.append("")
    sec = physical_limit_section(run)
    if sec:
        L.append(sec)
    L.append("## Figures")
    L.append("")
    L.append("Time plots mark the fault onset (red dashed)"
             " and, when it falls inside the run, the physical limit of the allocation "
             "(purple dotted), and the pose-error plots the end of the hold (green dash-dot). "
             "Error plots shade the ±ε band (yaw-rate error: ±%g) and zoom on the tracking "
             "phase from the settle time (the initial transient runs off-scale, noted in the "
             "panel); a panel whose error later exceeds %gx its band switches to a symlog "
             "axis, linear within the band." % (YAW_RATE_BAND, SYMLOG_RATIO))
    L.append("")
    for fname, what, ref in FIGURES:
        L.append("### %s — %s" % (what, ref))
        L.append("")
        L.append("![%s](%s)" % (what, fname))
        L.append("")
    path = os.path.join(d, "report.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(L))
    return path


# ----------------------------------------------------------------------------- comparison

def _headline(run):
    sc = run.scenario
    if sc == "fault1":
        return "recovery %s" % fmt_s(run.get("recovery_time_s"), "never")
    if sc == "fault2":
        s = "hold until %s" % fmt_s(run.get("hold_until_s"), "never")
        lim = physical_limit(run)
        if lim is not None:
            s += " (limit %s)" % fmt_s(lim)
        return s
    return "settle %s, hold until %s" % (fmt_s(run.get("settle_time_s"), "never"),
                                         fmt_s(run.get("hold_until_s"), "never"))


def write_comparison(runs, out_path):
    out_dir = os.path.dirname(os.path.abspath(out_path))
    allocs = set(r.get("allocation") for r in runs)

    def col_key(r):
        return r.controller if len(allocs) <= 1 else "%s · %s" % (r.controller,
                                                                  r.get("allocation"))

    scen_order = []
    for pref in ("healthy", "fault1", "fault2"):
        if any(r.scenario == pref for r in runs):
            scen_order.append(pref)
    for r in runs:
        if r.scenario not in scen_order:
            scen_order.append(r.scenario)
    cols = []
    for pref in ("apism", "apism-paper"):
        for r in runs:
            k = col_key(r)
            if r.controller == pref and k not in cols:
                cols.append(k)
    for r in runs:
        if col_key(r) not in cols:
            cols.append(col_key(r))

    L = ["# Run comparison", ""]
    L.append("> " + CONTROLLER_NOTES["apism"] + " " + CONTROLLER_NOTES["apism-paper"])
    L.append("")
    L.append("## Headline (scenario × controller mode) — verdict against the paper")
    L.append("")
    grid = []
    for sc in scen_order:
        row = [sc]
        for ck in cols:
            cell = []
            for r in runs:
                if r.scenario == sc and col_key(r) == ck:
                    v = overall_verdict(paper_rows(r))
                    cell.append(_headline(r) + ("" if v == "—" else " — **%s**" % v))
            row.append("<br>".join(cell) if cell else "—")
        grid.append(row)
    L.append(_md_table(["scenario"] + cols, grid))
    L.append("")
    L.append("## Key metrics")
    L.append("")
    hdr = ["scenario", "controller", "allocation", "duration (s)", "settle (s)",
           "hold until (s)", "recovery (s)", "max |η̃| after rec.", "max |ν̃| (u..q) after rec.",
           "max |r̃| after rec.", "rms pos (m)", "rms att (rad)", "sat. frac.",
           "chatter (/s)", "β̂ end", "phys. limit (s)", "paper", "report"]
    flat = []
    for r in sorted(runs, key=lambda r: (scen_order.index(r.scenario), cols.index(col_key(r)))):
        me = r.get("max_abs_eta_error_after_recovery")
        mn = r.get("max_abs_nu_error_after_recovery")
        flat.append([
            r.scenario, r.controller, r.get("allocation") or "null",
            fmt_num(r.get("duration_s")), fmt_num(r.get("settle_time_s")),
            fmt_num(r.get("hold_until_s")), fmt_num(r.get("recovery_time_s")),
            "null" if me is None else fmt_num(max(abs(v) for v in me)),
            "null" if mn is None else fmt_num(max(abs(v) for v in mn[:5])),
            "null" if mn is None else fmt_num(abs(mn[5])),
            fmt_num(r.get("rms_position_error_m")), fmt_num(r.get("rms_attitude_error_rad")),
            fmt_num(r.get("saturation_fraction")), fmt_num(r.get("chatter_sign_changes_per_s")),
            fmt_num(r.get("beta_hat_end")), fmt_num(physical_limit(r)),
            overall_verdict(paper_rows(r)),
            "[report](%s)" % os.path.relpath(os.path.join(r.folder, "report.md"), out_dir),
        ])
    L.append(_md_table(hdr, flat))
    L.append("")
    L.append("Paper figures: fault1 recovered within 15 s, then |η̃ᵢ| ≤ 0.01 and |ν̃ᵢ| ≤ 0.01 "
             "(yaw rate ≤ 0.2); fault2 |η̃ᵢ| ≤ 0.01 until ≈95 s. `null`: never reached / "
             "not applicable.")
    text = "\n".join(L) + "\n"
    with open(out_path, "w", encoding="utf-8") as f:
        f.write(text)
    return text


# ----------------------------------------------------------------------------- sweep

SWEEP_KEY = ["scenario", "controller", "allocation", "ftc", "lag_s", "sensor_noise"]
# The figures the report reads. auv-sim sweep names its columns (sim/sweep.cpp): every one besides the key, the
# seed and the skip reason is a number or null, and is parsed so, whether the report reads it or not.
SWEEP_USED = ["valid", "pose_recovery_time_s", "rms_position_error_m", "fdi_isolation_time_s"]
SWEEP_COLUMNS = SWEEP_KEY + ["seed"] + SWEEP_USED + ["skipped"]
# sweep.md's table columns the report relies on: the combination key and the fault flag ("—" when no fault).
SWEEP_MD_COLUMNS = ["scenario", "controller", "allocation", "FTC", "thrust lag", "sensor noise", "pose recovery"]
SWEEP_FIGURES = [
    ("sweep_recovery.png", "Pose recovery after the fault, per combination"),
    ("sweep_rms.png", "RMS position error, per combination"),
    ("sweep_fdi.png", "FDI isolation time (ftc = fdi), per combination"),
]
SWEEP_FIGURE_FILES = [f[0] for f in SWEEP_FIGURES]
FTC_COLORS = {"passive": "tab:blue", "active": "tab:orange", "fdi": "tab:green"}
CONTROLLER_COLORS = {"apism": "tab:blue", "apism-paper": "tab:cyan", "apism-no-rbf": "tab:olive",
                     "smc": "tab:purple", "pid": "tab:brown"}
NEVER_COLOR = "tab:red"
ROW_IN = 0.3  # figure height per combination (inches): 40 rows stay readable at fontsize 8


class SweepCombo:
    """One combination of the grid (sweep.md's row): its runs over the seeds, in sweep.csv's order."""

    def __init__(self, key, order):
        self.key = key
        self.scenario, self.controller, self.allocation, self.ftc, self.lag, self.noise = key
        self.order = order
        self.rows = []
        self.faulted = False  # from sweep.md: its pose-recovery cell is "—" when the scenario has no fault

    def values(self, col):
        return [r[col] for r in self.rows]

    def label(self, dims):
        parts = {"controller": self.controller, "allocation": self.allocation, "ftc": self.ftc,
                 "lag_s": "lag %s s" % self.lag, "sensor_noise": "noise %s" % self.noise}
        return " / ".join(parts[d] for d in dims)


class Spread:
    """sweep.md's cell: median [min, max] of the present values, and how many seeds never got there."""

    def __init__(self, values):
        present = [v for v in values if v is not None]
        self.n = len(values)
        self.never = self.n - len(present)
        self.median = statistics.median(present) if present else None
        self.lo = min(present) if present else None
        self.hi = max(present) if present else None
        # Ranking median: a seed that never got there counts as +inf, so a combination that most seeds
        # never bring back cannot win on the few that did.
        self.rank = statistics.median([math.inf if v is None else v for v in values]) if values else math.inf


def _sweep_number(path, line, col, text):
    if text == "null":
        return None
    try:
        v = float(text)
    except ValueError:
        raise ReportError("%s: line %d: column %s is %r, not a number or null" % (path, line, col, text)) from None
    if not math.isfinite(v):
        raise ReportError("%s: line %d: column %s is %r, not a finite number" % (path, line, col, text))
    return v


def load_sweep_csv(path):
    """Rows of sweep.csv as dicts (numbers parsed, "null" as None); a skipped row keeps only its key."""
    if not os.path.isfile(path):
        raise ReportError("%s: missing (auv-sim sweep --out DIR writes it)" % path)
    try:
        with open(path, encoding="utf-8", newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if not header:
                raise ReportError("%s: empty file (no header line)" % path)
            header = [h.strip() for h in header]
            missing = [c for c in SWEEP_COLUMNS if c not in header]
            if missing:
                raise ReportError("%s: header lacks column(s) %s" % (path, ", ".join(missing)))
            numeric = [c for c in header if c not in SWEEP_KEY + ["seed", "skipped"]]
            rows = []
            for cells in reader:
                line = reader.line_num
                if not cells:
                    continue
                if len(cells) != len(header):
                    raise ReportError("%s: line %d has %d fields, the header %d"
                                      % (path, line, len(cells), len(header)))
                raw = dict(zip(header, (c.strip() for c in cells)))
                r = {c: raw[c] for c in SWEEP_KEY + ["seed", "skipped"]}
                for c in SWEEP_KEY:
                    if not r[c]:
                        raise ReportError("%s: line %d: column %s is empty" % (path, line, c))
                if not r["seed"].isdigit():
                    raise ReportError("%s: line %d: column seed is %r, not an unsigned integer"
                                      % (path, line, r["seed"]))
                if r["skipped"]:
                    rows.append(r)  # a refused combination: no metrics to read
                    continue
                for c in numeric:
                    r[c] = _sweep_number(path, line, c, raw[c])
                for c in ("lag_s", "sensor_noise"):
                    if _sweep_number(path, line, c, r[c]) is None:
                        raise ReportError("%s: line %d: column %s is null in a run that was not skipped"
                                          % (path, line, c))
                rows.append(r)
    except csv.Error as e:
        raise ReportError("%s: garbled CSV (%s)" % (path, e)) from None
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError("%s: cannot be read (%s)" % (path, e)) from None
    if not rows:
        raise ReportError("%s: no rows (the header alone)" % path)
    return rows


def load_sweep_md(path):
    """sweep.md: its lines (embedded verbatim) and its table's data rows as {column: cell}."""
    if not os.path.isfile(path):
        raise ReportError("%s: missing (auv-sim sweep --out DIR writes it beside sweep.csv)" % path)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise ReportError("%s: cannot be read (%s)" % (path, e)) from None
    lines = text.splitlines()

    def cells(line):
        return [c.strip() for c in line.strip().strip("|").split("|")]

    start = next((i for i in range(len(lines) - 1) if lines[i].startswith("|")
                  and set(lines[i + 1].replace("|", "").strip()) <= set("-: ") and "-" in lines[i + 1]), None)
    if start is None:
        raise ReportError("%s: no Markdown table (header and |---| line) found" % path)
    end = start + 2
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    header = cells(lines[start])
    missing = [c for c in SWEEP_MD_COLUMNS if c not in header]
    if missing:
        raise ReportError("%s: the table lacks column(s) %s" % (path, ", ".join(missing)))
    data = []
    for i in range(start + 2, end):
        c = cells(lines[i])
        if len(c) != len(header):
            raise ReportError("%s: line %d has %d cells, the table header %d" % (path, i + 1, len(c), len(header)))
        data.append(dict(zip(header, c)))
    return {"lines": lines, "rows": data}


def _num_key(text, unit=""):
    """A lag or noise as a float, for matching sweep.md's "0.2 s" with sweep.csv's "0.2"."""
    t = text[:-len(unit)] if unit and text.endswith(unit) else text
    try:
        return float(t)
    except ValueError:
        return t


class Sweep:
    """A sweep folder: sweep.csv's rows grouped into sweep.md's combinations, the two checked against each other."""

    def __init__(self, folder):
        if not os.path.isdir(folder):
            raise ReportError("%s: no such sweep folder" % folder)
        self.folder = os.path.abspath(folder)
        self.csv_path = os.path.join(self.folder, "sweep.csv")
        self.md_path = os.path.join(self.folder, "sweep.md")
        self.rows = load_sweep_csv(self.csv_path)
        self.md = load_sweep_md(self.md_path)
        self.skipped = [r for r in self.rows if r["skipped"]]
        self.runs = [r for r in self.rows if not r["skipped"]]
        self.combos = []
        by_key = {}
        for r in self.runs:
            key = tuple(r[c] for c in SWEEP_KEY)
            if key not in by_key:
                by_key[key] = SweepCombo(key, len(self.combos))
                self.combos.append(by_key[key])
            by_key[key].rows.append(r)
        self._match_md()
        self.scenarios = _distinct(r["scenario"] for r in self.rows)

    def _match_md(self):
        """sweep.md must be the table of this sweep.csv: the same combinations, in the same order."""
        def key(parts):  # lag and noise as numbers: sweep.md writes the lag as "0.2 s"
            return tuple(parts[:4]) + (_num_key(parts[4], " s"), _num_key(parts[5]))

        md_raw = [[r["scenario"], r["controller"], r["allocation"], r["FTC"], r["thrust lag"], r["sensor noise"]]
                  for r in self.md["rows"]]
        csv_raw = [list(c.key[:4]) + ["%s s" % c.lag, c.noise] for c in self.combos]
        md_keys, csv_keys = [key(k) for k in md_raw], [key(k) for k in csv_raw]
        if md_keys != csv_keys:
            only_md = [" / ".join(r) for r, k in zip(md_raw, md_keys) if k not in csv_keys]
            only_csv = [" / ".join(r) for r, k in zip(csv_raw, csv_keys) if k not in md_keys]
            if only_md or only_csv:
                what = "combination %s is in %s only" % ((only_md or only_csv)[0],
                                                        "sweep.md" if only_md else "sweep.csv")
            elif len(md_keys) != len(csv_keys):
                what = "%d table rows for %d combinations in sweep.csv" % (len(md_keys), len(csv_keys))
            else:
                what = "its rows are in another order than sweep.csv's combinations"
            raise ReportError("%s: not the table of %s (%s); rerun auv-sim sweep"
                              % (self.md_path, self.csv_path, what))
        for c, r in zip(self.combos, self.md["rows"]):
            c.faulted = r["pose recovery"] != "—"
            # "diverged k/n": n is the combination's number of runs, a check that no row went missing.
            n = r.get("diverged", "").rpartition("/")[2]
            if n.isdigit() and int(n) != len(c.rows):
                raise ReportError("%s: not the table of %s (%s has %s runs there, %d in sweep.csv); rerun "
                                  "auv-sim sweep" % (self.md_path, self.csv_path, " / ".join(
                                      list(c.key[:4]) + ["%s s" % c.lag, c.noise]), n, len(c.rows)))

    def in_scenario(self, sc, ftc=None):
        return [c for c in self.combos if c.scenario == sc and (ftc is None or c.ftc == ftc)]

    def faulted(self, sc):
        return any(c.faulted for c in self.in_scenario(sc))

    def varying_dims(self, combos):
        """The key columns that differ among these combinations (the others go into the title)."""
        dims = [d for d in SWEEP_KEY[1:] if len(_distinct(getattr(c, _ATTR[d]) for c in combos)) > 1]
        return dims or ["controller"]


_ATTR = {"controller": "controller", "allocation": "allocation", "ftc": "ftc", "lag_s": "lag",
         "sensor_noise": "noise"}


def _distinct(values):
    out = []
    for v in values:
        if v not in out:
            out.append(v)
    return out


def _fmt_list(values, unit=""):
    return ", ".join("%s%s" % (v, unit) for v in values)


def _const_note(combos, dims):
    """What every combination of a figure shares, for its title."""
    names = {"controller": "controller %s", "allocation": "allocation %s", "ftc": "FTC %s",
             "lag_s": "thrust lag %s s", "sensor_noise": "sensor noise %s"}
    parts = [names[d] % getattr(combos[0], _ATTR[d]) for d in SWEEP_KEY[1:] if d not in dims]
    return ("all runs: " + ", ".join(parts)) if parts else ""


def _legend_patches(fig, colors, extra):
    from matplotlib.patches import Patch
    handles = [Patch(facecolor=c, label=k) for k, c in colors] + extra
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 6), fontsize=9, frameon=True)


def _never_patch(label):
    from matplotlib.patches import Patch
    return Patch(facecolor="mistyrose", edgecolor=NEVER_COLOR, hatch="///", label=label)


def _spread(combo, col, scale=1.0):
    return Spread([None if v is None else v * scale for v in combo.values(col)])


def _axis_range(combos, col, scale, log):
    """(left, top) of the x axis for these combinations: room right of the largest whisker for its label."""
    stats = [_spread(c, col, scale) for c in combos]
    his = [s.hi for s in stats if s.hi is not None]
    los = [s.lo for s in stats if s.lo is not None and s.lo > 0]
    if not his:
        return None
    if log:
        return (10 ** math.floor(math.log10(min(los))) if los else 1e-3), 3.0 * max(his)
    return 0.0, (1.3 * max(his) if max(his) > 0 else 1.0)


def _hbars(ax, combos, labels, col, scale, unit, colour, log, never_word, fig_range, shared):
    """One horizontal bar per combination: the median over its seeds, whiskers min-max. A combination
    with a seed that never got there is a hatched bar to the axis end, labelled "never k/n" (with the
    whisker of the seeds that did). The x axis is the panel's own unless shared; a panel where no seed
    got there takes the figure's (fig_range)."""
    stats = [_spread(c, col, scale) for c in combos]
    left, top = fig_range if shared else (_axis_range(combos, col, scale, log) or fig_range)
    for i, (c, s) in enumerate(zip(combos, stats)):
        color = colour(c)
        if s.never:
            ax.barh(i, top - left, left=left, height=0.7, facecolor="mistyrose", edgecolor=NEVER_COLOR,
                    hatch="///", lw=0.8)
        elif s.median is not None:
            ax.barh(i, max(s.median, left) - left, left=left, height=0.7, color=color)
        if s.median is not None:
            ax.errorbar([max(s.median, left)], [i], xerr=[[s.median - max(s.lo, left)], [s.hi - s.median]],
                        fmt="o" if s.never else "|", color=color if s.never else "black", ecolor="black",
                        capsize=3, ms=5 if s.never else 8, lw=1.0, zorder=4)
        text = "" if s.median is None else fmt_num(s.median) + unit
        if s.never:
            text = "%s %d/%d" % (never_word, s.never, s.n) + ("" if s.median is None else
                                                              " (the others: median %s)" % text)
            x = left * (top / left) ** 0.98 if log else top * 0.98
            ax.text(x, i, text, ha="right", va="center", fontsize=8, color=NEVER_COLOR,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.85), zorder=5)
        else:
            x = max(s.hi, left) * (1.15 if log else 1.0) + (0.0 if log else 0.01 * top)
            ax.text(x, i, text, ha="left", va="center", fontsize=8, zorder=5)
    ax.set_xscale("log" if log else "linear")
    ax.set_xlim(left, top)
    ax.set_ylim(len(combos) - 0.5, -0.5)  # first combination on top, as in sweep.md
    ax.set_yticks(range(len(combos)))
    ax.set_yticklabels(labels, fontsize=8)
    ax.grid(True, axis="x", alpha=0.3, which="both" if log else "major")


def _sweep_figure(sweep, panels, col, unit, xlabel, title, out, colour, legend, never_word, never_legend,
                  scale=1.0, log=False, sharex=False):
    """A stack of panels (scenario, combinations), each as tall as its number of combinations."""
    every = [c for _, combos in panels for c in combos]
    dims = sweep.varying_dims(every)
    rows = [len(combos) for _, combos in panels]
    height = sum(ROW_IN * n + 0.9 for n in rows) + 1.3
    fig_range = _axis_range(every, col, scale, log) or ((1e-3, 1.0) if log else (0.0, 1.0))
    fig, axes = plt.subplots(len(panels), 1, figsize=(12, height), squeeze=False, sharex=sharex,
                             gridspec_kw={"height_ratios": [n + 3 for n in rows]})
    for ax, (sc, combos) in zip(axes[:, 0], panels):
        _hbars(ax, combos, [c.label(dims) for c in combos], col, scale, unit, colour, log, never_word,
               fig_range, sharex)
        ax.set_title("scenario %s" % sc, fontsize=10, loc="left")
        ax.set_xlabel(xlabel, fontsize=9)
    note = _const_note(every, dims)
    fig.suptitle("%s — %s\nmedian over the seeds, whiskers min–max%s" % (
        os.path.basename(sweep.folder), title, "; " + note if note else ""), fontsize=11,
        y=1 - 0.08 / height, va="top")  # a fixed distance from the top whatever the figure's height
    # The hatched entry only where a hatched bar is drawn: otherwise it reads as a claim about the sweep.
    hatched = any(_spread(c, col).never for c in every)
    _legend_patches(fig, legend, [_never_patch(never_legend)] if hatched else [])
    fig.tight_layout(rect=(0, 0.45 / height, 1, 1))
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def write_sweep_figures(sweep):
    """The sweep's PNGs that apply; returns [(file name, caption)] of those written."""
    written = []
    fault_sc = [sc for sc in sweep.scenarios if sweep.in_scenario(sc) and sweep.faulted(sc)]
    ftcs = _distinct(c.ftc for c in sweep.combos)
    ftc_legend = [(f, FTC_COLORS.get(f, "tab:gray")) for f in ftcs]
    by_ftc = lambda c: FTC_COLORS.get(c.ftc, "tab:gray")  # noqa: E731
    if fault_sc:
        _sweep_figure(sweep, [(sc, sweep.in_scenario(sc)) for sc in fault_sc], "pose_recovery_time_s", " s",
                      "pose recovery after the fault (s; 0: the pose band never broke)",
                      "pose recovery time after the fault", os.path.join(sweep.folder, "sweep_recovery.png"),
                      by_ftc, ftc_legend, "never", "some seed never recovered: \"never k/n\"")
        written.append(SWEEP_FIGURES[0])
    panels = [(sc, sweep.in_scenario(sc)) for sc in sweep.scenarios if sweep.in_scenario(sc)]
    if panels:
        # RMS position is null only for a run that diverged (metrics.json holds nulls then).
        _sweep_figure(sweep, panels, "rms_position_error_m", " mm", "RMS position error (mm, log scale)",
                      "RMS position error", os.path.join(sweep.folder, "sweep_rms.png"), by_ftc, ftc_legend,
                      "diverged", "some seed diverged (RMS null): \"diverged k/n\"", scale=1e3, log=True,
                      sharex=True)
        written.append(SWEEP_FIGURES[1])
    fdi_panels = [(sc, sweep.in_scenario(sc, "fdi")) for sc in fault_sc if sweep.in_scenario(sc, "fdi")]
    fdi_path = os.path.join(sweep.folder, "sweep_fdi.png")
    if fdi_panels:
        ctrls = _distinct(c.controller for _, combos in fdi_panels for c in combos)
        _sweep_figure(sweep, fdi_panels, "fdi_isolation_time_s", " s",
                      "FDI isolation time after the fault (s; all eight |ê_i − e_i| ≤ 0.05 to the end)",
                      "FDI isolation time (ftc = fdi)", fdi_path,
                      lambda c: CONTROLLER_COLORS.get(c.controller, "tab:gray"),
                      [(k, CONTROLLER_COLORS.get(k, "tab:gray")) for k in ctrls], "never",
                      "some seed never isolated: \"never k/n\"")
        written.append(SWEEP_FIGURES[2])
    elif os.path.exists(fdi_path):
        os.remove(fdi_path)  # an earlier sweep's figure in this folder; it would not match this sweep.csv
    return written


def _rms_rank(combo):
    """Median RMS position over all seeds, a diverged one (RMS null) counting as +inf, as for recovery."""
    return _spread(combo, "rms_position_error_m").rank


def best_per_scenario(sweep):
    """[(scenario, faulted, combination, recovery Spread or None, rms Spread)], one per scenario with runs.

    Fault scenarios: the lowest ranking median of pose recovery (a seed that never recovered counts as
    +inf), ties by the median RMS position (a diverged seed: +inf), then the first in sweep.csv. Others: the
    lowest median RMS position."""
    out = []
    for sc in sweep.scenarios:
        combos = sweep.in_scenario(sc)
        if not combos:
            continue
        faulted = sweep.faulted(sc)
        if faulted:
            best = min(combos, key=lambda c: (_spread(c, "pose_recovery_time_s").rank, _rms_rank(c), c.order))
        else:
            best = min(combos, key=lambda c: (_rms_rank(c), c.order))
        out.append((sc, faulted, best, Spread(best.values("pose_recovery_time_s")) if faulted else None,
                    Spread(best.values("rms_position_error_m"))))
    return out


def _mm(v):
    return "diverged" if math.isinf(v) else fmt_num(v * 1e3) + " mm"


def best_line(sc, faulted, combo, rec, rms):
    """One "per scenario" line (the tests rebuild it from sweep.csv)."""
    name = "`%s / %s / %s / lag %s s`" % (combo.controller, combo.allocation, combo.ftc, combo.lag)
    if faulted:
        med = "never" if math.isinf(rec.rank) else fmt_num(rec.rank) + " s"
        return ("- **%s**: best pose recovery %s — median %s, never recovered %d/%d seeds "
                "(median RMS position %s)" % (sc, name, med, rec.never, rec.n, _mm(rms.rank)))
    return "- **%s** (no fault): best RMS position %s — median %s over %d seeds" % (
        sc, name, _mm(rms.rank), rms.n)


def write_sweep_report(sweep, figures, no_figures):
    rows, runs = sweep.rows, sweep.runs
    diverged = sum(1 for r in runs if r["valid"] == 0)
    L = ["# Sweep report — `%s`" % os.path.basename(sweep.folder), ""]
    L.append("Sweep folder: `%s` (`sweep.csv`, `sweep.md` written by `auv-sim sweep`)." % sweep.folder)
    L.append("")
    notes = [CONTROLLER_NOTES[c] for c in _distinct(r["controller"] for r in rows) if c in CONTROLLER_NOTES]
    if notes:
        L.append("> Controller modes: " + " ".join(notes))
        L.append("")
    L.append("## Grid")
    L.append("")
    L.append("- rows in sweep.csv: %d — runs: %d (%d diverged), skipped: %d (combinations the configuration "
             "refuses)" % (len(rows), len(runs), diverged, len(sweep.skipped)))
    L.append("- combinations run: %d (each a row of the table below, over its seeds)" % len(sweep.combos))
    for title, col, unit in (("scenarios", "scenario", ""), ("controllers", "controller", ""),
                             ("allocations", "allocation", ""), ("FTC modes", "ftc", ""),
                             ("seeds", "seed", ""), ("thrust lags", "lag_s", " s"),
                             ("sensor noise σ", "sensor_noise", "")):
        # A skipped row's lag and noise are "null" when the scenario's own were asked for: not a value.
        vals = _distinct(r[col] for r in rows if r[col] != "null")
        L.append("- %s (%d): %s" % (title, len(vals), _fmt_list(vals, unit)))
    reasons = {}
    for r in sweep.skipped:
        reasons[r["skipped"]] = reasons.get(r["skipped"], 0) + 1
    for why, n in reasons.items():
        L.append("- skipped %d: %s" % (n, why))
    L.append("")
    L.append("## Per scenario")
    L.append("")
    L.append("Fault scenarios: the combination (controller / allocation / FTC / lag) with the lowest median "
             "pose recovery over all its seeds, a seed that never recovered counting as infinitely late (so its "
             "median may differ from the table's, which is over the seeds that recovered); ties by the median RMS "
             "position, then the first in sweep.csv. Scenarios without a fault: the lowest median RMS "
             "position. In both medians a seed that diverged (RMS null) counts as infinitely far.")
    L.append("")
    for best in best_per_scenario(sweep):
        L.append(best_line(*best))
    for sc in sweep.scenarios:
        if not sweep.in_scenario(sc):
            L.append("- **%s**: every combination skipped" % sc)
    L.append("")
    L.append("## Figures")
    L.append("")
    if no_figures:
        L.append("Not written (`--no-figures`).")
        L.append("")
    else:
        L.append("Median over the seeds, whiskers min–max; a hatched bar to the axis end: some seed never "
                 "got there (\"never k/n\", with the whisker of the seeds that did); colours: FTC mode "
                 "(FDI figure: controller).")
        L.append("")
        for fname, what in figures:
            L.append("### %s" % what)
            L.append("")
            L.append("![%s](%s)" % (what, fname))
            L.append("")
        if not any(f[0] == "sweep_fdi.png" for f in figures):
            L.append("No FDI figure: no fault scenario ran with ftc = fdi.")
            L.append("")
    L.append("## Table (sweep.md, verbatim)")
    L.append("")
    # Everything after sweep.md's own title: its legend paragraph defines "never k/n" for the table.
    body = sweep.md["lines"]
    first = 1 if body and body[0].startswith("# ") else 0
    L.extend(body[first:])
    text = "\n".join(L).rstrip("\n") + "\n"
    path = os.path.join(sweep.folder, "sweep_report.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


def report_sweep(folder, no_figures):
    """--sweep DIR: the written paths (figures, then sweep_report.md)."""
    sweep = Sweep(folder)
    figures = [] if no_figures else write_sweep_figures(sweep)
    paths = [os.path.join(sweep.folder, f[0]) for f in figures]
    paths.append(write_sweep_report(sweep, figures, no_figures))
    return paths


# ----------------------------------------------------------------------------- main

def pick_healthy(run, healthy_explicit, healthy_runs):
    if run.scenario == "healthy":
        return None
    if healthy_explicit is not None:
        return healthy_explicit
    if not healthy_runs:
        return None
    same = [h for h in healthy_runs if h.controller == run.controller]
    return (same or healthy_runs)[0]


def build_parser():
    p = argparse.ArgumentParser(
        prog="auv-report",
        description="Write the paper's Figures 4-11 equivalents (PNG) and report.md into each "
                    "ODIN APISM-FTC run folder (see docs/run-folder.md), and with several "
                    "folders one comparison table of scenarios x controller modes.",
        epilog="Figures written into each run folder: " + ", ".join(FIGURE_FILES) +
               ", and report.md. Paths of the written reports are printed, one per line. "
               "With several run folders, a folder whose metrics.json says scenario 'healthy' "
               "is overlaid on the fault runs (same controller preferred). With --sweep DIR: "
               "the paths of the sweep's figures and sweep_report.md. Exit status: 0 on "
               "success, 1 on a missing or garbled input (the message names the file), "
               "2 on a usage error.")
    # nargs="*": the folders are optional with --sweep only; main() makes them required otherwise.
    p.add_argument("dirs", nargs="*", metavar="DIR",
                   help="run folder(s) to report on, or a run's recording (FILE.mcap): its run folder "
                        "(timeseries.csv, metrics.json, config.yaml) is first computed from the file alone "
                        "into FILE_report/ beside it (auv-tap export --run-folder); required unless --sweep")
    p.add_argument("--healthy", metavar="DIR",
                   help="healthy run folder to overlay on every fault run (overrides the "
                        "auto-detection among DIRs)")
    p.add_argument("--compare-out", metavar="FILE.md",
                   help="where to write the comparison table (written when several DIRs "
                        "are given, or whenever this option is given; default: comparison.md "
                        "in the parent folder of the first DIR); it is also printed to stdout")
    p.add_argument("--no-figures", action="store_true",
                   help="write report.md (and the comparison; with --sweep, sweep_report.md) only, no PNGs")
    p.add_argument("--sweep", metavar="DIR",
                   help="instead of run folders, report on the grid of `auv-sim sweep --out DIR`: reads "
                        "DIR/sweep.csv and DIR/sweep.md, writes DIR/sweep_report.md (grid size, best "
                        "combination per scenario, sweep.md's table verbatim) and the PNGs " +
                        SWEEP_FIGURE_FILES[0] + " (when a scenario has a fault), " + SWEEP_FIGURE_FILES[1] +
                        " and " + SWEEP_FIGURE_FILES[2] + " (when a fault scenario ran ftc=fdi); exclusive "
                        "with DIR, --healthy and --compare-out")
    return p


def folder_from_recording(path):
    """The run folder of a recording, computed from it alone by auv-tap export (beside the file)."""
    out = os.path.splitext(os.path.abspath(path))[0] + "_report"
    tap = os.environ.get("AUV_TAP") or shutil.which("auv-tap")
    if not tap or not os.path.exists(tap):
        raise ReportError("%s: a recording needs auv-tap to export it (set AUV_TAP)" % path)
    r = subprocess.run([tap, "export", path, "--run-folder", out], stderr=subprocess.PIPE, text=True)
    if r.returncode == 4:  # damaged: what it held was used; say so
        print("auv-report: %s is damaged, reporting what it held:\n%s" % (path, r.stderr.strip()), file=sys.stderr)
    elif r.returncode != 0:
        raise ReportError("%s: auv-tap export failed (exit %d): %s" % (path, r.returncode, r.stderr.strip()))
    return out


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.sweep is not None:
        clash = [n for n, v in (("DIR", args.dirs), ("--healthy", args.healthy),
                                ("--compare-out", args.compare_out)) if v]
        if clash:
            parser.error("--sweep is exclusive with %s" % ", ".join(clash))  # exits with status 2
        try:
            for path in report_sweep(args.sweep, args.no_figures):
                print(path, flush=True)
        except (ReportError, OSError) as e:
            print("auv-report: error: %s" % e, file=sys.stderr)
            return 1
        return 0
    if not args.dirs:
        parser.error("the following arguments are required: DIR (or --sweep DIR)")
    try:
        runs = []
        seen = {}
        args.dirs = [folder_from_recording(d) if d.endswith(".mcap") and os.path.isfile(d) else d for d in args.dirs]
        for d in args.dirs:
            if os.path.exists(d) and not os.path.isdir(d):
                # e.g. `auv-report runs/*` after a comparison.md was written into runs/
                print("auv-report: skipping %s: a file, not a run folder" % d, file=sys.stderr)
                continue
            key = os.path.realpath(d)
            if key in seen:
                continue
            r = load_run(d)
            seen[key] = r
            runs.append(r)
        if not runs:
            raise ReportError("no run folder among the arguments")
        healthy_explicit = None
        if args.healthy:
            key = os.path.realpath(args.healthy)
            healthy_explicit = seen.get(key) or load_run(args.healthy)
        healthy_runs = [r for r in runs if r.scenario == "healthy"]
        written = []
        for r in runs:
            h = pick_healthy(r, healthy_explicit, healthy_runs)
            if not args.no_figures:
                write_figures(r, h)
            written.append(write_report(r, h))
            print(written[-1], flush=True)
        if len(runs) > 1 or args.compare_out:
            out = args.compare_out or os.path.join(
                os.path.dirname(os.path.abspath(args.dirs[0].rstrip("/"))), "comparison.md")
            text = write_comparison(runs, out)
            sys.stdout.write("\n" + text + "\n")
            print(os.path.abspath(out))
    except ReportError as e:
        print("auv-report: error: %s" % e, file=sys.stderr)
        return 1
    except OSError as e:
        print("auv-report: error: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
