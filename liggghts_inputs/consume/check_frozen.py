#!/usr/bin/env python3
"""Statistical check of fix consume/electrode on a frozen bed (in.frozen_bed).

Python 3 stdlib only.

    check_frozen.py --before post/frozen_0.dump --after post/frozen_500.dump \
        --log log.frozen --tip TX TY TZ R [--tip ...] --theta-rxn 0.45 --theta-melt 0.7 \
        --pc-max 100 --pm-max 40 --dt 1e-4 --nevery 10 --k 50 \
        [--reductant 1] [--ore 2] [--fix-id burn] [--nsigma 4]

The particles never move, so particle j, whose rate is p_j, survives K actions
of length N*dt with probability exp(-p_j N dt K).  Per (zone, type) cell the
number of removals is a sum of independent Bernoulli variables:
    expected = sum q_j,  variance = sum q_j (1 - q_j),  q_j = 1 - exp(-p_j N dt K).
The rates are recomputed here from each particle's dumped position (%.17g, so
the same doubles as in LIGGGHTS) with an independent Python transcription of
docs/model.md §5.

Asserts:
  * every dump: header count = rows = unique ids; survivors keep type, position
    and mass bit for bit (frozen), no id appears that was not there before;
  * per cell: |observed - expected| <= nsigma*sqrt(variance); exactly 0 removals
    outside delta_rxn and for types that are neither reductant nor ore;
  * thermo (log): atoms + f_ID[1] + f_ID[2] = initial count on every row, atoms
    never increases, final f_ID[1], f_ID[2] = removed reductant, ore counts from
    the dumps and f_ID[3], f_ID[4] = their summed masses (relative 1e-12).
Exit status 0 on success, 1 on any failure.
"""
import argparse
import math
import sys


def read_dump(path):
    """All frames of a LIGGGHTS dump custom file: list of (step, natoms, cols, rows)."""
    frames = []
    with open(path) as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        step = int(lines[i + 1])
        i += 2
        if lines[i].startswith("ITEM: LABEL"):
            i += 2
        assert lines[i].startswith("ITEM: NUMBER OF ATOMS"), lines[i]
        natoms = int(lines[i + 1])
        i += 2
        assert lines[i].startswith("ITEM: BOX BOUNDS"), lines[i]
        i += 4
        assert lines[i].startswith("ITEM: ATOMS"), lines[i]
        cols = lines[i].split()[2:]
        i += 1
        rows = []
        while i < len(lines) and lines[i].strip() and not lines[i].startswith("ITEM:"):
            rows.append(lines[i].split())
            i += 1
        frames.append((step, natoms, cols, rows))
    return frames


def atoms_of(path, failures):
    frames = read_dump(path)
    if len(frames) != 1:
        failures.append("%s: expected 1 frame, found %d" % (path, len(frames)))
    step, natoms, cols, rows = frames[-1]
    ids = [int(r[cols.index("id")]) for r in rows]
    if not (natoms == len(rows) == len(set(ids))):
        failures.append("%s: header count %d, rows %d, unique ids %d" % (path, natoms, len(rows), len(set(ids))))
    atoms = {}
    for r in rows:
        d = dict(zip(cols, r))
        atoms[int(d["id"])] = (int(d["type"]), d["x"], d["y"], d["z"], d["mass"])
    return step, natoms, atoms


def theta(delta):
    d = max(delta, 1.0)
    return (2.0 * d - 1.0) / (d * d)


def rates(delta, th_rxn, th_melt, pc_max, pm_max):
    d = max(delta, 1.0)
    th = theta(d)
    if th < th_rxn:
        return 0.0, 0.0
    d2 = d * d
    pc = pc_max / (d2 * d2)
    pm = pm_max * (th - th_melt) / (1.0 - th_melt) if th >= th_melt else 0.0
    return pc, pm


