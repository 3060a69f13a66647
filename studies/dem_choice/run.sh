#!/usr/bin/env bash
# DEM-choice study for rca: how the DEM's softened Young's modulus and time step change the
# computed resistance, and how much of the softening the overlap correction
# (docs/model.md §2) removes.  Regenerates everything under studies/dem_choice/ and then
# prints the tables (summarise.py).
#
#   1. softening: E_sim = 5e6, 2e7, 8e7, 3.2e8 Pa, dt = 2e-5 s * (5e6/E_sim)^(1/2)
#      (same fraction of the Rayleigh time), all step counts scaled by 2e-5/dt so the
#      insertion batches, the settle time (1.0 s) and the dump interval (0.01 s) are the
#      same simulated times.  Real reductant modulus 400e6 Pa in scene.toml.
#   2. time step at E_sim = 5e6: dt = 4e-5, 2e-5 (= the 5e6 run of 1.), 1e-5 s.
#   3. input precision: fixtures/liggghts_small frame 50000, positions and radii
#      rounded to 6 significant digits (%g), contacts recomputed from positions.
#   4. realisation noise: every case of 1. and 2. again with dt multiplied by 1.001, 1.002,
#      1.003 (same seeds and step counts); a chaotic pour turns this into a different
#      packing, so these give the run-to-run scatter of R that a single pour has.
#   5. one packing softened: the last frame of the E_sim = 3.2e8 run, at rest, re-settled
#      for 0.5 s at each E_sim (in.restiffen), so every E_sim starts from the same bed.
#
# The deck in.small_bed here is liggghts_inputs/small_bed/in.small_bed with YM, DT and
# INSEVERY as -var overrides; everything else (seeds, insertion, geometry) is unchanged.
# With the defaults it reproduces fixtures/liggghts_small byte for byte (checked below).
#
# Usage: studies/dem_choice/run.sh [--post-only | --keep]
#   --post-only  skip the LIGGGHTS runs, redo the rca post-processing and the tables
#   --keep       skip only the LIGGGHTS runs whose output (time.txt) is already there
# Environment: RCA (default target/release/rca, else target/debug/rca), NP (default 800).
# Needs: liggghts (Debian LIGGGHTS-PUBLIC 3.8.0), python3, /usr/bin/time.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
DECK="$HERE/in.small_bed"
MESHES="$ROOT/liggghts_inputs/small_bed/make_meshes.py"
FIX="$ROOT/fixtures/liggghts_small"
RUNS="$HERE/runs"
NP="${NP:-800}"
if [ -z "${RCA:-}" ]; then
    RCA="$ROOT/target/release/rca"
    [ -x "$RCA" ] || RCA="$ROOT/target/debug/rca"
fi
[ -x "$RCA" ] || { echo "no rca binary ($RCA)" >&2; exit 1; }

POST_ONLY=0 KEEP=0
case "${1:-}" in
    --post-only) POST_ONLY=1 ;;
    --keep) KEEP=1 ;;
    "") ;;
    *) echo "usage: $0 [--post-only | --keep]" >&2; exit 2 ;;
esac

# geometry of fixtures/liggghts_small
AX=0.008 AY=0.0 TIPZ=0.04 RE=0.02 RCONT=0.06 SEG=48 RINGS=12
E_TRUE=400e6

# name E_sim dt (the step counts come from this dt)
BASE=(
    "E5e6   5e6   2e-5"
    "E2e7   2e7   1e-5"
    "E8e7   8e7   5e-6"
    "E3.2e8 3.2e8 2.5e-6"
    "dt4e-5 5e6   4e-5"
    "dt1e-5 5e6   1e-5"
)
# realisations: name_rK runs with dt * (1 + K/1000), K = 1..3
NREAL=3

steps() { # dt base_steps_at_2e-5 -> integer steps for the same simulated time
    python3 - "$1" "$2" <<'EOF'
import sys
dt, n = float(sys.argv[1]), int(sys.argv[2])
s = n * 2e-5 / dt
assert abs(s - round(s)) < 1e-9, (dt, n, s)
print(int(round(s)))
EOF
}

