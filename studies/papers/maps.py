#!/usr/bin/env python3
"""Reductant mass-fraction maps of a furnace run (like Baumgartner et al., Figure 9).

usage: maps.py RUN_DIR GEN_DIR FROM_S OUT.png [TITLE] [--csv OUT.csv]

Reads every atom dump of RUN_DIR with time >= FROM_S (time = step * dt from GEN/case.toml),
and bins the particles of all those frames together (bins of about 1.25 median particle
diameters, 8 to 16 across the sector):

  left   the vertical plane through the electrode axis, as r-z (r = distance from the furnace
         axis), for the particles within +-10 deg azimuth of the electrode plane (y = 0);
  right  a top view x-y of the whole sector, for the particles below the electrode tip top
         (z < tip height + electrode radius), i.e. the bed around and under the tip.

Colour = reductant mass fraction of the bin (mass of reductant particles / mass of all
particles whose centre falls in the bin); bins with less than 3 particle-frames are blank.
The electrode (cylinder with hemispherical tip) and the feed ports are drawn in outline. The
dashed line of the colour bar is the feed mass fraction. Prints the fraction in a few zones.
"""
import glob
import math
import os
import sys
import tomllib

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_atoms(path):
    with open(path) as f:
        lines = f.readlines()
    step = int(lines[1])
    i = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[i].split()[2:]
    if len(lines) <= i + 1:
        return step, None
    data = np.loadtxt(lines[i + 1:], ndmin=2)
    return step, {c: data[:, k] for k, c in enumerate(cols)}


