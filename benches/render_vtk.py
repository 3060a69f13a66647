#!/usr/bin/env python3
"""Render one frame of `rca process --vtk` output (particles and current-carrying contacts) to a
PNG with meshio + matplotlib, as a quick look without ParaView.

usage: render_vtk.py VTK_DIR MODE TIMESTEP OUT.png
"""
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.collections import LineCollection
import meshio
import numpy as np

vtk, mode, step, out = Path(sys.argv[1]), sys.argv[2].replace(":", "-"), sys.argv[3], sys.argv[4]
p = meshio.read(vtk / mode / f"particles_{step}.vtu")
c = meshio.read(vtk / mode / f"contacts_{step}.vtu")
x, z = p.points[:, 0], p.points[:, 2]
lines = np.concatenate([b.data for b in c.cells])
cur = np.abs(np.concatenate(c.cell_data["current_a"]))
v = p.point_data["potential_v"]
net = p.point_data["in_network"].astype(bool)


def bar_beside(ax):
    """A colour bar axes as tall as the plot itself: `ax` has an equal aspect, so the box that
    `fig.colorbar(ax=...)` would size to is taller than what is drawn in it."""
    return ax.inset_axes([1.03, 0.0, 0.035, 1.0])


fig, axes = plt.subplots(1, 2, figsize=(13, 4.3), constrained_layout=True)
for ax, what in zip(axes, ["potential", "current"]):
    ax.scatter(x[~net], z[~net], s=6, c="0.85", label="not in the network")
    if what == "potential":
        sc = ax.scatter(x[net], z[net], s=14, c=v[net], cmap="viridis", vmin=0, vmax=1)
        fig.colorbar(sc, cax=bar_beside(ax), label="potential (V, cathode at 1 V)")
        ax.set_title(f"{sys.argv[2]}: particle potentials, timestep {step}")
    else:
        seg = np.stack([p.points[lines[:, 0]][:, [0, 2]], p.points[lines[:, 1]][:, [0, 2]]], axis=1)
        keep = cur > 1e-6 * cur.max()
        lc = LineCollection(seg[keep], array=cur[keep], cmap="inferno_r", linewidths=0.5 + 3 * cur[keep] / cur.max())
        ax.add_collection(lc)
        fig.colorbar(lc, cax=bar_beside(ax), label="contact current (A at 1 V)")
        ax.set_title("current paths (contacts carrying current)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.legend(loc="upper right", fontsize=8)
fig.savefig(out, dpi=110)
print(f"wrote {out}: {int(net.sum())} network particles, {int((cur > 1e-6 * cur.max()).sum())} current-carrying contacts")
