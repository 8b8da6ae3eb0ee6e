#!/usr/bin/env bash
# Runs the FEM validation cases of issue 5 on 1 and 2 MPI ranks and prints, per case, the status, time to
# failure, steps and wall time of each, and how far the 2-rank t_f and final axial strain are from the
# 1-rank ones (they should agree within the solver tolerances).
# Usage: scripts/fem_validation_runs.sh [build-dir] [case ...]   (default build dir: build, FEM on)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
exe=$build/rockcreep
[[ -x $exe ]] || { echo "fem_validation_runs: no $exe (build with -DROCKCREEP_WITH_FEM=ON)" >&2; exit 2; }
cases=("$@")
[[ ${#cases[@]} -gt 0 ]] || cases=(fem_creep_uniaxial_70 fem_creep_uniaxial_80 fem_creep_uniaxial_90 fem_multistage_step
  fem_triaxial_creep_5_50 fem_triaxial_creep_10_55)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpirun=(mpirun --oversubscribe --bind-to none --mca mpi_yield_when_idle 1)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for c in "${cases[@]}"; do
  f=validation/cases/$c.yaml
  "$exe" run "$f" --out "$out/${c}_np1" >/dev/null 2>&1 || true
  "${mpirun[@]}" -np 2 "$exe" run "$f" --out "$out/${c}_np2" >/dev/null 2>&1 || true
  /usr/bin/python3 - "$out/${c}_np1" "$out/${c}_np2" "$c" <<'PY'
import h5py, json, sys
def load(d):
    s = json.load(open(d + '/summary.json'))
    ax = h5py.File(d + '/histories.h5', 'r')['fem']['axial_strain'][-1]
    return s, ax
(s1, a1), (s2, a2) = load(sys.argv[1]), load(sys.argv[2])
def tf(s):
    v = s['fem_time_to_failure_s']
    return 'none' if v is None else f'{v:.5g} s'
d_tf = ''
if s1['fem_time_to_failure_s'] and s2['fem_time_to_failure_s']:
    d_tf = f", t_f 2 vs 1 rank {abs(s2['fem_time_to_failure_s'] / s1['fem_time_to_failure_s'] - 1):.2e}"
print(f"{sys.argv[3]}: {s1['fem_dofs']} DoFs; 1 rank: {s1['fem_status']}, t_f {tf(s1)}, {s1['fem_steps']} steps, "
      f"{s1['fem_wall_time_s']:.1f} s; 2 ranks: {s2['fem_status']}, t_f {tf(s2)}, {s2['fem_steps']} steps, "
      f"{s2['fem_wall_time_s']:.1f} s{d_tf}, final axial strain {abs(a2 / a1 - 1):.2e} apart")
PY
done
