// Run folders, driven by fake engines that report synthetic samples, cracks, snapshots and messages:
// every file's content, the .part discipline while a run is going or after it fails, stop requests,
// and that bad input leaves nothing behind.
#include <gtest/gtest.h>

#include "coupling/runner.h"
#include "test_util.h"

namespace rockcreep::coupling {
namespace {

namespace fs = std::filesystem;
using testing::minimal_case;
using testing::quoted;
using testing::run_command;
using testing::ScratchDir;
using testing::system_python;

// What the fake DEM does.
struct FakeDem {
  int samples = 20;
  dem::RunStatus status = dem::RunStatus::Completed;
  int hold_stage =
      -1;  // samples from the middle on belong to this stage, with creep time 100 s + 50 s/sample
  std::function<void(int, dem::Observer &)> at_sample;  // called after each sample
};

dem::Result fake_dem_run(const FakeDem &spec, dem::Observer &o) {
  o.on_message("genesis: 321 balls");
  dem::Result r;
  r.status = spec.status;
  std::int64_t tensile = 0, shear = 0;
  for (int i = 0; i < spec.samples; ++i) {
    dem::HistorySample s;
    s.step = 100 * i;
    s.time = 1e-3 * i;
    const bool in_hold = spec.hold_stage >= 0 && i >= spec.samples / 2;
    s.stage = in_hold ? spec.hold_stage : 0;
    s.creep_time = in_hold ? 100.0 + 50.0 * (i - spec.samples / 2) : 0;
    s.axial_stress = 1e6 * i;
    s.axial_strain = 1e-4 * i;
    s.lateral_strain = -0.3e-4 * i;
    s.volumetric_strain = s.axial_strain + 2 * s.lateral_strain;
    if (i % 4 == 3) {
      dem::Crack c;
      c.time = s.time;
      c.position = {0.001 * i, 0.002, 0.003};
      c.normal = {0, 0, 1};
      c.mode = i % 8 == 3 ? dem::CrackMode::Tensile : dem::CrackMode::Shear;
      (c.mode == dem::CrackMode::Tensile ? tensile : shear)++;
      c.bond_radius = 0.0019;
      c.ball_i = i;
      c.ball_j = i + 1;
      o.on_crack(c);
    }
    s.cracks_tensile = tensile;
    s.cracks_shear = shear;
    o.on_sample(s);
    if (i == 0 || i == spec.samples - 1) {
      dem::Snapshot snap;
      snap.time = s.time;
      snap.centers = {{0, 0, 0.002}, {0, 0, 0.006}};
      snap.velocities = {{0, 0, 0}, {0, 0, -0.01}};
      snap.radii = {0.002, 0.002};
      snap.bonds = {{0, 1}};
      snap.bond_radii = {0.002};
      o.on_snapshot(snap);
    }
    if (spec.at_sample) spec.at_sample(i, o);
    if (o.stop_requested()) {
      r.status = dem::RunStatus::Stopped;
      break;
    }
  }
  r.balls = 321;
  r.bonds_installed = 1234;
  r.porosity = 0.36;
  r.porosity_interior = 0.34;
  r.coordination = 5.5;
  r.bond_coordination = 6.25;
  r.floaters_grown = 12;
  r.floaters_removed = 3;
  r.floater_growth = 1.04;
  r.creep_cracks_tensile_before_collapse = 7;
  r.creep_cracks_shear_before_collapse = 2;
  r.creep_cracks_before_collapse = 9;
  r.collapse_cracks_tensile = 30;
  r.collapse_cracks_shear = 11;
  r.peak_axial_stress = 47e6;
  r.youngs_modulus = 12e9;
  r.poisson_ratio = 0.25;
  r.cracks_tensile = tensile;
  r.cracks_shear = shear;
  r.steps = 100 * spec.samples;
  o.on_message("done");
  return r;
}

Engines fake_engines(FakeDem spec = {}) {
  Engines e;
  e.dem_validate = [](const dem::Config &) {};
  e.dem_run = [spec](const dem::Config &, dem::Observer &o) { return fake_dem_run(spec, o); };
  e.dem_generate_packing = [](const dem::Config &, dem::Observer &) { return dem::Packing{}; };
  return e;
}

Case test_case(const fs::path &dir, const std::string &extra = "") {
  return parse_case(minimal_case(extra), dir / "case_source.yaml");
}

RunOptions options(const fs::path &out) {
  RunOptions o;
  o.out = out;
  o.flush_interval_s = 0;  // flush at every row
  return o;
}

std::vector<std::string> files_in(const fs::path &dir) {
  std::vector<std::string> names;
  for (const auto &e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

int python(const fs::path &dir, const std::string &script, const std::vector<std::string> &args,
           std::string *out) {
  testing::write_text(dir / "check.py", script);
  std::string cmd = std::string(system_python()) + " " + quoted(dir / "check.py");
  for (const std::string &a : args) cmd += " '" + a + "'";
  const auto r = run_command(cmd);
  if (out) *out = r.output;
  return r.status;
}

TEST(coupling_RunFolder, WritesEveryFileAndNoPartFiles) {
  ScratchDir dir;
  const RunOutcome r = run_case(test_case(dir.path()), fake_engines(), options(dir / "run"));
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_EQ(r.summary.status, "completed");
  EXPECT_EQ(files_in(dir / "run"),
            (std::vector<std::string>{"case.yaml", "cracks.h5", "histories.h5", "run.log", "snapshots.h5",
                                      "snapshots.xmf", "summary.json"}));
}

std::string without_comments(const std::string &yaml) {
  std::istringstream in(yaml);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    const auto hash = line.find("  #");
    out += (hash == std::string::npos ? line : line.substr(0, hash)) + "\n";
  }
  return out;
}

TEST(coupling_RunFolder, CaseYamlIsTheResolvedCase) {
  ScratchDir dir;
  const Case c = test_case(dir.path());
  run_case(c, fake_engines(), options(dir / "run"));
  const std::string text = testing::read_text(dir / "run/case.yaml");
  EXPECT_EQ(text, resolved_yaml(c));
  EXPECT_NE(text.find("diameter: 0.02 m"), std::string::npos);
  EXPECT_NE(text.find("target_porosity: 0.36"), std::string::npos) << "defaults are written out";
  const Case back = load_case(dir / "run/case.yaml");
  EXPECT_EQ(without_comments(resolved_yaml(back)), without_comments(text));
}

TEST(coupling_RunFolder, HistoriesHaveColumnsUnitsAndValues) {
  ScratchDir dir;
  run_case(test_case(dir.path()), fake_engines(), options(dir / "run"));
  const Hdf5Table t = read_hdf5_table(dir / "run/histories.h5", "dem");
  std::vector<std::string> expected;
  for (const auto &c : dem_history_columns()) expected.push_back(c.name);
  EXPECT_EQ(t.columns, expected);
  EXPECT_EQ(t.units.at("axial_stress"), "Pa");
  EXPECT_EQ(t.units.at("time"), "s");
  EXPECT_EQ(t.units.at("axial_strain"), "1");
  EXPECT_EQ(t.units.at("kinetic_energy"), "J");
  ASSERT_EQ(t.data.at("axial_stress").size(), 20u);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(t.data.at("axial_stress")[i], 1e6 * i);
    EXPECT_EQ(t.data.at("step")[i], 100.0 * i);
  }
  EXPECT_EQ(t.data.at("cracks_tensile").back() + t.data.at("cracks_shear").back(), 5);
}

TEST(coupling_RunFolder, HistoriesReadWithH5py) {
  ScratchDir dir;
  run_case(test_case(dir.path()), fake_engines(), options(dir / "run"));
  const char *script =
      "import h5py, sys\n"
      "s = lambda v: v.decode() if isinstance(v, bytes) else v\n"
      "with h5py.File(sys.argv[1], 'r') as f:\n"
      "    g = f['dem']\n"
      "    cols = [s(c) for c in g.attrs['columns']]\n"
      "    assert cols[:5] == ['step', 'time', 'creep_time', 'stage', 'axial_stress'], cols\n"
      "    for c in cols: assert g[c].dtype == 'float64' and g[c].ndim == 1, c\n"
      "    assert s(g['axial_stress'].attrs['units']) == 'Pa'\n"
      "    assert s(g['lateral_strain'].attrs['units']) == '1'\n"
      "    a = g['axial_stress'][:]\n"
      "    assert len(a) == 20 and a[7] == 7e6, a\n"
      "    v = g['volumetric_strain'][:]; e = g['axial_strain'][:]; l = g['lateral_strain'][:]\n"
      "    assert abs(v[10] - (e[10] + 2 * l[10])) < 1e-15\n"
      "print('ok')\n";
  std::string out;
  EXPECT_EQ(python(dir.path(), script, {(dir / "run/histories.h5").string()}, &out), 0) << out;
}

// Every field of the engines' HistorySample is a column, in declaration order (catches added fields).
TEST(coupling_RunFolder, HistoryColumnsAreTheSampleFields) {
  std::vector<std::string> dem_names, fem_names;
  for (const auto &c : dem_history_columns()) dem_names.push_back(c.name);
  for (const auto &c : fem_history_columns()) fem_names.push_back(c.name);
  EXPECT_EQ(dem_names, testing::struct_fields("dem/records.h", "HistorySample"));
  EXPECT_EQ(fem_names, testing::struct_fields("fem/records.h", "HistorySample"));
  std::vector<std::string> crack_fields = testing::struct_fields("dem/records.h", "Crack");
  EXPECT_EQ(crack_fields, (std::vector<std::string>{"time", "creep_time", "position", "normal", "mode",
                                                    "bond_radius", "stage", "ball_i", "ball_j"}))
      << "dem::Crack changed: update crack_columns()";
}

TEST(coupling_RunFolder, CracksFileListsEveryCrack) {
  ScratchDir dir;
  run_case(test_case(dir.path()), fake_engines(), options(dir / "run"));
  const Hdf5Table t = read_hdf5_table(dir / "run/cracks.h5", "cracks");
  EXPECT_EQ(t.columns, (std::vector<std::string>{"time_s", "creep_time_s", "x", "y", "z", "nx", "ny", "nz",
                                                 "mode", "bond_radius_m", "stage", "ball_i", "ball_j"}));
  ASSERT_EQ(t.data.at("x").size(), 5u);
  EXPECT_EQ(t.data.at("x")[0], 0.003);
  EXPECT_EQ(t.data.at("mode")[0], 0);  // i = 3: tensile
  EXPECT_EQ(t.data.at("mode")[1], 1);  // i = 7: shear
  EXPECT_EQ(t.data.at("ball_j")[1], 8);
  EXPECT_EQ(t.units.at("x"), "m");
  const char *script =
      "import h5py, sys\n"
      "g = h5py.File(sys.argv[1], 'r')['cracks']\n"
      "for c in ('mode', 'stage', 'ball_i', 'ball_j'): assert g[c].dtype.kind == 'i', c\n"
      "assert g['x'].dtype == 'float64' and list(g['mode'][:]) == [0, 1, 0, 1, 0]\n"
      "print('ok')\n";
  std::string out;
  EXPECT_EQ(python(dir.path(), script, {(dir / "run/cracks.h5").string()}, &out), 0) << out;
}

TEST(coupling_RunFolder, SummaryJsonHasHeadlineNumbersWithUnits) {
  ScratchDir dir;
  run_case(test_case(dir.path()), fake_engines(), options(dir / "run"));
  const char *script =
      "import json, sys\n"
      "d = json.load(open(sys.argv[1]))\n"
      "assert d['status'] == 'completed' and d['case'] == 'tiny' and d['engine'] == 'dem', d\n"
      "assert d['ucs_pa'] == 47e6 and d['youngs_modulus_pa'] == 12e9 and d['poisson_ratio'] == 0.25\n"
      "assert d['balls'] == 321 and d['bonds'] == 1234 and d['porosity'] == 0.36 and d['coordination'] == "
      "5.5\n"
      "assert d['porosity_interior'] == 0.34 and d['bond_coordination'] == 6.25\n"
      "assert d['floaters_grown'] == 12 and d['floaters_removed'] == 3 and d['floater_radius_growth'] == "
      "1.04\n"
      "assert d['creep_cracks_tensile_before_collapse'] == 7 and d['creep_cracks_shear_before_collapse'] == "
      "2\n"
      "assert d['creep_cracks_before_collapse'] == 9\n"
      "assert d['collapse_cracks_tensile'] == 30 and d['collapse_cracks_shear'] == 11\n"
      "assert d['cracks_tensile'] + d['cracks_shear'] == 5 == d['cracks_total']\n"
      "assert d['time_to_failure_s'] is None and d['steps'] == 2000 and d['wall_time_s'] >= 0\n"
      "assert d['history_samples'] == 20 and d['snapshots'] == 2\n"
      "print('ok')\n";
  std::string out;
  EXPECT_EQ(python(dir.path(), script, {(dir / "run/summary.json").string()}, &out), 0) << out;
}

TEST(coupling_RunFolder, RunLogHasEveryMessageTimestamped) {
  ScratchDir dir;
  std::vector<std::string> echoed;
  RunOptions opts = options(dir / "run");
  opts.progress = [&](const std::string &m) { echoed.push_back(m); };
  run_case(test_case(dir.path()), fake_engines(), opts);
  const std::string log = testing::read_text(dir / "run/run.log");
  // "2024-05-01T10:00:00.123Z +1.250s dem: genesis: 321 balls"
  const std::string message = "dem: genesis: 321 balls";
  const std::size_t at = log.find(message);
  ASSERT_NE(at, std::string::npos) << log;
  const std::size_t line_start = log.rfind('\n', at) == std::string::npos ? 0 : log.rfind('\n', at) + 1;
  const std::string stamp = log.substr(line_start, at - line_start);
  const std::string pattern = "dddd-dd-ddTdd:dd:dd.dddZ +";
  ASSERT_GT(stamp.size(), pattern.size() + 6) << stamp;
  for (std::size_t k = 0; k < pattern.size(); ++k) {
    if (pattern[k] == 'd') {
      EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(stamp[k]))) << stamp;
    } else {
      EXPECT_EQ(stamp[k], pattern[k]) << stamp;
    }
  }
  EXPECT_EQ(stamp.substr(stamp.size() - 2), "s ") << stamp;
  EXPECT_EQ(stamp[stamp.size() - 6], '.') << "elapsed seconds with 3 decimals: " << stamp;
  EXPECT_NE(log.find("dem: done"), std::string::npos);
  EXPECT_NE(log.find("status: completed"), std::string::npos);
  EXPECT_NE(std::find(echoed.begin(), echoed.end(), "dem: genesis: 321 balls"), echoed.end());
}

