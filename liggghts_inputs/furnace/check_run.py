#!/usr/bin/env python3
"""Physical checks on a consuming furnace run (LIGGGHTS or any engine writing the same dumps).

usage: check_run.py RUN_DIR GEN_DIR BASE_CSV SYMMETRY_CSV

RUN_DIR holds atoms_*.liggghts and the LIGGGHTS log (log.furnace); GEN_DIR is what
`rca furnace` wrote (furnace.vars); the CSVs are `rca process` outputs for electrode:base and
electrode:symmetry. Prints what it measured and exits 1 if any check fails. Standard library
only.
"""
import glob
import math
import os
import re
import sys


def read_vars(path):
    v = {}
    for line in open(path):
        m = re.match(r"variable\s+(\S+)\s+(?:equal|index)\s+(\S+)", line)
        if m:
            try:
                v[m.group(1)] = float(m.group(2))
            except ValueError:
                pass
    return v


# in.furnace's thermo_style in the consuming phase; LIGGGHTS truncates the column headers in
# the log, so columns are taken by position.
THERMO = ["step", "time", "atoms", "ke", "zmax", "fed1", "fed2", "eaten_c", "eaten_m", "mass_c", "mass_m"]


def read_thermo(path):
    """Thermo rows of the consuming phase (11 numeric columns), as dicts."""
    rows = []
    for line in open(path, errors="replace"):
        f = line.split()
        if len(f) == len(THERMO):
            try:
                rows.append(dict(zip(THERMO, map(float, f))))
            except ValueError:
                pass
    return rows


def read_atoms(path):
    with open(path) as fh:
        lines = fh.read().splitlines()
    step = int(lines[1])
    head = lines[8].split()[2:]
    ix = {c: k for k, c in enumerate(head)}
    parts = []
    for l in lines[9:]:
        f = l.split()
        if len(f) == len(head):
            parts.append((int(f[ix["type"]]), float(f[ix["x"]]), float(f[ix["y"]]), float(f[ix["z"]])))
    return step, parts


def read_csv(path):
    with open(path) as fh:
        lines = fh.read().splitlines()
    cols = lines[0].split(",")
    return [dict(zip(cols, l.split(","))) for l in lines[1:]]


def main():
    run_dir, gen_dir, base_csv, sym_csv = sys.argv[1:5]
    g = read_vars(os.path.join(gen_dir, "furnace.vars"))
    failures = []

    def check(ok, what):
        print(("PASS " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    thermo = read_thermo(os.path.join(run_dir, "log.furnace"))
    check(len(thermo) >= 3, f"consuming phase logged ({len(thermo)} thermo rows)")
    if len(thermo) < 3:
        return 1
    first, last = thermo[0], thermo[-1]
    eaten_c, eaten_m = last["eaten_c"], last["eaten_m"]
    check(eaten_c > 0 and eaten_m > 0, f"particles consumed: {eaten_c:.0f} reductant, {eaten_m:.0f} ore")
    fed = (last["fed1"] + last["fed2"]) - (first["fed1"] + first["fed2"])
    eaten = eaten_c + eaten_m
    check(fed >= 0.5 * eaten and fed > 0, f"particles fed while consuming: {fed:.0f} (consumed {eaten:.0f})")

    # Burden level: 90th percentile of z of particles outside the feed-port columns.
    frames = sorted(glob.glob(os.path.join(run_dir, "atoms_*.liggghts")), key=lambda p: int(re.findall(r"(\d+)", os.path.basename(p))[-1]))
    t_start = first["time"]
    ports = [(g["g_port1_x"], g["g_port1_y"]), (g["g_port2_x"], g["g_port2_y"])]

    def level(parts):
        zs = sorted(z for _, x, y, z in parts if all(math.hypot(x - px, y - py) > g["g_port_r"] for px, py in ports))
        return zs[int(0.9 * (len(zs) - 1))] if zs else 0.0

    series = []
    for p in frames:
        step, parts = read_atoms(p)
        series.append((step * g["g_dt"], len(parts), level(parts), parts))
    consuming = [s for s in series if s[0] >= t_start - 1e-9]
    check(len(consuming) >= 3, f"{len(consuming)} dumped frames in the consuming phase")
    if len(consuming) < 3:
        return 1
    half = consuming[len(consuming) // 2:]
    lv = [s[2] for s in half]
    n = [s[1] for s in half]
    mean_lv = sum(lv) / len(lv)
    check(max(lv) - min(lv) <= 0.1 * mean_lv and mean_lv > 0.3 * g["g_burden"],
          f"burden level held: {min(lv):.4f}..{max(lv):.4f} m over the second half of the consuming phase (level at its start {consuming[0][2]:.4f} m, maximum burden height {g['g_burden']:.4f} m)")
    check(max(n) - min(n) <= 0.15 * max(n), f"particle count held: {min(n)}..{max(n)} over the second half")
    check(eaten >= 0.05 * n[-1], f"consumption is not negligible: {eaten:.0f} removed, {n[-1]} in the bed")

    # Electrode-to-base resistance: finite once consuming.
    # Electrode-to-base resistance: finite once the consuming bed has settled (the second
    # half of the consuming phase); the count over the whole phase is reported too.
    rows = [r for r in read_csv(base_csv) if float(r["time_s"]) >= t_start - 1e-9]
    late = rows[len(rows) // 2:]
    def finite(rs):
        return [r for r in rs if r["connected"] == "true" and math.isfinite(float(r["resistance_ohm"]))]
    vals = [float(r["resistance_full_ohm"]) for r in finite(late)]
    check(len(late) > 0 and len(finite(late)) == len(late),
          f"electrode to base: finite in {len(finite(late))}/{len(late)} frames of the second half ({len(finite(rows))}/{len(rows)} over the consuming phase)"
          + (f", full-furnace {min(vals)*1e3:.3f}..{max(vals)*1e3:.3f} mOhm" if vals else ""))
    srows = [r for r in read_csv(sym_csv) if float(r["time_s"]) >= t_start - 1e-9]
    sval = [float(r["resistance_full_ohm"]) for r in srows if r["connected"] == "true"]
    print(f"INFO electrode to symmetry plane: connected in {len(sval)}/{len(srows)} consuming frames"
          + (f", full-furnace {min(sval)*1e3:.3f}..{max(sval)*1e3:.3f} mOhm" if sval else ""))

    # Reductant near the tip vs in the unconsumed bulk (last frame).
    _, _, _, parts = consuming[-1]
    cx, cz, re_ = g["g_pitch"], g["g_tip_cz"], g["g_re"]
    d_melt = (1 + math.sqrt(1 - 0.7)) / 0.7
    d_rxn = (1 + math.sqrt(1 - 0.45)) / 0.45
    near = [t for t, x, y, z in parts if math.dist((x, y, z), (cx, 0.0, cz)) / re_ <= d_melt]
    bulk = [t for t, x, y, z in parts if math.dist((x, y, z), (cx, 0.0, cz)) / re_ > d_rxn]
    red_types = {1}
    f_near = sum(t in red_types for t in near) / max(len(near), 1)
    f_bulk = sum(t in red_types for t in bulk) / max(len(bulk), 1)
    check(len(near) >= 10 and f_near > f_bulk + 0.05,
          f"reductant accumulates near the tip: number fraction {f_near:.3f} within delta <= {d_melt:.3f} ({len(near)} particles) vs {f_bulk:.3f} beyond delta {d_rxn:.3f} ({len(bulk)})")
    print("all checks passed" if not failures else f"{len(failures)} check(s) failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
