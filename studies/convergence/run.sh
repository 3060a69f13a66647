#!/usr/bin/env bash
# The resolution ladder of issue 15: the paper-1 base case (`rca furnace --case base --scale S
# --diameter-factor DFAC`) at several scales, several seeds each, on rca dem and (at the
# smaller scales) LIGGGHTS; T simulated seconds with a dump every second; both conduction
# modes of every frame (`rca process --pair electrode:base --pair electrode:symmetry --long`).
#
# Per run (NAME = ENGINE_sSCALE_kSEEDSET_tT): runs/NAME.csv (the per-frame resistances,
# committed), runs/NAME.log.csv (the
# thermo rows: step, time, particles, consumed mass), then analyse.py appends its rows to
# results.csv (one per engine, run and mode) and steady.csv (how the window start was found).
# The dumps are deleted once processed. A run whose rows are in results.csv is skipped, so
# the script resumes where it stopped; run it again to go on. Runs of another T (longer runs
# for the larger scales, which take longer to reach their steady state) are rows of their own.
# An rca dem run writes a checkpoint every CHECKPOINT_S simulated seconds (`rca dem
# --checkpoint-every`); a run stopped in the middle (the session ended, the machine was needed)
# goes on from it when the script is run again (`--resume`: the same bytes as a run never
# stopped), so runs longer than a session (1/3: about 5 h on one core) finish over several.
# An rca dem run's wall_s is the loop time rca dem logs (the sessions' loops added, without the
# steps redone after a checkpoint; runs before checkpoints existed have the script's own
# end-to-end time, a few seconds more); LIGGGHTS runs have the script's end-to-end time.
#
# usage: studies/convergence/run.sh
# env:   LEVELS ("12 9 6 4 3"), DEM_SEEDS ("1 2 3"), LIG_LEVELS ("12 9"), LIG_SEEDS ("1 2"),
#        T (40), DFAC (1.5), THREADS (2: rca dem threads), RCA (target/release/rca),
#        WORK (/tmp/rca_convergence: one run's dumps at a time, up to ~1 GB at scale 3),
#        CHECKPOINT_S (2)
# Cost here per seed (rca dem on one thread, results.csv's wall_s): T = 80 s: 1/12 ≈ 1.3 min,
# 1/9 ≈ 4–6, 1/6 ≈ 15–17; T = 120 s: 1/4 ≈ 2.0–2.3 h, 1/3 ≈ 5 h (estimated from the
# particle-steps/s); LIGGGHTS (1 rank) at T = 80 s: ≈ 26–31 min at 1/12.
# Seed set k is studies/cross_check/cases.py's (set 1 = the decks' own seeds).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
RCA="${RCA:-$ROOT/target/release/rca}"
WORK="${WORK:-/tmp/rca_convergence}"
LEVELS="${LEVELS-12 9 6 4 3}"
DEM_SEEDS="${DEM_SEEDS-1 2 3}"
LIG_LEVELS="${LIG_LEVELS-12 9}"
LIG_SEEDS="${LIG_SEEDS-1 2}"
T="${T:-40}"
DFAC="${DFAC:-1.5}"
THREADS="${THREADS:-2}"
CHECKPOINT_S="${CHECKPOINT_S:-2}"
LIG="$ROOT/liggghts_inputs/consume/liggghts_consume"
DECK="$ROOT/studies/cross_check/in.furnace_xc"
CASES="$ROOT/studies/cross_check/cases.py"
RUNS="$HERE/runs"
[ -x "$RCA" ] || { echo "no rca binary at $RCA (cargo build --release -p rca)" >&2; exit 1; }
mkdir -p "$WORK" "$RUNS"

# done_before ENGINE SCALE SEEDSET: a row of results.csv for this run (and this T) exists
done_before() { [ -f "$HERE/results.csv" ] && grep -q "^$1,$2,$DFAC,[^,]*,$3,[^,]*,$T," "$HERE/results.csv"; }

