#!/usr/bin/env python3
"""Extended-precision reference overlaps, independent of rca's arithmetic.

Reads one case per line on stdin, every number a hex float (`float.hex`) so that the doubles
are exactly those rca was given, and prints for each the overlap in m, computed with Python's
`decimal` at 60 significant digits from the exact values of those doubles, as `repr` of the
nearest double and the 60-digit value:

    pair ax ay az bx by bz ra rb              ra + rb − |b − a|
    plane px py pz qx qy qz nx ny nz r        r − (p − q)·n          (n as given, not renormalised)
    electrode px py pz ax ay tip_z R r        r − (|p − c| − R), c = (ax, ay, tip_z + R) below
                                              the centre, r − (ρ − R) beside the shaft
    cylinder px py pz ax ay R r               r − (R − ρ)
    image ax ay az bx by bz ra rb lx ly lz xy xz yz na nb nc
                                              ra + rb − |b − a − Σ n_k e_k|, the cell's edges
                                              e = (lx, 0, 0), (xy, ly, 0), (xz, yz, lz)

Only the standard library: `python3 tests/reference/exact_overlap.py < cases`.
"""
import sys
from decimal import Decimal, getcontext

getcontext().prec = 60


def d(h):
    return Decimal(float.fromhex(h))  # exact: every double is a finite decimal


def norm(v):
    return sum(x * x for x in v).sqrt()


def overlap(kind, a):
    if kind == "pair":
        ax, ay, az, bx, by, bz, ra, rb = a
        return ra + rb - norm([bx - ax, by - ay, bz - az])
    if kind == "plane":
        px, py, pz, qx, qy, qz, nx, ny, nz, r = a
        return r - ((px - qx) * nx + (py - qy) * ny + (pz - qz) * nz)
    if kind == "electrode":
        px, py, pz, ax, ay, tip_z, big_r, r = a
        rho = norm([px - ax, py - ay])
        # The branch as rca takes it: by the double centre height fl(tip_z + R).
        cz_double = Decimal(float(float.fromhex(ARGS[5]) + float.fromhex(ARGS[6])))
        if pz >= cz_double:
            return r - (rho - big_r)
        return r - (norm([px - ax, py - ay, pz - (tip_z + big_r)]) - big_r)
    if kind == "cylinder":
        px, py, pz, ax, ay, big_r, r = a
        return r - (big_r - norm([px - ax, py - ay]))
    if kind == "image":
        ax, ay, az, bx, by, bz, ra, rb, lx, ly, lz, xy, xz, yz, na, nb, nc = a
        e = [(lx, 0, 0), (xy, ly, 0), (xz, yz, lz)]
        n = (na, nb, nc)
        dv = [b - x - sum(n[k] * e[k][m] for k in range(3)) for m, (x, b) in enumerate(zip((ax, ay, az), (bx, by, bz)))]
        return ra + rb - norm(dv)
    raise SystemExit(f"unknown case kind {kind!r}")


for line in sys.stdin:
    f = line.split()
    if not f:
        continue
    ARGS = f[1:]
    v = overlap(f[0], [d(x) for x in ARGS])
    print(repr(float(v)), format(v, ".60g"))
