#!/usr/bin/env bash
# The tiny consuming furnace case, end to end: build the LIGGGHTS driver, generate the
# geometry, run LIGGGHTS (1 core, about 1.5 min here), post-process both conduction modes
# with rca, and check the physics (check_run.py exits 1 if a check fails).
#
# usage: liggghts_inputs/run_tiny.sh OUT_DIR [RCA_BINARY] [extra -var pairs for the deck...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:?usage: run_tiny.sh OUT_DIR [RCA_BINARY]}
rca=${2:-$here/../target/debug/rca}
shift $(( $# >= 2 ? 2 : 1 ))
mkdir -p "$out/run"
make -s -C "$here/consume" liggghts_consume rate_table
"$rca" furnace --case base --scale 12 --diameter-factor 1.5 --out "$out/gen"
start=$(date +%s)
# stdbuf: LIGGGHTS' error->one aborts without flushing stdout.
( cd "$out" && stdbuf -o0 "$here/consume/liggghts_consume" -in "$here/furnace/in.furnace" \
    -var GEN gen -var OUT run -var T_RUN 16 -var DUMP_DT 1 "$@" -log run/log.furnace > run/screen.txt 2>&1 ) || {
    echo "LIGGGHTS failed; last lines of $out/run/screen.txt:" >&2; tail -20 "$out/run/screen.txt" >&2; exit 1; }
echo "LIGGGHTS: $(( $(date +%s) - start )) s wall, $(grep -c . "$out/run/log.furnace") log lines"
cp "$out/gen/scene.toml" "$out/run/scene.toml"
"$rca" process "$out/run" --cathode electrode --anode base -o "$out/electrode_base.csv" --quiet
"$rca" process "$out/run" --cathode electrode --anode symmetry -o "$out/electrode_symmetry.csv" --quiet
python3 "$here/furnace/check_run.py" "$out/run" "$out/gen" "$out/electrode_base.csv" "$out/electrode_symmetry.csv"
