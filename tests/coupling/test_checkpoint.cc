// Checkpoints at the edge: `rockcreep run --resume` continues a stopped DEM run (SIGINT, --max-wall-time)
// to the same run folder as a run that never stopped; a missing, malformed or foreign checkpoint is bad
// input (exit 2) and changes nothing; dem/checkpoint.cc's codecs name every field of what they save.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "coupling/case.h"
#include "coupling/cli.h"
#include "coupling/estimate.h"
#include "coupling/hdf5_table.h"
#include "dem/checkpoint.h"
#include "test_util.h"

namespace rockcreep::coupling {
namespace {

namespace fs = std::filesystem;
using testing::quoted;
using testing::rockcreep_exe;
using testing::run_command;
using testing::ScratchDir;

fs::path creep_case() { return testing::data_dir() / "small_creep.yaml"; }

std::string run_exe(const std::string &args) { return quoted(rockcreep_exe()) + " run " + args; }

// Compares two run folders with h5py: every history and crack column, the snapshot groups, and every
// summary.json field but the wall times (and, with `store`, but the specimen store's record).
void expect_same_folder(const fs::path &a, const fs::path &b, const ScratchDir &dir, bool store = false) {
  const char *script =
      "import h5py, json, sys\n"
      "a, b = sys.argv[1], sys.argv[2]\n"
      "for f, g in (('histories.h5', 'dem'), ('cracks.h5', 'cracks')):\n"
      "    x, y = h5py.File(a + '/' + f, 'r')[g], h5py.File(b + '/' + f, 'r')[g]\n"
      "    assert list(x.attrs['columns']) == list(y.attrs['columns'])\n"
      "    for c in x.attrs['columns']:\n"
      "        assert len(x[c]) == len(y[c]) and (x[c][:] == y[c][:]).all(), (f, c, len(x[c]), len(y[c]))\n"
      "ja, jb = json.load(open(a + '/summary.json')), json.load(open(b + '/summary.json'))\n"
      "if len(sys.argv) > 3:\n"
      "    ja.pop('specimen', None), jb.pop('specimen', None)\n"
      "assert set(ja) == set(jb), set(ja) ^ set(jb)\n"
      "for k in ja:\n"
      "    assert 'wall_time' in k or ja[k] == jb[k], (k, ja[k], jb[k])\n"
      "assert ja['status'] == 'failed' and ja['time_to_failure_s'] > 0, ja\n"
      "assert list(h5py.File(a + '/snapshots.h5', 'r')) == list(h5py.File(b + '/snapshots.h5', 'r'))\n"
      "print('same folders: t_f', ja['time_to_failure_s'], 's,', ja['cracks_total'], 'cracks')\n";
  testing::write_text(dir / "compare.py", script);
  const auto py = run_command(std::string(testing::system_python()) + " " + quoted(dir / "compare.py") + " " +
                              quoted(a) + " " + quoted(b) + (store ? " store" : ""));
  EXPECT_EQ(py.status, 0) << py.output;
  std::printf("%s", py.output.c_str());
}

// The folder's files and their contents.
std::map<std::string, std::string> folder_contents(const fs::path &dir) {
  std::map<std::string, std::string> m;
  for (const auto &e : fs::directory_iterator(dir))
    m[e.path().filename().string()] = testing::read_text(e.path());
  return m;
}

TEST(coupling_Checkpoint, RunStoppedBySigintAndWallTimeResumesToTheSameFolder) {
  ScratchDir dir;
  // The run that never stops runs beside the one stopped by SIGINT once its hold has begun: the stop
  // comes at the hold's next creep step, with a checkpoint there. (Waiting for a periodic checkpoint in
  // the hold raced the hold's end on a fast machine: the hold can take less than checkpoint_interval.)
  const fs::path out = dir / "stopped";
  const std::string script =
      "#!/bin/sh\n" + run_exe(quoted(creep_case()) + " --out " + quoted(dir / "whole")) +
      " > /dev/null 2>&1 & whole=$!\n" + run_exe(quoted(creep_case()) + " --out " + quoted(out)) +
      " & pid=$!\n"
      "while kill -0 $pid 2>/dev/null && ! grep -q 'hold at axial stress' " +
      quoted(out / "run.log.part") +
      " 2>/dev/null; do sleep 0.05; done\n"
      "kill -INT $pid; wait $pid; echo \"exit status $?\"\n"
      "wait $whole; echo \"uninterrupted exit status $?\"\n";
  testing::write_text(dir / "stop.sh", script);
  const auto stopped = run_command("sh " + quoted(dir / "stop.sh"));
  ASSERT_NE(stopped.output.find("uninterrupted exit status 0"), std::string::npos) << stopped.output;
  EXPECT_FALSE(fs::exists(dir / "whole" / kCheckpointFile)) << "a finished run leaves no checkpoint";
  ASSERT_NE(stopped.output.find("\nexit status 1"), std::string::npos) << stopped.output;
  EXPECT_NE(stopped.output.find("resume with: rockcreep run " + creep_case().string() + " --out " +
                                out.string() + " --resume"),
            std::string::npos)
      << stopped.output;
  EXPECT_NE(testing::read_text(out / "summary.json").find("\"status\": \"stopped\""), std::string::npos);
  ASSERT_TRUE(fs::exists(out / kCheckpointFile));
  // Resumed in short sessions that the wall-time limit stops (each gets past a checkpoint), until done.
  int sessions = 0, status = 1;
  std::string last;
  while (status == 1 && sessions < 20) {
    const auto r = run_command(
        run_exe(quoted(creep_case()) + " --out " + quoted(out) + " --resume --max-wall-time 1.5"));
    status = r.status, last = r.output, ++sessions;
    if (status == 1) {
      EXPECT_NE(r.output.find("wall-time limit of 1.5 s reached"), std::string::npos) << r.output;
    }
  }
  ASSERT_EQ(status, 0) << last;
  std::printf("resumed in %d sessions\n", sessions);
  EXPECT_FALSE(fs::exists(out / kCheckpointFile));
  const std::string log = testing::read_text(out / "run.log");
  EXPECT_NE(log.find("stop requested"), std::string::npos) << "run.log keeps the earlier sessions";
  EXPECT_NE(log.find("resumed from a checkpoint at stage 1"), std::string::npos);
  expect_same_folder(dir / "whole", out, dir);
}

// ---- Bad checkpoints, through the CLI with a fake engine ----------------------------------------------

// A DEM that reports three samples and a checkpoint, then stops; it resumes by reporting the rest.
CliEnvironment checkpointing_env(int *resumed = nullptr) {
  CliEnvironment env;
  env.install_signal_handlers = false;
  env.engines.dem_validate = [](const dem::Config &) {};
  env.engines.dem_run = [](const dem::Config &c, dem::Observer &o) {
    dem::Checkpoint ck;
    ck.config_fingerprint = dem::config_fingerprint(c);
    for (int i = 0; i < 3; ++i) {
      dem::HistorySample s;
      s.step = i;
      o.on_sample(s);
      ck.simulation.samples.push_back(s);
    }
    o.on_checkpoint(ck);
    dem::Result r;
    r.status = dem::RunStatus::Stopped;
    return r;
  };
  env.engines.dem_resume = [resumed](const dem::Config &, dem::Observer &o, const dem::Checkpoint &ck) {
    for (const auto &s : ck.simulation.samples) o.on_sample(s);
    if (resumed) ++*resumed;
    return dem::Result{};
  };
  return env;
}

struct CliResult {
  int status;
  std::string err;
};
CliResult cli(const std::vector<std::string> &args, const CliEnvironment &env) {
  std::vector<std::string> all = {"rockcreep"};
  all.insert(all.end(), args.begin(), args.end());
  std::ostringstream out, err;
  const int status = run_cli(all, out, err, env);
  return {status, err.str()};
}

TEST(coupling_Checkpoint, BadCheckpointIsExitTwoAndChangesNothing) {
  ScratchDir dir;
  const std::string run_dir = (dir / "run").string(), the_case = creep_case().string();
  int resumed = 0;
  const CliEnvironment env = checkpointing_env(&resumed);
  const CliResult first = cli({"run", the_case, "--out", run_dir}, env);
  ASSERT_EQ(first.status, 1) << first.err;
  EXPECT_NE(first.err.find("--resume"), std::string::npos) << first.err;
  const fs::path ckpt = dir / "run" / kCheckpointFile;
  ASSERT_TRUE(fs::exists(ckpt));
  const std::string good = testing::read_text(ckpt);
  const auto before = folder_contents(dir / "run");
  auto refused = [&](const std::vector<std::string> &args, const std::string &what) {
    const CliResult r = cli(args, env);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(r.err.rfind("rockcreep: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_EQ(resumed, 0);
  };
  // Truncated (a copy cut short), corrupt, or of another case: refused, and the folder is as it was.
  testing::write_text(ckpt, good.substr(0, good.size() - 9));
  refused({"run", the_case, "--out", run_dir, "--resume"}, "truncated");
  testing::write_text(ckpt, good.substr(0, 30));
  refused({"run", the_case, "--out", run_dir, "--resume"}, "truncated");
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 1;
  testing::write_text(ckpt, flipped);
  refused({"run", the_case, "--out", run_dir, "--resume"}, "checksum");
  testing::write_text(ckpt, good);
  std::string other = testing::read_text(creep_case());
  other.replace(other.find("seed: 7"), 7, "seed: 8");
  const std::string rel = "../../../validation/materials/";
  other.replace(other.find(rel), rel.size(), (testing::source_dir() / "validation/materials").string() + "/");
  testing::write_text(dir / "other.yaml", other);
  refused({"run", (dir / "other.yaml").string(), "--out", run_dir, "--resume"}, "another case");
  EXPECT_EQ(folder_contents(dir / "run"), before);
  // A fresh run into the folder must say what it would lose; no checkpoint at all is bad input as well.
  refused({"run", the_case, "--out", run_dir}, "--resume continues it");
  refused({"run", the_case, "--out", (dir / "none").string(), "--resume"}, "no run there");
  EXPECT_FALSE(fs::exists(dir / "none"));
  // A run killed during genesis leaves its folder without a checkpoint: the message says to rerun it.
  fs::create_directories(dir / "killed");
  testing::write_text(dir / "killed/run.log", "genesis: placed 167 balls\n");
  refused({"run", the_case, "--out", (dir / "killed").string(), "--resume"},
          "stopped before its first checkpoint, which is written once genesis has built the specimen");
  EXPECT_EQ(folder_contents(dir / "run"), before);
  // The good checkpoint resumes; a finished run leaves none behind. The resolved case.yaml in the folder
  // is the same case as the file it was resolved from.
  const CliResult ok = cli({"run", (dir / "run/case.yaml").string(), "--out", run_dir, "--resume"}, env);
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_EQ(resumed, 1);
  EXPECT_FALSE(fs::exists(ckpt));
  EXPECT_EQ(read_hdf5_table(dir / "run/histories.h5", "dem").data.at("step").size(), 3u);
}

TEST(coupling_Checkpoint, MaxWallTimeOptionIsChecked) {
  ScratchDir dir;
  const CliEnvironment env = checkpointing_env();
  for (const char *bad : {"0", "-3", "soon", "2 kg"}) {
    const CliResult r =
        cli({"run", creep_case().string(), "--out", (dir / "r").string(), "--max-wall-time", bad}, env);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_NE(r.err.find("--max-wall-time"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "r"));
  // The engine gets the limit; the folder's case.yaml keeps the case's own (none), so a run resumed
  // from that case.yaml is not stopped by the limit of the session before (it used to be written there).
  double engine_limit = -1;
  CliEnvironment seen = env;
  seen.engines.dem_run = [&engine_limit, run = env.engines.dem_run](const dem::Config &c, dem::Observer &o) {
    engine_limit = c.solver.max_wall_time;
    return run(c, o);
  };
  const std::vector<std::pair<std::string, double>> good = {{"90", 90}, {"2h", 7200}, {"30 min", 1800}};
  for (std::size_t k = 0; k < good.size(); ++k) {
    const std::string out = (dir / ("ok" + std::to_string(k))).string();
    const CliResult r =
        cli({"run", creep_case().string(), "--out", out, "--max-wall-time", good[k].first}, seen);
    EXPECT_EQ(r.status, 1) << good[k].first << ": " << r.err;  // the fake engine stops with a checkpoint
    EXPECT_EQ(engine_limit, good[k].second) << good[k].first;
    const std::string yaml = testing::read_text(fs::path(out) / "case.yaml");
    EXPECT_NE(yaml.find("max_wall_time: 0 s"), std::string::npos) << good[k].first << "\n" << yaml;
    EXPECT_EQ(load_case(fs::path(out) / "case.yaml").dem.solver.max_wall_time, 0) << good[k].first;
  }
}

TEST(coupling_Checkpoint, CaseHashIsThatOfTheResolvedCase) {
  // A run folder's case.yaml resumes the run as well as the case file it came from; run control does not
  // enter the hash, a value that changes results does.
  int checked = 0;
  for (const auto &e : fs::directory_iterator(testing::source_dir() / "validation/cases")) {
    if (e.path().extension() != ".yaml") continue;
    if (is_estimate_file(e.path())) continue;  // structure estimates have no run checkpoint
    const Case c = load_case(e.path());
    EXPECT_EQ(case_hash(parse_case(resolved_yaml(c), e.path())), case_hash(c)) << e.path();
    Case k = c;
    k.dem.solver.threads = 7, k.dem.solver.max_wall_time = 60, k.dem.solver.checkpoint_interval = 1;
    EXPECT_EQ(case_hash(k), case_hash(c));
    k.dem.specimen.seed += 1;
    EXPECT_NE(case_hash(k), case_hash(c));
    ++checked;
  }
  EXPECT_GE(checked, 4);
}

// ---- The codecs cover every field ----------------------------------------------------------------------

TEST(coupling_Checkpoint, CodecsNameEveryField) {
  // dem/checkpoint.cc writes each field of these structs as io(x.<field>): a field added to one of them
  // later fails here until the checkpoint (and the fingerprint) carry it.
  const std::string codec = testing::read_text(testing::source_dir() / "dem/checkpoint.cc");
  const std::vector<std::pair<std::string, std::string>> structs = {
      {"dem/records.h", "Crack"},          {"dem/records.h", "HistorySample"},
      {"dem/records.h", "Snapshot"},       {"dem/records.h", "Result"},
      {"dem/creep.h", "CreepLoopState"},   {"dem/checkpoint.h", "SimulationState"},
      {"dem/engine.h", "Platen"},          {"dem/engine.h", "LateralWall"},
      {"dem/engine.h", "Servo"},           {"dem/engine.h", "Walls"},
      {"dem/config.h", "Material"},        {"dem/config.h", "Specimen"},
      {"dem/config.h", "Genesis"},         {"dem/config.h", "Solver"},
      {"protocol/stage.h", "Stage"},       {"dem/config.h", "Output"},
      {"dem/contact_law.h", "BondParams"}, {"dem/records.h", "CrackGrowthPoint"},
  };
  // Left out of the fingerprint on purpose: they change no result (dem/checkpoint.h).
  const std::set<std::string> run_control = {"Solver::threads", "Solver::checkpoint_interval",
                                             "Solver::max_wall_time"};
  int checked = 0;
  for (const auto &[header, name] : structs) {
    for (std::string f : testing::struct_fields(header, name)) {
      f = f.substr(0, f.find('['));
      if (run_control.count(name + "::" + f)) continue;
      EXPECT_TRUE(codec.find("." + f + ")") != std::string::npos)
          << name << "::" << f << " is not in dem/checkpoint.cc";
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

// ---- The specimen store -------------------------------------------------------------------------------

std::string summary_of(const fs::path &run) { return testing::read_text(run / "summary.json"); }

TEST(coupling_SpecimenStore, RunsFromTheStoreGiveTheFolderOfAFreshRunBitwise) {
  const ScratchDir dir;
  const fs::path store = dir / "store";
  // Built and stored by the first run, taken from the store by the second; the third builds its own.
  const auto a = run_command(
      run_exe(quoted(creep_case()) + " --out " + quoted(dir / "a") + " --specimens " + quoted(store)));
  ASSERT_EQ(a.status, 0) << a.output;
  const auto b = run_command(
      run_exe(quoted(creep_case()) + " --out " + quoted(dir / "b") + " --specimens " + quoted(store)));
  ASSERT_EQ(b.status, 0) << b.output;
  const auto c = run_command(run_exe(quoted(creep_case()) + " --out " + quoted(dir / "c")));
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_NE(summary_of(dir / "a").find("\"reused\": false"), std::string::npos) << summary_of(dir / "a");
  EXPECT_NE(summary_of(dir / "b").find("\"reused\": true"), std::string::npos) << summary_of(dir / "b");
  EXPECT_EQ(summary_of(dir / "c").find("\"specimen\""), std::string::npos);
  EXPECT_NE(b.output.find("comes from the specimen store"), std::string::npos) << b.output;
  EXPECT_EQ(b.output.find("genesis: placed"), b.output.rfind("genesis: placed"))
      << b.output;  // once, replayed
  std::size_t files = 0;
  for (const auto &e : fs::directory_iterator(store)) files += e.path().extension() == ".h5";
  EXPECT_EQ(files, 1u);
  expect_same_folder(dir / "b", dir / "c", dir, true);
  expect_same_folder(dir / "a", dir / "b", dir, true);
}

TEST(coupling_SpecimenStore, UnreadableStoredSpecimenIsSetAsideAndBuiltAgain) {
  const ScratchDir dir;
  const fs::path store = dir / "store";
  const fs::path ucs = testing::data_dir() / "small_ucs.yaml";
  ASSERT_EQ(
      run_command(run_exe(quoted(ucs) + " --out " + quoted(dir / "a") + " --specimens " + quoted(store)))
          .status,
      0);
  fs::path file;
  for (const auto &e : fs::directory_iterator(store))
    if (e.path().extension() == ".h5") file = e.path();
  ASSERT_FALSE(file.empty());
  // Flip a byte inside the encoded specimen: its checksum no longer matches.
  {
    std::string bytes = testing::read_text(file);
    bytes[bytes.size() / 2] ^= 0x5a;
    testing::write_text(file, bytes);
  }
  const auto b =
      run_command(run_exe(quoted(ucs) + " --out " + quoted(dir / "b") + " --specimens " + quoted(store)));
  ASSERT_EQ(b.status, 0) << b.output;
  EXPECT_NE(b.output.find("is unusable"), std::string::npos) << b.output;
  EXPECT_TRUE(fs::exists(file.string() + ".bad"));
  EXPECT_TRUE(fs::exists(file));  // built again
  EXPECT_NE(summary_of(dir / "b").find("\"reused\": false"), std::string::npos);
  // A store folder that cannot be made is a runtime failure, named.
  testing::write_text(dir / "plain", "x");
  const auto c = run_command(
      run_exe(quoted(ucs) + " --out " + quoted(dir / "c") + " --specimens " + quoted(dir / "plain/store")));
  EXPECT_NE(c.status, 0);
  EXPECT_NE(c.output.find("specimen store"), std::string::npos) << c.output;
}

TEST(coupling_SpecimenStore, TwoRunsThatNeedTheSameSpecimenBuildItOnce) {
  const ScratchDir dir;
  const fs::path store = dir / "store";
  const fs::path ucs = testing::data_dir() / "small_ucs.yaml";
  const std::string one =
      run_exe(quoted(ucs) + " --out " + quoted(dir / "a") + " --specimens " + quoted(store));
  const std::string two =
      run_exe(quoted(ucs) + " --out " + quoted(dir / "b") + " --specimens " + quoted(store));
  const auto r = run_command("(" + one + " > " + quoted(dir / "a.log") + " 2>&1 & " + two + " > " +
                             quoted(dir / "b.log") + " 2>&1; wait $!) ; wait");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string sa = summary_of(dir / "a"), sb = summary_of(dir / "b");
  const int reused =
      (sa.find("\"reused\": true") != std::string::npos) + (sb.find("\"reused\": true") != std::string::npos);
  EXPECT_EQ(reused, 1) << sa << sb;
  EXPECT_EQ(testing::read_text(dir / "a/histories.h5").size() > 0, true);
  std::size_t files = 0;
  for (const auto &e : fs::directory_iterator(store)) files += e.path().extension() == ".h5";
  EXPECT_EQ(files, 1u);
}

TEST(coupling_SpecimenStore, KeyNamesEveryFieldOrSaysWhyNot) {
  // dem/checkpoint.cc's specimen_fields (with specimen_genesis_solver_fields, which comes just before it)
  // writes each field the bonded specimen depends on as io(x.<field>); the rest are listed here, with the
  // reason. A new field of these structs fails here until it is in one.
  const std::string codec = testing::read_text(testing::source_dir() / "dem/checkpoint.cc");
  const auto b = codec.find("void specimen_genesis_solver_fields("), s = codec.find("void specimen_fields(");
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(s, std::string::npos);
  ASSERT_LT(b, s);
  const std::string body = codec.substr(b, codec.find("\n}\n", s) - b);
  ASSERT_NE(body.find("specimen_genesis_solver_fields(io, c)"), std::string::npos);
  const std::set<std::string> not_in_key = {// the creep law and what "0.7 UCS" refers to: read only by holds
                                            "Material::psc_beta1", "Material::psc_beta2",
                                            "Material::psc_activation_stress", "Material::reference_ucs",
                                            // holds and stress ramps only
                                            "Solver::creep_scheme", "Solver::creep_max_equilibrium_steps",
                                            "Solver::creep_fixed_step", "Solver::ramp_strain_rate",
                                            // run control: no result changes
                                            "Solver::threads", "Solver::checkpoint_interval",
                                            "Solver::max_wall_time"};
  int checked = 0;
  for (const auto &[header, name] :
       std::vector<std::pair<std::string, std::string>>{{"dem/config.h", "Material"},
                                                        {"dem/config.h", "Specimen"},
                                                        {"dem/config.h", "Genesis"},
                                                        {"dem/config.h", "Solver"}}) {
    for (std::string f : testing::struct_fields(header, name)) {
      f = f.substr(0, f.find('['));
      const bool in_key = body.find("." + f + ")") != std::string::npos ||
                          body.find("." + f + ".has_value())") != std::string::npos;
      EXPECT_NE(in_key, not_in_key.count(name + "::" + f) > 0)
          << name << "::" << f << (in_key ? " is in the key and in the exclusions" : " is in neither");
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
}

}  // namespace
}  // namespace rockcreep::coupling
