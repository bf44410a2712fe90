#!/usr/bin/env python3
"""Compare two results.csv files column by column (docs/performance.md).

Usage: python3 benches/compare_results.py BEFORE.csv AFTER.csv [REL_TOL]

Rows are matched by design_id. Numeric cells must agree to REL_TOL relative
(default 1e-9; relative to max(|a|, |b|), with an absolute floor of REL_TOL
times the column's largest magnitude, so that values that are zero up to
round-off compare as equal); other cells must be equal. Prints the largest
relative difference of every column that differs at all and exits 1 when one
is over the tolerance.
"""
import csv
import math
import sys


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {r["design_id"]: r for r in rows}, rows


def num(s):
    try:
        return float(s)
    except ValueError:
        return None


def main():
    a_path, b_path = sys.argv[1], sys.argv[2]
    tol = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-9
    a, a_rows = load(a_path)
    b, b_rows = load(b_path)
    if set(a) != set(b):
        print(f"design ids differ: {len(a)} against {len(b)} rows")
        return 1
    cols = list(a_rows[0].keys())
    if cols != list(b_rows[0].keys()):
        print("columns differ")
        return 1
    bad = 0
    for c in cols:
        scale = max((abs(num(r[c]) or 0.0) for r in a_rows), default=0.0)
        worst, where = 0.0, None
        for k, ra in a.items():
            x, y = ra[c], b[k][c]
            fx, fy = num(x), num(y)
            if fx is None or fy is None or math.isnan(fx) or math.isnan(fy):
                if x != y:
                    worst, where = math.inf, k
                continue
            d = abs(fx - fy)
            den = max(abs(fx), abs(fy), tol * scale, 1e-300)
            rel = d / den if d > 0 else 0.0
            if rel > worst:
                worst, where = rel, k
        if worst > 0:
            flag = "OVER" if worst > tol else "ok"
            print(f"{flag:4} {c}: max rel diff {worst:.3e} (design {where})")
            bad += worst > tol
    print(f"{len(a)} rows, {len(cols)} columns, {bad} over {tol:g}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