def main():
    args = [a for a in sys.argv[1:]]
    csv_out = None
    if "--csv" in args:
        k = args.index("--csv")
        csv_out = args[k + 1]
        del args[k:k + 2]
    run, gen, t_from, out = args[:4]
    title = args[4] if len(args) > 4 else os.path.basename(os.path.normpath(run))
    t_from = float(t_from)
    case = tomllib.load(open(os.path.join(gen, "case.toml"), "rb"))
    L, dt = case["scale"], case["dt"]
    red_types = {m["atom_type"] for m in case["materials"] if m.get("reductant") is True}
    red_name = [m["name"] for m in case["materials"] if m.get("reductant") is True][0]
    feed_xc = sum(m["mass_fraction"] for m in case["materials"] if m["atom_type"] in red_types)
    rf = case["furnace_radius"] / L
    re = case["electrode_radius"] / L
    rp = case["pitch_radius"] / L
    tip = case["tip_height"] / L
    hf = case["burden_height"] / L

    xs, ys, zs, ms, red, rads = [], [], [], [], [], []
    nframes = 0
    for p in sorted(glob.glob(os.path.join(run, "atoms_*.liggghts"))):
        step, a = read_atoms(p)
        if step * dt < t_from - 1e-9 or a is None:
            continue
        nframes += 1
        xs.append(a["x"]); ys.append(a["y"]); zs.append(a["z"]); ms.append(a["mass"])
        rads.append(a["radius"])
        red.append(np.isin(a["type"].astype(int), list(red_types)))
    if nframes == 0:
        sys.exit(f"no frames at t >= {t_from} in {run}")
    x, y, z, m, rd = (np.concatenate(v) for v in (xs, ys, zs, ms, red))
    r = np.hypot(x, y)
    phi = np.degrees(np.arctan2(y, x))
    d = 2 * np.median(np.concatenate(rads))  # median particle diameter, sets the bin size

    fig, axs = plt.subplots(1, 2, figsize=(12, 5.2), gridspec_kw={"width_ratios": [1.25, 1]})
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("white")
    vmax = max(0.6, min(1.0, 2.5 * feed_xc))

    def fraction_map(u, v, sel, ue, ve):
        mt, _, _ = np.histogram2d(u[sel], v[sel], bins=[ue, ve], weights=m[sel])
        mr, _, _ = np.histogram2d(u[sel & rd], v[sel & rd], bins=[ue, ve], weights=m[sel & rd])
        nt, _, _ = np.histogram2d(u[sel], v[sel], bins=[ue, ve])
        f = np.where(nt >= 3, mr / np.maximum(mt, 1e-300), np.nan)
        return np.ma.masked_invalid(f.T)

    # Left: r-z in the +-10 deg slab around the electrode plane.
    nb = int(np.clip(round(rf / (1.25 * d)), 8, 16))  # bins across the sector
    re_edges = np.linspace(0, rf, nb + 1)
    ztop = min(hf, np.percentile(z, 99.5) + d)
    ze = np.arange(0, ztop + d, rf / nb)
    sel = np.abs(phi) <= 10.0
    f1 = fraction_map(r, z, sel, re_edges, ze)
    im = axs[0].pcolormesh(re_edges, ze, f1, cmap=cmap, vmin=0, vmax=vmax, shading="flat")
    th = np.linspace(math.pi, 2 * math.pi, 60)
    ex = np.concatenate([[rp - re], rp + re * np.cos(th), [rp + re]])
    ez = np.concatenate([[hf * 2], tip + re + re * np.sin(th), [hf * 2]])
    axs[0].plot(ex, ez, "r-", lw=1.5)
    axs[0].set_xlabel("r from furnace axis (m, model)")
    axs[0].set_ylabel("z (m, model)")
    axs[0].set_title("vertical plane through the electrode (|azimuth| < 10°)")
    axs[0].set_aspect("equal")
    axs[0].set_xlim(0, rf)
    axs[0].set_ylim(0, ze[-1])

    # Right: top view of the bed below the top of the tip hemisphere.
    sel2 = z < tip + re
    xe = np.linspace(0, rf, nb + 1)
    ye = np.linspace(0, rf * math.sin(math.pi / 3), int(round(nb * math.sin(math.pi / 3))) + 1)
    f2 = fraction_map(x, y, sel2, xe, ye)
    axs[1].pcolormesh(xe, ye, f2, cmap=cmap, vmin=0, vmax=vmax, shading="flat")
    t = np.linspace(0, 2 * math.pi, 100)
    axs[1].plot(rp + re * np.cos(t[:51]), re * np.sin(t[:51]), "r-", lw=1.5)
    for ring in case["feed_rings"]:
        cx, cy = ring / L * math.cos(math.pi / 6), ring / L * math.sin(math.pi / 6)
        pr = case["feed_port_radius"] / L
        axs[1].plot(cx + pr * np.cos(t), cy + pr * np.sin(t), "r--", lw=1)
    a = np.linspace(0, math.pi / 3, 60)
    axs[1].plot(rf * np.cos(a), rf * np.sin(a), "k-", lw=0.8)
    axs[1].plot([0, rf * 0.5], [0, rf * math.sin(math.pi / 3)], "k-", lw=0.8)
    axs[1].set_aspect("equal")
    axs[1].set_xlabel("x (m, model)")
    axs[1].set_ylabel("y (m, model)")
    axs[1].set_title(f"top view, z < tip + R_e = {tip + re:.3f} m")
    cb = fig.colorbar(im, ax=axs, shrink=0.85, label=f"{red_name} mass fraction")
    cb.ax.axhline(feed_xc, color="w", ls="--")
    fig.suptitle(f"{title}: {nframes} frames from t = {t_from:g} s, "
                 f"{len(x) // nframes} particles/frame (feed fraction {feed_xc:.2f}, dashed)")
    fig.savefig(out, dpi=110)

    # Zone fractions (all frames, whole sector), printed and optionally written.
    # distance from the tip centre (the hemisphere's centre), in electrode radii
    dtip = np.sqrt((x - rp) ** 2 + y ** 2 + (z - (tip + re)) ** 2) / re
    zones = {
        "under_tip": (dtip < 2.5) & (z < tip + re) & (np.hypot(x - rp, y) < 1.5 * re),
        "around_tip_1.5_3Re": (dtip >= 1.5) & (dtip < 3.0),
        "bulk_beyond_4Re": dtip >= 4.0,
        "top_layer": z > np.percentile(z, 90),
        "all": np.ones_like(z, dtype=bool),
    }
    rows = []
    for name, s in zones.items():
        mt = m[s].sum()
        frac = m[s & rd].sum() / mt if mt > 0 else float("nan")
        rows.append((name, int(s.sum() / nframes), frac))
        print(f"{title}: {name}: {s.sum() / nframes:.0f} particles/frame, "
              f"{red_name} mass fraction {frac:.3f}")
    if csv_out:
        new = not os.path.exists(csv_out)
        with open(csv_out, "a") as f:
            if new:
                f.write("case,zone,particles_per_frame,reductant_mass_fraction,feed_fraction,frames\n")
            for name, n, frac in rows:
                f.write(f"{title},{name},{n},{frac:.4f},{feed_xc:.4f},{nframes}\n")


if __name__ == "__main__":
    main()
