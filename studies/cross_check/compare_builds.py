#!/usr/bin/env python3
"""rca dem against rca dem: the rca dem columns of two results/tables.md (say, of the build
before a change and after it), quantity by quantity, with Welch's t over the seeds (5 in the
pour, 4 in the tiny case). For changes that move trajectories in their last bits (a new
summation order): the two ensembles should agree within their error bars.

usage: python3 studies/cross_check/compare_builds.py OLD_TABLES.md NEW_TABLES.md
       (e.g. OLD from `git show REV:studies/cross_check/results/tables.md`; at revisions
       before issue 18 the directory was benches/cross_check)"""
import re
import sys

SEEDS = {"## 2. Pour a": 5, "## 3. Consum": 4}


def parse(path):
    """{(section, quantity): (mean, sd)} of the rca dem column (the first table of each
    section; its first 'mean ± sd' is LIGGGHTS', the second rca dem's)."""
    sec, out = None, {}
    for line in open(path):
        if line.startswith("## "):
            sec = line.strip()[:12]
        m = re.match(r"^\| (.+?) \| ([-0-9.e+]+) ± ([-0-9.e+]+) \| ([-0-9.e+]+) ± ([-0-9.e+]+) \|", line)
        if m and sec in SEEDS:
            out.setdefault((sec, m.group(1)), (float(m.group(4)), float(m.group(5))))
    return out


old, new = parse(sys.argv[1]), parse(sys.argv[2])
print("| section | quantity | before | after | t |")
print("|---|---|---|---|---|")
beyond = 0
for k in old:
    if k not in new:
        continue
    (m1, s1), (m2, s2) = old[k], new[k]
    den = ((s1 ** 2 + s2 ** 2) / SEEDS[k[0]]) ** 0.5
    t = (m2 - m1) / den if den > 0 else 0.0
    beyond += abs(t) > 2
    print(f"| {k[0][3:]} | {k[1]} | {m1:.4g} ± {s1:.2g} | {m2:.4g} ± {s2:.2g} | {t:+.2f} |")
print(f"\n{beyond} of {sum(k in new for k in old)} quantities differ by |t| > 2.")
