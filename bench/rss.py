#!/usr/bin/env python3
"""Per-process memory of a run from rss.tsv (epoch s, process, VmHWM kB, VmRSS kB; one line per
process per sample): the peak, the RSS first, once settled (a tenth into the process's samples)
and last, and the growth from settled to last in MB per hour, where a leak shows. Used by
bench/memory.sh (prints the table) and bench/results.py (results.md).

    python3 bench/rss.py RSS_TSV
"""
import sys


def per_process(text):
    """{name: {hwm_kb, first_rss_kb, settled_rss_kb, last_rss_kb, samples, seconds, growth_mb_per_h}}."""
    samples = {}
    for line in (text or "").splitlines():
        parts = line.split("\t")
        if len(parts) != 4:
            continue
        t, name, hwm, rss = parts
        samples.setdefault(name, []).append((float(t), int(hwm), int(rss)))
    out = {}
    for name, s in samples.items():
        settled = s[len(s) // 10]
        span_s = s[-1][0] - settled[0]
        out[name] = {
            "hwm_kb": max(h for _, h, _ in s),
            "first_rss_kb": s[0][2],
            "settled_rss_kb": settled[2],
            "last_rss_kb": s[-1][2],
            "samples": len(s),
            "seconds": s[-1][0] - s[0][0],
            # Below a minute of settled samples a slope says nothing.
            "growth_mb_per_h": round((s[-1][2] - settled[2]) / 1024.0 / span_s * 3600.0, 2) if span_s >= 60 else None,
        }
    return out


def table(per):
    """The markdown table of per_process()."""
    rows = ["| process | peak RSS (VmHWM) | RSS first → settled → last | growth settled → last | samples |",
            "|---|---|---|---|---|"]
    for name, p in sorted(per.items()):
        g = "—" if p["growth_mb_per_h"] is None else f"{p['growth_mb_per_h']:+.2f} MB/h"
        rows.append(f"| {name} | {p['hwm_kb'] / 1024:.1f} MB | {p['first_rss_kb'] / 1024:.1f} → "
                    f"{p['settled_rss_kb'] / 1024:.1f} → {p['last_rss_kb'] / 1024:.1f} MB | {g} | {p['samples']} |")
    return "\n".join(rows)


if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__.strip())
        sys.exit(0 if len(sys.argv) == 2 else 2)
    try:
        with open(sys.argv[1], encoding="utf-8") as f:
            per = per_process(f.read())
    except OSError as e:
        print(f"rss.py: {e}", file=sys.stderr)
        sys.exit(2)
    if not per:
        print(f"rss.py: {sys.argv[1]}: no samples", file=sys.stderr)
        sys.exit(1)
    print(table(per))
