#include "coupling/runner.h"

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "coupling/packing.h"
#include "coupling/snapshots.h"
#include "coupling/specimen_store.h"
#include "coupling/version.h"
#include "dem/genesis.h"
#include "dem/run.h"
#include "io/atomic_file.h"
#ifdef ROCKCREEP_HAVE_FEM
#include "fem/checkpoint.h"
#include "fem/run.h"
#endif

namespace rockcreep::coupling {

// ---- Engines -----------------------------------------------------------------------------------------

namespace {

template <class F>
auto dem_guard(F f) {
  return [f](auto &&...args) {
    try {
      return f(std::forward<decltype(args)>(args)...);
    } catch (const dem::ConfigError &e) {
      throw EngineConfigError(std::string("dem: ") + e.what());
    }
  };
}

#ifdef ROCKCREEP_HAVE_FEM
template <class F>
auto fem_guard(F f) {
  return [f](auto &&...args) {
    try {
      return f(std::forward<decltype(args)>(args)...);
    } catch (const fem::ConfigError &e) {
      throw EngineConfigError(std::string("fem: ") + e.what());
    }
  };
}
#endif

}  // namespace

Engines Engines::builtin() {
  Engines e;
  e.dem_validate = dem_guard([](const dem::Config &c) { dem::validate(c); });
  e.dem_generate_packing =
      dem_guard([](const dem::Config &c, dem::Observer &o) { return dem::generate_packing(c, o); });
  e.dem_run = dem_guard([](const dem::Config &c, dem::Observer &o) { return dem::run(c, o); });
  e.dem_resume = dem_guard(
      [](const dem::Config &c, dem::Observer &o, const dem::Checkpoint &k) { return dem::resume(c, o, k); });
#ifdef ROCKCREEP_HAVE_FEM
  e.fem_validate = fem_guard([](const fem::Config &c) { fem::validate(c); });
  e.fem_run = fem_guard([](const fem::Config &c, fem::Observer &o) { return fem::run(c, o); });
  e.fem_resume = fem_guard(
      [](const fem::Config &c, fem::Observer &o, const std::string &k) { return fem::resume(c, o, k); });
  e.fem_world = [] {
    const fem::World w = fem::world();
    FemWorld f;
    f.rank = w.rank;
    f.size = w.size;
    f.broadcast_from_root = [](bool v) { return fem::broadcast_from_root(v); };
    f.abort = [](int code) { fem::abort_world(code); };
    return f;
  };
#endif
  return e;
}

bool Engines::fem_built() {
#ifdef ROCKCREEP_HAVE_FEM
  return true;
#else
  return false;
#endif
}

namespace {

bool starts_with(const std::string &s, const std::string &prefix) { return s.rfind(prefix, 0) == 0; }

// `key` occurs in `text` as a whole dotted name, not as part of a longer one (a full stop may follow).
bool names_key(const std::string &text, const std::string &key) {
  const auto name_char = [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '[' || ch == ']';
  };
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    const std::size_t end = at + key.size();
    const bool starts = at == 0 || !(name_char(text[at - 1]) || text[at - 1] == '.');
    const bool ends =
        end == text.size() ||
        !(name_char(text[end]) || (text[end] == '.' && end + 1 < text.size() && name_char(text[end + 1])));
    if (starts && ends) return true;
  }
  return false;
}

}  // namespace

EngineRejection engine_rejection(const Case &c, const std::string &what) {
  EngineRejection r;
  std::string s = what;
  for (const char *tag : {"dem", "fem"}) {
    if (starts_with(s, std::string(tag) + ": ")) r.engine = tag, s = s.substr(5);
  }
  if (starts_with(s, "fem config: ")) s = s.substr(12);
  const std::size_t end = s.find_first_of(" :");
  if (end == 0 || end == std::string::npos) {
    r.rest = s;
    return r;
  }
  std::string key = s.substr(0, end);
  r.rest = s.substr(end);
  if (starts_with(r.rest, " = ")) {
    r.separator = " = ", r.rest = r.rest.substr(3);
  } else if (starts_with(r.rest, ": ")) {
    r.separator = ": ", r.rest = r.rest.substr(2);
  } else {
    r.separator = " ", r.rest = r.rest.substr(1);
  }
  // The FEM names its own struct's fields (fem::Config): mesh.*, solver.*, material.*.
  if (r.engine == "fem") {
    if (key == "mesh.diameter" || key == "mesh.height") {
      key = "specimen." + key.substr(5);
    } else if (starts_with(key, "mesh.") || starts_with(key, "solver.")) {
      key = "fem." + key;
    } else if (starts_with(key, "material.") && key != "material.reference_ucs") {
      key = "material.fem." + key.substr(9);
    }
  }
  // ... and its ranges may name another of its fields: "(0, solver.initial_timestep]".
  if (r.engine == "fem") {
    for (std::size_t at = r.rest.find("solver."); at != std::string::npos;
         at = r.rest.find("solver.", at + 11))
      if (at == 0 || r.rest[at - 1] == ' ' || r.rest[at - 1] == '(' || r.rest[at - 1] == '[')
        r.rest.insert(at, "fem.");
  }
  // A stage's key: "protocol[2].rate" is "protocol[2].ramp.rate" in the case file.
  if (starts_with(key, "protocol[")) {
    const std::size_t close = key.find(']');
    if (close != std::string::npos && close + 1 < key.size() && key[close + 1] == '.') {
      const std::size_t k = std::strtoul(key.c_str() + 9, nullptr, 10);
      if (k < c.stages.size())
        key = key.substr(0, close + 1) + "." + yaml_name(c.stages[k].type) + key.substr(close + 1);
    }
  }
  r.key = key;
  return r;
}

