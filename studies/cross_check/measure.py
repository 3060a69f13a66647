#!/usr/bin/env python3
"""Measurements of the cross-check, the same code for both engines' output.

usage: measure.py impact WORK RESULTS     WORK/impact/{liggghts,dem}/SLUG.dump -> RESULTS/impact.csv
       measure.py pour   WORK RESULTS     WORK/pour/{liggghts,dem}_sK            -> RESULTS/pour.csv,
                                          RESULTS/pour_zhist.csv
       measure.py tiny   WORK RESULTS     WORK/tiny/{liggghts,dem}_sK (+ *_base.csv, *_sym.csv)
                                          -> RESULTS/tiny.csv, RESULTS/tiny_resistance.csv

Standard library only. Dumps are the LIGGGHTS formats of in.furnace (atoms_*.liggghts,
pairs_*.local, walls_*.local), which `rca dem` writes too.
"""
import csv
import glob
import math
import os
import random
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "liggghts_inputs", "furnace"))
import check_run  # noqa: E402  (read_vars, read_thermo, read_atoms, read_csv)
import cases  # noqa: E402

ENGINES = ("liggghts", "dem")


# ---------------------------------------------------------------- impacts
def read_multi_dump(path):
    """[(step, {id: [x y z vx vy vz wx wy wz]})] of a multi-frame dump custom."""
    frames = []
    with open(path) as fh:
        lines = fh.read().splitlines()
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            n = int(lines[k + 3])
            rows = {}
            for l in lines[k + 9 : k + 9 + n]:
                f = l.split()
                rows[int(f[0])] = [float(v) for v in f[1:10]]
            frames.append((step, rows))
            k += 9 + n
        else:
            k += 1
    return frames


def measure_impact(path, case):
    name, wall, e, mu, vn, vt, _ = case
    r = cases.R
    frames = read_multi_dump(path)

    def overlap(rows):
        if wall:
            return r - rows[1][2]
        a, b = rows[1], rows[2]
        return 2 * r - math.dist(a[:3], b[:3])

    flags = [overlap(rows) > 0 for step, rows in frames[1:]]
    n_contact = sum(flags)
    intervals = sum(1 for i, f in enumerate(flags) if f and (i == 0 or not flags[i - 1]))
    last = frames[-1][1]
    first = frames[0][1]
    out = {"steps_in_contact": n_contact, "contacts": intervals, "separated": not flags[-1]}
    dt = cases.dt_of(case)
    out["t_contact"] = n_contact * dt
    if wall:
        v0, v1 = first[1], last[1]
        out["e"] = v1[5] / vn
        out["dvn"] = v1[5] - v0[5]
        out["dvt"] = v0[3] - v1[3]
        out["omega"] = v1[7]
        out["slip_end"] = v1[3] - v1[7] * r  # > 0: still sliding at the end
    else:
        a0, b0, a1, b1 = first[1], first[2], last[1], last[2]
        out["e"] = -(b1[3] - a1[3]) / (b0[3] - a0[3])
        out["dvn"] = abs(a1[3] - a0[3])
        out["dvt"] = abs(a1[4] - a0[4])
        out["omega"] = abs(a1[8])
        # relative slip velocity (y) of the two surfaces at the contact point, at the end:
        # v1y + w1z R - (v2y - w2z R) (contact at +R x of sphere 1, -R x of sphere 2)
        out["slip_end"] = (a1[4] + a1[8] * r) - (b1[4] - b1[8] * r)
    return out


