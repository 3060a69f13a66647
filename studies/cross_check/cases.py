#!/usr/bin/env python3
"""Impact cases of the cross-check and their analytic (continuum) reference values.

usage: cases.py list     one line per case for run.sh:
                         name wall e mu r rho E nu vn vt dt nstep y0
       cases.py table    the analytic values (for a look)
       cases.py seeds K  seed set K (1, 2, ...) of the bed runs:
                         SEED_PF SEED_F1 SEED_F2 SEED_PDD SEED (LIGGGHTS) and the rca dem seed

wall: 0 = two spheres, 1 = sphere on the plane z = 0 (LIGGGHTS primitive zplane, rca dem
analytic plane), 2 = sphere on a two-triangle STL of z = 0 (mesh wall in both engines).

Reference values of the continuum model (no time discretisation), for the contact law both
engines implement (LIGGGHTS `gran model hertz tangential history`, docs/dem.md):
* restitution: the damped Hertz oscillator m* d'' = -kn d - gn d' with kn = 4/3 Y* sqrt(R* d),
  gn = 2 sqrt(5/6) |beta| sqrt(2 Y* sqrt(R* d) m*), beta = ln e / sqrt(ln^2 e + pi^2), returns
  exactly the input e (gn ~ d^1/4 makes the problem scale-free); hertz_ode() integrates it (RK4)
  and gives the contact duration of the damped contact as well;
* contact time for e = 1: t_c = 2.8683 (m*^2 / (R* Y*^2 v))^(1/5) (Hertz); the ODE reproduces it;
* oblique impact, sliding throughout (vt/vn > 7/2 mu (1+e)): per sphere dv_t = mu dv_n and
  omega = 5 mu dv_n / (2 R), with dv_n = (1+e) vn for a sphere on a wall and (1+e) vn / 2 for
  each of two equal spheres (vn, vt relative velocities).
Standard library only.
"""
import math
import sys

# Material of the tiny furnace case's ore (rca furnace --case base --scale 12
# --diameter-factor 1.5): radius 15 mm, 1800 kg/m3, DEM modulus 5 MPa, Poisson 0.25; the
# case's restitution 0.75 and friction 0.75 for every pair; furnace time step 1.6e-4 s.
R, RHO, E, NU = 0.015, 1800.0, 5e6, 0.25
DT_FURNACE = 1.6e-4
GAP = 0.01  # initial gap, in radii (in.impact, dem_probe)
STEPS_PER_TC = 2000  # fine time step: t_c(e = 1) / 2000

# name, wall, e, mu, vn, vt, dt ("fine" or a number)
CASES = [
    ("head-on e=1 v=0.1", 0, 1.0, 0.75, 0.1, 0.0, "fine"),
    ("head-on e=1 v=1", 0, 1.0, 0.75, 1.0, 0.0, "fine"),
    ("head-on e=0.75 v=0.1", 0, 0.75, 0.75, 0.1, 0.0, "fine"),
    ("head-on e=0.75 v=1", 0, 0.75, 0.75, 1.0, 0.0, "fine"),
    ("head-on e=0.3 v=1", 0, 0.3, 0.75, 1.0, 0.0, "fine"),
    ("head-on e=0.75 v=1 furnace dt", 0, 0.75, 0.75, 1.0, 0.0, DT_FURNACE),
    # Two spheres: the line of centres turns by about vt t_c / (2R) during the contact (the
    # spheres start offset by y0 = vt (approach time + t_c/2), so it is along x at mid-contact);
    # the fixed-normal formulas hold only at low speed (±0.3° at vn = vt = 0.02 m/s).
    ("oblique pair mu=0.1 vt/vn=1 vn=0.02", 0, 0.75, 0.1, 0.02, 0.02, "fine"),
    ("oblique pair mu=0.75 vt/vn=6 vn=0.005", 0, 0.75, 0.75, 0.005, 0.03, "fine"),
    ("oblique pair mu=0.1 vt/vn=1 vn=0.2 (normal turns ±2°)", 0, 0.75, 0.1, 0.2, 0.2, "fine"),
    ("oblique wall(plane) mu=0.1 vt/vn=1", 1, 0.75, 0.1, 0.2, 0.2, "fine"),
    ("oblique wall(mesh) mu=0.1 vt/vn=1", 2, 0.75, 0.1, 0.2, 0.2, "fine"),
    ("oblique wall(mesh) mu=0.75 vt/vn=6", 2, 0.75, 0.75, 0.2, 1.2, "fine"),
    ("oblique wall(mesh) mu=0.75 vt/vn=6 furnace dt", 2, 0.75, 0.75, 0.2, 1.2, DT_FURNACE),
]


def slug(name):
    return "".join(c if c.isalnum() or c in ".=" else "_" for c in name).replace("=", "")


def mass(r=R):
    return RHO * 4.0 / 3.0 * math.pi * r**3


def effective(wall):
    """(m*, R*, Y*) of the impact: two equal spheres, or a sphere on a wall of the same material."""
    yeff = 1.0 / (2.0 * (1.0 - NU**2) / E)
    if wall:
        return mass(), R, yeff
    return 0.5 * mass(), 0.5 * R, yeff