void throw_placed(const Case &c, const std::string &what) {
  const EngineRejection r = engine_rejection(c, what);
  const std::string engine = r.engine.empty() ? "" : r.engine + ": ";
  if (r.key.empty()) throw EngineConfigError(what);
  // The other keys the message names that the files give, with their places.
  std::vector<std::pair<std::string, Place>> named;
  for (const auto &entry : c.places)
    if (entry.first != r.key && entry.first.find('.') != std::string::npos && names_key(r.rest, entry.first))
      named.push_back(entry);
  const auto it = c.places.find(r.key);
  if (it != c.places.end()) {
    std::string also;
    for (const auto &n : named)
      also += "; " + n.first + " is given at " + n.second.file + ":" + std::to_string(n.second.line);
    throw CaseError(it->second.file, it->second.line, r.key, engine + r.rest + also);
  }
  // The key took its default: the place of a key the message names that was given.
  if (!named.empty()) {
    throw CaseError(named.front().second.file, named.front().second.line, named.front().first,
                    engine + r.key + (r.separator == " = " ? " (default) = " : r.separator) + r.rest);
  }
  throw EngineConfigError(engine + r.key + r.separator + r.rest);
}

void validate_case(const Case &c, const Engines &engines) {
  if (runs_dem(c.engine)) {
    if (!engines.dem_validate || !engines.dem_run) throw UsageError("this rockcreep has no DEM engine");
    try {
      engines.dem_validate(c.dem);
    } catch (const EngineConfigError &e) {
      throw_placed(c, e.what());
    }
    if (c.dem.specimen.packing) check_packing_fills(*c.dem.specimen.packing, c.dem.specimen, c.packing_file);
  }
  if (runs_fem(c.engine)) {
    if (!engines.fem_validate || !engines.fem_run) {
      throw UsageError(std::string("engine '") + to_string(c.engine) +
                       "' needs the FEM, but this rockcreep was built without it (configure with "
                       "-DROCKCREEP_WITH_FEM=ON)");
    }
    try {
      engines.fem_validate(c.fem);
    } catch (const EngineConfigError &e) {
      throw_placed(c, e.what());
    }
  }
}

// ---- Observers that write the run folder ---------------------------------------------------------------

namespace {

// "dem: <message>", unless the engine already said which engine it is.
std::string tagged(const char *engine, const std::string &m) {
  const std::string tag = std::string(engine) + ": ";
  return m.rfind(tag, 0) == 0 ? m : tag + m;
}

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void append(analysis::History &h, double time, int stage, double axial_stress, double confining_stress,
            double axial_strain, double lateral_strain, double volumetric_strain, double damage) {
  h.time.push_back(time), h.stage.push_back(stage), h.axial_stress.push_back(axial_stress);
  h.confining_stress.push_back(confining_stress), h.axial_strain.push_back(axial_strain);
  h.lateral_strain.push_back(lateral_strain), h.volumetric_strain.push_back(volumetric_strain);
  h.damage.push_back(damage);
}

std::vector<analysis::StageInfo> stage_infos(const Case &c) {
  std::vector<analysis::StageInfo> out;
  for (std::size_t k = 0; k < c.stages.size(); ++k) {
    const StageSpec &st = c.stages[k];
    const bool hold = st.type == StageType::HoldDuration || st.type == StageType::HoldUntilFailure;
    std::string name = st.stage.name;
    if (name.empty()) name = std::string(yaml_name(st.type)) + " " + std::to_string(k + 1);
    out.push_back({name, yaml_name(st.type), hold});
  }
  return out;
}

class DemRecorder : public dem::Observer {
 public:
  DemRecorder(const dem::Config &config, Hdf5StreamFile &histories, Hdf5StreamFile &cracks,
              SnapshotWriter *snapshots, RunLog &log, const std::atomic<bool> *stop,
              std::filesystem::path checkpoint, std::uint64_t case_hash)
      : config_(config),
        histories_(histories),
        history_(histories.add_table("dem", table_columns(dem_history_columns()))),
        cracks_(cracks),
        crack_table_(cracks.add_table("cracks", table_columns(crack_columns()))),
        snapshots_(snapshots),
        log_(log),
        stop_(stop),
        checkpoint_(std::move(checkpoint)),
        case_hash_(case_hash) {}

