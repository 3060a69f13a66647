#!/usr/bin/env python3
"""Figures and tables of docs/convergence.md from the ladder's results (no number is written
into this script): studies/convergence/results.csv (one row per engine, run and mode),
runs/*.csv (the per-frame resistances), and benches/dem_speed/results.csv (the measured
particle-steps per second that turn run lengths into core-hours).

usage: python3 studies/convergence/plots.py [RCA_BINARY]
writes docs/img/convergence_resistance.png, convergence_open.png, convergence_window.png,
convergence_cost.png, and studies/convergence/tables.md (the tables docs/convergence.md
quotes). Needs matplotlib and numpy. The error of a window mean is `rca summary`'s `sem`
(the window lengths of convergence_window.png are summaries of the same frames).
"""
import csv
import io
import math
import os
import subprocess
import sys
import tomllib
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
RCA = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target/release/rca")
IMG = os.path.join(ROOT, "docs/img")
PAPER = {"electrode:base": 1.56, "electrode:symmetry": 13.2}  # mΩ, paper 1's base case
PLANT = (1.86, 1.94)  # mΩ, electrode–bath–electrode, the plant (paper 1)
N_R_PAPER = 19.0
LABEL = {"electrode:base": "electrode–bath–electrode", "electrode:symmetry": "electrode–electrode"}
DT = 1.6e-4  # s, the generator's time step at every scale of the ladder (case.toml)
# s: the shortest window the what-to-run table proposes, about ten correlation times of the
# resistance series (tau_int ≈ 1–2 frames of 1 s), so that its own sem can be estimated.
MIN_WINDOW_S = 20.0

rows = list(csv.DictReader(open(os.path.join(HERE, "results.csv"))))
for r in rows:
    for k in ["scale", "n_r", "particles", "window_from_s", "window_to_s", "frames", "connected_frames", "wall_s"]:
        r[k] = float(r[k])
    for k in ["mean_mohm", "sd_mohm", "sem_mohm", "mean_from_conductance_mohm", "sem_from_conductance_mohm"]:
        r[k] = float(r[k]) if r[k] not in ("", "inf", "nan") else None


STEADY = {}
for _r in csv.DictReader(open(os.path.join(HERE, "steady.csv"))):
    _t = float(_r["name"].rsplit("_t", 1)[1]) if "_t" in _r["name"] else 40.0
    STEADY[(_r["engine"], float(_r["scale"]), _r["seed"], _t)] = _r["steady_ok"] == "True"


def level_lengths(engine):
    """Per n_r, the run length (s) the tables and figures use: the longest with two or more
    seeds of this engine (else the longest); longer runs are the steadier ones."""
    seeds = defaultdict(set)
    for r in rows:
        if r["engine"] == engine:
            seeds[(r["n_r"], float(r["simulated_s"]))].add(r["seed"])
    longest = defaultdict(float)
    for (n_r, t_run), ks in seeds.items():
        if len(ks) > 1 or not any(k[0] == n_r and len(v) > 1 for k, v in seeds.items()):
            longest[n_r] = max(longest[n_r], t_run)
    return longest


def level_rows(engine, mode):
    """The rows of `engine` and `mode` at each level's run length (level_lengths)."""
    longest = level_lengths(engine)
    return [r for r in rows if r["engine"] == engine and r["mode"] == mode
            and float(r["simulated_s"]) == longest[r["n_r"]]]


def level_stats(engine, mode, key="mean_mohm", t=None):
    """Per n_r (runs of T = t s; None: level_lengths): (n_r, mean over seeds, seed-to-seed
    sd, mean within-run sem, seeds, particles)."""
    longest = level_lengths(engine)
    by = defaultdict(list)
    for r in rows:
        want = longest[r["n_r"]] if t is None else t
        if r["engine"] == engine and r["mode"] == mode and r[key] is not None and float(r["simulated_s"]) == want:
            by[r["n_r"]].append(r)
    out = []
    for n_r in sorted(by):
        rs = by[n_r]
        v = [r[key] for r in rs]
        sem_key = "sem_mohm" if key == "mean_mohm" else "sem_from_conductance_mohm"
        sems = [r[sem_key] for r in rs if r[sem_key] is not None]
        sd = float(np.std(v, ddof=1)) if len(v) > 1 else float("nan")
        out.append((n_r, float(np.mean(v)), sd, float(np.mean(sems)) if sems else float("nan"), len(v),
                    float(np.mean([r["particles"] for r in rs]))))
    return out


