#!/usr/bin/env bash
# Regenerates the numbers of docs/performance.md: rca against the Python peer of the papers'
# method and against the raw read of the same bytes, in the same run, on frames generated from
# a seed. Usage: benches/run.sh [OUT_DIR] [SIZES...]   (default sizes: 20000 200000 1000000)
#
# Needs: the Rust toolchain; Python 3.11 with benches/peer/requirements.txt (installed here
# with pip if missing); /usr/bin/time for peak memory.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/bench_out}
shift || true
sizes=${*:-20000 200000 1000000}
mkdir -p "$out"
cargo build --release --locked -q -p rca -p rca-bench --manifest-path "$root/Cargo.toml"
rca=$root/target/release/rca
gen=$root/target/release/rca-bench
python3 -c "import numpy, scipy, networkx, pandas" 2>/dev/null || python3 -m pip install -q -r "$root/benches/peer/requirements.txt"
peer="python3 $root/benches/peer/rca_peer.py"

now() { echo "$EPOCHREALTIME"; }
# wall seconds and peak RSS (MB) of a command: "secs mb"
measure() {
    local log; log=$(mktemp)
    local t0 t1
    t0=$(now)
    /usr/bin/time -f "%M" -o "$log" "$@" > /dev/null
    t1=$(now)
    printf "%.3f %.0f\n" "$(python3 -c "print($t1-$t0)")" "$(python3 -c "print($(tail -1 "$log")/1024)")"
    rm -f "$log"
}
col() { # CSV column by name from stdin
    python3 -c "import sys,csv; r=list(csv.DictReader(sys.stdin)); print(' '.join(x['$1'] for x in r))"
}

echo "| particles | input | MB | raw read (s) | rca 1 thread (s) | rca 2 threads (s) | rca parse / contacts / graph / solve (s) | rca MB/s parse | peer (s) | peer stages sum (s) | speed-up (stages) | speed-up (wall) | same R | rca RSS (MB) | peer RSS (MB) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for n in $sizes; do
    for variant in text pairs gzip; do
        dir=$out/n${n}_$variant
        if [ ! -f "$dir/scene.toml" ]; then
            extra=""
            [ "$variant" = pairs ] && extra="--pairs"
            [ "$variant" = gzip ] && extra="--gzip"
            "$gen" frames --particles "$n" --frames 1 --seed 1 $extra --out "$dir" 2>/dev/null
        fi
        bytes=$(python3 -c "import glob,os; print(sum(os.path.getsize(f) for f in glob.glob('$dir/atoms_*')+glob.glob('$dir/pairs_*')))")
        mb=$(python3 -c "print(f'{$bytes/1e6:.1f}')")
        if [ "$variant" = gzip ]; then
            raw=$(measure sh -c "zcat $dir/atoms_* $(ls $dir/pairs_* 2>/dev/null | tr '\n' ' ') > /dev/null" | cut -d' ' -f1)
        else
            raw=$(measure sh -c "cat $dir/atoms_* $(ls $dir/pairs_* 2>/dev/null | tr '\n' ' ') > /dev/null" | cut -d' ' -f1)
        fi
        read -r rt rmem < <(measure "$rca" process "$dir" --cathode electrode --anode base --threads 1 --quiet)
        read -r rt2 _ < <(measure "$rca" process "$dir" --cathode electrode --anode base --threads 2 --quiet)
        csv=$("$rca" process "$dir" --cathode electrode --anode base --threads 1 --quiet --timings)
        stages=$(echo "$csv" | col parse_s)/$(echo "$csv" | col contacts_s)/$(echo "$csv" | col graph_s)/$(echo "$csv" | col solve_s)
        parse=$(echo "$csv" | col parse_s)
        r_rca=$(echo "$csv" | col resistance_ohm)
        rate=$(python3 -c "print(f'{$bytes/1e6/$parse:.0f}')" 2>/dev/null || echo "-")
        if [ "$n" -le 1000000 ]; then
            read -r pt pmem < <(measure $peer "$dir" --cathode electrode --anode base --no-rca-count -q)
            pcsv=$($peer "$dir" --cathode electrode --anode base --no-rca-count -q --timings)
            psum=$(echo "$pcsv" | python3 -c "import sys,csv; r=list(csv.DictReader(sys.stdin))[0]; print(f\"{sum(float(r[k]) for k in ('parse_s','contacts_s','graph_s','solve_s')):.3f}\")")
            rsum=$(echo "$csv" | python3 -c "import sys,csv; r=list(csv.DictReader(sys.stdin))[0]; print(sum(float(r[k]) for k in ('parse_s','contacts_s','graph_s','solve_s')))")
            r_peer=$(echo "$pcsv" | col resistance_ohm)
            same=$(python3 -c "a,b=float('$r_rca'),float('$r_peer'); print('yes' if a==b or abs(a-b)<=1e-9*abs(a) else f'NO ({a} vs {b})')")
            speed=$(python3 -c "print(f'{$psum/$rsum:.1f}x')")
            wspeed=$(python3 -c "print(f'{$pt/$rt:.1f}x')")
        else
            pt="-"; pmem="-"; psum="-"; same="-"; speed="-"; wspeed="-"
        fi
        stages_fmt=$(python3 -c "print(' / '.join(f'{float(x):.3f}' for x in '$stages'.split('/')))")
        echo "| $n | $variant | $mb | $raw | $rt | $rt2 | $stages_fmt | $rate | $pt | $psum | $speed | $wspeed | $same | $rmem | $pmem |"
    done
done

echo
echo "Directory of frames (200 000 particles each), frames per second:"
dir=$out/dir200k
if [ ! -f "$dir/scene.toml" ]; then "$gen" frames --particles 200000 --frames 20 --seed 3 --out "$dir" 2>/dev/null; fi
declare -A dsecs
for t in 1 2; do
    read -r secs mem < <(measure "$rca" process "$dir" --cathode electrode --anode base --threads "$t" --quiet)
    dsecs[$t]=$secs
    echo "- rca, $t thread(s): $secs s for 20 frames = $(python3 -c "print(f'{20/$secs:.1f}')") frames/s, peak RSS $mem MB"
done
read -r secs mem < <(measure $peer "$dir" --cathode electrode --anode base --no-rca-count -q)
echo "- peer (one process): $secs s for 20 frames = $(python3 -c "print(f'{20/$secs:.2f}')") frames/s, peak RSS $mem MB"
echo "- rca against the peer: $(python3 -c "print(f'{$secs/${dsecs[1]}:.1f}')")× on 1 thread, $(python3 -c "print(f'{$secs/${dsecs[2]}:.1f}')")× on 2 threads"
cmp <("$rca" process "$dir" --cathode electrode --anode base --threads 1 --quiet) <("$rca" process "$dir" --cathode electrode --anode base --threads 2 --quiet) && echo "- 1 and 2 threads: byte-identical CSV"