  void on_sample(const dem::HistorySample &s) override {
    history_.append(table_row(dem_history_columns(), s));
    histories_.flush_if_due();
    cracks_.flush_if_due();  // cracks buffered since the last flush reach the disk though no new one comes
    append(table_, s.creep_time, s.stage, s.axial_stress, s.confining_stress, s.axial_strain,
           s.lateral_strain, s.volumetric_strain, static_cast<double>(s.cracks_tensile + s.cracks_shear));
    last_ = s;
    ++samples_;
  }
  void on_crack(const dem::Crack &c) override {
    crack_table_.append(table_row(crack_columns(), c));
    cracks_.flush_if_due();
    ++cracks_count_;
  }
  void on_snapshot(const dem::Snapshot &s) override {
    if (snapshots_) snapshots_->write(s);
  }
  void on_message(const std::string &m) override { log_.write(tagged("dem", m)); }
  bool stop_requested() override { return stop_ && stop_->load(); }
  bool find_specimen(std::uint64_t key, dem::BondedSpecimen &out) override {
    return store_ && store_->find(key, out);
  }
  void on_specimen(const dem::BondedSpecimen &s) override {
    if (!store_) return;
    const dem::Result &r = s.result;
    char line[300];
    std::snprintf(line, sizeof line, "%.4g x %.4g mm, seed %llu, %d balls, %d bonds, porosity %.4f",
                  config_.specimen.diameter * 1e3, config_.specimen.height * 1e3,
                  static_cast<unsigned long long>(config_.specimen.seed), r.balls, r.bonds_installed,
                  r.porosity);
    // The store only saves work: a specimen that cannot be stored (a full disk) is reported, the run goes on.
    try {
      store_->put(s, line);
      log_.write("dem: specimen stored in " + store_->file(s.key).string());
    } catch (const std::exception &e) {
      store_->release();
      log_.write(std::string("dem: specimen store: could not store the specimen (") + e.what() +
                 "); the run goes on");
    }
  }
  void set_store(SpecimenStore *store) { store_ = store; }
  void on_checkpoint(const dem::Checkpoint &c) override {
    dem::Checkpoint stamped = c;
    stamped.case_hash = case_hash_;
    dem::write_checkpoint(checkpoint_, stamped);
    ++checkpoints_;
    const dem::SimulationState &s = c.simulation;
    char buf[200];
    std::snprintf(buf, sizeof buf, "dem: checkpoint %lld: stage %d%s, step %lld, creep time %.6g s (%.3g MB)",
                  static_cast<long long>(checkpoints_), s.next_stage,
                  s.in_hold ? " (in the hold)" : " (start)",
                  static_cast<long long>(s.samples.empty() ? 0 : s.samples.back().step),
                  s.samples.empty() ? 0.0 : s.samples.back().creep_time,
                  static_cast<double>(std::filesystem::file_size(checkpoint_)) / 1e6);
    log_.write(buf);
  }

  std::int64_t samples() const { return samples_; }
  std::int64_t cracks() const { return cracks_count_; }
  std::int64_t checkpoints() const { return checkpoints_; }

  // The hold stage the specimen failed in, -1 if it did not fail in a hold.
  int failed_hold(const dem::Result &r) const {
    if (r.status != dem::RunStatus::Failed || samples_ == 0) return -1;
    if (last_.stage < 0 || static_cast<std::size_t>(last_.stage) >= config_.protocol.size()) return -1;
    return config_.protocol[last_.stage].kind == dem::StageKind::Hold ? last_.stage : -1;
  }
  // The engine's time to failure, or else the creep time from the start of the hold stage the specimen
  // failed in (from the samples); -1 if it did not fail in a hold.
  double time_to_failure(const dem::Result &r) const {
    if (r.time_to_failure >= 0) return r.time_to_failure;
    const int stage = failed_hold(r);
    return stage < 0 ? -1 : analysis::time_to_failure(table_, stage);
  }
  // Per-stage summaries of the run's history; the damage measure is the broken-bond fraction.
  std::vector<analysis::StageSummary> stages(const Case &c, const dem::Result &r) const {
    analysis::History h = table_;
    for (double &d : h.damage) d = r.bonds_installed > 0 ? d / r.bonds_installed : 0;
    return analysis::summarize_stages(h, stage_infos(c), failed_hold(r), time_to_failure(r));
  }

