#include "coupling/study_run.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "coupling/json.h"
#include "coupling/specimen_store.h"
#include "dem/checkpoint.h"
#include "io/atomic_file.h"

namespace rockcreep::coupling {

namespace fs = std::filesystem;

// ---- Launchers -----------------------------------------------------------------------------------------

namespace {

// "rockcreep: dem: ..." -> "dem: ..."
std::string without_prefix(const std::string &line) {
  const std::string p = "rockcreep: ";
  return line.rfind(p, 0) == 0 ? line.substr(p.size()) : line;
}

}  // namespace

CaseLauncher process_launcher(fs::path exe) {
  return [exe](const LaunchRequest &r) {
    std::vector<std::string> args = {exe.string(),   "run",       r.case_file.string(),     "--out",
                                     r.out.string(), "--threads", std::to_string(r.threads)};
    if (r.mode == LaunchRequest::Mode::Resume) args.push_back("--resume");
    if (r.mode == LaunchRequest::Mode::Rerun) args.push_back("--force");
    if (!r.specimens.empty()) args.insert(args.end(), {"--specimens", r.specimens.string()});
    std::vector<char *> argv;
    for (std::string &a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<char *> envp;
    for (char **e = environ; *e; ++e) {
      const std::string var(*e);
      if (var.rfind("OMPI_", 0) == 0 || var.rfind("PMIX_", 0) == 0 || var.rfind("PMI_", 0) == 0) continue;
      envp.push_back(*e);
    }
    envp.push_back(nullptr);

    LaunchResult res;
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) {
      res.last_error = "cannot make a pipe for the case's output";
      return res;
    }
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      res.last_error = "cannot start a process for the case";
      return res;
    }
    if (pid == 0) {
      // Only async-signal-safe calls between fork and exec (the study has threads).
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(1);
      ::dup2(fds[1], STDOUT_FILENO);
      ::dup2(fds[1], STDERR_FILENO);
      ::execve(argv[0], argv.data(), envp.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    std::string pending;
    bool signalled = false;
    auto take_line = [&](const std::string &line) {
      if (line.empty()) return;
      const std::string m = without_prefix(line);
      if (m.rfind("error: ", 0) == 0 || m.rfind("run error", 0) == 0) res.last_error = m;
      if (r.progress) r.progress(m);
    };
    for (;;) {
      if (!signalled && r.stop && r.stop->load()) {
        ::kill(pid, SIGINT);
        signalled = true;
      }
      pollfd pfd{fds[0], POLLIN, 0};
      const int ready = ::poll(&pfd, 1, 200);
      if (ready < 0 && errno == EINTR) continue;
      if (ready <= 0) continue;
      char buf[4096];
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      pending.append(buf, static_cast<std::size_t>(n));
      for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
        take_line(pending.substr(0, nl));
        pending.erase(0, nl + 1);
      }
    }
    take_line(pending);
    ::close(fds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(status)) {
      res.exit_status = WEXITSTATUS(status);
      if (res.exit_status == 127) res.last_error = "cannot run " + exe.string();
    } else {
      res.exit_status = 1;
      res.last_error = "killed by signal " + std::to_string(WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    }
    return res;
  };
}

CaseLauncher in_process_launcher(Engines engines) {
  auto one_at_a_time = std::make_shared<std::mutex>();
  return [engines, one_at_a_time](const LaunchRequest &r) {
    const std::lock_guard<std::mutex> lock(*one_at_a_time);
    LaunchResult res;
    if (r.stop && r.stop->load()) {
      res.started = false, res.last_error = "the study was stopped first";
      return res;
    }
    try {
      Case c = load_case(r.case_file);
      c.dem.solver.threads = r.threads;
      RunOptions o;
      o.out = r.out;
      o.overwrite = r.mode == LaunchRequest::Mode::Rerun;
      o.resume = r.mode == LaunchRequest::Mode::Resume;
      o.progress = r.progress;
      o.stop = r.stop;
      o.specimens = r.specimens;
      res.exit_status = run_case(c, engines, o).exit_status;
    } catch (const CaseError &e) {
      res.exit_status = 2, res.last_error = std::string("error: ") + e.what();
    } catch (const UsageError &e) {
      res.exit_status = 2, res.last_error = std::string("error: ") + e.what();
    } catch (const EngineConfigError &e) {
      res.exit_status = 2, res.last_error = std::string("error: ") + e.what();
    } catch (const std::exception &e) {
      res.exit_status = 1, res.last_error = std::string("error: ") + e.what();
    }
    return res;
  };
}

// ---- The study ------------------------------------------------------------------------------------------

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// "12 s", "5 min 12 s", "2 h 05 min"
std::string duration_text(double s) {
  char buf[48];
  const long long t = std::llround(std::max(0.0, s));
  if (t < 60) {
    std::snprintf(buf, sizeof buf, "%lld s", t);
  } else if (t < 3600) {
    std::snprintf(buf, sizeof buf, "%lld min %02lld s", t / 60, t % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lld h %02lld min", t / 3600, (t % 3600) / 60);
  }
  return buf;
}

// A stress in MPa, or a time, to four digits, for the progress lines.
std::string mpa(double pa) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g MPa", pa / 1e6);
  return buf;
}
std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g s", s);
  return buf;
}

std::string hex(std::uint64_t h) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// summary.json read back (JSON is YAML); a null node when absent or unreadable.
YAML::Node read_summary(const fs::path &dir) {
  try {
    if (fs::is_regular_file(dir / "summary.json")) return YAML::LoadFile((dir / "summary.json").string());
  } catch (const std::exception &) {
  }
  return YAML::Node();
}

std::optional<double> number(const YAML::Node &summary, const char *key) {
  if (!summary.IsMap() || !summary[key] || !summary[key].IsScalar()) return std::nullopt;
  try {
    return summary[key].as<double>();
  } catch (const std::exception &) {
    return std::nullopt;
  }
}

std::string text(const YAML::Node &summary, const char *key) {
  if (!summary.IsMap() || !summary[key] || !summary[key].IsScalar()) return "";
  return summary[key].Scalar();
}

bool finished_status(const std::string &s) {
  return s == "completed" || s == "failed" || s == "stable" || s == "time_limit";
}

// The headline numbers study.json copies from each case's summary.json.
const std::vector<const char *> &result_keys() {
  static const std::vector<const char *> k = {"ucs_pa",
                                              "peak_axial_stress_pa",
                                              "confining_stress_pa",
                                              "youngs_modulus_pa",
                                              "poisson_ratio",
                                              "time_to_failure_s",
                                              "min_axial_strain_rate_per_s",
                                              "secondary_axial_strain_rate_per_s",
                                              "min_lateral_strain_rate_per_s",
                                              "secondary_lateral_strain_rate_per_s",
                                              "cracks_tensile",
                                              "cracks_shear",
                                              "cracks_total",
                                              "balls",
                                              "porosity",
                                              "fem_time_to_failure_s",
                                              "fem_peak_axial_stress_pa",
                                              "fem_secondary_axial_strain_rate_per_s",
                                              "fem_secondary_lateral_strain_rate_per_s"};
  return k;
}

enum class Outcome { Pending, Running, Done, Skipped, Error, Stopped, NotRun };

const char *outcome_name(Outcome o) {
  switch (o) {
    case Outcome::Pending:
      return "pending";
    case Outcome::Running:
      return "running";
    case Outcome::Done:
      return "done";
    case Outcome::Skipped:
      return "skipped";
    case Outcome::Error:
      return "error";
    case Outcome::Stopped:
      return "stopped";
    case Outcome::NotRun:
      return "not_run";
  }
  return "?";
}

struct CaseState {
  Outcome outcome = Outcome::Pending;
  LaunchRequest::Mode mode = LaunchRequest::Mode::Fresh;
  std::string why;  // why this action: "complete", "checkpoint", "another case", ...
  std::string status, error, last_message;
  std::optional<double> ucs;  // the `ucs` the case ran with, when the study set it
  std::string where;          // the MPI rank that ran it
  std::uint64_t hash = 0;
  double started = 0, wall = 0;
  YAML::Node summary;
};

class StudyRunner {
 public:
  StudyRunner(const Study &study, const StudyOptions &opts)
      : study_(study), opts_(opts), states_(study.cases.size()) {
    const int cores = opts.cores > 0 ? opts.cores : static_cast<int>(std::thread::hardware_concurrency());
    jobs_ = std::max(1, opts.jobs);
    threads_ = std::max(1, std::max(1, cores) / jobs_);
    // The UCS cases first, then the others in the study's order.
    for (std::size_t pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < study.cases.size(); ++i) {
        if (is_ucs_source(i) == (pass == 0)) order_.push_back(i);
      }
    }
    // Each DEM case's bonded specimen (specimen_store.h), to start no case beside one that is building it.
    if (!opts.specimens.empty()) {
      for (const StudyCase &c : study.cases)
        specimen_.push_back(runs_dem(c.resolved.engine)
                                ? std::optional(dem::specimen_fingerprint(c.resolved.dem))
                                : std::nullopt);
    }
  }

