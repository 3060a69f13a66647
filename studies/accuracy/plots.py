#!/usr/bin/env python3
"""Plots of relative error against wall time for docs/accuracy.md.

usage: python3 studies/accuracy/plots.py [REPO_ROOT]

Parses the Markdown tables of docs/accuracy.md (and studies/dem_choice/tables.md when it
exists) -- no numbers are written into this script -- and writes

    docs/img/solver_error_vs_time.png   §1: relative error of R against solver wall time
    docs/img/window_mean.png            §2: windowed mean from every k-th frame against cost 1/k
    docs/img/dem_choice.png             studies/dem_choice/tables.md: R against E_sim and dt,
                                        with and without the overlap correction, and LIGGGHTS CPU

Tables are found by their column headers (and, where two tables share columns, by the
section they sit in), so re-running studies/accuracy/run.sh and then this script refreshes the
plots. Needs matplotlib (python3 -m pip install matplotlib).
"""
import math
import re
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

ZERO_FLOOR = 1e-17  # where a relative error of exactly 0 (or the reference row) is drawn


# --------------------------------------------------------------------------- parsing
def parse_tables(text):
    """Every pipe table in `text` as a dict: header, rows (list of dicts keyed by the
    header cells), heading (the nearest preceding '#' line) and lead (the text between
    that heading and the table)."""
    tables = []
    lines = text.splitlines()
    heading, lead = "", []
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        if line.startswith("#"):
            heading, lead = line.lstrip("#").strip(), []
            i += 1
            continue
        nxt = lines[i + 1].strip() if i + 1 < len(lines) else ""
        if line.startswith("|") and re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", nxt):
            header = split_row(line)
            rows = []
            i += 2
            while i < len(lines) and lines[i].strip().startswith("|"):
                cells = split_row(lines[i].strip())
                cells += [""] * (len(header) - len(cells))
                rows.append(dict(zip(header, cells)))
                i += 1
            tables.append({"header": header, "rows": rows, "heading": heading,
                           "lead": "\n".join(lead)})
            lead = []
            continue
        lead.append(lines[i])
        i += 1
    return tables