 private:
  const dem::Config &config_;
  Hdf5StreamFile &histories_;
  Hdf5TableWriter &history_;
  Hdf5StreamFile &cracks_;
  Hdf5TableWriter &crack_table_;
  SnapshotWriter *snapshots_;
  RunLog &log_;
  const std::atomic<bool> *stop_;
  std::filesystem::path checkpoint_;
  std::uint64_t case_hash_;
  analysis::History table_;  // damage holds the crack count until stages() makes it a fraction
  dem::HistorySample last_;
  std::int64_t samples_ = 0, cracks_count_ = 0, checkpoints_ = 0;
  SpecimenStore *store_ = nullptr;
};

class FemRecorder : public fem::Observer {
 public:
  // wall_limit: s of wall time after which the run stops (0: none), counted from now. checkpoint: where
  // the FEM's checkpoints go, stamped with case_hash (empty: the run takes none).
  FemRecorder(Hdf5StreamFile &histories, std::string field_stem, RunLog &log, const std::atomic<bool> *stop,
              double wall_limit, std::filesystem::path checkpoint = {}, std::uint64_t case_hash = 0)
      : checkpoint_(std::move(checkpoint)),
        case_hash_(case_hash),
        histories_(histories),
        history_(histories.add_table("fem", table_columns(fem_history_columns()))),
        field_stem_(std::move(field_stem)),
        log_(log),
        stop_(stop),
        wall_limit_(wall_limit),
        start_(wall_now()) {}
  void on_sample(const fem::HistorySample &s) override {
    history_.append(table_row(fem_history_columns(), s));
    histories_.flush_if_due();
    append(table_, s.time, s.stage, s.axial_stress, s.confining_stress, s.axial_strain, s.lateral_strain,
           s.volumetric_strain, s.mean_damage);
    last_stage_ = s.stage;
    last_step_ = s.step, last_time_ = s.time;
    ++samples_;
  }
  // Per-stage summaries of the run's history; the damage measure is the mean damage.
  std::vector<analysis::StageSummary> stages(const Case &c, const fem::Result &r) const {
    const int failed = r.status == fem::RunStatus::Failed && last_stage_ >= 0 &&
                               static_cast<std::size_t>(last_stage_) < c.fem.protocol.size() &&
                               c.fem.protocol[last_stage_].kind == fem::StageKind::Hold
                           ? last_stage_
                           : -1;
    return analysis::summarize_stages(table_, stage_infos(c), failed, failed >= 0 ? r.time_to_failure : -1);
  }
  void on_message(const std::string &m) override { log_.write(tagged("fem", m)); }
  std::string field_output_stem() override { return field_stem_; }
  // A signal, or the wall-time limit (--max-wall-time): the FEM reduces the request over its ranks.
  bool stop_requested() override {
    if (stop_ && stop_->load()) return true;
    if (wall_limit_ > 0 && wall_now() - start_ >= wall_limit_) {
      if (!wall_logged_) {
        char m[160];
        std::snprintf(m, sizeof m, "fem: wall-time limit of %.6g s reached: stopping%s", wall_limit_,
                      checkpoint_.empty() ? " (this FEM run keeps no checkpoint: a rerun starts afresh)"
                                          : " at the next checkpoint");
        log_.write(m);
        wall_logged_ = true;
      }
      return true;
    }
    return false;
  }
  std::int64_t samples() const { return samples_; }
  bool wants_checkpoints() override { return !checkpoint_.empty(); }
  void on_checkpoint(const std::string &bytes) override {
#ifdef ROCKCREEP_HAVE_FEM
    fem::write_checkpoint_file(checkpoint_, fem::with_case_hash(bytes, case_hash_));
    ++checkpoints_;
    char buf[200];
    std::snprintf(buf, sizeof buf, "fem: checkpoint %lld: step %lld, t = %.6g s (%.3g MB)",
                  static_cast<long long>(checkpoints_), static_cast<long long>(last_step_), last_time_,
                  static_cast<double>(bytes.size()) / 1e6);
    log_.write(buf);
#else
    (void)bytes;
#endif
  }

