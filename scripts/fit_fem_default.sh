#!/usr/bin/env bash
# The FEM law of validation/materials/xu2024_sandstone_fem_fit.yaml, from scratch: runs the DEM creep
# cases of the default specimen (seed 1; uniaxial at 70, 75, 80, 85, 90% of UCS, triaxial at
# sigma3 = 5 MPa with sigma1 = 55 and 60 MPa and at 10 MPa with 65 MPa; two threads' worth, about 10
# minutes on 2 cores), then `rockcreep fit-fem` twice and prints what each predicts:
#   uniaxial: fitted on 70% and 90%, every other run held out;
#   shipped:  fitted on 70%, 90% and triaxial 5/60 (so that confinement is determined), the rest held out.
#   scripts/fit_fem_default.sh [build dir] [output folder]
set -euo pipefail
build=${1:-build}
out=${2:-runs/fit_fem_default}
mkdir -p "$out/runs"
cases=(creep_uniaxial_70 creep_uniaxial_90 triaxial_creep_5_60 creep_uniaxial_75 creep_uniaxial_80 creep_uniaxial_85
       triaxial_creep_5_55 triaxial_creep_10_65)
pids=()
run() {
  local c=$1
  [[ -f "$out/runs/$c/summary.json" ]] && return 0
  "$build/rockcreep" run "validation/cases/$c.yaml" --out "$out/runs/$c" --force --threads 1 \
    --specimens "$out/specimens" > "$out/runs/$c.log" 2>&1
}
# The first run builds and stores the seed-1 specimen; the others take it from the store, two at a time.
run "${cases[0]}"
for ((i = 1; i < ${#cases[@]}; i += 2)); do
  run "${cases[i]}" &
  pids=($!)
  if ((i + 1 < ${#cases[@]})); then run "${cases[i + 1]}"; fi
  wait "${pids[@]}"
done
r=$out/runs
"$build/rockcreep" fit-fem "$r/creep_uniaxial_70" "$r/creep_uniaxial_90" \
  --predict "$r/creep_uniaxial_75" "$r/creep_uniaxial_80" "$r/creep_uniaxial_85" "$r/triaxial_creep_5_55" \
  "$r/triaxial_creep_5_60" "$r/triaxial_creep_10_65" \
  --out "$out/uniaxial_fit.yaml" --force --damage-law exponential 2>&1 | tee "$out/uniaxial_fit.log" | grep -v iteration
"$build/rockcreep" fit-fem "$r/creep_uniaxial_70" "$r/creep_uniaxial_90" "$r/triaxial_creep_5_60" \
  --predict "$r/creep_uniaxial_75" "$r/creep_uniaxial_80" "$r/creep_uniaxial_85" "$r/triaxial_creep_5_55" \
  "$r/triaxial_creep_10_65" \
  --out "$out/xu2024_sandstone_fem_fit.yaml" --force --damage-law exponential 2>&1 | tee "$out/shipped_fit.log" |
  grep -v iteration
echo "fit_fem_default: material files $out/uniaxial_fit.yaml and $out/xu2024_sandstone_fem_fit.yaml"
