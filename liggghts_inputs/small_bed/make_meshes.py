#!/usr/bin/env python3
"""Write the ASCII STL meshes used by in.small_bed (Python 3 standard library only).

floor.stl
    A square plate in the plane z = 0 covering [-half, half]^2, split into an
    n x n grid of squares, each cut into 2 triangles.  Normals point +z (into
    the bed).

electrode.stl
    A closed vertical cylinder of radius R with its axis at (ax, ay), a
    HEMISPHERICAL tip whose lowest point is at z = tip_z (hemisphere centre at
    z = tip_z + R), a straight side from z = tip_z + R up to z = top_z and a
    flat cap at z = top_z.  Normals point outward (away from the axis /
    downward on the tip pole / upward on the cap).

    Facet order in the file (this is the "triangle id" that LIGGGHTS'
    compute wall/gran/local reports, 0-based):
      1. hemisphere, ring by ring from the pole (bottom) up to the equator:
         ring 0 is a fan of `segments` triangles around the pole, every other
         ring has 2*segments triangles;
      2. side wall, band by band from the equator upwards, 2*segments per band;
      3. top cap, a fan of `segments` triangles around (ax, ay, top_z).

    Vertex k of a ring sits at azimuth 2*pi*k/segments, so the faceted surface
    is inscribed in the analytic one (vertices on the true surface; faces up to
    R*(1-cos(pi/segments)) inside it).

Usage:
    python3 make_meshes.py [--outdir DIR] [--half 0.065] [--floor-n 6]
                           [--ax 0.008] [--ay 0.0] [--tip-z 0.04] [--radius 0.02]
                           [--top-z 0.29] [--segments 48] [--rings 12]
                           [--side-bands 2] [--digits 9]
"""

import argparse
import math
import os


def fmt(v, digits):
    s = "%.*g" % (digits, v)
    if s in ("-0", "-0.0"):
        s = "0"
    return s


def unit_normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    w = [c[i] - a[i] for i in range(3)]
    n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
    l = math.sqrt(sum(x * x for x in n))
    if l == 0.0:
        raise ValueError("degenerate triangle %r %r %r" % (a, b, c))
    return [x / l for x in n]


def write_stl(path, name, tris, digits):
    """tris: list of (a, b, c) in counter-clockwise order seen from outside."""
    lines = ["solid %s" % name]
    for a, b, c in tris:
        n = unit_normal(a, b, c)
        lines.append("facet normal %s" % " ".join(fmt(x, digits) for x in n))
        lines.append("outer loop")
        for p in (a, b, c):
            lines.append("vertex %s" % " ".join(fmt(x, digits) for x in p))
        lines.append("endloop")
        lines.append("endfacet")
    lines.append("endsolid %s" % name)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def floor_tris(half, n):
    tris = []
    h = 2.0 * half / n
    for i in range(n):
        for j in range(n):
            x0, x1 = -half + i * h, -half + (i + 1) * h
            y0, y1 = -half + j * h, -half + (j + 1) * h
            if i == n - 1:
                x1 = half
            if j == n - 1:
                y1 = half
            p00, p10, p11, p01 = (x0, y0, 0.0), (x1, y0, 0.0), (x1, y1, 0.0), (x0, y1, 0.0)
            # counter-clockwise seen from +z -> normal +z
            tris.append((p00, p10, p11))
            tris.append((p00, p11, p01))
    return tris


