// Runs a case's engines into a run folder (run_folder.h), and exports packings.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "coupling/case.h"
#include "coupling/run_folder.h"
#include "dem/checkpoint.h"
#include "dem/config.h"
#include "dem/records.h"
#include "fem/config.h"
#include "fem/records.h"

namespace rockcreep::coupling {

// An engine rejected its configuration (dem::ConfigError or fem::ConfigError): bad input, exit status 2.
struct EngineConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The FEM's MPI world (fem::world()): under `mpirun -np N rockcreep run ...` every rank runs the FEM and
// rank 0 alone writes the run folder. One rank, and no functions, when the FEM is not built.
struct FemWorld {
  int rank = 0;
  int size = 1;
  std::function<bool(bool)> broadcast_from_root;  // rank 0's value on every rank (collective)
  std::function<void(int)> abort;                 // ends every rank with this exit status
};

// The engine entry points, replaceable so that tests can drive the writers with synthetic data.
// Validators and runners signal a configuration they reject by throwing EngineConfigError (builtin()
// converts dem::ConfigError and fem::ConfigError). The FEM members are empty when the FEM is not built.
struct Engines {
  std::function<void(const dem::Config &)> dem_validate;
  std::function<dem::Packing(const dem::Config &, dem::Observer &)> dem_generate_packing;
  std::function<dem::Result(const dem::Config &, dem::Observer &)> dem_run;
  // Continues a run from its checkpoint (dem::resume); empty: this DEM cannot resume.
  std::function<dem::Result(const dem::Config &, dem::Observer &, const dem::Checkpoint &)> dem_resume;
  std::function<void(const fem::Config &)> fem_validate;
  std::function<fem::Result(const fem::Config &, fem::Observer &)> fem_run;
  // Continues an FEM run from its checkpoint (fem::resume: rank 0 the bytes, other ranks empty); empty:
  // this FEM cannot resume.
  std::function<fem::Result(const fem::Config &, fem::Observer &, const std::string &)> fem_resume;
  std::function<FemWorld()> fem_world;  // called once per FEM run; empty: a single rank

  static Engines builtin();  // dem/run.h and (with ROCKCREEP_HAVE_FEM) fem/run.h
  static bool fem_built();
};

// The checkpoint in a run folder: the DEM's (dem/checkpoint.h), written at every stage start, at least
// every dem.solver.checkpoint_interval s of wall time inside a hold, and when the run stops; or, for a
// case that runs the FEM alone, the FEM's (fem/checkpoint.h), at least every
// fem.solver.checkpoint_interval s of wall time and when the run stops. Removed when the run ends any
// other way than stopped or with a runtime error.
constexpr const char *kCheckpointFile = "checkpoint.bin";

struct RunOptions {
  std::filesystem::path out;
  bool overwrite = false;  // write into a non-empty folder
  // Continue the run in `out` from its checkpoint: the case must be the one that run used; the folder's
  // files are rewritten whole (the resumed engine reports the run so far again), run.log is extended.
  bool resume = false;
  std::function<void(const std::string &)> progress;  // each log message (the CLI prints it to stderr)
  const std::atomic<bool> *stop = nullptr;            // set by SIGINT/SIGTERM; polled by the engines
  double flush_interval_s = 2.0;                      // histories and cracks reach the disk this often
  // s of wall time after which this session stops with a checkpoint (--max-wall-time): given to the DEM
  // in place of dem.solver.max_wall_time, and not written into the folder's case.yaml (a run resumed from
  // that case.yaml is not limited by it). 0: the case's own dem.solver.max_wall_time.
  double max_wall_time = 0;
  // The specimen store's folder (specimen_store.h): a fresh DEM run takes its bonded specimen from there
  // when it holds one of the same key, and stores the one it builds otherwise. Empty: no store.
  std::filesystem::path specimens;
};

struct RunOutcome {
  RunSummary summary;
  int exit_status = 0;         // 0 done (whatever the specimen did), 1 stopped or a runtime failure
  std::string resume_command;  // set when the run stopped with a checkpoint to continue from
};

// The id a checkpoint carries of its case: a hash of the resolved case without what does not change
// results (threads, checkpoint interval, wall-time limit) or only records where values came from
// (comments, file names). The case file and the run folder's case.yaml give the same hash.
std::uint64_t case_hash(const Case &c);

// What an engine's rejection ("dem: material.dem.radius_ratio = 12: must be in [1, 10]", "fem: fem config:
// mesh.refinements = 7 is out of range (allowed: [1, 6])") says, with the key as the case file spells it
// (the FEM's mesh.diameter is specimen.diameter, its solver.* fem.solver.*; a stage's key takes the
// stage's kind: protocol[2].ramp.rate). `key` is empty when the message names none.
struct EngineRejection {
  std::string engine;     // "dem", "fem" or empty
  std::string key;        // case key
  std::string separator;  // what stood between the key and the rest: " = ", ": " or " "
  std::string rest;       // "12: must be in [1, 10]"
};
EngineRejection engine_rejection(const Case &c, const std::string &what);
// Throws the rejection `what` as a CaseError at the file and line where the case gives the key it names
// (adding the places of the other keys the message names); at the place of another key the message names
// when the key took its default; else as an EngineConfigError naming the case key.
[[noreturn]] void throw_placed(const Case &c, const std::string &what);

// Checks what the case's engine(s) will get; throws CaseError (an engine's rejection placed by
// throw_placed), EngineConfigError or UsageError. Writes nothing.
void validate_case(const Case &c, const Engines &engines);

// Validates, then runs into opts.out. Bad input (CaseError, UsageError, EngineConfigError; with
// opts.resume also a missing, malformed or foreign checkpoint) is thrown before anything is written (an
// EngineConfigError thrown by a running engine removes what was written). Runtime failures are caught:
// run.log and summary.json say what happened, streams stay as .part files, exit_status is 1. With an FEM
// world of several ranks, ranks other than 0 write nothing and only take part in the FEM run (if rank 0
// does not reach it, they return at once with exit_status 0).
RunOutcome run_case(const Case &c, const Engines &engines, const RunOptions &opts);

// Generates the case's packing with the DEM and writes it to `out` (.csv, .h5 or .hdf5).
void export_packing(const Case &c, const Engines &engines, const std::filesystem::path &out,
                    const std::function<void(const std::string &)> &progress);

}  // namespace rockcreep::coupling
