#!/usr/bin/env bash
# Cross-check of the two DEM engines of rca (issue 4): LIGGGHTS 3.8 (Debian, with our
# consumption fix via liggghts_inputs/consume/liggghts_consume) against the native `rca dem`,
# same scenes and parameters. Reruns everything and writes the measurements and tables into
# studies/cross_check/results/ (docs/cross_check.md discusses them).
#
#   1. impact  two-sphere and sphere-on-wall impacts (cases.py) on both engines: in.impact on
#              LIGGGHTS, dem_probe (rca-dem's Engine, public API) on the DEM; and in.packcount
#              (how LIGGGHTS' insert/pack counts its region's contents); ~10 s
#   2. pour    prefill pour of the furnace sector at --diameter-factor 1 (~2600 particles of
#              20 mm), no consumption (pc_max = pm_max = 0), feed ports filled only at step 1,
#              POUR_T s; POUR_SEEDS seed sets per engine; ~32 s (LIGGGHTS) + ~21 s (DEM) CPU each
#   3. tiny    the consuming tiny case (run_tiny.sh's: --scale 12 --diameter-factor 1.5,
#              16 s, 2 s prefill); TINY_SEEDS seed sets per engine; ~70 s + ~25 s CPU each; then
#              `rca process` electrode:base and electrode:symmetry and check_run.py per run
#   4. summary measure.py (the same measurement code for both engines) and summarise.py
#
#   2b. pour96 the pour on LIGGGHTS with a 3x finer electrode mesh (rca furnace --segments 96)
#   3b. feedfix the tiny case on rca dem patched to count feed-port contents as LIGGGHTS
#              does (a diagnostic build from git HEAD in $WORK/ws; the repository is untouched)
#
# usage: studies/cross_check/run.sh [build] [impact] [pour] [pour96] [tiny] [feedfix] [summary]
#        (default: all but feedfix)
# env:   RCA (target/release/rca), WORK (/tmp/rca_cross_check: raw runs, ~0.4 GB with the
#        default seeds), CARGO_TARGET_DIR (/tmp/xcheck-target, for dem_probe), POUR_SEEDS (5),
#        TINY_SEEDS (4), POUR_T (3.5), TINY_T (16), JOBS (2: LIGGGHTS and rca dem run side by
#        side, one core each)
# needs: liggghts + libliggghts-dev (docs/liggghts.md §A), cargo (offline: the crates of
#        Cargo.lock in ~/.cargo), python3, /usr/bin/time
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
RCA="${RCA:-$ROOT/target/release/rca}"
WORK="${WORK:-/tmp/rca_cross_check}"
RES="$HERE/results"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-/tmp/xcheck-target}"
PROBE="$CARGO_TARGET_DIR/release/dem_probe"
LIG="$ROOT/liggghts_inputs/consume/liggghts_consume"
POUR_SEEDS="${POUR_SEEDS:-5}"
TINY_SEEDS="${TINY_SEEDS:-4}"
POUR_T="${POUR_T:-3.5}"
TINY_T="${TINY_T:-16}"
JOBS="${JOBS:-2}"
[ -x "$RCA" ] || { echo "no rca binary at $RCA (set RCA)" >&2; exit 1; }

