#!/usr/bin/env bash
# Frozen-bed statistics: runs in.frozen_bed with ./liggghts_consume on NP ranks and
# checks it with check_frozen.py; then a negative control (the checker given rates
# 0.75x the true ones must FAIL, so the test can tell a wrong law from the right one).
#   run_frozen.sh OUTDIR NP ["MPIRUN command"] [twotips]
# "twotips" adds a second, smaller tip at the edge of the lattice ball, so that
# part of the bed is nearer to it: this tests the nearest-tip rule.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
OUT="$1"; NP="${2:-1}"; MPIRUN="${3:-mpirun --allow-run-as-root --oversubscribe}"; MODE="${4:-onetip}"

# the deck's defaults, passed explicitly so deck and checker cannot disagree
TX=0.0013 TY=-0.0021 TZ=0.0007 R=0.03 DT=1e-4 NEVERY=10 K=50
THRXN=0.45 THMELT=0.7 PCMAX=100 PMMAX=40 SEED=${SEED:-32452843}
VARS=(-var TX $TX -var TY $TY -var TZ $TZ -var R $R -var DT $DT -var NEVERY $NEVERY -var K $K
      -var THRXN $THRXN -var THMELT $THMELT -var PCMAX $PCMAX -var PMMAX $PMMAX -var SEED $SEED)

TIPARGS=(--tip $TX $TY $TZ $R)
if [ "$MODE" = twotips ]; then
    T2="0.12 0.01 -0.004 0.02"
    VARS+=(-var XTIPS "tip $T2")
    TIPARGS+=(--tip $T2)
fi
rm -rf "$OUT"; mkdir -p "$OUT/post"; OUT="$(cd "$OUT" && pwd)"
cp "$HERE/in.frozen_bed" "$OUT/"
launch=()
[ "$NP" -gt 1 ] && read -r -a launch <<<"$MPIRUN -np $NP"
( cd "$OUT" && stdbuf -o0 "${launch[@]}" "$HERE/liggghts_consume" -in in.frozen_bed -log log.frozen "${VARS[@]}" >screen.txt 2>&1 ) \
    || { echo "run_frozen: LIGGGHTS failed (np=$NP):"; tail -20 "$OUT/screen.txt"; exit 1; }
grep -E "MPI processor grid|^Loop time" "$OUT/screen.txt" | sed "s/^/run_frozen np=$NP: /"
NRUN=$((NEVERY*K))
ARGS=(--before "$OUT/post/frozen_0.dump" --after "$OUT/post/frozen_$NRUN.dump" --log "$OUT/log.frozen"
      "${TIPARGS[@]}" --theta-rxn $THRXN --theta-melt $THMELT --dt $DT --nevery $NEVERY --k $K
      --reductant 1 --ore 2 --fix-id burn)
python3 "$HERE/check_frozen.py" "${ARGS[@]}" --pc-max $PCMAX --pm-max $PMMAX --label "np=$NP, $MODE" | tee "$OUT/check.txt"
[ "${PIPESTATUS[0]}" -eq 0 ] || exit 1
# negative control
PCW=$(python3 -c "print($PCMAX*0.75)"); PMW=$(python3 -c "print($PMMAX*0.75)")
if python3 "$HERE/check_frozen.py" "${ARGS[@]}" --pc-max "$PCW" --pm-max "$PMW" --label "control" >"$OUT/control.txt"; then
    echo "run_frozen: negative control did NOT fail (checker too weak)"; exit 1
fi
echo "run_frozen np=$NP: negative control (rates x0.75) fails as it should: $(grep -c 'FAIL (' "$OUT/control.txt") cells out of 4 sigma"
