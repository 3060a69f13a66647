#!/usr/bin/env bash
# Negative control for the contact-history part of check_safety.py: builds, in
# OUTDIR, a deliberately WRONG variant of the fix (deletes at end_of_step, after
# the force loop, and forces re-neighbouring on the next step, as in
# docs/liggghts.md §3) and runs run_safety.sh with it. check_safety.py must FAIL.
#   run_history_control.sh OUTDIR
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
OUT="$1"
rm -rf "$OUT"; mkdir -p "$OUT/src"; OUT="$(cd "$OUT" && pwd)"
cp "$HERE"/consume_law.h "$HERE"/fix_consume_electrode.h "$HERE"/fix_consume_electrode.cpp "$HERE"/liggghts_consume.cpp "$OUT/src/"
python3 - "$OUT/src" <<'PY'
import sys, os
d = sys.argv[1]
p = os.path.join(d, "fix_consume_electrode.cpp")
s = open(p).read()
old_mask = "mask |= PRE_EXCHANGE;"
old_head = """void FixConsumeElectrode::pre_exchange() {
  if (next_reneighbor != update->ntimestep) return;
  next_reneighbor += nevery_;
"""
new_head = """void FixConsumeElectrode::pre_exchange() {}
void FixConsumeElectrode::end_of_step() {  // WRONG on purpose: after the force loop
  if (update->ntimestep % nevery_ != 0) return;
  next_reneighbor = update->ntimestep + 1;
"""
if old_mask not in s or old_head not in s:
    sys.exit("run_history_control: fix_consume_electrode.cpp changed, update the patch")
s = s.replace(old_mask, "mask |= END_OF_STEP;").replace(old_head, new_head)
open(p, "w").write(s)
h = os.path.join(d, "fix_consume_electrode.h")
t = open(h).read().replace("void pre_exchange();", "void pre_exchange();\n  void end_of_step();")
open(h, "w").write(t)
PY
mpicxx -O2 -std=c++11 -I/usr/include/liggghts -I"$OUT/src" -o "$OUT/liggghts_consume_wrong" \
    "$OUT/src/liggghts_consume.cpp" "$OUT/src/fix_consume_electrode.cpp" -lliggghts
if "$HERE/run_safety.sh" "$OUT/run" 1 "" "$OUT/liggghts_consume_wrong" >"$OUT/check.txt" 2>&1; then
    echo "run_history_control: the wrong-stage variant PASSED check_safety.py: the history check is too weak"
    exit 1
fi
# it must fail in the checker's history part, not because LIGGGHTS crashed
if ! grep -q "check_safety (np=1): FAIL" "$OUT/check.txt" || ! grep -q "still overlapping atoms\|history direction flips" "$OUT/check.txt"; then
    echo "run_history_control: the wrong variant failed for another reason:"; tail -20 "$OUT/check.txt"; exit 1
fi
grep "history over" "$OUT/check.txt" | sed 's/^check_safety (np=1)/run_history_control (wrong variant)/'
echo "run_history_control: PASS (check_safety.py rejects the wrong-stage variant)"
