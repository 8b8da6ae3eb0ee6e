// DEM throughput on the default specimen (50 x 100 mm, seed Table 2): particle-steps per second on 1 and
// 2 threads while the platens crush the bonded specimen, and the wall time of a full UCS test.
//   build/benchmarks/bench_dem                       all of it
//   build/benchmarks/bench_dem --benchmark_filter=Step  throughput only
//   build/benchmarks/bench_dem --benchmark_filter='Creep/20'  both creep schemes, 20 x 40 mm specimen
//   build/benchmarks/bench_dem --benchmark_filter='Creep/50'  both creep schemes, default specimen (slow)
//   ROCKCREEP_BENCH_SPECIMENS=DIR build/benchmarks/bench_dem --benchmark_filter=ByResolution
//       the size sweep, keeping each bonded specimen in DIR (the ~96,000-ball one takes half an hour of
//       genesis on two cores): a later run reads it and reports the genesis figures of the run that built it
//   build/benchmarks/bench_dem --benchmark_filter=Triad  memory bandwidth, to read the size sweep by
//   build/benchmarks/bench_dem --benchmark_filter=Genesis  genesis of the default specimen, 1, 2, auto
//   threads
// Figures: "items_per_second" is particle-steps per second (balls x steps / wall second).
#include <benchmark/benchmark.h>

#include <malloc.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "dem/checkpoint.h"
#include "dem/engine.h"
#include "dem/genesis.h"
#include "dem/run.h"

using namespace rockcreep::dem;