def fit_inverse(levels):
    """Weighted fit R = R_inf + a/n_r over levels with 2+ seeds; R_inf, its sd, and the
    prediction at the paper's n_r with its sd (None with fewer than 3 levels)."""
    pts = [(n, m, sd / math.sqrt(k)) for n, m, sd, _, k, _ in levels if k > 1 and sd == sd and sd > 0]
    if len(pts) < 3:
        return None
    x = np.array([1 / p[0] for p in pts])
    y = np.array([p[1] for p in pts])
    w = np.array([1 / p[2] ** 2 for p in pts])
    A = np.vstack([np.ones_like(x), x]).T
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    beta = cov @ (A.T @ (w * y))
    chi2 = float(np.sum(w * (y - A @ beta) ** 2))
    dof = len(pts) - 2
    scale = max(1.0, chi2 / dof) if dof > 0 else 1.0  # inflate when the model does not fit
    cov = cov * scale
    g = np.array([1.0, 1 / N_R_PAPER])
    pred = float(g @ beta)
    pred_sd = float(math.sqrt(g @ cov @ g))
    return dict(r_inf=float(beta[0]), r_inf_sd=float(math.sqrt(cov[0, 0])), a=float(beta[1]), pred=pred,
                pred_sd=pred_sd, chi2=chi2, dof=dof, levels=len(pts))


def speed():
    """rca dem's measured particle-steps/s per core against particles (1 thread), and
    LIGGGHTS' (1 rank): lists of (particles, rate)."""
    path = os.path.join(ROOT, "benches/dem_speed/results.csv")
    out = defaultdict(list)
    for r in csv.DictReader(open(path)):
        if r["engine"] in ("rca1", "lig1"):
            out[r["engine"]].append((float(r["particles_end"]), float(r["particle_steps"]) / float(r["wall_s"])))
    return {k: sorted(v) for k, v in out.items()}


def rate_at(table, n):
    """Log-log interpolation of a rate table at n particles (flat outside)."""
    xs = [math.log(p) for p, _ in table]
    ys = [math.log(r) for _, r in table]
    return math.exp(float(np.interp(math.log(n), xs, ys)))


def window_errors(name, mode, t0, t_end):
    """(window length s, relative sem) of the e-b-e mean for windows [t0, t0 + L]."""
    out = []
    path = os.path.join(HERE, "runs", name + ".csv")
    for length in range(6, int(t_end - t0) + 1, 4):
        res = subprocess.run([RCA, "summary", path, "--from", str(t0), "--to", str(t0 + length)],
                             capture_output=True, text=True)
        if res.returncode != 0:
            continue
        for r in csv.DictReader(io.StringIO(res.stdout)):
            if r["mode"] == mode and r["column"] == "resistance_full_from_mean_conductance_ohm" and r["sem"]:
                m = float(r["mean"])
                if m > 0 and math.isfinite(m):
                    out.append((length, float(r["sem"]) / m))
    return out


def power_law(xs, ys):
    """Least-squares fit of log y = c + p log x: (exp c, p)."""
    p, c = np.polyfit(np.log(xs), np.log(ys), 1)
    return float(math.exp(c)), float(p)