 private:
  std::filesystem::path checkpoint_;
  std::uint64_t case_hash_;
  std::int64_t checkpoints_ = 0, last_step_ = 0;
  double last_time_ = 0;
  Hdf5StreamFile &histories_;
  Hdf5TableWriter &history_;
  std::string field_stem_;
  RunLog &log_;
  const std::atomic<bool> *stop_;
  double wall_limit_, start_;
  bool wall_logged_ = false;
  analysis::History table_;
  int last_stage_ = -1;
  std::int64_t samples_ = 0;
};

// A rank other than 0 of a multi-rank FEM run: no files, the same field stem (field output is collective),
// its own stop flag (the FEM reduces stop requests over the ranks).
class FemFollower : public fem::Observer {
 public:
  FemFollower(std::string field_stem, const std::atomic<bool> *stop, bool checkpoints)
      : field_stem_(std::move(field_stem)), stop_(stop), checkpoints_(checkpoints) {}
  std::string field_output_stem() override { return field_stem_; }
  bool stop_requested() override { return stop_ && stop_->load(); }
  bool wants_checkpoints() override { return checkpoints_; }

 private:
  std::string field_stem_;
  const std::atomic<bool> *stop_;
  bool checkpoints_;
};

// Rank 0 tells the other ranks once whether the FEM run goes ahead: when it starts the FEM, or (no) when
// it leaves run_case without reaching it, by return or by exception.
class FemGate {
 public:
  explicit FemGate(const FemWorld &world) : world_(world) {}
  ~FemGate() {
    if (!told_ && world_.size > 1) world_.broadcast_from_root(false);
  }
  void open() {
    if (!told_ && world_.size > 1) world_.broadcast_from_root(true);
    told_ = opened_ = true;
  }
  bool opened() const { return opened_; }

 private:
  const FemWorld &world_;
  bool told_ = false, opened_ = false;
};

RunOutcome follow_fem_run(const Case &c, const Engines &engines, const RunOptions &opts,
                          const FemWorld &world) {
  RunOutcome outcome;
  if (!world.broadcast_from_root(false)) return outcome;
  FemFollower follower((opts.out / "fem_fields").string(), opts.stop, c.engine == Engine::Fem);
  const fem::Result r = opts.resume && c.engine == Engine::Fem && engines.fem_resume
                            ? engines.fem_resume(c.fem, follower, std::string())
                            : engines.fem_run(c.fem, follower);
  outcome.summary.fem = r;
  outcome.exit_status = r.status == fem::RunStatus::Stopped ? 1 : 0;
  return outcome;
}

}  // namespace

// ---- checkpoints -------------------------------------------------------------------------------------

std::uint64_t case_hash(const Case &c) {
  Case k = c;
  k.file.clear();
  k.material_file.clear();
  k.notes.clear();
  k.dem.solver.threads = 0;
  k.dem.solver.checkpoint_interval = 0;
  k.dem.solver.max_wall_time = 0;
  k.fem.solver.checkpoint_interval = 0;
  const std::string text = resolved_yaml(k);
  return dem::fnv1a64(text.data(), text.size());
}

namespace {

std::string read_file_or_empty(const std::filesystem::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  if (in) s << in.rdbuf();
  return s.str();
}

// The checkpoint file of the run in `dir`; UsageError (exit 2) if there is none, saying why.
std::filesystem::path checkpoint_file_to_resume(const Case &c, const std::filesystem::path &dir) {
  const std::filesystem::path file = dir / kCheckpointFile;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    const bool finished = std::filesystem::exists(dir / "summary.json", ec);
    const bool started = std::filesystem::is_directory(dir, ec) && !std::filesystem::is_empty(dir, ec);
    const std::string again = "`rockcreep run " + c.file.string() + " --out " + dir.string() + " --force`";
    throw UsageError(
        "--resume: no checkpoint " + file.string() +
        (finished ? " (the run finished, or stopped before its first checkpoint: run it again "
                    "without --resume, with --force: " +
                        again + ")"
         : started ? (runs_dem(c.engine)
                          ? " (the run stopped before its first checkpoint, which is written once "
                            "genesis has built the specimen: run it again without --resume, with --force: "
                          : " (the run stopped before its first checkpoint: run it again without "
                            "--resume, with --force: ") +
                         again + ")"
                   : " (no run there: run the case without --resume)"));
  }
  return file;
}

std::string another_case(const std::filesystem::path &file, const std::filesystem::path &dir) {
  return "--resume: " + file.string() + " was written by a run of another case (or of this case " +
         "with other values); resume with the case that run used, e.g. " + (dir / "case.yaml").string();
}

// The checkpoint of the run in `dir`, checked against the case; UsageError (exit 2) if there is none, it
// cannot be read, or it belongs to another case.
dem::Checkpoint checkpoint_to_resume(const Case &c, const Engines &engines,
                                     const std::filesystem::path &dir) {
  if (!runs_dem(c.engine)) throw UsageError("--resume: this case runs the FEM alone");
  if (!engines.dem_resume) throw UsageError("--resume: this rockcreep's DEM cannot resume runs");
  const std::filesystem::path file = checkpoint_file_to_resume(c, dir);
  dem::Checkpoint ck;
  try {
    ck = dem::read_checkpoint(file);
  } catch (const dem::CheckpointError &e) {
    throw UsageError(std::string("--resume: ") + e.what());
  }
  if (ck.case_hash != case_hash(c) || ck.config_fingerprint != dem::config_fingerprint(c.dem))
    throw UsageError(another_case(file, dir));
  return ck;
}