namespace {

Config default_config() {
  Config c;  // defaults are the seed's Table 2 micro-parameters and the 50 x 100 mm specimen
  c.output.snapshot_count = 0;
  c.solver.threads = 1;
  return c;
}

// Genesis once per specimen diameter (mm, height twice that) per process; each benchmark crushes a copy.
const Engine &bonded_specimen(std::int64_t diameter_mm = 50) {
  static std::map<std::int64_t, std::unique_ptr<Engine>> engines;
  auto &engine = engines[diameter_mm];
  if (!engine) {
    Config c = default_config();
    c.specimen.diameter = diameter_mm * 1e-3;
    c.specimen.height = 2 * c.specimen.diameter;
    engine = std::make_unique<Engine>(c.material, c.solver);
    build_specimen(*engine, c, [](const std::string &) {});
    engine->choose_timestep();
    engine->walls().lateral.active = false;
  }
  return *engine;
}

// Crushes a copy of the specimen at an axial strain rate (1/s: both platens together) on `threads`, 100
// steps an iteration.
Engine crush(benchmark::State &state, const Engine &specimen, int threads, double strain_rate) {
  Engine e = specimen;
  e.set_threads(threads);
  e.walls().bottom.velocity = 0.5 * strain_rate * e.walls().top.z;
  e.walls().top.velocity = -0.5 * strain_rate * e.walls().top.z;
  for (int s = 0; s < 200; ++s) e.step();  // warm up the neighbour list and caches
  std::int64_t steps = 0;
  for (auto _ : state) {
    e.cycle(100);
    steps += 100;
  }
  state.SetItemsProcessed(steps * static_cast<std::int64_t>(e.balls().size()));
  state.counters["balls"] = static_cast<double>(e.balls().size());
  return e;
}

// Argument: threads (0: automatic, the thread governor choosing the team from the step times).
void BM_DemStep(benchmark::State &state) {
  const Engine e = crush(state, bonded_specimen(), static_cast<int>(state.range(0)), 0.5);  // 0.025 m/s each
  state.counters["interactions"] = static_cast<double>(e.interactions().size());
  state.counters["bonds"] = static_cast<double>(e.bond_count());
  state.counters["threads_used"] = e.threads_for(e.balls().size());
  if (state.range(0) == 0) state.counters["governor_probes"] = static_cast<double>(e.governor().probes());
}
BENCHMARK(BM_DemStep)->Arg(1)->Arg(2)->Arg(0)->UseRealTime()->Unit(benchmark::kMillisecond)->MinTime(3.0);

// Throughput against specimen size, for the automatic thread count (Solver::threads = 0): arguments are the
// diameter in mm and the thread count (0: automatic). Small specimens spend a step's parallel work in less
// time than the threads take to meet, so the automatic count runs them on fewer threads.
void BM_DemStepBySize(benchmark::State &state) {
  const Engine e = crush(state, bonded_specimen(state.range(0)), static_cast<int>(state.range(1)), 1.0);
  state.counters["threads_used"] = e.threads_for(e.balls().size());
  if (state.range(0) == 0) state.counters["governor_probes"] = static_cast<double>(e.governor().probes());
}
BENCHMARK(BM_DemStepBySize)
    ->ArgsProduct({{20, 25, 30, 40}, {1, 2, 0}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

// Heap memory this process holds in allocated blocks (kB; glibc's mallinfo2: blocks freed but kept by the
// allocator do not count, so the growth over a build is what the built object holds).
double heap_in_use_kb() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd) / 1024.0;
}

// The default 50 x 100 mm specimen at a resolution (Specimen::resolution_scale; 1: about 2,600 balls,
// 0.5: 20,800 with Rmin = 1 mm, 0.3: about 96,000), built once per process: its genesis wall time and
// steps, and the memory the bonded specimen holds (the growth of the heap in use while it is built or read).
// With ROCKCREEP_BENCH_SPECIMENS=DIR the bonded specimen is kept in DIR/resolution_R.specimen (R the
// resolution x 1000) in the specimen store's format (dem/checkpoint.h: encode_specimen, keyed by
// specimen_fingerprint, its genesis wall time as the result's wall time) and read from there when present:
// the same specimen bit for bit. A file that cannot be read or was built from another configuration is
// built again; after a change to genesis's code, empty DIR.
struct SizedSpecimen {
  std::unique_ptr<Engine> engine;
  double genesis_s = 0, genesis_steps = 0, memory_kb = 0;
};
const SizedSpecimen &specimen_at(double resolution, int threads) {
  static std::map<double, SizedSpecimen> built;
  SizedSpecimen &s = built[resolution];
  if (!s.engine) {
    Config c = default_config();
    c.specimen.resolution_scale = resolution;
    c.solver.threads = threads;
    namespace fs = std::filesystem;
    const char *dir = std::getenv("ROCKCREEP_BENCH_SPECIMENS");
    const fs::path file =
        dir ? fs::path(dir) / ("resolution_" + std::to_string(std::lround(resolution * 1000)) + ".specimen")
            : fs::path();
    const std::uint64_t key = specimen_fingerprint(c);
    const double before = heap_in_use_kb();
    s.engine = std::make_unique<Engine>(c.material, c.solver);
    bool read = false;
    if (std::ifstream stored{file, std::ios::binary}; dir && stored) {
      std::ostringstream bytes;
      bytes << stored.rdbuf();
      try {
        const BondedSpecimen b = decode_specimen(bytes.str());
        if (b.key != key) throw CheckpointError("built from another configuration");
        restore_engine(*s.engine, b.engine);
        s.genesis_s = b.result.wall_time;
        read = true;
      } catch (const CheckpointError &e) {
        std::fprintf(stderr, "%s: %s; building the specimen again\n", file.c_str(), e.what());
        s.engine = std::make_unique<Engine>(c.material, c.solver);
      }
    }
    if (!read) {
      const auto t0 = std::chrono::steady_clock::now();
      build_specimen(*s.engine, c, [](const std::string &) {});
      s.genesis_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      s.engine->choose_timestep();
      s.engine->walls().lateral.active = false;
      if (dir) {
        BondedSpecimen b;
        b.key = key;
        b.result.wall_time = s.genesis_s;
        b.engine = save_engine(*s.engine);
        fs::create_directories(dir);
        const fs::path part = file.string() + ".part";
        std::ofstream(part, std::ios::binary) << encode_specimen(b);
        fs::rename(part, file);
      }
    }
    s.genesis_steps = static_cast<double>(s.engine->steps());
    s.memory_kb = heap_in_use_kb() - before;
  }
  return s;
}

// The size sweep: particle-steps per second against the number of balls, on the default specimen at a
// resolution. Arguments: resolution x 1000, threads. Counters: balls, interactions (and per ball), time per
// particle-step and per interaction-step, genesis wall time and steps (on the first thread count asked
// for), bytes of memory per ball. A larger specimen has fewer of its balls at the surface, so more
// interactions per ball: the time per interaction-step is the kernel's own growth with size.
void BM_DemStepByResolution(benchmark::State &state) {
  const SizedSpecimen &s = specimen_at(state.range(0) / 1000.0, static_cast<int>(state.range(1)));
  const Engine e = crush(state, *s.engine, static_cast<int>(state.range(1)), 0.5);
  const double balls = static_cast<double>(e.balls().size());
  state.counters["balls"] = balls;
  const double interactions = static_cast<double>(e.interactions().size());
  state.counters["interactions"] = interactions;
  state.counters["per_ball"] = interactions / balls;
  // Seconds per particle-step and per interaction-step (printed with an SI prefix: 130n is 130 ns).
  state.counters["s_per_ball_step"] = benchmark::Counter(
      balls * 100, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["s_per_pair_step"] = benchmark::Counter(
      interactions * 100, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["genesis_s"] = s.genesis_s;
  state.counters["genesis_steps"] = s.genesis_steps;
  state.counters["bytes_per_ball"] = s.memory_kb * 1024.0 / balls;
}
BENCHMARK(BM_DemStepByResolution)
    ->ArgsProduct({{1000, 500, 300}, {2, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

// The machine's memory bandwidth, to read the size sweep by: a[i] = 0.999 a[i] + b[i] over two arrays of
// 256 MB (far larger than the caches) on `threads` threads (the argument); bytes counted: a and b read and
// a written, each pass.
void BM_MemoryTriad(benchmark::State &state) {
  const std::size_t n = std::size_t{32} << 20;
  std::vector<double> a(n, 1.0), b(n, 2.0);
  [[maybe_unused]] const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t i = 0; i < n; ++i) a[i] = 0.999 * a[i] + b[i];
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * 3 * n * sizeof(double)));
}
BENCHMARK(BM_MemoryTriad)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

// Genesis of the default specimen on 1 and 2 threads (0: automatic): wall time, the steps after the
// compaction (the compaction's own, on an engine of its own, are not counted) and the balls; the specimen
// is the same bit for bit on any thread count.
void BM_Genesis(benchmark::State &state) {
  Config c = default_config();
  c.solver.threads = static_cast<int>(state.range(0));
  double steps = 0, balls = 0;
  for (auto _ : state) {
    Engine e(c.material, c.solver);
    const GenesisReport rep = build_specimen(e, c, [](const std::string &) {});
    steps = static_cast<double>(e.steps()), balls = static_cast<double>(e.balls().size());
    benchmark::DoNotOptimize(rep);
  }
  state.counters["steps_after_compaction"] = steps;
  state.counters["balls"] = balls;
}
BENCHMARK(BM_Genesis)->Arg(1)->Arg(2)->Arg(0)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

void BM_DemUcsFull(benchmark::State &state) {
  Config c = default_config();
  c.solver.threads = static_cast<int>(state.range(0));
  Stage s;
  s.kind = StageKind::LoadStrain;
  s.axial_strain_rate = 0.5;
  c.protocol = {s};
  Result r;
  for (auto _ : state) {
    Observer quiet;
    r = run(c, quiet);
  }
  state.counters["ucs_MPa"] = r.peak_axial_stress / 1e6;
  state.counters["E_GPa"] = r.youngs_modulus / 1e9;
  state.counters["nu"] = r.poisson_ratio;
  state.counters["steps"] = static_cast<double>(r.steps);
  state.counters["balls"] = r.balls;
}
BENCHMARK(BM_DemUcsFull)->Arg(1)->Arg(2)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

// Creep to failure at 80% of the specimen's strength with the PSC schemes (the benchmark of the creep
// issue): wall time, mechanical steps in the hold, creep steps, time to failure. Arguments: specimen
// diameter in mm (height twice that), scheme (0 reference, 1 fast, 2 rapid). The specimen's UCS is
// measured first.
void BM_DemCreep(benchmark::State &state) {
  Config c = default_config();
  c.solver.threads = 2;
  c.specimen.diameter = state.range(0) * 1e-3;
  c.specimen.height = 2 * c.specimen.diameter;
  c.specimen.seed = 7;
  static std::map<std::int64_t, double> ucs;
  if (!ucs.count(state.range(0))) {
    Stage s;
    s.kind = StageKind::LoadStrain;
    s.axial_strain_rate = 0.5;
    c.protocol = {s};
    Observer quiet;
    ucs[state.range(0)] = run(c, quiet).peak_axial_stress;
  }
  static const char *const schemes[] = {"reference", "fast", "rapid"};
  c.solver.creep_scheme = schemes[state.range(1)];
  Stage ramp;
  ramp.kind = StageKind::LoadStress;
  ramp.target_axial_stress = 0.8 * ucs[state.range(0)];
  ramp.axial_strain_rate = 0.5;
  Stage hold;
  hold.kind = StageKind::Hold;
  hold.until_failure = true;
  hold.duration = 1e13;
  c.protocol = {ramp, hold};
  Result r;
  for (auto _ : state) {
    Observer quiet;
    r = run(c, quiet);
  }
  state.SetLabel(c.solver.creep_scheme);
  state.counters["ucs_MPa"] = ucs[state.range(0)] / 1e6;
  state.counters["time_to_failure_s"] = r.time_to_failure;
  state.counters["creep_steps"] = static_cast<double>(r.creep_steps);
  state.counters["hold_mech_steps"] = static_cast<double>(r.creep_mechanical_steps);
  state.counters["cracks"] = static_cast<double>(r.cracks_tensile + r.cracks_shear);
  state.counters["balls"] = r.balls;
}
BENCHMARK(BM_DemCreep)
    ->Args({20, 0})
    ->Args({20, 1})
    ->Args({20, 2})
    ->Args({50, 0})
    ->Args({50, 1})
    ->Args({50, 2})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
