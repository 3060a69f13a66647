#!/usr/bin/env python3
"""Particle-steps (the sum over steps of the particle count) of a furnace run, from its
log.furnace. rca dem states it in its last line ("... X particle-steps/s ..." over the loop
time); for LIGGGHTS it is the trapezoid sum over the thermo rows (step, atoms), which the
bench writes every 0.05 s (THERMO_DT), so its error is a fraction of a per cent."""
import re
import sys

text = open(sys.argv[1]).read()
m = re.search(r"Loop time of ([0-9.eE+-]+) on \d+ threads .*\(([0-9.eE+-]+) particle-steps/s", text)
if m and "rca dem" in text.splitlines()[0]:
    print(round(float(m.group(1)) * float(m.group(2))))
    sys.exit(0)
rows = []
for line in text.splitlines():
    f = line.split()
    if len(f) >= 3 and f[0].isdigit() and f[2].isdigit():
        try:
            float(f[1])
        except ValueError:
            continue
        rows.append((int(f[0]), int(f[2])))
rows.sort()
total = sum((b[0] - a[0]) * (a[1] + b[1]) / 2 for a, b in zip(rows, rows[1:]))
print(round(total))
