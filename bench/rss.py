#!/usr/bin/env python3
"""Per-process memory of a run from rss.tsv (epoch s, process, VmHWM kB, VmRSS kB[, RssAnon kB]; one
line per process per sample): the peak, the RSS first, once settled (a tenth into the process's
samples) and last, and the growth from settled to last in MB per hour, of the RSS and of its
anonymous part (the heap: where a leak shows; file pages of the shared libraries also grow as code
first runs). Used by bench/memory.sh (prints the table) and bench/results.py (results.md).

    python3 bench/rss.py RSS_TSV
"""
import sys


def per_process(text):
    """{name: {hwm_kb, first_rss_kb, settled_rss_kb, last_rss_kb, samples, seconds, growth_mb_per_h}}."""
    samples = {}
    for line in (text or "").splitlines():
        parts = line.split("\t")
        if len(parts) not in (4, 5) or not all(parts[2:]):
            continue
        t, name, hwm, rss = parts[:4]
        anon = int(parts[4]) if len(parts) == 5 else None
        samples.setdefault(name, []).append((float(t), int(hwm), int(rss), anon))
    out = {}
    for name, s in samples.items():
        settled = s[len(s) // 10]
        span_s = s[-1][0] - settled[0]

        def growth(col):  # MB/h from settled to last; below a minute of settled samples a slope says nothing
            if span_s < 60 or settled[col] is None or s[-1][col] is None:
                return None
            return round((s[-1][col] - settled[col]) / 1024.0 / span_s * 3600.0, 2)

        out[name] = {
            "hwm_kb": max(x[1] for x in s),
            "first_rss_kb": s[0][2],
            "settled_rss_kb": settled[2],
            "last_rss_kb": s[-1][2],
            "samples": len(s),
            "seconds": s[-1][0] - s[0][0],
            "growth_mb_per_h": growth(2),
            "anon_settled_kb": settled[3],
            "anon_last_kb": s[-1][3],
            "anon_growth_mb_per_h": growth(3),
        }
    return out


def table(per):
    """The markdown table of per_process()."""
    rows = ["| process | peak RSS (VmHWM) | RSS first → settled → last | growth settled → last | "
            "heap (RssAnon) settled → last | heap growth | samples |",
            "|---|---|---|---|---|---|---|"]
    def rate(v):
        return "—" if v is None else f"{v:+.2f} MB/h"
    for name, p in sorted(per.items()):
        heap = ("—" if p["anon_settled_kb"] is None or p["anon_last_kb"] is None else
                f"{p['anon_settled_kb'] / 1024:.1f} → {p['anon_last_kb'] / 1024:.1f} MB")
        rows.append(f"| {name} | {p['hwm_kb'] / 1024:.1f} MB | {p['first_rss_kb'] / 1024:.1f} → "
                    f"{p['settled_rss_kb'] / 1024:.1f} → {p['last_rss_kb'] / 1024:.1f} MB | {rate(p['growth_mb_per_h'])} | "
                    f"{heap} | {rate(p['anon_growth_mb_per_h'])} | {p['samples']} |")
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
