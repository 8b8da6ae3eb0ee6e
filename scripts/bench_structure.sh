#!/usr/bin/env bash
# Strong scaling of the FEM on a structure: a 3D slice of a tunnel (Q1, about a million unknowns by
# default) excavated in one elastic step of the fitted sandstone, on 1 and then on 2 MPI ranks. Prints
# the unknowns, wall time, Newton and Krylov (GAMG-preconditioned) iterations and rank 0's peak memory
# for each, and the speed-up.
#   scripts/bench_structure.sh BUILD_DIR [SLICE_CELLS=20] [CIRCUMFERENTIAL_CELLS=64] [REFINEMENTS=1]
set -euo pipefail
build=$(cd "$1" && pwd)
slices=${2:-20}
around=${3:-64}
refine=${4:-1}
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/slice.yaml" <<CASE
name: bench_tunnel_slice
structure:
  type: opening
  radius: 3 m
  domain: 20
  axis: horizontal
  azimuth: 90 deg
  mesh: {circumferential_cells: $around, refinements: $refine, degree: 1}
  slice: {thickness: 6 m, cells: $slices}
in_situ: {sigma_v: 19 MPa, sigma_H: 16 MPa, sigma_h: 7 MPa}
material: $src/validation/materials/xu2024_sandstone_fem_fit.yaml
protocol:
  - excavate: {duration: 1 s}
fem: {solver: {min_steps_per_ramp: 1, initial_timestep: 1 s}}
output: {report_times: [1 s]}
CASE
mpi="OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe --bind-to none"
declare -A wall
for ranks in 1 2; do
  prefix=""
  [[ $ranks -gt 1 ]] && prefix="$mpi -np $ranks"
  start=$(date +%s.%N)
  bash -c "$prefix $build/rockcreep run $work/slice.yaml --out $work/np$ranks" > "$work/np$ranks.log" 2>&1 ||
    { tail -20 "$work/np$ranks.log"; exit 1; }
  end=$(date +%s.%N)
  wall[$ranks]=$(/usr/bin/python3 -c "print($end - $start)")
  /usr/bin/python3 - "$work/np$ranks/summary.json" "$ranks" "${wall[$ranks]}" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"ranks {sys.argv[2]}: {s['dofs']} unknowns ({s['dofs'] // int(sys.argv[2])} per rank), command {float(sys.argv[3]):.1f} s, "
      f"engine {s['wall_time_s']:.1f} s, {s['newton_iterations']} Newton and {s['linear_iterations']} Krylov iterations, "
      f"rank 0 peak memory {s['peak_memory_rank0_MiB']:.0f} MiB")
PY
done
/usr/bin/python3 -c "print(f'speed-up 1 -> 2 ranks (command wall time): {${wall[1]} / ${wall[2]}:.2f}x')"
