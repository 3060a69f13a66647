#!/usr/bin/env bash
# rca's solve stage against faer's sparse Cholesky called directly and against CHOLMOD, on the
# same systems: the reduced Laplacians of the 200 000 and 1 000 000-particle benchmark frames
# (`rca-bench frames … --seed 1`), written by `rca process --export-matrix` (docs/numerics.md §8).
#
# usage: benches/factor.sh [OUT_DIR] [RUNS]
# needs: the Rust toolchain; for the CHOLMOD rows Debian's libsuitesparse-dev
#        (apt-get install --no-install-recommends libsuitesparse-dev) and a C compiler.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-/tmp/rca_factor}
runs=${2:-7}
mkdir -p "$out"
cargo build --release --locked -q -p rca -p rca-bench --manifest-path "$root/Cargo.toml"
rca=$root/target/release/rca
bench=$root/target/release/rca-bench
cholmod=""
if [ -f /usr/include/suitesparse/cholmod.h ] && command -v cc > /dev/null; then
    cc -O2 -o "$out/cholmod_time" "$root/benches/cholmod/cholmod_time.c" -I/usr/include/suitesparse -lcholmod
    cholmod="$out/cholmod_time"
else
    echo "(no libsuitesparse-dev: the CHOLMOD rows are left out)" >&2
fi
for n in 200000 1000000; do
    dir=$out/n$n
    [ -f "$dir/scene.toml" ] || "$bench" frames --particles "$n" --frames 1 --seed 1 --out "$dir" 2> /dev/null
    rm -rf "$dir/mtx"
    "$rca" process "$dir" --cathode electrode --anode base --quiet --threads 1 --export-matrix "$dir/mtx" > /dev/null
    m=$(ls "$dir"/mtx/*-base.mtx)
    "$bench" factor "$m" --runs "$runs"
    if [ -n "$cholmod" ]; then
        OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 "$cholmod" "$m" "${m%.mtx}_rhs.mtx" "$runs" 2> /dev/null
    fi
    echo
done