// The FEM checkpoint of the run in `dir` (a case that runs the FEM alone), checked against the case and
// the number of ranks; UsageError (exit 2) if there is none, it cannot be read, or it is another run's.
std::string fem_checkpoint_to_resume(const Case &c, const Engines &engines, const std::filesystem::path &dir,
                                     int ranks) {
#ifdef ROCKCREEP_HAVE_FEM
  if (!engines.fem_resume) throw UsageError("--resume: this rockcreep's FEM cannot resume runs");
  const std::filesystem::path file = checkpoint_file_to_resume(c, dir);
  std::string bytes;
  fem::CheckpointHeader h;
  try {
    bytes = fem::read_checkpoint_file(file);
    h = fem::checkpoint_header(bytes);
  } catch (const fem::CheckpointError &e) {
    throw UsageError(std::string("--resume: ") + e.what());
  }
  if (h.case_hash != case_hash(c) || h.config_fingerprint != fem::config_fingerprint(c.fem))
    throw UsageError(another_case(file, dir));
  if (h.ranks != static_cast<std::uint64_t>(ranks))
    throw UsageError("--resume: " + file.string() + " was written by a run on " + std::to_string(h.ranks) +
                     " MPI rank(s); resume it on as many (this run has " + std::to_string(ranks) + ")");
  return bytes;
#else
  (void)c, (void)engines, (void)dir, (void)ranks;
  throw UsageError("--resume: this rockcreep has no FEM");
#endif
}

}  // namespace

// ---- run ---------------------------------------------------------------------------------------------

