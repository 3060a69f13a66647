#!/usr/bin/env bash
# A sweep against one `rca process` run per value, in the same run, on generated frames:
# `rca sweep` reads and parses each frame once and finds its contacts once; the N runs do all
# of it N times. Usage: benches/sweep.sh [FRAMES] [PARTICLES] [VALUES]. Numbers: docs/performance.md.
set -euo pipefail
cd "$(dirname "$0")/.."
frames=${1:-10}; particles=${2:-200000}; n=${3:-7}
cargo build --release --locked -p rca -p rca-bench >/dev/null 2>&1
work=$(mktemp -d)
target/release/rca-bench frames --particles "$particles" --frames "$frames" --out "$work/d" >/dev/null
values=$(python3 -c "print(','.join(str(2500 + k * 7500 / ($n - 1)) for k in range($n)))")
mat=$(grep -o '^\[materials\.[a-z_]*\]' "$work/d/scene.toml" | head -1 | sed 's/\[materials\.\(.*\)\]/\1/')
s=$(date +%s.%N)
target/release/rca sweep "$work/d" --cathode electrode --anode base --set "$mat.conductivity=$values" --quiet -o "$work/sweep.csv"
e=$(date +%s.%N)
t_sweep=$(echo "$e - $s" | bc)
s=$(date +%s.%N)
for v in ${values//,/ }; do
    sed "/^\[materials\.$mat\]/,/^\[/ s/^conductivity = .*/conductivity = $v/" "$work/d/scene.toml" > "$work/scene_$v.toml"
    target/release/rca process "$work/d" --scene "$work/scene_$v.toml" --cathode electrode --anode base --quiet > "$work/run_$v.csv"
done
e=$(date +%s.%N)
t_runs=$(echo "$e - $s" | bc)
# The same resistances either way.
python3 - "$work" "$mat" <<'PY'
import csv, glob, sys
work, mat = sys.argv[1], sys.argv[2]
sweep = {(r["timestep"], float(r["value"])): r["resistance_ohm"] for r in csv.DictReader(open(f"{work}/sweep.csv"))}
bad = 0
for f in glob.glob(f"{work}/run_*.csv"):
    v = float(f.rsplit("_", 1)[1][:-4])
    for r in csv.DictReader(open(f)):
        bad += sweep[(r["timestep"], v)] != r["resistance_ohm"]
print(f"resistances identical: {bad == 0} ({len(sweep)} values compared)")
PY
echo "frames=$frames particles=$particles values=$n: sweep $t_sweep s, $n runs $t_runs s, ratio $(echo "scale=2; $t_runs / $t_sweep" | bc)"
rm -rf "$work"