def electrode_tris(ax, ay, tip_z, r, top_z, segments, rings, side_bands):
    zc = tip_z + r
    if top_z <= zc:
        raise ValueError("top_z must be above the hemisphere centre tip_z + radius")
    cosk = [math.cos(2.0 * math.pi * k / segments) for k in range(segments)]
    sink = [math.sin(2.0 * math.pi * k / segments) for k in range(segments)]

    def ring(z, rho):
        return [(ax + rho * cosk[k], ay + rho * sink[k], z) for k in range(segments)]

    tris = []
    # hemisphere: polar angle theta from the downward pole (0) to the equator (pi/2)
    pole = (ax, ay, tip_z)
    prev = None
    for m in range(1, rings + 1):
        th = 0.5 * math.pi * m / rings
        rho = r if m == rings else r * math.sin(th)
        z = zc if m == rings else zc - r * math.cos(th)
        cur = ring(z, rho)
        for k in range(segments):
            k1 = (k + 1) % segments
            if prev is None:
                # seen from below (outside), pole -> cur[k1] -> cur[k] is counter-clockwise
                tris.append((pole, cur[k1], cur[k]))
            else:
                tris.append((prev[k], prev[k1], cur[k1]))
                tris.append((prev[k], cur[k1], cur[k]))
        prev = cur
    # side wall
    for b in range(1, side_bands + 1):
        z = top_z if b == side_bands else zc + (top_z - zc) * b / side_bands
        cur = ring(z, r)
        for k in range(segments):
            k1 = (k + 1) % segments
            tris.append((prev[k], prev[k1], cur[k1]))
            tris.append((prev[k], cur[k1], cur[k]))
        prev = cur
    # top cap, normal +z
    centre = (ax, ay, top_z)
    for k in range(segments):
        k1 = (k + 1) % segments
        tris.append((centre, prev[k], prev[k1]))
    return tris


def check_outward(tris, ax, ay, zc):
    """Sanity check: every electrode normal points away from the axis / hemisphere centre."""
    for a, b, c in tris:
        n = unit_normal(a, b, c)
        cx = (a[0] + b[0] + c[0]) / 3.0 - ax
        cy = (a[1] + b[1] + c[1]) / 3.0 - ay
        cz = (a[2] + b[2] + c[2]) / 3.0
        d = [cx, cy, cz - zc if cz < zc else 0.0]
        if abs(n[2]) > 0.999 and n[2] > 0:  # top cap
            continue
        if sum(n[i] * d[i] for i in range(3)) <= 0.0:
            raise AssertionError("inward normal on electrode facet %r" % ((a, b, c),))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--outdir", default=".", help="output directory (default .)")
    p.add_argument("--half", type=float, default=0.065, help="floor half-width in m (default 0.065)")
    p.add_argument("--floor-n", type=int, default=6, help="floor grid squares per side (default 6)")
    p.add_argument("--ax", type=float, default=0.008, help="electrode axis x in m (default 0.008)")
    p.add_argument("--ay", type=float, default=0.0, help="electrode axis y in m (default 0.0)")
    p.add_argument("--tip-z", type=float, default=0.04, help="lowest point of the tip in m (default 0.04)")
    p.add_argument("--radius", type=float, default=0.02, help="electrode radius in m (default 0.02)")
    p.add_argument("--top-z", type=float, default=0.29, help="height of the top cap in m (default 0.29)")
    p.add_argument("--segments", type=int, default=48, help="facets around (default 48)")
    p.add_argument("--rings", type=int, default=12, help="rings on the hemisphere (default 12)")
    p.add_argument("--side-bands", type=int, default=2, help="bands on the straight side (default 2)")
    p.add_argument("--digits", type=int, default=9, help="significant digits written (default 9)")
    a = p.parse_args()

    os.makedirs(a.outdir, exist_ok=True)
    ft = floor_tris(a.half, a.floor_n)
    write_stl(os.path.join(a.outdir, "floor.stl"), "floor", ft, a.digits)
    et = electrode_tris(a.ax, a.ay, a.tip_z, a.radius, a.top_z, a.segments, a.rings, a.side_bands)
    check_outward(et, a.ax, a.ay, a.tip_z + a.radius)
    write_stl(os.path.join(a.outdir, "electrode.stl"), "electrode", et, a.digits)
    nh = a.segments * (2 * a.rings - 1)
    ns = 2 * a.segments * a.side_bands
    print("floor.stl: %d triangles (z=0, |x|,|y| <= %g)" % (len(ft), a.half))
    print("electrode.stl: %d triangles (hemisphere 0..%d, side %d..%d, cap %d..%d); "
          "axis (%g, %g), radius %g, tip_z %g, top_z %g"
          % (len(et), nh - 1, nh, nh + ns - 1, nh + ns, len(et) - 1,
             a.ax, a.ay, a.radius, a.tip_z, a.top_z))


if __name__ == "__main__":
    main()
