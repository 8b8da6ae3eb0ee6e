// Studies: xu2024.yaml expands into the seed's programme (names, counts, overrides in the right keys,
// levels resolved from the UCS result); bad study files give the one-line error naming file, line and
// key; `rockcreep study` resolves each case's UCS from its own seed's UCS case, skips complete folders
// without touching them, resumes stopped cases, and goes on past a failing case (fake engines, in this
// process); the quick study runs for real, stopped by SIGINT, resumed, then skipped whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "coupling/case.h"
#include "coupling/cli.h"
#include "coupling/study.h"
#include "dem/checkpoint.h"
#include "test_util.h"

namespace rockcreep::coupling {
namespace {

namespace fs = std::filesystem;
using testing::quoted;
using testing::rockcreep_exe;
using testing::run_command;
using testing::ScratchDir;
using testing::source_dir;

fs::path studies() { return source_dir() / "validation/studies"; }

std::size_t index_of(const Study &s, const std::string &name) {
  for (std::size_t i = 0; i < s.cases.size(); ++i)
    if (s.cases[i].name == name) return i;
  ADD_FAILURE() << "no case " << name;
  return 0;
}

// The stages' target axial stresses (Pa) and confining pressures.
std::vector<double> targets(const Case &c) {
  std::vector<double> t;
  for (const auto &s : c.dem.protocol) t.push_back(s.target_axial_stress);
  return t;
}

// ---- Expansion ---------------------------------------------------------------------------------------

TEST(coupling_Study, Xu2024ExpandsIntoTheSeedsProgramme) {
  const Study s = load_study(studies() / "xu2024.yaml");
  EXPECT_EQ(s.name, "xu2024");
  // UCS on 5 seeds; triaxial at 6 confinements; Table 1's 18 schemes; 4 creep levels on one seed and 3
  // on 5 seeds; 2 multistage; 5 + 5 triaxial creep.
  ASSERT_EQ(s.cases.size(), 5u + 6 + 18 + 4 + 3 * 5 + 2 + 5 + 5);
  std::vector<std::string> expected;
  for (int k = 1; k <= 5; ++k) expected.push_back("ucs_s" + std::to_string(k));
  for (int p : {0, 5, 10, 20, 30, 40}) expected.push_back("triaxial_" + std::to_string(p));
  for (int k = 1; k <= 18; ++k) expected.push_back("psc_scheme_" + std::to_string(k));
  for (int p : {50, 60, 75, 85}) expected.push_back("creep_uniaxial_" + std::to_string(p));
  for (int p : {70, 80, 90})
    for (int k = 1; k <= 5; ++k)
      expected.push_back("creep_uniaxial_" + std::to_string(p) + "_s" + std::to_string(k));
  expected.push_back("multistage_step");
  expected.push_back("multistage_load_unload");
  for (int s1 = 40; s1 <= 60; s1 += 5) expected.push_back("triaxial_creep_5_" + std::to_string(s1));
  for (int s1 = 45; s1 <= 65; s1 += 5) expected.push_back("triaxial_creep_10_" + std::to_string(s1));
  std::vector<std::string> names;
  for (const StudyCase &c : s.cases) names.push_back(c.name);
  EXPECT_EQ(names, expected);

  const Case base = load_case(source_dir() / "validation/cases/ucs.yaml");
  for (int k = 1; k <= 5; ++k) {
    // The UCS entry is the base case on each seed.
    Case b = base;
    b.dem.specimen.seed = k;
    b.name = "ucs_s" + std::to_string(k);
    EXPECT_EQ(case_hash(s.cases[index_of(s, b.name)].resolved), case_hash(b)) << b.name;
  }
  for (const StudyCase &c : s.cases) {
    // Everything not varied is the base case's; an ensemble member's seed is its name's.
    EXPECT_EQ(c.resolved.dem.specimen.diameter, base.dem.specimen.diameter) << c.name;
    const std::size_t at = c.name.rfind("_s");
    const bool member =
        at != std::string::npos && c.name.find_first_not_of("0123456789", at + 2) == std::string::npos;
    const std::uint64_t seed = member ? std::stoull(c.name.substr(at + 2)) : base.dem.specimen.seed;
    EXPECT_EQ(c.resolved.dem.specimen.seed, seed) << c.name;
    const std::size_t ucs = index_of(s, "ucs_s" + std::to_string(seed));
    EXPECT_EQ(c.resolved.dem.material.bond_tensile_strength, base.dem.material.bond_tensile_strength)
        << c.name;
    // Every stress as a fraction of UCS waits for the UCS case (and only those).
    const bool fractions =
        c.name.rfind("psc_", 0) == 0 || c.name.rfind("creep_", 0) == 0 || c.name.rfind("multistage", 0) == 0;
    EXPECT_EQ(c.uses_ucs, fractions) << c.name;
    EXPECT_EQ(c.ucs_sources, fractions ? std::vector<std::size_t>{ucs} : std::vector<std::size_t>{})
        << c.name;
  }
  for (int p : {0, 5, 10, 20, 30, 40}) {
    const Case &c = s.cases[index_of(s, "triaxial_" + std::to_string(p))].resolved;
    ASSERT_EQ(c.dem.protocol.size(), 2u);
    EXPECT_EQ(c.dem.protocol[0].kind, dem::StageKind::Confine);
    EXPECT_DOUBLE_EQ(c.dem.protocol[1].confining_pressure, p * 1e6);
    EXPECT_EQ(c.dem.protocol[1].max_axial_strain, 0.03);
  }
  for (auto [s3, s1] : std::vector<std::pair<int, int>>{{5, 40}, {5, 60}, {10, 45}, {10, 65}}) {
    const Case &c =
        s.cases[index_of(s, "triaxial_creep_" + std::to_string(s3) + "_" + std::to_string(s1))].resolved;
    EXPECT_DOUBLE_EQ(c.dem.protocol.at(1).target_axial_stress, s1 * 1e6);
    EXPECT_DOUBLE_EQ(c.dem.protocol.at(2).confining_pressure, s3 * 1e6);
    EXPECT_TRUE(c.dem.protocol.at(2).until_failure);
  }

  // Table 1's rows land in the material's PSC keys, as the seed's CSV gives them.
  std::istringstream csv(
      testing::read_text(source_dir() / "validation/data/seed/table1_psc_sensitivity.csv"));
  int rows = 0;
  for (std::string line; std::getline(csv, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("scheme", 0) == 0) continue;
    int scheme = 0;
    double sigma_a = 0, beta1 = 0, beta2 = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%d,%lf,%lf,%lf", &scheme, &sigma_a, &beta1, &beta2), 4) << line;
    const Case &c = s.cases[index_of(s, "psc_scheme_" + std::to_string(scheme))].resolved;
    EXPECT_DOUBLE_EQ(c.dem.material.psc_activation_stress, sigma_a * 1e6) << scheme;
    EXPECT_DOUBLE_EQ(c.dem.material.psc_beta1, beta1) << scheme;
    EXPECT_DOUBLE_EQ(c.dem.material.psc_beta2, beta2) << scheme;
    EXPECT_EQ(c.dem.solver.creep_scheme, "fast");
    ++rows;
  }
  EXPECT_EQ(rows, 18);

  // The levels refer to the UCS the study gives them.
  const double u = 41.5e6;
  for (const char *name : {"creep_uniaxial_50", "creep_uniaxial_75", "creep_uniaxial_90_s3"}) {
    const int p = std::stoi(std::string(name).substr(15, 2));
    const Case c = resolve_with_ucs(s, s.cases[index_of(s, name)], u);
    EXPECT_DOUBLE_EQ(c.ucs, u);
    EXPECT_NEAR(c.dem.protocol.at(0).target_axial_stress, p / 100.0 * u, 1e-6) << p;
    EXPECT_NEAR(c.dem.protocol.at(1).target_axial_stress, p / 100.0 * u, 1e-6) << p;
  }
  const Case lu = resolve_with_ucs(s, s.cases[index_of(s, "multistage_load_unload")], u);
  const std::vector<double> expect_lu = {0.6, 0.6, 0.5, 0.5, 0.7, 0.7, 0.5,
                                         0.5, 0.8, 0.8, 0.5, 0.5, 0.9, 0.9};
  ASSERT_EQ(targets(lu).size(), expect_lu.size());
  for (std::size_t i = 0; i < expect_lu.size(); ++i) EXPECT_NEAR(targets(lu)[i], expect_lu[i] * u, 1e-6) << i;
  EXPECT_EQ(lu.dem.output.snapshot_count, 8);
}

TEST(coupling_Study, ExpandedCasesAreCaseFilesThatCheckAccepts) {
  // Every expanded case, written out, reads back to the same case and passes the engines' checks (what
  // `rockcreep check` does); the first case of each entry goes through `rockcreep check` itself.
  ScratchDir dir;
  std::string firsts;  // the first case file of each entry, checked by one `rockcreep check` below
  int count = 0;
  for (const char *file : {"xu2024.yaml", "quick.yaml"}) {
    const Study s = load_study(studies() / file);
    std::set<std::size_t> entries;
    for (const StudyCase &c : s.cases) {
      const Case k = c.uses_ucs ? resolve_with_ucs(s, c, 40e6) : c.resolved;
      const fs::path f = dir / (c.name + ".yaml");
      testing::write_text(f, resolved_yaml(k));
      const Case back = load_case(f);
      EXPECT_EQ(case_hash(back), case_hash(k)) << c.name;
      EXPECT_NO_THROW(validate_case(back, Engines::builtin())) << c.name;
      if (!entries.insert(c.entry).second) continue;
      firsts += " " + quoted(f);
      ++count;
    }
    EXPECT_EQ(entries.size(), s.entry_names.size());
  }
  const auto r = run_command("(" + quoted(rockcreep_exe()) + " check" + firsts + " >/dev/null)");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(std::to_string(count) + " of " + std::to_string(count) + " case files ok"),
            std::string::npos)
      << r.output;
}

TEST(coupling_Study, QuickStudyRepeatsOverSeedsEachAtItsOwnUcs) {
  const Study xu = load_study(studies() / "xu2024.yaml");
  const Study s = load_study(xu.quick);
  std::vector<std::string> names;
  for (const StudyCase &c : s.cases) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"ucs_s8", "ucs_s9", "triaxial_10", "creep_uniaxial_70_s8",
                                             "creep_uniaxial_70_s9", "creep_uniaxial_80"}));
  EXPECT_EQ(s.cases[index_of(s, "ucs_s9")].resolved.dem.specimen.seed, 9u);
  EXPECT_EQ(s.cases[index_of(s, "creep_uniaxial_70_s9")].ucs_sources,
            std::vector<std::size_t>{index_of(s, "ucs_s9")});
  EXPECT_EQ(s.cases[index_of(s, "creep_uniaxial_80")].ucs_sources,
            std::vector<std::size_t>{index_of(s, "ucs_s8")});
  for (const StudyCase &c : s.cases) EXPECT_DOUBLE_EQ(c.resolved.dem.specimen.diameter, 0.02) << c.name;
}