write_scenes() { # dir E_sim dt
    local d=$1 e=$2 dt=$3
    # (a) corrected: reductant real 400 MPa, surfaces at their DEM modulus (as the fixture)
    cat >"$d/scene.toml" <<EOF
# studies/dem_choice (deck studies/dem_choice/in.small_bed, YM = $e, DT = $dt)
[dump]
dt = $dt
atoms = ["atoms_*.liggghts"]
pair_contacts = ["pairs.local"]
pair_keywords = ["pos", "id", "force", "contactArea", "delta"]
wall_contacts = ["walls.local"]
wall_keywords = ["pos", "id", "force", "contactArea", "delta"]

[simulation]
youngs_modulus = $e
poisson_ratio = 0.25

[materials.reductant]
types = [1]
conductivity = 5000.0
youngs_modulus = $E_TRUE
poisson_ratio = 0.25

[materials.ore]
types = [2]

[surfaces.electrode]
electrode = { axis = [$AX, $AY], tip_z = $TIPZ, radius = $RE }
mesh = 1

[surfaces.base]
plane = { point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }
mesh = 0
EOF
    # (b) uncorrected: no real modulus for the reductant, so every factor is 1
    grep -v "^youngs_modulus = $E_TRUE\$" "$d/scene.toml" >"$d/scene_nocorr.toml"
    # (c) corrected, and the two surfaces also get a fixed real modulus (400 MPa), so the
    #     "true" system is the same for every E_sim (in (a) a surface's real modulus is
    #     its DEM modulus, which changes with E_sim)
    python3 - "$d/scene.toml" "$d/scene_walls.toml" "$E_TRUE" <<'EOF'
import sys
src, dst, e = sys.argv[1:]
out = []
for line in open(src):
    out.append(line)
    if line.startswith("mesh = "):
        out.append("youngs_modulus = %s\n" % e)
open(dst, "w").write("".join(out))
EOF
    grep -q "^youngs_modulus = $E_TRUE\$" "$d/scene.toml"
    if grep -q "^youngs_modulus = $E_TRUE\$" "$d/scene_nocorr.toml"; then
        echo "scene_nocorr.toml still has the real modulus" >&2; exit 1
    fi
}

run_rca() { # dir
    local d=$1
    "$RCA" process "$d" --cathode electrode --anode base -q -o "$d/r_corr.csv"
    "$RCA" process "$d" --cathode electrode --anode base -q --scene "$d/scene_nocorr.toml" -o "$d/r_nocorr.csv"
    "$RCA" process "$d" --cathode electrode --anode base -q --scene "$d/scene_walls.toml" -o "$d/r_walls.csv"
}

skip_dem() { # dir: true if this DEM run is not to be (re)done
    [ "$POST_ONLY" = 1 ] && return 0
    [ "$KEEP" = 1 ] && [ -s "$1/time.txt" ] && [ -s "$1/meta.txt" ] && return 0
    return 1
}

