#!/usr/bin/env bash
# Fuzzes every rca parser with cargo-fuzz (libFuzzer) on the stable toolchain.
#
#     fuzz/run.sh [SECONDS_PER_TARGET] [TARGET...]     (default: 60 s, every target)
#
# Installs the pinned cargo-fuzz if it is missing (into $RCA_FUZZ_TOOLS, default
# ~/.cargo/rca-fuzz-tools, so no other cargo-fuzz is touched), builds the targets without a
# sanitizer (ASan needs nightly -Z flags; the parsers are safe Rust), and runs each target in
# turn for SECONDS_PER_TARGET, starting from the committed seeds in fuzz/corpus/TARGET.
# Inputs the fuzzer finds go to a scratch corpus under the target dir (emptied first unless
# RCA_FUZZ_KEEP_CORPUS=1), never into fuzz/corpus. Exits non-zero if any target crashed (panic, abort, timeout or out of memory),
# after printing the crashing input's path and the reproduce command.
#
# Target dir: fuzz/target, or $CARGO_TARGET_DIR/fuzz when CARGO_TARGET_DIR is set (never the
# workspace's target/: the fuzz flags would invalidate its build). See docs/reliability.md.
set -euo pipefail

CARGO_FUZZ_VERSION=0.13.2
SECS=${1:-60}
shift || true
ALL_TARGETS=(atom_dump local_dump scene report_csv gzip)
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=("${ALL_TARGETS[@]}")
case "$SECS" in '' | *[!0-9]*)
    echo "usage: fuzz/run.sh [SECONDS_PER_TARGET] [TARGET...]" >&2
    exit 2
    ;;
esac

FUZZ=$(cd "$(dirname "$0")" && pwd)
export CARGO_TERM_COLOR=${CARGO_TERM_COLOR:-never}
TARGET_DIR=${CARGO_TARGET_DIR:+$CARGO_TARGET_DIR/fuzz}
TARGET_DIR=${TARGET_DIR:-$FUZZ/target}
unset CARGO_TARGET_DIR
WORK=$TARGET_DIR/run
TOOLS=${RCA_FUZZ_TOOLS:-${CARGO_HOME:-$HOME/.cargo}/rca-fuzz-tools}
export PATH="$TOOLS/bin:$PATH"

if [ "$("$TOOLS/bin/cargo-fuzz" --version 2>/dev/null)" != "cargo-fuzz $CARGO_FUZZ_VERSION" ]; then
    echo "== installing cargo-fuzz $CARGO_FUZZ_VERSION into $TOOLS"
    start=$SECONDS
    cargo install cargo-fuzz --version "$CARGO_FUZZ_VERSION" --locked --root "$TOOLS" --quiet
    echo "installed in $((SECONDS - start)) s"
fi

# cargo-fuzz has no --locked: check fuzz/Cargo.lock is up to date and fetch with it first.
cargo fetch --locked --manifest-path "$FUZZ/Cargo.toml" --quiet

FLAGS=(--fuzz-dir "$FUZZ" --sanitizer none --target-dir "$TARGET_DIR")
echo "== building ${TARGETS[*]} (cargo fuzz build --sanitizer none, target dir $TARGET_DIR)"
start=$SECONDS
for t in "${TARGETS[@]}"; do
    cargo fuzz build "${FLAGS[@]}" "$t"
done
echo "built in $((SECONDS - start)) s"

failed=()
for t in "${TARGETS[@]}"; do
    # libFuzzer only adds to the scratch corpus: start it empty unless asked to go on.
    [ "${RCA_FUZZ_KEEP_CORPUS:-0}" = 1 ] || rm -rf "$WORK/corpus/$t"
    mkdir -p "$WORK/corpus/$t" "$WORK/artifacts/$t"
    log=$WORK/$t.log
    echo "== $t: ${SECS} s from $(find "$FUZZ/corpus/$t" -type f | wc -l) seeds (log $log)"
    set +e
    # The first corpus dir is where libFuzzer writes what it finds; the seeds are read only.
    cargo fuzz run "${FLAGS[@]}" "$t" "$WORK/corpus/$t" "$FUZZ/corpus/$t" -- \
        -max_total_time="$SECS" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
        -artifact_prefix="$WORK/artifacts/$t/" >"$log" 2>&1
    rc=$?
    set -e
    grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -n 1 || true
    grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$log" | tr '\n' ' '
    echo
    if [ "$rc" -ne 0 ]; then
        failed+=("$t")
        echo "!! $t FAILED (exit $rc); end of the log:"
        grep -vE '^#[0-9]+|^\s+(at |[0-9]+: )' "$log" | tail -n 30
        for a in $(grep -oE "Test unit written to [^ ]+" "$log" | awk '{print $5}'); do
            echo "!! crashing input: $a"
            echo "!! reproduce: cargo fuzz run --fuzz-dir $FUZZ --sanitizer none $t $a"
        done
    fi
done

if [ ${#failed[@]} -gt 0 ]; then
    echo "fuzzing FAILED: ${failed[*]}"
    exit 1
fi
echo "fuzzing passed: ${TARGETS[*]}, ${SECS} s each, no crash"