def what_to_run(fit, cost_rows, sp):
    """The table of what to run for 20 / 10 / 5 % of the value at the paper's resolution
    (electrode–bath–electrode, 1/mean conductance), every input measured here:
    * the resolution bias (R(n_r) - R(19)) / R(19) = a (1/n_r - 1/19) / R(19) of the fit;
    * the statistical error of k runs with windows of L s: sqrt((s1^2 / L + s_run^2) / k),
      s1 = sem/mean x sqrt(L) of each run's whole window (root mean square over the runs) and
      s_run^2 = seed sd^2 - sem^2 (run-to-run scatter beyond the window's sampling) at the
      finest level with 2+ seeds;
    * a direct run must have bias <= target / 2 and statistical error <= target / 2, with the
      number of runs k that costs least (each run pays the warm-up), windows of at least
      MIN_WINDOW_S;
    * particles(n_r) from the ladder's runs (power law) and the warm-up (window start)
      proportional to n_r, from the finest level; speed: rca dem's and LIGGGHTS' particle-steps/s
      per core (benches/dem_speed), log-log extrapolated from the two largest sizes measured
      (rca dem slows with size, LIGGGHTS speeds up; LIGGGHTS is held at its largest value)."""
    out = ["### What to run (electrode–bath–electrode, error against the fit's value at n_r = 19)\n"]
    if not fit or not cost_rows:
        return out + ["(needs the fit and the error-against-cost rows)", ""]
    levels = level_stats("rca_dem", "electrode:base", "mean_from_conductance_mohm")
    r19, a = fit["pred"], fit["a"]
    n_rs = [l[0] for l in levels]
    p0, pexp = power_law(n_rs, [l[5] for l in levels])
    # The finest level with 2+ seeds sets the statistics (they improve with n_r, so this errs
    # on the side of cost) and the warm-up per n_r (the coarser levels' window starts are
    # mostly the T/2 fallback of runs whose steady state the test did not confirm).
    fine = max((l for l in levels if l[4] > 1), key=lambda l: l[0])
    crow = min(cost_rows, key=lambda c: abs(c[0] - fine[0]))
    warm_per_nr = crow[2] / crow[0]
    # s1 per run from its own whole window (sem/mean × √L), root-mean-square over the runs:
    # the curves of the window figure pool runs of different window lengths at their ends.
    fine_runs = [r for r in level_rows("rca_dem", "electrode:base") if abs(r["n_r"] - fine[0]) < 1e-9
                 and r["sem_from_conductance_mohm"] and r["mean_from_conductance_mohm"]]
    s1 = math.sqrt(float(np.mean([(r["sem_from_conductance_mohm"] / r["mean_from_conductance_mohm"]) ** 2
                                  * (r["window_to_s"] - r["window_from_s"]) for r in fine_runs])))
    sem_rel = fine[3] / fine[1]
    s_run = math.sqrt(max(0.0, (fine[2] / fine[1]) ** 2 - sem_rel ** 2))
    by_size = defaultdict(list)
    for n, r in sp["rca1"]:
        by_size[n].append(r)
    big = sorted((n, float(np.median(v))) for n, v in by_size.items())[-2:]
    r_c, r_p = power_law([b[0] for b in big], [b[1] for b in big])
    lig_top = max(sp["lig1"])[1] if "lig1" in sp else float("nan")
    two_thread = 1.6  # rca dem 1 → 2 threads at 1/6 and 1/4 (docs/dem.md, measured)
    out.append(f"Inputs: fit R(19) = {r19:.3g} mΩ, a = {a:.3g} mΩ; particles ≈ {p0:.0f}·n_r^{pexp:.2f}; "
               f"warm-up ≈ {warm_per_nr:.1f} s × n_r; at n_r = {fine[0]:.2f}: s1 = {100 * s1:.1f} %·√s, "
               f"run-to-run scatter {100 * s_run:.1f} %; rca dem ≈ {r_c:.3g}·N^{r_p:.3f} particle-steps/s "
               f"per core, LIGGGHTS ≈ {lig_top:.3g} (held); rca dem on 2 threads {two_thread}× one.\n")
    out.append("| target | n_r needed (bias ≤ target/2) | particles | runs × window s (stat ≤ target/2) | "
               "simulated s per run | rca dem core-h | rca dem wall on 2 cores, h | LIGGGHTS core-h |")
    out.append("|---|---|---|---|---|---|---|---|")
    for target in (0.20, 0.10, 0.05):
        half = target / 2
        inv = half * r19 / a + 1 / N_R_PAPER
        n_r = 1 / inv if a > 0 else fine[0]
        parts = p0 * n_r ** pexp
        # The cheapest number of runs: each pays the warm-up, fewer need longer windows.
        k_min = math.floor(s_run ** 2 / half ** 2) + 1
        k, need_l = min(((j, max(MIN_WINDOW_S, s1 ** 2 / (j * half ** 2 - s_run ** 2)))
                         for j in range(k_min, k_min + 50)),
                        key=lambda c: c[0] * (warm_per_nr * n_r + c[1]))
        sim = warm_per_nr * n_r + need_l
        psteps = k * parts * sim / DT
        rca_rate = r_c * parts ** r_p
        rca_h = psteps / rca_rate / 3600
        out.append(f"| {100 * target:.0f} % | {n_r:.1f} | {parts:.3g} | {k} × {need_l:.0f} | {sim:.0f} | "
                   f"{rca_h:.3g} | {rca_h / two_thread:.3g} | {psteps / lig_top / 3600:.3g} |")
    out.append("")
    # What the ladder and its extrapolation cost instead: the runs behind the fit.
    used = [r for r in rows if r["engine"] == "rca_dem" and r["mode"] == "electrode:base"
            and any(abs(r["n_r"] - l[0]) < 1e-9 and l[4] > 1 for l in levels)]
    t_fit = {}
    for l in levels:
        ts = defaultdict(int)
        for r in used:
            if abs(r["n_r"] - l[0]) < 1e-9:
                ts[float(r["simulated_s"])] += 1
        t_fit[l[0]] = max((t for t, n in ts.items() if n == l[4]), default=None)
    used = [r for r in used if t_fit.get(r["n_r"]) == float(r["simulated_s"])]
    core_h = sum(r["wall_s"] for r in used) / 3600
    out.append(f"The ladder instead ({len(used)} rca dem runs at {len(t_fit)} levels, {core_h:.3g} core-h as "
               f"measured here on a shared machine) extrapolates to {r19:.3g} ± {fit['pred_sd']:.2g} mΩ at "
               f"n_r = 19 ({100 * fit['pred_sd'] / r19:.0f} %, if R = R∞ + a/n_r holds).\n")
    return out


