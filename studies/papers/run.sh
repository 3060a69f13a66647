#!/usr/bin/env bash
# Reduced-scale reproduction of the two papers' studies (issue 9; docs/studies.md discusses
# the results). Every run is on ONE core: `rca dem --threads 1`, LIGGGHTS serial.
#
#   gen       the base-case geometries (SCALE, DFAC) at tip 0.75 / 0.5 / 0.25 m and p_m,max
#             0.2 / 0.4 (edit_case.py)
#   gen_tm    the three-material case (TM_SCALE, TM_DFAC, feed-port radius TM_PORT m full
#             scale) and its six variants (edit_case.py)
#   base      paper 1 base case, rca dem (DEM_SEEDS) and LIGGGHTS (LIG_SEEDS), T_BASE s;
#             rca process both modes; rca sweep of sigma and Y_true on every base run
#   pm        p_m,max 0.2 and 0.4 (0.3 = base), rca dem (DEM_SEEDS) and LIGGGHTS (LIG_PM_SEEDS)
#   tip       tip height 0.25 and 0.5 m (0.75 = base), rca dem (DEM_SEEDS), LIGGGHTS
#             (LIG_TIP_SEEDS, default none)
#   tm        paper 2 three-material case, rca dem (TM_BASE_SEEDS) and LIGGGHTS (LIG_TM_SEEDS),
#             and its six variants, rca dem (TM_SEEDS), T_TM s
#   maps      reductant mass-fraction PNGs (maps.py) into docs/img/studies_*.png, and the
#             resistance time series of the seed-set-1 base runs (rca plot)
#   summary   summarise.py: the tables of docs/studies.md from results/
#
# usage: studies/papers/run.sh [STAGE...]     (default: gen gen_tm base pm tip tm maps summary)
# env:   RCA (target/release/rca), WORK (/tmp/rca_studies: dumps, ~0.8 GB), SCALE (12),
#        DFAC (1.5), T_BASE (40), FROM (20: start of the settled window, s), TM_SCALE (10),
#        TM_DFAC (2), TM_PORT (0.66), T_TM (20), TM_FROM (10), DEM_SEEDS ("1 2"), LIG_SEEDS ("1 2"),
#        LIG_PM_SEEDS ("1"), LIG_TIP_SEEDS (""), TM_SEEDS ("1"), TM_BASE_SEEDS ("1 2"),
#        LIG_TM_SEEDS ("1"), LIG_TM_VARIANT_SEEDS ("1": LIGGGHTS runs of the six variants)
# Seed set k is studies/cross_check/cases.py's (set 1 = the decks' own seeds); LIGGGHTS runs
# studies/cross_check/in.furnace_xc (in.furnace with the insertion seeds as -var overrides).
# Re-running a stage reruns its DEM runs (a run whose dir has a `done` file is kept unless
# FORCE=1).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
RCA="${RCA:-$ROOT/target/release/rca}"
WORK="${WORK:-/tmp/rca_studies}"
RES="$HERE/results"
IMG="$ROOT/docs/img"
LIG="$ROOT/liggghts_inputs/consume/liggghts_consume"
DECK="$ROOT/studies/cross_check/in.furnace_xc"
CASES="$ROOT/studies/cross_check/cases.py"
SCALE="${SCALE:-12}"; DFAC="${DFAC:-1.5}"; T_BASE="${T_BASE:-40}"; FROM="${FROM:-20}"
TM_SCALE="${TM_SCALE:-10}"; TM_DFAC="${TM_DFAC:-2}"; T_TM="${T_TM:-20}"; TM_FROM="${TM_FROM:-10}"; TM_PORT="${TM_PORT:-0.66}"
DEM_SEEDS="${DEM_SEEDS-1 2}"; LIG_SEEDS="${LIG_SEEDS-1 2}"; LIG_PM_SEEDS="${LIG_PM_SEEDS-1}"
LIG_TIP_SEEDS="${LIG_TIP_SEEDS-}"; TM_SEEDS="${TM_SEEDS-1}"; TM_BASE_SEEDS="${TM_BASE_SEEDS-1 2}"
LIG_TM_SEEDS="${LIG_TM_SEEDS-1}"; LIG_TM_VARIANT_SEEDS="${LIG_TM_VARIANT_SEEDS-1}"
FORCE="${FORCE:-0}"
TM_VARIANTS="${TM_VARIANTS-tm_xc0.1 tm_xc0.3 tm_size0.75 tm_size1.25 tm_rho0.5 tm_rho1.5}"
[ -x "$RCA" ] || { echo "no rca binary at $RCA (set RCA)" >&2; exit 1; }

