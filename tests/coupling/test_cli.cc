// The command line: help, version, exit codes, bad input through the real executable (exit 2, one
// error line, no --out folder), every shipped case passes `rockcreep check`, signals stop a run.
#include <gtest/gtest.h>

#include <csignal>
#include <sstream>

#include "coupling/cli.h"
#include "coupling/version.h"
#include "dem/run.h"
#include "test_util.h"

namespace rockcreep::coupling {
namespace {

namespace fs = std::filesystem;
using testing::quoted;
using testing::rockcreep_exe;
using testing::run_command;
using testing::ScratchDir;
using testing::source_dir;

struct CliResult {
  int status;
  std::string out, err;
};

CliResult cli(std::vector<std::string> args, const CliEnvironment &env = CliEnvironment()) {
  args.insert(args.begin(), "rockcreep");
  std::ostringstream out, err;
  const int status = run_cli(args, out, err, env);
  return {status, out.str(), err.str()};
}

// An environment whose DEM reports a few samples; `hook` runs inside the engine.
CliEnvironment fake_env(std::function<void(dem::Observer &)> hook = {}) {
  CliEnvironment env;
  env.install_signal_handlers = false;
  env.engines.dem_validate = [](const dem::Config &) {};
  env.engines.dem_run = [hook](const dem::Config &c, dem::Observer &o) {
    dem::Result r;
    for (int i = 0; i < 5; ++i) {
      dem::HistorySample s;
      s.step = i;
      s.axial_stress = i * 1e6;
      o.on_sample(s);
    }
    if (hook) hook(o);
    r.status = o.stop_requested() ? dem::RunStatus::Stopped : dem::RunStatus::Completed;
    r.balls = static_cast<int>(c.solver.threads);  // lets a test see --threads
    return r;
  };
  env.engines.dem_generate_packing = [](const dem::Config &, dem::Observer &) {
    dem::Packing p;
    p.centers = {{0, 0, 0.01}};
    p.radii = {0.002};
    return p;
  };
  return env;
}

fs::path small_case() { return testing::data_dir() / "small_ucs.yaml"; }

TEST(coupling_Cli, HelpAndVersion) {
  const CliResult help = cli({"--help"});
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("usage: rockcreep <command>"), std::string::npos);
  for (const char *cmd : {"run", "check", "pack", "study", "case-keys"}) {
    const CliResult r = cli({cmd, "--help"});
    EXPECT_EQ(r.status, 0) << cmd;
    EXPECT_EQ(r.out.rfind(std::string("usage: rockcreep ") + cmd, 0), 0u) << r.out;
  }
  const CliResult v = cli({"--version"});
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.out, std::string("rockcreep ") + version() + " (" + build_id() + ")\n");
}

TEST(coupling_Cli, BuildIdNamesTheSourceAndTheCompiler) {
  const std::string id = build_id();
  const bool from_git = id.rfind("git ", 0) == 0, outside = id.rfind("unknown source", 0) == 0;
  EXPECT_TRUE(from_git || outside) << id;
  if (from_git) {
    EXPECT_GE(id.find(','), 16u) << id;  // "git " and a 12-digit commit come first
  }
  EXPECT_NE(id.find(", "), std::string::npos) << id;  // then the compiler and flags
}

TEST(coupling_Cli, VersionIsTheProjectVersion) {
  // The top-level CMakeLists.txt's project(... VERSION x.y.z) is the one source.
  const std::string cmake = testing::read_text(source_dir() / "CMakeLists.txt");
  EXPECT_NE(cmake.find(std::string("VERSION ") + version() + " "), std::string::npos) << version();
}

