#!/usr/bin/env bash
# Behaviour stays the same across a refactoring: runs two rca builds on every shipped fixture
# (process in the classic, wide and long layouts, a sweep, a resume of a cut file, summary,
# VTK output) and compares what they write byte for byte: every output file, stdout, and the
# exit code. stderr is compared too and reported apart (messages may be reworded on purpose).
#
# usage: tests/identity/compare_builds.sh OLD_RCA NEW_RCA [WORK]
#   e.g. git worktree add /tmp/old HEAD~3 && cargo build --release --manifest-path
#        /tmp/old/Cargo.toml -p rca && tests/identity/compare_builds.sh /tmp/old/target/release/rca
#        target/release/rca
# exit: 0 when every output file, stdout and exit code agree; 1 otherwise.
set -uo pipefail

OLD="$(realpath "$1")"
NEW="$(realpath "$2")"
WORK="${3:-/tmp/rca_identity}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
FIX="$ROOT/fixtures"
rm -rf "$WORK" && mkdir -p "$WORK/old" "$WORK/new"

# The cases: a name, then rca's arguments. `@F/` is a fixture directory, `@O/` the run's own
# output directory (so that both builds print the same paths).
cases=()
add() { cases+=("$*"); }
for f in "$FIX"/*/; do
    n=$(basename "$f")
    [ -f "$f/scene.toml" ] || continue
    # The scene's first two surfaces as the conduction mode.
    mode=$(sed -n 's/^\[surfaces\.\([A-Za-z0-9_-]*\)\]/\1/p' "$f/scene.toml" | head -2 | paste -sd:)
    add "$n.classic process @F/$n --pair $mode -o @O/$n.csv --quiet"
    add "$n.long process @F/$n --pair $mode --long -o @O/$n.long.csv --quiet"
    add "$n.summary summary @O/$n.csv"
done
ft=liggghts_furnace_tiny
add "$ft.wide process @F/$ft --pair electrode:base --pair electrode:symmetry -o @O/$ft.wide.csv --quiet"
add "$ft.wide_summary summary @O/$ft.wide.csv --column resistance_full_ohm"
add "$ft.sweep sweep @F/$ft --pair electrode:base --quiet --set reductant.conductivity=2500..10000:3 -o @O/$ft.sweep.csv"
add "$ft.sweep_summary summary @O/$ft.sweep.csv"
add "$ft.vtk process @F/$ft --pair electrode:base --vtk @O/vtk -o @O/$ft.vtk.csv --quiet"
add "liggghts_small.fail_fast process @F/liggghts_small --pair electrode:base --fail-fast -o @O/small_ff.csv --quiet"

run_all() { # BIN DIR
    local bin=$1 dir=$2 i=0
    for c in "${cases[@]}"; do
        i=$((i + 1))
        local name=${c%% *} args=${c#* }
        args=${args//@F/$FIX}
        args=${args//@O/$dir}
        # shellcheck disable=SC2086
        (cd "$dir" && "$bin" $args > "$dir/$name.stdout" 2> "$dir/$name.stderr"; echo $? > "$dir/$name.rc")
        sed -i "s#$dir#@O#g" "$dir/$name.stderr" "$dir/$name.stdout"
    done
    # A resume: the classic output of the tiny furnace cut in the middle of its second frame.
    local csv="$dir/$ft.wide.csv" cut="$dir/$ft.resumed.csv"
    head -c "$(( $(head -n 2 "$csv" | wc -c) + 20 ))" "$csv" > "$cut"
    (cd "$dir" && "$bin" process "$FIX/$ft" --pair electrode:base --pair electrode:symmetry -o "$cut" --resume --quiet > "$dir/resume.stdout" 2> "$dir/resume.stderr"; echo $? > "$dir/resume.rc")
}

run_all "$OLD" "$WORK/old"
run_all "$NEW" "$WORK/new"

status=0
while IFS= read -r -d '' f; do
    rel=${f#"$WORK/old/"}
    case $rel in *.stderr) continue ;; esac
    if ! cmp -s "$f" "$WORK/new/$rel"; then
        echo "DIFFERS: $rel"; diff <(head -c 2000 "$f") <(head -c 2000 "$WORK/new/$rel") | head -8
        status=1
    fi
done < <(find "$WORK/old" -type f -print0 | sort -z)
only_new=$(cd "$WORK/new" && find . -type f | sort | comm -13 <(cd "$WORK/old" && find . -type f | sort) -)
[ -z "$only_new" ] || { echo "only the new build wrote: $only_new"; status=1; }
for f in "$WORK"/old/*.stderr; do
    cmp -s "$f" "$WORK/new/$(basename "$f")" || echo "stderr differs (a message): $(basename "$f")"
done
files=$(find "$WORK/old" -type f ! -name '*.stderr' | wc -l)
echo "compared $files files of ${#cases[@]} + 1 runs: $([ $status = 0 ] && echo "all identical" || echo "DIFFERENCES")"
exit $status
