// Specimen genesis after Potyondy & Cundall (2004), in a cylindrical vessel (axis z, bottom at z = 0):
//   1. place N balls at random (no overlaps) at a fraction of their size, N from the target porosity;
//   2. grow them to full size and cycle frictionless to a dense packing;
//   3. install a low isotropic stress by scaling all radii together (the vessel keeps its size);
//   4. remove floaters (balls with fewer than min_contacts contacts, walls included);
//   5. install parallel bonds wherever the surface gap <= bond_gap_tolerance x Rmin.
// A user's packing (Specimen::packing) replaces steps 1-2.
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

// Sets up the vessel walls in `engine` and fills it. Uses the engine's solver settings, but runs with
// zero friction until bonding. `log` receives progress lines.
GenesisReport build_specimen(Engine &engine, const Config &config,
                             const std::function<void(const std::string &)> &log, bool install_bonds = true);

}  // namespace rockcreep::dem
