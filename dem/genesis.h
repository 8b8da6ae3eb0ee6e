// Specimen genesis after Potyondy & Cundall (2004), in a cylindrical vessel (axis z, bottom at z = 0):
//   1. place N balls at random (no overlaps) at a fraction of their size, N from the target porosity;
//   2. grow them to full size and cycle frictionless to a dense packing;
//   3. install a low isotropic stress by scaling all radii together (the vessel keeps its size);
//   4. remove floaters (balls with fewer than min_contacts contacts, walls included);
//   5. install parallel bonds wherever the surface gap <= bond_gap_tolerance x Rmin.
// A user's packing (Specimen::packing) replaces steps 1-2; a fresh specimen runs steps 3-5 on the packing
// compact_packing() returns, so importing an exported packing gives the same specimen.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "dem/config.h"
#include "dem/engine.h"
#include "dem/random.h"

namespace rockcreep::dem {

struct GenesisReport {
  int balls_placed = 0;
  int floaters_removed = 0;
  int bonds = 0;
  double porosity = 0;          // 1 - ball volume / vessel volume
  double coordination = 0;      // mean ball-ball contacts per ball at bonding
  double radius_scale = 1;      // final radius / nominal radius (step 3)
  double isotropic_stress = 0;  // Pa, mean wall stress reached in step 3
  std::int64_t steps = 0;
};

// Steps 1-2 alone, on an engine of its own with the compaction contact of Genesis (contact_modulus,
// contact_kratio) in place of the material's: the packing depends on the specimen, the material's radii,
// the genesis keys and the seed only, so micro-parameters can change without changing the specimen.
struct CompactedPacking {
  Packing packing;          // in placement order (ball id = index)
  std::int64_t steps = 0;   // mechanical steps it took
  double radius_scale = 1;  // final radius / nominal radius
};
CompactedPacking compact_packing(const Config &config, const std::function<void(const std::string &)> &log);

// Sets up the vessel walls in `engine` and fills it. Uses the engine's solver settings, but runs with
// zero friction until bonding. `log` receives progress lines.
GenesisReport build_specimen(Engine &engine, const Config &config,
                             const std::function<void(const std::string &)> &log, bool install_bonds = true);

}  // namespace rockcreep::dem
