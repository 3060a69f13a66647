#!/usr/bin/env bash
# Deletion safety on a moving bed: pours and settles in.burn_bed, consumes it with
# fix consume/electrode on NP ranks (./liggghts_consume) and checks the result with
# check_safety.py (ids, counts, thermo vs dumps, region, contact history, runs on).
#   run_safety.sh OUTDIR NP ["MPIRUN command"] [EXE]
# EXE defaults to ./liggghts_consume (run_history_control.sh passes a broken build).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
OUT="$1"; NP="${2:-1}"; MPIRUN="${3:-mpirun --allow-run-as-root --oversubscribe}"
EXE="${4:-$HERE/liggghts_consume}"

NSETTLE=30000 NEVERY=100 NWIN=5 NBURN=3000 NAFTER=1000
TIPZ=0.02 AX=0.008 AY=0.0 RE=0.02 THRXN=0.45
VARS=(-var NSETTLE $NSETTLE -var NEVERY $NEVERY -var NWIN $NWIN -var NBURN $NBURN -var NAFTER $NAFTER
      -var TIPZ $TIPZ -var AX $AX -var AY $AY -var RE $RE -var THRXN $THRXN)
FINAL=$((NSETTLE + NEVERY - 2 + NWIN*NEVERY + NBURN + NAFTER))
TIPCZ=$(python3 -c "print($TIPZ + $RE)")

rm -rf "$OUT"; mkdir -p "$OUT/post"; OUT="$(cd "$OUT" && pwd)"
EXE="$(cd "$(dirname "$EXE")" && pwd)/$(basename "$EXE")"
cp "$HERE/in.burn_bed" "$OUT/"
python3 "$HERE/../small_bed/make_meshes.py" --outdir "$OUT" --tip-z $TIPZ --ax $AX --ay $AY --radius $RE >/dev/null
launch=()
[ "$NP" -gt 1 ] && read -r -a launch <<<"$MPIRUN -np $NP"
( cd "$OUT" && stdbuf -o0 "${launch[@]}" "$EXE" -in in.burn_bed -log log.burn "${VARS[@]}" >screen.txt 2>&1 ) \
    || { echo "run_safety: LIGGGHTS failed (np=$NP):"; tail -20 "$OUT/screen.txt"; exit 1; }
grep -E "MPI processor grid" "$OUT/screen.txt" | head -1 | sed "s/^/run_safety np=$NP: /"
python3 "$HERE/check_safety.py" --dir "$OUT" --tip $AX $AY $TIPCZ $RE --theta-rxn $THRXN --nevery $NEVERY \
    --final-step $FINAL --fix-id burn --ymin 0.0 --label "np=$NP" | tee "$OUT/check.txt"
exit "${PIPESTATUS[0]}"