TEST(coupling_Study, CaseKeysDocumentsTheStudyKeys) {
  std::ostringstream os;
  print_study_keys(os);
  for (const char *key : {"`base`", "`ucs_case`", "`seeds`", "`quick`", "`cases[].vary`", "`cases[].rows`",
                          "`cases[].set`", "`cases[].protocol`", "`cases[].seeds`"}) {
    EXPECT_NE(os.str().find(key), std::string::npos) << key;
  }
}

// ---- Bad study files ----------------------------------------------------------------------------------

struct CliResult {
  int status;
  std::string out, err;
};
CliResult cli(std::vector<std::string> args, const CliEnvironment &env) {
  args.insert(args.begin(), "rockcreep");
  std::ostringstream out, err;
  const int status = run_cli(args, out, err, env);
  return {status, out.str(), err.str()};
}

const char *const kBase =
    "base:\n"
    "  specimen: {diameter: 20 mm, height: 40 mm, seed: 1}\n"
    "  material: {reference_ucs: 40 MPa}\n"
    "  protocol:\n"
    "    - ramp: {axial_strain_rate: 0.05 1/s}\n";

TEST(coupling_Study, BadStudyFilesGiveFileLineKeyAndWriteNothing) {
  ScratchDir dir;
  const CliEnvironment env;
  struct Bad {
    std::string text, where, what;
  };
  const std::string entries =
      "cases:\n"
      "  - name: ucs\n"
      "  - name: tri_{p}\n"
      "    vary:\n"
      "      p:\n"
      "        - 5 MPa\n"
      "        - P\n"
      "    protocol:\n"
      "      - confine: {pressure: $p}\n"
      "      - ramp: {axial_strain_rate: 0.05 1/s}\n";
  const std::vector<Bad> bad = {
      // Unknown keys, with the nearest one suggested.
      {std::string(kBase) + "ucs_cas: ucs\ncases:\n  - name: ucs\n",
       ":6: ucs_cas: ", "unknown key 'ucs_cas' (did you mean 'ucs_case'?)"},
      {std::string(kBase) + "cases:\n  - name: a\n    vari: {p: [1]}\n",
       ":8: cases[0].vari: ", "(did you mean 'vary'?)"},
      {std::string(kBase) + "cases:\n  - name: a\n    set: {material.psc.beta: 1e-15 m/s}\n",
       ":8: cases[0].set.material.psc.beta: ", "(did you mean 'material.psc.beta1'?)"},
      // Wrong types.
      {std::string(kBase) + "seeds: seven\ncases:\n  - name: a\n",
       ":6: seeds: ", "expected a non-empty list"},
      {std::string(kBase) + "cases:\n  - name: a\n    vary: {p: 5 MPa}\n",
       ":8: cases[0].vary.p: ", "expected a non-empty list of values"},
      {std::string(kBase) + "cases: {name: a}\n", ":6: cases: ", "expected a non-empty list of entries"},
      // Out of range: a seed, and a value a variable carries into a case (its own line in the study).
      {std::string(kBase) + "cases:\n  - name: a\n    seeds: [1, -2]\n",
       ":8: cases[0].seeds[1]: ", "-2 is out of range: must be >= 0"},
      {std::string(kBase) +
           "cases:\n  - name: tri_{p}\n    vary:\n      p:\n        - 5 MPa\n        - -5 MPa\n"
           "    protocol:\n      - confine: {pressure: $p}\n",
       ":11: cases[0].protocol[0].confine.pressure: ", "out of range: must be >= 0 Pa (case 'tri_-5')"},
      {std::string(kBase) + entries, ":12: cases[1].protocol[0].confine.pressure: ", "'P'"},
      // Variables and names.
      {std::string(kBase) + "cases:\n  - name: a_{p}\n    vary: {p: [1 MPa]}\n"
                            "    protocol: [{confine: {pressure: $pp}}]\n",
       ":9: cases[0].protocol[0].confine.pressure: ", "unknown variable '$pp' (did you mean '$p'?)"},
      {std::string(kBase) + "cases:\n  - name: a\n    vary: {p: [1 MPa, 2 MPa]}\n"
                            "    protocol: [{confine: {pressure: $p}}]\n",
       ":7: cases[0].name: ", "case name 'a' is given twice"},
      {std::string(kBase) + "ucs_case: usc\ncases:\n  - name: ucs\n",
       ":6: ucs_case: ", "no entry is named 'usc' (did you mean 'ucs'?)"},
      // The case keys themselves, as a case file's.
      {std::string(kBase) + "cases:\n  - name: a\n    set: {specimen.diameter: 20 kg}\n",
       ":8: cases[0].set.specimen.diameter: ", "(case 'a')"},
  };
  int k = 0;
  for (const Bad &b : bad) {
    const fs::path file = dir / ("bad" + std::to_string(k) + ".yaml");
    const fs::path out = dir / ("out" + std::to_string(k++));
    testing::write_text(file, b.text);
    const CliResult r = cli({"study", file.string(), "--out", out.string()}, env);
    EXPECT_EQ(r.status, 2) << b.text << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_EQ(r.err.rfind("rockcreep: error: " + file.string() + b.where, 0), 0u) << r.err;
    EXPECT_NE(r.err.find(b.what), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "nothing written: " << r.err;
  }
  // The study's command line is checked the same way.
  testing::write_text(dir / "good.yaml", std::string(kBase) + "cases:\n  - name: a\n");
  EXPECT_EQ(
      cli({"study", (dir / "good.yaml").string(), "--out", (dir / "o").string(), "-j", "0"}, env).status, 2);
  const CliResult quick =
      cli({"study", (dir / "good.yaml").string(), "--quick", "--out", (dir / "o").string()}, env);
  EXPECT_EQ(quick.status, 2);
  EXPECT_NE(quick.err.find("names no quick variant"), std::string::npos) << quick.err;
  EXPECT_EQ(cli({"study", (dir / "good.yaml").string()}, env).status, 2) << "--out is required";
  EXPECT_FALSE(fs::exists(dir / "o"));
}

// ---- Running, with fake engines in this process --------------------------------------------------------

// A DEM whose strength is 30 MPa + 1 MPa per seed; it remembers the largest target stress of each run
// (by seed), throws on seed 99, and with `stopping` stops the first run it is asked for
// with a checkpoint (and a stop request for the whole study) and resumes it to the end.
struct FakeDem {
  std::mutex mutex;
  std::map<std::uint64_t, std::vector<double>> targets;  // seed -> largest target axial stress of each run
  int runs = 0, resumes = 0;
  bool stopping = false;

  CliEnvironment env() {
    CliEnvironment e;
    e.install_signal_handlers = false;
    e.engines.dem_validate = [](const dem::Config &) {};
    e.engines.dem_run = [this](const dem::Config &c, dem::Observer &o) {
      std::lock_guard<std::mutex> lock(mutex);
      ++runs;
      if (c.specimen.seed == 99) throw std::runtime_error("fake engine: seed 99 breaks");
      double top = 0;
      for (const auto &s : c.protocol) top = std::max(top, s.target_axial_stress);
      targets[c.specimen.seed].push_back(top);
      dem::HistorySample sample;
      o.on_sample(sample);
      dem::Result r;
      if (stopping) {
        stopping = false;
        dem::Checkpoint ck;
        ck.config_fingerprint = dem::config_fingerprint(c);
        ck.simulation.samples.push_back(sample);
        o.on_checkpoint(ck);
        stop_flag().store(true);
        r.status = dem::RunStatus::Stopped;
        return r;
      }
      r.peak_axial_stress = 30e6 + 1e6 * static_cast<double>(c.specimen.seed);
      return r;
    };
    e.engines.dem_resume = [this](const dem::Config &c, dem::Observer &o, const dem::Checkpoint &ck) {
      std::lock_guard<std::mutex> lock(mutex);
      ++resumes;
      for (const auto &s : ck.simulation.samples) o.on_sample(s);
      dem::Result r;
      r.peak_axial_stress = 30e6 + 1e6 * static_cast<double>(c.specimen.seed);
      return r;
    };
    e.study_launcher = in_process_launcher(e.engines);
    return e;
  }
};

const std::string kFakeStudy = std::string(kBase) +
                               "ucs_case: ucs\n"
                               "cases:\n"
                               "  - name: ucs\n"
                               "    seeds: [1, 2]\n"
                               "  - name: creep_{level%}\n"
                               "    vary: {level: [0.5 UCS, 0.8 UCS]}\n"
                               "    seeds: [1, 2, 3]\n"
                               "    protocol:\n"
                               "      - ramp: {axial_stress: $level}\n"
                               "      - hold: {duration: 1 h}\n"
                               "  - name: broken\n"
                               "    seeds: [99]\n";

YAML::Node study_json(const fs::path &out) { return YAML::LoadFile((out / "study.json").string()); }

YAML::Node study_case(const YAML::Node &j, const std::string &name) {
  for (const auto &c : j["cases"])
    if (c["name"].Scalar() == name) return c;
  ADD_FAILURE() << "no case " << name << " in study.json";
  return YAML::Node();
}

// Every file of every run folder with its contents and modification time.
std::map<std::string, std::pair<std::string, fs::file_time_type>> run_folders(const fs::path &out) {
  std::map<std::string, std::pair<std::string, fs::file_time_type>> m;
  for (const auto &d : fs::directory_iterator(out)) {
    if (!d.is_directory() || d.path().filename() == "cases") continue;
    for (const auto &f : fs::directory_iterator(d.path()))
      m[d.path().filename().string() + "/" + f.path().filename().string()] = {testing::read_text(f.path()),
                                                                              fs::last_write_time(f.path())};
  }
  return m;
}

TEST(coupling_Study, LevelsComeFromEachSeedsUcsAndAFailingCaseDoesNotStopTheOthers) {
  ScratchDir dir;
  testing::write_text(dir / "study.yaml", kFakeStudy);
  FakeDem dem;
  const CliEnvironment env = dem.env();
  const fs::path out = dir / "out";
  const CliResult r = cli({"study", (dir / "study.yaml").string(), "--out", out.string(), "-j", "2"}, env);
  EXPECT_EQ(r.status, 1) << "a case failed: " << r.err;
  EXPECT_NE(r.err.find("FAILED broken"), std::string::npos) << r.err;
  EXPECT_EQ(dem.runs, 2 + 6 + 1);
  // Seeds 1 and 2 have their own UCS; seed 3 has no UCS case and takes their mean.
  const std::map<int, double> ucs = {{1, 31e6}, {2, 32e6}, {3, 31.5e6}};
  for (const auto &[seed, u] : ucs) {
    const std::vector<double> &t = dem.targets[static_cast<std::uint64_t>(seed)];
    for (double level : {0.5, 0.8}) {
      EXPECT_EQ(std::count_if(t.begin(), t.end(), [&](double x) { return std::fabs(x - level * u) < 1e-3; }),
                1)
          << "seed " << seed << " at " << level << " UCS";
    }
    const Case c = load_case(out / ("creep_80_s" + std::to_string(seed)) / "case.yaml");
    EXPECT_DOUBLE_EQ(c.ucs, u) << "the run folder's case.yaml is the expanded case";
    EXPECT_NEAR(c.dem.protocol[0].target_axial_stress, 0.8 * u, 1e-3);
  }
  const YAML::Node j = study_json(out);
  EXPECT_EQ(j["cases_total"].as<int>(), 9);
  EXPECT_EQ(j["cases_done"].as<int>(), 8);
  EXPECT_EQ(j["cases_error"].as<int>(), 1);
  const YAML::Node broken = study_case(j, "broken");
  EXPECT_EQ(broken["outcome"].Scalar(), "error");
  EXPECT_NE(broken["error"].Scalar().find("seed 99 breaks"), std::string::npos);
  const YAML::Node c3 = study_case(j, "creep_50_s3");
  EXPECT_EQ(c3["outcome"].Scalar(), "done");
  EXPECT_EQ(c3["status"].Scalar(), "completed");
  EXPECT_DOUBLE_EQ(c3["ucs_pa"].as<double>(), 31.5e6);
  EXPECT_EQ(c3["ucs_from"].size(), 2u);
  EXPECT_EQ(c3["folder"].Scalar(), fs::absolute(out / "creep_50_s3").lexically_normal().string());
  EXPECT_DOUBLE_EQ(study_case(j, "ucs_s2")["results"]["ucs_pa"].as<double>(), 32e6);

  // Run again: only the failed case runs; every other folder stays as it was, file for file.
  const auto before = run_folders(out);
  const CliResult again =
      cli({"study", (dir / "study.yaml").string(), "--out", out.string(), "-j", "2"}, env);
  EXPECT_EQ(again.status, 1);
  EXPECT_EQ(dem.runs, 9 + 1) << again.err;
  auto after = run_folders(out);
  for (auto it = after.begin(); it != after.end();)
    it = it->first.rfind("broken/", 0) == 0 ? after.erase(it) : ++it;
  auto kept = before;
  for (auto it = kept.begin(); it != kept.end();)
    it = it->first.rfind("broken/", 0) == 0 ? kept.erase(it) : ++it;
  EXPECT_EQ(after, kept);
  EXPECT_EQ(study_json(out)["cases_skipped"].as<int>(), 8);

  // A changed case runs again; a changed study level makes a case of its own.
  std::string changed = kFakeStudy;
  changed.replace(changed.find("duration: 1 h"), 13, "duration: 2 h");
  testing::write_text(dir / "study.yaml", changed);
  EXPECT_EQ(cli({"study", (dir / "study.yaml").string(), "--out", out.string()}, env).status, 1);
  EXPECT_EQ(dem.runs, 10 + 6 + 1);
  EXPECT_EQ(study_json(out)["cases_skipped"].as<int>(), 2);
}

TEST(coupling_Study, AStoppedCaseResumesFromItsCheckpointAndTheRestRunsAfter) {
  ScratchDir dir;
  testing::write_text(dir / "study.yaml",
                      std::string(kBase) + "cases:\n  - name: a\n  - name: b\n    set: {specimen.seed: 2}\n");
  FakeDem dem;
  dem.stopping = true;
  const CliEnvironment env = dem.env();
  const fs::path out = dir / "out";
  const CliResult r = cli({"study", (dir / "study.yaml").string(), "--out", out.string()}, env);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(dem.runs, 1) << "no case starts after a stop request";
  YAML::Node j = study_json(out);
  EXPECT_EQ(study_case(j, "a")["outcome"].Scalar(), "stopped");
  EXPECT_EQ(study_case(j, "b")["outcome"].Scalar(), "not_run");
  EXPECT_TRUE(fs::exists(out / "a" / kCheckpointFile));
  const CliResult again = cli({"study", (dir / "study.yaml").string(), "--out", out.string()}, env);
  EXPECT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(dem.resumes, 1);
  EXPECT_EQ(dem.runs, 2);
  j = study_json(out);
  EXPECT_EQ(study_case(j, "a")["outcome"].Scalar(), "done");
  EXPECT_TRUE(study_case(j, "a")["resumed"].as<bool>());
  EXPECT_EQ(study_case(j, "b")["outcome"].Scalar(), "done");
  EXPECT_FALSE(fs::exists(out / "a" / kCheckpointFile));
}

TEST(coupling_Study, DryRunListsWhatWouldHappenAndWritesNothing) {
  ScratchDir dir;
  testing::write_text(dir / "study.yaml", kFakeStudy);
  FakeDem dem;
  const CliEnvironment env = dem.env();
  const CliResult r =
      cli({"study", (dir / "study.yaml").string(), "--out", (dir / "out").string(), "--dry-run"}, env);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("9 cases"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("creep_80_s3 (seed 3): runs once its UCS case is done"), std::string::npos) << r.out;
  EXPECT_EQ(dem.runs, 0);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// ---- The quick study, for real -------------------------------------------------------------------------

// The bonded specimens in a specimen store folder.
int stored_specimens(const fs::path &store) {
  int n = 0;
  std::error_code ec;
  for (const auto &e : fs::directory_iterator(store, ec)) n += e.path().extension() == ".h5";
  return n;
}

TEST(coupling_StudyExecutable, QuickStudyStopsOnSigintResumesThenSkipsEverything) {
  // SIGINT to the study once a creep case is in its hold: the running cases stop with checkpoints. The
  // study run again resumes them and runs the rest; a third run finds every folder complete.
  ScratchDir dir;
  const fs::path out = dir / "quick";
  const std::string study = quoted(rockcreep_exe()) + " study " + quoted(studies() / "xu2024.yaml") +
                            " --quick -j 2 --out " + quoted(out);
  testing::write_text(dir / "stop.sh",
                      "#!/bin/sh\n" + study + " > " + quoted(dir / "first.log") +
                          " 2>&1 & pid=$!\n"
                          "while kill -0 $pid 2>/dev/null && ! grep -q 'hold at axial stress' " +
                          quoted(out / "creep_uniaxial_70_s8/run.log.part") +
                          " 2>/dev/null; do sleep 0.02; done\n"
                          "kill -INT $pid; wait $pid; echo \"exit status $?\"\n");
  const auto first = run_command("sh " + quoted(dir / "stop.sh"));
  const std::string log = testing::read_text(dir / "first.log");
  ASSERT_NE(first.output.find("exit status 1"), std::string::npos) << first.output << log;
  EXPECT_NE(log.find("stopped creep_uniaxial_70_s8"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(out / "creep_uniaxial_70_s8" / kCheckpointFile));
  YAML::Node j = study_json(out);
  EXPECT_EQ(study_case(j, "creep_uniaxial_70_s8")["outcome"].Scalar(), "stopped");
  EXPECT_GE(j["cases_not_run"].as<int>(), 1) << "no case starts after the stop";

  const auto second = run_command(study);
  ASSERT_EQ(second.status, 0) << second.output;
  j = study_json(out);
  EXPECT_EQ(j["cases_done"].as<int>() + j["cases_skipped"].as<int>(), 6);
  EXPECT_TRUE(study_case(j, "creep_uniaxial_70_s8")["resumed"].as<bool>());
  // The specimen store: one bonded specimen per seed and start (seeds 8 and 9 unconfined, seed 8
  // confined for triaxial_10); a creep case after its seed's UCS case takes that case's specimen.
  EXPECT_EQ(stored_specimens(out / "specimens"), 3) << second.output;
  EXPECT_TRUE(
      YAML::LoadFile((out / "creep_uniaxial_70_s9/summary.json").string())["specimen"]["reused"].as<bool>());
  for (const char *name : {"creep_uniaxial_70_s8", "creep_uniaxial_70_s9", "creep_uniaxial_80"}) {
    const YAML::Node c = study_case(j, name);
    const std::string status = c["status"].Scalar();
    EXPECT_TRUE(status == "failed" || status == "stable") << name << ": the hold ran to its end, " << status;
    if (status == "failed") {
      EXPECT_GT(c["results"]["time_to_failure_s"].as<double>(), 0) << name;
    }
    // The level is a fraction of the UCS of its own seed's UCS case.
    const std::string source = c["ucs_from"][0].Scalar();
    const double u = study_case(j, source)["results"]["ucs_pa"].as<double>();
    EXPECT_DOUBLE_EQ(c["ucs_pa"].as<double>(), u) << name;
    const Case ran = load_case(out / name / "case.yaml");
    const double level = std::string(name).find("_80") != std::string::npos ? 0.8 : 0.7;
    EXPECT_NEAR(ran.dem.protocol.at(1).target_axial_stress, level * u, 1e-6 * u) << name;
  }
  EXPECT_EQ(study_case(j, "creep_uniaxial_70_s9")["ucs_from"][0].Scalar(), "ucs_s9");
  EXPECT_NE(study_case(j, "ucs_s8")["results"]["ucs_pa"].as<double>(),
            study_case(j, "ucs_s9")["results"]["ucs_pa"].as<double>());
  EXPECT_FALSE(fs::exists(out / "creep_uniaxial_70_s8" / kCheckpointFile));

  const auto before = run_folders(out);
  const auto third = run_command(study);
  EXPECT_EQ(third.status, 0) << third.output;
  EXPECT_EQ(study_json(out)["cases_skipped"].as<int>(), 6) << third.output;
  EXPECT_EQ(third.output.find("study: start"), std::string::npos) << third.output;
  EXPECT_EQ(run_folders(out), before) << "complete folders are left untouched";
}

TEST(coupling_StudyExecutable, MpiRanksShareAStudy) {
  // Under mpirun, rank 0 runs the study and deals its cases to ranks 1 and 2, which run them as child
  // processes; a creep level still waits for the UCS case, wherever it ran.
  if (run_command("command -v mpirun").status != 0) GTEST_SKIP() << "no mpirun";
  ScratchDir dir;
  testing::write_text(dir / "study.yaml", "base: " + (testing::data_dir() / "small_ucs.yaml").string() +
                                              "\n"
                                              "ucs_case: ucs\n"
                                              "cases:\n"
                                              "  - name: ucs\n"
                                              "  - name: confined\n"
                                              "    protocol:\n"
                                              "      - confine: {pressure: 5 MPa}\n"
                                              "      - ramp: {axial_stress: 20 MPa}\n"
                                              "  - name: creep_60\n"
                                              "    protocol:\n"
                                              "      - ramp: {axial_stress: 0.6 UCS}\n"
                                              "      - hold: {until: failure, max_duration: 1e12 s}\n");
  const fs::path out = dir / "out";
  const auto r = run_command(
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe --bind-to none --mca "
      "mpi_yield_when_idle 1 -np 3 " +
      quoted(rockcreep_exe()) + " study " + quoted(dir / "study.yaml") + " --out " + quoted(out));
  ASSERT_EQ(r.status, 0) << r.output;
  const YAML::Node j = study_json(out);
  EXPECT_EQ(j["mpi_ranks"].as<int>(), 3);
  EXPECT_EQ(j["cases_done"].as<int>(), 3) << r.output;
  std::set<std::string> ranks;
  for (const auto &c : j["cases"]) ranks.insert(c["where"].Scalar().substr(0, 6));
  EXPECT_EQ(ranks, (std::set<std::string>{"rank 1", "rank 2"})) << r.output;
  const double u = study_case(j, "ucs")["results"]["ucs_pa"].as<double>();
  EXPECT_DOUBLE_EQ(study_case(j, "creep_60")["ucs_pa"].as<double>(), u);
  EXPECT_NEAR(load_case(out / "creep_60/case.yaml").dem.protocol.at(1).target_axial_stress, 0.6 * u,
              1e-6 * u);
  for (const char *name : {"ucs", "confined", "creep_60"})
    EXPECT_TRUE(fs::exists(out / name / "summary.json")) << name;
  // The ranks share the study's specimen store: creep_60 (after the UCS case) takes the UCS case's.
  EXPECT_EQ(stored_specimens(out / "specimens"), 2);
  EXPECT_TRUE(YAML::LoadFile((out / "creep_60/summary.json").string())["specimen"]["reused"].as<bool>());
}

}  // namespace
}  // namespace rockcreep::coupling
