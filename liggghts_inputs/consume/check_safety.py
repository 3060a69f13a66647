#!/usr/bin/env python3
"""Deletion-safety check of fix consume/electrode on a moving bed (in.burn_bed).

Python 3 stdlib only.

    check_safety.py --dir RUNDIR --tip CX CY CZ R --theta-rxn 0.45 --nevery 100 \
        --final-step STEP [--fix-id burn] [--ymin 0.0] [--label TEXT]

RUNDIR holds log.burn, screen.txt, post/atoms.dump (every N steps, sorted by id)
and post/hist_*.local (pair contacts "id_i id_j periodic h1 h2 h3 delta" on every
step from S-2 to S+2 around action steps S).

Asserts:
  1. every atoms frame: header count = rows = unique ids;
  2. ids are never reused: the id set of each frame is a subset of the previous
     one (no insertion after the fix starts), so an id that vanished never returns;
  3. thermo: atoms + f_ID[1] + f_ID[2] is the same on every row; at every dump
     step, thermo atoms = dump rows, and f_ID[1], f_ID[2] (cumulative removed
     reductant, ore) and f_ID[3], f_ID[4] (their masses, kg) equal what vanished
     from the dumps by type (counts exactly, masses to 1e-12 relative);
  4. every vanished atom is a reductant/ore type, was last seen (<= N steps before
     its removal) inside the candidate region y > ymin - 5 mm and within
     delta_rxn + 5 mm / R of the tip centre;
  5. LIGGGHTS ran on to FINAL-STEP without an ERROR;
  6. contact history across deletions: for each window, per transition s -> s+1,
     contacts lost that involve no atom removed at s+1, and contacts whose
     tangential history changed direction (cos < 0.5, both |h| > 1e-8 m) or
     jumped by more than 50 % with |h| > 1e-7 m (reported). At the deletion
     transitions (S-1 -> S) and the next ones (S -> S+1) no direction flip is allowed, and a lost contact between two
     surviving atoms only if their spheres no longer overlap at S (positions
     from the atoms dump): a natural separation, not a broken neighbour list.
Exit status 0 on success, 1 on failure.
"""
import argparse
import glob
import math
import os
import sys


def read_frames(path):
    """(step, natoms, cols, rows) for each frame of a dump custom / dump local file."""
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
        n = int(lines[i + 1])
        i += 2
        assert lines[i].startswith("ITEM: BOX BOUNDS"), lines[i]
        i += 4
        cols = lines[i].split()[2:]
        i += 1
        rows = []
        while i < len(lines) and lines[i].strip() and not lines[i].startswith("ITEM:"):
            rows.append(lines[i].split())
            i += 1
        frames.append((step, n, cols, rows))
    return frames


