// Plain configuration structs of the DEM engine. All quantities in SI (m, kg, s, Pa, N).
// The engine knows nothing of YAML or files: coupling/ fills these from a case file.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "dem/vec3.h"
#include "protocol/stage.h"

namespace rockcreep::dem {

// Micro-parameters of the bonded-particle material (seed Table 2 as defaults).
struct Material {
  double density = 2650.0;            // kg/m^3, grain density of the balls
  double radius_min = 2.0e-3;         // m, Rmin
  double radius_ratio = 1.25;         // Rmax/Rmin (radii uniform in [Rmin, Rmax])
  double contact_modulus = 9.0e9;     // Pa, E* of the linear contact: kn = A E*/L
  double contact_kratio = 2.2;        // kappa* = kn/ks
  double friction = 0.3;              // ball-ball Coulomb coefficient
  double platen_friction = 0.15;      // ball-platen Coulomb coefficient
  double lateral_wall_friction = 0;   // ball-confining-wall Coulomb coefficient
  double bond_modulus = 9.0e9;        // Pa, parallel-bond modulus Ebar*: kbar_n = Ebar*/(R1+R2)
  double bond_kratio = 2.2;           // kappabar* = kbar_n/kbar_s
  double bond_radius_multiplier = 1;  // lambdabar: Rbar = lambdabar min(R1,R2)
  // Bond strengths (PFC5 linearpbond). Each bond draws its own tensile strength sigmabar_c and cohesion cbar
  // from a normal distribution (mean, standard deviation), truncated to mean +- truncation x sd, when it is
  // installed. Its shear strength is taubar_c = cbar - sigma tan(phibar), with sigma = Fbn/Abar (tension
  // positive) capped at the bond's sigmabar_c: compression across a bond raises its shear strength.
  double bond_tensile_strength = 55e6;  // Pa, mean sigmabar_c
  double bond_shear_strength = 30e6;    // Pa, mean cbar (= taubar_c when the friction angle is 0)
  double bond_tensile_strength_sd = 0;  // Pa, standard deviation of sigmabar_c
  double bond_shear_strength_sd = 0;    // Pa, standard deviation of cbar
  double bond_strength_truncation = 2;  // draws beyond mean +- this many standard deviations are redrawn
  double bond_friction_angle = 0;       // rad, phibar
  // Parallel-bonded stress corrosion (seed Eq. 5): dD/dt = -beta1 exp(beta2 sigma/sigma_c), sigma >= sigma_a.
  double psc_beta1 = 8e-15;             // m/s
  double psc_beta2 = 18.5;              // -
  double psc_activation_stress = 10e6;  // Pa, sigma_a
  double reference_ucs = 47.27e6;       // Pa, the strength that "0.7 UCS" in a case refers to
};

// A packing a user brings (or one this engine exported): ball centres and radii.
struct Packing {
  std::vector<Vec3> centers;  // m; the specimen axis is z, the bottom platen at z = 0
  std::vector<double> radii;  // m
};

// The specimen: a right circular cylinder, axis z, bottom face at z = 0.
struct Specimen {
  double diameter = 0.05;  // m
  double height = 0.10;    // m
  // Resolution: balls are Material::radius_min..radius_min*radius_ratio. resolution_scale < 1
  // shrinks the radii (more balls) without editing the material; 1 = as the material says.
  double resolution_scale = 1.0;
  std::uint64_t seed = 1;          // fixes the specimen
  std::optional<Packing> packing;  // if set, genesis skips placement and compaction
};

// What genesis does with a floater (a ball with fewer than Genesis::min_contacts contacts, walls included).
// Grow: raise its radius until it touches enough neighbours (Potyondy & Cundall 2004), and remove it only if
// it still floats at Genesis::floater_max_growth x its own radius. Delete: remove it.
enum class FloaterTreatment { Grow, Delete };

// What holds a ball for the floater test (walls included in both). Bonds: neighbours and walls within
// Genesis::bond_gap_tolerance, i.e. the bonds it will get. Contacts: touching neighbours and walls (PFC's
// floater).
enum class FloaterCount { Bonds, Contacts };

// Specimen genesis after Potyondy & Cundall (2004).
struct Genesis {
  double target_porosity = 0.36;       // sets the ball count: N = (1-n) V / mean ball volume
  double initial_radius_factor = 0.6;  // balls are placed at this fraction of their size, then grown
  double isotropic_stress = 0.5e6;     // Pa, locked-in stress installed by radius scaling (~1% UCS)
  double isotropic_tolerance = 0.1;    // relative tolerance on the installed isotropic stress
  double isotropic_ratio = 1e-2;       // unbalanced-force ratio the packing must reach at that stress
  double bond_gap_tolerance = 0.02;    // install a bond where the surface gap <= this x Rmin
  int min_contacts = 3;                // balls held by fewer neighbours (walls included) are floaters
  FloaterCount floater_count = FloaterCount::Bonds;    // what holds a ball: its future bonds, or contacts
  FloaterTreatment floaters = FloaterTreatment::Grow;  // grown to contact, or removed
  double floater_max_growth = 1.5;  // Grow: a floater's radius stays <= this x its radius before growing
  int max_steps = 400000;           // cap on the genesis cycling
  // Linear contact of steps 1-2 (placement and compaction, frictionless), independent of the material's:
  // Table 2's values.
  double contact_modulus = 9.0e9;  // Pa
  double contact_kratio = 2.2;
};

// Time stepping, damping and neighbour search.
struct Solver {
  double timestep_safety = 0.8;     // dt = safety x critical dt estimate
  double fixed_timestep = 0;        // s; > 0 overrides the estimate (must stay below the estimate)
  double local_damping = 0.7;       // Cundall alpha
  double density_scale = 1.0;       // >= 1 multiplies every mass and inertia (logged, never silent)
  double skin_factor = 0.2;         // Verlet skin = skin_factor x Rmin
  int threads = 0;                  // 0 = automatic (Engine::set_threads)
  int sample_interval = 200;        // mechanical steps between history samples
  double equilibrium_ratio = 1e-4;  // unbalanced-force ratio that counts as equilibrium
  bool average_ratio = false;       // false: max|Fu|/max|Fc| (PFC's maximum form); true: mean/mean
  double servo_gain = 0.5;          // alpha of G = alpha/(Kc dt)
  double servo_max_velocity = 0.2;  // m/s, cap on any servo wall speed
  std::string creep_scheme =
      "fast";  // PSC creep loop, by name (dem/creep.h): fast | rapid | reference (baseline)
  int creep_max_equilibrium_steps = 50000;  // not in equilibrium after this many steps -> failure
  double creep_fixed_step = 0;              // s; > 0: a fixed creep step instead of the scheme's choice
  double ramp_strain_rate = 0.5;  // 1/s of mechanical time: paces stress ramps and unloads (quasi-static)
  // Long runs (dem/checkpoint.h). Neither changes results, so neither enters the checkpoint fingerprint.
  double checkpoint_interval = 120;  // s of wall time between checkpoints inside a hold (0: every creep step)
  double max_wall_time = 0;          // s; > 0: stop (resumably) after this much wall time; 0: no limit
};

// One stage of the loading programme (protocol/stage.h, the same for both engines). In the DEM a
// strain-controlled ramp runs in mechanical time, stress ramps and unloads at Solver::ramp_strain_rate, and
// holds in creep time; confinement must be the first stage (the lateral wall is removed otherwise).
using protocol::Stage;
using protocol::StageKind;

struct Output {
  int snapshot_count = 5;  // snapshots spread over the run (0: none)
};

struct Config {
  Material material;
  Specimen specimen;
  Genesis genesis;
  Solver solver;
  std::vector<Stage> protocol;
  Output output;
};

// Whether the protocol starts by confining: the relaxation after bonding then keeps the lateral wall.
inline bool confines_first(const Config &c) {
  return !c.protocol.empty() && c.protocol.front().kind == StageKind::Confine &&
         c.protocol.front().confining_pressure > 0;
}

}  // namespace rockcreep::dem
