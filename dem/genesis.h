// Specimen genesis after Potyondy & Cundall (2004), in a cylindrical vessel (axis z, bottom at z = 0):
//   1. place N balls at random (no overlaps) at a fraction of their size, N from the target porosity;
//   2. grow them to full size and cycle frictionless to a dense packing;
//   3. install a low isotropic stress by scaling all radii together (the vessel keeps its size), to within
//      isotropic_tolerance at an unbalanced-force ratio of isotropic_ratio;
//   4. floaters (balls held by fewer than min_contacts neighbours, walls included: by default those within
//      the bond gap of step 5, i.e. its future bonds; Genesis::floater_count): grow each one in small
//      radius increments, with a short equilibration after each, until min_contacts neighbours hold it,
//      and remove those that still float at the growth cap (Genesis::floaters = Grow, the default); or
//      remove them all (Delete);
//   5. install parallel bonds wherever the surface gap <= bond_gap_tolerance x Rmin.
// A user's packing (Specimen::packing) replaces steps 1-2; a fresh specimen runs steps 3-5 on the packing
// compact_packing() returns, so importing an exported packing gives the same specimen.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "dem/config.h"
#include "dem/engine.h"

namespace rockcreep::dem {
// Raised whenever genesis builds another specimen from the same keys. It is part of the specimen and run
// fingerprints, so a specimen store or checkpoint written by an older genesis is rebuilt, not reused.
inline constexpr std::uint32_t kGenesisRevision = 2;
}  // namespace rockcreep::dem
#include "dem/random.h"

namespace rockcreep::dem {

// Polled while genesis cycles (every few mechanical steps); true stops it: genesis throws GenesisStopped.
// Empty: genesis runs to the end. A stop leaves no specimen (there is nothing to checkpoint yet).
using GenesisStop = std::function<bool()>;
struct GenesisStopped : std::runtime_error {
  GenesisStopped();
};

struct GenesisReport {
  int balls_placed = 0;       // balls before step 4; the specimen has balls_placed - floaters_removed
  int floaters_grown = 0;     // floaters that grew to min_contacts contacts (and stay)
  int floaters_removed = 0;   // floaters removed (Delete: all of them; Grow: those still floating at the cap)
  double floater_growth = 1;  // mean of final / original radius over the grown floaters (1 if none)
  int bonds = 0;
  double porosity = 0;           // 1 - ball volume / vessel volume (the whole specimen)
  double porosity_interior = 0;  // the same in the interior cylinder (see interior_porosity)
  // Coordination numbers at bonding, walls excluded. `coordination` = 2 x (ball-ball pairs that overlap,
  // i.e. carry a normal force) / balls; `bond_coordination` = 2 x (bonds installed) / balls, which also
  // counts the pairs within the bond gap tolerance that do not touch.
  double coordination = 0;
  double bond_coordination = 0;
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
CompactedPacking compact_packing(const Config &config, const std::function<void(const std::string &)> &log,
                                 const GenesisStop &stop = {});

// Sets up the vessel walls in `engine` and fills it. Uses the engine's solver settings, but runs with
// zero friction until bonding. `log` receives progress lines; `stop` is polled (GenesisStop).
GenesisReport build_specimen(Engine &engine, const Config &config,
                             const std::function<void(const std::string &)> &log, bool install_bonds = true,
                             const GenesisStop &stop = {});

// Volume of the part of a sphere (centre c, radius r) inside the cylinder {hypot(x, y) <= radius,
// z0 <= z <= z1} (axis z). Integrates the exact area of each horizontal slice (circle-circle intersection)
// over z by Gauss-Legendre quadrature on the pieces where that area is smooth: exact (to rounding) where
// every slice lies wholly inside or outside, and within 1e-6 of the ball's volume where the boundary cuts it.
double sphere_volume_in_cylinder(const Vec3 &c, double r, double radius, double z0, double z1);

// Porosity of the specimen's interior: the cylinder of radius R - shell from z = shell to H - shell (axis z,
// bottom at z = 0), ball volume cut exactly by its boundary (sphere_volume_in_cylinder). Genesis uses
// shell = 2 x the material's Rmax, which leaves out the looser packing against the vessel walls.
double interior_porosity(const Balls &balls, double R, double H, double shell);

}  // namespace rockcreep::dem
