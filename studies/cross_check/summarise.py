#!/usr/bin/env python3
"""Markdown tables of the cross-check from results/*.csv (written by measure.py).

usage: summarise.py RESULTS_DIR > RESULTS_DIR/tables.md

Agreement criterion for the seed-averaged quantities: the difference of the two engines' means
is within twice its standard error, |mean_L - mean_D| <= 2 sqrt(sd_L^2/n_L + sd_D^2/n_D)
(|t| <= 2, Welch); sd is the seed-to-seed standard deviation. Standard library only.
"""
import csv
import math
import os
import sys


def load(path):
    if not os.path.exists(path):
        return []
    with open(path) as fh:
        return list(csv.DictReader(fh))


def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def mean_sd(v):
    v = [x for x in v if x is not None and math.isfinite(x)]
    n = len(v)
    if n == 0:
        return float("nan"), float("nan"), 0
    m = sum(v) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (n - 1)) if n > 1 else float("nan")
    return m, sd, n


def fmt(x, digits=4):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    if x == 0:
        return "0"
    a = abs(x)
    if a >= 1e4 or a < 1e-3:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{max(digits - 1 - int(math.floor(math.log10(a))), 0)}f}"


def compare_row(label, lv, dv, digits=4, scale=1.0):
    ml, sl, nl = mean_sd([x * scale if x is not None else None for x in lv])
    md, sd, nd = mean_sd([x * scale if x is not None else None for x in dv])
    diff = md - ml
    se = math.sqrt((sl**2 / nl if nl > 1 else 0) + (sd**2 / nd if nd > 1 else 0)) if nl and nd else float("nan")
    t = diff / se if se and se > 0 else (0.0 if diff == 0 else float("inf"))
    ok = "yes" if abs(t) <= 2 else "**no**"
    return f"| {label} | {fmt(ml, digits)} ± {fmt(sl, 2)} | {fmt(md, digits)} ± {fmt(sd, 2)} | {fmt(diff, 2)} | {fmt(t, 2)} | {ok} |"


HEAD = "| quantity | LIGGGHTS mean ± sd | rca dem mean ± sd | dem − LIGGGHTS | t | agree (\\|t\\| ≤ 2) |\n|---|---|---|---|---|---|"


