#!/usr/bin/env python3
"""Run rca and the Python peer side by side and check that they agree.

    python3 compare.py                          # the standard suite (fixtures, both contact paths)
    python3 compare.py DIR --cathode C --anode A [--scene FILE] [--no-pair] [--rca BIN]

For every row: the timesteps, `connected` and every integer column must be equal, and the
resistances (`resistance_ohm`, `resistance_full_ohm`) must agree to --rtol (default 1e-9)
relative, with inf == inf for an open circuit. `current_imbalance` and `residual` are the
solvers' own checks and are shown, not compared. Exit code 1 if any case disagrees.

`--variant NAME` runs the case on a modified copy of DIR in a temporary directory (see
VARIANTS: `geometric` drops the `pair_*` lines of scene.toml so that both programs find the
contacts from positions; `shapes` drops `wall_*` too; `gzip`, `ideal`, `wall-pos`,
`soft-base`). `--no-pair` is `--variant geometric`. Without DUMPS the whole suite runs:
every fixture mode under every variant, plus a synthetic polydisperse bed with deep overlaps.

rca binary: --rca, else the newer of /work/main/target/release/rca and target/debug/rca
(the newer one is the one closer to the source; which one is used is printed).
"""

from __future__ import annotations

import argparse
import csv
import glob
import gzip
import io
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
PEER = os.path.join(HERE, "rca_peer.py")
INT_COLUMNS = ["n_particles", "n_conductive", "n_contacts", "n_cathode", "n_anode",
               "n_network", "n_deep"]
RES_COLUMNS = ["resistance_ohm", "resistance_full_ohm"]
SUITE = [
    ("fixtures/liggghts_small", "electrode", "base"),
    ("fixtures/liggghts_tiny", "electrode", "base"),
    ("fixtures/liggghts_furnace_tiny", "electrode", "base"),
    ("fixtures/liggghts_furnace_tiny", "electrode", "symmetry"),
]


def find_rca(given: str | None) -> str:
    if given:
        return given
    found = [p for p in (os.path.join(ROOT, "target", "release", "rca"),
                         os.path.join(ROOT, "target", "debug", "rca")) if os.access(p, os.X_OK)]
    if not found:
        sys.exit("compare.py: no rca binary; pass --rca PATH")
    return max(found, key=os.path.getmtime)


def _edit_scene(d: str, drop=(), append="", insert=None):
    """Rewrites d/scene.toml: drops lines starting with any of `drop`, inserts `insert[1]`
    after the line `insert[0]`, appends `append`."""
    path = os.path.join(d, "scene.toml")
    with open(path) as f:
        lines = [l for l in f if not l.lstrip().startswith(tuple(drop))]
    if insert:
        k = next(i for i, l in enumerate(lines) if l.strip() == insert[0])
        lines.insert(k + 1, insert[1] + "\n")
    with open(path, "w") as f:
        f.writelines(lines + ([append] if append else []))


def _scene(d: str) -> dict:
    with open(os.path.join(d, "scene.toml"), "rb") as f:
        return tomllib.load(f)


def _gzip_dumps(d: str):
    """Compresses every dump in place under its own name (both programs sniff the magic)."""
    for f in os.listdir(d):
        p = os.path.join(d, f)
        with open(p, "rb") as fh:
            head = fh.read(14)
        if head == b"ITEM: TIMESTEP":
            with open(p, "rb") as fh:
                data = fh.read()
            with gzip.open(p, "wb") as fh:
                fh.write(data)


def _drop_wall_delta(d: str):
    """Removes the delta column from the wall dumps, so the overlap comes from `pos`."""
    sc = _scene(d)
    kws = sc["dump"]["wall_keywords"]
    sys.path.insert(0, HERE)
    sys.dont_write_bytecode = True
    from rca_peer import local_layout
    col = local_layout("wall", kws).delta
    files = sorted({f for g in sc["dump"]["wall_contacts"] for f in glob.glob(os.path.join(d, g))})
    for p in files:
        out, in_rows = [], False
        with open(p) as fh:
            for line in fh:
                if line.startswith("ITEM:"):
                    in_rows = line.startswith("ITEM: ENTRIES")
                    if in_rows:
                        w = line.split()
                        del w[2 + col]
                        line = " ".join(w) + " \n"
                elif in_rows and line.strip():
                    w = line.split()
                    del w[col]
                    line = " ".join(w) + " \n"
                out.append(line)
        with open(p, "w") as fh:
            fh.writelines(out)
    _edit_scene(d, drop=("wall_keywords",), insert=("[dump]", "wall_keywords = " + str(
        [k for k in kws if k != "delta"]).replace("'", '"')))


