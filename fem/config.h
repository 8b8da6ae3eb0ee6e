// Plain configuration structs of the FEM engine. All quantities in SI (m, s, Pa).
// The engine knows nothing of YAML or files: coupling/ fills these from a case file.
// The viscoplastic-damage law and its parameters are documented in fem/LAW.md.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "protocol/stage.h"

namespace rockcreep::fem {

enum class CreepStressLaw { Exponential, Power };
enum class DamageStressLaw { Power, Exponential };
// How the law integrates its rates over a time step at a quadrature point (fem/LAW.md §3, §3a).
enum class TimeIntegration {
  BackwardEuler,  // first order: the rates at the end of the step
  Trapezoidal,    // second order (theta = 1/2): the mean of the rates at the start and at the end
};

// Elastic + viscoplastic + damage parameters (fem/LAW.md gives the equations).
struct Material {
  double youngs_modulus = 12.4e9;  // Pa
  double poisson_ratio = 0.29;     // -
  double reference_ucs = 47.27e6;  // Pa, the strength that "0.7 UCS" refers to
  // Secondary (steady) creep: rate = creep_rate * (exp(stress_sensitivity (s - threshold)/reference_ucs) - 1)
  // or creep_rate * ((s - threshold)/reference_ucs)^creep_exponent, with s the Drucker-Prager
  // equivalent effective stress q + pressure_sensitivity * (-p) (p = mean stress, compression positive).
  CreepStressLaw stress_law = CreepStressLaw::Exponential;
  double creep_rate = 1e-12;          // 1/s
  double stress_sensitivity = 20.0;   // - (exponential)
  double creep_exponent = 3.0;        // - (power)
  double creep_threshold = 20e6;      // Pa, no creep below it (creep stabilises)
  double pressure_sensitivity = 0.6;  // - (confinement lowers s and so the rate)
  double dilatancy = 0.3;             // - plastic potential slope: volumetric/deviatoric flow ratio
  // Primary (decelerating) creep: a Kelvin element in deviatoric strain.
  double primary_modulus = 60e9;    // Pa
  double primary_viscosity = 1e15;  // Pa s
  // Kachanov-Rabotnov damage: dD/dt = B(s) / (1-D)^damage_power with B = damage_rate x^damage_exponent
  // (Power) or damage_rate (exp(damage_exponent x) - 1) (Exponential), x = (s - threshold)/reference_ucs
  DamageStressLaw damage_law = DamageStressLaw::Power;
  double damage_rate = 1e-7;     // 1/s
  double damage_exponent = 6.0;  // -
  double damage_power = 2.0;     // -
  double critical_damage = 0.9;  // D at which the point has failed
  bool damage_enabled = true;
  // Material length of the damage drive (3D cylinder only): the drive is the equivalent stress smoothed
  // by s_bar - l^2 lap(s_bar) = s (fem/LAW.md §2a), which makes t_f mesh-objective where the stress is
  // not uniform (bonded ends). 0: local drive. The mesh should resolve it (cell size <= l).
  double nonlocal_length = 0;  // m
};

// Round: a cylinder (GridGenerator::subdivided_cylinder); Square: a prism of square section, side
// `diameter` (a square pillar).
enum class SectionShape { Round, Square };

struct Mesh {
  double diameter = 0.05;      // m (the side of a square section)
  double height = 0.10;        // m
  int refinements = 1;         // global refinements of the coarse mesh
  int degree = 1;              // Q1 or Q2
  bool bonded_ends = false;    // false: frictionless ends (axial only fixed); true: ends fixed radially too
  int axial_subdivisions = 2;  // coarse cells along the axis before refinement
  SectionShape shape = SectionShape::Round;
  // Square: coarse cells across each side before refinement (even, so that the axis is a vertex); 0 picks
  // the even number nearest axial_subdivisions x diameter / height (at least 2).
  int lateral_subdivisions = 0;
  // Coulomb friction coefficient between the ends and the platens (a pillar's roof and floor), which do
  // not move sideways: a face point sticks while its shear traction is below friction x its normal
  // pressure and slips at that limit (a stiff penalty spring carries the stick). 0: frictionless ends.
  // Ignored with bonded_ends.
  double platen_friction = 0;
  // Rigid platens: under stress control end 2 moves as one (its axial displacement uniform, the axial
  // force sigma1 x its area); false: a uniform pressure sigma1 (a flexible platen). Strain control moves
  // end 2 as one either way.
  bool rigid_platens = false;
};

// One stage of the loading programme (protocol/stage.h, the same for both engines).
using protocol::Stage;
using protocol::StageKind;

struct Solver {
  double initial_timestep = 1.0;          // s
  double max_timestep = 86400.0;          // s (1 d: slow creep under a low stress takes big steps)
  double max_inelastic_increment = 1e-4;  // cap on the equivalent inelastic strain per step
  double max_damage_increment = 0.02;     // cap on the damage increment per step
  double newton_tolerance = 1e-8;         // relative residual
  int max_newton_iterations = 20;
  double max_time = 1e9;  // s, time limit of a run
  // Added with fem/run.h (defaults keep the agreed behaviour):
  double min_timestep = 1e-3;         // s, a step that will not converge at this size is a failure
  int min_steps_per_ramp = 10;        // load and unload ramps take at least this many steps
  double linear_tolerance = 1e-6;     // residual reduction of each Krylov solve (Newton decides accuracy)
  double stable_strain_rate = 1e-14;  // 1/s, a hold creeping slower than this with no active flow is stable
  int field_output_every = 0;         // write fields every N steps (0: at the end of each stage only)
  // 1/s, axial creep rate at which a hold has run away (tertiary failure): 100x the fastest secondary rate
  // the seed reports (1.1e-7 1/s at 90% UCS). On the 25,275-DoF benchmark t_f is 0.25% below that with
  // 1e-3 1/s, at 55% of the steps: the runaway past 1e-5 1/s lasts seconds.
  double failure_strain_rate = 1e-5;
  // How the law integrates its rates over a step at every quadrature point (fem/LAW.md §3, §3a). The
  // trapezoidal rule costs what backward Euler costs per step and is second order: its t_f error is far
  // smaller at the same step caps, and smaller at a quarter of the steps
  // (tests/fem/test_time_integration.cc).
  TimeIntegration time_integration = TimeIntegration::Trapezoidal;
  // s of wall time between checkpoints when the observer wants them (fem/checkpoint.h; 0: at every Krylov
  // restart point). Does not change results.
  double checkpoint_interval = 120;
};

struct Config {
  Material material;
  Mesh mesh;
  Solver solver;
  std::vector<Stage> protocol;
  double damage_threshold = 0.3;  // D at or above which a point counts in the damaged zone (samples)
};

}  // namespace rockcreep::fem