def read_thermo(path, fix_id):
    """step -> row dict, for every thermo row that has Atoms and ID[1..4]."""
    want = ["%s[%d]" % (fix_id, k) for k in range(1, 5)]
    out, cols = {}, None
    with open(path) as f:
        for line in f:
            t = [w[2:] if w.startswith("f_") else w for w in line.split()]
            if t and t[0] == "Step":
                cols = t if all(w in t for w in want) and "Atoms" in t else None
                continue
            if cols is None or len(t) != len(cols):
                continue
            try:
                vals = [float(v) for v in t]
            except ValueError:
                continue
            out[int(vals[0])] = dict(zip(cols, vals))
    return out, want


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dir", required=True)
    ap.add_argument("--tip", nargs=4, type=float, required=True, metavar=("CX", "CY", "CZ", "R"))
    ap.add_argument("--theta-rxn", type=float, required=True)
    ap.add_argument("--nevery", type=int, required=True)
    ap.add_argument("--final-step", type=int, required=True)
    ap.add_argument("--fix-id", default="burn")
    ap.add_argument("--ymin", type=float, default=0.0)
    ap.add_argument("--reductant", type=int, nargs="+", default=[1])
    ap.add_argument("--ore", type=int, nargs="+", default=[2])
    ap.add_argument("--label", default="")
    a = ap.parse_args()
    failures = []
    tag = "check_safety" + (" (%s)" % a.label if a.label else "")

    # 1. frames
    frames = read_frames(os.path.join(a.dir, "post", "atoms.dump"))
    snaps = []  # (step, {id: (type, x, y, z, mass)})
    radii = []  # (step, {id: radius})
    for step, n, cols, rows in frames:
        ids = [int(r[0]) for r in rows]
        if not (n == len(rows) == len(set(ids))):
            failures.append("frame %d: header %d, rows %d, unique ids %d" % (step, n, len(rows), len(set(ids))))
        m = {}
        for r in rows:
            d = dict(zip(cols, r))
            m[int(d["id"])] = (int(d["type"]), float(d["x"]), float(d["y"]), float(d["z"]), float(d["mass"]))
        if snaps and snaps[-1][0] == step:
            if set(snaps[-1][1]) != set(m):
                failures.append("step %d dumped twice with different ids" % step)
            continue
        snaps.append((step, m))
        radii.append((step, dict((int(r[cols.index("id")]), float(r[cols.index("radius")])) for r in rows)))
    print("%s: %d atom frames, steps %d..%d, atoms %d -> %d" % (
        tag, len(snaps), snaps[0][0], snaps[-1][0], len(snaps[0][1]), len(snaps[-1][1])))

    # 2. ids never reused; collect removals per step
    removed_at = {}  # step -> list of (id, last seen record)
    ever_gone = set()
    for (s0, m0), (s1, m1) in zip(snaps, snaps[1:]):
        new = set(m1) - set(m0)
        if new:
            back = new & ever_gone
            failures.append("step %d: %d ids appeared (%d of them removed earlier, i.e. reused)" % (s1, len(new), len(back)))
        gone = set(m0) - set(m1)
        ever_gone |= gone
        removed_at[s1] = [(i, m0[i]) for i in sorted(gone)]
        if gone and s1 % a.nevery != 0:
            failures.append("atoms vanished before step %d, which is not an action step" % s1)

    # 3. thermo vs dumps
    thermo, want = read_thermo(os.path.join(a.dir, "log.burn"), a.fix_id)
    if not thermo:
        failures.append("no thermo rows with Atoms and %s" % " ".join(want))
    else:
        totals = set(int(r["Atoms"] + r[want[0]] + r[want[1]]) for r in thermo.values())
        if len(totals) != 1:
            failures.append("atoms + f[1] + f[2] not constant over thermo rows: %s" % sorted(totals)[:5])
        cum = [0, 0, 0.0, 0.0]
        worst_mass = 0.0
        nchecked = 0
        base = None
        for step, m in snaps:
            for i, rec in removed_at.get(step, []):
                k = 0 if rec[0] in a.reductant else 1 if rec[0] in a.ore else None
                if k is None:
                    failures.append("step %d: removed id %d has type %d (neither reductant nor ore)" % (step, i, rec[0]))
                    continue
                cum[k] += 1
                cum[k + 2] += rec[4]
            r = thermo.get(step)
            if r is None:
                continue
            if base is None:
                base = [r[w] for w in want]  # fix values at the first dump (normally 0)
            nchecked += 1
            if int(r["Atoms"]) != len(m):
                failures.append("step %d: thermo atoms %d, dump rows %d" % (step, r["Atoms"], len(m)))
            for k in range(2):
                if int(r[want[k]] - base[k]) != cum[k]:
                    failures.append("step %d: %s = %d, dumps say %d" % (step, want[k], r[want[k]] - base[k], cum[k]))
            for k in (2, 3):
                ref = cum[k]
                got = r[want[k]] - base[k]
                rel = abs(got - ref) / ref if ref else abs(got)
                worst_mass = max(worst_mass, rel)
                if rel > 1e-12:
                    failures.append("step %d: %s = %.17g kg, dumps say %.17g" % (step, want[k], got, ref))
        last_step = max(thermo)
        lr = thermo[last_step]
        print("%s: thermo rows %d (atoms + removed = %s on all), compared with dumps at %d steps; "
              "final f = [%d, %d, %.6g kg, %.6g kg], dumps [%d, %d, %.6g kg, %.6g kg], worst mass rel diff %.1e" % (
                  tag, len(thermo), "/".join(str(t) for t in sorted(totals)), nchecked,
                  lr[want[0]], lr[want[1]], lr[want[2]], lr[want[3]], cum[0], cum[1], cum[2], cum[3], worst_mass))

    # 4. where removed atoms were
    cx, cy, cz, R = a.tip
    d_rxn = (1.0 + math.sqrt(1.0 - a.theta_rxn)) / a.theta_rxn
    tol = 0.005
    nrem, dmax, ylo = 0, 0.0, float("inf")
    xneg = 0  # with "processors * 1 1" on 2 ranks, x < 0 is rank 0 and x >= 0 rank 1
    for step, lst in removed_at.items():
        for i, (t, x, y, z, ms) in lst:
            nrem += 1
            xneg += x < 0.0
            dist = math.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2)
            dmax = max(dmax, dist / R)
            ylo = min(ylo, y)
            if dist > d_rxn * R + tol:
                failures.append("id %d removed at step %d was at delta %.3f > delta_rxn %.3f" % (i, step, dist / R, d_rxn))
            if y < a.ymin - tol:
                failures.append("id %d removed at step %d was at y = %.4f, outside region y > %g" % (i, step, y, a.ymin))
    print("%s: %d atoms removed (%d at x < 0, %d at x >= 0); last seen at delta <= %.3f (delta_rxn %.3f), "
          "y >= %.4f m (region y > %g)" % (tag, nrem, xneg, nrem - xneg, dmax, d_rxn, ylo, a.ymin))
    if nrem == 0:
        failures.append("no atom was removed: the check says nothing")

    # 5. ran on
    screen = open(os.path.join(a.dir, "screen.txt")).read()
    if "ERROR" in screen:
        failures.append("ERROR in screen output: " + [l for l in screen.splitlines() if "ERROR" in l][0])
    log_steps = []
    for line in open(os.path.join(a.dir, "log.burn")):
        t = line.split()
        if t and t[0].isdigit() and len(t) >= 2:
            log_steps.append(int(t[0]))
    runs = screen.count("Loop time of")
    if not log_steps or max(log_steps) != a.final_step:
        failures.append("run did not reach step %d (last thermo step %s)" % (a.final_step, max(log_steps) if log_steps else None))
    print("%s: %d runs completed, last thermo step %d, no ERROR: %s" % (
        tag, runs, max(log_steps) if log_steps else -1, "yes" if "ERROR" not in screen else "NO"))

    # 6. contact history
    hist_files = sorted(glob.glob(os.path.join(a.dir, "post", "hist_*.local")),
                        key=lambda p: int(os.path.basename(p)[5:-6]))
    ndel_trans = del_lost = del_sep = del_flips = post_flips = del_unexpl = 0
    snap_at = dict(snaps)
    radius_at = dict(radii)
    print("%s: contact history, per transition: contacts (common), lost (lost not involving removed atoms), "
          "direction flips, >50%% jumps" % tag)
    for path in hist_files:
        maps = []
        for step, n, cols, rows in read_frames(path):
            m = {}
            for r in rows:
                i, j = int(float(r[0])), int(float(r[1]))
                h = [float(v) for v in r[3:6]]
                if i > j:  # history is stored from the first atom's side
                    i, j, h = j, i, [-v for v in h]
                m[(i, j)] = h
            if maps and maps[-1][0] == step:
                continue
            maps.append((step, m))
        cells = []
        for (s0, m0), (s1, m1) in zip(maps, maps[1:]):
            dead = set(i for i, _ in removed_at.get(s1, [])) if s1 % a.nevery == 0 else set()
            lost = [k for k in m0 if k not in m1]
            lost_other = [k for k in lost if k[0] not in dead and k[1] not in dead]
            flips = jumps = 0
            common = 0
            for k in m0:
                if k not in m1:
                    continue
                common += 1
                h0, h1 = m0[k], m1[k]
                n0 = math.sqrt(sum(v * v for v in h0))
                n1 = math.sqrt(sum(v * v for v in h1))
                if n0 > 1e-8 and n1 > 1e-8 and sum(x * y for x, y in zip(h0, h1)) / (n0 * n1) < 0.5:
                    flips += 1
                dd = math.sqrt(sum((x - y) ** 2 for x, y in zip(h0, h1)))
                if max(n0, n1) > 1e-7 and dd > 0.5 * max(n0, n1):
                    jumps += 1
            is_del = s1 % a.nevery == 0
            after_del = s0 % a.nevery == 0 and bool(removed_at.get(s0))
            if after_del:
                post_flips += flips
                if flips:
                    failures.append("%s %d->%d (step after a deletion): %d history direction flips" % (
                        os.path.basename(path), s0, s1, flips))
            mark = "*" if is_del else " "
            # at an action step the atoms dump gives positions: a contact lost between two
            # surviving atoms is explained only if their spheres no longer overlap
            unexplained = []
            if is_del and s1 in snap_at:
                pos = snap_at[s1]
                for i, j in lost_other:
                    if i in pos and j in pos:
                        (ti, xi, yi, zi, _), (tj, xj, yj, zj, _) = pos[i], pos[j]
                        dist = math.sqrt((xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2)
                        if dist < radius_at[s1][i] + radius_at[s1][j]:
                            unexplained.append((i, j))
                    else:
                        unexplained.append((i, j))
            cells.append("%s%d->%d: %d, lost %d (%d%s), flips %d, jumps %d%s" % (
                mark, s0, s1, common, len(lost), len(lost_other),
                ", %d still overlapping" % len(unexplained) if is_del else "", flips, jumps,
                " [%d removed]" % len(dead) if is_del else ""))
            if is_del:
                if dead:
                    ndel_trans += 1
                    del_lost += len(lost) - len(lost_other)
                    del_sep += len(lost_other) - len(unexplained)
                    del_flips += flips
                    del_unexpl += len(unexplained)
                if flips or unexplained:
                    failures.append("%s %d->%d: %d history direction flips, %d contacts lost between surviving, still overlapping atoms" % (
                        os.path.basename(path), s0, s1, flips, len(unexplained)))
        print("  %s: %s" % (os.path.basename(path), "; ".join(cells)))
    if hist_files:
        print("%s: history over %d deletion steps: %d contacts of removed atoms dropped, %d contacts between "
              "survivors separated naturally (no overlap at S), %d lost while still overlapping; history direction flips: "
              "%d at S-1->S, %d at S->S+1" % (tag, ndel_trans, del_lost, del_sep, del_unexpl, del_flips, post_flips))
    if hist_files and ndel_trans == 0:
        failures.append("no history window contains a removal: the history check says nothing")

    if failures:
        print("%s: FAIL" % tag)
        for f in failures[:30]:
            print("  - " + f)
        return 1
    print("%s: PASS" % tag)
    return 0


if __name__ == "__main__":
    sys.exit(main())
