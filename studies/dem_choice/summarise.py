#!/usr/bin/env python3
"""Print the Markdown tables of the DEM-choice study (Python 3 standard library only).

Usage: python3 summarise.py [BENCH_DIR]      (default: the directory of this script)

Reads what run.sh wrote: BENCH_DIR/runs/NAME/{meta.txt, time.txt, log.small_bed,
r_corr.csv, r_nocorr.csv, r_walls.csv, atoms_*.liggghts, pairs.local} and
BENCH_DIR/precision/{r_*.csv, time_*.txt, atoms_50000*.liggghts}.

R columns (rca process DIR --cathode electrode --anode base, mean over the 3 dumped frames):
  corr    scene.toml: [simulation] youngs_modulus = E_sim, reductant real 400 MPa; the
          surfaces have no real modulus, so they keep their DEM modulus E_sim
  nocorr  scene_nocorr.toml: no real modulus anywhere, no overlap correction
  walls   scene_walls.toml: as corr, and both surfaces real 400 MPa as well
"""

import csv
import glob
import math
import os
import re
import statistics
import sys

E_TRUE = 400e6
NU = 0.25
R_COKE, RHO_COKE = 0.005, 900.0  # the particle with the shorter Rayleigh time
SOFT = ["E5e6", "E2e7", "E8e7", "E3.2e8"]
DT = ["dt4e-5", "E5e6", "dt1e-5"]


def rayleigh_time(e):
    g = e / (2.0 * (1.0 + NU))
    return math.pi * R_COKE * math.sqrt(RHO_COKE / g) / (0.1631 * NU + 0.8766)


def read_kv(path):
    d = {}
    for line in open(path):
        if "=" in line:
            k, v = line.strip().split("=", 1)
            d[k] = v
    return d


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def frames(path):
    """Yield (timestep, column names, rows) of a LIGGGHTS dump (custom or local)."""
    lines = open(path).read().split("\n")
    i = 0
    while i < len(lines):
        if lines[i].strip() != "ITEM: TIMESTEP":
            i += 1
            continue
        step = int(lines[i + 1])
        n = int(lines[i + 3])
        cols = lines[i + 8].split()[2:]
        rows = [lines[i + 9 + k].split() for k in range(n)]
        i += 9 + n
        yield step, cols, rows


def atoms_of(path):
    step, cols, rows = next(frames(path))
    ix = {c: k for k, c in enumerate(cols)}
    return step, {int(r[ix["id"]]): (int(r[ix["type"]]), float(r[ix["x"]]), float(r[ix["y"]]),
                                     float(r[ix["z"]]), float(r[ix["radius"]])) for r in rows}


