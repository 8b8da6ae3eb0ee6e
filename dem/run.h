// Entry points of the DEM engine: make a specimen, run a protocol on it.
#pragma once

#include <stdexcept>

#include "dem/config.h"
#include "dem/records.h"

namespace rockcreep::dem {

// Thrown for a configuration the engine cannot run (the message names the field and the allowed range).
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Checks every field of the configuration; throws ConfigError naming the first bad one.
void validate(const Config &config);

// Runs genesis (or loads config.specimen.packing) and only returns the packing (no bonds).
Packing generate_packing(const Config &config, Observer &observer);

// Genesis, bonding, then every stage of config.protocol. Reports through observer.
Result run(const Config &config, Observer &observer);

}  // namespace rockcreep::dem