  int run();
  int dry_run();

 private:
  bool is_ucs_source(std::size_t i) const {
    for (const StudyCase &c : study_.cases)
      for (std::size_t s : c.ucs_sources)
        if (s == i) return true;
    return false;
  }
  fs::path folder(std::size_t i) const { return opts_.out / study_.cases[i].name; }
  // A running case needs the same bonded specimen as case i and the store does not hold it yet: case i
  // would only wait for it (its run waits on the store's lock), so another case goes first.
  bool specimen_being_built(std::size_t i) const {
    if (specimen_.empty() || !specimen_[i]) return false;
    for (std::size_t j = 0; j < states_.size(); ++j) {
      if (j == i || states_[j].outcome != Outcome::Running || specimen_[j] != specimen_[i]) continue;
      if (states_[j].mode == LaunchRequest::Mode::Resume) continue;  // a resumed run builds nothing
      std::error_code ec;
      return !fs::exists(SpecimenStore::file_in(opts_.specimens, *specimen_[i]), ec);
    }
    return false;
  }
  fs::path case_file(std::size_t i) const { return opts_.out / "cases" / (study_.cases[i].name + ".yaml"); }

  enum class Ready { Yes, Wait, Never };
  Ready resolve_ucs(std::size_t i, std::optional<double> &ucs, std::string &why) const;
  bool prepare(std::size_t i, bool write);
  void launch(std::size_t i);
  void finish(std::size_t i, const LaunchResult &r);