TEST(coupling_Cli, UsageErrorsAreExitTwo) {
  EXPECT_EQ(cli({}).status, 2);
  const CliResult unknown = cli({"runn"});
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("did you mean 'run'"), std::string::npos) << unknown.err;
  EXPECT_EQ(cli({"check"}).status, 2);
  EXPECT_EQ(cli({"check", "a.yaml", "b.yaml"}).status, 2);
  const CliResult opt = cli({"run", small_case().string(), "--ot", "x"});
  EXPECT_EQ(opt.status, 2);
  EXPECT_NE(opt.err.find("did you mean '--out'"), std::string::npos) << opt.err;
  EXPECT_EQ(cli({"run", small_case().string()}, fake_env()).status, 2) << "--out is required";
  EXPECT_EQ(cli({"run", small_case().string(), "--out"}, fake_env()).status, 2);
  EXPECT_EQ(cli({"check", small_case().string(), "--engine", "abaqus"}).status, 2);
  ScratchDir dir;
  EXPECT_EQ(cli({"run", small_case().string(), "--out", (dir / "r").string(), "--threads", "-2"}, fake_env())
                .status,
            2);
  EXPECT_FALSE(fs::exists(dir / "r"));
  // An option given twice used to take the last value silently; -j and --jobs are the same option.
  const CliResult twice =
      cli({"run", small_case().string(), "--out", (dir / "a").string(), "--out", (dir / "b").string()},
          fake_env());
  EXPECT_EQ(twice.status, 2);
  EXPECT_NE(twice.err.find("--out: given twice"), std::string::npos) << twice.err;
  EXPECT_FALSE(fs::exists(dir / "a") || fs::exists(dir / "b"));
  const CliResult jobs = cli({"study", "s.yaml", "--out", (dir / "s").string(), "-j", "2", "--jobs", "3"});
  EXPECT_EQ(jobs.status, 2);
  EXPECT_NE(jobs.err.find("given twice ('2' and '3')"), std::string::npos) << jobs.err;
}

TEST(coupling_Cli, CheckPrintsTheResolvedCase) {
  const CliResult r = cli({"check", small_case().string()}, fake_env());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("diameter: 0.02 m"), std::string::npos);
  EXPECT_NE(r.err.find(": ok (1 stages, engine dem)"), std::string::npos) << r.err;
}

TEST(coupling_Cli, CaseKeysPrintsTheTables) {
  const CliResult r = cli({"case-keys"});
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("`specimen.diameter`"), std::string::npos);
}

TEST(coupling_Cli, RunWritesTheFolderAndHonoursOverrides) {
  ScratchDir dir;
  const CliResult r =
      cli({"run", small_case().string(), "--out", (dir / "r").string(), "--threads", "3"}, fake_env());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "r/summary.json"));
  EXPECT_NE(testing::read_text(dir / "r/summary.json").find("\"balls\": 3"), std::string::npos);
  EXPECT_NE(testing::read_text(dir / "r/case.yaml").find("threads: 3"), std::string::npos);
  // Progress goes to stderr.
  EXPECT_NE(r.err.find("rockcreep: dem: finished"), std::string::npos) << r.err;
}

TEST(coupling_Cli, EngineConfigErrorFromValidateIsExitTwo) {
  ScratchDir dir;
  CliEnvironment env = fake_env();
  env.engines.dem_validate = [](const dem::Config &) { throw dem::ConfigError("solver.threads: too many"); };
  const CliResult r = cli({"run", small_case().string(), "--out", (dir / "r").string()}, env);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("rockcreep: error: " + small_case().string() + ": dem: solver.threads: too many"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "r"));
  // The builtin engines convert dem::ConfigError the same way.
  Engines builtin = Engines::builtin();
  dem::Config bad;
  bad.material.radius_min = -1;
  try {
    builtin.dem_validate(bad);
  } catch (const EngineConfigError &e) {
    EXPECT_EQ(std::string(e.what()).rfind("dem: ", 0), 0u) << e.what();
  } catch (const std::exception &e) {
    ADD_FAILURE() << "not an EngineConfigError: " << e.what();
  }
}

TEST(coupling_Cli, RuntimeFailureIsExitOne) {
  ScratchDir dir;
  const CliResult r = cli({"run", small_case().string(), "--out", (dir / "r").string()},
                          fake_env([](dem::Observer &) { throw std::runtime_error("out of memory"); }));
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("out of memory"), std::string::npos);
}