TEST(coupling_RunFolder, SnapshotsIndexBothTimes) {
  ScratchDir dir;
  run_case(test_case(dir.path()), fake_engines(), options(dir / "run"));
  const std::string xmf = testing::read_text(dir / "run/snapshots.xmf");
  EXPECT_NE(xmf.find("<Time Value=\"0\"/>"), std::string::npos);
  EXPECT_NE(xmf.find("<Time Value=\"0.019\"/>"), std::string::npos) << xmf;
  EXPECT_NE(xmf.find("snapshots.h5:/snapshot_000001/ball_centers"), std::string::npos);
}

TEST(coupling_RunFolder, NoSnapshotsWhenNoneAsked) {
  ScratchDir dir;
  run_case(test_case(dir.path(), "output: {snapshots: 0}\n"), fake_engines(), options(dir / "run"));
  EXPECT_FALSE(fs::exists(dir / "run/snapshots.h5"));
  EXPECT_FALSE(fs::exists(dir / "run/snapshots.xmf"));
}

TEST(coupling_RunFolder, WhileRunningOnlyPartFilesExistAndTheyAreReadable) {
  ScratchDir dir;
  const fs::path run = dir / "run";
  FakeDem spec;
  std::string seen;
  spec.at_sample = [&](int i, dem::Observer &) {
    if (i != 10) return;
    EXPECT_TRUE(fs::exists(run / "histories.h5.part"));
    EXPECT_FALSE(fs::exists(run / "histories.h5"));
    EXPECT_TRUE(fs::exists(run / "cracks.h5.part"));
    EXPECT_TRUE(fs::exists(run / "run.log.part"));
    EXPECT_FALSE(fs::exists(run / "summary.json"));
    EXPECT_TRUE(fs::exists(run / "case.yaml")) << "case.yaml is complete before the engine starts";
    // What has been flushed so far can be read by another process.
    const char *script =
        "import h5py, sys\n"
        "with h5py.File(sys.argv[1], 'r') as f: print('rows', len(f['dem']['axial_stress']))\n";
    python(dir.path(), script, {(run / "histories.h5.part").string()}, &seen);
  };
  run_case(test_case(dir.path()), fake_engines(spec), options(run));
  EXPECT_NE(seen.find("rows 11"), std::string::npos) << seen;
  EXPECT_TRUE(fs::exists(run / "histories.h5"));
  EXPECT_FALSE(fs::exists(run / "histories.h5.part"));
}

