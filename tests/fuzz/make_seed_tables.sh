#!/usr/bin/env bash
# Writes the seed corpus of fuzz_table_loader: small real tables (3 points per axis, or 3 x 3 face
# points) of every fixture kind (box and shells, unlimited and limited, both saturation policies)
# in format v2, and the committed format-v1 file. Usage:
#   tests/fuzz/make_seed_tables.sh build/bin/thrustlut [tests/fuzz/corpus/table_loader]
set -euo pipefail
exe=$1
out=${2:-$(dirname "$0")/corpus/table_loader}
src=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$out"
gen() {  # name layout [generate options]
  local name=$1 layout=$2
  shift 2
  "$exe" generate "$src/tables/layouts/$layout.yaml" -o "$out/seed-$name.h5" --jobs 1 --quiet "$@"
}
gen box-paper kajiwara2009 --grid-points 3
gen box-quad quad-azimuth --grid-points 3
gen box-hexa hexa-drillship --grid-points 3
gen box-paper-limited kajiwara2009-limited --grid-points 3
gen box-quad-limited-yaw-first quad-azimuth-limited --grid-points 3 --saturation yaw-first
gen shells-paper kajiwara2009-shells --face-points 3
gen shells-quad quad-azimuth-shells --face-points 2
gen shells-quad-limited quad-azimuth-limited-shells --face-points 2
cp "$src/tests/data/v1/quad-azimuth-7.h5" "$out/seed-v1-quad-azimuth-7.h5"
# A combination set (format 3, forbidden zones): the refit MSS OSV on a 3-point box.
cp "$src/tables/layouts/mss-osv-refit.yaml" "$out/.refit.yaml"
printf 'grid: {X: {points: 3}, Y: {points: 3}, N: {points: 3}}\n' >> "$out/.refit.yaml"
"$exe" generate "$out/.refit.yaml" -o "$out/seed-set-osv-refit.h5" --jobs 1 --quiet
rm -f "$out/.refit.yaml"
