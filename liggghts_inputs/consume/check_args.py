#!/usr/bin/env python3
"""Argument validation of fix consume/electrode: each bad fix line must stop
LIGGGHTS with the expected error message; a good one must run. Also checks that
the stock /usr/bin/liggghts does not know the style (so the driver is what adds
it) and that the fix refuses to run next to fix multisphere. Python 3 stdlib only.

    check_args.py ./liggghts_consume [/usr/bin/liggghts]
"""
import os
import subprocess
import sys
import tempfile

HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 3 box
region rr sphere 0 0 0 0.05 units box
fix m1 all property/global youngsModulus peratomtype 5.e6 5.e6 5.e6
fix m2 all property/global poissonsRatio peratomtype 0.25 0.25 0.25
fix m3 all property/global coefficientRestitution peratomtypepair 3 0.4 0.4 0.4 0.4 0.4 0.4 0.4 0.4 0.4
fix m4 all property/global coefficientFriction peratomtypepair 3 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-4
create_atoms 1 single 0.01 0 0 units box
create_atoms 2 single -0.01 0 0 units box
set group all diameter 0.005
set group all density 1000
"""
LAW = "theta_rxn 0.45 theta_melt 0.7 pc_max 0.3 pm_max 0.3"
GOOD = "fix c all consume/electrode 10 seed 15485863 tip 0 0 0 0.02 " + LAW + " reductant 1 ore 2"

CASES = [
    # (name, fix line, expected substring of the error; None = must run)
    ("good", GOOD + " region rr verbose yes", None),
    ("two tips, several types", "fix c all consume/electrode 10 seed 15485863 tip 0 0 0 0.02 tip 0.05 0 0 0.01 "
     + LAW + " reductant 1 3 ore 2", None),
    ("too few args", "fix c all consume/electrode 10", "not enough arguments"),
    ("N = 0", GOOD.replace("electrode 10", "electrode 0"), "N (action interval in steps) must be > 0"),
    ("N not an integer", GOOD.replace("electrode 10", "electrode 1.5"), "N (action interval in steps) expects an integer"),
    ("no seed keyword", GOOD.replace("seed 15485863", "sd 15485863"), "expected keyword 'seed'"),
    ("seed not prime", GOOD.replace("15485863", "1234567"), "prime number"),
    ("seed not a number", GOOD.replace("15485863", "abc"), "SEED must be a positive integer"),
    ("no tip", GOOD.replace("tip 0 0 0 0.02 ", ""), "at least one 'tip cx cy cz R' is required"),
    ("tip R <= 0", GOOD.replace("tip 0 0 0 0.02", "tip 0 0 0 0"), "tip radius R must be > 0"),
    ("tip value not numeric", GOOD.replace("tip 0 0 0 0.02", "tip 0 x 0 0.02"), "tip cy expects a finite number"),
    ("tip too short", "fix c all consume/electrode 10 seed 15485863 tip 0 0", "'tip' needs 4 values"),
    ("theta_melt < theta_rxn", GOOD.replace("theta_melt 0.7", "theta_melt 0.3"), "need 0 < theta_rxn <= theta_melt < 1"),
    ("theta_melt = 1", GOOD.replace("theta_melt 0.7", "theta_melt 1"), "need 0 < theta_rxn <= theta_melt < 1"),
    ("pc_max < 0", GOOD.replace("pc_max 0.3", "pc_max -1"), "pc_max must be a finite rate >= 0"),
    ("pm_max missing", GOOD.replace("pm_max 0.3 ", ""), "missing 'pm_max V'"),
    ("keyword twice", GOOD + " pc_max 0.5", "'pc_max' given twice"),
    ("type out of range", GOOD.replace("ore 2", "ore 4"), "ore type 4 out of range 1..3"),
    ("type in both lists", GOOD.replace("ore 2", "ore 1"), "type 1 listed twice"),
    ("reductant without types", GOOD.replace("reductant 1 ore 2", "reductant ore 2"), "'reductant' needs at least one atom type"),
    ("ore missing", GOOD.replace(" ore 2", ""), "missing 'ore T [T ...]'"),
    ("unknown region", GOOD + " region nowhere", "region ID 'nowhere' does not exist"),
    ("verbose bad", GOOD + " verbose maybe", "'verbose' expects yes or no"),
    ("unknown keyword", GOOD + " colour red", "unknown keyword 'colour'"),
]


def run(exe, deck_text, tmp, name):
    path = os.path.join(tmp, "in." + name.replace(" ", "_").replace(",", "").replace("=", "eq").replace("<", "lt"))
    with open(path, "w") as f:
        f.write(deck_text)
    # errors="replace": LIGGGHTS 3.8's Error::all sometimes prints a line of garbage bytes
    # (also for stock errors) after the message
    out = subprocess.run(["stdbuf", "-o0", exe, "-in", path, "-log", "none"], capture_output=True, cwd=tmp)
    return out.returncode, (out.stdout + out.stderr).decode("utf-8", errors="replace")


def main():
    exe = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "./liggghts_consume")
    stock = sys.argv[2] if len(sys.argv) > 2 else "/usr/bin/liggghts"
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, line, want in CASES:
            rc, text = run(exe, HEAD + line + "\nrun 20\n", tmp, name)
            err = [l for l in text.splitlines() if "ERROR" in l]
            if want is None:
                ok = rc == 0 and not err
                shown = "runs"
            else:
                ok = rc != 0 and any(want in l for l in err)
                shown = err[0].strip() if err else "(no ERROR line, exit %d)" % rc
            print("  %-26s %s  %s" % (name, "ok  " if ok else "FAIL", shown[:150]))
            if not ok:
                failures.append("%s: expected %r, got exit %d: %s" % (name, want or "a clean run", rc, shown))
        # multisphere present
        ms = HEAD + "fix ms all multisphere\n" + GOOD + "\nrun 1\n"
        rc, text = run(exe, ms, tmp, "multisphere")
        err = [l for l in text.splitlines() if "ERROR" in l]
        ok = rc != 0 and any("fix multisphere is not supported" in l for l in err)
        print("  %-26s %s  %s" % ("with fix multisphere", "ok  " if ok else "FAIL", err[0].strip()[:150] if err else "(no ERROR)"))
        if not ok:
            failures.append("fix multisphere not refused: " + (err[0] if err else text[-300:]))
        # stock liggghts does not know the style
        if os.path.exists(stock):
            rc, text = run(stock, HEAD + GOOD + "\n", tmp, "stock")
            ok = rc != 0 and 'Invalid fix style' in text
            print("  %-26s %s  %s" % ("stock liggghts", "ok  " if ok else "FAIL",
                                      ([l for l in text.splitlines() if "ERROR" in l] or ["?"])[0].strip()))
            if not ok:
                failures.append("stock liggghts accepted consume/electrode?")
    if failures:
        print("check_args: FAIL")
        for f in failures:
            print("  - " + f)
        return 1
    print("check_args: PASS (%d cases)" % (len(CASES) + 2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
