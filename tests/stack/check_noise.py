#!/usr/bin/env python3
"""check_noise.py RUN_DIR SIGMA: a stack run with plant.sensor_noise published the truth plus Gaussian noise.

topics/vehicle_state.csv holds the state the controller saw; timeseries.csv and ThrusterStatus's true_eta/true_nu
hold the truth. At every instant the two truths must be the same numbers, and over the run the difference between
the published state and the truth must have mean ~0 and standard deviation SIGMA (within 10 %) in each of the twelve
components. Exit 0 when it holds, 1 (saying what) when not.
"""
import csv
import math
import sys

ETA = ["x", "y", "z", "phi", "theta", "psi"]
NU = ["u", "v", "w", "p", "q", "r"]


def main() -> int:
    run, sigma = sys.argv[1], float(sys.argv[2])
    with open(f"{run}/timeseries.csv") as f:
        truth = {r["t"]: r for r in csv.DictReader(f)}
    with open(f"{run}/topics/thruster_status.csv") as f:
        status = {r["t"]: r for r in csv.DictReader(f)}
    with open(f"{run}/topics/vehicle_state.csv") as f:
        states = list(csv.DictReader(f))
    diffs = {c: [] for c in ETA + NU}
    for s in states:
        t = s["t"]
        if t not in truth or t not in status:
            continue
        row, st = truth[t], status[t]
        for i, c in enumerate(ETA):
            if st[f"true_eta{i + 1}"] != row[c]:
                print(f"t = {t}: ThrusterStatus true_eta{i + 1} {st[f'true_eta{i + 1}']} != timeseries {c} {row[c]}")
                return 1
        for i, c in enumerate(NU):
            if st[f"true_nu{i + 1}"] != row[c]:
                print(f"t = {t}: ThrusterStatus true_nu{i + 1} {st[f'true_nu{i + 1}']} != timeseries {c} {row[c]}")
                return 1
        for c in ETA + NU:
            d = float(s[c]) - float(row[c])
            if c in ("phi", "theta", "psi"):
                d = math.remainder(d, 2 * math.pi)
            diffs[c].append(d)
    n = len(diffs["x"])
    if n < 100:
        print(f"only {n} instants with both a state and its truth")
        return 1
    bad = []
    for c, d in diffs.items():
        mean = sum(d) / n
        sd = math.sqrt(sum((x - mean) ** 2 for x in d) / (n - 1))
        print(f"   {c}: mean {mean:+.2e}, sd {sd:.3e} over {n} states")
        if abs(sd / sigma - 1.0) > 0.1 or abs(mean) > 4 * sigma / math.sqrt(n):
            bad.append(c)
    if bad:
        print(f"not noise of sd {sigma}: {', '.join(bad)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