run_case() { # name E dt_nominal [dt_factor]
    local name=$1 e=$2 dtn=$3 fac=${4:-1}
    local nsettle insevery every dt d="$RUNS/$1"
    nsettle=$(steps "$dtn" 50000)
    insevery=$(steps "$dtn" 5000)
    every=$(steps "$dtn" 500)
    dt=$(python3 -c "print('%.12g' % ($dtn * $fac))")
    if ! skip_dem "$d"; then
        rm -rf "$d"
        mkdir -p "$d/post"
        cp "$DECK" "$d/in.small_bed"
        (
            cd "$d"
            python3 "$MESHES" --outdir . --ax "$AX" --ay "$AY" --tip-z "$TIPZ" --radius "$RE" \
                --segments "$SEG" --rings "$RINGS" >/dev/null
            echo "== $name: E = $e Pa, dt = $dt s, NSETTLE = $nsettle, INSEVERY = $insevery, DUMPEVERY = $every, NP = $NP" >&2
            /usr/bin/time -f "%e %U %S" -o time.txt \
                stdbuf -o0 liggghts -in in.small_bed -log log.small_bed \
                -var NP "$NP" -var NSETTLE "$nsettle" -var DUMPEVERY "$every" -var NFRAMES 3 \
                -var ATOMFILE 'atoms_*.liggghts' -var RCONT "$RCONT" \
                -var AX "$AX" -var AY "$AY" -var TIPZ "$TIPZ" -var RE "$RE" \
                -var YM "$e" -var DT "$dt" -var INSEVERY "$insevery" >screen.txt 2>&1 \
                || { echo "liggghts failed for $name:" >&2; tail -20 screen.txt >&2; exit 1; }
            mv post/* . && rmdir post
            echo "   wall/user/sys s: $(cat time.txt)" >&2
        )
        printf 'name=%s\nE_sim=%s\ndt=%s\nnsettle=%s\ninsevery=%s\ndumpevery=%s\nnp=%s\n' \
            "$name" "$e" "$dt" "$nsettle" "$insevery" "$every" "$NP" >"$d/meta.txt"
    fi
    write_scenes "$d" "$e" "$dt"
    run_rca "$d"
}

mkdir -p "$RUNS"
for c in "${BASE[@]}"; do
    # shellcheck disable=SC2086
    run_case $c
done
for c in "${BASE[@]}"; do
    for k in $(seq 1 $NREAL); do
        # shellcheck disable=SC2086
        set -- $c
        run_case "${1}_r$k" "$2" "$3" "$(python3 -c "print(1 + $k / 1000)")"
    done
done

# 5. one packing (last frame of E3.2e8, at rest, no friction history) re-settled at each E
SRC="$RUNS/E3.2e8/atoms_408000.liggghts"
for c in "${BASE[@]:0:4}"; do
    # shellcheck disable=SC2086
    set -- $c
    name="soften_$1" e=$2 dt=$3 d="$RUNS/soften_$1"
    nrelax=$(steps "$dt" 25000)   # 0.5 s
    every=$(steps "$dt" 500)      # 0.01 s
    if ! skip_dem "$d"; then
        rm -rf "$d"
        mkdir -p "$d/post"
        cp "$HERE/in.restiffen" "$RUNS/E3.2e8/floor.stl" "$RUNS/E3.2e8/electrode.stl" "$d/"
        python3 - "$SRC" "$d/bed.data" <<'EOF'
# LIGGGHTS data file (atom_style granular: id type diameter density x y z) from one frame
import sys
src, dst = sys.argv[1:]
L = open(src).read().split("\n")
n = int(L[3])
box = [L[5 + k].split() for k in range(3)]
ix = {c: k for k, c in enumerate(L[8].split()[2:])}
rho = {1: 900.0, 2: 1800.0}
out = ["LIGGGHTS data file from %s (timestep %s), at rest" % (src, L[1].strip()), "",
       "%d atoms" % n, "2 atom types", ""]
for (lo, hi), a in zip(box, "xyz"):
    out.append("%s %s %slo %shi" % (lo, hi, a, a))
out += ["", "Atoms", ""]
for r in L[9:9 + n]:
    f = r.split()
    t = int(f[ix["type"]])
    out.append("%s %d %.17g %.17g %s %s %s" % (f[ix["id"]], t, 2 * float(f[ix["radius"]]), rho[t],
                                             f[ix["x"]], f[ix["y"]], f[ix["z"]]))
open(dst, "w").write("\n".join(out) + "\n")
EOF
        (
            cd "$d"
            echo "== $name: E = $e Pa, dt = $dt s, NRELAX = $nrelax, DUMPEVERY = $every" >&2
            /usr/bin/time -f "%e %U %S" -o time.txt \
                stdbuf -o0 liggghts -in in.restiffen -log log.small_bed \
                -var YM "$e" -var DT "$dt" -var NRELAX "$nrelax" -var DUMPEVERY "$every" \
                -var RCONT "$RCONT" >screen.txt 2>&1 \
                || { echo "liggghts failed for $name:" >&2; tail -20 screen.txt >&2; exit 1; }
            mv post/* . && rmdir post
            echo "   wall/user/sys s: $(cat time.txt)" >&2
        )
        printf 'name=%s\nE_sim=%s\ndt=%s\nnsettle=%s\ninsevery=0\ndumpevery=%s\nnp=%s\n' \
            "$name" "$e" "$dt" "$nrelax" "$every" "$NP" >"$d/meta.txt"
    fi
    write_scenes "$d" "$e" "$dt"
    run_rca "$d"
done

# The default deck must reproduce the committed fixture (same deck apart from -var).
if [ "$NP" = 800 ]; then
    for f in atoms_50000.liggghts atoms_50500.liggghts atoms_51000.liggghts pairs.local walls.local; do
        cmp -s "$FIX/$f" "$RUNS/E5e6/$f" && echo "E5e6/$f == fixtures/liggghts_small/$f" \
            || echo "WARNING: E5e6/$f differs from fixtures/liggghts_small/$f" >&2
    done
fi

# 3. input precision (no new DEM run): the committed fixture (E_sim = 5e6) and, as the
#    stiff case where overlaps are 16x smaller, the first frame of the E_sim = 3.2e8 run
precision() { # outdir srcdir frame
    local P=$1 src=$2 fr=$3
    rm -rf "$P"
    mkdir -p "$P"
    cp "$src/atoms_$fr.liggghts" "$src/pairs.local" "$src/walls.local" "$P/"
    python3 - "$P/atoms_$fr.liggghts" "$P/atoms_${fr}_g6.liggghts" <<'EOF'
# copy of the dump with x y z radius written as LIGGGHTS' default %g (6 significant digits);
# every other column and line is copied unchanged
import sys
src, dst = sys.argv[1:]
lines = open(src).read().split("\n")
i = 0
while i < len(lines):
    if lines[i].startswith("ITEM: NUMBER OF ATOMS"):
        natoms = int(lines[i + 1])
    if lines[i].startswith("ITEM: ATOMS"):
        cols = {c: k for k, c in enumerate(lines[i].split()[2:])}
        for k in range(i + 1, i + 1 + natoms):
            f = lines[k].split()
            for c in ("x", "y", "z", "radius"):
                f[cols[c]] = "%g" % float(f[cols[c]])
            lines[k] = " ".join(f) + " "
        i += natoms
    i += 1
open(dst, "w").write("\n".join(lines))
EOF
    sed "s/atoms_\*\.liggghts/atoms_$fr.liggghts/" "$src/scene.toml" >"$P/scene_pairs.toml"
    grep -v -e '^pair_contacts' -e '^pair_keywords' "$P/scene_pairs.toml" >"$P/scene_full.toml"
    sed "s/atoms_$fr\.liggghts/atoms_${fr}_g6.liggghts/" "$P/scene_full.toml" >"$P/scene_g6.toml"
    for v in pairs full g6; do
        : >"$P/time_$v.txt"
        for rep in 1 2 3 4 5 6 7; do
            t0=$(date +%s.%N)
            "$RCA" process "$P" --cathode electrode --anode base -q --timings --threads 1 \
                --scene "$P/scene_$v.toml" -o "$P/r_${v}_$rep.csv"
            t1=$(date +%s.%N)
            python3 -c "print('%.6f' % ($t1 - $t0))" >>"$P/time_$v.txt"
        done
    done
}
rm -rf "$HERE/precision"
precision "$HERE/precision/fixture" "$FIX" 50000
precision "$HERE/precision/E3.2e8" "$RUNS/E3.2e8" 400000

python3 "$HERE/summarise.py" "$HERE" | tee "$HERE/tables.md"
