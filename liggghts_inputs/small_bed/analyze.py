#!/usr/bin/env python3
"""Summarise and cross-check a LIGGGHTS fixture directory (stdlib only).

Usage: python3 analyze.py FIXTURE_DIR [--tip-z 0.04 --ax 0.008 --ay 0 --radius 0.02]

Assumes the column layouts written by in.small_bed:
  atoms : ITEM: ATOMS id type x y z radius ...   (one file per frame or multi-frame)
  pairs : pos(6) id(3) force(3) contactArea delta           (14 columns)
  walls : contact point(3) particle pos(3) mesh-id tri-id particle-id force(3) contactArea delta
Prints, per frame: particles, pair rows, wall rows per mesh, particles with more than
one row on the same mesh, max |delta - (ri + rj - |xi - xj|)|, duplicate pairs,
geometric overlaps missing from the pair dump, and wall-delta checks.
"""

import argparse
import glob
import math
import os
from collections import Counter


def read_frames(path):
    """Yield (timestep, column names, rows as lists of strings)."""
    with open(path) as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines):
        if lines[i].strip() != "ITEM: TIMESTEP":
            i += 1
            continue
        step = int(lines[i + 1])
        i += 2
        if lines[i].startswith("ITEM: LABEL"):
            i += 2
        n = int(lines[i + 1])
        i += 2
        if lines[i].startswith("ITEM: BOX BOUNDS"):
            i += 4
        cols = lines[i].split()[2:]
        i += 1
        rows = [lines[i + k].split() for k in range(n)]
        i += n
        yield step, cols, rows


def load_atoms(d):
    frames = {}
    files = sorted(glob.glob(os.path.join(d, "atoms_*.liggghts"))) + \
        sorted(glob.glob(os.path.join(d, "atoms.liggghts")))
    for p in files:
        for step, cols, rows in read_frames(p):
            ix = {c: k for k, c in enumerate(cols)}
            atoms = {}
            for r in rows:
                atoms[int(r[ix["id"]])] = (int(r[ix["type"]]), float(r[ix["x"]]), float(r[ix["y"]]),
                                           float(r[ix["z"]]), float(r[ix["radius"]]))
            frames[step] = atoms
    return frames


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--tip-z", type=float, default=0.04)
    ap.add_argument("--ax", type=float, default=0.008)
    ap.add_argument("--ay", type=float, default=0.0)
    ap.add_argument("--radius", type=float, default=0.02)
    a = ap.parse_args()

    atoms = load_atoms(a.dir)
    pairs = {s: rows for s, _, rows in read_frames(os.path.join(a.dir, "pairs.local"))}
    walls = {s: rows for s, _, rows in read_frames(os.path.join(a.dir, "walls.local"))}
    print("timesteps: atoms %s pairs %s walls %s" % (sorted(atoms), sorted(pairs), sorted(walls)))
    for step in sorted(atoms):
        at = atoms[step]
        types = Counter(v[0] for v in at.values())
        zmax = max(v[3] + v[4] for v in at.values())
        prow = pairs.get(step, [])
        maxdev = 0.0
        maxposdev = 0.0
        keys = []
        for r in prow:
            v = [float(x) for x in r]
            i, j = int(round(v[6])), int(round(v[7]))
            keys.append((min(i, j), max(i, j)))
            ai, aj = at[i], at[j]
            for k in range(3):
                maxposdev = max(maxposdev, abs(v[k] - ai[1 + k]), abs(v[3 + k] - aj[1 + k]))
            d = math.sqrt(sum((ai[1 + k] - aj[1 + k]) ** 2 for k in range(3)))
            maxdev = max(maxdev, abs(v[13] - (ai[4] + aj[4] - d)))
        dup = sum(c - 1 for c in Counter(keys).values() if c > 1)
        # geometric overlaps from positions (brute force, fine for ~1000 spheres)
        ids = sorted(at)
        geo = set()
        for p in range(len(ids)):
            ti = at[ids[p]]
            for q in range(p + 1, len(ids)):
                tj = at[ids[q]]
                dx, dy, dz = ti[1] - tj[1], ti[2] - tj[2], ti[3] - tj[3]
                rr = ti[4] + tj[4]
                if dx * dx + dy * dy + dz * dz < rr * rr:
                    geo.add((ids[p], ids[q]))
        missing = len(geo - set(keys))
        extra = len(set(keys) - geo)

        wrow = walls.get(step, [])
        per_mesh = Counter()
        per_mesh_particle = Counter()
        tri_ranges = Counter()
        floor_dev = 0.0
        elec_dev = 0.0
        zc = a.tip_z + a.radius
        for r in wrow:
            v = [float(x) for x in r]
            m, t, pid = int(round(v[6])), int(round(v[7])), int(round(v[8]))
            per_mesh[m] += 1
            per_mesh_particle[(m, pid)] += 1
            ap_ = at[pid]
            if m == 0:
                floor_dev = max(floor_dev, abs(v[13] - (ap_[4] - ap_[3])))
            else:
                # distance to the analytic electrode (cylinder + hemisphere)
                dxy = math.hypot(ap_[1] - a.ax, ap_[2] - a.ay)
                if ap_[3] >= zc:
                    dist = dxy - a.radius
                else:
                    dist = math.sqrt(dxy ** 2 + (ap_[3] - zc) ** 2) - a.radius
                elec_dev = max(elec_dev, abs(v[13] - (ap_[4] - dist)))
                tri_ranges["hemisphere" if ap_[3] < zc else "side"] += 1
        multi = Counter()
        for (m, pid), c in per_mesh_particle.items():
            if c > 1:
                multi[m] += 1
        print("step %d: %d particles (type1 %d, type2 %d), bed top z=%.4f" %
              (step, len(at), types[1], types[2], zmax))
        print("  pairs: %d rows, %d duplicate rows, %d geometric overlaps not in dump, %d rows not overlapping;"
              " max|delta-(ri+rj-d)| = %.3g m; max|pos - atom pos| = %.3g" %
              (len(prow), dup, missing, extra, maxdev, maxposdev))
        print("  walls: %d rows, floor(mesh 0) %d, electrode(mesh 1) %d (%s); "
              "particles with >1 row on one mesh: floor %d, electrode %d; distinct particles: floor %d, electrode %d" %
              (len(wrow), per_mesh[0], per_mesh[1], dict(tri_ranges), multi[0], multi[1],
               sum(1 for (m, _) in per_mesh_particle if m == 0), sum(1 for (m, _) in per_mesh_particle if m == 1)))
        print("  floor max|delta-(r-z)| = %.3g; electrode max|delta - (r - analytic distance)| = %.3g" %
              (floor_dev, elec_dev))


if __name__ == "__main__":
    main()
