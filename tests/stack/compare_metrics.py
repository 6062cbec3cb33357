#!/usr/bin/python3
"""Compares two metrics.json files key by key: numbers within a relative/absolute tolerance,
nulls and strings exactly. Prints every difference; exits 1 if any."""
import json
import math
import sys

REQUIRED = ["scenario", "controller", "settle_time_s", "hold_until_s", "recovery_time_s",
            "max_abs_eta_error_after_recovery", "max_abs_nu_error_after_recovery",
            "rms_position_error_m", "rms_attitude_error_rad", "saturation_fraction",
            "chatter_sign_changes_per_s", "beta_hat_end"]


def close(a, b, rel, abs_):
    return math.isclose(a, b, rel_tol=rel, abs_tol=abs_)


def compare(path, a, b, rel, abs_, errors):
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or a is None or b is None:
        if a != b:
            errors.append(f"{path}: {a!r} != {b!r}")
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if not close(float(a), float(b), rel, abs_):
            errors.append(f"{path}: {a} != {b}")
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            errors.append(f"{path}: lengths {len(a)} != {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            compare(f"{path}[{i}]", x, y, rel, abs_, errors)
    elif isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                errors.append(f"{path}.{k}: only in one file")
            else:
                compare(f"{path}.{k}", a[k], b[k], rel, abs_, errors)
    else:
        errors.append(f"{path}: types differ ({type(a).__name__} vs {type(b).__name__})")


def main():
    if len(sys.argv) < 3:
        print("usage: compare_metrics.py A.json B.json [rel_tol] [abs_tol]", file=sys.stderr)
        return 2
    rel = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-9
    abs_ = float(sys.argv[4]) if len(sys.argv) > 4 else 1e-12
    with open(sys.argv[1]) as f:
        a = json.load(f)
    with open(sys.argv[2]) as f:
        b = json.load(f)
    errors = [f"{k}: missing in {sys.argv[1]}" for k in REQUIRED if k not in a]
    errors += [f"{k}: missing in {sys.argv[2]}" for k in REQUIRED if k not in b]
    compare("metrics", a, b, rel, abs_, errors)
    for e in errors:
        print("DIFF", e)
    print(f"compared {sys.argv[1]} with {sys.argv[2]}: {len(errors)} difference(s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