TEST(coupling_RunFolder, RuntimeFailureIsExitOneAndLeavesPartFiles) {
  ScratchDir dir;
  FakeDem spec;
  spec.at_sample = [](int i, dem::Observer &) {
    if (i == 5) throw std::runtime_error("disk on fire");
  };
  const RunOutcome r = run_case(test_case(dir.path()), fake_engines(spec), options(dir / "run"));
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_EQ(r.summary.status, "error");
  EXPECT_FALSE(fs::exists(dir / "run/histories.h5"));
  EXPECT_TRUE(fs::exists(dir / "run/histories.h5.part"));
  EXPECT_TRUE(fs::exists(dir / "run/run.log"));
  EXPECT_NE(testing::read_text(dir / "run/run.log").find("error: disk on fire"), std::string::npos);
  const std::string summary = testing::read_text(dir / "run/summary.json");
  EXPECT_NE(summary.find("\"status\": \"error\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("disk on fire"), std::string::npos);
  EXPECT_EQ(read_hdf5_table(dir / "run/histories.h5.part", "dem").data.at("step").size(), 6u);
}

TEST(coupling_RunFolder, StopRequestEndsTheRunWithCompleteFiles) {
  ScratchDir dir;
  std::atomic<bool> stop{false};
  FakeDem spec;
  spec.at_sample = [&](int i, dem::Observer &) {
    if (i == 7) stop = true;  // what the SIGINT handler does
  };
  RunOptions opts = options(dir / "run");
  opts.stop = &stop;
  const RunOutcome r = run_case(test_case(dir.path()), fake_engines(spec), opts);
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_EQ(r.summary.status, "stopped");
  EXPECT_EQ(read_hdf5_table(dir / "run/histories.h5", "dem").data.at("step").size(), 8u);
  EXPECT_TRUE(fs::exists(dir / "run/summary.json"));
}

TEST(coupling_RunFolder, BadInputWritesNothing) {
  ScratchDir dir;
  Engines e = fake_engines();
  e.dem_validate = [](const dem::Config &) {
    throw EngineConfigError("dem: solver.local_damping must be < 1");
  };
  EXPECT_THROW(run_case(test_case(dir.path()), e, options(dir / "run")), EngineConfigError);
  EXPECT_FALSE(fs::exists(dir / "run"));
}

TEST(coupling_RunFolder, EngineRejectingInputWhileRunningRemovesWhatWasWritten) {
  ScratchDir dir;
  FakeDem spec;
  spec.at_sample = [](int i, dem::Observer &) {
    if (i == 2) throw EngineConfigError("dem: no room for the balls");
  };
  EXPECT_THROW(run_case(test_case(dir.path()), fake_engines(spec), options(dir / "run")), EngineConfigError);
  EXPECT_FALSE(fs::exists(dir / "run"));
}

TEST(coupling_RunFolder, RefusesANonEmptyFolderUnlessForced) {
  ScratchDir dir;
  testing::write_text(dir / "run/old.txt", "keep me");
  EXPECT_THROW(run_case(test_case(dir.path()), fake_engines(), options(dir / "run")), UsageError);
  EXPECT_EQ(files_in(dir / "run"), std::vector<std::string>{"old.txt"});
  RunOptions opts = options(dir / "run");
  opts.overwrite = true;
  EXPECT_EQ(run_case(test_case(dir.path()), fake_engines(), opts).exit_status, 0);
  EXPECT_TRUE(fs::exists(dir / "run/old.txt"));
  EXPECT_TRUE(fs::exists(dir / "run/summary.json"));
  // A forced run without snapshots leaves none of the earlier run's behind.
  EXPECT_TRUE(fs::exists(dir / "run/snapshots.xmf"));
  run_case(test_case(dir.path(), "output: {snapshots: 0}\n"), fake_engines(), opts);
  EXPECT_FALSE(fs::exists(dir / "run/snapshots.xmf"));
  EXPECT_FALSE(fs::exists(dir / "run/snapshots.h5"));
}

TEST(coupling_RunFolder, UncreatableFolderIsBadInput) {
  ScratchDir dir;
  testing::write_text(dir / "file", "x");
  EXPECT_THROW(run_case(test_case(dir.path()), fake_engines(), options(dir / "file/run")), UsageError);
}

TEST(coupling_RunFolder, TimeToFailureIsMeasuredFromTheFailedHold) {
  ScratchDir dir;
  const Case c = parse_case(
      "material: {reference_ucs: 40 MPa}\n"
      "protocol:\n  - ramp: {axial_stress: 0.8 UCS}\n  - hold: {until: failure}\n",
      dir / "creep.yaml");
  FakeDem spec;
  spec.status = dem::RunStatus::Failed;
  spec.hold_stage = 1;  // samples 10..19 in the hold, creep time 100 .. 550 s
  const RunOutcome r = run_case(c, fake_engines(spec), options(dir / "run"));
  EXPECT_EQ(r.exit_status, 0) << "a specimen that fails is a successful run";
  EXPECT_EQ(r.summary.status, "failed");
  EXPECT_DOUBLE_EQ(r.summary.dem_time_to_failure, 450.0);
  EXPECT_NE(testing::read_text(dir / "run/summary.json").find("\"time_to_failure_s\": 450"),
            std::string::npos);
}

TEST(coupling_RunFolder, EngineTimeToFailureWins) {
  ScratchDir dir;
  Engines e = fake_engines();
  e.dem_run = [](const dem::Config &, dem::Observer &) {
    dem::Result r;
    r.status = dem::RunStatus::Failed;
    r.time_to_failure = 1234.5;
    return r;
  };
  const RunOutcome r = run_case(test_case(dir.path()), e, options(dir / "run"));
  EXPECT_DOUBLE_EQ(r.summary.dem_time_to_failure, 1234.5);
}

TEST(coupling_RunFolder, FemHistoriesGoToTheirOwnGroup) {
  ScratchDir dir;
  Engines e = fake_engines();
  e.fem_validate = [](const fem::Config &) {};
  e.fem_run = [](const fem::Config &config, fem::Observer &o) {
    EXPECT_FALSE(o.field_output_stem().empty());
    for (int i = 0; i < 3; ++i) {
      fem::HistorySample s;
      s.step = i;
      s.time = 10.0 * i;
      s.axial_stress = config.material.reference_ucs * 0.1 * i;
      s.max_damage = 0.1 * i;
      o.on_sample(s);
    }
    o.on_message("converged");
    fem::Result r;
    r.time_to_failure = 1234;
    r.steps = 3;
    return r;
  };
  const RunOutcome r = run_case(test_case(dir.path(), "engine: both\n"), e, options(dir / "run"));
  EXPECT_EQ(r.exit_status, 0);
  const Hdf5Table f = read_hdf5_table(dir / "run/histories.h5", "fem");
  EXPECT_EQ(f.data.at("axial_stress"), (std::vector<double>{0, 4e6, 8e6}));
  EXPECT_EQ(f.units.at("max_damage"), "1");
  EXPECT_EQ(read_hdf5_table(dir / "run/histories.h5", "dem").data.at("step").size(), 20u);
  const std::string summary = testing::read_text(dir / "run/summary.json");
  EXPECT_NE(summary.find("\"fem_time_to_failure_s\": 1234"), std::string::npos) << summary;
  EXPECT_NE(testing::read_text(dir / "run/run.log").find("fem: converged"), std::string::npos);
}

TEST(coupling_RunFolder, FemWithoutTheFemEngineIsBadInput) {
  ScratchDir dir;
  EXPECT_THROW(run_case(test_case(dir.path(), "engine: fem\n"), fake_engines(), options(dir / "run")),
               UsageError);
  EXPECT_FALSE(fs::exists(dir / "run"));
}

TEST(coupling_Pack, ExportsWhatTheGenesisMakes) {
  ScratchDir dir;
  Engines e = fake_engines();
  e.dem_generate_packing = [](const dem::Config &c, dem::Observer &o) {
    o.on_message("placing");
    dem::Packing p;
    p.centers = {{0, 0, c.specimen.height / 2}};
    p.radii = {c.material.radius_min};
    return p;
  };
  std::vector<std::string> messages;
  const Case c = test_case(dir.path());
  export_packing(c, e, dir / "out/p.csv", [&](const std::string &m) { messages.push_back(m); });
  export_packing(c, e, dir / "out/p.h5", {});
  EXPECT_EQ(testing::read_text(dir / "out/p.csv"), "x_m,y_m,z_m,radius_m\n0,0,0.02,0.002\n");
  EXPECT_EQ(messages.front(), "dem: placing");
  EXPECT_THROW(export_packing(c, e, dir / "out/p.txt", {}), UsageError);
}

TEST(coupling_RunFolder, MultistageRunGetsAPerStageSummary) {
  // 60 -> 70 -> 80% step loading, 4 h at the first two levels, the last held until failure. Each hold
  // creeps at its own rate (1, 3, 10 x 1e-9 1/s, dilating 2.5 x faster); cracks grow in the holds.
  ScratchDir dir;
  const Case c = parse_case(
      "material: {reference_ucs: 40 MPa}\n"
      "protocol:\n  - ramp: {axial_stress: 0.6 UCS}\n  - hold: {duration: 4 h}\n"
      "  - ramp: {axial_stress: 0.7 UCS}\n  - hold: {duration: 4 h}\n"
      "  - ramp: {axial_stress: 0.8 UCS}\n  - hold: {until: failure}\n",
      dir / "step.yaml");
  const double rates[] = {1e-9, 3e-9, 1e-8};
  Engines e = fake_engines();
  e.dem_run = [&rates](const dem::Config &, dem::Observer &o) {
    double t = 0, ea = 0, el = 0;
    std::int64_t cracks = 0, step = 0;
    auto sample = [&](int stage, double stress) {
      dem::HistorySample s;
      s.step = step += 100;
      s.stage = stage, s.creep_time = t, s.axial_stress = stress;
      s.axial_strain = ea, s.lateral_strain = el, s.volumetric_strain = ea + 2 * el;
      s.cracks_tensile = cracks;
      o.on_sample(s);
    };
    for (int level = 0; level < 3; ++level) {
      const double sigma = (0.6 + 0.1 * level) * 40e6;
      for (int i = 1; i <= 10; ++i) {  // the ramp: elastic, no creep time
        ea += sigma / 10 / 12e9, el -= 0.3 * sigma / 10 / 12e9;
        sample(2 * level, sigma * i / 10);
      }
      const double duration = level < 2 ? 4 * 3600.0 : 3600.0;
      for (int i = 0; i <= 40; ++i) {
        if (i > 0) {
          const double dt = duration / 40;
          t += dt, ea += rates[level] * dt, el -= 2.5 * rates[level] * dt, cracks += level + 1;
        }
        sample(2 * level + 1, sigma);
      }
    }
    dem::Result r;
    r.status = dem::RunStatus::Failed;
    r.time_to_failure = 3600;
    r.bonds_installed = 1000;
    return r;
  };
  const RunOutcome r = run_case(c, e, options(dir / "run"));
  ASSERT_EQ(r.exit_status, 0);
  const auto &st = r.summary.dem_stages;
  ASSERT_EQ(st.size(), 6u);
  for (int level = 0; level < 3; ++level) {
    SCOPED_TRACE(level);
    const auto &ramp = st[2 * level], &hold = st[2 * level + 1];
    EXPECT_EQ(ramp.kind, "ramp");
    EXPECT_FALSE(ramp.hold);
    EXPECT_EQ(hold.kind, "hold");
    EXPECT_NEAR(hold.axial_stress_end, (0.6 + 0.1 * level) * 40e6, 1);
    EXPECT_NEAR(hold.end_time - hold.start_time, level < 2 ? 14400 : 3600, 1e-6);
    EXPECT_NEAR(hold.rates.secondary_axial / rates[level], 1, 1e-9);
    EXPECT_NEAR(hold.rates.min_axial / rates[level], 1, 1e-9);
    EXPECT_NEAR(hold.rates.secondary_lateral / (2.5 * rates[level]), 1, 1e-9);
    EXPECT_NEAR(hold.damage_end - hold.damage_start, 40.0 * (level + 1) / 1000,
                1e-12);  // broken-bond fraction
    EXPECT_EQ(hold.failed, level == 2);
    EXPECT_TRUE(hold.turning.found);  // dilation 2.5 x the shortening: the volume grows at once
  }
  EXPECT_DOUBLE_EQ(st[5].time_to_failure, 3600);
  EXPECT_EQ(st[5].damage_growth.size(), 21u);
  EXPECT_TRUE(st[3].damage_growth.empty());
  // summary.json: the same list, every hold with its own rates.
  const std::string json = testing::read_text(dir / "run" / "summary.json");
  const auto at = json.find("\"stages\"");
  ASSERT_NE(at, std::string::npos);
  std::size_t holds = 0;
  for (auto p = json.find("\"secondary_axial_strain_rate_per_s\"", at); p != std::string::npos;
       p = json.find("\"secondary_axial_strain_rate_per_s\"", p + 1))
    ++holds;
  EXPECT_EQ(holds, 3u);
  EXPECT_NE(json.find("\"name\": \"hold_3\""), std::string::npos) << json.substr(at, 600);
}

}  // namespace
}  // namespace rockcreep::coupling
