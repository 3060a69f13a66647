#!/usr/bin/env python3
"""Median per-stage and wall times of `rca process` binaries, run alternately in the same run.

Usage: benches/stages.py RUNS THREADS DUMPS BINARY [BINARY ...]

Compares builds (say, before and after a change: `git worktree add`, build, pass both
binaries) on the same bytes, interleaved so that the machine's noise hits all of them alike.
Prints, per binary, the median over RUNS of the mean per-frame parse / contacts / graph / solve
times (from `--timings`) and of the process's wall time, and checks that all binaries wrote
the same resistances.
"""
import csv
import io
import statistics
import subprocess
import sys
import time


def main() -> None:
    runs, threads, dumps, bins = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4:]
    keys = ["parse_s", "contacts_s", "graph_s", "solve_s"]
    res = {b: {k: [] for k in keys + ["wall"]} for b in bins}
    rs = {}
    for _ in range(runs):
        for b in bins:
            t0 = time.perf_counter()
            out = subprocess.run(
                [b, "process", dumps, "--cathode", "electrode", "--anode", "base",
                 "--threads", threads, "--quiet", "--timings"],
                capture_output=True, text=True, check=True).stdout
            res[b]["wall"].append(time.perf_counter() - t0)
            rows = list(csv.DictReader(io.StringIO(out)))
            for k in keys:
                res[b][k].append(sum(float(r[k]) for r in rows) / len(rows))
            rs[b] = [r["resistance_ohm"] for r in rows]
    for b in bins:
        parts = " / ".join(f"{1e3 * statistics.median(res[b][k]):.1f}" for k in keys)
        print(f"{b}: parse / contacts / graph / solve {parts} ms per frame, "
              f"wall {1e3 * statistics.median(res[b]['wall']):.0f} ms")
    same = all(rs[b] == rs[bins[0]] for b in bins)
    print("same resistances" if same else "RESISTANCES DIFFER")


if __name__ == "__main__":
    main()
