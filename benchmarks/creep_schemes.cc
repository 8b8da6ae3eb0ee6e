// Creep-scheme benchmark: runs a baseline PSC scheme (the reference) and one or more others to failure on
// the same specimens at each stress level, over one or more packing seeds, and prints per run each scheme's
// time to failure, crack counts, creep steps, mechanical steps in the hold and wall time; then per level
// the means over the seeds with their seed-to-seed scatter, the ratio of hold mechanical steps (summed
// over the seeds) and the relative differences of the means, against the targets.
//
//   build/benchmarks/bench_creep_schemes                       Table 2's material, default specimen, seed 1
//   build/benchmarks/bench_creep_schemes --case validation/cases/ucs.yaml --seeds 1,2,3,4,5
//       --cache runs/creep_reference.csv                        the case's (calibrated) material, 5 seeds
//   build/benchmarks/bench_creep_schemes --diameter 20 --seed 7 --levels 0.8     small specimen (~1 min)
//   options: --levels a,b,...  --threads N  --diameter MM  --seeds S1,S2,..  --ucs PA (skip the UCS runs)
//            --case FILE (specimen, material, genesis and solver from a case file; its protocol is not
//            used)  --schemes reference,fast (the first is the baseline)  --cache FILE
//            --target-ratio R (default 50)  --cached-baseline-only 1 (a seed and level whose baseline
//            is not in the cache is left out instead of run)
//
// The UCS is measured first on each specimen (strain ramp at 0.5/s), unless --ucs is given; each level is
// a fraction of that specimen's own UCS. With --cache, the baseline's and the UCS runs' results are read
// from FILE when a row with the same configuration, seed, level and scheme is there, and appended to it
// otherwise: the reference takes ~1.4 million mechanical steps at 70% on the default specimen, so later
// rounds run only the schemes being compared. Rows carry the build that made them (coupling/version.h).
//
// Targets (issue 16): hold mechanical steps >= R x fewer than the baseline, mean t_f within 10% and mean
// crack count within 5% of the baseline's; both crack counts are judged: the hold's cracks up to t_f
// (before the collapse) and all cracks at the end. Beside each difference of the means, in brackets, the
// standard error of the mean of the per-seed differences (x / x_baseline - 1 on the same specimen), which
// says how far the seeds resolve it (one specimen's t_f is chaotic).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "coupling/case.h"
#include "coupling/version.h"
#include "dem/run.h"

using namespace rockcreep;
using namespace rockcreep::dem;

namespace {

std::vector<std::string> split(const std::string &s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

// What one run gives the comparison (and what the cache keeps).
struct Row {
  std::string status;
  double t_f = -1, ucs = 0, wall = 0;
  long long cracks = 0, before_collapse = 0, creep_steps = 0, hold_steps = 0;
};

Row row_of(const Result &r, double wall) {
  Row w;
  w.status = to_string(r.status);
  w.t_f = r.time_to_failure;
  w.ucs = r.peak_axial_stress;
  w.wall = wall;
  w.cracks = r.cracks_tensile + r.cracks_shear;
  w.before_collapse = r.creep_cracks_before_collapse;
  w.creep_steps = r.creep_steps;
  w.hold_steps = r.creep_mechanical_steps;
  return w;
}

// The cache: one CSV row per run, "config,seed,level,scheme,status,t_f,ucs,wall,cracks,before_collapse,
// creep_steps,hold_steps,build".
class Cache {
 public:
  explicit Cache(std::string file) : file_(std::move(file)) {
    if (file_.empty()) return;
    std::ifstream in(file_);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      const auto f = split(line);
      if (f.size() < 12) continue;
      Row w;
      w.status = f[4];
      w.t_f = std::atof(f[5].c_str());
      w.ucs = std::atof(f[6].c_str());
      w.wall = std::atof(f[7].c_str());
      w.cracks = std::atoll(f[8].c_str());
      w.before_collapse = std::atoll(f[9].c_str());
      w.creep_steps = std::atoll(f[10].c_str());
      w.hold_steps = std::atoll(f[11].c_str());
      rows_[key(f[0], std::atoi(f[1].c_str()), std::atof(f[2].c_str()), f[3])] = w;
    }
  }
  bool find(const std::string &config, int seed, double level, const std::string &scheme, Row &w) const {
    const auto it = rows_.find(key(config, seed, level, scheme));
    if (it == rows_.end()) return false;
    w = it->second;
    return true;
  }
  void add(const std::string &config, int seed, double level, const std::string &scheme, const Row &w) {
    rows_[key(config, seed, level, scheme)] = w;
    if (file_.empty()) return;
    const bool fresh = !std::ifstream(file_).good();
    std::ofstream out(file_, std::ios::app);
    if (fresh)
      out << "# bench_creep_schemes cache: config,seed,level,scheme,status,t_f_s,ucs_pa,wall_s,cracks,"
             "cracks_before_collapse,creep_steps,hold_mechanical_steps,build\n";
    std::string build = coupling::build_id();
    std::replace(build.begin(), build.end(), ',', ';');
    char buf[512];
    std::snprintf(buf, sizeof buf, "%s,%d,%.4f,%s,%s,%.17g,%.17g,%.3f,%lld,%lld,%lld,%lld,%s\n",
                  config.c_str(), seed, level, scheme.c_str(), w.status.c_str(), w.t_f, w.ucs, w.wall,
                  w.cracks, w.before_collapse, w.creep_steps, w.hold_steps, build.c_str());
    out << buf;
  }

 private:
  static std::string key(const std::string &config, int seed, double level, const std::string &scheme) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "|%d|%.4f|", seed, level);
    return config + buf + scheme;
  }
  std::string file_;
  std::map<std::string, Row> rows_;
};