  void event(const std::string &line);
  std::vector<std::string> progress_lines() const;
  void show_progress(bool force);
  void write_study_json() const;
  std::size_t count(Outcome o) const {
    std::size_t n = 0;
    for (const CaseState &s : states_) n += s.outcome == o;
    return n;
  }

  const Study &study_;
  const StudyOptions &opts_;
  std::vector<CaseState> states_;
  std::vector<std::size_t> order_;
  std::vector<std::optional<std::uint64_t>> specimen_;  // per case, with a specimen store
  int jobs_ = 1, threads_ = 1;
  double start_ = now_s(), last_block_ = 0;
  std::size_t drawn_lines_ = 0;
  bool finished_ = false;  // a case finished since study.json was last written
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::thread> workers_;
};

StudyRunner::Ready StudyRunner::resolve_ucs(std::size_t i, std::optional<double> &ucs,
                                            std::string &why) const {
  const StudyCase &c = study_.cases[i];
  if (c.ucs_sources.empty()) return Ready::Yes;
  double sum = 0;
  for (std::size_t s : c.ucs_sources) {
    const CaseState &src = states_[s];
    if (src.outcome == Outcome::Pending || src.outcome == Outcome::Running) return Ready::Wait;
    const std::optional<double> u = number(src.summary, "ucs_pa");
    if ((src.outcome != Outcome::Done && src.outcome != Outcome::Skipped) || !u || !(*u > 0)) {
      why = "its UCS case '" + study_.cases[s].name + "' gave no UCS (" +
            (src.outcome == Outcome::Done || src.outcome == Outcome::Skipped ? "no ucs_pa in its summary.json"
                                                                             : outcome_name(src.outcome)) +
            ")";
      return Ready::Never;
    }
    sum += *u;
  }
  ucs = sum / static_cast<double>(c.ucs_sources.size());
  return Ready::Yes;
}