TEST(coupling_Cli, SigintSetsTheStopFlagTheObserverPolls) {
  ScratchDir dir;
  CliEnvironment env = fake_env([](dem::Observer &o) {
    EXPECT_FALSE(o.stop_requested());
    std::raise(SIGINT);  // with the handler installed this only sets the flag
    EXPECT_TRUE(o.stop_requested());
  });
  env.install_signal_handlers = true;
  const CliResult r = cli({"run", small_case().string(), "--out", (dir / "r").string()}, env);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(testing::read_text(dir / "r/summary.json").find("\"status\": \"stopped\""), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "r/histories.h5"));
  // The handlers are removed after the run.
  struct sigaction now {};
  sigaction(SIGINT, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);
}

TEST(coupling_Cli, PackExportsCsvAndHdf5) {
  ScratchDir dir;
  EXPECT_EQ(cli({"pack", small_case().string(), "--out", (dir / "p.csv").string()}, fake_env()).status, 0);
  EXPECT_EQ(testing::read_text(dir / "p.csv"), "x_m,y_m,z_m,radius_m\n0,0,0.01,0.002\n");
  EXPECT_EQ(cli({"pack", small_case().string(), "--out", (dir / "p.h5").string()}, fake_env()).status, 0);
  EXPECT_TRUE(fs::exists(dir / "p.h5"));
  EXPECT_EQ(cli({"pack", small_case().string(), "--out", (dir / "p.vtk").string()}, fake_env()).status, 2);
}

TEST(coupling_Cli, FemEngineWithoutFemBuildIsExitTwo) {
  if (Engines::fem_built()) GTEST_SKIP() << "built with the FEM";
  ScratchDir dir;
  const CliResult r =
      cli({"run", small_case().string(), "--engine", "fem", "--out", (dir / "r").string()}, fake_env());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("ROCKCREEP_WITH_FEM"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "r"));
}

// ---- The real executable ------------------------------------------------------------------------------

TEST(coupling_Executable, EveryValidationCasePassesCheck) {
  // One `check` of every shipped case file: exit 0, an ok line for each, and the count at the end.
  std::string files;
  int count = 0;
  for (const auto &e : fs::directory_iterator(source_dir() / "validation/cases")) {
    if (e.path().extension() != ".yaml") continue;
    files += " " + quoted(e.path());
    ++count;
  }
  ASSERT_GE(count, 4);
  const auto r =
      run_command("(" + quoted(rockcreep_exe()) + " check" + files + " >/dev/null)");  // stderr only
  EXPECT_EQ(r.status, 0) << r.output;
  std::size_t oks = 0;
  for (std::size_t at = r.output.find(": ok ("); at != std::string::npos;
       at = r.output.find(": ok (", at + 1))
    ++oks;
  EXPECT_EQ(oks, static_cast<std::size_t>(count)) << r.output;
  EXPECT_NE(r.output.find(std::to_string(count) + " of " + std::to_string(count) + " case files ok"),
            std::string::npos)
      << r.output;
}

