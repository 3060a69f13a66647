#!/usr/bin/env python3
"""The thermo rows of a furnace log.furnace (rca dem or LIGGGHTS, same layout) as CSV:
step,time_s,particles,ke_J,zmax_m[,eaten_reductant,eaten_ore,mass_reductant_kg,mass_ore_kg].
Rows repeated at a run boundary are kept once."""
import sys

print("step,time_s,particles,ke_J,zmax_m,eaten_reductant,eaten_ore,consumed_reductant_kg,consumed_ore_kg")
seen = set()
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) < 7 or not f[0].isdigit():
        continue
    try:
        vals = [float(x) for x in f]
    except ValueError:
        continue
    step = int(f[0])
    if step in seen:
        continue
    seen.add(step)
    tail = f[7:11] if len(f) >= 11 else ["0", "0", "0", "0"]
    print(",".join([f[0], f[1], f[2], f[3], f[4]] + tail))