// Resolves the case, writes its case file (when `write`) and decides what to do with its folder. False
// when the case cannot be run (its state says why).
bool StudyRunner::prepare(std::size_t i, bool write) {
  const StudyCase &sc = study_.cases[i];
  CaseState &st = states_[i];
  Case c;
  try {
    c = st.ucs ? resolve_with_ucs(study_, sc, *st.ucs) : sc.resolved;
  } catch (const CaseError &e) {
    st.outcome = Outcome::Error, st.error = std::string("error: ") + e.what();
    return false;
  }
  const std::string yaml = resolved_yaml(c);
  st.hash = case_hash(parse_case(yaml, case_file(i)));
  if (write) {
    try {
      fs::create_directories(case_file(i).parent_path());
      std::ifstream in(case_file(i));
      std::ostringstream old;
      old << in.rdbuf();
      if (!in || old.str() != yaml) io::write_file_atomically(case_file(i), yaml);
    } catch (const std::exception &e) {
      st.outcome = Outcome::Error, st.error = std::string("error: ") + e.what();
      return false;
    }
  }

  const fs::path dir = folder(i);
  std::error_code ec;
  st.mode = LaunchRequest::Mode::Fresh;
  if (!fs::exists(dir, ec) || fs::is_empty(dir, ec)) {
    st.why = "new";
    return true;
  }
  st.mode = LaunchRequest::Mode::Rerun;
  if (fs::exists(dir / kCheckpointFile, ec)) {
    try {
      if (dem::read_checkpoint(dir / kCheckpointFile).case_hash == st.hash) {
        st.mode = LaunchRequest::Mode::Resume, st.why = "from its checkpoint";
      } else {
        st.why = "its checkpoint is of another case";
      }
    } catch (const dem::CheckpointError &e) {
      st.why = std::string("its checkpoint is unreadable: ") + e.what();
    }
    return true;
  }
  const YAML::Node summary = read_summary(dir);
  const std::string status = text(summary, "status");
  bool parts = false;
  for (const auto &e : fs::directory_iterator(dir, ec)) parts = parts || e.path().extension() == ".part";
  std::optional<std::uint64_t> folder_hash;
  try {
    folder_hash = case_hash(load_case(dir / "case.yaml"));
  } catch (const std::exception &) {
  }
  if (!summary.IsMap()) {
    st.why = "its folder holds no summary.json";
  } else if (!finished_status(status)) {
    st.why = "its last run ended " + (status.empty() ? std::string("unknown") : status);
  } else if (parts) {
    st.why = "its folder holds .part files";
  } else if (!folder_hash || *folder_hash != st.hash) {
    st.why = "its folder holds another case";
  } else {
    st.outcome = Outcome::Skipped, st.why = "complete", st.summary = summary, st.status = status;
  }
  return true;
}

void StudyRunner::launch(std::size_t i) {
  CaseState &st = states_[i];
  st.outcome = Outcome::Running;
  st.started = now_s();
  LaunchRequest req;
  req.name = study_.cases[i].name;
  req.case_file = case_file(i);
  req.out = folder(i);
  req.threads = threads_;
  req.mode = st.mode;
  req.specimens = opts_.specimens;
  req.stop = opts_.stop;
  req.progress = [this, i](const std::string &m) {
    const std::lock_guard<std::mutex> lock(mutex_);
    states_[i].last_message = m;
  };
  const char *mode = st.mode == LaunchRequest::Mode::Resume  ? "resume"
                     : st.mode == LaunchRequest::Mode::Rerun ? "run again"
                                                             : "run";
  const std::string threads =
      opts_.ranks > 1 ? "" : "; " + std::to_string(threads_) + " thread" + (threads_ == 1 ? "" : "s");
  event("start " + req.name + " (" + mode + ", " + st.why + threads +
        (st.ucs ? ", ucs " + mpa(*st.ucs) : "") + ")");
  workers_.emplace_back([this, i, req] {
    LaunchResult r;
    try {
      r = opts_.launcher(req);
    } catch (const std::exception &e) {
      r.exit_status = 1, r.last_error = std::string("error: ") + e.what();
    }
    const std::lock_guard<std::mutex> lock(mutex_);
    finish(i, r);
    changed_.notify_all();
  });
}

