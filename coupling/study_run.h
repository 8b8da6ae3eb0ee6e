// Running a study (`rockcreep study`, coupling/README.md "Studies"): the cases N at a time, each into
// DIR/<case>/ as `rockcreep run` writes it, with the case file it ran from in DIR/cases/<case>.yaml and
// the study's account in DIR/study.json.
//
// For each case, in the study's order with the UCS cases first:
//   - a case whose protocol gives stresses as "x UCS" waits for its UCS cases, then gets `ucs` set to
//     their `ucs_pa` (the mean over them); if one of them gives none, it is not run (an error);
//   - a run folder that is complete (summary.json of a finished run, no checkpoint, no .part file) and
//     holds the same case (case.yaml has the same case_hash) is skipped, untouched;
//   - a folder with a checkpoint of the same case is resumed (`run --resume`);
//   - any other non-empty folder (another case, a run that stopped without a checkpoint or broke) is
//     run again afresh (`run --force`);
//   - a case that fails is reported and the others go on; the exit status is then 1.
// A stop request (SIGINT/SIGTERM) stops the running cases resumably and starts no other.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

#include "coupling/runner.h"
#include "coupling/study.h"

namespace rockcreep::coupling {

// One run of one case, as `rockcreep run <case_file> --out <out> --threads <threads>` would do it.
struct LaunchRequest {
  enum class Mode { Fresh, Resume, Rerun };  // Resume: --resume; Rerun: --force
  std::string name;
  std::filesystem::path case_file, out;
  int threads = 1;
  Mode mode = Mode::Fresh;
  std::filesystem::path specimens;  // --specimens: the specimen store's folder (empty: none)
  std::function<void(const std::string &)> progress;  // each message the run logs
  const std::atomic<bool> *stop = nullptr;            // stop the run resumably once set
};

struct LaunchResult {
  int exit_status = 1;     // as `rockcreep run`'s: 0 done, 1 stopped or a runtime failure, 2 bad input
  std::string last_error;  // the error line, when the run said one
  bool started = true;     // false: not started (the study was stopped first)
  std::string where;       // where it ran, when not in the study's own process tree ("rank 2 on node7")
};

using CaseLauncher = std::function<LaunchResult(const LaunchRequest &)>;

// Runs each case as a child process `exe run ...` (exe: this rockcreep, /proc/self/exe), in a process
// group of its own so that a terminal's Ctrl-C reaches the study alone; the study passes a stop on to
// each child as one SIGINT, and a child whose study dies gets SIGTERM (both stop it resumably). The child
// gets the study's environment without the MPI launcher's variables (OMPI_*, PMIX_*, PMI_*): it is no
// rank of the study's MPI job.
CaseLauncher process_launcher(std::filesystem::path exe);

// Runs each case in this process with `engines` (for tests with fake engines). One case at a time: the
// HDF5 library that the run folder's writers use is not thread-safe.
CaseLauncher in_process_launcher(Engines engines);

struct StudyOptions {
  std::filesystem::path out;
  int jobs = 1;          // cases at a time
  int cores = 0;         // local cores; 0: std::thread::hardware_concurrency(); each case gets cores/jobs
  bool dry_run = false;  // list the cases and what would happen to each; write nothing
  bool quick = false;    // recorded in study.json
  int ranks = 1;         // > 1: the launcher deals cases to MPI ranks (study_mpi.h), which choose threads
  // The specimen store every case runs with (runner.h, RunOptions::specimens); empty: none.
  std::filesystem::path specimens;
  const std::atomic<bool> *stop = nullptr;
  CaseLauncher launcher;
  std::ostream *log = nullptr;  // events and progress lines
  bool redraw = false;          // a terminal: the progress lines are redrawn in place every second
  double status_interval = 30;  // otherwise: seconds between blocks of progress lines
};

// Runs (or lists) the study. Returns the exit status: 0 when every case is done or was complete, 1 when
// one failed, was not run or was stopped.
int run_study(const Study &study, const StudyOptions &opts);

}  // namespace rockcreep::coupling