def impact(work, results):
    rows = []
    for c in cases.CASES:
        s = cases.slug(c[0])
        a = cases.analytic(c)
        row = {"case": c[0], "slug": s, "dt": cases.dt_of(c)}
        for k in ("e", "t_hertz", "t_ode", "dvn", "dvt", "omega", "sliding"):
            row[f"analytic_{k}"] = a.get(k, "")
        for eng in ENGINES:
            p = os.path.join(work, "impact", eng, s + ".dump")
            m = measure_impact(p, c)
            for k, v in m.items():
                row[f"{eng}_{k}"] = v
        # bit-level agreement of the final state
        fl = read_multi_dump(os.path.join(work, "impact", "liggghts", s + ".dump"))[-1][1]
        fd = read_multi_dump(os.path.join(work, "impact", "dem", s + ".dump"))[-1][1]
        diff = 0.0
        for i in fl:
            for k in range(9):
                ref = max(abs(fl[i][k]), 1e-300)
                if abs(fl[i][k]) > 1e-12:
                    diff = max(diff, abs(fl[i][k] - fd[i][k]) / ref)
        row["max_rel_diff_final_state"] = diff
        rows.append(row)
    write_csv(os.path.join(results, "impact.csv"), rows)


# ---------------------------------------------------------------- dumps
def frame_files(run_dir, kind):
    pat = {"atoms": "atoms_*.liggghts", "pairs": "pairs_*.local", "walls": "walls_*.local"}[kind]
    fs = glob.glob(os.path.join(run_dir, pat))
    return sorted(fs, key=lambda p: int(re.findall(r"(\d+)", os.path.basename(p))[-1]))


def step_of(path):
    return int(re.findall(r"(\d+)", os.path.basename(path))[-1])


def read_atoms_full(path):
    """{id: (type, x, y, z, radius, vx, vy, vz, mass)}."""
    with open(path) as fh:
        lines = fh.read().splitlines()
    head = lines[8].split()[2:]
    ix = {c: k for k, c in enumerate(head)}
    out = {}
    for l in lines[9:]:
        f = l.split()
        if len(f) == len(head):
            out[int(f[ix["id"]])] = (
                int(f[ix["type"]]),
                float(f[ix["x"]]),
                float(f[ix["y"]]),
                float(f[ix["z"]]),
                float(f[ix["radius"]]),
                float(f[ix["vx"]]),
                float(f[ix["vy"]]),
                float(f[ix["vz"]]),
                float(f[ix["mass"]]),
            )
    return out


def read_local(path):
    """Rows of a dump local as lists of floats."""
    with open(path) as fh:
        lines = fh.read().splitlines()
    return [[float(v) for v in l.split()] for l in lines[9:] if l.strip()]


class Geom:
    """The sector of furnace.vars, distances for the control volume."""

    def __init__(self, gen_dir):
        g = check_run.read_vars(os.path.join(gen_dir, "furnace.vars"))
        self.g = g
        self.rf, self.re, self.pitch = g["g_rf"], g["g_re"], g["g_pitch"]
        self.tip_cz, self.burden, self.dmax = g["g_tip_cz"], g["g_burden"], g["g_dmax"]
        self.ports = [(g["g_port1_x"], g["g_port1_y"]), (g["g_port2_x"], g["g_port2_y"])]
        self.port_r = g["g_port_r"]

    def wall_distance(self, x, y, z):
        """Distance of a point from the nearest of outer wall, the two symmetry planes, the
        electrode (cylinder above the tip centre, hemisphere below) and the base."""
        d_out = self.rf - math.hypot(x, y)
        d_y0 = y
        d_60 = 0.8660254037844386 * x - 0.5 * y
        if z >= self.tip_cz:
            d_el = math.hypot(x - self.pitch, y) - self.re
        else:
            d_el = math.dist((x, y, z), (self.pitch, 0.0, self.tip_cz)) - self.re
        return min(d_out, d_y0, d_60, d_el, z)

    def in_cv(self, x, y, z, margin, zhi):
        return z <= zhi and self.wall_distance(x, y, z) >= margin


def percentile(v, q):
    v = sorted(v)
    if not v:
        return float("nan")
    k = q * (len(v) - 1)
    i = int(math.floor(k))
    j = min(i + 1, len(v) - 1)
    return v[i] + (k - i) * (v[j] - v[i])


_CV_VOLUME = {}


