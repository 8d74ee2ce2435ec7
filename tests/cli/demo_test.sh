#!/usr/bin/env bash
# Runs scripts/demo's pipeline on the built tree into a temporary folder (no build, no timing) and
# checks the report (issue 6): README.md links at least 8 PNG figures, all present and non-empty, and
# the claims table has a row for each claim the issue names.
# usage: demo_test.sh SOURCE_DIR BUILD_DIR WORK_DIR
set -euo pipefail
src=$1 build=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
THRUSTLUT_DEMO_BUILD=$build THRUSTLUT_DEMO_RUNS=$work/runs THRUSTLUT_DEMO_REPORT=$work/report \
  THRUSTLUT_DEMO_NO_BUILD=1 THRUSTLUT_DEMO_NO_BENCH=1 "$src/scripts/demo" > "$work/demo.log" 2>&1 || {
  tail -40 "$work/demo.log"; echo "FAIL: scripts/demo exited non-zero"; exit 1; }
readme=$work/report/README.md
[ -s "$readme" ] || { echo "FAIL: no report"; exit 1; }
figures=$(grep -oE '\]\([^)]+\.png\)' "$readme" | sed -e 's/^](//' -e 's/)$//' | sort -u)
count=0
for f in $figures; do
  [ -s "$work/report/$f" ] || { echo "FAIL: figure $f linked but missing or empty"; exit 1; }
  count=$((count + 1))
done
[ "$count" -ge 8 ] || { echo "FAIL: only $count figures"; exit 1; }
for claim in "without much more shaft speed" "weak but frequent swinging" "2.33 % and 1.16 %" \
             "holds the angle limits" "bias correction" "5.62 % and 2.21 %" \
             "never commands more than a thruster can give" "exact along every ray" \
             "stops the case-3 swinging" "spends less power" "issue 12's goal"; do
  grep -q "^| .*$claim" "$readme" || { echo "FAIL: no claims row for '$claim'"; exit 1; }
done
grep -q "The papers' claims, checked" "$readme" || { echo "FAIL: no claims section"; exit 1; }
echo "PASS: report with $count figures"