def split_row(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def norm(s):
    return re.sub(r"\s+", " ", s.strip().lower())


def col(table, *words):
    """The header cell of `table` that contains all of `words` (case-insensitive);
    the shortest such cell when several match."""
    hits = [h for h in table["header"] if all(w.lower() in norm(h) for w in words)]
    if not hits:
        raise KeyError(f"no column with {words} in {table['header']}")
    return min(hits, key=len)


def has_col(table, *words):
    try:
        col(table, *words)
        return True
    except KeyError:
        return False


def find_table(tables, must, must_not=(), heading=None, what="table"):
    """First table having every column in `must` (each a tuple of words), none in
    `must_not`, and (optionally) a heading matching the regex `heading`."""
    for t in tables:
        if all(has_col(t, *m) for m in must) and not any(has_col(t, *m) for m in must_not):
            if heading is None or re.search(heading, t["heading"], re.I):
                return t
    raise LookupError(f"{what}: no table with columns {must}")


def num(cell):
    """A number from a table cell: '**no**' style markup, '%', '1/8', '6.4e1' handled;
    None when the cell holds no number (e.g. '(reference)')."""
    s = cell.replace("*", "").replace("−", "-").replace("%", "").strip()
    m = re.fullmatch(r"([-+]?\d+)\s*/\s*(\d+)", s)
    if m:
        return int(m.group(1)) / int(m.group(2))
    try:
        return float(s)
    except ValueError:
        return None


def mean_se(cell):
    """'87.8 ± 10.8' -> (87.8, 10.8); a plain number -> (x, None)."""
    parts = re.split(r"±|\+/-", cell)
    if len(parts) == 2:
        return num(parts[0]), num(parts[1])
    return num(cell), None


def yes(cell):
    return norm(cell.replace("*", "")) in ("yes", "true", "y")


# --------------------------------------------------------------------------- plot 1
def plot_solver(tables, out):
    t = find_table(tables, [("unknowns",), ("spread",), ("method",), ("time",),
                            ("rel", "error")], what="accuracy.md §1 solver table")
    c_n, c_sp, c_m = col(t, "unknowns"), col(t, "spread"), col(t, "method")
    c_t, c_e, c_c = col(t, "time"), col(t, "rel", "error"), col(t, "converged")
    rows = []
    for r in t["rows"]:
        err = num(r[c_e])
        rows.append({
            "n": int(num(r[c_n])), "spread": r[c_sp], "method": r[c_m],
            "time": num(r[c_t]), "err": err,
            "reference": err is None and "reference" in r[c_e].lower(),
            "converged": yes(r[c_c]),
        })

    methods = list(dict.fromkeys(r["method"] for r in rows))
    cg = [m for m in methods if "cg" in m.lower()]
    other = [m for m in methods if m not in cg]
    colours = {}
    base = ["black", "tab:blue", "tab:green", "tab:purple"]
    for i, m in enumerate(other):
        colours[m] = base[i % len(base)]
    reds = plt.get_cmap("autumn_r")
    for i, m in enumerate(cg):  # one hue family for CG, darker = tighter tolerance
        colours[m] = reds(0.3 + 0.7 * i / max(1, len(cg) - 1))
    spreads = sorted(dict.fromkeys(r["spread"] for r in rows), key=lambda s: num(s) or 0)
    shapes = dict(zip(spreads, ["o", "s", "^", "D", "v", "P"]))
    sizes = sorted(set(r["n"] for r in rows))
    msize = {n: 5 + 3 * i for i, n in enumerate(sizes)}

    fig, ax = plt.subplots(figsize=(10, 6.6))
    floor_used = False
    ref_level = ZERO_FLOOR / 10 ** 1.3  # the reference rows, a band lower, staggered by spread
    for r in rows:
        y = r["err"]
        if r["reference"]:
            y = ref_level * 10 ** (0.35 * (spreads.index(r["spread"]) - (len(spreads) - 1) / 2))
            floor_used = True
        elif y is None or y == 0:
            y, floor_used = ZERO_FLOOR, True
        c = colours[r["method"]]
        ax.plot(r["time"], y, linestyle="none", marker=shapes[r["spread"]],
                markersize=msize[r["n"]], markeredgecolor=c, markeredgewidth=1.4,
                markerfacecolor=c if r["converged"] else "none", alpha=0.9)
    # join the CG tolerances of one (size, spread) block so the tolerance sweep reads as a path
    for n in sizes:
        for sp in spreads:
            pts = [(r["time"], r["err"]) for r in rows
                   if r["n"] == n and r["spread"] == sp and r["method"] in cg
                   and r["err"] and r["converged"]]
            if len(pts) > 1:
                xs, ys = zip(*pts)
                ax.plot(xs, ys, color="0.75", lw=0.8, zorder=0)

    # label the unconverged rows, one label per (size, spread) group
    groups = {}
    for r in rows:
        if not r["converged"]:
            groups.setdefault((r["n"], r["spread"]), []).append(r)
    for (n, sp), rs in groups.items():
        y = max(r["err"] for r in rs)
        x = min(r["time"] for r in rs)
        tols = f" ({len(rs)} tolerances)" if len(rs) > 1 else ""
        ax.annotate(f"not converged{tols}\n{n} unknowns,\nspread {sp}", xy=(x, y),
                    xytext=(-12, 0), textcoords="offset points", ha="right", va="center",
                    fontsize=8.5)

    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.axhline(1.0, color="0.6", lw=0.8, ls=":")
    ax.text(ax.get_xlim()[0] * 1.15, 1.3, "relative error = 1 (100 %)", fontsize=8, color="0.35")
    top = 10 ** math.ceil(math.log10(max(r["err"] for r in rows if r["err"])) + 0.6)
    if floor_used:
        ax.axhline(ZERO_FLOOR * 3, color="0.6", lw=0.8, ls="--")
        ax.set_ylim(ref_level / 10 ** 0.8, top)
        lo_e = 3 * math.ceil(math.log10(ZERO_FLOOR * 3) / 3)
        decades = [10.0 ** e for e in range(lo_e, int(math.log10(top)) + 1, 3)]
        ax.set_yticks([ref_level, ZERO_FLOOR] + decades)
        ax.set_yticklabels(["reference", "0"] + [f"$10^{{{round(math.log10(d))}}}$"
                                                for d in decades])
        ax.yaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.text(0.02, 0.66, "Below the dashed line the axis is not to scale:\n"
                f"'0' = relative error exactly 0.0 (drawn at {ZERO_FLOOR:.0e});\n"
                "'reference' = the reference rows themselves\n"
                "(error 0 by definition; spreads staggered vertically)",
                transform=ax.transAxes, fontsize=8, color="0.25", va="center",
                bbox=dict(boxstyle="round", fc="white", ec="0.8"))
    else:
        ax.set_ylim(None, top)
    ax.set_xlabel("wall time of the solve (s), one thread, shared machine")
    ax.set_ylabel("relative error of R against the reference (dimensionless)")
    ax.set_title("Solver accuracy against run time (docs/accuracy.md §1)\n"
                 "random 3-D contact graphs; reference = Cholesky + double-double refinement")
    ax.grid(True, which="major", color="0.9", lw=0.6)

    h_m = [Line2D([], [], ls="none", marker="o", color=colours[m], markersize=7, label=m)
           for m in methods]
    h_s = [Line2D([], [], ls="none", marker=shapes[s], color="0.35", markersize=7,
                  label=f"spread {s}") for s in spreads]
    h_n = [Line2D([], [], ls="none", marker="o", color="0.55", markersize=msize[n],
                  label=f"{n} unknowns") for n in sizes]
    h_c = [Line2D([], [], ls="none", marker="o", markerfacecolor="none",
                  markeredgecolor="0.35", markersize=7, label="hollow: not converged")]
    leg1 = ax.legend(handles=h_m, title="method (colour)", loc="upper left",
                     bbox_to_anchor=(1.01, 1.0), fontsize=8.5, title_fontsize=9)
    ax.add_artist(leg1)
    ax.legend(handles=h_s + h_n + h_c, title="spread (shape), size", loc="upper left",
              bbox_to_anchor=(1.01, 0.55), fontsize=8.5, title_fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


# --------------------------------------------------------------------------- plot 2
def plot_window(tables, out):
    t = find_table(tables, [("every", "frame"), ("deviation",), ("cost",)],
                   what="accuracy.md §2 windowed-mean table")
    c_k, c_n = col(t, "every", "frame"), col(t, "frames used")
    c_dev, c_se, c_cost = col(t, "deviation"), col(t, "standard error"), col(t, "cost")
    c_mean = col(t, "mean")
    rows = [{"k": int(num(r[c_k])), "n": int(num(r[c_n])), "dev": num(r[c_dev]),
             "se": num(r[c_se]), "cost": num(r[c_cost]), "mean": num(r[c_mean])}
            for r in t["rows"]]
    dev_is_pct = "%" in " ".join(r[c_dev] for r in t["rows"])
    unit = "Ω" if "(Ω)" in c_mean or "ohm" in c_mean.lower() else ""

    # one standard error of the all-frames mean, in % of the mean (deviation / its SE count)
    ratios = [r["dev"] / r["se"] for r in rows if r["se"]]
    se_pct = sum(ratios) / len(ratios) if ratios else None

    fig, ax = plt.subplots(figsize=(8, 5.2))
    xs = [r["cost"] for r in rows]
    ys = [r["dev"] for r in rows]
    ax.plot(xs, ys, "-o", color="tab:blue", markersize=7, lw=1.2, clip_on=False, zorder=3)
    for r in rows:
        ax.annotate(f"k = {r['k']}\n{r['n']} frames", (r["cost"], r["dev"]),
                    xytext=(0, 9), textcoords="offset points", ha="center", va="bottom",
                    fontsize=8.5)
    ax.set_xscale("log", base=2)
    ax.set_xticks(xs)
    ax.set_xticklabels([("1" if r["k"] == 1 else f"1/{r['k']}") for r in rows])
    ax.invert_xaxis()  # left = all frames, right = cheapest
    ax.set_ylim(0, max(ys) * 1.3 if max(ys) > 0 else 1)
    pad = 2 ** 0.4
    ax.set_xlim(max(xs) * pad, min(xs) / pad)
    ax.set_xlabel("post-processing cost relative to every frame (1/k, k = every k-th frame)")
    ax.set_ylabel("|windowed mean − all-frames mean| / all-frames mean (%)" if dev_is_pct
                  else "deviation from the all-frames mean (relative)")
    if se_pct:
        ax.axhline(se_pct, color="0.5", ls="--", lw=0.9)
        ax.text(max(xs) / 1.05, se_pct * 1.03, "1 standard error of the all-frames mean",
                fontsize=8, color="0.35", va="bottom")
        sec = ax.secondary_yaxis("right", functions=(lambda d: d / se_pct,
                                                     lambda s: s * se_pct))
        sec.set_ylabel("deviation in standard errors of the all-frames mean")
    ref = next((r for r in rows if r["k"] == 1), rows[0])
    ax.set_title("Windowed mean from every k-th frame (docs/accuracy.md §2)\n"
                 f"full-furnace R, all-frames mean {ref['mean']:.4g} {unit} over {ref['n']} frames")
    ax.grid(True, color="0.92", lw=0.6)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


# --------------------------------------------------------------------------- plot 3
def plot_dem(text, tables, out):
    esim = ("e_sim",)
    # §1 of tables.md: one pour per E_sim, with LIGGGHTS CPU
    t1 = find_table(tables, [esim, ("liggghts cpu",), ("r corr",), ("r nocorr",), ("dt",)],
                    must_not=[("vs control",)], what="dem_choice §1 softening table")
    # §4: mean ± SE over realisations per case
    t4 = find_table(tables, [("case",), esim, ("r corr mean",), ("r nocorr mean",)],
                    what="dem_choice §4 realisation table")
    # §5 (optional): one packing re-settled at each E_sim
    try:
        t5 = find_table(tables, [esim, ("r corr",), ("r nocorr",), ("vs control",)],
                        what="dem_choice §5")
    except LookupError:
        t5 = None
    # dt study: per-pour table (LIGGGHTS CPU) and realisation means
    try:
        tdt = find_table(tables, [("dt",), ("liggghts cpu",), ("r corr",)], must_not=[esim],
                         what="dem_choice §2 dt table")
    except LookupError:
        tdt = None
    try:
        tdt4 = find_table(tables, [("dt",), ("r corr mean",)], must_not=[esim, ("case",)],
                          what="dem_choice §4 dt means")
    except LookupError:
        tdt4 = None

    m = re.search(r"real reductant modulus\s+([\d.]+)\s*(MPa|GPa|Pa)", text, re.I)
    e_real = float(m.group(1)) * {"pa": 1, "mpa": 1e6, "gpa": 1e9}[m.group(2).lower()] if m else None

    s1 = [{"E": num(r[col(t1, *esim)]), "dt": num(r[col(t1, "dt (s)")]),
           "cpu": num(r[col(t1, "liggghts cpu")]),
           "corr": num(r[col(t1, "r corr")]), "nocorr": num(r[col(t1, "r nocorr")])}
          for r in t1["rows"]]
    dt_of_E = {p["E"]: p["dt"] for p in s1}
    c4_dt = col(t4, "dt (s)")
    c4_per = col(t4, "per realisation") if has_col(t4, "per realisation") else None
    s4 = []
    for r in t4["rows"]:
        E, dt = num(r[col(t4, *esim)]), num(r[c4_dt])
        if E not in dt_of_E or not math.isclose(dt, dt_of_E[E], rel_tol=1e-6):
            continue  # keep the softening series (dt = the §1 dt for that E_sim)
        mc, sc = mean_se(r[col(t4, "r corr mean")])
        mn, sn = mean_se(r[col(t4, "r nocorr mean")])
        each = [num(v) for v in r[c4_per].split()] if c4_per else []
        s4.append({"E": E, "corr": mc, "corr_se": sc, "nocorr": mn, "nocorr_se": sn,
                   "each": [v for v in each if v is not None]})
    n_real = max((len(p["each"]) for p in s4), default=0)

    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    (axA, axB), (axC, axD) = axes
    c_corr, c_no = "tab:blue", "tab:orange"

    def e_axis(ax):
        ax.set_xscale("log")
        ax.set_xlabel("softened Young's modulus E_sim (Pa)")
        if e_real:
            ax.axvline(e_real, color="0.55", ls=":", lw=1)
            ax.text(e_real, 0.02, f" real reductant\n {e_real / 1e6:g} MPa", rotation=0,
                    transform=ax.get_xaxis_transform(), fontsize=7.5, color="0.35",
                    ha="right", va="bottom")
        ax.grid(True, which="major", color="0.92", lw=0.6)

    # (a) independent pours: mean ± SE, with and without correction
    f = 1.06  # small horizontal offset so the two series' error bars do not overlap
    axA.errorbar([p["E"] / f for p in s4], [p["corr"] for p in s4],
                 yerr=[p["corr_se"] or 0 for p in s4], fmt="-o", color=c_corr, capsize=4,
                 label=f"with overlap correction, mean ± SE of {n_real} pours")
    axA.errorbar([p["E"] * f for p in s4], [p["nocorr"] for p in s4],
                 yerr=[p["nocorr_se"] or 0 for p in s4], fmt="--s", color=c_no, capsize=4,
                 mfc="none", label=f"without correction, mean ± SE of {n_real} pours")
    for p in s4:
        axA.plot([p["E"] / f] * len(p["each"]), p["each"], ls="none", marker=".",
                 color=c_corr, alpha=0.35, markersize=6)
    if any(p["each"] for p in s4):
        axA.plot([], [], ls="none", marker=".", color=c_corr, alpha=0.35,
                 label="single pours, with correction")
    e_axis(axA)
    axA.set_ylabel("bed resistance R (mΩ)")
    axA.set_title("(a) R against softening, independent pours")
    axA.legend(fontsize=8, loc="upper left")

    # (b) one packing re-settled at each E_sim
    if t5:
        s5 = [{"E": num(r[col(t5, *esim)]), "corr": num(r[col(t5, "r corr")]),
               "nocorr": num(r[col(t5, "r nocorr")]), "cpu": num(r[col(t5, "liggghts cpu")])
               if has_col(t5, "liggghts cpu") else None} for r in t5["rows"]]
        axB.plot([p["E"] for p in s5], [p["corr"] for p in s5], "-o", color=c_corr,
                 label="with overlap correction")
        axB.plot([p["E"] for p in s5], [p["nocorr"] for p in s5], "--s", color=c_no,
                 mfc="none", label="without correction")
        e_axis(axB)
        axB.set_ylabel("bed resistance R (mΩ)")
        axB.set_title("(b) R against softening, one packing re-settled\n"
                      f"(control: the E_sim = {max(p['E'] for p in s5):.2g} Pa pour)",
                      fontsize=11)
        axB.legend(fontsize=8, loc="upper left")
    else:
        s5 = []
        axB.set_visible(False)
    # common R scale for (a) and (b), with head room for the legends
    lo = min(ax.get_ylim()[0] for ax in (axA, axB) if ax.get_visible())
    hi = max(ax.get_ylim()[1] for ax in (axA, axB) if ax.get_visible())
    for ax in (axA, axB):
        ax.set_ylim(0 if lo > 0 else lo, hi + 0.3 * (hi - lo))

    # (c) LIGGGHTS CPU against E_sim
    axC.plot([p["E"] for p in s1], [p["cpu"] for p in s1], "-o", color="tab:green",
             label="pour and settle (§1), per run")
    if s5 and all(p["cpu"] is not None for p in s5):
        axC.plot([p["E"] for p in s5], [p["cpu"] for p in s5], "--^", color="tab:purple",
                 label="re-settle one packing (§5)")
    e_axis(axC)
    axC.set_yscale("log")
    axC.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    axC.yaxis.set_minor_formatter(matplotlib.ticker.ScalarFormatter())
    axC.tick_params(axis="y", which="minor", labelsize=8)
    axC.set_ylabel("LIGGGHTS CPU time, user + sys (s)")
    axC.set_title("(c) DEM cost against E_sim (dt ∝ E_sim^-1/2)")
    axC.legend(fontsize=8, loc="upper left")
    e_min = min(p["E"] for p in s1)
    for p in s1:  # label above-left of the point, except the leftmost (no room there)
        first = p["E"] == e_min
        axC.annotate(f"dt {p['dt']:g} s", (p["E"], p["cpu"]),
                     xytext=(6, -6) if first else (-6, 6), textcoords="offset points",
                     ha="left" if first else "right", va="top" if first else "bottom",
                     fontsize=7.5, color="0.35")
    axC.set_ylim(axC.get_ylim()[0], axC.get_ylim()[1] * 1.5)

    # (d) time step at the softest E_sim: R (mean ± SE when available) and CPU
    if tdt:
        cdt = col(tdt, "dt (s)")
        sdt = [{"dt": num(r[cdt]), "cpu": num(r[col(tdt, "liggghts cpu")]),
                "corr": num(r[col(tdt, "r corr")]), "nocorr": num(r[col(tdt, "r nocorr")])}
               for r in tdt["rows"]]
        means = {}
        if tdt4:
            for r in tdt4["rows"]:
                mc, sc = mean_se(r[col(tdt4, "r corr mean")])
                mn, sn = mean_se(r[col(tdt4, "r nocorr mean")])
                means[num(r[col(tdt4, "dt (s)")])] = (mc, sc, mn, sn)
        e_dt = re.search(r"E_sim\s*=\s*([\d.e+]+)\s*Pa", tdt["heading"])
        if means:
            ds = sorted(means)
            axD.errorbar([d / f for d in ds], [means[d][0] for d in ds],
                         yerr=[means[d][1] or 0 for d in ds], fmt="-o", color=c_corr,
                         capsize=4, label="with correction, mean ± SE")
            axD.errorbar([d * f for d in ds], [means[d][2] for d in ds],
                         yerr=[means[d][3] or 0 for d in ds], fmt="--s", color=c_no,
                         mfc="none", capsize=4, label="without correction, mean ± SE")
        else:
            axD.plot([p["dt"] for p in sdt], [p["corr"] for p in sdt], "-o", color=c_corr,
                     label="with correction (one pour)")
            axD.plot([p["dt"] for p in sdt], [p["nocorr"] for p in sdt], "--s", color=c_no,
                     mfc="none", label="without correction (one pour)")
        axD.set_xscale("log")
        axD.set_xlabel("DEM time step dt (s)")
        axD.set_ylabel("bed resistance R (mΩ)")
        axD.set_ylim(0, None)
        axD2 = axD.twinx()
        axD2.plot([p["dt"] for p in sdt], [p["cpu"] for p in sdt], ":D", color="tab:green",
                  markersize=5, label="LIGGGHTS CPU, one pour (right axis)")
        axD2.set_ylabel("LIGGGHTS CPU time, user + sys (s)", color="tab:green")
        axD2.tick_params(axis="y", colors="tab:green")
        axD2.set_ylim(0, None)
        h1, l1 = axD.get_legend_handles_labels()
        h2, l2 = axD2.get_legend_handles_labels()
        axD.legend(h1 + h2, l1 + l2, fontsize=8, loc="lower left")
        axD.set_title("(d) R and cost against time step"
                      + (f", E_sim = {e_dt.group(1)} Pa" if e_dt else ""))
        axD.grid(True, which="major", color="0.92", lw=0.6)
    else:
        axD.set_visible(False)

    fig.suptitle("DEM choices, 800-particle settled bed (studies/dem_choice/tables.md)",
                 fontsize=13)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


# --------------------------------------------------------------------------- main
def main():
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[2]
    img = root / "docs" / "img"
    img.mkdir(parents=True, exist_ok=True)
    acc = parse_tables((root / "docs" / "accuracy.md").read_text(encoding="utf-8"))
    written = []
    plot_solver(acc, img / "solver_error_vs_time.png")
    written.append("solver_error_vs_time.png")
    plot_window(acc, img / "window_mean.png")
    written.append("window_mean.png")
    dem = root / "studies" / "dem_choice" / "tables.md"
    if not dem.exists():
        dem = root / "studies" / "dem_choice" / "RESULTS.md"
    if dem.exists():
        text = dem.read_text(encoding="utf-8")
        plot_dem(text, parse_tables(text), img / "dem_choice.png")
        written.append("dem_choice.png")
    else:
        print("no studies/dem_choice/tables.md or RESULTS.md: dem_choice.png not written")
    for w in written:
        print(img / w)


if __name__ == "__main__":
    main()
