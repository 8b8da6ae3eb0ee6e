#!/usr/bin/env bash
# Times the default sandstone's calibration (validation/calibration/xu2024_sandstone.yaml: five DEM
# micro-parameters to five strength targets on three seeds, then beta1 and beta2 to the seed's creep
# rates) and prints its figures: wall time, strength evaluations, time per evaluation, targets met.
#   scripts/bench_calibrate.sh [build dir] [output folder] [calibration file]
# Run it on a quiet machine: it keeps both cores busy (two DEM runs at a time) for about an hour.
set -euo pipefail
build=${1:-build}
out=${2:-$(mktemp -d)}
file=${3:-validation/calibration/xu2024_sandstone.yaml}
mkdir -p "$out"
log=$out/calibrate.log
start=$(date +%s)
"$build/rockcreep" calibrate "$file" --out "$out/material.yaml" --force \
  2>&1 | tee "$log"
end=$(date +%s)
evaluations=$(grep -c 'calibrate: evaluation ' "$log" || true)
coarse=$(grep -c 'calibrate: coarse evaluation ' "$log" || true)
creep=$(grep -c 'calibrate: creep evaluation ' "$log" || true)
echo
echo "bench_calibrate: $file: wall time $((end - start)) s; $coarse coarse (first-seed) and $evaluations all-seed strength evaluations, $creep creep evaluations"
grep -o "evaluation 1: .*\[[0-9]* s\]" "$log" | head -1 | sed "s/.*\[/bench_calibrate: first evaluation ended at /; s/\]//"
grep -o 'calibrate: creep: .*' "$log" | head -1 | sed 's/^/bench_calibrate: /'
echo "bench_calibrate: material file $out/material.yaml"