STAGES=("$@")
# feedfix reproduces a historical diagnosis (the fix is in rca-dem since 074fdf4): run it
# only when asked, against a checkout before that commit.
[ ${#STAGES[@]} -eq 0 ] && STAGES=(build impact pour pour96 tiny summary)
want() { local s; for s in "${STAGES[@]}"; do [ "$s" = "$1" ] && return 0; done; return 1; }

mkdir -p "$WORK" "$RES"
TIMES="$RES/timings.csv"
[ -f "$TIMES" ] || echo "run,wall_s,user_s" > "$TIMES"

# timed NAME LOGFILE CMD...: run CMD (stdout+stderr to LOGFILE), append its wall and user
# seconds to timings.csv (replacing an earlier row of the same NAME).
timed() {
    local name=$1 log=$2; shift 2
    local t; t=$(mktemp)
    if ! /usr/bin/time -f "%e,%U" -o "$t" "$@" > "$log" 2>&1; then
        echo "FAILED: $name (log $log):" >&2; tail -20 "$log" >&2; rm -f "$t"; return 1
    fi
    ( flock 9; grep -v "^$name," "$TIMES" > "$TIMES.tmp" || true
      echo "$name,$(tail -1 "$t")" >> "$TIMES.tmp"; mv "$TIMES.tmp" "$TIMES" ) 9> "$TIMES.lock"
    rm -f "$t"
    echo "$name: $(grep "^$name," "$TIMES" | cut -d, -f2) s wall"
}

# A GEN of rca furnace, and its copy with the consumption law switched off (rca dem reads
# pc_max and pm_max from case.toml; LIGGGHTS takes them as -var).
make_gen() {
    local dir=$1; shift
    rm -rf "$dir" "${dir}_nc"
    "$RCA" furnace --case base --scale 12 "$@" --out "$dir" > /dev/null
    cp -r "$dir" "${dir}_nc"
    sed -i 's/^pc_max = .*/pc_max = 0.0/; s/^pm_max = .*/pm_max = 0.0/' "${dir}_nc/case.toml"
}

# LIGGGHTS bed run: lig_run NAME RUN_DIR GEN SEEDSET extra -var pairs...
lig_run() {
    local name=$1 out=$2 gen=$3 k=$4; shift 4
    local pf f1 f2 pdd seed dem
    read -r pf f1 f2 pdd seed dem < <(python3 "$HERE/cases.py" seeds "$k")
    rm -rf "$out"; mkdir -p "$out"
    sed "s/particledistribution\/discrete 1000003 /particledistribution\/discrete $pdd /" \
        "$gen/materials.liggghts" > "$out/materials.liggghts"
    grep -q "discrete $pdd " "$out/materials.liggghts"
    # stdbuf: LIGGGHTS' error->one aborts without flushing stdout
    timed "$name" "$out.screen" env -C "$out" stdbuf -o0 "$LIG" -in "$HERE/in.furnace_xc" \
        -var GEN "$gen" -var OUT . -var MAT "$out/materials.liggghts" -var SEED_PF "$pf" \
        -var SEED_F1 "$f1" -var SEED_F2 "$f2" -var SEED "$seed" "$@" -log log.furnace
    cp "$gen/scene.toml" "$out/scene.toml"
}
dem_seed() { python3 "$HERE/cases.py" seeds "$1" | awk '{print $6}'; }

if want build; then
    make -s -C "$ROOT/liggghts_inputs/consume" liggghts_consume
    cargo build --release --offline --quiet --manifest-path "$HERE/dem_probe/Cargo.toml"
    {
        echo "date: $(date -u +%FT%TZ)"
        echo "git HEAD: $(git -C "$ROOT" rev-parse HEAD) ($(git -C "$ROOT" status --short -- crates | wc -l) modified files under crates/)"
        echo "rca: $RCA sha256 $(sha256sum "$RCA" | cut -d' ' -f1)"
        echo "liggghts: $(dpkg-query -W -f '${Version}' liggghts 2>/dev/null)"
        echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
    } > "$RES/env.txt"
fi

if want impact; then
    mkdir -p "$WORK/impact/liggghts" "$WORK/impact/dem"
    cat > "$WORK/impact/floor.stl" <<'EOF'
solid floor
facet normal 0 0 1
outer loop
vertex -0.1 -0.1 0
vertex 0.1 -0.1 0
vertex 0.1 0.1 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -0.1 -0.1 0
vertex 0.1 0.1 0
vertex -0.1 0.1 0
endloop
endfacet
endsolid floor
EOF
    t0=$(date +%s.%N)
    python3 "$HERE/cases.py" list | while read -r slug wall e mu r rho ym nu vn vt dt nstep y0; do
        ( cd "$WORK/impact/liggghts" && liggghts -in "$HERE/in.impact" -var WALL "$wall" \
            -var STL ../floor.stl -var COR "$e" -var MU "$mu" -var RAD "$r" -var RHO "$rho" \
            -var E "$ym" -var NU "$nu" -var VN "$vn" -var VT "$vt" -var Y0 "$y0" -var DT "$dt" \
            -var NSTEP "$nstep" -var OUT "$slug.dump" -log "$slug.log" > "$slug.screen" 2>&1 ) \
            || { echo "LIGGGHTS impact $slug failed" >&2; tail "$WORK/impact/liggghts/$slug.screen" >&2; exit 1; }
        kind=pair; wk=plane
        [ "$wall" != 0 ] && kind=wall
        [ "$wall" = 2 ] && wk=mesh
        "$PROBE" impact kind=$kind wall=$wk stl="$WORK/impact/floor.stl" e="$e" mu="$mu" r="$r" \
            rho="$rho" E="$ym" nu="$nu" vn="$vn" vt="$vt" y0="$y0" dt="$dt" nstep="$nstep" \
            out="$WORK/impact/dem/$slug.dump"
    done
    echo "impacts: $(python3 -c "print(round($(date +%s.%N) - $t0, 1))") s wall (both engines, all cases)"
    python3 "$HERE/measure.py" impact "$WORK" "$RES"
    # How LIGGGHTS' insert/pack counts what is already in its region (docs/cross_check.md §3).
    mkdir -p "$WORK/packcount"
    echo "spheres_sticking_out,inserted_liggghts,centre_in_full_volume,wholly_inside_only" > "$RES/packcount.csv"
    for ns in 1 30 60; do
        ( cd "$WORK/packcount" && liggghts -in "$HERE/in.packcount" -var NS "$ns" -var PHI 0.1 \
            -log "log$ns" > "screen$ns.txt" 2>&1 )
        got=$(sed -n 's/.*feed: inserted \([0-9]*\) particle templates.*/\1/p' "$WORK/packcount/screen$ns.txt")
        python3 -c "import math; V = math.pi*0.1**2*0.3; v = 4/3*math.pi*0.015**3; print('$ns,$got,%.2f,%.2f' % (0.1*V/v - $ns, 0.1*V/v))" >> "$RES/packcount.csv"
    done
    cat "$RES/packcount.csv"
fi

if want pour; then
    make_gen "$WORK/gen_pour"
    lane_lig() {
        for k in $(seq 1 "$POUR_SEEDS"); do
            lig_run "pour_liggghts_s$k" "$WORK/pour/liggghts_s$k" "$WORK/gen_pour" "$k" -var T_RUN "$POUR_T" \
                -var DUMP_DT 0.5 -var FEED_DT 100 -var pc_max 0 -var pm_max 0
        done
    }
    lane_dem() {
        for k in $(seq 1 "$POUR_SEEDS"); do
            rm -rf "$WORK/pour/dem_s$k"
            timed "pour_dem_s$k" "$WORK/pour/dem_s$k.screen" \
                "$PROBE" pour "$WORK/gen_pour_nc" "$WORK/pour/dem_s$k" "$(dem_seed "$k")" "$POUR_T" 0.5
        done
    }
    mkdir -p "$WORK/pour"
    if [ "$JOBS" -ge 2 ]; then lane_lig & p1=$!; lane_dem & p2=$!; wait $p1; wait $p2; else lane_lig; lane_dem; fi
    python3 "$HERE/measure.py" pour "$WORK" "$RES"
fi

if want pour96; then
    # The same pour on LIGGGHTS with an electrode mesh 3x finer (--segments 96: 8 µm instead
    # of 75 µm largest inset of the facets on the side, 33 instead of 150 µm on the tip):
    # tests whether the electrode-contact difference comes from the facets.
    rm -rf "$WORK/gen_pour96"
    "$RCA" furnace --case base --scale 12 --segments 96 --out "$WORK/gen_pour96" > /dev/null
    mkdir -p "$WORK/pour"
    for k in $(seq 1 "$POUR_SEEDS"); do
        lig_run "pour_liggghts96_s$k" "$WORK/pour/liggghts96_s$k" "$WORK/gen_pour96" "$k" -var T_RUN "$POUR_T" \
            -var DUMP_DT 0.5 -var FEED_DT 100 -var pc_max 0 -var pm_max 0
    done
    python3 "$HERE/measure.py" pour "$WORK" "$RES"
fi

if want tiny; then
    make_gen "$WORK/gen_tiny" --diameter-factor 1.5
    lane_lig() {
        for k in $(seq 1 "$TINY_SEEDS"); do
            lig_run "tiny_liggghts_s$k" "$WORK/tiny/liggghts_s$k" "$WORK/gen_tiny" "$k" -var T_RUN "$TINY_T" -var DUMP_DT 1
        done
    }
    lane_dem() {
        for k in $(seq 1 "$TINY_SEEDS"); do
            rm -rf "$WORK/tiny/dem_s$k"
            timed "tiny_dem_s$k" "$WORK/tiny/dem_s$k.screen" \
                "$RCA" dem "$WORK/gen_tiny" --out "$WORK/tiny/dem_s$k" --time "$TINY_T" \
                --dump-every 1 --seed "$(dem_seed "$k")" --threads 1 --quiet
        done
    }
    mkdir -p "$WORK/tiny"
    if [ "$JOBS" -ge 2 ]; then lane_lig & p1=$!; lane_dem & p2=$!; wait $p1; wait $p2; else lane_lig; lane_dem; fi
    for eng in liggghts dem; do
        for k in $(seq 1 "$TINY_SEEDS"); do
            d="$WORK/tiny/${eng}_s$k"
            "$RCA" process "$d" --cathode electrode --anode base -o "$WORK/tiny/${eng}_s${k}_base.csv" --quiet
            "$RCA" process "$d" --cathode electrode --anode symmetry -o "$WORK/tiny/${eng}_s${k}_sym.csv" --quiet
            python3 "$ROOT/liggghts_inputs/furnace/check_run.py" "$d" "$WORK/gen_tiny" \
                "$WORK/tiny/${eng}_s${k}_base.csv" "$WORK/tiny/${eng}_s${k}_sym.csv" \
                > "$RES/check_run_${eng}_s$k.txt" || true
        done
    done
    python3 "$HERE/measure.py" tiny "$WORK" "$RES"
fi

if want feedfix; then
    # Diagnostic, not the shipped code: rca dem with one line of crates/rca-dem/src/feed.rs
    # changed so that insert/pack counts the particles already in a feed port as LIGGGHTS 3.8
    # does (every particle whose centre is in the region, in.packcount) instead of only those
    # wholly inside. Built from `git archive HEAD` in $WORK/ws (the repository is untouched).
    WS="$WORK/ws"
    rm -rf "$WS"; mkdir -p "$WS/studies/cross_check/dem_probe"
    git -C "$ROOT" archive HEAD Cargo.toml crates | tar -x -C "$WS"
    cp -r "$HERE/dem_probe/Cargo.toml" "$HERE/dem_probe/Cargo.lock" "$HERE/dem_probe/src" "$WS/studies/cross_check/dem_probe/"
    old='.filter(|&i| region.contains_sphere(engine.p.x[i], engine.p.radius[i]))'
    grep -qF "$old" "$WS/crates/rca-dem/src/feed.rs"
    sed -i 's/\.filter(|&i| region\.contains_sphere(engine\.p\.x\[i\], engine\.p\.radius\[i\]))/.filter(|\&i| region.contains_sphere(engine.p.x[i], 0.0))/' "$WS/crates/rca-dem/src/feed.rs"
    grep -qF '.filter(|&i| region.contains_sphere(engine.p.x[i], 0.0))' "$WS/crates/rca-dem/src/feed.rs"
    CARGO_TARGET_DIR="$CARGO_TARGET_DIR-feedfix" cargo build --release --offline --quiet \
        --manifest-path "$WS/studies/cross_check/dem_probe/Cargo.toml"
    PATCHED="$CARGO_TARGET_DIR-feedfix/release/dem_probe"
    [ -d "$WORK/gen_tiny" ] || make_gen "$WORK/gen_tiny" --diameter-factor 1.5
    mkdir -p "$WORK/tiny"
    for k in $(seq 1 "$TINY_SEEDS"); do
        d="$WORK/tiny/demfeedfix_s$k"
        rm -rf "$d"
        timed "tiny_demfeedfix_s$k" "$d.screen" "$PATCHED" furnace "$WORK/gen_tiny" "$d" "$(dem_seed "$k")" "$TINY_T"
        "$RCA" process "$d" --cathode electrode --anode base -o "$WORK/tiny/demfeedfix_s${k}_base.csv" --quiet
        "$RCA" process "$d" --cathode electrode --anode symmetry -o "$WORK/tiny/demfeedfix_s${k}_sym.csv" --quiet
    done
    python3 "$HERE/measure.py" tiny "$WORK" "$RES"
fi

if want summary; then
    python3 "$HERE/summarise.py" "$RES" > "$RES/tables.md"
    echo "wrote $RES/tables.md"
fi
rm -f "$TIMES.lock"
