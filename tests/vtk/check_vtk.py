#!/usr/bin/env python3
"""Independent check of `rca process --vtk` output with meshio (a VTK reader rca does not use).

usage: check_vtk.py VTK_DIR RESULTS.csv MODE...

For every frame of every mode's .pvd collections: the particle file has one point and one
vertex cell per particle of the frame (n_particles in the CSV); the contact file has line
cells only; at every particle of the network, the current arriving over its lines plus the
current from the electrodes sums to zero (Kirchhoff), and the total current from the cathode
at 1 V equals 1/resistance_ohm. Prints one line per file checked; exits 1 on any failure.
"""
import csv
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np


def main():
    vtk_dir, results = Path(sys.argv[1]), Path(sys.argv[2])
    modes = sys.argv[3:]
    rows = list(csv.DictReader(open(results)))
    failures = 0
    checked = 0
    for mode in modes:
        tag = mode.replace(":", "-")
        col = (lambda c: f"{mode}/{c}") if f"{mode}/resistance_ohm" in rows[0] else (lambda c: c)
        by_step = {r["timestep"]: r for r in rows}
        for kind in ["particles", "contacts"]:
            pvd = ET.parse(vtk_dir / f"{tag}_{kind}.pvd").getroot()
            sets = pvd.findall("./Collection/DataSet")
            if len(sets) != len(rows):
                print(f"FAIL {tag}_{kind}.pvd lists {len(sets)} frames, CSV has {len(rows)}")
                failures += 1
        for ds in ET.parse(vtk_dir / f"{tag}_particles.pvd").getroot().findall("./Collection/DataSet"):
            pfile = vtk_dir / ds.get("file")
            step = pfile.stem.split("_")[-1]
            row = by_step[step]
            p = meshio.read(pfile)
            cfile = vtk_dir / tag / f"contacts_{step}.vtu"
            piece = ET.parse(cfile).getroot().find("./UnstructuredGrid/Piece")
            # meshio cannot read a grid without cells (an open circuit has no conducting
            # contacts); such a file is checked through its XML alone.
            if piece.get("NumberOfCells") == "0":
                c = meshio.Mesh(np.zeros((0, 3)), [])
            else:
                c = meshio.read(cfile)
            n = int(row["n_particles"])
            ok = True
            def fail(msg):
                nonlocal ok
                ok = False
                print(f"FAIL {pfile.name} ({mode}): {msg}")
            if len(p.points) != n:
                fail(f"{len(p.points)} points, CSV says {n} particles")
            verts = sum(len(b.data) for b in p.cells if b.type == "vertex")
            if verts != n or any(b.type != "vertex" for b in p.cells):
                fail(f"{verts} vertex cells for {n} particles")
            if any(b.type != "line" for b in c.cells):
                fail("contact file has cells that are not lines")
            lines = np.concatenate([b.data for b in c.cells]) if c.cells else np.zeros((0, 2), int)
            cur = np.concatenate(c.cell_data["current_a"]) if c.cells else np.zeros(0)
            g = np.concatenate(c.cell_data["conductance_s"]) if c.cells else np.zeros(0)
            v = p.point_data["potential_v"]
            ec = p.point_data["electrode_current_a"]
            innet = p.point_data["in_network"].astype(bool)
            # The line's current is g (V_first − V_second).
            if len(lines) and not np.allclose(cur, g * (v[lines[:, 0]] - v[lines[:, 1]]), rtol=1e-12, atol=0):
                fail("line currents are not g ΔV")
            net = np.zeros(n)
            np.add.at(net, lines[:, 1], cur)   # arriving at the second point
            np.add.at(net, lines[:, 0], -cur)  # leaving the first
            resid = net + ec
            r = float(row[col("resistance_ohm")]) if row[col("status")] == "ok" else None
            total = 1.0 / r if r else max(float(np.abs(ec).sum()) / 2, 1e-300)
            worst = float(np.abs(resid[innet]).max()) / total if innet.any() else 0.0
            if worst > 1e-9:
                fail(f"Kirchhoff residual {worst:.3e} of the total current")
            if r is not None:
                into = float(ec[ec > 0].sum())
                if abs(into - 1.0 / r) > 1e-9 / r:
                    fail(f"current from the cathode {into} vs 1/R = {1.0 / r}")
            if innet.any() and not np.isfinite(v[innet]).all():
                fail("network particles without a potential")
            if innet.any() and (v[innet].min() < -1e-12 or v[innet].max() > 1 + 1e-12):
                fail("potentials outside [0, 1] V")
            checked += 1
            print(f"{'ok  ' if ok else 'FAIL'} {mode} timestep {step}: {n} particles, {len(lines)} lines, "
                  f"{int(innet.sum())} in network, Kirchhoff residual {worst:.1e}")
            failures += 0 if ok else 1
    print(f"{checked} frames checked, {failures} failures")
    sys.exit(1 if failures or not checked else 0)


if __name__ == "__main__":
    main()
