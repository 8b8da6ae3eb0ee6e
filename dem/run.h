// Entry points of the DEM engine: make a specimen, run a protocol on it.
#pragma once

#include <stdexcept>

#include "dem/checkpoint.h"
#include "dem/config.h"
#include "dem/records.h"

namespace rockcreep::dem {

// Thrown for a configuration the engine cannot run (the message names the field and the allowed range).
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Checks every field of the configuration; throws ConfigError naming the first bad one.
void validate(const Config &config);

// The packing of genesis steps 1-2 (dem/genesis.h: compact_packing), or config.specimen.packing as given.
// A run of the same configuration with this packing imported builds the same specimen, bitwise.
Packing generate_packing(const Config &config, Observer &observer);

// Genesis, bonding, then every stage of config.protocol. Reports through observer, checkpoints included
// (Observer::on_checkpoint; dem/checkpoint.h).
Result run(const Config &config, Observer &observer);

// Continues the run that took `checkpoint`, which must come from this same configuration (the thread
// count, Solver::checkpoint_interval and Solver::max_wall_time may differ): reports again every sample,
// crack and snapshot reported before the checkpoint, then carries on exactly as the run would have.
// Throws CheckpointError if the checkpoint belongs to another configuration or is malformed.
Result resume(const Config &config, Observer &observer, const Checkpoint &checkpoint);

}  // namespace rockcreep::dem
