// Entry points of the FEM engine: check a configuration, run its protocol on the 3D cylinder.
//
// Sample use (an embedding program; MPI and PETSc are initialised on first use if the caller has not):
//   rockcreep::fem::Config config;             // defaults: 50 x 100 mm sandstone cylinder, Q1
//   config.protocol.push_back(stage);          // e.g. LoadStress to 0.7 UCS, then Hold until failure
//   rockcreep::fem::validate(config);          // throws ConfigError naming the bad field
//   MyObserver observer;                       // receives HistorySample rows
//   auto result = rockcreep::fem::run(config, observer);
#pragma once

#include <stdexcept>
#include <string>

#include "fem/config.h"
#include "fem/records.h"

namespace rockcreep::fem {

// Thrown for a configuration the engine cannot run (the message names the field and the allowed range).
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Checks every field of the configuration; throws ConfigError naming the first bad one.
void validate(const Config &config);

// Runs every stage of config.protocol on the 3D cylinder (parallel::distributed over MPI_COMM_WORLD).
// Reports samples through observer; returns the headline numbers.
Result run(const Config &config, Observer &observer);

// Continues a run from a checkpoint its observer got (Observer::on_checkpoint, fem/checkpoint.h), on as
// many ranks as the run had: rank 0 passes the checkpoint's bytes, the other ranks an empty string. The
// observer gets every sample of the run so far again, then the rest; the run ends as if it had never
// stopped. Throws CheckpointError (on every rank) for a checkpoint of another configuration or rank count.
Result resume(const Config &config, Observer &observer, const std::string &checkpoint);

// MPI_COMM_WORLD as run() uses it, for a program that runs the FEM on several ranks (mpirun -np N):
// every rank calls run() with the same configuration; rank 0 alone should write files (the field output
// is collective: every rank's observer must return the same field_output_stem()).
struct World {
  int rank = 0;  // this process in MPI_COMM_WORLD
  int size = 1;  // number of ranks
};
// Initialises MPI and PETSc as run() does (once), then returns this rank and the world size.
World world();
// Rank 0's `value` on every rank (collective over MPI_COMM_WORLD): how rank 0 tells the others whether
// it goes ahead.
bool broadcast_from_root(bool value);
// Ends every rank at once (MPI_Abort): for an error on one rank that the others cannot see.
[[noreturn]] void abort_world(int exit_code);

}  // namespace rockcreep::fem