TEST(coupling_Executable, CheckOfSeveralFilesChecksEachAndCountsTheBadOnes) {
  ScratchDir dir;
  const fs::path good = source_dir() / "tests/coupling/data/small_ucs.yaml";
  const fs::path bad = dir / "bad.yaml";
  testing::write_text(bad, "name: bad\nengine: dem\nspecimen: {diameter: 20 mm, height: 40 mm}\nmaterial: " +
                               (source_dir() / "validation/materials/xu2024_sandstone_table2.yaml").string() +
                               "\nprotocol:\n  - ramp: {axial_strain_rate: 0.5 1/s}\nspecimen_typo: 1\n");
  const std::string exe = quoted(rockcreep_exe());
  // A bad file in the middle: named with its key, the files after it still checked, exit 2.
  const auto r =
      run_command(exe + " check " + quoted(good) + " " + quoted(bad) + " " + quoted(good) + " --engine dem");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("specimen_typo"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("2 of 3 case files ok, 1 bad"), std::string::npos) << r.output;
  // Each resolved case is its own YAML document, headed by its file; one file prints no header.
  EXPECT_NE(r.output.find("--- # " + good.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--- # " + bad.string()), std::string::npos) << r.output;
  const auto one = run_command(exe + " check " + quoted(good));
  EXPECT_EQ(one.status, 0) << one.output;
  EXPECT_EQ(one.output.find("--- #"), std::string::npos) << one.output;
  EXPECT_EQ(one.output.find("case files ok"), std::string::npos) << one.output;
}

TEST(coupling_Executable, SampleCommandsInMainRun) {
  // The `check` and `case-keys` sample lines at the top of coupling/main.cc (STYLE.md 13).
  const std::string main_cc = testing::read_text(source_dir() / "coupling/main.cc");
  int ran = 0;
  std::istringstream lines(main_cc);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("//   rockcreep ");
    if (at == std::string::npos) continue;
    std::string args = line.substr(at + 15);
    if (args.rfind("check ", 0) != 0 && args.rfind("case-keys", 0) != 0) continue;
    args = args.substr(0, args.find('>'));
    const auto r = run_command("cd " + quoted(source_dir()) + " && " + quoted(rockcreep_exe()) + " " + args +
                               " >/dev/null");
    EXPECT_EQ(r.status, 0) << line << "\n" << r.output;
    ++ran;
  }
  EXPECT_GE(ran, 2);
}

TEST(coupling_Executable, BadCaseIsOneErrorLineExitTwoAndNoOutFolder) {
  ScratchDir dir;
  testing::write_text(dir / "bad.yaml",
                      "name: bad\nspecimen:\n  diamter: 50 mm\nmaterial: {reference_ucs: 40 MPa}\n"
                      "protocol: [{ramp: {axial_strain_rate: 1 1/s}}]\n");
  const auto r = run_command(quoted(rockcreep_exe()) + " run " + quoted(dir / "bad.yaml") + " --out " +
                             quoted(dir / "out"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(r.output,
            "rockcreep: error: " + (dir / "bad.yaml").string() +
                ":3: specimen.diamter: unknown key 'diamter' (did you mean 'diameter'?); allowed here: "
                "shape, diameter, height, resolution, seed, packing\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(coupling_Executable, MalformedYamlAndMissingFileAreExitTwo) {
  ScratchDir dir;
  testing::write_text(dir / "broken.yaml", "name: [unclosed\n");
  auto r = run_command(quoted(rockcreep_exe()) + " run " + quoted(dir / "broken.yaml") + " --out " +
                       quoted(dir / "o"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("(syntax): malformed YAML"), std::string::npos) << r.output;
  r = run_command(quoted(rockcreep_exe()) + " check " + quoted(dir / "nope.yaml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("cannot read case file"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "o"));
}

// ---- The real DEM engine, end to end ----------------------------------------------------------------

TEST(coupling_Executable, RealDemRunWritesACompleteFolder) {
  ScratchDir dir;
  const auto r =
      run_command(quoted(rockcreep_exe()) + " run " + quoted(testing::data_dir() / "tiny_real.yaml") +
                  " --out " + quoted(dir / "run") + " --threads 1");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rockcreep: dem: "), std::string::npos) << "engine messages reach stderr";
  for (const char *f : {"case.yaml", "histories.h5", "cracks.h5", "snapshots.h5", "snapshots.xmf",
                        "summary.json", "run.log"}) {
    EXPECT_TRUE(fs::exists(dir / "run" / f)) << f;
  }
  const char *script =
      "import h5py, json, sys\n"
      "d = json.load(open(sys.argv[1] + '/summary.json'))\n"
      "assert d['status'] == 'completed' and d['balls'] > 50 and d['bonds'] > 0, d\n"
      "assert 0.2 < d['porosity'] < 0.6 and d['ucs_pa'] > 0, d\n"
      "g = h5py.File(sys.argv[1] + '/histories.h5', 'r')['dem']\n"
      "a = g['axial_strain'][:]\n"
      "assert len(a) == d['history_samples'] > 2 and a[-1] > 0.0009, a[-1]\n"
      "assert max(g['axial_stress'][:]) == d['peak_axial_stress_pa']\n"
      "print('ok')\n";
  testing::write_text(dir / "check.py", script);
  const auto py = run_command(std::string(testing::system_python()) + " " + quoted(dir / "check.py") + " " +
                              quoted(dir / "run"));
  EXPECT_EQ(py.status, 0) << py.output;
}

TEST(coupling_Executable, RealFemRunWritesHistories) {
  if (!Engines::fem_built()) GTEST_SKIP() << "built without the FEM (ROCKCREEP_WITH_FEM=OFF)";
  ScratchDir dir;
  const auto r = run_command(quoted(rockcreep_exe()) + " run " +
                             quoted(testing::data_dir() / "tiny_fem.yaml") + " --out " + quoted(dir / "run"));
  ASSERT_EQ(r.status, 0) << r.output;
  const char *script =
      "import h5py, json, sys\n"
      "d = json.load(open(sys.argv[1] + '/summary.json'))\n"
      "assert d['engine'] == 'fem' and d['fem_status'] == 'completed', d\n"
      "assert 'ucs_pa' not in d, 'DEM keys only when the DEM ran'\n"
      "g = h5py.File(sys.argv[1] + '/histories.h5', 'r')['fem']\n"
      "s = g['axial_stress'][:]\n"
      "assert len(s) == d['fem_history_samples'] > 2 and abs(s[-1] - 0.7 * 47.27e6) < 1e3, s[-1]\n"
      "assert g['axial_strain'][-1] > 0 and g['lateral_strain'][-1] < 0\n"
      "print('ok')\n";
  testing::write_text(dir / "check.py", script);
  const auto py = run_command(std::string(testing::system_python()) + " " + quoted(dir / "check.py") + " " +
                              quoted(dir / "run"));
  EXPECT_EQ(py.status, 0) << py.output;
}

TEST(coupling_Executable, RealDemConfigErrorIsExitTwo) {
  ScratchDir dir;
  std::string text = testing::read_text(testing::data_dir() / "tiny_real.yaml");
  text.replace(text.find("diameter: 16 mm"), 15, "diameter: 10 mm");  // too narrow for the balls
  const std::string rel = "../../../validation/materials/";
  text.replace(text.find(rel), rel.size(), (source_dir() / "validation/materials").string() + "/");
  testing::write_text(dir / "narrow.yaml", text);
  const auto r = run_command(quoted(rockcreep_exe()) + " run " + quoted(dir / "narrow.yaml") + " --out " +
                             quoted(dir / "run"));
  EXPECT_EQ(r.status, 2) << r.output;
  // The schema accepts it; dem::validate rejects it (a dem::ConfigError), placed at the key's line.
  EXPECT_EQ(
      r.output.rfind("rockcreep: error: " + (dir / "narrow.yaml").string() +
                         ":4: specimen.diameter: dem: 0.01: must be at least 6 x the largest ball radius",
                     0),
      0u)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "run"));
}

// A fixed time step under the material's bound (dem::validate) but above the specimen's own estimate is
// found once genesis has made the specimen: it used to end as a runtime error in a written folder; it is
// bad input (exit 2), placed at its line, and the folder goes.
TEST(coupling_Executable, FixedTimestepAboveTheSpecimensEstimateIsBadInputWithNothingLeft) {
  ScratchDir dir;
  std::string text = testing::read_text(testing::data_dir() / "tiny_real.yaml");
  const std::string solver = "solver: {sample_interval: 500}";
  text.replace(text.find(solver), solver.size(), "solver: {sample_interval: 500, fixed_timestep: 8e-7 s}");
  const std::string rel = "../../../validation/materials/";
  text.replace(text.find(rel), rel.size(), (source_dir() / "validation/materials").string() + "/");
  testing::write_text(dir / "step.yaml", text);
  EXPECT_EQ(run_command(quoted(rockcreep_exe()) + " check " + quoted(dir / "step.yaml")).status, 0);
  const auto r = run_command(quoted(rockcreep_exe()) + " run " + quoted(dir / "step.yaml") + " --out " +
                             quoted(dir / "run") + " --threads 1");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(
      r.output.find("rockcreep: error: " + (dir / "step.yaml").string() +
                    ":8: dem.solver.fixed_timestep: dem: 8e-07: must be at most the specimen's critical "
                    "time step estimate"),
      std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "run"));
}

}  // namespace
}  // namespace rockcreep::coupling
