// What a history table costs to read (analysis/): the creep rates of a curve of N samples (a sliding
// line fit about every sample for the minimum rate, one over the middle third for the secondary rate),
// as fit-fem reads them for every 0-D curve of every evaluation.
//   build/benchmarks/bench_analysis
// Figures: "items_per_second" is samples per second.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "analysis/creep.h"
#include "analysis/line_fit.h"

namespace ra = rockcreep::analysis;

namespace {

// Primary, secondary and tertiary creep to t_f = 1e6 s, sampled densely at both ends.
void curve(int n, std::vector<double> &t, std::vector<double> &axial, std::vector<double> &lateral) {
  const double t_f = 1e6;
  t.clear(), axial.clear(), lateral.clear();
  for (int i = 0; i < n; ++i) {
    const double u = 0.9995 * t_f * (1 - std::cos(M_PI * i / (n - 1))) / 2;
    const double e = 1e-3 * (1 - std::exp(-u / 2e4)) + 1e-9 * u - 2e-4 * std::log1p(-u / t_f);
    t.push_back(u), axial.push_back(e), lateral.push_back(-0.3 * e);
  }
}

void BM_CreepRates(benchmark::State &state) {
  std::vector<double> t, a, l;
  curve(static_cast<int>(state.range(0)), t, a, l);
  for (auto _ : state) benchmark::DoNotOptimize(ra::creep_rates(t, a, l, 1e6, 0.05));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_CreepRates)->Arg(200)->Arg(1000)->Arg(4000);

void BM_LineFit(benchmark::State &state) {
  std::vector<double> t, a, l;
  curve(static_cast<int>(state.range(0)), t, a, l);
  for (auto _ : state) benchmark::DoNotOptimize(ra::fit_line(t, a));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_LineFit)->Arg(10)->Arg(100);

}  // namespace

BENCHMARK_MAIN();