def cv_volume(geom, margin, zhi, n_points=1000000, seed=12345):
    """Volume of the control volume, m^3, by sampling its bounding box (the same points for
    every run, so its sampling error is common to all runs and engines)."""
    key = (geom.rf, margin, zhi)
    if key not in _CV_VOLUME:
        rng = random.Random(seed)
        ymax = geom.rf * 0.8660254037844386
        n_in = 0
        for _ in range(n_points):
            x = rng.uniform(0, geom.rf)
            y = rng.uniform(0, ymax)
            z = rng.uniform(margin, zhi)
            n_in += geom.in_cv(x, y, z, margin, zhi)
        _CV_VOLUME[key] = n_in / n_points * geom.rf * ymax * (zhi - margin)
    return _CV_VOLUME[key]


def _ball_points(n=4000, seed=777):
    rng = random.Random(seed)
    pts = []
    while len(pts) < n:
        p = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
        if p[0] ** 2 + p[1] ** 2 + p[2] ** 2 <= 1.0:
            pts.append(p)
    return pts


BALL = _ball_points()


def packing_fraction(atoms, geom, margin, zhi):
    """Solid fraction of the control volume: the volume of every sphere inside it (exact for
    spheres wholly inside — the depth function min(wall distance - margin, zhi - z) is
    1-Lipschitz — and by 4000 fixed points of the unit ball for spheres cut by its boundary),
    over the control volume."""
    solid = 0.0
    for a in atoms.values():
        x, y, z, r = a[1], a[2], a[3], a[4]
        depth = min(geom.wall_distance(x, y, z) - margin, zhi - z)
        v = 4.0 / 3.0 * math.pi * r**3
        if depth >= r:
            solid += v
        elif depth > -r:
            k = sum(geom.in_cv(x + r * p[0], y + r * p[1], z + r * p[2], margin, zhi) for p in BALL)
            solid += v * k / len(BALL)
    return solid / cv_volume(geom, margin, zhi)


MESH_NAMES = ["base", "electrode", "symmetry", "electrode_plane", "wall"]


def bed_stats(run_dir, gen_dir, margin_d=2.0, zhi=None):
    """Statistics of the last frame of a run (dict) and the contact-count histogram of the
    particles in the control volume."""
    geom = Geom(gen_dir)
    fa = frame_files(run_dir, "atoms")[-1]
    step = step_of(fa)
    atoms = read_atoms_full(fa)
    pairs = read_local(os.path.join(run_dir, f"pairs_{step}.local"))
    walls = read_local(os.path.join(run_dir, f"walls_{step}.local"))
    d = geom.dmax
    margin = margin_d * d
    zhi = zhi if zhi is not None else 5.0 * d
    zs = [a[3] for a in atoms.values()]
    nz = {i: 0 for i in atoms}
    overlaps = []
    for p in pairs:
        i, j, delta = int(p[6]), int(p[7]), p[13]
        if delta <= 0:
            continue
        nz[i] += 1
        nz[j] += 1
        ri, rj = atoms[i][4], atoms[j][4]
        overlaps.append(delta / (ri * rj / (ri + rj)))  # delta / R*
    # wall contacts: rows of walls_*.local, and particles (LIGGGHTS lists a particle once per
    # touched facet; rca process keeps the deepest row per particle)
    nwall = [0] * len(MESH_NAMES)
    deepest = [dict() for _ in MESH_NAMES]
    for w in walls:
        m, pid = int(w[6]), int(w[8])
        nwall[m] += 1
        deepest[m][pid] = max(deepest[m].get(pid, 0.0), w[13])
    cv = [i for i, a in atoms.items() if geom.in_cv(a[1], a[2], a[3], margin, zhi)]
    zc = [nz[i] for i in cv]
    phi = packing_fraction(atoms, geom, margin, zhi)
    ke = sum(0.5 * a[8] * (a[5] ** 2 + a[6] ** 2 + a[7] ** 2) for a in atoms.values())
    hist = [0] * 13
    for z in zc:
        hist[min(z, 12)] += 1
    out = {
        "time_s": step * geom.g["g_dt"],
        "particles": len(atoms),
        "reductant_fraction": sum(a[0] == 1 for a in atoms.values()) / len(atoms),
        "ke_J": ke,
        "bed_h90_m": percentile(zs, 0.9),
        "bed_zmax_m": max(zs),
        "cv_particles": len(cv),
        "cv_packing_fraction": phi,
        "cv_volume_m3": cv_volume(geom, margin, zhi),
        "cv_mean_coordination": sum(zc) / len(zc),
        "all_mean_coordination": 2.0 * len(overlaps) / len(atoms),
        "pair_contacts": len(overlaps),
        "cv_rattlers_z_le_1": sum(z <= 1 for z in zc) / len(zc),
        "overlap_mean": sum(overlaps) / len(overlaps),
        "overlap_q10": percentile(overlaps, 0.1),
        "overlap_q50": percentile(overlaps, 0.5),
        "overlap_q90": percentile(overlaps, 0.9),
        "overlap_q99": percentile(overlaps, 0.99),
        "overlap_max": max(overlaps),
    }
    for k, n in enumerate(MESH_NAMES):
        out[f"wall_contacts_{n}"] = len(deepest[k])
        out[f"wall_rows_{n}"] = nwall[k]
        out[f"wall_overlap_median_um_{n}"] = 1e6 * percentile(list(deepest[k].values()), 0.5)
    return out, [h / len(zc) for h in hist]