STAGES=("$@")
[ ${#STAGES[@]} -eq 0 ] && STAGES=(gen gen_tm base pm tip tm maps summary)
want() { local s; for s in "${STAGES[@]}"; do [ "$s" = "$1" ] && return 0; done; return 1; }
mkdir -p "$WORK" "$RES"
TIMES="$RES/timings.csv"
[ -f "$TIMES" ] || echo "run,engine,seedset,sim_s,wall_s,steps,mean_particles,particles_end,particle_steps_per_s" > "$TIMES"

# record NAME ENGINE SEEDSET SIM_S WALL_S RUN_DIR GEN: one timings.csv row (replacing NAME's)
record() {
    local row
    row=$(python3 - "$@" <<'EOF'
import glob, sys, tomllib
name, engine, k, sim, wall, run, gen = sys.argv[1:]
dt = tomllib.load(open(f"{gen}/case.toml", "rb"))["dt"]
ns = []
for p in sorted(glob.glob(f"{run}/atoms_*.liggghts"), key=lambda p: int(p.split("_")[-1].split(".")[0])):
    with open(p) as f:
        for line in f:
            if line.startswith("ITEM: NUMBER OF ATOMS"):
                ns.append(int(next(f))); break
steps = round(float(sim) / dt)
mean = sum(ns) / len(ns)
print(f"{name},{engine},{k},{sim},{float(wall):.1f},{steps},{mean:.0f},{ns[-1]},{mean * steps / float(wall):.3g}")
EOF
)
    grep -v "^$1," "$TIMES" > "$TIMES.tmp" || true
    { cat "$TIMES.tmp"; echo "$row"; } > "$TIMES"; rm -f "$TIMES.tmp"
    echo "  $row"
}

# post NAME RUN_DIR: both conduction modes of every frame into results/NAME.csv
post() {
    "$RCA" process "$2" --pair electrode:base --pair electrode:symmetry --threads 1 --quiet \
        -o "$RES/$1.csv"
}

# dem_run NAME GEN SEEDSET T
dem_run() {
    local name=$1 gen=$2 k=$3 t=$4 out="$WORK/$1" seed t0 t1
    if [ "$FORCE" != 1 ] && [ -f "$out/done" ]; then echo "$name: kept"; return; fi
    seed=$(python3 "$CASES" seeds "$k" | awk '{print $6}')
    rm -rf "$out"
    echo "$name: rca dem $gen seed $seed, $t s ($(date +%T))"
    t0=$(date +%s.%N)
    "$RCA" dem "$gen" --out "$out" --time "$t" --dump-every 1 --seed "$seed" --threads 1 --quiet \
        > "$out.screen" 2>&1
    t1=$(date +%s.%N)
    record "$name" rca_dem "$k" "$t" "$(echo "$t1 - $t0" | bc)" "$out" "$gen"
    post "$name" "$out"
    touch "$out/done"
}

# lig_run NAME GEN SEEDSET T [MATERIALS_FILE] [-var pairs...]
lig_run() {
    local name=$1 gen=$2 k=$3 t=$4 out="$WORK/$1" mat pf f1 f2 pdd seed dem t0 t1; shift 4
    mat="$gen/materials.liggghts"
    if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then mat=$1; shift; fi
    if [ "$FORCE" != 1 ] && [ -f "$out/done" ]; then echo "$name: kept"; return; fi
    read -r pf f1 f2 pdd seed dem < <(python3 "$CASES" seeds "$k")
    rm -rf "$out"; mkdir -p "$out"
    sed "s/particledistribution\/discrete 1000003 /particledistribution\/discrete $pdd /" \
        "$mat" > "$out/materials.liggghts"
    grep -q "discrete $pdd " "$out/materials.liggghts"
    echo "$name: LIGGGHTS $gen seed set $k, $t s $* ($(date +%T))"
    t0=$(date +%s.%N)
    ( cd "$out" && stdbuf -o0 "$LIG" -in "$DECK" -var GEN "$gen" -var OUT . \
        -var MAT "$out/materials.liggghts" -var SEED_PF "$pf" -var SEED_F1 "$f1" \
        -var SEED_F2 "$f2" -var SEED "$seed" -var T_RUN "$t" -var DUMP_DT 1 "$@" \
        -log log.furnace > "$out.screen" 2>&1 ) || {
        echo "LIGGGHTS failed: $out.screen" >&2; tail -5 "$out.screen" >&2; return 1; }
    t1=$(date +%s.%N)
    cp "$gen/scene.toml" "$out/scene.toml"
    record "$name" liggghts "$k" "$t" "$(echo "$t1 - $t0" | bc)" "$out" "$gen"
    post "$name" "$out"
    touch "$out/done"
}

# sweep NAME: sigma and Y_true of the reductant on run NAME (both modes), summarised over
# the settled window into results/sweep_NAME.csv (the per-frame sweep stays in WORK)
sweep() {
    "$RCA" sweep "$WORK/$1" --pair electrode:base --pair electrode:symmetry --threads 1 --quiet \
        --set reductant.conductivity=2500,5000,7500,10000 \
        --set reductant.youngs_modulus=250e6,400e6,1e9,4e9,15e9 -o "$WORK/sweep_$1.csv"
    "$RCA" summary "$WORK/sweep_$1.csv" --from "$FROM" | grep -E "^parameter|resistance_full_ohm" \
        > "$RES/sweep_$1.csv"
}

G="$WORK/gen_base"
if want gen; then
    make -s -C "$ROOT/liggghts_inputs/consume" liggghts_consume
    for h in 0.75 0.5 0.25; do
        "$RCA" furnace --case base --scale "$SCALE" --diameter-factor "$DFAC" --tip-height "$h" \
            --out "${G}_tip$h" > /dev/null
    done
    rm -rf "$G"; cp -r "${G}_tip0.75" "$G"
    for pm in 0.2 0.4; do
        rm -rf "${G}_pm$pm"; cp -r "$G" "${G}_pm$pm"
        python3 "$HERE/edit_case.py" "${G}_pm$pm" pm_max "$pm"
    done
fi
if want gen_tm; then
    rm -rf "$WORK/gen_tm"
    "$RCA" furnace --case three_material --scale "$TM_SCALE" --diameter-factor "$TM_DFAC" \
        --feed-port-radius "$TM_PORT" --out "$WORK/gen_tm" > /dev/null
    for v in $TM_VARIANTS; do
        rm -rf "$WORK/gen_$v"; cp -r "$WORK/gen_tm" "$WORK/gen_$v"
        case $v in
            tm_xc*) python3 "$HERE/edit_case.py" "$WORK/gen_$v" xc "${v#tm_xc}" ;;
            tm_size*) python3 "$HERE/edit_case.py" "$WORK/gen_$v" reductant_size "${v#tm_size}" ;;
            tm_rho*) python3 "$HERE/edit_case.py" "$WORK/gen_$v" reductant_density "${v#tm_rho}" ;;
        esac
    done