void StudyRunner::finish(std::size_t i, const LaunchResult &r) {
  CaseState &st = states_[i];
  finished_ = true;
  st.wall = now_s() - st.started;
  st.where = r.where;
  if (!r.started) {
    st.outcome = Outcome::NotRun, st.error = r.last_error, st.wall = 0;
    return;
  }
  st.summary = read_summary(folder(i));
  st.status = text(st.summary, "status");
  const std::string name = study_.cases[i].name;
  if (r.exit_status == 0) {
    st.outcome = Outcome::Done;
    std::string line = "done " + name + ": " + st.status;
    if (auto tf = number(st.summary, "time_to_failure_s")) {
      line += ", t_f " + seconds(*tf);
    } else if (auto ucs = number(st.summary, "ucs_pa"); ucs && *ucs > 0) {
      line += ", UCS " + mpa(*ucs);
    } else if (auto peak = number(st.summary, "peak_axial_stress_pa"); peak && *peak > 0) {
      line += ", peak " + mpa(*peak);
    }
    event(line + " (" + duration_text(st.wall) + ")");
    return;
  }
  if (r.exit_status == 1 && st.status == "stopped") {
    st.outcome = Outcome::Stopped;
    event("stopped " + name + " (resumes from its checkpoint when the study runs again)");
    return;
  }
  st.outcome = Outcome::Error;
  st.error = text(st.summary, "error");
  if (st.error.empty()) st.error = r.last_error;
  if (st.error.empty()) st.error = "exit status " + std::to_string(r.exit_status);
  event("FAILED " + name + ": " + st.error + " (see " + (folder(i) / "run.log").string() + ")");
}

void StudyRunner::event(const std::string &line) {
  if (!opts_.log) return;
  std::ostream &os = *opts_.log;
  if (opts_.redraw && drawn_lines_ > 0) os << "\033[" << drawn_lines_ << "F\033[J";
  drawn_lines_ = 0;
  os << "study: " << line << "\n" << std::flush;
  if (opts_.redraw) show_progress(true);
}

std::vector<std::string> StudyRunner::progress_lines() const {
  std::vector<std::string> lines;
  const double t = now_s();
  double done_wall = 0;
  std::size_t timed = 0, running = 0, to_start = 0;
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const CaseState &s = states_[i];
    if (s.outcome == Outcome::Running) {
      ++running;
      std::string m = s.last_message;
      if (m.size() > 100) m = m.substr(0, 97) + "...";
      lines.push_back("  " + study_.cases[i].name + " [" + duration_text(t - s.started) + "] " + m);
    } else if (s.outcome == Outcome::Pending) {
      ++to_start;
    } else if ((s.outcome == Outcome::Done || s.outcome == Outcome::Error) && s.wall > 0) {
      done_wall += s.wall, ++timed;
    }
  }
  const std::size_t skipped = count(Outcome::Skipped), errors = count(Outcome::Error);
  const std::size_t stopped = count(Outcome::Stopped), not_run = count(Outcome::NotRun);
  std::string overall = "study " + study_.name + ": " + std::to_string(count(Outcome::Done) + skipped) + "/" +
                        std::to_string(states_.size()) + " cases done";
  if (skipped) overall += " (" + std::to_string(skipped) + " complete before)";
  if (errors) overall += ", " + std::to_string(errors) + " FAILED";
  if (stopped) overall += ", " + std::to_string(stopped) + " stopped";
  if (not_run) overall += ", " + std::to_string(not_run) + " not run";
  overall += ", " + std::to_string(running) + " running, elapsed " + duration_text(t - start_);
  if (timed > 0 && (running + to_start) > 0) {
    // Each case left is taken to need the mean wall time of the cases run so far.
    const double mean = done_wall / static_cast<double>(timed);
    double work = static_cast<double>(to_start) * mean;
    for (const CaseState &s : states_)
      if (s.outcome == Outcome::Running) work += std::max(0.0, mean - (t - s.started));
    overall += ", about " + duration_text(work / jobs_) + " left";
  } else if (running + to_start > 0) {
    overall += ", estimate after the first case";
  }
  lines.push_back(overall);
  return lines;
}

