// Creep-scheme benchmark (issue: PSC creep, deliverable 3): runs the reference and the fast PSC schemes
// to failure on one specimen at each stress level and prints, per level, both schemes' time to failure,
// crack counts, creep steps, mechanical steps in the hold and wall time, then the ratio of mechanical
// steps and the relative differences, against the targets (>= 10x fewer steps, t_f and final crack count
// within 10%).
//
//   build/benchmarks/bench_creep_schemes                       default specimen, 70/80/90% UCS (~1.5 h)
//   build/benchmarks/bench_creep_schemes --diameter 20 --seed 7 --levels 0.8     small specimen (~1 min)
//   options: --levels a,b,...  --threads N  --diameter MM  --seed S  --ucs PA (skip the UCS run)
//            --schemes reference,fast (the first is the baseline)
//
// The UCS is measured first on the same specimen (strain ramp at 0.5/s), unless --ucs is given.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "dem/run.h"

using namespace rockcreep::dem;

namespace {

std::vector<std::string> split(const std::string &s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

struct Row {
  Result r;
  double wall = 0;
};

int usage(const char *why) {
  std::fprintf(stderr,
               "bench_creep_schemes: %s\nusage: bench_creep_schemes [--levels 0.7,0.8,0.9] [--threads N] "
               "[--diameter MM] [--seed S] [--ucs PA] [--schemes reference,fast]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char **argv) {
  std::vector<double> levels = {0.7, 0.8, 0.9};
  std::vector<std::string> schemes = {"reference", "fast"};
  int threads = 2, seed = 1;
  double diameter_mm = 50, ucs = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(("missing value after " + a).c_str());
    const std::string v = argv[++i];
    if (a == "--levels") {
      levels.clear();
      for (const auto &x : split(v)) levels.push_back(std::atof(x.c_str()));
    } else if (a == "--threads") {
      threads = std::atoi(v.c_str());
    } else if (a == "--diameter") {
      diameter_mm = std::atof(v.c_str());
    } else if (a == "--seed") {
      seed = std::atoi(v.c_str());
    } else if (a == "--ucs") {
      ucs = std::atof(v.c_str());
    } else if (a == "--schemes") {
      schemes = split(v);
    } else {
      return usage(("unknown option " + a).c_str());
    }
  }
  if (schemes.size() < 2) return usage("--schemes needs a baseline and at least one other scheme");
  for (double l : levels)
    if (!(l > 0 && l < 1)) return usage("--levels: each level is a fraction of UCS in (0, 1)");

  Config c;
  c.specimen.diameter = diameter_mm * 1e-3;
  c.specimen.height = 2 * c.specimen.diameter;
  c.specimen.seed = seed;
  c.solver.threads = threads;
  c.output.snapshot_count = 0;
  Observer quiet;
  if (ucs <= 0) {
    Stage s;
    s.kind = StageKind::LoadStrain;
    s.axial_strain_rate = 0.5;
    c.protocol = {s};
    ucs = run(c, quiet).peak_axial_stress;
  }
  std::printf("specimen %.0f x %.0f mm, seed %d, UCS %.4g MPa, %d threads\n", diameter_mm, 2 * diameter_mm,
              seed, ucs / 1e6, threads);
  std::printf("%-6s %-10s %-8s %12s %7s %7s %7s %12s %13s %9s\n", "level", "scheme", "status", "t_f (s)",
              "tensile", "shear", "total", "creep steps", "hold mech st", "wall (s)");
  bool all_met = true;
  for (double level : levels) {
    std::vector<Row> rows;
    for (const auto &name : schemes) {
      c.solver.creep_scheme = name;
      Stage ramp;
      ramp.kind = StageKind::LoadStress;
      ramp.target_axial_stress = level * ucs;
      Stage hold;
      hold.kind = StageKind::Hold;
      hold.until_failure = true;
      hold.duration = 1e13;
      c.protocol = {ramp, hold};
      const auto t0 = std::chrono::steady_clock::now();
      Row row;
      row.r = run(c, quiet);
      row.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const Result &r = row.r;
      std::printf(
          "%-6.2f %-10s %-8s %12.5g %7lld %7lld %7lld %12lld %13lld %9.1f\n", level, name.c_str(),
          to_string(r.status), r.time_to_failure, static_cast<long long>(r.cracks_tensile),
          static_cast<long long>(r.cracks_shear), static_cast<long long>(r.cracks_tensile + r.cracks_shear),
          static_cast<long long>(r.creep_steps), static_cast<long long>(r.creep_mechanical_steps), row.wall);
      std::fflush(stdout);
      rows.push_back(row);
    }
    const Result &b = rows[0].r;
    for (std::size_t k = 1; k < rows.size(); ++k) {
      const Result &r = rows[k].r;
      const double ratio =
          static_cast<double>(b.creep_mechanical_steps) / std::max<std::int64_t>(1, r.creep_mechanical_steps);
      const double dt = b.time_to_failure > 0 ? r.time_to_failure / b.time_to_failure - 1 : 0;
      const double nb = static_cast<double>(b.cracks_tensile + b.cracks_shear);
      const double dc = nb > 0 ? (r.cracks_tensile + r.cracks_shear) / nb - 1 : 0;
      const bool met = ratio >= 10 && std::abs(dt) <= 0.1 && std::abs(dc) <= 0.1 && r.status == b.status;
      all_met = all_met && met;
      std::printf(
          "%-6.2f %s vs %s: %.1fx fewer hold mechanical steps, %.1fx less wall time, t_f %+.1f%%, "
          "cracks %+.1f%% -> %s\n",
          level, schemes[k].c_str(), schemes[0].c_str(), ratio, rows[0].wall / rows[k].wall, 100 * dt,
          100 * dc, met ? "targets met" : "TARGETS MISSED");
    }
  }
  return all_met ? 0 : 1;
}
