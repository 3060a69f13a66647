#!/usr/bin/env bash
# Regenerate the LIGGGHTS fixtures fixtures/liggghts_small and fixtures/liggghts_tiny
# from scratch: STL meshes (make_meshes.py), LIGGGHTS runs (in.small_bed), output
# moved into place, scene.toml written from the same parameters.
#
# Needs the Debian LIGGGHTS package (LIGGGHTS-PUBLIC 3.8.0):
#   apt-get update && apt-get install -y --no-install-recommends liggghts liggghts-doc libliggghts-dev mpi-default-dev
#
# Usage: liggghts_inputs/small_bed/run.sh [small|tiny|vtk|restart ...]   (default: small and tiny)
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
DECK="$HERE/in.small_bed"
MESHES="$HERE/make_meshes.py"

if ! command -v liggghts >/dev/null 2>&1; then
    echo "liggghts not found; install it with:" >&2
    echo "  apt-get update && apt-get install -y --no-install-recommends liggghts liggghts-doc libliggghts-dev mpi-default-dev" >&2
    exit 1
fi

WORK="$(mktemp -d /tmp/rca_liggghts.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT

write_scene() { # dest ax ay tipz re atoms_glob
    cat >"$1/scene.toml" <<EOF
# LIGGGHTS fixture written by liggghts_inputs/small_bed/run.sh (deck in.small_bed).
# Type 1 = reductant (coke, r = 5 mm, 900 kg/m^3), type 2 = ore (r = 6 mm, 1800 kg/m^3).
# Mesh 0 = floor.stl (plane z = 0), mesh 1 = electrode.stl (cylinder + hemispherical tip).
# The container side wall is a primitive zcylinder and is not in walls.local.
[dump]
dt = 2e-5
atoms = ["$6"]
pair_contacts = ["pairs.local"]
pair_keywords = ["pos", "id", "force", "contactArea", "delta"]
wall_contacts = ["walls.local"]
wall_keywords = ["pos", "id", "force", "contactArea", "delta"]

[simulation]
youngs_modulus = 5e6
poisson_ratio = 0.25

[materials.reductant]
types = [1]
conductivity = 5000.0
youngs_modulus = 400e6
poisson_ratio = 0.25

[materials.ore]
types = [2]

[surfaces.electrode]
electrode = { axis = [$2, $3], tip_z = $4, radius = $5 }
mesh = 1

[surfaces.base]
plane = { point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }
mesh = 0
EOF
}

# run_case NAME NP NSETTLE DUMPEVERY NFRAMES ATOMFILE RCONT AX AY TIPZ RE SEGMENTS RINGS [VTK]
#          [RESTART_EVERY RESTART_FROM RESTART_STEPS]
run_case() {
    local name=$1 np=$2 nsettle=$3 every=$4 nframes=$5 atomfile=$6 rcont=$7
    local ax=$8 ay=$9 tipz=${10} re=${11} seg=${12} rings=${13} vtk=${14:-0}
    local restart=${15:-0} restart_from=${16:-0} restart_steps=${17:-0}
    local dir="$WORK/$name" dest="$ROOT/fixtures/liggghts_$name"
    mkdir -p "$dir/post"
    cp "$DECK" "$dir/in.small_bed"
    (
        cd "$dir"
        set -x
        python3 "$MESHES" --outdir . --ax "$ax" --ay "$ay" --tip-z "$tipz" --radius "$re" \
            --segments "$seg" --rings "$rings"
        { set +x; } 2>/dev/null
        local t0 t1
        t0=$(date +%s.%N)
        set -x
        stdbuf -o0 liggghts -in in.small_bed -log log.small_bed \
            -var NP "$np" -var NSETTLE "$nsettle" -var DUMPEVERY "$every" -var NFRAMES "$nframes" \
            -var ATOMFILE "$atomfile" -var RCONT "$rcont" \
            -var AX "$ax" -var AY "$ay" -var TIPZ "$tipz" -var RE "$re" -var VTK "$vtk" \
            -var RESTART "$restart" >screen.txt 2>&1
        { set +x; } 2>/dev/null
        if [ "$restart" -gt 0 ]; then
            # The restarted run, appending to the same dumps (and its frames alone in run2/).
            mkdir -p post/run2
            set -x
            stdbuf -o0 liggghts -in "$HERE/in.restart" -log log.restart \
                -var RESTARTFILE "post/restart.$restart_from" -var NRUN "$restart_steps" \
                -var DUMPEVERY "$every" -var ATOMFILE "$atomfile" -var RCONT "$rcont" >>screen.txt 2>&1
            { set +x; } 2>/dev/null
            rm -f post/restart.*
            mv log.restart post/
        fi
        t1=$(date +%s.%N)
        echo "$name: liggghts wall time $(python3 -c "print('%.1f s' % ($t1 - $t0))")"
    ) || { echo "liggghts failed for $name; last lines of screen output:" >&2; tail -20 "$dir/screen.txt" >&2; exit 1; }
    rm -rf "$dest"
    mkdir -p "$dest"
    mv "$dir"/post/* "$dest/"
    mv "$dir/log.small_bed" "$dir/floor.stl" "$dir/electrode.stl" "$dest/"
    write_scene "$dest" "$ax" "$ay" "$tipz" "$re" "$atomfile"
    [ -d "$dest/run2" ] && cp "$dest/scene.toml" "$dest/run2/"
    python3 "$HERE/analyze.py" "$dest" --ax "$ax" --ay "$ay" --tip-z "$tipz" --radius "$re"
}

cases=("$@")
[ ${#cases[@]} -eq 0 ] && cases=(small tiny)
for c in "${cases[@]}"; do
    case "$c" in
        # 800 particles, 3 frames (one file per frame), 48 x 12 electrode mesh
        small) run_case small 800 50000 500 3 'atoms_*.liggghts' 0.06 0.008 0.0 0.04 0.02 48 12 ;;
        # 200 particles, 2 frames in one multi-frame file, smaller container and
        # electrode (so the thin bed still touches it), coarser 32 x 8 electrode mesh
        tiny) run_case tiny 200 50000 500 2 'atoms.liggghts' 0.045 0.005 0.0 0.02 0.015 32 8 ;;
        # the tiny bed, one text file per frame, and the same frames in every VTK format
        # LIGGGHTS writes (-var VTK 1)
        vtk) run_case vtk 200 50000 500 2 'atoms_*.liggghts' 0.045 0.005 0.0 0.02 0.015 32 8 1 ;;
        # the tiny bed, 4 frames (50000..51500) and a restart file every 1000 steps; then a run
        # restarted from 51000 for 1000 steps appends 51000..52000 to the same files
        restart) run_case restart 200 50000 500 4 'atoms.liggghts' 0.045 0.005 0.0 0.02 0.015 32 8 0 1000 51000 1000 ;;
        *) echo "unknown case $c (small|tiny|vtk|restart)" >&2; exit 2 ;;
    esac
done
du -b "$ROOT"/fixtures/liggghts_* | tail -n +1
