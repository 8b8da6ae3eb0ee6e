// FEM benchmarks (Google Benchmark; scripts/bench_fem.sh runs them with the 3D runs on 1 and 2 ranks):
//   BM_MaterialPointCreepToFailure  one creep curve to failure with the 0-D ARKODE driver (target <= 50 ms)
//   BM_CylinderCreepToFailure       the same curve on the 3D cylinder, one rank (Q1, refinements as arg)
// The law is the seed-fitted one of validation/cases/fem_*.yaml at 80% of 44.31 MPa.
//   build/benchmarks/bench_fem_benchmark --benchmark_filter=MaterialPoint
#include <benchmark/benchmark.h>

#include <limits>

#include "fem/material_point.h"
#include "fem/run.h"

using namespace rockcreep::fem;

namespace {

Config seed_fit_creep(double sigma1) {
  Config c;
  Material &m = c.material;
  m.stress_law = CreepStressLaw::Exponential;
  m.creep_rate = 1.355e-8;
  m.stress_sensitivity = 15;
  m.creep_threshold = 22e6;
  m.pressure_sensitivity = 0.6;
  m.dilatancy = 1.875;
  m.damage_rate = 0.0035;
  m.damage_exponent = 4;
  m.damage_power = 2;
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