RunOutcome run_case(const Case &the_case, const Engines &engines, const RunOptions &opts) {
  // The engines run `c`, this session's case; the folder's case.yaml is `the_case`, without the session's
  // wall-time limit.
  Case c = the_case;
  if (opts.max_wall_time > 0) c.dem.solver.max_wall_time = opts.max_wall_time;
  validate_case(c, engines);
  const FemWorld world = runs_fem(c.engine) && engines.fem_world ? engines.fem_world() : FemWorld{};
  if (world.rank != 0) return follow_fem_run(c, engines, opts, world);
  FemGate gate(world);
  std::optional<dem::Checkpoint> resume_from;
  std::optional<std::string> fem_resume_from;  // a case that runs the FEM alone: its checkpoint's bytes
  std::string earlier_log;
  if (opts.resume) {
    if (c.engine == Engine::Fem)
      fem_resume_from = fem_checkpoint_to_resume(c, engines, opts.out, world.size);
    else
      resume_from = checkpoint_to_resume(c, engines, opts.out);
    earlier_log = read_file_or_empty(opts.out / "run.log");
    if (earlier_log.empty()) earlier_log = read_file_or_empty(io::part_path(opts.out / "run.log"));
  } else {
    std::error_code ec;
    if (!opts.overwrite && std::filesystem::exists(opts.out / kCheckpointFile, ec))
      throw UsageError(
          "--out: '" + opts.out.string() +
          "' holds the checkpoint of a stopped run: --resume continues it, --force starts afresh");
    check_out_dir(opts.out, opts.overwrite);
  }

  const double start = wall_now();
  RunFolder folder(opts.out);
  const std::vector<std::string> names = {"case.yaml",    "run.log",       "histories.h5", "cracks.h5",
                                          "snapshots.h5", "snapshots.xmf", "summary.json"};
  // Writing into a used folder (--force, --resume): no file of an earlier run may pass for one of this run.
  // A resumed run rewrites every file whole; its checkpoint stays until the next one replaces it.
  if (opts.overwrite || opts.resume) folder.remove(names);
  if (!opts.resume) folder.remove({kCheckpointFile});
  const std::filesystem::path checkpoint = folder.file(kCheckpointFile);
  RunOutcome outcome;
  RunSummary &summary = outcome.summary;
  bool run_over = false;  // the run ended neither stopped nor with an error: its checkpoint goes
  summary.case_name = c.name;
  summary.engine = to_string(c.engine);

  io::write_file_atomically(folder.file("case.yaml"), resolved_yaml(the_case));
  auto log = std::make_unique<RunLog>(folder.file("run.log"), opts.progress, earlier_log);
  log->write(std::string("rockcreep ") + version() + " (" + build_id() + "): case " + c.file.string() +
             ", engine " + to_string(c.engine) + ", output " + opts.out.string() +
             (resume_from || fem_resume_from ? ", resuming from " + checkpoint.string() : ""));
  auto histories = std::make_unique<Hdf5StreamFile>(folder.file("histories.h5"), opts.flush_interval_s);
  std::unique_ptr<Hdf5StreamFile> cracks;
  std::unique_ptr<SnapshotWriter> snapshots;

  try {
    if (runs_dem(c.engine)) {
      cracks = std::make_unique<Hdf5StreamFile>(folder.file("cracks.h5"), opts.flush_interval_s);
      if (c.dem.output.snapshot_count > 0)
        snapshots = std::make_unique<SnapshotWriter>(folder.file("snapshots.h5"));
      DemRecorder recorder(c.dem, *histories, *cracks, snapshots.get(), *log, opts.stop, checkpoint,
                           case_hash(c));
      std::unique_ptr<SpecimenStore> store;
      if (!opts.specimens.empty() && !resume_from) {
        store = std::make_unique<SpecimenStore>(opts.specimens,
                                                [&log](const std::string &m) { log->write("dem: " + m); });
        recorder.set_store(store.get());
      }
      const dem::Result r =
          resume_from ? engines.dem_resume(c.dem, recorder, *resume_from) : engines.dem_run(c.dem, recorder);
      summary.dem = r;
      if (store) {
        summary.specimen_file = store->file(store->last_key()).string();
        summary.specimen_reused = store->reused();
      }
      summary.dem_time_to_failure = recorder.time_to_failure(r);
      summary.dem_stages = recorder.stages(c, r);
      summary.dem_samples = recorder.samples();
      summary.dem_cracks = recorder.cracks();
      summary.dem_snapshots = snapshots ? static_cast<std::int64_t>(snapshots->count()) : 0;
      log->write(std::string("dem: finished: ") + dem::to_string(r.status) + ", " + std::to_string(r.steps) +
                 " steps, " + std::to_string(recorder.samples()) + " samples, " +
                 std::to_string(recorder.cracks()) + " cracks");
    }
    const bool stopped_in_dem = summary.dem && summary.dem->status == dem::RunStatus::Stopped;
    if (runs_fem(c.engine) && !stopped_in_dem) {
      // A case that runs the FEM alone checkpoints it (with the DEM as well, the folder's checkpoint is
      // the DEM's).
      FemRecorder recorder(*histories, folder.file("fem_fields").string(), *log, opts.stop,
                           c.dem.solver.max_wall_time > 0
                               ? std::max(1e-9, c.dem.solver.max_wall_time - (wall_now() - start))
                               : 0.0,
                           c.engine == Engine::Fem ? checkpoint : std::filesystem::path(), case_hash(c));
      if (world.size > 1) log->write("fem: " + std::to_string(world.size) + " MPI ranks");
      gate.open();
      const fem::Result r = fem_resume_from ? engines.fem_resume(c.fem, recorder, *fem_resume_from)
                                            : engines.fem_run(c.fem, recorder);
      summary.fem = r;
      summary.fem_samples = recorder.samples();
      summary.fem_stages = recorder.stages(c, r);
      char work[256];
      std::snprintf(work, sizeof work,
                    "fem: finished after %lld steps, %lld Newton and %lld Krylov iterations; wall time "
                    "%.2f s (assembly %.2f s, AMG set-up %.2f s, Krylov %.2f s)",
                    static_cast<long long>(r.steps), static_cast<long long>(r.newton_iterations),
                    static_cast<long long>(r.linear_iterations), r.wall_time, r.assembly_time,
                    r.preconditioner_time, r.krylov_time);
      log->write(work);
    }
    histories->commit();
    if (cracks) cracks->commit();
    if (snapshots) snapshots->commit(folder.file("snapshots.xmf"));
    const bool stopped = stopped_in_dem || (summary.fem && summary.fem->status == fem::RunStatus::Stopped) ||
                         (opts.stop && opts.stop->load());
    if (stopped) {
      summary.status = "stopped";
    } else if (summary.dem) {
      summary.status = dem::to_string(summary.dem->status);
    } else if (summary.fem) {
      summary.status = fem_status_name(summary.fem->status);
    }
    outcome.exit_status = stopped ? 1 : 0;
    std::error_code ec;
    if (stopped && std::filesystem::exists(checkpoint, ec)) {
      outcome.resume_command =
          "rockcreep run " + c.file.string() + " --out " + opts.out.string() + " --resume";
      log->write("stopped: resume with `" + outcome.resume_command + "`");
    } else if (stopped && runs_dem(c.engine)) {
      log->write(
          "stopped before the first checkpoint: nothing to resume; run the case again with "
          "`rockcreep run " +
          c.file.string() + " --out " + opts.out.string() + " --force`");
    } else {
      run_over = true;  // nothing to resume: the checkpoint goes once summary.json is written
    }
  } catch (const dem::GenesisStopped &) {
    // A stop (SIGINT/SIGTERM) during genesis: there is no specimen yet, so no checkpoint to resume from.
    summary.status = "stopped";
    outcome.exit_status = 1;
    snapshots.reset();
    cracks.reset();
    histories.reset();
    log->write(
        "stopped during genesis, before the first checkpoint: nothing to resume; run the case again "
        "with `rockcreep run " +
        c.file.string() + " --out " + opts.out.string() + " --force`");
  } catch (const EngineConfigError &e) {
    // The engine rejected its input after validation passed: still bad input, so nothing stays (but the
    // checkpoint a resumed run started from).
    snapshots.reset();
    cracks.reset();
    histories.reset();
    log.reset();
    if (!opts.resume) folder.remove({kCheckpointFile});
    folder.discard(names);
    throw_placed(c, e.what());
  } catch (const std::exception &e) {
    log->write(std::string("error: ") + e.what());
    summary.status = "error";
    summary.error = e.what();
    outcome.exit_status = 1;
    // Streams stay under their .part names: they are not complete. Closing may fail as well (a full
    // disk); every file is closed all the same, and the first error is the one reported.
    snapshots.reset();
    cracks.reset();
    histories.reset();
    std::error_code ec;
    if (std::filesystem::exists(checkpoint, ec))
      log->write("the last checkpoint stays: once the cause is fixed, `rockcreep run " + c.file.string() +
                 " --out " + opts.out.string() + " --resume` continues from it");
  }
  summary.wall_time = wall_now() - start;
  // The folder's last two files. A failure here (a full disk) is a runtime failure like any other: the
  // run says so and exits 1, and a checkpoint stays until summary.json is written.
  try {
    io::write_file_atomically(folder.file("summary.json"), summary_json(summary));
  } catch (const std::exception &e) {
    const bool first_error = summary.status != "error";
    if (first_error) {
      summary.status = "error";
      summary.error = e.what();
    }
    outcome.exit_status = 1;
    outcome.resume_command.clear();
    run_over = false;
    log->write(std::string("error: ") + e.what());
    std::error_code ec;
    if (first_error && std::filesystem::exists(checkpoint, ec))
      log->write("the last checkpoint stays: once the cause is fixed, `rockcreep run " + c.file.string() +
                 " --out " + opts.out.string() + " --resume` continues from it");
  }
  char wall[32];
  std::snprintf(wall, sizeof wall, "%.3f", summary.wall_time);
  log->write("status: " + summary.status + ", wall time " + wall + " s");
  try {
    log->commit();
  } catch (const std::exception &e) {
    if (opts.progress) opts.progress(std::string("error: ") + e.what() + " (run.log stays run.log.part)");
    outcome.exit_status = 1;
    if (summary.status != "error") summary.status = "error", summary.error = e.what();
  }
  if (run_over) {
    std::error_code ec;
    std::filesystem::remove(checkpoint, ec);
  }
  // An error on rank 0 during a multi-rank FEM run leaves the other ranks waiting in a collective.
  if (summary.status == "error" && gate.opened() && world.size > 1) world.abort(outcome.exit_status);
  return outcome;
}