def main():
    os.makedirs(IMG, exist_ok=True)
    md = []
    engines = sorted({r["engine"] for r in rows})
    # 1. R against n_r.
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    fits = {}
    for ax, mode in zip(axes, PAPER):
        for engine, colour in zip(engines, ["tab:blue", "tab:orange"]):
            for key, marker, what in [("mean_mohm", "o", "mean over connected frames"),
                                      ("mean_from_conductance_mohm", "s", "1 / mean conductance (open = 0 S)")]:
                sem_key = "sem_mohm" if key == "mean_mohm" else "sem_from_conductance_mohm"
                pts = [r for r in rows if r["engine"] == engine and r["mode"] == mode and r[key] is not None]
                if not pts:
                    continue
                jitter = 1.02 if key == "mean_mohm" else 0.98
                ax.errorbar([r["n_r"] * jitter for r in pts], [r[key] for r in pts],
                            yerr=[r[sem_key] or 0 for r in pts], fmt=marker, color=colour, alpha=0.35, ms=4)
                lv = level_stats(engine, mode, key)
                ax.errorbar([l[0] * jitter for l in lv], [l[1] for l in lv],
                            yerr=[l[2] / math.sqrt(l[4]) if l[4] > 1 else 0 for l in lv], fmt=marker + "-",
                            color=colour, ms=7, capsize=4, label=f"{engine}: {what}")
                if key == "mean_from_conductance_mohm":
                    f = fit_inverse(lv)
                    fits[(engine, mode)] = f
                    if f:
                        xs = np.linspace(min(l[0] for l in lv), N_R_PAPER, 50)
                        ax.plot(xs, f["r_inf"] + f["a"] / xs, ":", color=colour)
                        ax.errorbar([N_R_PAPER], [f["pred"]], yerr=[f["pred_sd"]], fmt="*", color=colour, ms=12,
                                    capsize=4)
        ax.axhline(PAPER[mode], color="k", ls="--", lw=1, label=f"paper 1 ({PAPER[mode]} mΩ, n_r ≈ 19)")
        if mode == "electrode:base":
            ax.axhspan(*PLANT, color="0.85", label="plant 1.86–1.94 mΩ")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("n_r = electrode radius / particle diameter")
        ax.set_ylabel("full-furnace resistance, mΩ")
        ax.set_title(LABEL[mode])
        ax.legend(fontsize=7)
    fig.suptitle("Resistance against resolution (error bars: within-run sem, faint; seed-to-seed sem, bold)")
    fig.tight_layout()
    fig.savefig(os.path.join(IMG, "convergence_resistance.png"), dpi=110)
    plt.close(fig)

    md.append("### Per level\n")
    md.append("| engine | mode | n_r | particles | T s | seeds | mean over connected frames, mΩ (seed sd) | "
              "its within-run sem, mΩ | 1/mean conductance, mΩ (seed sd) | its within-run sem, mΩ | open frames |")
    md.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for engine in engines:
        for mode in PAPER:
            a = level_stats(engine, mode, "mean_mohm")
            b = {l[0]: l for l in level_stats(engine, mode, "mean_from_conductance_mohm")}
            for n_r, m, sd, sem, k, parts in a:
                rs = [r for r in rows if r["engine"] == engine and r["mode"] == mode and r["n_r"] == n_r]
                ts = defaultdict(set)
                for r in rs:
                    ts[float(r["simulated_s"])].add(r["seed"])
                t_run = max((t for t, v in ts.items() if len(v) == k), default=max(ts))
                rs = [r for r in rs if float(r["simulated_s"]) == t_run]
                steady = sum(1 for r in rs if STEADY.get((engine, r["scale"], r["seed"], t_run)))
                open_share = 1 - sum(r["connected_frames"] for r in rs) / sum(r["frames"] for r in rs)
                g = b.get(n_r)
                gtxt = f"{g[1]:.3g} ({g[2]:.2g}) | {g[3]:.2g}" if g else "— | —"
                md.append(f"| {engine} | {mode} | {n_r:.2f} | {parts:.0f} | {t_run:g} | {k} ({steady} steady) | "
                          f"{m:.3g} ({sd:.2g}) | {sem:.2g} | {gtxt} | {100 * open_share:.0f} % |")
    md.append("")
    md.append("### Fit R = R∞ + a / n_r (1/mean conductance, levels with 2+ seeds, weights 1/seed-sem²)\n")
    md.append("| engine | mode | levels | R∞, mΩ | at n_r = 19, mΩ | paper, mΩ | χ²/dof |")
    md.append("|---|---|---|---|---|---|---|")
    for (engine, mode), f in sorted(fits.items()):
        if f:
            md.append(f"| {engine} | {mode} | {f['levels']} | {f['r_inf']:.3g} ± {f['r_inf_sd']:.2g} | "
                      f"{f['pred']:.3g} ± {f['pred_sd']:.2g} | {PAPER[mode]} | {f['chi2']:.2g}/{f['dof']} |")
        else:
            md.append(f"| {engine} | {mode} | < 3 | — | — | {PAPER[mode]} | — |")
    md.append("")

    # 2. Open-circuit share.
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for engine, colour in zip(engines, ["tab:blue", "tab:orange"]):
        for mode, ls in zip(PAPER, ["-", "--"]):
            by = defaultdict(lambda: [0.0, 0.0])
            for r in level_rows(engine, mode):
                by[r["n_r"]][0] += r["frames"] - r["connected_frames"]
                by[r["n_r"]][1] += r["frames"]
            xs = sorted(by)
            if xs:
                ax.plot(xs, [100 * by[x][0] / by[x][1] for x in xs], "o" + ls, color=colour,
                        label=f"{engine}, {LABEL[mode]}")
    ax.set_xscale("log")
    ax.set_xlabel("n_r")
    ax.set_ylabel("open frames in the window, %")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(IMG, "convergence_open.png"), dpi=110)
    plt.close(fig)

    # 3. Error of the mean against window length, and 4. its cost.
    sp = speed()
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    cost_rows = []
    for n_r in sorted({r["n_r"] for r in rows if r["engine"] == "rca_dem"}):
        runs = [r for r in level_rows("rca_dem", "electrode:base") if r["n_r"] == n_r]
        curves = []
        for r in runs:
            name = f"rca_dem_s{r['scale']:g}_k{r['seed']}_t{r['simulated_s']}"
            c = window_errors(name, "electrode:base", r["window_from_s"], r["window_to_s"])
            if c:
                curves.append(c)
        if not curves:
            continue
        lengths = sorted({l for c in curves for l, _ in c})
        mean_rel = [float(np.mean([e for c in curves for l2, e in c if l2 == l])) for l in lengths]
        ax.plot(lengths, [100 * e for e in mean_rel], "o-", label=f"n_r {n_r:.1f}")
        # Extrapolate the longest window as 1/√L to the target accuracies.
        L, e = lengths[-1], mean_rel[-1]
        parts = float(np.mean([r["particles"] for r in runs]))
        warm = float(np.mean([r["window_from_s"] for r in runs]))
        rate = rate_at(sp["rca1"], parts) if "rca1" in sp else float("nan")
        row = [n_r, parts, warm, 100 * e, L]
        for target in (0.20, 0.10, 0.05):
            need = L * (e / target) ** 2
            sim = warm + max(need, 0.0)
            core_h = parts * sim / DT / rate / 3600
            row += [need, core_h]
        cost_rows.append(row)
    ax.set_xlabel("window length, simulated s")
    ax.set_ylabel("sem / mean of 1/mean conductance, %")
    ax.set_yscale("log")
    ax.set_title("electrode–bath–electrode: error of the window mean (rca dem, mean over seeds)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(IMG, "convergence_window.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    if not cost_rows:
        ax.text(0.5, 0.5, "no run with a window yet", ha="center", transform=ax.transAxes)
    for k, target in enumerate((20, 10, 5)):
        ax.plot([c[0] for c in cost_rows], [c[6 + 2 * k] for c in cost_rows], "o-", label=f"{target} %")
    if cost_rows:
        ax.set_xscale("log")
        ax.set_yscale("log")
    ax.set_xlabel("n_r")
    ax.set_ylabel("core-hours (rca dem, measured speed)")
    ax.set_title("One run's cost for a given error of its window mean")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(IMG, "convergence_cost.png"), dpi=110)
    plt.close(fig)

    md.append("### Error against cost (rca dem, electrode–bath–electrode, 1/mean conductance)\n")
    md.append("sem/mean at the longest window measured, extrapolated as 1/√L; core-hours = particles × "
              "(warm-up + window) / dt / (rca dem's particle-steps/s per core at that size, "
              "benches/dem_speed, log-log interpolated).\n")
    md.append("| n_r | particles | warm-up s | sem/mean at L | L s | 20 %: window s, core-h | 10 %: window s, core-h | "
              "5 %: window s, core-h |")
    md.append("|---|---|---|---|---|---|---|---|")
    for c in cost_rows:
        md.append(f"| {c[0]:.2f} | {c[1]:.0f} | {c[2]:.0f} | {c[3]:.1f} % | {c[4]:.0f} | {c[5]:.0f}, {c[6]:.2g} | "
                  f"{c[7]:.0f}, {c[8]:.2g} | {c[9]:.0f}, {c[10]:.2g} |")
    md.append("")
    md += what_to_run(fits.get(("rca_dem", "electrode:base")), cost_rows, sp)
    open(os.path.join(HERE, "tables.md"), "w").write("\n".join(md) + "\n")
    print("\n".join(md))


main()