// The configuration's fingerprint, so that a changed material, specimen, genesis or solver key does not
// reuse cached rows: a hash of the resolved case's DEM part without what the benchmark sets itself (the
// protocol, the seed, the thread count) and without the creep_* solver keys, so that a new scheme's keys
// do not invalidate the baseline's rows.
std::size_t fingerprint(const std::string &resolved) {
  std::stringstream in(resolved);
  std::string line, kept, section;
  while (std::getline(in, line)) {
    line = line.substr(0, line.find('#'));  // comments name files by the path they were given by
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (!line.empty() && line[0] != ' ') section = line.substr(0, line.find(':'));
    if (section != "specimen" && section != "material" && section != "dem") continue;
    const auto key =
        line.substr(line.find_first_not_of(' ') == std::string::npos ? 0 : line.find_first_not_of(' '));
    if (key.rfind("seed:", 0) == 0 || key.rfind("threads:", 0) == 0 || key.rfind("creep_", 0) == 0) continue;
    kept += line + "\n";
  }
  return std::hash<std::string>{}(kept) % 1000000007;
}

struct Stats {
  double mean = 0, sd = 0;
};
Stats stats(const std::vector<double> &v) {
  Stats s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

int usage(const char *why) {
  std::fprintf(stderr,
               "bench_creep_schemes: %s\nusage: bench_creep_schemes [--case FILE] [--levels 0.7,0.8,0.9] "
               "[--threads N] [--diameter MM] [--seeds S1,S2,..] [--ucs PA] [--schemes reference,fast] "
               "[--cache FILE] [--target-ratio R] [--cached-baseline-only 1]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char **argv) {
  std::vector<double> levels = {0.7, 0.8, 0.9};
  std::vector<std::string> schemes = {"reference", "fast"};
  std::vector<int> seeds;
  int threads = 2;
  double diameter_mm = 0, ucs_given = 0, target_ratio = 50;
  std::string case_file, cache_file;
  bool cached_only = false;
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
    } else if (a == "--seed" || a == "--seeds") {
      seeds.clear();
      for (const auto &x : split(v)) seeds.push_back(std::atoi(x.c_str()));
    } else if (a == "--ucs") {
      ucs_given = std::atof(v.c_str());
    } else if (a == "--schemes") {
      schemes = split(v);
    } else if (a == "--case") {
      case_file = v;
    } else if (a == "--cache") {
      cache_file = v;
    } else if (a == "--cached-baseline-only") {
      cached_only = v != "0";
    } else if (a == "--target-ratio") {
      target_ratio = std::atof(v.c_str());
    } else {
      return usage(("unknown option " + a).c_str());
    }
  }
  if (schemes.size() < 2) return usage("--schemes needs a baseline and at least one other scheme");
  for (double l : levels)
    if (!(l > 0 && l < 1)) return usage("--levels: each level is a fraction of UCS in (0, 1)");
  for (const auto &s : schemes) {
    try {
      creep_scheme(s);
    } catch (const std::exception &) {
      return usage(("unknown scheme " + s).c_str());
    }
  }

  Config c;
  std::string config_name = "table2";
  if (!case_file.empty()) {
    try {
      const coupling::Case k = coupling::load_case(case_file);
      c = k.dem;
      config_name = k.material_name.empty() ? k.name : k.material_name;
      config_name += "-" + std::to_string(fingerprint(coupling::resolved_yaml(k)));
    } catch (const std::exception &e) {
      std::fprintf(stderr, "bench_creep_schemes: %s\n", e.what());
      return 2;
    }
  }
  if (diameter_mm > 0) {
    c.specimen.diameter = diameter_mm * 1e-3;
    c.specimen.height = 2 * c.specimen.diameter;
  }
  char dims[64];
  std::snprintf(dims, sizeof dims, "-d%.0fx%.0f", c.specimen.diameter * 1e3, c.specimen.height * 1e3);
  config_name += dims;
  if (seeds.empty()) seeds = {static_cast<int>(c.specimen.seed)};
  c.solver.threads = threads;
  c.output.snapshot_count = 0;
  Cache cache(cache_file);
  Observer quiet;
  std::printf("configuration %s, %d threads, build %s\n", config_name.c_str(), threads, coupling::build_id());
  std::fflush(stdout);

  // [level][scheme] -> one row per seed
  std::vector<std::vector<std::vector<Row>>> rows(levels.size(),
                                                  std::vector<std::vector<Row>>(schemes.size()));
  std::printf("%-5s %-6s %-10s %-8s %12s %8s %8s %11s %13s %9s\n", "seed", "level", "scheme", "status",
              "t_f (s)", "cracks", "to t_f", "creep steps", "hold mech st", "wall (s)");
  for (int seed : seeds) {
    c.specimen.seed = seed;
    double ucs = ucs_given;
    if (ucs <= 0) {
      Row w;
      if (!cache.find(config_name, seed, 0, "ucs", w)) {
        Stage s;
        s.kind = StageKind::LoadStrain;
        s.axial_strain_rate = 0.5;
        c.protocol = {s};
        const auto t0 = std::chrono::steady_clock::now();
        const Result r = run(c, quiet);
        w = row_of(r, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        cache.add(config_name, seed, 0, "ucs", w);
      }
      ucs = w.ucs;
    }
    std::printf("seed %d: UCS %.4g MPa\n", seed, ucs / 1e6);
    for (std::size_t l = 0; l < levels.size(); ++l) {
      Row base;
      if (cached_only && !cache.find(config_name, seed, levels[l], schemes[0], base)) {
        std::printf("%-5d %-6.2f %-10s not in the cache: level skipped for this seed\n", seed, levels[l],
                    schemes[0].c_str());
        continue;
      }
      for (std::size_t k = 0; k < schemes.size(); ++k) {
        Row w;
        const bool cached = k == 0 && cache.find(config_name, seed, levels[l], schemes[k], w);
        if (!cached) {
          c.solver.creep_scheme = schemes[k];
          Stage ramp;
          ramp.kind = StageKind::LoadStress;
          ramp.target_axial_stress = levels[l] * ucs;
          Stage hold;
          hold.kind = StageKind::Hold;
          hold.until_failure = true;
          hold.duration = 1e13;
          c.protocol = {ramp, hold};
          const auto t0 = std::chrono::steady_clock::now();
          const Result r = run(c, quiet);
          w = row_of(r, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          if (k == 0) cache.add(config_name, seed, levels[l], schemes[k], w);
        }
        std::printf("%-5d %-6.2f %-10s %-8s %12.5g %8lld %8lld %11lld %13lld %9.1f%s\n", seed, levels[l],
                    schemes[k].c_str(), w.status.c_str(), w.t_f, w.cracks, w.before_collapse, w.creep_steps,
                    w.hold_steps, w.wall, cached ? " (cached)" : "");
        std::fflush(stdout);
        rows[l][k].push_back(w);
      }
    }
  }

  bool all_met = true;
  std::printf("\nmeans over the seeds (seed-to-seed sd)\n");
  for (std::size_t l = 0; l < levels.size(); ++l) {
    if (rows[l][0].empty()) continue;
    std::printf("%-6.2f over %zu seed(s)\n", levels[l], rows[l][0].size());
    auto column = [&](std::size_t k, const std::function<double(const Row &)> &f) {
      std::vector<double> v;
      for (const Row &w : rows[l][k]) v.push_back(f(w));
      return v;
    };
    auto sum = [](const std::vector<double> &v) {
      double s = 0;
      for (double x : v) s += x;
      return s;
    };
    for (std::size_t k = 0; k < schemes.size(); ++k) {
      const Stats tf = stats(column(k, [](const Row &w) { return w.t_f; }));
      const Stats cr = stats(column(k, [](const Row &w) { return static_cast<double>(w.cracks); }));
      const Stats bc = stats(column(k, [](const Row &w) { return static_cast<double>(w.before_collapse); }));
      const Stats hs = stats(column(k, [](const Row &w) { return static_cast<double>(w.hold_steps); }));
      std::printf(
          "%-6.2f %-10s t_f %.4g s (%.2g), cracks %.0f (%.0f), to t_f %.0f (%.0f), hold steps %.0f (%.0f)\n",
          levels[l], schemes[k].c_str(), tf.mean, tf.sd, cr.mean, cr.sd, bc.mean, bc.sd, hs.mean, hs.sd);
    }
    for (std::size_t k = 1; k < schemes.size(); ++k) {
      const auto &b = rows[l][0], &r = rows[l][k];
      bool same_status = true;
      for (std::size_t s = 0; s < b.size(); ++s) same_status = same_status && b[s].status == r[s].status;
      const double ratio =
          sum(column(0, [](const Row &w) { return static_cast<double>(w.hold_steps); })) /
          std::max(1.0, sum(column(k, [](const Row &w) { return static_cast<double>(w.hold_steps); })));
      auto rel = [&](const std::function<double(const Row &)> &f) {
        const double m0 = stats(column(0, f)).mean;
        return m0 != 0 ? stats(column(k, f)).mean / m0 - 1 : 0.0;
      };
      // Standard error of the mean per-seed relative difference (0 with fewer than two seeds).
      auto paired_se = [&](const std::function<double(const Row &)> &f) {
        std::vector<double> d;
        for (std::size_t s = 0; s < b.size(); ++s)
          if (f(b[s]) != 0) d.push_back(f(r[s]) / f(b[s]) - 1);
        return stats(d).sd / std::sqrt(static_cast<double>(std::max<std::size_t>(d.size(), 1)));
      };
      const std::function<double(const Row &)> t_f = [](const Row &w) { return w.t_f; };
      const std::function<double(const Row &)> cracks = [](const Row &w) {
        return static_cast<double>(w.cracks);
      };
      const std::function<double(const Row &)> before = [](const Row &w) {
        return static_cast<double>(w.before_collapse);
      };
      const double dt = rel(t_f), dc = rel(cracks), db = rel(before);
      const double wall = sum(column(0, [](const Row &w) { return w.wall; })) /
                          std::max(1e-9, sum(column(k, [](const Row &w) { return w.wall; })));
      const bool met = ratio >= target_ratio && std::abs(dt) <= 0.1 && std::abs(dc) <= 0.05 &&
                       std::abs(db) <= 0.05 && same_status;
      all_met = all_met && met;
      std::printf(
          "%-6.2f %s vs %s: %.1fx fewer hold mechanical steps, %.1fx less wall time, mean t_f %+.1f%% "
          "(%.1f), cracks %+.1f%% (%.1f), to t_f %+.1f%% (%.1f)%s -> %s\n",
          levels[l], schemes[k].c_str(), schemes[0].c_str(), ratio, wall, 100 * dt, 100 * paired_se(t_f),
          100 * dc, 100 * paired_se(cracks), 100 * db, 100 * paired_se(before),
          same_status ? "" : ", statuses differ", met ? "targets met" : "TARGETS MISSED");
    }
  }
  return all_met ? 0 : 1;
}