def impact_tables(res):
    rows = load(os.path.join(res, "impact.csv"))
    if not rows:
        return
    print("## 1. Two-sphere and sphere-on-wall impacts\n")
    print("Material of the tiny case's ore: R = 15 mm, ρ = 1800 kg/m³, E = 5 MPa, ν = 0.25 (all type pairs the same). "
          "\"fine\" dt = t_c(e = 1)/2000; furnace dt = 1.6e-4 s. Analytic: e = input e (exact for this damping, "
          "the ODE returns it to 3e-7); t_c = Hertz (e = 1) or the damped Hertz ODE (RK4, e < 1); sliding: "
          "Δv_t = μΔv_n, ω = 5μΔv_n/(2R). Measured from the dumps of every step by the same code for both engines "
          "(measure.py): e from the normal velocities, contact time = steps with overlap × dt, Δv_t and ω after separation.\n")
    print("| case | dt (s) | e analytic | e LIGGGHTS | e rca dem | t_c analytic (ms) | t_c LIGGGHTS | t_c rca dem | Δv_t/(μΔv_n) LIGGGHTS | rca dem | ω analytic (rad/s) | ω LIGGGHTS | ω rca dem | max rel. diff. of the final state, dem vs LIGGGHTS |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        mu = None
        for part in r["case"].split():
            if part.startswith("mu="):
                mu = float(part[3:])
        obl = num(r["analytic_omega"]) is not None
        an_dvn = num(r["analytic_dvn"])

        def ratio(eng):
            if not obl:
                return "–"
            return fmt(num(r[f"{eng}_dvt"]) / (mu * num(r[f"{eng}_dvn"])), 5)

        print("| " + " | ".join([
            r["case"],
            fmt(num(r["dt"]), 3),
            fmt(num(r["analytic_e"]), 5),
            fmt(num(r["liggghts_e"]), 6),
            fmt(num(r["dem_e"]), 6),
            fmt(1e3 * num(r["analytic_t_ode"]), 5),
            fmt(1e3 * num(r["liggghts_t_contact"]), 5),
            fmt(1e3 * num(r["dem_t_contact"]), 5),
            ratio("liggghts"),
            ratio("dem"),
            fmt(num(r["analytic_omega"]), 5) if obl else "0",
            fmt(num(r["liggghts_omega"]), 5),
            fmt(num(r["dem_omega"]), 5),
            fmt(num(r["max_rel_diff_final_state"]), 2),
        ]) + " |")
    print()
    print("Relative deviations from the analytic values (the same for both engines):\n")
    print("| case | e | t_c | ω | slip velocity at the end (m/s; > 0 = slid throughout) |")
    print("|---|---|---|---|---|")
    for r in rows:
        e_a, e_m = num(r["analytic_e"]), num(r["liggghts_e"])
        t_a, t_m = num(r["analytic_t_ode"]), num(r["liggghts_t_contact"])
        w_a, w_m = num(r["analytic_omega"]), num(r["liggghts_omega"])
        print(f"| {r['case']} | {100 * (e_m - e_a) / e_a:+.3f} % | {100 * (t_m - t_a) / t_a:+.2f} % | "
              + (f"{100 * (w_m - w_a) / w_a:+.2f} %" if w_a else "–")
              + f" | {fmt(num(r['liggghts_slip_end']), 3) if w_a else '–'} |")
    print()


POUR_Q = [
    ("particles", "particles", 5, 1),
    ("bed height: 90th percentile of z (mm)", "bed_h90_m", 4, 1e3),
    ("bed top: max z (mm)", "bed_zmax_m", 4, 1e3),
    ("packing fraction, control volume", "cv_packing_fraction", 4, 1),
    ("particles in the control volume", "cv_particles", 4, 1),
    ("mean coordination number, control volume", "cv_mean_coordination", 4, 1),
    ("mean coordination number, whole bed (2 × pairs / N)", "all_mean_coordination", 4, 1),
    ("rattlers (z ≤ 1), control volume", "cv_rattlers_z_le_1", 3, 1),
    ("particle–particle contacts", "pair_contacts", 5, 1),
    ("overlap δ/R*: mean (× 10⁻³)", "overlap_mean", 4, 1e3),
    ("overlap δ/R*: 10 % quantile (× 10⁻³)", "overlap_q10", 4, 1e3),
    ("overlap δ/R*: median (× 10⁻³)", "overlap_q50", 4, 1e3),
    ("overlap δ/R*: 90 % quantile (× 10⁻³)", "overlap_q90", 4, 1e3),
    ("overlap δ/R*: 99 % quantile (× 10⁻³)", "overlap_q99", 4, 1e3),
    ("overlap δ/R*: max (× 10⁻³)", "overlap_max", 4, 1e3),
    ("particles touching the base", "wall_contacts_base", 4, 1),
    ("  its walls_*.local rows", "wall_rows_base", 4, 1),
    ("  median wall overlap (µm)", "wall_overlap_median_um_base", 3, 1),
    ("particles touching the electrode", "wall_contacts_electrode", 4, 1),
    ("  its walls_*.local rows", "wall_rows_electrode", 4, 1),
    ("  median wall overlap (µm)", "wall_overlap_median_um_electrode", 3, 1),
    ("particles touching the symmetry plane (60°)", "wall_contacts_symmetry", 4, 1),
    ("  its walls_*.local rows", "wall_rows_symmetry", 4, 1),
    ("  median wall overlap (µm)", "wall_overlap_median_um_symmetry", 3, 1),
    ("particles touching the electrode plane (0°)", "wall_contacts_electrode_plane", 4, 1),
    ("  its walls_*.local rows", "wall_rows_electrode_plane", 4, 1),
    ("  median wall overlap (µm)", "wall_overlap_median_um_electrode_plane", 3, 1),
    ("particles touching the outer wall", "wall_contacts_wall", 4, 1),
    ("  its walls_*.local rows", "wall_rows_wall", 4, 1),
    ("  median wall overlap (µm)", "wall_overlap_median_um_wall", 3, 1),
    ("reductant number fraction", "reductant_fraction", 4, 1),
    ("kinetic energy at the end (µJ)", "ke_J", 3, 1e6),
]


def by_engine(rows, key):
    return ([num(r[key]) for r in rows if r["engine"] == "liggghts"],
            [num(r[key]) for r in rows if r["engine"] == "dem"])


def t_of(a, b):
    ma, sa, na = mean_sd(a)
    mb, sb, nb = mean_sd(b)
    se = math.sqrt((sa**2 / na if na > 1 else 0) + (sb**2 / nb if nb > 1 else 0))
    d = mb - ma
    return d / se if se > 0 else (0.0 if d == 0 else float("inf"))


def variant_table(rows, engines, quantities, ref="liggghts"):
    """mean ± sd per engine and t of each against ref."""
    names = {"liggghts": "LIGGGHTS", "liggghts96": "LIGGGHTS, electrode mesh ×3 finer",
             "dem": "rca dem", "demfeedfix": "rca dem, LIGGGHTS' feed count (diagnostic)"}
    engines = [e for e in engines if any(r["engine"] == e for r in rows)]
    head = "| quantity | " + " | ".join(f"{names[e]} (n = {sum(r['engine'] == e for r in rows)})" for e in engines)
    head += " | " + " | ".join(f"t {names[e]} vs {names[ref]}" for e in engines if e != ref) + " |"
    print(head)
    print("|" + "---|" * (1 + len(engines) + len(engines) - 1))
    for label, key, dig, sc in quantities:
        vals = {e: [num(r[key]) * sc if num(r[key]) is not None else None for r in rows if r["engine"] == e] for e in engines}
        cells = []
        for e in engines:
            m, sd, n = mean_sd(vals[e])
            cells.append(f"{fmt(m, dig)} ± {fmt(sd, 2)}")
        ts = [fmt(t_of(vals[ref], vals[e]), 2) for e in engines if e != ref]
        print(f"| {label} | " + " | ".join(cells) + " | " + " | ".join(ts) + " |")
    print()


def pour_tables(res):
    rows = load(os.path.join(res, "pour.csv"))
    if not rows:
        return
    nl = sum(r["engine"] == "liggghts" for r in rows)
    nd = sum(r["engine"] == "dem" for r in rows)
    t = rows[0]["time_s"]
    print(f"## 2. Pour and settle: {nl} LIGGGHTS and {nd} rca dem seeds, last frame (t = {float(t):g} s)\n")
    print("Control volume: the sector at least 2 d from every wall (outer wall, both symmetry planes, electrode, base), "
          "z ≤ 5 d (d = 20 mm). Packing fraction: the sphere volume inside it (exact for spheres wholly inside, 4000 fixed points per sphere cut by its boundary) over its volume. "
          "Coordination: particle–particle contacts of pairs_*.local (δ > 0) of the particles whose centres are in the "
          "control volume. Overlaps over every pair contact of the bed, δ/R* (R* = 5 mm here).\n")
    print(HEAD)
    for label, key, dig, sc in POUR_Q:
        lv, dv = by_engine(rows, key)
        print(compare_row(label, lv, dv, dig, sc))
    print()
    if any(r["engine"] == "liggghts96" for r in rows):
        print("Wall representation: the same pour on LIGGGHTS with the electrode mesh three times finer "
              "(`rca furnace --segments 96`: 30 816 instead of 3 424 triangles; largest inset of the facets "
              "inside the true surface 8 µm instead of 75 µm on the side, 33 µm instead of 150 µm on the tip):\n")
        variant_table(rows, ["liggghts", "liggghts96", "dem"], [q for q in POUR_Q if q[1] in (
            "particles", "bed_h90_m", "cv_packing_fraction", "cv_mean_coordination", "overlap_q50",
            "wall_contacts_electrode", "wall_rows_electrode", "wall_overlap_median_um_electrode",
            "wall_contacts_electrode_plane", "wall_contacts_wall", "wall_rows_wall")])
    rows = [r for r in rows if r["engine"] in ("liggghts", "dem")]
    hrows = load(os.path.join(res, "pour_zhist.csv"))
    if hrows:
        print("Contact-count distribution in the control volume (fraction of particles with z contacts):\n")
        print(HEAD)
        for z in range(13):
            lv, dv = by_engine(hrows, f"P{z}")
            print(compare_row(f"P(z = {z}{'+' if z == 12 else ''})", lv, dv, 3))
        print()
    print("Per seed:\n")
    print("| engine | seed set | particles | h90 (mm) | φ (CV) | Z (CV) | pair contacts | median δ/R* (× 10⁻³) | electrode contacts | outer-wall contacts |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        if r["engine"] not in ("liggghts", "dem"):
            continue
        print(f"| {r['engine']} | {r['seed']} | {r['particles']} | {1e3 * float(r['bed_h90_m']):.2f} | {float(r['cv_packing_fraction']):.4f} | "
              f"{float(r['cv_mean_coordination']):.3f} | {r['pair_contacts']} | {1e3 * float(r['overlap_q50']):.3f} | {r['wall_contacts_electrode']} | {r['wall_contacts_wall']} |")
    print()


TINY_Q = [
    ("consumed reductant particles (0–16 s)", "consumed_reductant", 4, 1),
    ("consumed ore particles (0–16 s)", "consumed_ore", 4, 1),
    ("fed particles while consuming", "fed_while_consuming", 4, 1),
    ("removal rate, reductant, second half (particles/s)", "rate_reductant_per_s", 3, 1),
    ("removal rate, ore, second half (particles/s)", "rate_ore_per_s", 3, 1),
    ("removal rate, reductant, second half (g/s)", "rate_reductant_kg_per_s", 3, 1e3),
    ("removal rate, ore, second half (g/s)", "rate_ore_kg_per_s", 3, 1e3),
    ("bed level, mean over the second half (mm)", "level_mean_m", 4, 1e3),
    ("particles, mean over the second half", "particles_mean", 4, 1),
    ("reductant number fraction near the tip (δ ≤ δ_melt)", "reductant_fraction_near_tip", 3, 1),
    ("reductant number fraction in the bulk (δ > δ_rxn)", "reductant_fraction_bulk", 3, 1),
    ("particles near the tip (δ ≤ δ_melt)", "particles_near_tip", 3, 1),
    ("reductant number fraction of the particles fed while consuming (target 1/3)", "reductant_fraction_fed", 3, 1),
    ("electrode:base frames connected, second half (of 8)", "base_connected_second_half", 3, 1),
    ("electrode:base frames connected, consuming phase (of 15)", "base_connected_all", 3, 1),
    ("electrode:base per-seed median R_full over the connected second-half frames (mΩ)", "base_median_mohm", 3, 1),
    ("electrode:symmetry frames connected, second half (of 8)", "sym_connected_second_half", 3, 1),
    ("electrode:symmetry frames connected, consuming phase (of 15)", "sym_connected_all", 3, 1),
    ("electrode:symmetry per-seed median R_full, connected second-half frames (mΩ)", "sym_median_mohm", 3, 1),
]


def quantiles(v, qs):
    v = sorted(v)
    out = []
    for q in qs:
        k = q * (len(v) - 1)
        i = int(math.floor(k))
        j = min(i + 1, len(v) - 1)
        out.append(v[i] + (k - i) * (v[j] - v[i]))
    return out


def mann_whitney(a, b):
    """Two-sided Mann-Whitney U p-value (normal approximation with tie correction)."""
    allv = sorted([(x, 0) for x in a] + [(x, 1) for x in b])
    ranks = [0.0] * len(allv)
    i = 0
    ties = 0.0
    while i < len(allv):
        j = i
        while j + 1 < len(allv) and allv[j + 1][0] == allv[i][0]:
            j += 1
        for k in range(i, j + 1):
            ranks[k] = 0.5 * (i + j) + 1
        t = j - i + 1
        ties += t**3 - t
        i = j + 1
    r1 = sum(r for r, (x, g) in zip(ranks, allv) if g == 0)
    n1, n2 = len(a), len(b)
    u = r1 - n1 * (n1 + 1) / 2
    n = n1 + n2
    var = n1 * n2 / 12 * ((n + 1) - ties / (n * (n - 1)))
    z = (u - n1 * n2 / 2) / math.sqrt(var) if var > 0 else 0.0
    return u, 2 * (1 - 0.5 * (1 + math.erf(abs(z) / math.sqrt(2))))


def ks(a, b):
    """Two-sample Kolmogorov-Smirnov statistic and asymptotic p-value."""
    a, b = sorted(a), sorted(b)
    d = 0.0
    for x in a + b:
        fa = sum(v <= x for v in a) / len(a)
        fb = sum(v <= x for v in b) / len(b)
        d = max(d, abs(fa - fb))
    ne = len(a) * len(b) / (len(a) + len(b))
    lam = (math.sqrt(ne) + 0.12 + 0.11 / math.sqrt(ne)) * d
    p = 2 * sum((-1) ** (k - 1) * math.exp(-2 * k * k * lam * lam) for k in range(1, 101))
    return d, min(max(p, 0.0), 1.0)


def tiny_tables(res):
    allrows = load(os.path.join(res, "tiny.csv"))
    rows = [r for r in allrows if r["engine"] in ("liggghts", "dem")]
    if not rows:
        return
    nl = sum(r["engine"] == "liggghts" for r in rows)
    nd = sum(r["engine"] == "dem" for r in rows)
    print(f"## 3. Consuming tiny case: {nl} LIGGGHTS and {nd} rca dem seeds, 16 s (2 s prefill, consumption from 2 s)\n")
    print(f"Second half of the consuming phase: t = {float(rows[0]['t_half_s']):g}–{float(rows[0]['t_end_s']):g} s "
          f"({rows[0]['frames_second_half']} frames). Removal rates from the thermo rows (log.furnace) over that interval; "
          "level (90th percentile of z outside the feed-port columns, as check_run.py), particle count and the reductant "
          "fractions averaged over its frames.\n")
    print(HEAD)
    for label, key, dig, sc in TINY_Q:
        lv, dv = by_engine(rows, key)
        print(compare_row(label, lv, dv, dig, sc))
    print()
    pc = load(os.path.join(res, "packcount.csv"))
    if pc:
        print("How LIGGGHTS' `insert/pack` counts what is already in its region (`in.packcount`: a "
              "0.1 m × 0.3 m cylinder region holding N fixed spheres of r = 15 mm whose centres are inside "
              "but which stick out by 5 mm; one insertion at φ = 0.1; predictions without the +U of the formula):\n")
        print("| N spheres sticking out | LIGGGHTS inserted | predicted: centres-inside counted, full volume | predicted: only wholly inside counted (rca dem) |")
        print("|---|---|---|---|")
        for r in pc:
            print(f"| {r['spheres_sticking_out']} | {r['inserted_liggghts']} | {r['centre_in_full_volume']} | {r['wholly_inside_only']} |")
        print()
    if any(r["engine"] == "demfeedfix" for r in allrows):
        print("Diagnostic: rca dem with its feed-port count changed to LIGGGHTS' (particles whose centre is in "
              "the port, full volume; `run.sh feedfix`, a patched copy of git HEAD, not the shipped code):\n")
        variant_table(allrows, ["liggghts", "dem", "demfeedfix"], TINY_Q)
    print("Per seed:\n")
    print("| engine | seed set | consumed red. + ore | rate red./ore (1/s) | level (mm) | particles | red. fraction tip / bulk | e:base connected (2nd half, all) | e:base median (mΩ) | e:sym connected (all) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in allrows:
        med = num(r["base_median_mohm"])
        print(f"| {r['engine']} | {r['seed']} | {float(r['consumed_reductant']):.0f} + {float(r['consumed_ore']):.0f} | "
              f"{float(r['rate_reductant_per_s']):.2f} / {float(r['rate_ore_per_s']):.2f} | {1e3 * float(r['level_mean_m']):.1f} | "
              f"{float(r['particles_mean']):.0f} | {float(r['reductant_fraction_near_tip']):.3f} / {float(r['reductant_fraction_bulk']):.3f} | "
              f"{r['base_connected_second_half']}/{r['base_frames_second_half']}, {r['base_connected_all']}/{r['base_frames_all']} | "
              f"{fmt(med, 3)} | {r['sym_connected_all']}/{r['sym_frames_all']} |")
    print()
    rr = load(os.path.join(res, "tiny_resistance.csv"))
    if not rr:
        return
    print("## 4. Electrode-to-base resistance (`rca process --cathode electrode --anode base`), full-furnace mΩ\n")
    print("Pooled over the frames and seeds of each engine. Frames of one run are correlated, so the test p-values "
          "(frames treated as independent) overstate the evidence; the seed-level comparison is the per-seed medians above.\n")
    print("| mode | frames | engine | frames | connected | q10 | q25 | median | q75 | q90 | Mann–Whitney p | KS D (p) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for mode in ("base", "sym"):
        for which, sel in (("second half", lambda r: r["second_half"] == "True"), ("consuming phase", lambda r: True)):
            vals = {}
            for eng in ("liggghts", "dem"):
                rs = [r for r in rr if r["engine"] == eng and r["mode"] == mode and sel(r)]
                v = [float(r["resistance_full_mohm"]) for r in rs if r["connected"] == "true"]
                vals[eng] = (rs, v)
            (la, lv), (da, dv) = vals["liggghts"], vals["dem"]
            if lv and dv:
                _, p = mann_whitney(lv, dv)
                d, pk = ks(lv, dv)
                test = (f"{p:.2f}", f"{d:.2f} ({pk:.2f})")
            else:
                test = ("–", "–")
            for k, eng in enumerate(("liggghts", "dem")):
                rs, v = vals[eng]
                q = quantiles(v, [0.1, 0.25, 0.5, 0.75, 0.9]) if v else [float("nan")] * 5
                label = "electrode:base" if mode == "base" else "electrode:symmetry"
                print(f"| {label if k == 0 else ''} | {which if k == 0 else ''} | {'LIGGGHTS' if eng == 'liggghts' else 'rca dem'} | {len(rs)} | "
                      f"{len(v)} ({100 * len(v) / max(len(rs), 1):.0f} %) | " + " | ".join(fmt(x, 3) for x in q)
                      + f" | {test[0] if k == 0 else ''} | {test[1] if k == 0 else ''} |")
    print()
    # electrode contacts: how well the electrode is touched, per engine
    print("Network sizes over the connected consuming frames (electrode:base): particles touching the electrode "
          "(n_cathode) and in the solved network (n_network):\n")
    print("| engine | n_cathode mean ± sd | n_anode mean ± sd | n_network mean ± sd |")
    print("|---|---|---|---|")
    for eng in ("liggghts", "dem"):
        rs = [r for r in rr if r["engine"] == eng and r["mode"] == "base" and r["connected"] == "true"]
        cells = []
        for k in ("n_cathode", "n_anode", "n_network"):
            m, s, n = mean_sd([float(r[k]) for r in rs])
            cells.append(f"{fmt(m, 3)} ± {fmt(s, 2)}")
        print(f"| {'LIGGGHTS' if eng == 'liggghts' else 'rca dem'} | " + " | ".join(cells) + " |")
    rs_all = {eng: [r for r in rr if r["engine"] == eng and r["mode"] == "base"] for eng in ("liggghts", "dem")}
    print()
    print("All consuming frames (connected or not), electrode:base:\n")
    print("| engine | n_cathode mean ± sd | n_anode mean ± sd |")
    print("|---|---|---|")
    for eng, rs in rs_all.items():
        cells = []
        for k in ("n_cathode", "n_anode"):
            m, s, n = mean_sd([float(r[k]) for r in rs])
            cells.append(f"{fmt(m, 3)} ± {fmt(s, 2)}")
        print(f"| {'LIGGGHTS' if eng == 'liggghts' else 'rca dem'} | " + " | ".join(cells) + " |")
    print()


def timing_table(res):
    rows = load(os.path.join(res, "timings.csv"))
    if not rows:
        return
    print("## Run times (this machine: 2 cores, shared with another engineer's builds and runs)\n")
    print("| runs | n | wall s, mean (min–max) | CPU (user) s, mean (min–max) |")
    print("|---|---|---|---|")
    groups = {}
    for r in rows:
        g = r["run"].rsplit("_s", 1)[0]
        groups.setdefault(g, []).append(r)
    for g, rs in groups.items():
        w = [float(r["wall_s"]) for r in rs]
        u = [float(r["user_s"]) for r in rs]
        print(f"| {g} | {len(rs)} | {sum(w) / len(w):.1f} ({min(w):.1f}–{max(w):.1f}) | {sum(u) / len(u):.1f} ({min(u):.1f}–{max(u):.1f}) |")
    print()


def main():
    res = sys.argv[1]
    print("<!-- written by studies/cross_check/summarise.py from results/*.csv; do not edit -->\n")
    impact_tables(res)
    pour_tables(res)
    tiny_tables(res)
    timing_table(res)
    env = os.path.join(res, "env.txt")
    if os.path.exists(env):
        print("Environment:\n\n```\n" + open(env).read().strip() + "\n```")


if __name__ == "__main__":
    main()