# finish NAME ENGINE SCALE SEEDSET OUT GEN WALL THREADS
finish() {
    local name=$1 out=$5
    "$RCA" process "$out" --pair electrode:base --pair electrode:symmetry --long --threads "$THREADS" \
        --quiet -o "$RUNS/$name.csv"
    python3 "$HERE/thermo.py" "$out/log.furnace" > "$RUNS/$name.log.csv"
    python3 "$HERE/analyse.py" --rca "$RCA" --name "$name" --engine "$2" --scale "$3" --dfac "$DFAC" \
        --seed "$4" --gen "$6" --wall "$7" --threads "$8" --simulated "$T" --runs "$RUNS" --out "$HERE"
    rm -rf "$out"
}

# The runs, in a function called on the last line: bash has then read the whole file before
# the first run starts, so editing this script while a ladder runs (hours) cannot change what
# the running one does next.
main() {
    for s in $LEVELS; do
        gen="$WORK/gen_s$s"
        [ -f "$gen/scene.toml" ] || "$RCA" furnace --case base --scale "$s" --diameter-factor "$DFAC" --out "$gen" >/dev/null
        for k in $DEM_SEEDS; do
            name="rca_dem_s${s}_k${k}_t$T"
            if done_before rca_dem "$s" "$k"; then echo "$name: done before"; continue; fi
            seed=$(python3 "$CASES" seeds "$k" | awk '{print $6}')
            out="$WORK/$name"
            resume=()
            if [ -f "$out/dem_checkpoint.bin" ]; then
                resume=(--resume)
                echo "$name: rca dem, scale 1/$s, seed $seed, $T s, resumed from its checkpoint ($(date +%T))"
            else
                rm -rf "$out" "$WORK/$name.screen"
                echo "$name: rca dem, scale 1/$s, seed $seed, $T s ($(date +%T))"
            fi
            "$RCA" dem "$gen" --out "$out" --time "$T" --dump-every 1 --seed "$seed" --threads "$THREADS" --quiet \
                --checkpoint-every "$CHECKPOINT_S" ${resume[@]+"${resume[@]}"} >> "$WORK/$name.screen" 2>&1
            wall=$(sed -n 's/^Loop time of \([0-9.e+-]*\) .*/\1/p' "$out/log.furnace")
            finish "$name" rca_dem "$s" "$k" "$out" "$gen" "$wall" "$THREADS"
        done
    done

    for s in $LIG_LEVELS; do
        gen="$WORK/gen_s$s"
        [ -f "$gen/scene.toml" ] || "$RCA" furnace --case base --scale "$s" --diameter-factor "$DFAC" --out "$gen" >/dev/null
        make -s -C "$ROOT/liggghts_inputs/consume" liggghts_consume
        for k in $LIG_SEEDS; do
            name="liggghts_s${s}_k${k}_t$T"
            if done_before liggghts "$s" "$k"; then echo "$name: done before"; continue; fi
            read -r pf f1 f2 pdd seed _ < <(python3 "$CASES" seeds "$k")
            out="$WORK/$name"; rm -rf "$out"; mkdir -p "$out"
            sed "s/particledistribution\/discrete 1000003 /particledistribution\/discrete $pdd /" \
                "$gen/materials.liggghts" > "$out/materials.liggghts"
            echo "$name: LIGGGHTS, scale 1/$s, seed set $k, $T s ($(date +%T))"
            t0=$(date +%s.%N)
            ( cd "$out" && stdbuf -o0 "$LIG" -in "$DECK" -var GEN "$gen" -var OUT . \
                -var MAT "$out/materials.liggghts" -var SEED_PF "$pf" -var SEED_F1 "$f1" \
                -var SEED_F2 "$f2" -var SEED "$seed" -var T_RUN "$T" -var DUMP_DT 1 \
                -log log.furnace > "$WORK/$name.screen" 2>&1 ) || {
                echo "LIGGGHTS failed: $WORK/$name.screen" >&2; tail -5 "$WORK/$name.screen" >&2; exit 1; }
            t1=$(date +%s.%N)
            cp "$gen/scene.toml" "$out/scene.toml"
            finish "$name" liggghts "$s" "$k" "$out" "$gen" "$(echo "$t1 - $t0" | bc)" 1
        done
    done
}

main "$@"
exit