void StudyRunner::show_progress(bool force) {
  if (!opts_.log) return;
  const double t = now_s();
  if (!force && t - last_block_ < (opts_.redraw ? 1.0 : opts_.status_interval)) return;
  last_block_ = t;
  std::ostream &os = *opts_.log;
  const std::vector<std::string> lines = progress_lines();
  if (opts_.redraw && drawn_lines_ > 0) os << "\033[" << drawn_lines_ << "F\033[J";
  for (const std::string &l : lines) os << l << "\n";
  os << std::flush;
  drawn_lines_ = opts_.redraw ? lines.size() : 0;
}

void StudyRunner::write_study_json() const {
  JsonWriter j;
  j.begin_object();
  j.field("study", study_.name).field("file", fs::absolute(study_.file).lexically_normal().string());
  j.field("quick", opts_.quick).field("jobs", jobs_).field("mpi_ranks", opts_.ranks);
  if (opts_.ranks <= 1) j.field("threads_per_case", threads_);
  j.field("wall_time_s", now_s() - start_);
  j.field("cases_total", static_cast<std::int64_t>(states_.size()));
  for (Outcome o : {Outcome::Done, Outcome::Skipped, Outcome::Error, Outcome::Stopped, Outcome::NotRun,
                    Outcome::Running, Outcome::Pending}) {
    j.field(std::string("cases_") + outcome_name(o), static_cast<std::int64_t>(count(o)));
  }
  j.key("cases");
  j.begin_array();
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const StudyCase &c = study_.cases[i];
    const CaseState &s = states_[i];
    j.begin_object();
    j.field("name", c.name).field("outcome", outcome_name(s.outcome)).field("status", s.status);
    if (!s.error.empty()) j.field("error", s.error);
    j.field("entry", study_.entry_names[c.entry]).field("seed", static_cast<std::int64_t>(c.seed));
    j.key("variables");
    j.begin_object();
    for (const auto &[k, v] : c.values) j.field(k, v);
    j.end_object();
    j.field("folder", fs::absolute(folder(i)).lexically_normal().string());
    j.field("case_file", fs::absolute(case_file(i)).lexically_normal().string());
    if (s.hash) j.field("case_hash", hex(s.hash));
    if (!c.ucs_sources.empty()) {
      j.key("ucs_from");
      j.begin_array();
      for (std::size_t k : c.ucs_sources) j.value(study_.cases[k].name);
      j.end_array();
      j.key("ucs_pa");
      if (s.ucs) {
        j.value(*s.ucs);
      } else {
        j.null();
      }
    }
    if (!s.where.empty()) j.field("where", s.where);
    j.field("resumed", s.mode == LaunchRequest::Mode::Resume && s.outcome != Outcome::Skipped);
    j.field("wall_time_s", s.wall);  // this study run's; 0 when skipped or not run
    j.key("results");
    j.begin_object();
    if (s.summary.IsMap()) {
      if (auto w = number(s.summary, "wall_time_s")) j.field("run_wall_time_s", *w);
      for (const char *k : result_keys()) {
        if (!s.summary[k]) continue;
        j.key(k);
        if (auto v = number(s.summary, k)) {
          j.value(*v);
        } else {
          j.null();
        }
      }
    }
    j.end_object();
    j.end_object();
  }
  j.end_array();
  j.end_object();
  try {
    io::write_file_atomically(opts_.out / "study.json", j.str());
  } catch (const std::exception &e) {
    if (opts_.log) *opts_.log << "study: error: " << e.what() << "\n";
  }
}