# name → (what it changes, function editing a copy of the dump directory)
VARIANTS = {
    "pairs": ("as committed: contacts from the pair dump, surfaces from the wall dump", None),
    "geometric": ("pair_* removed from scene.toml: contacts from positions (k-d tree vs cell list)",
                  lambda d: _edit_scene(d, drop=("pair_",))),
    "shapes": ("pair_* and wall_* removed: contacts from positions, surfaces from the analytic shapes",
               lambda d: _edit_scene(d, drop=("pair_", "wall_"))),
    "gzip": ("every dump gzip-compressed under its own name", _gzip_dumps),
    "ideal": ("[network] electrode_contact = \"ideal\"",
              lambda d: _edit_scene(d, append='\n[network]\nelectrode_contact = "ideal"\n')),
    "wall-pos": ("delta column removed from the wall dumps: wall overlap = r - |contact point - centre|",
                 _drop_wall_delta),
    "soft-base": ("surfaces.base.youngs_modulus = 1e3 Pa: base overlaps x~180, deep wall contacts clamped",
                  lambda d: _edit_scene(d, insert=("[surfaces.base]", "youngs_modulus = 1e3"))),
}


def make_synthetic(d: str, seed: int = 3):
    """A small polydisperse bed (radii 1-4 mm, overlaps up to ~40 %) with small spheres sunk
    deep into large ones, between two planes; two frames in one file. Exercises the deep
    pair clamp, the deep wall clamp and geometric contacts among unequal spheres."""
    import numpy as np
    os.makedirs(d)
    rng = np.random.default_rng(seed)
    frames = []
    for step in (100, 200):
        n = 900
        pos = rng.uniform([0, 0, 0], [0.03, 0.03, 0.03], (n, 3))
        rad = rng.uniform(0.001, 0.004, n)
        big = np.flatnonzero(rad > 0.0035)[:20]
        extra_p, extra_r = [], []
        for k in big:  # a small sphere whose centre is 0.2-0.8 r inside a large one
            u = rng.normal(size=3)
            extra_p.append(pos[k] + u / np.linalg.norm(u) * rng.uniform(0.2, 0.8) * rad[k])
            extra_r.append(0.0008)
        pos = np.vstack([pos, extra_p])
        rad = np.concatenate([rad, extra_r])
        typ = np.where(rng.random(pos.shape[0]) < 0.8, 1, 2)
        rows = "".join(f"{i + 1} {t} {x:.17g} {y:.17g} {z:.17g} {r:.17g}\n"
                       for i, (t, (x, y, z), r) in enumerate(zip(typ, pos, rad)))
        frames.append(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{pos.shape[0]}\n"
                      "ITEM: BOX BOUNDS ff ff ff\n0 0.03\n0 0.03\n0 0.03\n"
                      f"ITEM: ATOMS id type x y z radius\n{rows}")
    with open(os.path.join(d, "atoms.liggghts"), "w") as f:
        f.writelines(frames)
    with open(os.path.join(d, "scene.toml"), "w") as f:
        f.write('[dump]\ndt = 1e-5\n\n[materials.coke]\ntypes = [1]\nconductivity = 5000.0\n\n'
                '[materials.graphite]\ntypes = [2]\nconductivity = 2.0e4\n\n'
                '[surfaces.bottom]\nplane = { point = [0.0, 0.0, 0.002], normal = [0.0, 0.0, 1.0] }\n\n'
                '[surfaces.top]\nplane = { point = [0.0, 0.0, 0.028], normal = [0.0, 0.0, -1.0] }\n\n'
                '[surfaces.rod]\nelectrode = { axis = [0.015, 0.015], tip_z = 0.01, radius = 0.004 }\n\n'
                '[surfaces.can]\ncylinder = { axis = [0.015, 0.015], radius = 0.014 }\n')


def run(cmd: list) -> tuple:
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {p.returncode}:\n{p.stderr.strip()}")
    return list(csv.DictReader(io.StringIO(p.stdout))), wall


def rel_diff(a: str, b: str) -> float:
    x, y = float(a), float(b)
    if math.isinf(x) or math.isinf(y):
        return 0.0 if x == y else math.inf
    if x == y:
        return 0.0
    return abs(x - y) / max(abs(x), abs(y))


def compare_case(rca: str, label: str, dumps: str, cathode: str, anode: str, scene: str | None,
                 rtol: float) -> tuple:
    args = [dumps, "--cathode", cathode, "--anode", anode] + (["--scene", scene] if scene else [])
    try:
        rows_r, t_r = run([rca, "process", *args, "--quiet"])
        rows_p, t_p = run([sys.executable, PEER, *args, "--quiet"])
    except RuntimeError as e:
        print(f"{label}: FAILED to run\n  {e}")
        return False, []
    problems, table = [], []
    if len(rows_r) != len(rows_p):
        problems.append(f"rca wrote {len(rows_r)} rows, the peer {len(rows_p)}")
    for r, p in zip(rows_r, rows_p):
        bad = []
        for k in ["timestep", "time_s", "connected"] + INT_COLUMNS:
            if r[k] != p[k]:
                bad.append(f"{k}: rca {r[k]} peer {p[k]}")
        diffs = [rel_diff(r[k], p[k]) for k in RES_COLUMNS]
        for k, d in zip(RES_COLUMNS, diffs):
            if not d <= rtol:
                bad.append(f"{k}: rca {r[k]} peer {p[k]} (rel {d:.3g})")
        problems += [f"timestep {r['timestep']}: {b}" for b in bad]
        table.append((label, r, p, max(diffs), not bad))
    ok = not problems
    for msg in problems:
        print(f"{label}: MISMATCH {msg}")
    return ok, table + [("__time__", label, t_r, t_p)]


