#!/usr/bin/env bash
# Bounded memory on a multi-GB run: 200 frames x 200 000 particles (about 4 GB of text), plain
# and gzipped, processed on 1 and 2 threads; peak RSS from /usr/bin/time (GNU time) or
# /proc. Usage: benches/huge.sh [WORKDIR] [FRAMES] [PARTICLES]. Numbers: docs/reliability.md.
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-/tmp/rca-huge}; frames=${2:-200}; particles=${3:-200000}
cargo build --release --locked -p rca -p rca-bench >/dev/null 2>&1
rm -rf "$work"; mkdir -p "$work"
t0=$(date +%s.%N)
target/release/rca-bench frames --particles "$particles" --frames "$frames" --out "$work/plain" >/dev/null
t1=$(date +%s.%N)
echo "generated $(du -sb "$work/plain" | cut -f1) bytes in $(echo "$t1 - $t0" | bc) s"
peak() {  # peak RSS (kB) and wall time (s) of a command
    local log; log=$(mktemp)
    local s; s=$(date +%s.%N)
    "$@" > "$log.out" 2> "$log" &
    local pid=$! hw=0
    while kill -0 "$pid" 2>/dev/null; do
        local v; v=$(awk '/VmHWM/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo 0)
        [ -n "$v" ] && [ "$v" -gt "$hw" ] && hw=$v
        sleep 0.2
    done
    local rc=0; wait "$pid" || rc=$?
    local e; e=$(date +%s.%N)
    echo "$hw $(echo "$e - $s" | bc) $rc $(wc -l < "$log.out")"
    rm -f "$log" "$log.out"
}
frame_bytes=$(stat -c %s "$(ls "$work"/plain/*.liggghts | head -1)")
echo "one frame: $frame_bytes bytes"
for th in 1 2; do
    read -r hw wall rc lines < <(peak target/release/rca process "$work/plain" --cathode electrode --anode base --threads "$th" --quiet)
    echo "plain threads=$th: peak RSS $hw kB, wall $wall s, exit $rc, $lines lines"
done
mkdir -p "$work/gz"
sed 's/"atoms_\*\.liggghts"/"atoms_*.liggghts.gz"/' "$work/plain/scene.toml" > "$work/gz/scene.toml"
for f in "$work"/plain/*.liggghts; do gzip -1 -c "$f" > "$work/gz/$(basename "$f").gz"; done
echo "gzipped: $(du -sb "$work/gz" | cut -f1) bytes"
for th in 1 2; do
    read -r hw wall rc lines < <(peak target/release/rca process "$work/gz" --cathode electrode --anode base --threads "$th" --quiet)
    echo "gzip threads=$th: peak RSS $hw kB, wall $wall s, exit $rc, $lines lines"
done
rm -rf "$work"