fi

if want base; then
    for k in $DEM_SEEDS; do dem_run "base_dem_s$k" "$G" "$k" "$T_BASE"; sweep "base_dem_s$k"; done
    for k in $LIG_SEEDS; do lig_run "base_lig_s$k" "$G" "$k" "$T_BASE"; sweep "base_lig_s$k"; done
fi
if want pm; then
    for k in $DEM_SEEDS; do
        for pm in 0.2 0.4; do dem_run "pm${pm}_dem_s$k" "${G}_pm$pm" "$k" "$T_BASE"; done
    done
    for k in $LIG_PM_SEEDS; do
        for pm in 0.2 0.4; do lig_run "pm${pm}_lig_s$k" "$G" "$k" "$T_BASE" -var pm_max "$pm"; done
    done
fi
if want tip; then
    for k in $DEM_SEEDS; do
        for h in 0.5 0.25; do dem_run "tip${h}_dem_s$k" "${G}_tip$h" "$k" "$T_BASE"; done
    done
    for k in $LIG_TIP_SEEDS; do
        for h in 0.5 0.25; do lig_run "tip${h}_lig_s$k" "${G}_tip$h" "$k" "$T_BASE"; done
    done
fi
if want tm; then
    for k in $TM_BASE_SEEDS; do dem_run "tm_dem_s$k" "$WORK/gen_tm" "$k" "$T_TM"; done
    for k in $TM_SEEDS; do
        for v in $TM_VARIANTS; do dem_run "${v}_dem_s$k" "$WORK/gen_$v" "$k" "$T_TM"; done
    done
    for k in $LIG_TM_SEEDS; do lig_run "tm_lig_s$k" "$WORK/gen_tm" "$k" "$T_TM"; done
    for k in $LIG_TM_VARIANT_SEEDS; do
        for v in $TM_VARIANTS; do lig_run "${v}_lig_s$k" "$WORK/gen_$v" "$k" "$T_TM"; done
    done
fi
if want maps; then
    rm -f "$RES/zones.csv"
    for d in "$WORK"/*_s1; do
        [ -f "$d/done" ] || continue
        n=$(basename "$d")
        case $n in
            tm*) gen="$WORK/gen_${n%_dem_s1}"; gen=${gen%_lig_s1}; from=$TM_FROM ;;
            base*) gen="$G"; from=$FROM ;;
            pm*) gen="${G}_${n%%_*}"; from=$FROM ;;
            tip*) gen="${G}_${n%%_*}"; from=$FROM ;;
        esac
        [ "$n" = tm_dem_s1 ] || [ "$n" = tm_lig_s1 ] && gen="$WORK/gen_tm"
        python3 "$HERE/maps.py" "$d" "$gen" "$from" "$IMG/studies_$n.png" "$n" --csv "$RES/zones.csv"
    done
    for n in base_dem_s1 base_lig_s1; do
        [ -f "$RES/$n.csv" ] && "$RCA" plot "$RES/$n.csv" --from "$FROM" -o "$IMG/studies_${n}_resistance.png"
    done
fi
if want summary; then
    python3 "$HERE/summarise.py" "$RES" "$FROM" "$TM_FROM" "$RCA" > "$RES/tables.md"
    cat "$RES/tables.md"
fi