// ---- pack --------------------------------------------------------------------------------------------

void export_packing(const Case &c, const Engines &engines, const std::filesystem::path &out,
                    const std::function<void(const std::string &)> &progress) {
  if (!is_packing_extension(out)) {
    throw UsageError("--out: '" + out.string() + "' must end in .csv, .h5 or .hdf5");
  }
  if (!engines.dem_validate || !engines.dem_generate_packing)
    throw UsageError("this rockcreep has no DEM engine");
  engines.dem_validate(c.dem);
  check_out_file(out, "--out");  // before genesis, which takes a while
  struct Echo : dem::Observer {
    const std::function<void(const std::string &)> &progress;
    explicit Echo(const std::function<void(const std::string &)> &p) : progress(p) {}
    void on_message(const std::string &m) override {
      if (progress) progress(tagged("dem", m));
    }
  } echo(progress);
  const dem::Packing p = engines.dem_generate_packing(c.dem, echo);
  std::error_code ec;
  if (!out.parent_path().empty()) std::filesystem::create_directories(out.parent_path(), ec);
  if (ec)
    throw std::runtime_error("cannot create the folder '" + out.parent_path().string() + "' for " +
                             out.string() + ": " + ec.message());
  write_packing(out, p);
  if (progress) progress("wrote " + std::to_string(p.radii.size()) + " balls to " + out.string());
}

}  // namespace rockcreep::coupling
