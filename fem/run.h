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

}  // namespace rockcreep::fem
