#!/usr/bin/env bash
# rca dem against LIGGGHTS 3.8 (Debian, with our consumption fix) on the same generator output
# (`rca furnace --case base --scale S --diameter-factor 1.5`): the furnace deck's schedule
# (prefill pour, choke feeding, consumption), T simulated seconds, dumps only at the start and
# the end. Engines: rca dem on 1 and 2 threads, LIGGGHTS on 1 and 2 MPI ranks. The runs of one
# scale alternate between the engines, REPS times, so that the machine's drift hits them alike.
#
# Each finished run appends one row to results.csv (engine, scale, rep, wall and user time,
# particles at the end, particle-steps); a rerun skips the rows already there, so the script
# resumes where it stopped. Then summarise.py prints the table of docs/dem.md.
#
# usage: benches/dem_speed.sh [summary]
# env:   SCALES ("12 6 4": about 1 000, 7 000 and 25 000 particles), T (3), REPS (2), DFAC (1.5),
#        ENGINES ("rca1 rca2 lig1 lig2"), RCA (target/release/rca), WORK (/tmp/rca_dem_speed),
#        RES (benches/dem_speed)
# needs: liggghts + libliggghts-dev + openmpi (docs/liggghts.md §A), python3, /usr/bin/time.
# Cost on this machine (2 cores): about 5 min per repetition at scales 12 and 6, 12 min at 4.
# Never run it beside a build or another benchmark.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
RCA="${RCA:-$ROOT/target/release/rca}"
WORK="${WORK:-/tmp/rca_dem_speed}"
RES="${RES:-$HERE/dem_speed}"
SCALES="${SCALES:-12 6 4}"
T="${T:-3}"
REPS="${REPS:-2}"
DFAC="${DFAC:-1.5}"
ENGINES="${ENGINES:-rca1 rca2 lig1 lig2}"
LIG="$ROOT/liggghts_inputs/consume/liggghts_consume"
DECK="$ROOT/liggghts_inputs/furnace/in.furnace"
CSV="$RES/results.csv"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

mkdir -p "$WORK" "$RES"
[ -f "$CSV" ] || echo "engine,ranks_or_threads,scale,diameter_factor,simulated_s,rep,wall_s,user_s,particles_end,particle_steps,commit" > "$CSV"

if [ "${1:-}" != summary ]; then
    [ -x "$RCA" ] || { echo "no rca binary at $RCA (cargo build --release -p rca)" >&2; exit 1; }
    make -s -C "$ROOT/liggghts_inputs/consume" liggghts_consume
    commit=$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)
    for s in $SCALES; do
        gen="$WORK/gen_s$s"
        [ -f "$gen/scene.toml" ] || "$RCA" furnace --case base --scale "$s" --diameter-factor "$DFAC" --out "$gen" >/dev/null
        for rep in $(seq 1 "$REPS"); do
            for eng in $ENGINES; do
                if awk -F, -v e="$eng" -v s="$s" -v r="$rep" -v t="$T" \
                    '$1 == e && $3 == s && $6 == r && $5 == t { f = 1 } END { exit !f }' "$CSV"; then
                    echo "scale $s rep $rep $eng: done before"; continue
                fi
                out="$WORK/s${s}_${eng}_r$rep"
                rm -rf "$out"; mkdir -p "$out"
                n=${eng: -1}
                case $eng in
                    rca*) cmd=("$RCA" dem "$gen" --out "$out" --time "$T" --dump-every "$T" --threads "$n" --quiet) ;;
                    lig*) cmd=(mpirun --oversubscribe -np "$n" "$LIG" -in "$DECK" -var GEN "$gen" -var OUT "$out"
                               -var T_RUN "$T" -var DUMP_DT "$T" -var THERMO_DT 0.05 -log "$out/log.furnace") ;;
                esac
                /usr/bin/time -f "%e %U" -o "$out/time.txt" "${cmd[@]}" > "$out/screen.txt" 2>&1 || {
                    echo "scale $s rep $rep $eng failed: $out/screen.txt" >&2; tail -5 "$out/screen.txt" >&2; exit 1; }
                read -r wall user < "$out/time.txt"
                last=$(ls "$out"/atoms_*.liggghts | sed 's/.*atoms_\([0-9]*\).liggghts/\1/' | sort -n | tail -1)
                np=$(sed -n 4p "$out/atoms_$last.liggghts")
                ps=$(python3 "$HERE/dem_speed/particle_steps.py" "$out/log.furnace")
                echo "$eng,$n,$s,$DFAC,$T,$rep,$wall,$user,$np,$ps,$commit" >> "$CSV"
                echo "scale $s rep $rep $eng: $wall s wall, $np particles at the end"
            done
        done
    done
fi
python3 "$HERE/dem_speed/summarise.py" "$CSV"
