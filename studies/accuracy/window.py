#!/usr/bin/env python3
"""Windowed mean resistance from every k-th frame against every frame (docs/accuracy.md).

usage: window.py RESULTS.csv [--from SECONDS] [--column resistance_full_ohm]

Reads an `rca process` CSV, keeps the rows with time_s >= --from that have a finite value,
and for k = 1, 2, 4, 8, 16 prints the mean over every k-th frame, its deviation from the
all-frames mean (relative, and in units of the all-frames standard error), and the fraction
of the post-processing cost (1/k). Standard library only.
"""
import csv
import math
import statistics
import sys


def main():
    args = sys.argv[1:]
    path = args[0]
    start = float(args[args.index("--from") + 1]) if "--from" in args else 0.0
    col = args[args.index("--column") + 1] if "--column" in args else "resistance_full_ohm"
    rows = [r for r in csv.DictReader(open(path)) if r["time_s"] and float(r["time_s"]) >= start]
    vals = [float(r[col]) for r in rows if r[col] not in ("", "inf") and math.isfinite(float(r[col]))]
    n_open = len(rows) - len(vals)
    if len(vals) < 4:
        sys.exit(f"{path}: only {len(vals)} finite values after {start} s")
    ref = statistics.fmean(vals)
    se = statistics.stdev(vals) / math.sqrt(len(vals))
    print(f"{len(vals)} frames with a finite {col} from t = {start} s ({n_open} open or inaccurate left out); "
          f"mean {ref:.6g}, sd {statistics.stdev(vals):.3g}, standard error {se:.3g}")
    print("| every k-th frame | frames used | mean | deviation from all frames | in standard errors | cost |")
    print("|---|---|---|---|---|---|")
    for k in (1, 2, 4, 8, 16):
        sub = vals[::k]
        if len(sub) < 2:
            break
        m = statistics.fmean(sub)
        print(f"| {k} | {len(sub)} | {m:.6g} | {abs(m - ref) / ref:.2%} | {abs(m - ref) / se:.2f} | 1/{k} |")


if __name__ == "__main__":
    main()
