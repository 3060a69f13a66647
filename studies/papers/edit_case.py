#!/usr/bin/env python3
"""Edit a GEN directory written by `rca furnace` for one study variant, consistently for both
engines: `case.toml` (read by rca dem) and `materials.liggghts` / `furnace.vars` (read by the
LIGGGHTS deck).  `rca furnace` has options for the scale, tip height, diameter factor (every
material at once) and feed-port radius only; the consumption rate, the reductant fraction, and
the size or density of one material are not options, so they are edited here.

usage: edit_case.py GEN pm_max VALUE
       edit_case.py GEN xc VALUE                  reductant mass fraction; the other materials
                                                  share 1 - VALUE in their base proportions
       edit_case.py GEN reductant_size FACTOR     every reductant diameter x FACTOR
       edit_case.py GEN reductant_density FACTOR  reductant density x FACTOR

The prefill count `g_nfill` in furnace.vars is recomputed from the edited case exactly as `rca
furnace` does (rca-furnace `fill_count`: half the burden height at solid fraction 0.58; checked
to reproduce the generator's value for the unedited cases), so LIGGGHTS pours the number rca dem
computes. Not changed: dt (the smallest particle and the
densest material set it; a reductant at x0.75 size or x0.5 density stays above that limit in
the three-material case).
"""
import math
import re
import sys
import tomllib


def fmt(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(fmt(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_case(path, case, note):
    out = [f"# Edited by studies/papers/edit_case.py: {note}"]
    for k, v in case.items():
        if k != "materials":
            out.append(f"{k} = {fmt(v)}")
    for m in case["materials"]:
        out.append("")
        out.append("[[materials]]")
        for k, v in m.items():
            out.append(f"{k} = {fmt(v)}")
    open(path, "w").write("\n".join(out) + "\n")


def sub_line(text, pattern, repl):
    new, n = re.subn(pattern, repl, text, flags=re.M)
    if n != 1:
        sys.exit(f"edit_case.py: pattern {pattern!r} matched {n} lines")
    return new


def size_classes(d):
    return [d[0]] if d[0] == d[1] else [d[0], 0.5 * (d[0] + d[1]), d[1]]


def fill_count(case, height_fraction=0.5, solid=0.58):
    """rca-furnace's `fill_count` (crates/rca-furnace/src/write.rs), the deck's `g_nfill`."""
    model = lambda x: x / case["scale"]
    rf, re_, tip = model(case["furnace_radius"]), model(case["electrode_radius"]), model(case["tip_height"])
    h = height_fraction * model(case["burden_height"])
    centre = tip + re_
    if h <= tip:
        electrode = 0.0
    elif h <= centre:
        c = h - tip
        electrode = 0.5 * math.pi * c * c * (3 * re_ - c) / 3
    else:
        electrode = 0.5 * (2 / 3 * math.pi * re_ ** 3 + math.pi * re_ * re_ * (h - centre))
    volume = math.pi / 6 * rf * rf * h - electrode
    number = solid_volume = 0.0
    for m in case["materials"]:
        classes = size_classes(m["diameter"])
        for d in classes:
            v = math.pi / 6 * d ** 3
            n = m["mass_fraction"] / len(classes) / (m["density"] * v)
            number += n
            solid_volume += n * v
    return round(solid * volume / (solid_volume / number))


def main():
    gen, what, value = sys.argv[1], sys.argv[2], float(sys.argv[3])
    cpath = f"{gen}/case.toml"
    case = tomllib.load(open(cpath, "rb"))
    mats = case["materials"]
    red = [m for m in mats if m.get("reductant") is True]
    assert len(red) == 1, "one reductant material expected"
    red = red[0]
    mpath, vpath = f"{gen}/materials.liggghts", f"{gen}/furnace.vars"
    mtext, vtext = open(mpath).read(), open(vpath).read()
    if what == "pm_max":
        case["pm_max"] = value
        vtext = sub_line(vtext, r"^variable pm_max index .*$", f"variable pm_max index {value}")
    elif what == "xc":
        x0 = red["mass_fraction"]
        for m in mats:
            m["mass_fraction"] = value if m is red else m["mass_fraction"] * (1 - value) / (1 - x0)
        mtext = sub_line(mtext, r"^variable xc index .*$", f"variable xc index {value}")
    elif what == "reductant_size":
        red["diameter"] = [d * value for d in red["diameter"]]
        # the reductant's templates: `fix ptsK … atom_type T …` with `variable r_ptsK equal R*v_dfac`
        ks = re.findall(rf"^fix pts(\d+) all particletemplate/sphere \d+ atom_type {red['atom_type']} ",
                        mtext, flags=re.M)
        assert ks, "no reductant templates found"
        for k in ks:
            m = re.search(rf"^variable r_pts{k} equal ([0-9.eE+-]+)\*v_dfac$", mtext, flags=re.M)
            r = float(m.group(1)) * value
            mtext = sub_line(mtext, rf"^variable r_pts{k} equal .*$",
                             f"variable r_pts{k} equal {r:.17e}*v_dfac")
        rmax = max(max(m["diameter"]) for m in mats) / 2
        vtext_new = re.sub(r"^variable g_rmax equal .*$", f"variable g_rmax equal {rmax:.17e}*v_dfac",
                           mtext, flags=re.M)
        if "variable g_rmax" in mtext:
            mtext = vtext_new
    elif what == "reductant_density":
        red["density"] = red["density"] * value
        name = red["name"]
        mtext = sub_line(mtext, rf"^variable rho_{name} index .*$",
                         f"variable rho_{name} index {red['density']:g}")
    else:
        sys.exit(f"edit_case.py: unknown edit {what!r}")
    vtext = sub_line(vtext, r"^variable g_nfill equal .*$",
                     f"variable g_nfill equal {fill_count(case):.17e}")
    write_case(cpath, case, f"{what} {value:g}")
    open(mpath, "w").write(mtext)
    open(vpath, "w").write(vtext)
    print(f"{gen}: {what} = {value:g}")


if __name__ == "__main__":
    main()
