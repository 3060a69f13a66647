#!/usr/bin/env python3
"""One finished ladder run → its rows of results.csv (one per conduction mode) and
steady.csv (how the averaging window's start was found, from the run itself).

Window start: the first t0 of 10, 12, …, T/2 s after which (over [t0, T]) the particle count
has no trend (slope within 2 standard errors of 0, or a drift under 1 % of the count), the
consumption rate of the first and second halves agree within 25 %, and the electrode–bath
conductance (open frames as 0 S) has no trend (slope within 2 standard errors). If no t0
passes, t0 = T/2 and steady_ok = false. steady.csv holds the diagnostics of the t0 used. The statistics are rca summary's (--from t0)."""
import argparse
import csv
import io
import os
import subprocess
import tomllib


def fit(ts, ys):
    """Least-squares slope and its standard error."""
    n = len(ts)
    if n < 3:
        return 0.0, float("inf")
    mt, my = sum(ts) / n, sum(ys) / n
    sxx = sum((t - mt) ** 2 for t in ts)
    b = sum((t - mt) * (y - my) for t, y in zip(ts, ys)) / sxx
    a = my - b * mt
    res = sum((y - a - b * t) ** 2 for t, y in zip(ts, ys))
    se = (res / (n - 2) / sxx) ** 0.5 if sxx > 0 else float("inf")
    return b, se


def main():
    p = argparse.ArgumentParser()
    for k in ["rca", "name", "engine", "scale", "dfac", "seed", "gen", "wall", "threads", "simulated", "runs", "out"]:
        p.add_argument("--" + k, required=True)
    p.add_argument("--steady-only", action="store_true", help="print the steady.csv row, write nothing")
    a = p.parse_args()
    T = float(a.simulated)
    case = tomllib.load(open(os.path.join(a.gen, "case.toml"), "rb"))
    d = max(max(m["diameter"]) for m in case["materials"])
    n_r = case["electrode_radius"] / case["scale"] / d
    thermo = list(csv.DictReader(open(os.path.join(a.runs, a.name + ".log.csv"))))
    frames = list(csv.DictReader(open(os.path.join(a.runs, a.name + ".csv"))))
    eb = [r for r in frames if r["mode"] == "electrode:base"]

    def conductance(r):
        v = r["resistance_full_ohm"]
        if v in ("", "nan"):
            return None
        return 0.0 if v == "inf" else 1.0 / float(v)

    steady = None
    t0 = 10.0
    while t0 <= T / 2 + 1e-9:
        th = [r for r in thermo if t0 - 1e-9 <= float(r["time_s"]) <= T + 1e-9]
        ts = [float(r["time_s"]) for r in th]
        ns = [float(r["particles"]) for r in th]
        bn, sn = fit(ts, ns)
        mean_n = sum(ns) / len(ns)
        drift = abs(bn) * (T - t0) / mean_n
        mid = (t0 + T) / 2
        cons = [float(r["consumed_reductant_kg"]) + float(r["consumed_ore_kg"]) for r in th]
        def rate(lo, hi):
            pts = [(t, c) for t, c in zip(ts, cons) if lo - 1e-9 <= t <= hi + 1e-9]
            return (pts[-1][1] - pts[0][1]) / (pts[-1][0] - pts[0][0]) if len(pts) > 1 and pts[-1][0] > pts[0][0] else 0.0
        r1, r2 = rate(t0, mid), rate(mid, T)
        gs = [(float(r["time_s"]), conductance(r)) for r in eb if float(r["time_s"]) >= t0 - 1e-9]
        gs = [(t, g) for t, g in gs if g is not None]
        bg, sg = fit([t for t, _ in gs], [g for _, g in gs])
        ok_n = abs(bn) <= 2 * sn or drift < 0.01
        ok_r = r1 > 0 and r2 > 0 and 0.75 <= r2 / r1 <= 1 / 0.75
        ok_g = abs(bg) <= 2 * sg
        row = dict(name=a.name, engine=a.engine, scale=a.scale, seed=a.seed, window_from_s=t0,
                   particles_slope_per_s=f"{bn:.4g}", particles_slope_se=f"{sn:.3g}",
                   particles_drift=f"{drift:.4f}", consumption_first_kg_s=f"{r1:.4g}",
                   consumption_second_kg_s=f"{r2:.4g}", conductance_slope_S_per_s=f"{bg:.4g}",
                   conductance_slope_se=f"{sg:.3g}", steady_ok=ok_n and ok_r and ok_g)
        # The diagnostics written are those of the window used: the first that passes, or
        # the last tried (T/2) if none does.
        steady = row
        if row["steady_ok"]:
            break
        t0 += 2.0
    t0 = float(steady["window_from_s"])

    if a.steady_only:
        print(",".join(str(v) for v in steady.values()))
        return
    out = subprocess.run([a.rca, "summary", os.path.join(a.runs, a.name + ".csv"), "--from", str(t0)],
                         check=True, capture_output=True, text=True).stdout
    summ = {(r["mode"], r["column"]): r for r in csv.DictReader(io.StringIO(out))}
    th = [r for r in thermo if t0 - 1e-9 <= float(r["time_s"]) <= T + 1e-9]
    particles = round(sum(float(r["particles"]) for r in th) / len(th))
    res_path = os.path.join(a.out, "results.csv")
    cols = ["engine", "scale", "diameter_factor", "n_r", "seed", "particles", "simulated_s", "window_from_s",
            "window_to_s", "frames", "connected_frames", "wall_s", "threads", "mode", "mean_mohm", "sd_mohm",
            "sem_mohm", "n_eff", "sem_reliable", "mean_from_conductance_mohm", "sem_from_conductance_mohm"]
    new = not os.path.exists(res_path)
    with open(res_path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        if new:
            w.writeheader()
        for mode in ["electrode:base", "electrode:symmetry"]:
            r = summ.get((mode, "resistance_full_ohm"))
            g = summ.get((mode, "resistance_full_from_mean_conductance_ohm"))
            mohm = lambda v: "" if v in (None, "") else f"{1e3 * float(v):.6g}"
            n = int(r["n"]) if r else 0
            w.writerow(dict(engine=a.engine, scale=a.scale, diameter_factor=a.dfac, n_r=f"{n_r:.3f}", seed=a.seed,
                            particles=particles, simulated_s=a.simulated, window_from_s=t0, window_to_s=T,
                            frames=n + (int(r["n_excluded"]) if r else 0), connected_frames=n,
                            wall_s=f"{float(a.wall):.1f}", threads=a.threads, mode=mode,
                            mean_mohm=mohm(r and r["mean"]), sd_mohm=mohm(r and r["sd"]), sem_mohm=mohm(r and r["sem"]),
                            n_eff=(r and r["n_eff"]) or "", sem_reliable=(r and r["sem_reliable"]) or "",
                            mean_from_conductance_mohm=mohm(g and g["mean"]),
                            sem_from_conductance_mohm=mohm(g and g["sem"])))
    st_path = os.path.join(a.out, "steady.csv")
    new = not os.path.exists(st_path)
    with open(st_path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(steady))
        if new:
            w.writeheader()
        w.writerow(steady)
    print(f"{a.name}: window from {t0} s (steady {steady['steady_ok']}), {particles} particles")


main()