def runs_of(work, what):
    out = []
    for p in sorted(glob.glob(os.path.join(work, what, "*_s*"))):
        m = re.match(r"(liggghts|liggghts96|dem|demfeedfix)_s(\d+)$", os.path.basename(p))
        if m and os.path.isdir(p):
            out.append((m.group(1), int(m.group(2)), p))
    return out


def pour(work, results):
    rows, hrows = [], []
    for eng, seed, p in runs_of(work, "pour"):
        gen = os.path.join(work, "gen_pour")
        s, hist = bed_stats(p, gen)
        rows.append({"engine": eng, "seed": seed, **s})
        hrows.append({"engine": eng, "seed": seed, **{f"P{z}": h for z, h in enumerate(hist)}})
        print(f"pour {eng} seed {seed}: {s['particles']} particles, phi {s['cv_packing_fraction']:.4f}, Z {s['cv_mean_coordination']:.3f}, h90 {s['bed_h90_m']:.4f}", file=sys.stderr)
    write_csv(os.path.join(results, "pour.csv"), rows)
    write_csv(os.path.join(results, "pour_zhist.csv"), hrows)


# ---------------------------------------------------------------- consuming tiny case
D_MELT = (1 + math.sqrt(1 - 0.7)) / 0.7
D_RXN = (1 + math.sqrt(1 - 0.45)) / 0.45


