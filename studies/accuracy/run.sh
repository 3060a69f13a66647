#!/usr/bin/env bash
# Regenerates docs/accuracy.md's tables: solver error against run time, input choices
# (pair dump vs positions, %g vs full precision, every k-th frame), and DEM choices
# (softened Young's modulus with and without the overlap correction, time step).
# usage: studies/accuracy/run.sh OUT_DIR        (about 40 min; the DEM part runs LIGGGHTS)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:?usage: studies/accuracy/run.sh OUT_DIR}
mkdir -p "$out"
cargo build --release --locked -q -p rca -p rca-bench --manifest-path "$root/Cargo.toml"
rca=$root/target/release/rca

echo "## Solver error against time"
"$root/target/release/rca-bench" solver --sizes 1000,10000,100000 --spreads 0,6,12 | tee "$out/solver.md"

echo "## Contacts from the pair dump vs recomputed from full-precision positions, every k-th frame"
make -s -C "$root/liggghts_inputs/consume" liggghts_consume
dense=$out/dense
mkdir -p "$dense/run"
"$rca" furnace --case base --scale 12 --diameter-factor 1.5 --out "$dense/gen"
( cd "$dense" && stdbuf -o0 "$root/liggghts_inputs/consume/liggghts_consume" -in "$root/liggghts_inputs/furnace/in.furnace" \
    -var GEN gen -var OUT run -var T_RUN 16 -var DUMP_DT 0.1 -log run/log.furnace > run/screen.txt )
cp "$dense/gen/scene.toml" "$dense/run/"
grep -v '^pair_' "$dense/gen/scene.toml" > "$dense/scene_positions.toml"
"$rca" process "$dense/run" --cathode electrode --anode base -o "$dense/base.csv" --quiet
"$rca" process "$dense/run" --scene "$dense/scene_positions.toml" --cathode electrode --anode base -o "$dense/base_positions.csv" --quiet
python3 - "$dense/base.csv" "$dense/base_positions.csv" <<'PY'
import csv, sys
a = list(csv.DictReader(open(sys.argv[1]))); b = list(csv.DictReader(open(sys.argv[2])))
fin = lambda r: r["resistance_ohm"] not in ("", "inf")
d = [abs(float(x["resistance_ohm"]) - float(y["resistance_ohm"])) / float(x["resistance_ohm"]) for x, y in zip(a, b) if fin(x) and fin(y)]
same = sum(x["connected"] == y["connected"] for x, y in zip(a, b))
print(f"{len(a)} frames; same connectivity in {same}; largest relative difference of R over {len(d)} connected frames: {max(d):.1e}")
PY
python3 "$root/studies/accuracy/window.py" "$dense/base.csv" --from 8 | tee "$out/window.md"

echo "## DEM choices (LIGGGHTS runs) and %g positions"
"$root/studies/dem_choice/run.sh"

echo "## Plots (from docs/accuracy.md and studies/dem_choice/tables.md; paste the new tables first)"
python3 -c "import matplotlib" 2>/dev/null || python3 -m pip install -q matplotlib
python3 "$root/studies/accuracy/plots.py" "$root"
