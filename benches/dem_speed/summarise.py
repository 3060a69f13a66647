#!/usr/bin/env python3
"""The speed table of docs/dem.md from benches/dem_speed/results.csv: per scale and engine the
median wall time over the repetitions (and the spread), particle-steps per second (per core),
particles at the end, and the ratios the issue asks for (LIGGGHTS on one rank over rca dem on
one thread; rca dem one thread over two; LIGGGHTS one rank over two)."""
import csv
import statistics
import sys
from collections import defaultdict

rows = list(csv.DictReader(open(sys.argv[1])))
by = defaultdict(list)
for r in rows:
    by[(float(r["scale"]), float(r["simulated_s"]), r["engine"])].append(r)
names = {"rca1": "rca dem, 1 thread", "rca2": "rca dem, 2 threads",
         "lig1": "LIGGGHTS, 1 rank", "lig2": "LIGGGHTS, 2 ranks"}
print("| scale | T s | engine | runs | wall s (median, min–max) | particles at the end | particle-steps/s | per core |")
print("|---|---|---|---|---|---|---|---|")
med = {}
for key in sorted(by, key=lambda k: (-k[0], k[1], list(names).index(k[2]))):
    rs = by[key]
    walls = [float(r["wall_s"]) for r in rs]
    m = statistics.median(walls)
    med[key] = m
    ps = statistics.median(float(r["particle_steps"]) / float(r["wall_s"]) for r in rs)
    cores = int(rs[0]["ranks_or_threads"])
    ends = sorted({int(r["particles_end"]) for r in rs})
    print(f"| 1/{key[0]:g} | {key[1]:g} | {names[key[2]]} | {len(rs)} | {m:.1f} ({min(walls):.1f}–{max(walls):.1f}) "
          f"| {', '.join(map(str, ends))} | {ps:.3g} | {ps / cores:.3g} |")
print()
print("| scale | T s | LIGGGHTS 1 rank / rca dem 1 thread | rca dem 1 / 2 threads | LIGGGHTS 1 / 2 ranks | LIGGGHTS 2 ranks / rca dem 2 threads |")
print("|---|---|---|---|---|---|")
for s, t in sorted({(k[0], k[1]) for k in med}, key=lambda x: -x[0]):
    g = lambda e: med.get((s, t, e))
    def ratio(a, b):
        return f"{g(a) / g(b):.2f}×" if g(a) and g(b) else "—"
    print(f"| 1/{s:g} | {t:g} | {ratio('lig1', 'rca1')} | {ratio('rca1', 'rca2')} | {ratio('lig1', 'lig2')} | {ratio('lig2', 'rca2')} |")