def log_info(path):
    """Loop times, last thermo line (step atoms ke rke) of the last run."""
    loops, thermo = [], None
    txt = open(path).read().split("\n")
    for k, line in enumerate(txt):
        m = re.match(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", line)
        if m:
            loops.append(float(m.group(1)))
            # thermo block ends just before "Loop time"
            j = k - 1
            while j > 0 and not re.match(r"\s*\d+\s+\d+\s+\S+\s+\S+\s*$", txt[j]):
                j -= 1
            f = txt[j].split()
            thermo = (int(f[0]), int(f[1]), float(f[2]), float(f[3]))
    return loops, thermo


def run_info(d):
    m = read_kv(os.path.join(d, "meta.txt"))
    wall, user, sys_ = (float(x) for x in open(os.path.join(d, "time.txt")).read().split()[-3:])
    loops, thermo = log_info(os.path.join(d, "log.small_bed"))
    info = dict(name=m["name"], e=float(m["E_sim"]), dt=float(m["dt"]), nsettle=int(m["nsettle"]),
                steps=int(m["nsettle"]) + 2 * int(m["dumpevery"]),
                np=int(m["np"]), wall=wall, cpu=user + sys_, loops=loops, thermo=thermo)
    for v in ("corr", "nocorr", "walls"):
        rows = read_csv(os.path.join(d, "r_%s.csv" % v))
        rs = [float(r["resistance_ohm"]) for r in rows]
        info[v] = statistics.fmean(rs)
        info[v + "_frames"] = rs
        info[v + "_rows"] = rows
    # geometry of the first dumped frame
    first = sorted(glob.glob(os.path.join(d, "atoms_*.liggghts")),
                   key=lambda p: int(re.findall(r"(\d+)", os.path.basename(p))[-1]))[0]
    step, atoms = atoms_of(first)
    info["top"] = max(a[3] + a[4] for a in atoms.values())
    info["atoms"] = atoms
    info["n_atoms"] = len(atoms)
    # coke-coke overlaps from the pair dump, first frame
    _, cols, rows = next(frames(os.path.join(d, "pairs.local")))
    dcc = []
    npairs = len(rows)
    for r in rows:
        i, j = int(float(r[6])), int(float(r[7]))
        if atoms[i][0] == 1 and atoms[j][0] == 1:
            dcc.append(float(r[13]))
    info["npairs"] = npairs
    info["ncc"] = len(dcc)
    info["dcc_med"] = statistics.median(dcc)
    return info


def rel(a, b):
    return a / b - 1.0


def pct(x):
    return "%+.2f %%" % (100.0 * x)


def spread(vals):
    lo, hi = min(vals), max(vals)
    return lo, hi, hi / lo, (hi - lo) / statistics.fmean(vals), statistics.pstdev(vals) / statistics.fmean(vals)


def fnum(x, d=4):
    return "%.*g" % (d, x)


def main():
    bench = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    runs = {n: run_info(os.path.join(bench, "runs", n)) for n in SOFT + DT[:1] + DT[2:]}
    ref = runs["E3.2e8"]
    np_ = {r["np"] for r in runs.values()}

    print("## 1. Softening: E_sim from 5e6 to 3.2e8 Pa (64x), dt = 2e-5 s (5e6/E_sim)^1/2\n")
    print("NP = %s, same seeds; every step count scaled by 2e-5/dt, so the insertion batches "
          "(0, 0.1, 0.2, 0.3 s), the settle time (1.0 s) and the dump interval (0.01 s) are "
          "the same simulated times. Real reductant modulus 400 MPa. R = mean over the 3 "
          "dumped frames (t = 1.00, 1.01, 1.02 s). CPU = user + sys of the liggghts process; "
          "wall = its elapsed time (2-core machine shared with a cargo build, so wall > CPU).\n"
          % ", ".join(map(str, sorted(np_))))
    print("| E_sim (Pa) | dt (s) | dt/T_R | steps | LIGGGHTS CPU (s) | LIGGGHTS wall (s) | KE end (J) "
          "| bed top (mm) | pair rows | coke-coke rows | median δ_sim coke-coke (µm) | same, corrected (µm) "
          "| R corr (mΩ) | R nocorr (mΩ) | R corr+walls (mΩ) | frame-to-frame spread of R corr |")
    print("|" + "---|" * 16)
    for n in SOFT:
        r = runs[n]
        fac = (r["e"] / E_TRUE) ** (2.0 / 3.0)
        steps = r["steps"]
        fs = r["corr_frames"]
        print("| %g | %g | %.3f | %d | %.1f | %.1f | %.1e | %.1f | %d | %d | %.1f | %.2f | %.2f | %.2f | %.2f | %.1e |" % (
            r["e"], r["dt"], r["dt"] / rayleigh_time(r["e"]), steps, r["cpu"], r["wall"],
            r["thermo"][2] + r["thermo"][3], 1e3 * r["top"], r["npairs"], r["ncc"],
            1e6 * r["dcc_med"], 1e6 * r["dcc_med"] * fac,
            1e3 * r["corr"], 1e3 * r["nocorr"], 1e3 * r["walls"], (max(fs) - min(fs)) / statistics.fmean(fs)))
    print()
    print("Spread across the four E_sim (64x softening):\n")
    print("| variant | R min (mΩ) | R max (mΩ) | max/min | (max−min)/mean | std/mean "
          "| R(5e6)/R(3.2e8) − 1 | R(2e7)/R(3.2e8) − 1 | R(8e7)/R(3.2e8) − 1 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for v, label in (("corr", "corrected (reductant 400 MPa, surfaces at E_sim)"),
                     ("walls", "corrected, surfaces also 400 MPa"),
                     ("nocorr", "no correction")):
        vals = [runs[n][v] for n in SOFT]
        lo, hi, ratio, rng, sd = spread(vals)
        print("| %s | %.2f | %.2f | %.3f | %.1f %% | %.1f %% | %s | %s | %s |" % (
            label, 1e3 * lo, 1e3 * hi, ratio, 100 * rng, 100 * sd,
            pct(rel(runs["E5e6"][v], ref[v])), pct(rel(runs["E2e7"][v], ref[v])),
            pct(rel(runs["E8e7"][v], ref[v]))))
    print()
    print("Network per run (first frame, corrected scene): conductive contacts / particles in the "
          "solved network / reductant on the electrode / on the base:\n")
    print("| E_sim (Pa) | n_contacts | n_network | n_cathode | n_anode | n_deep |")
    print("|---|---|---|---|---|---|")
    for n in SOFT:
        row = runs[n]["corr_rows"][0]
        print("| %g | %s | %s | %s | %s | %s |" % (runs[n]["e"], row["n_contacts"], row["n_network"],
                                                  row["n_cathode"], row["n_anode"], row["n_deep"]))
    print()

    print("## 2. Time step at E_sim = 5e6 Pa\n")
    print("| dt (s) | dt/T_R | steps | LIGGGHTS CPU (s) | LIGGGHTS wall (s) | KE end (J) | pair rows "
          "| R corr (mΩ) | vs dt = 2e-5 | R nocorr (mΩ) | vs dt = 2e-5 |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    base = runs["E5e6"]
    for n in DT:
        r = runs[n]
        steps = r["steps"]
        print("| %g | %.3f | %d | %.1f | %.1f | %.1e | %d | %.3f | %s | %.3f | %s |" % (
            r["dt"], r["dt"] / rayleigh_time(r["e"]), steps, r["cpu"], r["wall"],
            r["thermo"][2] + r["thermo"][3], r["npairs"], 1e3 * r["corr"], pct(rel(r["corr"], base["corr"])),
            1e3 * r["nocorr"], pct(rel(r["nocorr"], base["nocorr"]))))
    print()

    print("## 3. Input precision (one frame, corrected scene, contacts recomputed from positions)\n")
    print("Positions and radii rewritten with %g (6 significant digits, LIGGGHTS' default); the "
          "wall contacts still come from walls.local. rca run 7 times each with --threads 1; times "
          "are medians (wall = whole process, the stages from --timings).\n")
    for sub, label, fr in (("fixture", "fixtures/liggghts_small (E_sim = 5e6), frame 50000", "50000"),
                           ("E3.2e8", "runs/E3.2e8 (E_sim = 3.2e8), frame 400000", "400000")):
        p = os.path.join(bench, "precision", sub)
        if os.path.isdir(p):
            section_precision(p, label, fr)

    real = {}
    for n in SOFT + ["dt4e-5", "dt1e-5"]:
        ds = [os.path.join(bench, "runs", n)] + sorted(glob.glob(os.path.join(bench, "runs", n + "_r*")))
        real[n] = [runs[n]] + [run_info(d) for d in ds[1:]]
    section_realisations(real)
    soft = {}
    for n in SOFT:
        d = os.path.join(bench, "runs", "soften_" + n)
        if os.path.isdir(d):
            soft[n] = run_info(d)
    allruns = [r for rs in real.values() for r in rs] + list(soft.values())
    print("All %d LIGGGHTS runs of this study: %.0f s wall, %.0f s CPU in total.\n" % (
        len(allruns), sum(r["wall"] for r in allruns), sum(r["cpu"] for r in allruns)))
    if soft:
        last = sorted(glob.glob(os.path.join(bench, "runs", "E3.2e8", "atoms_*.liggghts")),
                      key=lambda q: int(re.findall(r"(\d+)", os.path.basename(q))[-1]))[-1]
        section_soften(soft, atoms_of(last)[1])


def section_precision(p, label, fr):
    _, full = atoms_of(os.path.join(p, "atoms_%s.liggghts" % fr))
    _, g6 = atoms_of(os.path.join(p, "atoms_%s_g6.liggghts" % fr))
    dx = max(max(abs(full[i][k] - g6[i][k]) for k in (1, 2, 3)) for i in full)
    dr = max(abs(full[i][4] - g6[i][4]) for i in full)
    ids = sorted(i for i in full if full[i][0] == 1)  # coke: the conductive type

    def overlaps(a):
        out = {}
        for m, i in enumerate(ids):
            _, xi, yi, zi, ri = a[i]
            for j in ids[m + 1:]:
                _, xj, yj, zj, rj = a[j]
                d = ri + rj - math.sqrt((xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2)
                if d > 0:
                    out[(i, j)] = d
        return out

    of, og = overlaps(full), overlaps(g6)
    common = set(of) & set(og)
    dd = max(abs(of[k] - og[k]) for k in common)
    ddr = sorted(abs(og[k] / of[k] - 1) for k in common)
    print("**%s.** Rounding: max |Δx| = %.2g m, max |Δr| = %.2g m. Coke–coke overlaps: %d (full) / "
          "%d (%%g): %d lost, %d new. Common ones: max |Δδ| = %.2g m, median / max |Δδ|/δ = %.2g / %.2g; "
          "smallest δ = %.2g m, median δ = %.2g m.\n" % (
              label, dx, dr, len(of), len(og), len(set(of) - set(og)), len(set(og) - set(of)), dd,
              ddr[len(ddr) // 2], ddr[-1], min(of.values()), statistics.median(of.values())))
    variants = (("pairs", "full precision, contacts from pairs.local (delta column)"),
                ("full", "full precision (%.17g), contacts from positions"),
                ("g6", "positions and radii %g, contacts from positions"))
    res = {}
    for v, _ in variants:
        rows = [read_csv(q)[0] for q in sorted(glob.glob(os.path.join(p, "r_%s_*.csv" % v)))]
        ts = [float(x) for x in open(os.path.join(p, "time_%s.txt" % v)).read().split()]
        med = {k: statistics.median(float(r[k]) for r in rows) for k in ("parse_s", "contacts_s", "graph_s", "solve_s")}
        res[v] = (float(rows[0]["resistance_ohm"]), rows[0], ts, med)
    print("| input | n_contacts | R (Ω) | vs full-precision positions | vs pair dump | rca wall (ms) "
          "| parse (ms) | contacts (ms) | graph + solve (ms) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for v, lab in variants:
        r, row, ts, med = res[v]
        print("| %s | %s | %.17g | %.2e | %.2e | %.1f | %.2f | %.2f | %.2f |" % (
            lab, row["n_contacts"], r, rel(r, res["full"][0]), rel(r, res["pairs"][0]),
            1e3 * statistics.median(ts), 1e3 * med["parse_s"], 1e3 * med["contacts_s"],
            1e3 * (med["graph_s"] + med["solve_s"])))
    print()


def mean_se(vals):
    m = statistics.fmean(vals)
    sd = statistics.stdev(vals) if len(vals) > 1 else float("nan")
    return m, sd, sd / math.sqrt(len(vals))


def fit_log(points):
    """OLS of ln R on x = log_64(E/5e6); returns (slope, its standard error)."""
    xs = [math.log(e / 5e6) / math.log(64.0) for e, _ in points]
    ys = [math.log(r) for _, r in points]
    n = len(xs)
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    a = my - b * mx
    rss = sum((y - a - b * x) ** 2 for x, y in zip(xs, ys))
    return b, math.sqrt(rss / (n - 2) / sxx)


def section_realisations(real):
    print("## 4. Realisation scatter (same seeds, dt x 1, 1.001, 1.002, 1.003)\n")
    print("A 0.1 % change of dt (same seeds, same step counts) gives a different pour and packing; "
          "each row lists the 4 realisations of one case. `overlap bias` = R_nocorr/R_corr − 1 on the "
          "SAME packing (noise-free per realisation): the part of the softening the correction "
          "removes.\n")
    print("| case | E_sim (Pa) | dt (s) | atoms | R corr per realisation (mΩ) | R corr mean ± SE (mΩ) | SD/mean "
          "| R nocorr mean ± SE (mΩ) | R walls mean ± SE (mΩ) | overlap bias, mean (min…max) | n_network mean | n_cathode mean | pair rows mean | bed top mean (mm) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n, rs in real.items():
        c = [r["corr"] for r in rs]
        u = [r["nocorr"] for r in rs]
        w = [r["walls"] for r in rs]
        bias = [b / a - 1 for a, b in zip(c, u)]
        mc, sdc, sec = mean_se(c)
        mu, _, seu = mean_se(u)
        mw, _, sew = mean_se(w)
        atoms = sorted({int(r["corr_rows"][0]["n_particles"]) for r in rs})
        nn = statistics.fmean(int(r["corr_rows"][0]["n_network"]) for r in rs)
        nc = statistics.fmean(int(r["corr_rows"][0]["n_cathode"]) for r in rs)
        print("| %s | %g | %g | %s | %s | %.1f ± %.1f | %.0f %% | %.1f ± %.1f | %.1f ± %.1f | %+.1f %% (%+.1f…%+.1f) | %.0f | %.1f | %.0f | %.1f |" % (
            n, rs[0]["e"], rs[0]["dt"], "/".join(map(str, atoms)), " ".join("%.1f" % (1e3 * x) for x in c),
            1e3 * mc, 1e3 * sec, 100 * sdc / mc, 1e3 * mu, 1e3 * seu, 1e3 * mw, 1e3 * sew,
            100 * statistics.fmean(bias), 100 * min(bias), 100 * max(bias), nn, nc,
            statistics.fmean(r["npairs"] for r in rs), 1e3 * statistics.fmean(r["top"] for r in rs)))
    print()
    print("Trend over the 64x softening from all 16 pours (OLS of ln R on log64(E_sim/5e6)); "
          "`change` = R(5e6)/R(3.2e8) − 1 from the fit, ± its standard error; pooled SD/mean = "
          "scatter of one pour about its E_sim's mean:\n")
    print("| variant | R mean at 5e6 / 2e7 / 8e7 / 3.2e8 (mΩ) | change 3.2e8 → 5e6 from fit | pooled SD/mean of one pour "
          "| (max−min)/mean of the 4 means |")
    print("|---|---|---|---|---|")
    for v, label in (("corr", "corrected (reductant 400 MPa, surfaces at E_sim)"),
                     ("walls", "corrected, surfaces also 400 MPa"),
                     ("nocorr", "no correction")):
        pts = [(r["e"], r[v]) for n in SOFT for r in real[n]]
        b, se = fit_log(pts)
        # fit slope b is ln R(3.2e8) - ln R(5e6); report R(5e6)/R(3.2e8) - 1
        ch, che = math.exp(-b) - 1, math.exp(-b) * se
        means = [statistics.fmean(r[v] for r in real[n]) for n in SOFT]
        pooled = math.sqrt(statistics.fmean(statistics.variance([r[v] for r in real[n]]) / statistics.fmean(
            [r[v] for r in real[n]]) ** 2 for n in SOFT))
        print("| %s | %s | %+.1f %% ± %.1f %% | %.0f %% | %.0f %% |" % (
            label, " / ".join("%.1f" % (1e3 * m) for m in means), 100 * ch, 100 * che, 100 * pooled,
            100 * (max(means) - min(means)) / statistics.fmean(means)))
    print()
    print("Time step at E_sim = 5e6 over the 4 realisations each:\n")
    print("| dt (s) | R corr mean ± SE (mΩ) | vs dt = 2e-5 | R nocorr mean ± SE (mΩ) | vs dt = 2e-5 |")
    print("|---|---|---|---|---|")
    b = real["E5e6"]
    mb = statistics.fmean(r["corr"] for r in b)
    mbu = statistics.fmean(r["nocorr"] for r in b)
    for n in ("dt4e-5", "E5e6", "dt1e-5"):
        mc, _, sec = mean_se([r["corr"] for r in real[n]])
        mu, _, seu = mean_se([r["nocorr"] for r in real[n]])
        print("| %g | %.1f ± %.1f | %s | %.1f ± %.1f | %s |" % (
            real[n][0]["dt"], 1e3 * mc, 1e3 * sec, pct(mc / mb - 1), 1e3 * mu, 1e3 * seu, pct(mu / mbu - 1)))
    print()


def section_soften(soft, soft_src):
    print("## 5. One packing softened (last frame of the E_sim = 3.2e8 pour, re-settled 0.5 s at each E_sim)\n")
    print("in.restiffen reads that frame at rest (no friction history) and re-settles it at E_sim "
          "with dt = 2e-5 (5e6/E_sim)^1/2. The 3.2e8 row is the control (same stiffness: only the "
          "restart itself). Displacement = particle centre movement from the source frame to the "
          "first dumped frame.\n")
    ctrl = soft["E3.2e8"]
    print("| E_sim (Pa) | dt (s) | LIGGGHTS CPU (s) | KE end (J) | bed top (mm) | median / p90 displacement (µm) "
          "| pair rows | median δ_sim coke-coke (µm) | n_network | n_cathode | R corr (mΩ) | vs control "
          "| R nocorr (mΩ) | vs control | R corr+walls (mΩ) | vs control |")
    print("|" + "---|" * 16)
    for n in SOFT:
        r = soft[n]
        disp = sorted(math.dist(r["atoms"][i][1:4], soft_src[i][1:4]) for i in r["atoms"])
        row = r["corr_rows"][0]
        print("| %g | %g | %.1f | %.1e | %.1f | %.0f / %.0f | %d | %.1f | %s | %s | %.2f | %s | %.2f | %s | %.2f | %s |" % (
            r["e"], r["dt"], r["cpu"], r["thermo"][2] + r["thermo"][3], 1e3 * r["top"],
            1e6 * disp[len(disp) // 2], 1e6 * disp[int(0.9 * len(disp))], r["npairs"], 1e6 * r["dcc_med"],
            row["n_network"], row["n_cathode"],
            1e3 * r["corr"], pct(rel(r["corr"], ctrl["corr"])), 1e3 * r["nocorr"], pct(rel(r["nocorr"], ctrl["nocorr"])),
            1e3 * r["walls"], pct(rel(r["walls"], ctrl["walls"]))))
    print()


if __name__ == "__main__":
    main()
