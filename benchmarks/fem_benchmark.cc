// FEM benchmarks (Google Benchmark; scripts/bench_fem.sh runs them with the 3D runs on 1 and 2 ranks):
//   BM_MaterialPointCreepToFailure  one creep curve to failure with the 0-D ARKODE driver (target <= 50 ms)
//   BM_CylinderCreepToFailure       the same curve on the 3D cylinder, one rank (Q1, refinements as arg)
//   BM_LawUpdate                    one backward-Euler step of the law with its tangent at a creeping,
//                                   damaging point (what the 3D assembly calls at every quadrature point)
// The law is the seed-fitted one of validation/cases/fem_*.yaml at 80% of 44.31 MPa.
//   build/benchmarks/bench_fem_benchmark --benchmark_filter=MaterialPoint
#include <benchmark/benchmark.h>

#include <limits>

#include "fem/law.h"
#include "fem/material_point.h"
#include "fem/run.h"
#include "fem_test_util.h"  // tests/fem: the seed-fitted law of validation/cases/fem_*.yaml

using namespace rockcreep::fem;

namespace {

Config seed_fit_creep(double sigma1) {
  Config c;
  c.material = testing::seed_fit_material();
  c.solver.initial_timestep = 1;
  c.solver.max_timestep = 86400;
  Stage load;
  load.kind = StageKind::LoadStress;
  load.target_axial_stress = sigma1;
  load.stress_rate = 1e6;
  Stage hold;
  hold.kind = StageKind::Hold;
  hold.until_failure = true;
  c.protocol = {load, hold};
  return c;
}

struct Quiet : Observer {};

void BM_MaterialPointCreepToFailure(benchmark::State &state) {
  const Config c = seed_fit_creep(0.8 * 44.31e6);
  Result r;
  for (auto _ : state) {
    Quiet q;
    r = run_material_point(c, q);
    benchmark::DoNotOptimize(r);
  }
  state.counters["t_f_s"] = r.time_to_failure;
  state.counters["steps"] = static_cast<double>(r.steps);
}
BENCHMARK(BM_MaterialPointCreepToFailure)->Unit(benchmark::kMillisecond);

// A point in the 80% UCS hold: uniaxial strain of the elastic response plus creep, damage 0.3, steps of
// 700 s as the 3D run takes them in tertiary creep.
void BM_LawUpdate(benchmark::State &state) {
  const Config c = seed_fit_creep(0.8 * 44.31e6);
  const ViscoplasticDamageLaw law(c.material);
  const double sigma = -0.8 * 44.31e6, E = c.material.youngs_modulus, nu = c.material.poisson_ratio;
  LawState old;
  old.damage = 0.3;
  Strain strain;
  strain[0][0] = sigma / E / (1 - old.damage) - 1e-3;
  strain[1][1] = strain[2][2] = -nu * sigma / E / (1 - old.damage) + 1e-3;
  old.viscoplastic_strain[0][0] = -0.9e-3;
  old.viscoplastic_strain[1][1] = old.viscoplastic_strain[2][2] = 0.9e-3;
  // Arg 0: the return map starts from 0; arg 1: from the answer perturbed by 1% (as the 3D assembly
  // starts it, from the point's last increment).
  const double guess = state.range(0) ? 1.01 * law.update(old, strain, 700).viscoplastic_increment : 0;
  double sum = 0;
  for (auto _ : state) {
    const LawUpdate up = law.update(old, strain, 700, guess);
    sum += up.stress[0][0];
    benchmark::DoNotOptimize(sum);
  }
  const LawUpdate up = law.update(old, strain, 700);
  state.counters["d_gamma"] = up.viscoplastic_increment;
  state.counters["d_damage"] = up.damage_increment;
}
BENCHMARK(BM_LawUpdate)->Arg(0)->Arg(1);

void BM_CylinderCreepToFailure(benchmark::State &state) {
  Config c = seed_fit_creep(0.8 * 44.31e6);
  c.mesh.refinements = static_cast<int>(state.range(0));
  c.mesh.axial_subdivisions = static_cast<int>(state.range(1));
  Result r;
  for (auto _ : state) {
    Quiet q;
    r = run(c, q);
    benchmark::DoNotOptimize(r);
  }
  state.counters["dofs"] = static_cast<double>(r.dofs);
  state.counters["t_f_s"] = r.time_to_failure;
  state.counters["steps"] = static_cast<double>(r.steps);
}
BENCHMARK(BM_CylinderCreepToFailure)->Args({2, 2})->Args({3, 3})->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
