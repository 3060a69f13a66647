#!/usr/bin/env python3
"""The tables of docs/studies.md from studies/papers/results/ (markdown on stdout).

usage: summarise.py RESULTS_DIR FROM_S TM_FROM_S RCA_BINARY

Every resistance statistic is `rca summary RESULTS/NAME.csv --from FROM` (full-furnace
values, open frames excluded and counted); run facts come from timings.csv.
"""
import csv
import io
import math
import os
import subprocess
import sys

res, t_from, tm_from, rca = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
MODES = ("electrode:base", "electrode:symmetry")

timings = {}
with open(os.path.join(res, "timings.csv")) as f:
    for row in csv.DictReader(f):
        timings[row["run"]] = row


def stats(name):
    """{mode: (n, n_excluded, mean_mohm, sd_mohm)} over the settled window of run NAME."""
    path = os.path.join(res, name + ".csv")
    if not os.path.exists(path):
        return None
    frm = tm_from if name.startswith("tm") else t_from
    out = subprocess.run([rca, "summary", path, "--from", str(frm)], check=True,
                         capture_output=True, text=True).stdout
    got = {}
    for row in csv.DictReader(io.StringIO(out)):
        if row["column"] == "resistance_full_ohm" and row["mode"] in MODES:
            n, nx = int(row["n"]), int(row["n_excluded"])
            mean = float(row["mean"]) * 1e3 if n else math.nan
            sd = float(row["sd"]) * 1e3 if n > 1 else math.nan
            got[row["mode"]] = (n, nx, mean, sd)
    return got


def cell(s, mode):
    if s is None or mode not in s:
        return "—"
    n, nx, mean, sd = s[mode]
    if n == 0:
        return f"open in all {nx}"
    return f"{mean:.2f} ± {sd:.2f} ({n}/{n + nx})"


def fmt_run(name):
    t = timings.get(name)
    if not t:
        return None
    return t


def runs(prefix):
    return sorted(r for r in timings if r.startswith(prefix))


def rel(a, b):
    """relative change of a against b, %"""
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)) or b == 0:
        return "—"
    return f"{100 * (a - b) / b:+.0f} %"


def mean_of(s, mode):
    if s is None or mode not in s or s[mode][0] == 0:
        return None
    return s[mode][2]


print("### Runs\n")
print("| run | engine | seed set | simulated s | wall s | steps | mean particles | "
      "particles at end | particle-steps/s |")
print("|---|---|---|---|---|---|---|---|---|")
for name, t in sorted(timings.items()):
    print(f"| {name} | {t['engine']} | {t['seedset']} | {t['sim_s']} | {t['wall_s']} | "
          f"{t['steps']} | {t['mean_particles']} | {t['particles_end']} | "
          f"{float(t['particle_steps_per_s']):.2e} |")

print(f"\n### Resistances (full furnace, mΩ: mean ± sd (finite frames / frames) over "
      f"t ≥ {t_from:g} s; three-material t ≥ {tm_from:g} s)\n")
print("| run | electrode–bath–electrode | electrode-to-electrode |")
print("|---|---|---|")
allstats = {}
for name in sorted(timings):
    s = stats(name)
    allstats[name] = s
    print(f"| {name} | {cell(s, MODES[0])} | {cell(s, MODES[1])} |")

# Cases pooled over seed sets: mean of the seed-set means, and their spread.
print("\n### Cases over seed sets (mean of the per-seed window means; spread = max - min of "
      "those means; connected = finite frames / frames, all seeds)\n")
print("| case | engine | seeds | e–b–e mΩ | spread | connected | e–e mΩ | spread | connected |")
print("|---|---|---|---|---|---|---|---|---|")
groups = {}
for name in sorted(timings):
    case, k = name.rsplit("_s", 1)
    groups.setdefault(case, []).append(name)
for case, names in groups.items():
    eng = timings[names[0]]["engine"]
    cells = []
    for mode in MODES:
        ms = [mean_of(allstats[n], mode) for n in names]
        ms = [m for m in ms if m is not None]
        fin = sum(allstats[n][mode][0] for n in names if allstats[n] and mode in allstats[n])
        tot = sum(sum(allstats[n][mode][:2]) for n in names if allstats[n] and mode in allstats[n])
        if ms:
            cells += [f"{sum(ms) / len(ms):.2f}", f"{max(ms) - min(ms):.2f}" if len(ms) > 1 else "—"]
        else:
            cells += ["open", "—"]
        cells.append(f"{fin}/{tot}")
    print(f"| {case.rsplit('_', 1)[0]} | {eng} | {len(names)} | " + " | ".join(cells) + " |")

# Parameter effects against the base run of the same engine and seed set.
print("\n### Effects against the base case of the same engine and seed set\n")
print("| run | base run | Δ electrode–bath–electrode | Δ electrode-to-electrode |")
print("|---|---|---|---|")
for name in sorted(timings):
    eng = "dem" if "_dem_" in name else "lig"
    k = name.rsplit("_s", 1)[1]
    if name.startswith(("pm", "tip")):
        base = f"base_{eng}_s{k}"
    elif name.startswith("tm_") and not name.startswith(f"tm_{eng}"):
        base = f"tm_{eng}_s{k}"
    else:
        continue
    s, b = allstats.get(name), allstats.get(base)
    print(f"| {name} | {base} | {rel(mean_of(s, MODES[0]), mean_of(b, MODES[0]))} | "
          f"{rel(mean_of(s, MODES[1]), mean_of(b, MODES[1]))} |")

# Sweeps: resistance relative to the base value of the parameter.
print("\n### Sweeps on the base runs (R / R(base value), window mean of finite frames)\n")
for name in sorted(timings):
    p = os.path.join(res, f"sweep_{name}.csv")
    if not os.path.exists(p):
        continue
    rows = list(csv.DictReader(open(p)))
    print(f"{name}:\n")
    print("| parameter | value | e–b–e mΩ | ratio | e–e mΩ | ratio |")
    print("|---|---|---|---|---|---|")
    by = {}
    for r in rows:
        if r["column"] != "resistance_full_ohm":
            continue
        by.setdefault(r["parameter"], {}).setdefault(float(r["value"]), {})[r["mode"]] = (
            float(r["mean"]) * 1e3 if int(r["n"]) else math.nan)
    for par, vals in by.items():
        ref = 5000.0 if "conductivity" in par else 400e6
        for v in sorted(vals):
            cells = []
            for mode in MODES:
                x, x0 = vals[v].get(mode, math.nan), vals.get(ref, {}).get(mode, math.nan)
                cells += [f"{x:.3f}", f"{x / x0:.3f}" if x0 == x0 and x0 else "—"]
            print(f"| {par.split('.')[-1]} | {v:g} | " + " | ".join(cells) + " |")
    print()

zp = os.path.join(res, "zones.csv")
if os.path.exists(zp):
    print("### Reductant mass fraction by zone (maps.py; settled frames pooled)\n")
    rows = list(csv.DictReader(open(zp)))
    zones = list(dict.fromkeys(r["zone"] for r in rows))
    print("| case | feed | " + " | ".join(zones) + " |")
    print("|---|---|" + "---|" * len(zones))
    cases = list(dict.fromkeys(r["case"] for r in rows))
    for c in cases:
        z = {r["zone"]: r for r in rows if r["case"] == c}
        feed = next(iter(z.values()))["feed_fraction"]
        print(f"| {c} | {float(feed):.2f} | " + " | ".join(
            f"{float(z[k]['reductant_mass_fraction']):.3f}" if k in z else "—" for k in zones) + " |")
