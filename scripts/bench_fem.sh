#!/usr/bin/env bash
# FEM benchmark figures (issue 5): prints one line per measurement.
#   1. the 0-D material-point creep curve to failure (Google Benchmark, median of 5; target <= 50 ms);
#   2. a 3D creep curve to failure on 1 and 2 MPI ranks (validation/cases/fem_bench_creep.yaml,
#      25,275 DoFs; target <= 60 s on 2 cores);
#   3. the CalculiX comparison problem on 1 and 2 ranks (validation/cases/fem_calculix_norton.yaml:
#      33 MPa, elastic + Norton n = 3, 1e5 s), with its error against the closed form (target 0.5%) and
#      the speed-up over CalculiX's 137 s;
#   4. time integration (fem.solver.time_integration): the benchmark's t_f error against the 0-D ARKODE
#      driver (its frictionless ends make it homogeneous) with backward Euler at the default step caps and
#      the trapezoidal rule at 1x, 4x and 8x the caps, with the hold's steps and wall time.
# Usage: scripts/bench_fem.sh [build-dir] [section...]   (default: build, all sections 1 2 3 4; needs the FEM)
# Wall times are of the whole command, MPI start included; on a machine busy with other work they are
# upper bounds.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
sections=" ${*:-1 2 3 4} "
want() { [[ $sections == *" $1 "* ]]; }
exe=$build/rockcreep
bench=$build/benchmarks/bench_fem_benchmark
[[ -x $exe ]] || { echo "bench_fem: no $exe (build with -DROCKCREEP_WITH_FEM=ON)" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpirun=(mpirun --oversubscribe --bind-to none --mca mpi_yield_when_idle 1)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

if want 1 && [[ -x $bench ]]; then
  "$bench" --benchmark_filter=MaterialPoint --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_format=console 2>/dev/null | grep -E "median|mean" |
    sed 's/^/material point (0-D ARKODE, creep to failure): /'
elif want 1; then
  echo "bench_fem: no $bench, material-point benchmark skipped" >&2
fi

# run <case> <ranks>: runs the case, prints DoFs, steps, t_f, FEM wall time and command wall time.
run() {
  local case=$1 ranks=$2 dir=$out/$(basename "$1" .yaml)_np$2 start end
  start=$(date +%s.%N)
  if [[ $ranks == 1 ]]; then
    "$exe" run "$case" --out "$dir" >/dev/null 2>&1
  else
    "${mpirun[@]}" -np "$ranks" "$exe" run "$case" --out "$dir" >/dev/null 2>&1
  fi
  end=$(date +%s.%N)
  /usr/bin/python3 - "$dir" "$ranks" "$start" "$end" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1] + '/summary.json'))
tf = d['fem_time_to_failure_s']
print(f"{d['case']}: {sys.argv[2]} rank(s), {d['fem_dofs']} DoFs, {d['fem_steps']} steps, status {d['fem_status']}, "
      f"t_f {tf if tf is None else f'{tf:.6g} s'}, FEM wall {d['fem_wall_time_s']:.2f} s, command {float(sys.argv[4]) - float(sys.argv[3]):.2f} s")
EOF
}

if want 2; then for ranks in 1 2; do run validation/cases/fem_bench_creep.yaml $ranks; done; fi

for ranks in 1 2; do
  want 3 || break
  run validation/cases/fem_calculix_norton.yaml $ranks
  /usr/bin/python3 - "$out/fem_calculix_norton_np$ranks" <<'EOF'
import h5py, json, sys
# Closed form of the case: sigma = 33 MPa, E = 12.4 GPa, nu = 0.29, A = 1e-7 1/s, sigma_ref = 47.27 MPa, n = 3.
sigma, E, nu, A, ref = 33e6, 12.4e9, 0.29, 1e-7, 47.27e6
rate = A * (sigma / ref) ** 3
g = h5py.File(sys.argv[1] + '/histories.h5', 'r')['fem']
t, ax, lat, st = g['time'][:], g['axial_strain'][:], g['lateral_strain'][:], g['stage'][:]
t_hold = t[st == 0][-1]  # end of the 0.033 s ramp
hold = st == 1
worst_ax = max(abs(a - (sigma / E + rate * (x - t_hold))) / (sigma / E + rate * (x - t_hold)) for x, a in zip(t[hold], ax[hold]))
creep = ax[-1] - sigma / E
print(f"  closed form: axial strain {ax[-1]:.6e} vs {sigma / E + rate * (t[-1] - t_hold):.6e} (worst over the hold "
      f"{100 * worst_ax:.3g}%), creep strain error {100 * abs(creep / (rate * (t[-1] - t_hold)) - 1):.3g}%, lateral "
      f"{lat[-1]:.6e} vs {-nu * sigma / E - rate * (t[-1] - t_hold) / 2:.6e}; "
      f"{int(hold.sum())} hold steps; CalculiX 137 s -> speed-up {137 / json.load(open(sys.argv[1] + '/summary.json'))['fem_wall_time_s']:.1f}x (FEM wall)")
EOF
done

if want 4; then
  # The reference t_f: the 0-D driver at rtol 1e-9 (BM_MaterialPointCreepToFailure: the same law and load).
  ref=$("$bench" --benchmark_filter=MaterialPoint --benchmark_format=json 2>/dev/null |
    /usr/bin/python3 -c 'import json, sys; print(json.load(sys.stdin)["benchmarks"][0]["t_f_s"])')
  for variant in "backward_euler 1" "trapezoidal 1" "trapezoidal 4" "trapezoidal 8"; do
    set -- $variant
    c=$out/ti_$1_$2.yaml
    caps="max_inelastic_increment: $(/usr/bin/python3 -c "print(1e-4 * $2)"), max_damage_increment: $(/usr/bin/python3 -c "print(0.02 * $2)")"
    sed "s/solver: {initial_timestep: 1 s, max_timestep: 1 d}/solver: {initial_timestep: 1 s, max_timestep: 1 d, time_integration: $1, $caps}/" \
      validation/cases/fem_bench_creep.yaml > "$c"
    "$exe" run "$c" --out "$out/ti_$1_$2" >/dev/null 2>&1
    /usr/bin/python3 - "$out/ti_$1_$2" "$ref" "$1" "$2" <<'EOF'
import h5py, json, sys
d = json.load(open(sys.argv[1] + '/summary.json'))
st = h5py.File(sys.argv[1] + '/histories.h5', 'r')['fem']['stage'][:]
tf, ref = d['fem_time_to_failure_s'], float(sys.argv[2])
print(f"time integration {sys.argv[3]}, step caps x{sys.argv[4]}: {int((st == 1).sum())} hold steps, t_f {tf:.6g} s "
      f"(0-D {ref:.6g} s): error {100 * (tf / ref - 1):+.3f}%, FEM wall {d['fem_wall_time_s']:.1f} s")
EOF
  done
fi
