#!/usr/bin/env bash
# Byte-identity of the driver: runs the stock deck liggghts_inputs/small_bed/in.small_bed
# (small -var NP) with /usr/bin/liggghts and with ./liggghts_consume, on 1 rank and
# (with MPIRUN set) on 2 ranks, and compares every dump file with cmp.
#   check_identity.sh OUTDIR
# Env: LIGGGHTS (default /usr/bin/liggghts), MPIRUN (default mpirun --allow-run-as-root --oversubscribe)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
OUT="${1:-$HERE/run/identity}"
LIGGGHTS="${LIGGGHTS:-/usr/bin/liggghts}"
MPIRUN="${MPIRUN:-mpirun --allow-run-as-root --oversubscribe}"
DECK="$HERE/../small_bed/in.small_bed"
VARS=(-var NP 150 -var NSETTLE 20000 -var DUMPEVERY 500 -var NFRAMES 3)

rm -rf "$OUT"; mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
python3 "$HERE/../small_bed/make_meshes.py" --outdir "$OUT" >/dev/null

run_one() { # name np exe
    local d="$OUT/$1" np=$2 exe=$3
    mkdir -p "$d/post"
    cp "$OUT/floor.stl" "$OUT/electrode.stl" "$DECK" "$d/"
    local launch=()
    [ "$np" -gt 1 ] && read -r -a launch <<<"$MPIRUN -np $np"
    ( cd "$d" && stdbuf -o0 "${launch[@]}" "$exe" -in in.small_bed -log log.txt "${VARS[@]}" >screen.txt 2>&1 ) \
        || { echo "check_identity: $1 failed:"; tail -20 "$d/screen.txt"; exit 1; }
}

status=0
for np in 1 2; do
    run_one "stock_np$np" "$np" "$LIGGGHTS"
    run_one "driver_np$np" "$np" "$HERE/liggghts_consume"
    n=0
    for f in "$OUT/stock_np$np"/post/*; do
        g="$OUT/driver_np$np/post/$(basename "$f")"
        if cmp "$f" "$g"; then n=$((n+1)); else status=1; fi
    done
    nd=$(ls "$OUT/driver_np$np/post" | wc -l)
    [ "$nd" -eq "$n" ] || { echo "check_identity: np=$np: driver wrote $nd files, $n identical"; status=1; }
    # screen output without the timing lines must be identical too
    strip() { grep -v -E '^(Setting up run at|Loop time of|[A-Za-z]+ +time \(%\)|Total wall time)' "$1"; }
    # rank 0's log must be identical, and on 1 rank the screen output too (on 2 ranks
    # lines printed by different ranks interleave in a non-deterministic order)
    scr=""
    if diff <(strip "$OUT/stock_np$np/log.txt") <(strip "$OUT/driver_np$np/log.txt") >"$OUT/log_np$np.diff"; then
        scr="log identical except the date/timing lines"
    else
        scr="log DIFFERS, see $OUT/log_np$np.diff"; status=1
    fi
    if [ "$np" -eq 1 ]; then
        if diff <(strip "$OUT/stock_np$np/screen.txt") <(strip "$OUT/driver_np$np/screen.txt") >"$OUT/screen_np$np.diff"; then
            scr="$scr, screen too"
        else
            scr="$scr, screen DIFFERS, see $OUT/screen_np$np.diff"; status=1
        fi
    fi
    echo "check_identity: np=$np: $n dump files byte-identical (cmp) between $LIGGGHTS and liggghts_consume; $scr"
done
[ $status -eq 0 ] && echo "check_identity: PASS" || { echo "check_identity: FAIL"; exit 1; }
