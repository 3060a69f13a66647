#!/usr/bin/env python3
"""Checks rate_table (consume_law.h) against an independent Python transcription
of docs/model.md §5 / crates/rca-model/src/consumption.rs, bit for bit, and
against hand values. Python 3 stdlib only.

    check_law.py ./rate_table

Python floats are IEEE doubles and the transcription performs the same
operations in the same order ((2.0*d-1.0)/(d*d), pc_max/(d2*d2),
pm_max*(th-theta_melt)/(1.0-theta_melt), -expm1(-p*dt)); math.expm1 is libm's
expm1. So the %.17g output of rate_table, read back, must equal the Python
values exactly. rate_table must also refuse invalid parameters (exit 2).
"""
import math
import subprocess
import sys


def clamp(delta):
    return 1.0 if delta != delta else max(delta, 1.0)  # Rust f64::max(NaN, 1) = 1, like C fmax


def theta(delta):
    d = clamp(delta)
    return (2.0 * d - 1.0) / (d * d)


def rates(delta, th_rxn, th_melt, pc_max, pm_max):
    d = clamp(delta)
    th = theta(d)
    if th < th_rxn:
        return 0.0, 0.0
    d2 = d * d
    pc = pc_max / (d2 * d2)
    pm = pm_max * (th - th_melt) / (1.0 - th_melt) if th >= th_melt else 0.0
    return pc, pm


def zone_radius(th):
    return (1.0 + math.sqrt(1.0 - th)) / th


def prob(p, dt):
    return -math.expm1(-p * dt)


def deltas_for(th_rxn, th_melt):
    ds = [0.0, 0.5, 1.0, math.nextafter(1.0, 2.0), 1.0001, 1.25, 1.5, 2.0, 2.211, 3.0, 3.87, 4.0, 10.0, 1e6, 1e100,
          -3.0, float("nan")]
    for th in (th_rxn, th_melt):
        z = zone_radius(th)
        ds += [math.nextafter(math.nextafter(z, 0.0), 0.0), math.nextafter(z, 0.0), z,
               math.nextafter(z, 10.0), math.nextafter(math.nextafter(z, 10.0), 10.0)]
    ds += [1.0 + 0.01 * k for k in range(1, 400, 7)]
    return ds


def run(exe, params, deltas):
    text = "\n".join(repr(d) for d in deltas) + "\n"
    return subprocess.run([exe] + [repr(p) for p in params], input=text, capture_output=True, text=True)


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else "./rate_table"
    failures = []
    cases = [
        (0.45, 0.7, 0.3, 0.3, 2e-5),  # base case (Reynolds et al. 2021, Table 1), dt of the decks
        (0.45, 0.7, 100.0, 40.0, 1e-3),  # frozen-bed test (in.frozen_bed: N*dt = 1e-3 s)
        (0.3, 0.5, 1.7, 0.05, 0.123),
        (0.6, 0.6, 2.0, 3.0, 1.0),  # theta_rxn == theta_melt
    ]
    nlines = 0
    for params in cases:
        ds = deltas_for(params[0], params[1])
        out = run(exe, params, ds)
        if out.returncode != 0:
            failures.append("%s: exit %d: %s" % (params, out.returncode, out.stderr.strip()))
            continue
        lines = out.stdout.strip().split("\n")
        if len(lines) != len(ds):
            failures.append("%s: %d lines for %d deltas" % (params, len(lines), len(ds)))
            continue
        for d, line in zip(ds, lines):
            got = [float(v) for v in line.split()]
            pc, pm = rates(d, *params[:4])
            want = [d, theta(d), pc, pm, prob(pc, params[4]), prob(pm, params[4])]
            same = len(got) == 6 and all((g == w) or (g != g and w != w) for g, w in zip(got, want))
            if not same:
                failures.append("%s delta %r: rate_table %s, python %s" % (params, d, got, want))
            nlines += 1

    # hand values (base case)
    pcm, pmm = 0.3, 0.3
    out = run(exe, (0.45, 0.7, pcm, pmm, 2e-5), [1.0, 0.5, 3.0, 4.0, 1.5])
    v = [[float(x) for x in l.split()] for l in out.stdout.split("\n") if l.strip()]
    hand = [
        ("theta(1) = 1", v[0][1] == 1.0),
        ("rates(1) = (pc_max, pm_max)", v[0][2] == pcm and v[0][3] == pmm),
        ("delta < 1 is taken at 1", v[1][1:] == v[0][1:]),
        ("delta 3: reaction only, p_c = pc_max/81", v[2][3] == 0.0 and abs(v[2][2] - pcm / 81.0) < 1e-17),
        ("delta 4: theta = 7/16 < theta_rxn, no consumption", v[3][1] == 7.0 / 16.0 and v[3][2] == 0.0 and v[3][3] == 0.0),
        ("delta 1.5: p_m = pm_max (8/9 - 0.7)/0.3", abs(v[4][3] - pmm * (8.0 / 9.0 - 0.7) / 0.3) < 1e-15),
        ("prob(0.3, 2e-5) = 6e-6 (1 - 3e-6)", abs(v[0][4] - 6e-6 * (1.0 - 3e-6)) < 1e-16),
        ("zone radii 2.211 / 3.870", abs(zone_radius(0.7) - 2.211) < 5e-4 and abs(zone_radius(0.45) - 3.870) < 5e-4),
    ]
    for name, ok in hand:
        if not ok:
            failures.append("hand value: " + name)

    # refusals
    bad_sets = [(0.7, 0.45, 0.3, 0.3, 1e-3), (0.0, 0.7, 0.3, 0.3, 1e-3), (0.45, 1.0, 0.3, 0.3, 1e-3),
                (0.45, 0.7, -1.0, 0.3, 1e-3), (0.45, 0.7, 0.3, float("nan"), 1e-3)]
    for bad in bad_sets:
        if run(exe, bad, [1.0]).returncode != 2:
            failures.append("rate_table accepted invalid parameters %s" % (bad,))
    if subprocess.run([exe, "0.45", "0.7"], capture_output=True, text=True).returncode != 2:
        failures.append("rate_table accepted a wrong argument count")

    print("check_law: %d (delta, parameter set) lines equal bit for bit to the Python transcription, "
          "%d hand values, %d refusals" % (nlines, len(hand), len(bad_sets) + 1))
    if failures:
        print("check_law: FAIL")
        for f in failures[:20]:
            print("  - " + f)
        return 1
    print("check_law: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
