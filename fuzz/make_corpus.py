#!/usr/bin/env python3
"""Rebuilds the seed corpus fuzz/corpus/<target>/ from the real LIGGGHTS output in fixtures/.

Frames are cut to a few rows (the row count in the header is rewritten to match), so every
seed is a valid dump of a few hundred bytes to a few KB. The scene seeds are the fixtures'
scene.toml files and, with --rca BIN, the scene.toml that `rca furnace` writes for each case.

    python3 fuzz/make_corpus.py [--rca target/release/rca]

Stdlib only. Seeds are named after their source, so rerunning overwrites them in place.
Files named regress_* are inputs that once crashed a target (see docs/reliability.md); they
are kept by hand and this script leaves them alone.
"""

import argparse
import gzip
import pathlib
import subprocess
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
FIX = ROOT / "fixtures"
OUT = ROOT / "fuzz" / "corpus"
KEYWORDS = "pos id force contactArea delta"  # the fixtures' pair_keywords / wall_keywords


def frames(path):
    """The frames of a dump file, as lists of lines (with their newlines)."""
    out = []
    for line in path.read_text().splitlines(keepends=True):
        if line.startswith("ITEM: TIMESTEP"):
            out.append([])
        out[-1].append(line)
    return out


def cut(frame, rows, announce=None):
    """The frame's 9 header lines with `rows` data rows; the count line says `announce`."""
    head, data = frame[:9], frame[9:]
    head = list(head)
    head[3] = f"{rows if announce is None else announce}\n"
    return "".join(head + data[:rows])


def write(target, name, data):
    d = OUT / target
    d.mkdir(parents=True, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    (d / name).write_bytes(data)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rca", help="rca binary, to add the scenes `rca furnace` writes")
    args = ap.parse_args()

    tiny = frames(FIX / "liggghts_tiny" / "atoms.liggghts")
    small = frames(FIX / "liggghts_small" / "atoms_50000.liggghts")
    furnace = frames(FIX / "liggghts_furnace_tiny" / "atoms_87500.liggghts")
    # atom_dump: dump custom of atoms.
    write("atom_dump", "tiny_2frames", cut(tiny[0], 3) + cut(tiny[1], 3))
    write("atom_dump", "small_1frame", cut(small[0], 8))
    write("atom_dump", "furnace_1frame", cut(furnace[0], 5))
    write("atom_dump", "empty_frame", cut(small[0], 0))
    # A frame still being written: 4 rows announced, 2 and a half present.
    half = cut(small[0], 3, announce=4)
    write("atom_dump", "truncated", half[: len(half) - 120])
    # VTK particle files as LIGGGHTS writes them (the same reader entry points take them).
    vtk = FIX / "liggghts_vtk"
    for name in ["legacy_binary_50000.vtk", "xml_zlib_50000.vtp", "xml_lz4_50000.vtu"]:
        write("atom_dump", "vtk_" + name.replace(".", "_"), (vtk / name).read_bytes())

    # local_dump: keyword line, then dump local.
    pairs = frames(FIX / "liggghts_small" / "pairs.local")
    walls = frames(FIX / "liggghts_tiny" / "walls.local")
    fwalls = frames(FIX / "liggghts_furnace_tiny" / "walls_87500.local")
    fpairs = frames(FIX / "liggghts_furnace_tiny" / "pairs_87500.local")
    kw = KEYWORDS + "\n"
    write("local_dump", "small_pairs_3frames", kw + "".join(cut(f, 3) for f in pairs))
    write("local_dump", "tiny_walls_2frames", kw + "".join(cut(f, 2) for f in walls))
    write("local_dump", "furnace_walls", kw + cut(fwalls[0], 4))
    write("local_dump", "furnace_pairs", kw + cut(fpairs[0], 4))
    write("local_dump", "empty_frame", kw + cut(pairs[0], 0))

    # scene: scene.toml.
    for d in ["liggghts_small", "liggghts_tiny", "liggghts_furnace_tiny"]:
        write("scene", f"{d}.toml", (FIX / d / "scene.toml").read_text())
    if args.rca:
        with tempfile.TemporaryDirectory() as tmp:
            for case in ["base", "three_material"]:
                out = pathlib.Path(tmp) / case
                subprocess.run(
                    [args.rca, "furnace", "--case", case, "--out", str(out)],
                    check=True,
                    stdout=subprocess.DEVNULL,
                )
                write("scene", f"furnace_{case}.toml", (out / "scene.toml").read_text())

    # scene + sweep: `# --set SPEC` comment lines (see fuzz_targets/scene.rs).
    base = (FIX / "liggghts_furnace_tiny" / "scene.toml").read_text()
    write(
        "scene",
        "sweep_range.toml",
        base + "# --set reductant.conductivity=2500..10000:7\n"
        "# --set electrode.electrode.radius=0.05..0.08:3:log\n",
    )
    write(
        "scene",
        "sweep_list.toml",
        base + "# --set materials.ore.youngs_modulus=250e6,400e6,1e9\n",
    )

    # report_csv: the CSVs rca writes, cut to a dozen lines (crates/rca-report/tests/data
    # says where each comes from).
    data = ROOT / "crates" / "rca-report" / "tests" / "data"
    for name in ["single", "single_timings", "long", "wide", "single_no_dt", "sweep", "sweep_wide"]:
        lines = (data / f"{name}.csv").read_text().splitlines(keepends=True)
        write("report_csv", f"{name}.csv", "".join(lines[:12]))

    # gzip: mode byte, 2-byte split point, plain dump (see fuzz_targets/gzip.rs).
    atoms = cut(tiny[0], 3) + cut(tiny[1], 2)
    mid = len(atoms) // 2
    split = bytes([mid & 0xFF, mid >> 8])
    write("gzip", "atoms_2members", b"\x00" + split + atoms.encode())
    write("gzip", "pairs_1member", b"\x00\x00\x00" + cut(pairs[0], 3).encode())
    write("gzip", "atoms_cut", bytes([2 | (40 << 2)]) + split + atoms.encode())
    # Odd mode: the bytes after the gzip magic, here a real gzip stream.
    write("gzip", "raw_stream", b"\x01" + gzip.compress(atoms.encode(), mtime=0)[2:])


if __name__ == "__main__":
    main()