def read_thermo(path, fix_id):
    """Rows of the thermo block whose header has Step, Atoms and f_ID[1..4]."""
    # LIGGGHTS 3.8 prints the thermo column of f_ID[k] as "ID[k]" (no "f_")
    want = ["%s[%d]" % (fix_id, k) for k in range(1, 5)]
    rows, cols = [], None
    with open(path) as f:
        for line in f:
            t = [w[2:] if w.startswith("f_") else w for w in line.split()]
            if t and t[0] == "Step":
                cols = t if all(w in t for w in want) and "Atoms" in t else None
                continue
            if cols is None:
                continue
            if len(t) != len(cols):
                cols = None if not t or t[0] == "Loop" else cols
                continue
            try:
                vals = [float(v) for v in t]
            except ValueError:
                cols = None
                continue
            rows.append(dict(zip(cols, vals)))
    return rows, want


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--before", required=True)
    ap.add_argument("--after", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--tip", nargs=4, type=float, required=True, action="append", metavar=("CX", "CY", "CZ", "R"),
                    help="tip sphere centre and radius (m); repeat for several tips (nearest = smallest delta)")
    ap.add_argument("--theta-rxn", type=float, required=True)
    ap.add_argument("--theta-melt", type=float, required=True)
    ap.add_argument("--pc-max", type=float, required=True)
    ap.add_argument("--pm-max", type=float, required=True)
    ap.add_argument("--dt", type=float, required=True)
    ap.add_argument("--nevery", type=int, required=True)
    ap.add_argument("--k", type=int, required=True, help="number of actions")
    ap.add_argument("--reductant", type=int, nargs="+", default=[1])
    ap.add_argument("--ore", type=int, nargs="+", default=[2])
    ap.add_argument("--fix-id", default="burn")
    ap.add_argument("--nsigma", type=float, default=4.0)
    ap.add_argument("--label", default="")
    a = ap.parse_args()

    failures = []
    s0, n0, before = atoms_of(a.before, failures)
    s1, n1, after = atoms_of(a.after, failures)
    if s1 - s0 != a.nevery * a.k:
        failures.append("dump steps %d -> %d, expected a span of N*K = %d" % (s0, s1, a.nevery * a.k))

    new_ids = set(after) - set(before)
    if new_ids:
        failures.append("%d ids appear after that were not there before (e.g. %s)" % (len(new_ids), sorted(new_ids)[:5]))
    moved = [i for i in after if i in before and after[i] != before[i]]
    if moved:
        failures.append("%d survivors changed type/position/mass (bed not frozen), e.g. id %d" % (len(moved), moved[0]))

    tips = a.tip
    R = tips[0][3]
    d_melt = (1.0 + math.sqrt(1.0 - a.theta_melt)) / a.theta_melt
    d_rxn = (1.0 + math.sqrt(1.0 - a.theta_rxn)) / a.theta_rxn
    T = a.nevery * a.dt * a.k  # total consumption time, s
    # shells (delta bins); zone boundaries are decided with theta, exactly as the law does
    shells = [("melt", 1.0, 1.5), ("melt", 1.5, d_melt), ("reaction", d_melt, 0.5 * (d_melt + d_rxn)),
              ("reaction", 0.5 * (d_melt + d_rxn), d_rxn), ("outside", d_rxn, float("inf"))]
    types = sorted(set(t for t, *_ in before.values()))

    def kind(t):
        return "reductant" if t in a.reductant else "ore" if t in a.ore else "untouched"

    # cells: (zone, type) and (shell index, type)
    cell = {}
    removed_mass = {"reductant": 0.0, "ore": 0.0}
    removed_count = {"reductant": 0, "ore": 0, "untouched": 0}
    for i, (t, xs, ys, zs, ms) in before.items():
        x, y, z = float(xs), float(ys), float(zs)
        delta = None
        for cx, cy, cz, rt in tips:  # nearest tip = smallest delta (largest rates)
            dx, dy, dz = x - cx, y - cy, z - cz
            dk = math.sqrt(dx * dx + dy * dy + dz * dz) / rt
            if delta is None or dk < delta:
                delta = dk
        th = theta(delta)
        zone = "melt" if th >= a.theta_melt else "reaction" if th >= a.theta_rxn else "outside"
        pc, pm = rates(delta, a.theta_rxn, a.theta_melt, a.pc_max, a.pm_max)
        k = kind(t)
        p = pc if k == "reductant" else pm if k == "ore" else 0.0
        q = -math.expm1(-p * T)
        gone = i not in after
        if gone:
            removed_count[k] += 1
            if k in removed_mass:
                removed_mass[k] += float(ms)
        sh = next(j for j, (zn, lo, hi) in enumerate(shells) if delta < hi and (zn == zone or j == len(shells) - 1))
        for key in ((zone, t), ("shell%d" % sh, t)):
            c = cell.setdefault(key, [0, 0.0, 0.0, 0])
            c[0] += 1
            c[1] += q
            c[2] += q * (1.0 - q)
            c[3] += gone

    title = "check_frozen%s: %d particles, %d tip(s), R = %s m, N*dt*K = %g s, delta_melt = %.4f, delta_rxn = %.4f" % (
        " (" + a.label + ")" if a.label else "", n0, len(tips), "/".join("%g" % t[3] for t in tips), T, d_melt, d_rxn)
    print(title)
    print("%-26s %4s %-9s %6s %10s %9s %8s %7s  %s" % ("cell", "type", "kind", "n", "expected", "sigma", "observed", "z", "result"))

    def report(name, key):
        if key not in cell:
            return
        n, e, v, o = cell[key]
        t = key[1]
        sd = math.sqrt(v)
        zone = name.split()[0]
        if zone == "outside" or kind(t) == "untouched" or e == 0.0:
            ok = o == 0
            rule = "== 0"
        else:
            ok = abs(o - e) <= a.nsigma * sd
            rule = "|z| <= %g" % a.nsigma
        z = (o - e) / sd if sd > 0 else 0.0
        print("%-26s %4d %-9s %6d %10.2f %9.2f %8d %7.2f  %s (%s)" % (name, t, kind(t), n, e, sd, o, z, "ok" if ok else "FAIL", rule))
        if not ok:
            failures.append("%s type %d: observed %d, expected %.2f +- %.2f" % (name, t, o, e, sd))

    for zone, lo, hi in (("melt", 1.0, d_melt), ("reaction", d_melt, d_rxn), ("outside", d_rxn, float("inf"))):
        for t in types:
            report("%s %.3g<=d<%.4g" % (zone, lo, hi), (zone, t))
    print("-- finer shells --")
    for j, (zone, lo, hi) in enumerate(shells):
        for t in types:
            report("%s %.3g<=d<%.4g" % (zone, lo, hi), ("shell%d" % j, t))

    # thermo of the log
    rows, want = read_thermo(a.log, a.fix_id)
    if not rows:
        failures.append("%s: no thermo rows with Step Atoms %s" % (a.log, " ".join(want)))
    else:
        prev = None
        for r in rows:
            if int(r["Atoms"] + r[want[0]] + r[want[1]]) != n0:
                failures.append("thermo step %d: atoms %d + removed %d + %d != initial %d" % (
                    r["Step"], r["Atoms"], r[want[0]], r[want[1]], n0))
                break
            if prev is not None and r["Atoms"] > prev:
                failures.append("thermo step %d: atoms increased" % r["Step"])
                break
            prev = r["Atoms"]
        last = rows[-1]
        checks = [
            ("f_%s[1] reductant count" % a.fix_id, last[want[0]], removed_count["reductant"], 0.0),
            ("f_%s[2] ore count" % a.fix_id, last[want[1]], removed_count["ore"], 0.0),
            ("f_%s[3] reductant mass (kg)" % a.fix_id, last[want[2]], removed_mass["reductant"], 1e-12),
            ("f_%s[4] ore mass (kg)" % a.fix_id, last[want[3]], removed_mass["ore"], 1e-12),
            ("thermo atoms at the end", last["Atoms"], n1, 0.0),
        ]
        print("-- thermo (last row, step %d) vs dumps --" % last["Step"])
        for name, got, ref, rel in checks:
            ok = abs(got - ref) <= rel * max(abs(ref), 1e-300)
            print("%-30s thermo %-24.17g dumps %-24.17g %s" % (name, got, ref, "ok" if ok else "FAIL"))
            if not ok:
                failures.append("%s: thermo %r vs dumps %r" % (name, got, ref))
        print("thermo rows checked: %d (atoms + f[1] + f[2] = %d on every row, atoms never increases)" % (len(rows), n0))
    if removed_count["untouched"]:
        failures.append("%d untouched-type atoms were removed" % removed_count["untouched"])
    print("totals: %d -> %d atoms, removed %d reductant, %d ore, %d untouched" % (
        n0, n1, removed_count["reductant"], removed_count["ore"], removed_count["untouched"]))

    if failures:
        print("check_frozen: FAIL")
        for f in failures:
            print("  - " + f)
        return 1
    print("check_frozen: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