def tiny(work, results):
    gen = os.path.join(work, "gen_tiny")
    geom = Geom(gen)
    g = geom.g
    rows, rrows = [], []
    for eng, seed, p in runs_of(work, "tiny"):
        thermo = check_run.read_thermo(os.path.join(p, "log.furnace"))
        t_start = thermo[0]["time"]
        t_end = thermo[-1]["time"]
        t_half = t_start + 0.5 * (t_end - t_start)
        # thermo rows at the dump times; the second half of the consuming phase
        h0 = min(thermo, key=lambda r: abs(r["time"] - t_half))
        h1 = thermo[-1]
        span = h1["time"] - h0["time"]
        # composition of what was inserted while consuming: particles first seen in a frame
        # after the consumption start (the few consumed before their first dump are missed)
        seen, fed_types = set(), []
        for f in frame_files(p, "atoms"):
            t_f = step_of(f) * g["g_dt"]
            ids = read_atoms_full(f)
            for pid, a in ids.items():
                if pid not in seen and t_f > t_start + 1e-9:
                    fed_types.append(a[0])
                seen.add(pid)
        frames = [f for f in frame_files(p, "atoms") if step_of(f) * g["g_dt"] >= t_half - 1e-9]
        lv, npart, fnear, fbulk, nnear = [], [], [], [], []
        cx, cz, re_ = g["g_pitch"], g["g_tip_cz"], g["g_re"]
        for f in frames:
            _, parts = check_run.read_atoms(f)
            zs = sorted(z for _, x, y, z in parts if all(math.hypot(x - px, y - py) > geom.port_r for px, py in geom.ports))
            lv.append(zs[int(0.9 * (len(zs) - 1))])
            npart.append(len(parts))
            near = [t for t, x, y, z in parts if math.dist((x, y, z), (cx, 0.0, cz)) / re_ <= D_MELT]
            bulk = [t for t, x, y, z in parts if math.dist((x, y, z), (cx, 0.0, cz)) / re_ > D_RXN]
            fnear.append(sum(t == 1 for t in near) / max(len(near), 1))
            fbulk.append(sum(t == 1 for t in bulk) / max(len(bulk), 1))
            nnear.append(len(near))
        row = {
            "engine": eng,
            "seed": seed,
            "t_half_s": h0["time"],
            "t_end_s": h1["time"],
            "frames_second_half": len(frames),
            "consumed_reductant": h1["eaten_c"],
            "consumed_ore": h1["eaten_m"],
            "fed_while_consuming": (h1["fed1"] + h1["fed2"]) - (thermo[0]["fed1"] + thermo[0]["fed2"]),
            "rate_reductant_per_s": (h1["eaten_c"] - h0["eaten_c"]) / span,
            "rate_ore_per_s": (h1["eaten_m"] - h0["eaten_m"]) / span,
            "rate_reductant_kg_per_s": (h1["mass_c"] - h0["mass_c"]) / span,
            "rate_ore_kg_per_s": (h1["mass_m"] - h0["mass_m"]) / span,
            "level_mean_m": sum(lv) / len(lv),
            "level_min_m": min(lv),
            "level_max_m": max(lv),
            "particles_mean": sum(npart) / len(npart),
            "reductant_fraction_near_tip": sum(fnear) / len(fnear),
            "reductant_fraction_bulk": sum(fbulk) / len(fbulk),
            "particles_near_tip": sum(nnear) / len(nnear),
            "reductant_fraction_fed": sum(t == 1 for t in fed_types) / max(len(fed_types), 1),
        }
        for mode in ("base", "sym"):
            csvp = os.path.join(work, "tiny", f"{eng}_s{seed}_{mode}.csv")
            rs = [r for r in check_run.read_csv(csvp) if float(r["time_s"]) >= t_start - 1e-9]
            late = [r for r in rs if float(r["time_s"]) >= t_half - 1e-9]
            conn = [r for r in late if r["connected"] == "true" and math.isfinite(float(r["resistance_full_ohm"]))]
            vals = sorted(float(r["resistance_full_ohm"]) for r in conn)
            row[f"{mode}_connected_second_half"] = len(conn)
            row[f"{mode}_frames_second_half"] = len(late)
            row[f"{mode}_connected_all"] = sum(r["connected"] == "true" for r in rs)
            row[f"{mode}_frames_all"] = len(rs)
            row[f"{mode}_median_mohm"] = 1e3 * percentile(vals, 0.5) if vals else ""
            for r in rs:
                rrows.append({
                    "engine": eng, "seed": seed, "mode": mode, "time_s": float(r["time_s"]),
                    "second_half": float(r["time_s"]) >= t_half - 1e-9,
                    "connected": r["connected"],
                    "resistance_full_mohm": 1e3 * float(r["resistance_full_ohm"]) if r["connected"] == "true" else "",
                    "n_cathode": r["n_cathode"], "n_anode": r["n_anode"], "n_network": r["n_network"],
                })
        rows.append(row)
        print(f"tiny {eng} seed {seed}: level {row['level_mean_m']:.4f}, N {row['particles_mean']:.0f}, base connected {row['base_connected_second_half']}/{row['base_frames_second_half']}", file=sys.stderr)
    write_csv(os.path.join(results, "tiny.csv"), rows)
    write_csv(os.path.join(results, "tiny_resistance.csv"), rrows)


def write_csv(path, rows):
    keys = []
    for r in rows:
        for k in r:
            if k not in keys:
                keys.append(k)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})


def main():
    what, work, results = sys.argv[1:4]
    os.makedirs(results, exist_ok=True)
    {"impact": impact, "pour": pour, "tiny": tiny}[what](work, results)


if __name__ == "__main__":
    main()