def print_table(rows: list):
    head = ("case", "timestep", "R rca (Ω)", "R peer (Ω)", "rel diff", "R_full rca (Ω)", "conn",
            "n_cont", "n_cath", "n_an", "n_net", "n_deep", "ints", "ok")
    lines = []
    for label, r, p, d, ok in rows:
        ints = "=" if all(r[k] == p[k] for k in INT_COLUMNS) else "≠"
        lines.append((label, r["timestep"], r["resistance_ohm"], p["resistance_ohm"],
                      "0" if d == 0 else f"{d:.1e}", r["resistance_full_ohm"], r["connected"],
                      r["n_contacts"], r["n_cathode"], r["n_anode"], r["n_network"], r["n_deep"],
                      ints, "yes" if ok else "NO"))
    widths = [max(len(str(x)) for x in col) for col in zip(head, *lines)]
    fmt = "  ".join(f"{{:<{w}}}" for w in widths)
    print(fmt.format(*head))
    print(fmt.format(*("-" * w for w in widths)))
    for l in lines:
        print(fmt.format(*l))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dumps", nargs="?", help="dump directory (default: the standard suite)")
    ap.add_argument("--cathode")
    ap.add_argument("--anode")
    ap.add_argument("--scene")
    ap.add_argument("--variant", action="append", choices=sorted(VARIANTS),
                    help="run on a modified copy (repeatable; default for DUMPS: pairs; for the "
                         "suite: all)")
    ap.add_argument("--no-pair", action="store_true", help="same as --variant geometric")
    ap.add_argument("--rca", help="rca binary (default: the newer of target/release and target/debug)")
    ap.add_argument("--rtol", type=float, default=1e-9)
    a = ap.parse_args()
    rca = find_rca(a.rca)
    print(f"rca:  {rca}  (built {time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(os.path.getmtime(rca)))})")
    print(f"peer: {PEER}\n")
    variants = a.variant or []
    if a.no_pair:
        variants.append("geometric")
    if a.dumps:
        if not (a.cathode and a.anode):
            ap.error("DUMPS needs --cathode and --anode")
        cases = [(a.dumps, a.cathode, a.anode, v) for v in (variants or ["pairs"])]
    else:
        cases = [(os.path.join(ROOT, d), c, an, v) for v in (variants or list(VARIANTS))
                 for d, c, an in SUITE]
        cases += [("synthetic", "bottom", "top", None), ("synthetic", "rod", "can", None),
                  ("synthetic", "rod", "bottom", None)]
    for v in sorted(set(c[3] for c in cases) - {None}):
        print(f"  variant {v:<10} {VARIANTS[v][0]}")
    print()
    all_ok, rows, times = True, [], []
    with tempfile.TemporaryDirectory(prefix="rca_compare_") as tmp:
        copies = {}
        for dumps, cathode, anode, variant in cases:
            if dumps == "synthetic":
                if dumps not in copies:
                    copies[dumps] = os.path.join(tmp, "synthetic")
                    make_synthetic(copies[dumps])
                label = f"synthetic {cathode}:{anode}"
                dumps = copies[dumps]
            else:
                name = os.path.basename(os.path.normpath(dumps))
                label = f"{name} [{variant}] {cathode}:{anode}"
                edit = VARIANTS[variant][1]
                if edit is not None:
                    key = (dumps, variant)
                    if key not in copies:
                        dst = os.path.join(tmp, f"{name}_{variant}")
                        shutil.copytree(dumps, dst)
                        edit(dst)
                        copies[key] = dst
                    dumps = copies[key]
            ok, got = compare_case(rca, label, dumps, cathode, anode, a.scene, a.rtol)
            all_ok &= ok
            rows += [g for g in got if g[0] != "__time__"]
            times += [g[1:] for g in got if g[0] == "__time__"]
    print()
    print_table(rows)
    print("\nwall time per case (whole process, s):")
    for label, t_r, t_p in times:
        print(f"  {label:<58} rca {t_r:7.3f}   peer {t_p:7.3f}")
    print(f"\n{'ALL AGREE' if all_ok else 'DISAGREEMENT'} in {len(rows)} rows (resistances to "
          f"{a.rtol:g} relative, integer columns exactly)")
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