def hertz_tc(meff, reff, yeff, v):
    """Elastic Hertz contact time."""
    return 2.8683 * (meff**2 / (reff * yeff**2 * v)) ** 0.2


def beta(e):
    if e >= 1.0:
        return 0.0
    le = math.log(e)
    return le / math.sqrt(le * le + math.pi**2)


def hertz_ode(meff, reff, yeff, e, v, n=40000):
    """RK4 of the damped Hertz contact from d = 0, d' = v until d returns to 0:
    (restitution, contact duration)."""
    b = abs(beta(e))
    sq = math.sqrt(5.0 / 6.0)

    def acc(d, dd):
        d = max(d, 0.0)
        a = math.sqrt(reff * d)
        kn = 4.0 / 3.0 * yeff * a
        gn = 2.0 * sq * b * math.sqrt(2.0 * yeff * a * meff)
        return (-kn * d - gn * dd) / meff

    h = hertz_tc(meff, reff, yeff, v) * 1.3 / n
    t, d, dd = 0.0, 0.0, v
    while True:
        k1 = (dd, acc(d, dd))
        k2 = (dd + 0.5 * h * k1[1], acc(d + 0.5 * h * k1[0], dd + 0.5 * h * k1[1]))
        k3 = (dd + 0.5 * h * k2[1], acc(d + 0.5 * h * k2[0], dd + 0.5 * h * k2[1]))
        k4 = (dd + h * k3[1], acc(d + h * k3[0], dd + h * k3[1]))
        d1 = d + h / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        dd1 = dd + h / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        if d1 < 0.0 and t > 0.0:
            f = d / (d - d1)  # linear interpolation of the crossing
            return -(dd + f * (dd1 - dd)) / v, t + f * h
        t, d, dd = t + h, d1, dd1


def analytic(case):
    """Reference values of a case (dict)."""
    name, wall, e, mu, vn, vt, _ = case
    meff, reff, yeff = effective(wall)
    e_ode, t_ode = hertz_ode(meff, reff, yeff, e, vn)
    dvn = (1.0 + e) * vn * (1.0 if wall else 0.5)
    sliding = vt > 3.5 * mu * (1.0 + e) * vn
    out = {
        "e": e,
        "e_ode": e_ode,
        "t_hertz": hertz_tc(meff, reff, yeff, vn),
        "t_ode": t_ode,
        "dvn": dvn,
        "sliding": sliding,
    }
    if vt > 0:
        out["dvt"] = mu * dvn if sliding else None
        out["omega"] = 5.0 * mu * dvn / (2.0 * R) if sliding else None
    return out


def dt_of(case):
    name, wall, e, mu, vn, vt, dt = case
    if dt == "fine":
        meff, reff, yeff = effective(wall)
        return hertz_tc(meff, reff, yeff, vn) / STEPS_PER_TC
    return dt


def nstep_of(case):
    name, wall, e, mu, vn, vt, _ = case
    a = analytic(case)
    return int(math.ceil((GAP * R / vn + 1.15 * a["t_ode"]) / dt_of(case))) + 20


def is_prime(n):
    if n < 2:
        return False
    i = 2
    while i * i <= n:
        if n % i == 0:
            return False
        i += 1
    return True


def next_prime(n):
    while not is_prime(n):
        n += 1
    return n


def seeds(k):
    """Seed set k. Set 1 is the decks' own seeds (in.furnace: prefill 20000003, ports 20000023
    and 20000033, consumption 15485941; materials.liggghts: particledistribution 1000003; rca
    dem's default 15485941). Set k > 1: the next primes (LIGGGHTS wants primes > 10000) after
    k * 10^7 + 1000 j + 1, j = 1..5; rca dem takes the consumption seed of the set."""
    if k == 1:
        lig = [20000003, 20000023, 20000033, 1000003, 15485941]
    else:
        lig = [next_prime(k * 10**7 + 1000 * j + 1) for j in range(1, 6)]
    return lig + [lig[-1]]


def y0_of(case):
    """Initial y offset of sphere 2 from sphere 1 (two-sphere cases), m: the tangential
    relative displacement until mid-contact, so the line of centres is along x then."""
    name, wall, e, mu, vn, vt, _ = case
    if wall or vt == 0:
        return 0.0
    return vt * (GAP * R / vn + 0.5 * analytic(case)["t_ode"])


def main():
    what = sys.argv[1] if len(sys.argv) > 1 else "table"
    if what == "seeds":
        print(*seeds(int(sys.argv[2])))
        return
    for c in CASES:
        name, wall, e, mu, vn, vt, _ = c
        if what == "list":
            print(slug(name), wall, e, mu, R, RHO, E, NU, vn, vt, repr(dt_of(c)), nstep_of(c), repr(y0_of(c)))
        else:
            print(name, analytic(c), "dt", dt_of(c), "nstep", nstep_of(c))


if __name__ == "__main__":
    main()