int StudyRunner::run() {
  fs::create_directories(opts_.out);
  last_block_ = now_s();  // the first block of progress lines after one interval
  std::unique_lock<std::mutex> lock(mutex_);
  event("study " + study_.name + ": " + std::to_string(states_.size()) + " cases into " + opts_.out.string() +
        ", " + std::to_string(jobs_) + " at a time, " +
        (opts_.ranks > 1 ? "on MPI ranks 1-" + std::to_string(opts_.ranks - 1)
                         : std::to_string(threads_) + " DEM thread" + (threads_ == 1 ? "" : "s") + " each"));
  for (;;) {
    const bool stopping = opts_.stop && opts_.stop->load();
    std::size_t running = count(Outcome::Running);
    bool changed = false;
    for (std::size_t i : order_) {
      CaseState &st = states_[i];
      if (st.outcome != Outcome::Pending || stopping) continue;
      if (running >= static_cast<std::size_t>(jobs_)) break;
      std::string why;
      const Ready ready = resolve_ucs(i, st.ucs, why);
      if (ready == Ready::Wait) continue;
      if (ready == Ready::Yes && specimen_being_built(i)) continue;
      changed = true;
      if (ready == Ready::Never) {
        st.outcome = Outcome::NotRun, st.error = why;
        event("FAILED " + study_.cases[i].name + ": not run: " + why);
        continue;
      }
      if (!prepare(i, true)) {
        event("FAILED " + study_.cases[i].name + ": " + st.error);
        continue;
      }
      if (st.outcome == Outcome::Skipped) {
        event("skip " + study_.cases[i].name + " (complete: " + st.status + ")");
        continue;
      }
      launch(i);
      ++running;
    }
    if (changed || finished_) write_study_json();
    finished_ = false;
    if (running == 0) break;
    show_progress(false);
    changed_.wait_for(lock, std::chrono::milliseconds(250));
  }
  lock.unlock();
  for (std::thread &w : workers_) w.join();
  lock.lock();
  if (opts_.stop && opts_.stop->load()) {
    for (CaseState &s : states_)
      if (s.outcome == Outcome::Pending) s.outcome = Outcome::NotRun, s.error = "the study was stopped first";
  }
  write_study_json();
  const std::size_t bad = count(Outcome::Error) + count(Outcome::NotRun) + count(Outcome::Stopped);
  if (!opts_.redraw) show_progress(true);
  event(bad == 0
            ? "all " + std::to_string(states_.size()) + " cases done; " + (opts_.out / "study.json").string()
            : std::to_string(bad) + " of " + std::to_string(states_.size()) +
                  " cases failed, were stopped or not run; " + (opts_.out / "study.json").string() +
                  (count(Outcome::Stopped) ? " (run the study again to resume)" : ""));
  return bad == 0 ? 0 : 1;
}

int StudyRunner::dry_run() {
  std::ostream &os = *opts_.log;
  os << "study " << study_.name << " (" << study_.file.string() << "): " << states_.size() << " cases, "
     << jobs_ << " at a time, " << threads_ << " DEM thread" << (threads_ == 1 ? "" : "s") << " each\n";
  for (std::size_t i : order_) {
    const StudyCase &c = study_.cases[i];
    CaseState &st = states_[i];
    std::string line = "  " + c.name + " (seed " + std::to_string(c.seed) + "): ";
    std::string why;
    const Ready ready = opts_.out.empty() ? Ready::Wait : resolve_ucs(i, st.ucs, why);
    if (opts_.out.empty()) {
      line += c.ucs_sources.empty() ? "" : "UCS from " + study_.cases[c.ucs_sources.front()].name + ", ";
      line += "would run";
    } else if (ready == Ready::Wait) {
      line += "runs once its UCS case is done";
    } else if (ready == Ready::Never) {
      line += "would not run: " + why;
    } else if (!prepare(i, false)) {
      line += st.error;
    } else if (st.outcome == Outcome::Skipped) {
      line += "complete, skipped";
    } else {
      st.outcome = Outcome::Running;  // its dependants wait
      line += st.mode == LaunchRequest::Mode::Resume  ? "would resume (" + st.why + ")"
              : st.mode == LaunchRequest::Mode::Rerun ? "would run again (" + st.why + ")"
                                                      : "would run";
    }
    os << line << "\n";
  }
  return 0;
}

}  // namespace

int run_study(const Study &study, const StudyOptions &opts) {
  StudyRunner runner(study, opts);
  return opts.dry_run ? runner.dry_run() : runner.run();
}

}  // namespace rockcreep::coupling
