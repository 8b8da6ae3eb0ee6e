#include "coupling/case.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "coupling/packing.h"
#include "dem/creep.h"
#include "protocol/plan.h"

namespace rockcreep::coupling {

const char *to_string(Engine e) {
  switch (e) {
    case Engine::Dem:
      return "dem";
    case Engine::Fem:
      return "fem";
    case Engine::Both:
      return "both";
  }
  return "?";
}
bool runs_dem(Engine e) { return e == Engine::Dem || e == Engine::Both; }
bool runs_fem(Engine e) { return e == Engine::Fem || e == Engine::Both; }

const char *yaml_name(StageType t) {
  switch (t) {
    case StageType::Confine:
      return "confine";
    case StageType::RampStrain:
    case StageType::RampStress:
      return "ramp";
    case StageType::HoldDuration:
    case StageType::HoldUntilFailure:
      return "hold";
    case StageType::Unload:
      return "unload";
  }
  return "?";
}

namespace {

using D = Dimension;

// ---- Bindings to the engines' structs ------------------------------------------------------------

template <class F>
Binding<Case> dem_material(F dem::Material::*m) {
  return field(&Case::dem, &dem::Config::material, m);
}
template <class F>
Binding<Case> dem_specimen(F dem::Specimen::*m) {
  return field(&Case::dem, &dem::Config::specimen, m);
}
template <class F>
Binding<Case> dem_genesis(F dem::Genesis::*m) {
  return field(&Case::dem, &dem::Config::genesis, m);
}
template <class F>
Binding<Case> dem_solver(F dem::Solver::*m) {
  return field(&Case::dem, &dem::Config::solver, m);
}
template <class F>
Binding<Case> fem_material(F fem::Material::*m) {
  return field(&Case::fem, &fem::Config::material, m);
}
template <class F>
Binding<Case> fem_mesh(F fem::Mesh::*m) {
  return field(&Case::fem, &fem::Config::mesh, m);
}
template <class F>
Binding<Case> fem_solver(F fem::Solver::*m) {
  return field(&Case::fem, &fem::Config::solver, m);
}
// A field of the protocol's stage (protocol/stage.h), which both engines run.
template <class F>
Binding<StageSpec> stage(F protocol::Stage::*m) {
  return field(&StageSpec::stage, m);
}

// specimen.packing: the file is read (and checked) as soon as the case names it.
Binding<Case> packing_binding() {
  Binding<Case> b;
  b.set = [](Case &c, const Value &v) {
    try {
      c.dem.specimen.packing = read_packing(v.text);
    } catch (const PackingError &e) {
      throw ValueError(e.what());
    }
    c.packing_file = v.text;
  };
  b.get = [](const Case &c) -> std::optional<Value> {
    if (c.packing_file.empty()) return std::nullopt;
    Value v;
    v.text = c.packing_file.string();
    return v;
  };
  return b;
}

// hold.until: the only value is "failure".
Binding<StageSpec> until_binding() {
  Binding<StageSpec> b;
  b.set = [](StageSpec &s, const Value &) { s.stage.until_failure = true; };
  b.get = [](const StageSpec &s) -> std::optional<Value> {
    if (!s.stage.until_failure) return std::nullopt;
    Value v;
    v.text = "failure";
    return v;
  };
  return b;
}

// ucs: optional; 0 (unset) writes nothing back.
Binding<Case> case_ucs_binding() {
  Binding<Case> b;
  b.set = [](Case &c, const Value &v) { c.ucs = v.number; };
  b.get = [](const Case &c) -> std::optional<Value> {
    if (c.ucs <= 0) return std::nullopt;
    Value v;
    v.number = c.ucs;
    return v;
  };
  return b;
}

// ---- The tables ----------------------------------------------------------------------------------
// Default kEngine keeps the engine struct's default (shown by `rockcreep case-keys`).

// clang-format off
const Table<Case> &case_table() {
  static const Table<Case> t("Case file", {
    text<Case>("name", kEngine, "case name (default: the case file's name without extension)", field(&Case::name)),
    choice<Case>("engine", {"dem", "fem", "both"}, "dem", "engine(s) that `rockcreep run` runs", field(&Case::engine)),
    choice<Case>("specimen.shape", {"cylinder"}, "cylinder", "specimen shape: a right circular cylinder, axis z, bottom face at z = 0", field(&Case::shape)),
    quantity<Case>("specimen.diameter", D::Length, Range::closed(1e-3, 100), kEngine, "cylinder diameter (DEM specimen and FEM mesh)", dem_specimen(&dem::Specimen::diameter) + fem_mesh(&fem::Mesh::diameter)),
    quantity<Case>("specimen.height", D::Length, Range::closed(1e-3, 100), kEngine, "cylinder height (DEM specimen and FEM mesh)", dem_specimen(&dem::Specimen::height) + fem_mesh(&fem::Mesh::height)),
    number<Case>("specimen.resolution", Range::left_open(0, 1), kEngine, "radius scale: < 1 shrinks the balls (more balls) without editing the material", dem_specimen(&dem::Specimen::resolution_scale)),
    integer<Case>("specimen.seed", Range::at_least(0), kEngine, "random seed; one seed fixes a specimen", dem_specimen(&dem::Specimen::seed)),
    file_path<Case>("specimen.packing", kNone, "CSV or HDF5 packing (ball centres and radii) to use instead of genesis placement; relative to the case file", packing_binding()),
    quantity<Case>("ucs", D::Stress, Range::positive(), kNone, "what '0.7 UCS' in this case's protocol refers to, e.g. the DEM specimen's own UCS (default: the material's reference_ucs)", case_ucs_binding()),
    section<Case>("material", "a mapping of material keys, or the path of a material file", kRequired, "the material (see Material file); a path is relative to the case file"),
    section<Case>("protocol", "a list of stages", kRequired, "loading programme, in order (see Protocol stages)"),
    number<Case>("dem.genesis.target_porosity", Range::open(0.2, 0.8), kEngine, "porosity that sets the ball count", dem_genesis(&dem::Genesis::target_porosity)),
    number<Case>("dem.genesis.initial_radius_factor", Range::left_open(0.1, 1), kEngine, "balls are placed at this fraction of their size, then grown", dem_genesis(&dem::Genesis::initial_radius_factor)),
    quantity<Case>("dem.genesis.isotropic_stress", D::Stress, Range::positive(), kEngine, "locked-in isotropic stress installed by radius scaling", dem_genesis(&dem::Genesis::isotropic_stress)),
    number<Case>("dem.genesis.isotropic_tolerance", Range::open(0, 1), kEngine, "relative tolerance on the installed isotropic stress", dem_genesis(&dem::Genesis::isotropic_tolerance)),
    number<Case>("dem.genesis.isotropic_ratio", Range::closed(1e-6, 0.1), kEngine, "unbalanced-force ratio (max form) the packing must reach at the isotropic stress", dem_genesis(&dem::Genesis::isotropic_ratio)),
    number<Case>("dem.genesis.bond_gap_tolerance", Range::closed(0, 1), kEngine, "bond contacts whose surface gap <= this x Rmin", dem_genesis(&dem::Genesis::bond_gap_tolerance)),
    integer<Case>("dem.genesis.min_contacts", Range::closed(0, 12), kEngine, "balls held by fewer neighbours (walls included; floater_count) are floaters", dem_genesis(&dem::Genesis::min_contacts)),
    choice<Case>("dem.genesis.floater_count", {"bonds", "contacts"}, kEngine, "what holds a ball for the floater test: bonds = neighbours and walls within bond_gap_tolerance (its future bonds); contacts = touching neighbours and walls (PFC)", dem_genesis(&dem::Genesis::floater_count)),
    choice<Case>("dem.genesis.floaters", {"grow", "delete"}, kEngine, "grow: raise each floater's radius until min_contacts neighbours hold it (Potyondy & Cundall 2004), remove it only if it still floats at floater_max_growth; delete: remove floaters", dem_genesis(&dem::Genesis::floaters)),
    number<Case>("dem.genesis.floater_max_growth", Range::closed(1, 3), kEngine, "grow: cap on a floater's radius, x its radius before growing", dem_genesis(&dem::Genesis::floater_max_growth)),
    integer<Case>("dem.genesis.max_steps", Range::at_least(1), kEngine, "cap on the genesis cycling", dem_genesis(&dem::Genesis::max_steps)),
    quantity<Case>("dem.genesis.contact_modulus", D::Stress, Range::positive(), kEngine, "E* of the linear contact during placement and compaction (genesis steps 1-2), so the packing does not depend on the material's stiffness", dem_genesis(&dem::Genesis::contact_modulus)),
    number<Case>("dem.genesis.contact_kratio", Range::positive(), kEngine, "kappa* of the compaction contact", dem_genesis(&dem::Genesis::contact_kratio)),
    number<Case>("dem.solver.timestep_safety", Range::left_open(0, 1), kEngine, "time step = safety x critical estimate", dem_solver(&dem::Solver::timestep_safety)),
    quantity<Case>("dem.solver.fixed_timestep", D::Time, Range::at_least(0), kEngine, "> 0 overrides the estimate (must stay below it)", dem_solver(&dem::Solver::fixed_timestep)),
    number<Case>("dem.solver.local_damping", Range::right_open(0, 1), kEngine, "Cundall local damping alpha", dem_solver(&dem::Solver::local_damping)),
    number<Case>("dem.solver.density_scale", Range::at_least(1), kEngine, "multiplies every mass and inertia (logged)", dem_solver(&dem::Solver::density_scale)),
    number<Case>("dem.solver.skin_factor", Range::left_open(0, 2), kEngine, "Verlet skin = skin_factor x Rmin", dem_solver(&dem::Solver::skin_factor)),
    integer<Case>("dem.solver.threads", Range::at_least(0), kEngine, "OpenMP threads, 0 = automatic: up to all cores, fewer for small specimens (`--threads` overrides)", dem_solver(&dem::Solver::threads)),
    integer<Case>("dem.solver.sample_interval", Range::at_least(1), kEngine, "mechanical steps between history samples", dem_solver(&dem::Solver::sample_interval)),
    number<Case>("dem.solver.equilibrium_ratio", Range::open(0, 1), kEngine, "unbalanced-force ratio that counts as equilibrium", dem_solver(&dem::Solver::equilibrium_ratio)),
    boolean<Case>("dem.solver.average_ratio", kEngine, "false: max|Fu|/max|Fc| (PFC's maximum form); true: mean/mean", dem_solver(&dem::Solver::average_ratio)),
    number<Case>("dem.solver.servo_gain", Range::left_open(0, 1), kEngine, "servo alpha of G = alpha/(Kc dt)", dem_solver(&dem::Solver::servo_gain)),
    quantity<Case>("dem.solver.servo_max_velocity", D::Velocity, Range::positive(), kEngine, "cap on any servo wall speed", dem_solver(&dem::Solver::servo_max_velocity)),
    choice<Case>("dem.solver.creep_scheme", dem::creep_scheme_names(), kEngine, "PSC creep loop, by registered name (dem/creep.h): fast, rapid (stress-path corrosion, equalised masses: fewer steps), or reference (Itasca's loop, the baseline)", dem_solver(&dem::Solver::creep_scheme)),
    integer<Case>("dem.solver.creep_max_equilibrium_steps", Range::at_least(100), kEngine, "not in equilibrium after this many steps: the specimen is failing", dem_solver(&dem::Solver::creep_max_equilibrium_steps)),
    quantity<Case>("dem.solver.creep_fixed_step", D::Time, Range::at_least(0), kEngine, "> 0: a fixed creep step instead of the scheme's choice", dem_solver(&dem::Solver::creep_fixed_step)),
    quantity<Case>("dem.solver.ramp_strain_rate", D::StrainRate, Range::left_open(0, 10), kEngine, "platen strain rate (1/s of mechanical time) that paces stress ramps and unloads; their `rate` is lab time", dem_solver(&dem::Solver::ramp_strain_rate)),
    quantity<Case>("dem.solver.checkpoint_interval", D::Time, Range::at_least(0), kEngine, "wall time between checkpoints inside a hold (0: every creep step); also at every stage start and at a stop", dem_solver(&dem::Solver::checkpoint_interval)),
    quantity<Case>("dem.solver.max_wall_time", D::Time, Range::at_least(0), kEngine, "> 0: stop after this much wall time, resumably (`--max-wall-time` overrides); 0: no limit", dem_solver(&dem::Solver::max_wall_time)),
    integer<Case>("fem.mesh.refinements", Range::closed(1, 6), kEngine, "global refinements of the cylinder mesh", fem_mesh(&fem::Mesh::refinements)),
    integer<Case>("fem.mesh.degree", Range::closed(1, 2), kEngine, "finite-element degree (Q1 or Q2)", fem_mesh(&fem::Mesh::degree)),
    boolean<Case>("fem.mesh.bonded_ends", kEngine, "false: frictionless ends; true: ends fixed radially too", fem_mesh(&fem::Mesh::bonded_ends)),
    number<Case>("fem.mesh.platen_friction", Range::closed(0, 10), kEngine, "Coulomb friction between the ends and the platens (0: frictionless; ignored with bonded_ends)", fem_mesh(&fem::Mesh::platen_friction)),
    boolean<Case>("fem.mesh.rigid_platens", kEngine, "under stress control the loaded end moves as one (a rigid platen); false: a uniform pressure", fem_mesh(&fem::Mesh::rigid_platens)),
    integer<Case>("fem.mesh.axial_subdivisions", Range::closed(1, 64), kEngine, "coarse cells along the axis before refinement", fem_mesh(&fem::Mesh::axial_subdivisions)),
    quantity<Case>("fem.solver.initial_timestep", D::Time, Range::positive(), kEngine, "first time step", fem_solver(&fem::Solver::initial_timestep)),
    quantity<Case>("fem.solver.max_timestep", D::Time, Range::positive(), kEngine, "largest time step", fem_solver(&fem::Solver::max_timestep)),
    number<Case>("fem.solver.max_inelastic_increment", Range::positive(), kEngine, "cap on the equivalent inelastic strain per step", fem_solver(&fem::Solver::max_inelastic_increment)),
    number<Case>("fem.solver.max_damage_increment", Range::open(0, 1), kEngine, "cap on the damage increment per step", fem_solver(&fem::Solver::max_damage_increment)),
    number<Case>("fem.solver.newton_tolerance", Range::open(0, 1), kEngine, "relative Newton residual", fem_solver(&fem::Solver::newton_tolerance)),
    integer<Case>("fem.solver.max_newton_iterations", Range::closed(1, 1000), kEngine, "Newton iterations before a step is cut back", fem_solver(&fem::Solver::max_newton_iterations)),
    quantity<Case>("fem.solver.max_time", D::Time, Range::positive(), kEngine, "time limit of an FEM run", fem_solver(&fem::Solver::max_time)),
    quantity<Case>("fem.solver.min_timestep", D::Time, Range::positive(), kEngine, "a step that will not converge at this size is a failure", fem_solver(&fem::Solver::min_timestep)),
    integer<Case>("fem.solver.min_steps_per_ramp", Range::closed(1, 100000), kEngine, "load and unload ramps take at least this many steps", fem_solver(&fem::Solver::min_steps_per_ramp)),
    number<Case>("fem.solver.linear_tolerance", Range::open(0, 1), kEngine, "relative residual of the Krylov solver", fem_solver(&fem::Solver::linear_tolerance)),
    quantity<Case>("fem.solver.stable_strain_rate", D::StrainRate, Range::at_least(0), kEngine, "a hold creeping slower than this with no active flow is stable", fem_solver(&fem::Solver::stable_strain_rate)),
    integer<Case>("fem.solver.field_output_every", Range::at_least(0), kEngine, "write fields every N steps (0: at the end of each stage only)", fem_solver(&fem::Solver::field_output_every)),
    quantity<Case>("fem.solver.failure_strain_rate", D::StrainRate, Range::positive(), kEngine, "axial creep rate at which a hold has run away (tertiary failure)", fem_solver(&fem::Solver::failure_strain_rate)),
    choice<Case>("fem.solver.time_integration", {"backward_euler", "trapezoidal"}, kEngine, "how the law integrates its flow, Kelvin and damage rates over a step: backward_euler (first order) or trapezoidal (second order, theta = 1/2; fem/LAW.md 3a)", fem_solver(&fem::Solver::time_integration)),
    quantity<Case>("fem.solver.checkpoint_interval", D::Time, Range::at_least(0), kEngine, "wall time between the FEM's checkpoints (a case that runs the FEM alone; 0: every Krylov restart point, 8 steps at most); also when the run stops", fem_solver(&fem::Solver::checkpoint_interval)),
    integer<Case>("output.snapshots", Range::at_least(0), kEngine, "DEM snapshots (balls, bonds, cracks) spread over the run; 0: none", field(&Case::dem, &dem::Config::output, &dem::Output::snapshot_count)),
  });
  return t;
}

const Table<Case> &material_table() {
  static const Table<Case> t("Material file (or inline `material:` mapping)", {
    text<Case>("name", kEngine, "material name (default: the material file's name)", field(&Case::material_name)),
    quantity<Case>("reference_ucs", D::Stress, Range::positive(), kRequired, "the strength that '0.7 UCS' in a protocol refers to", dem_material(&dem::Material::reference_ucs) + fem_material(&fem::Material::reference_ucs)),
    quantity<Case>("density", D::Density, Range::positive(), kEngine, "grain density of the balls", dem_material(&dem::Material::density)),
    quantity<Case>("dem.radius_min", D::Length, Range::positive(), kEngine, "smallest ball radius Rmin", dem_material(&dem::Material::radius_min)),
    number<Case>("dem.radius_ratio", Range::closed(1, 10), kEngine, "Rmax/Rmin (radii uniform in [Rmin, Rmax])", dem_material(&dem::Material::radius_ratio)),
    quantity<Case>("dem.contact_modulus", D::Stress, Range::positive(), kEngine, "E* of the linear contact: kn = A E*/L", dem_material(&dem::Material::contact_modulus)),
    number<Case>("dem.contact_kratio", Range::positive(), kEngine, "kappa* = kn/ks", dem_material(&dem::Material::contact_kratio)),
    number<Case>("dem.friction", Range::at_least(0), kEngine, "ball-ball Coulomb coefficient", dem_material(&dem::Material::friction)),
    number<Case>("dem.platen_friction", Range::at_least(0), kEngine, "ball-platen Coulomb coefficient", dem_material(&dem::Material::platen_friction)),
    number<Case>("dem.lateral_wall_friction", Range::at_least(0), kEngine, "ball-confining-wall Coulomb coefficient", dem_material(&dem::Material::lateral_wall_friction)),
    quantity<Case>("dem.bond_modulus", D::Stress, Range::positive(), kEngine, "parallel-bond modulus Ebar*: kbar_n = Ebar*/(R1+R2)", dem_material(&dem::Material::bond_modulus)),
    number<Case>("dem.bond_kratio", Range::positive(), kEngine, "kappabar* = kbar_n/kbar_s", dem_material(&dem::Material::bond_kratio)),
    number<Case>("dem.bond_radius_multiplier", Range::left_open(0, 1), kEngine, "lambdabar: Rbar = lambdabar min(R1, R2)", dem_material(&dem::Material::bond_radius_multiplier)),
    quantity<Case>("dem.bond_tensile_strength", D::Stress, Range::positive(), kEngine, "sigmabar_c", dem_material(&dem::Material::bond_tensile_strength)),
    quantity<Case>("dem.bond_shear_strength", D::Stress, Range::positive(), kEngine, "mean bond cohesion cbar: taubar_c = cbar - sigma tan(phibar) (= taubar_c when bond_friction_angle is 0)", dem_material(&dem::Material::bond_shear_strength)),
    quantity<Case>("dem.bond_tensile_strength_sd", D::Stress, Range::at_least(0), kEngine, "standard deviation of sigmabar_c over the bonds (each bond draws its own at installation, seeded by specimen.seed)", dem_material(&dem::Material::bond_tensile_strength_sd)),
    quantity<Case>("dem.bond_shear_strength_sd", D::Stress, Range::at_least(0), kEngine, "standard deviation of cbar over the bonds", dem_material(&dem::Material::bond_shear_strength_sd)),
    number<Case>("dem.bond_strength_truncation", Range::left_open(0, 10), kEngine, "strength draws beyond mean +- this many standard deviations are redrawn", dem_material(&dem::Material::bond_strength_truncation)),
    quantity<Case>("dem.bond_friction_angle", D::Angle, Range::right_open(0, 1.5707963267948966), kEngine, "phibar of the bond shear strength taubar_c = cbar - sigma tan(phibar), sigma = Fbn/Abar (tension positive) capped at sigmabar_c (PFC5 linearpbond)", dem_material(&dem::Material::bond_friction_angle)),
    quantity<Case>("psc.beta1", D::Velocity, Range::at_least(0), kEngine, "PSC rate constant beta1 of dD/dt = -beta1 exp(beta2 sigma/sigma_c)", dem_material(&dem::Material::psc_beta1)),
    number<Case>("psc.beta2", Range::at_least(0), kEngine, "PSC stress sensitivity beta2", dem_material(&dem::Material::psc_beta2)),
    quantity<Case>("psc.activation_stress", D::Stress, Range::at_least(0), kEngine, "sigma_a: no corrosion below it", dem_material(&dem::Material::psc_activation_stress)),
    quantity<Case>("fem.youngs_modulus", D::Stress, Range::closed(1e6, 1e13), kEngine, "Young's modulus", fem_material(&fem::Material::youngs_modulus)),
    number<Case>("fem.poisson_ratio", Range::open(-1, 0.5), kEngine, "Poisson's ratio", fem_material(&fem::Material::poisson_ratio)),
    choice<Case>("fem.stress_law", {"exponential", "power"}, kEngine, "stress dependence of the secondary creep rate", fem_material(&fem::Material::stress_law)),
    quantity<Case>("fem.creep_rate", D::StrainRate, Range::at_least(0), kEngine, "secondary creep rate constant", fem_material(&fem::Material::creep_rate)),
    number<Case>("fem.stress_sensitivity", Range::closed(0, 200), kEngine, "exponential law: rate ~ exp(sensitivity (s - threshold)/UCS)", fem_material(&fem::Material::stress_sensitivity)),
    number<Case>("fem.creep_exponent", Range::closed(1, 100), kEngine, "power law: rate ~ ((s - threshold)/UCS)^exponent", fem_material(&fem::Material::creep_exponent)),
    quantity<Case>("fem.creep_threshold", D::Stress, Range::at_least(0), kEngine, "no creep below this equivalent stress", fem_material(&fem::Material::creep_threshold)),
    number<Case>("fem.pressure_sensitivity", Range::right_open(0, 3), kEngine, "Drucker-Prager pressure factor (confinement slows creep)", fem_material(&fem::Material::pressure_sensitivity)),
    number<Case>("fem.dilatancy", Range::open(-1.5, 3), kEngine, "plastic potential slope: volumetric/deviatoric flow ratio", fem_material(&fem::Material::dilatancy)),
    quantity<Case>("fem.primary_modulus", D::Stress, Range::positive(), kEngine, "Kelvin element modulus (primary creep)", fem_material(&fem::Material::primary_modulus)),
    quantity<Case>("fem.primary_viscosity", D::Viscosity, Range::positive(), kEngine, "Kelvin element viscosity (primary creep)", fem_material(&fem::Material::primary_viscosity)),
    choice<Case>("fem.damage_law", {"power", "exponential"}, kEngine, "stress dependence of the damage drive: damage_rate x^exponent or damage_rate (exp(exponent x) - 1)", fem_material(&fem::Material::damage_law)),
    quantity<Case>("fem.damage_rate", D::StrainRate, Range::at_least(0), kEngine, "Kachanov-Rabotnov damage rate constant", fem_material(&fem::Material::damage_rate)),
    number<Case>("fem.damage_exponent", Range::closed(1, 100), kEngine, "damage stress exponent", fem_material(&fem::Material::damage_exponent)),
    number<Case>("fem.damage_power", Range::closed(0, 100), kEngine, "damage acceleration power on 1/(1-D)", fem_material(&fem::Material::damage_power)),
    number<Case>("fem.critical_damage", Range::open(0, 1), kEngine, "damage at which a point has failed", fem_material(&fem::Material::critical_damage)),
    boolean<Case>("fem.damage_enabled", kEngine, "switch the damage law on or off", fem_material(&fem::Material::damage_enabled)),
    quantity<Case>("fem.nonlocal_length", D::Length, Range::at_least(0), kEngine, "material length of the damage drive's gradient smoothing (0: local)", fem_material(&fem::Material::nonlocal_length)),
    section<Case>("calibration", "mapping", kNone, "record written by `rockcreep calibrate` (targets, reached values, seeds); not read by the engines"),
    section<Case>("fem_fit", "mapping", kNone, "record written by `rockcreep fit-fem` (runs, residuals, uncertainty, predictions); not read by the engines"),
  });
  return t;
}

Key<StageSpec> stage_name() { return text<StageSpec>("name", kEngine, "stage name (default: <kind>_<index>)", stage(&protocol::Stage::name)); }

const Table<StageSpec> &confine_table() {
  static const Table<StageSpec> t("`- confine:` isotropic confinement; the pressure persists into later stages", {
    quantity<StageSpec>("pressure", D::Stress, Range::at_least(0), kRequired, "confining pressure (lateral wall, and platens while confining)", stage(&protocol::Stage::confining_pressure)),
    stage_name(),
  });
  return t;
}

const Table<StageSpec> &ramp_strain_table() {
  static const Table<StageSpec> t("`- ramp:` strain-controlled (platens close at a constant rate)", {
    quantity<StageSpec>("axial_strain_rate", D::StrainRate, Range::left_open(0, 10), kRequired, "axial strain rate of the platens", stage(&protocol::Stage::axial_strain_rate)),
    number<StageSpec>("post_peak_fraction", Range::open(0, 1), "0.7", "stop when the stress falls below this fraction of the peak", stage(&protocol::Stage::post_peak_fraction)),
    number<StageSpec>("max_axial_strain", Range::open(0, 0.5), "0.02", "stop at this axial strain anyway", stage(&protocol::Stage::max_axial_strain)),
    stage_name(),
  });
  return t;
}

const Table<StageSpec> &ramp_stress_table() {
  static const Table<StageSpec> t("`- ramp:` stress-controlled (servo platens ramp the axial stress)", {
    quantity<StageSpec>("axial_stress", D::StressOrUcs, Range::at_least(0), kRequired, "target axial stress sigma_1", stage(&protocol::Stage::target_axial_stress)),
    quantity<StageSpec>("rate", D::StressRate, Range::positive(), "1 MPa/s", "loading rate", stage(&protocol::Stage::stress_rate)),
    stage_name(),
  });
  return t;
}

const Table<StageSpec> &hold_duration_table() {
  static const Table<StageSpec> t("`- hold:` for a duration (creep at constant axial stress)", {
    quantity<StageSpec>("duration", D::Time, Range::positive(), kRequired, "creep time to hold", stage(&protocol::Stage::duration)),
    quantity<StageSpec>("axial_stress", D::StressOrUcs, Range::at_least(0), kNone, "stress to hold (default: the stress the previous stage ended at)", stage(&protocol::Stage::target_axial_stress)),
    stage_name(),
  });
  return t;
}

const Table<StageSpec> &hold_until_table() {
  static const Table<StageSpec> t("`- hold:` until failure (creep at constant axial stress)", {
    choice<StageSpec>("until", {"failure"}, kRequired, "hold until the specimen fails", until_binding()),
    quantity<StageSpec>("max_duration", D::Time, Range::positive(), kNone, "creep time limit (default: none)", stage(&protocol::Stage::duration)),
    quantity<StageSpec>("axial_stress", D::StressOrUcs, Range::at_least(0), kNone, "stress to hold (default: the stress the previous stage ended at)", stage(&protocol::Stage::target_axial_stress)),
    stage_name(),
  });
  return t;
}

const Table<StageSpec> &unload_table() {
  static const Table<StageSpec> t("`- unload:` servo platens ramp the axial stress down", {
    quantity<StageSpec>("axial_stress", D::StressOrUcs, Range::at_least(0), kRequired, "target axial stress sigma_1", stage(&protocol::Stage::target_axial_stress)),
    quantity<StageSpec>("rate", D::StressRate, Range::positive(), "1 MPa/s", "unloading rate", stage(&protocol::Stage::stress_rate)),
    stage_name(),
  });
  return t;
}
// clang-format on

const Table<StageSpec> &stage_table(StageType t) {
  switch (t) {
    case StageType::Confine:
      return confine_table();
    case StageType::RampStrain:
      return ramp_strain_table();
    case StageType::RampStress:
      return ramp_stress_table();
    case StageType::HoldDuration:
      return hold_duration_table();
    case StageType::HoldUntilFailure:
      return hold_until_table();
    case StageType::Unload:
      return unload_table();
  }
  return confine_table();
}

protocol::StageKind stage_kind(StageType t) {
  switch (t) {
    case StageType::Confine:
      return protocol::StageKind::Confine;
    case StageType::RampStrain:
      return protocol::StageKind::LoadStrain;
    case StageType::RampStress:
      return protocol::StageKind::LoadStress;
    case StageType::HoldDuration:
    case StageType::HoldUntilFailure:
      return protocol::StageKind::Hold;
    case StageType::Unload:
      return protocol::StageKind::Unload;
  }
  return protocol::StageKind::Hold;
}

// ---- Reading -------------------------------------------------------------------------------------

// Input files are UTF-8 text: a NUL byte, or bytes that are not UTF-8 (overlong forms, surrogates and
// code points above U+10FFFF included), are refused with their line and column before YAML reads the
// text (yaml-cpp passes such bytes through into names and cuts a string at a NUL).
void check_text_bytes(const std::string &text, const std::string &file) {
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    auto refuse = [&](const std::string &what) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      throw CaseError(file, line, "(bytes)",
                      "column " + std::to_string(i - line_start + 1) + ": " + what + " (byte " + hex +
                          "); the file must be UTF-8 text");
    };
    if (c == '\n') {
      ++line;
      line_start = ++i;
      continue;
    }
    if (c == 0) refuse("a NUL byte");
    if (c < 0x80) {
      ++i;
      continue;
    }
    int n = 0;
    std::uint32_t cp = 0, least = 0;
    if ((c & 0xE0) == 0xC0) {
      n = 1, cp = c & 0x1F, least = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2, cp = c & 0x0F, least = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3, cp = c & 0x07, least = 0x10000;
    } else {
      refuse("not UTF-8");
    }
    for (int k = 1; k <= n; ++k) {
      if (i + k >= text.size() || (static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80)
        refuse("an incomplete UTF-8 sequence");
      cp = (cp << 6) | (static_cast<unsigned char>(text[i + k]) & 0x3F);
    }
    if (cp < least) refuse("an overlong UTF-8 sequence");
    if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) refuse("not a Unicode character");
    i += n + 1;
  }
}

YAML::Node load_yaml(const std::string &text, const std::string &file) {
  check_text_bytes(text, file);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception &e) {
    throw CaseError(file, e.mark.line >= 0 ? e.mark.line + 1 : 1, "(syntax)", "malformed YAML: " + e.msg);
  }
}

std::string read_text(const std::filesystem::path &path, const std::string &file, int line,
                      const std::string &key, const std::string &what) {
  // Not a FIFO or a device: opening one could block, or read without end.
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(st) && !std::filesystem::is_regular_file(st) &&
      !std::filesystem::is_directory(st))
    throw CaseError(file, line, key, what + " '" + path.string() + "' is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path)) {
    throw CaseError(file, line, key, "cannot read " + what + " '" + path.string() + "'");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The line of `key` in mapping `root`, or the mapping's own line when it has no such key. (An empty
// value's node is marked at the token after it, on the next line.)
int key_line(const YAML::Node &root, const std::string &key) {
  if (root.IsMap()) {
    for (auto it = root.begin(); it != root.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key) return line_of(it->first);
  }
  return line_of(root);
}

void read_material(const YAML::Node &node, const ReadContext &case_ctx, int key_line, Case &c) {
  ReadContext ctx = case_ctx;
  ctx.prefix = "material";
  YAML::Node material = node;
  if (node.IsScalar()) {
    std::filesystem::path p(node.Scalar());
    if (p.is_relative() && !case_ctx.base_dir.empty()) p = std::filesystem::path(case_ctx.base_dir) / p;
    p = p.lexically_normal();
    const std::string text = read_text(p, case_ctx.file, line_of(node), "material", "material file");
    ctx.file = p.string();
    ctx.base_dir = p.parent_path().string();
    material = load_yaml(text, ctx.file);
    c.material_file = p;
    c.material_name = p.stem().string();
    c.places["material"] = {case_ctx.file, line_of(node)};
    if (material.IsNull()) throw CaseError(ctx.file, 1, "material", "the material file is empty");
  } else if (!node.IsMap()) {
    throw CaseError(case_ctx.file, node.IsNull() ? key_line : line_of(node), "material",
                    "expected a mapping of material keys or the path of a material file");
  }
  material_table().read(material, ctx, c);
}

void read_protocol(const YAML::Node &node, const ReadContext &case_ctx, int key_line, Case &c) {
  const std::string &file = case_ctx.file;
  if (!node.IsSequence() || node.size() == 0) {
    throw CaseError(file, node.IsNull() ? key_line : line_of(node), "protocol",
                    "expected a non-empty list of stages, e.g. '- ramp: {axial_strain_rate: 0.05 1/s}'");
  }
  const std::vector<std::string> kinds = {"confine", "ramp", "hold", "unload"};
  std::vector<protocol::Stage> stages;
  std::vector<YAML::Node> bodies;  // each stage's mapping, for the lines of protocol errors
  std::vector<int> lines;          // each stage's line
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node item = node[i];
    const std::string where = "protocol[" + std::to_string(i) + "]";
    if (!item.IsMap() || item.size() != 1) {
      throw CaseError(
          file, line_of(item), where,
          "each stage is a one-key mapping: confine, ramp, hold or unload, e.g. '- hold: {duration: 4 h}'");
    }
    const YAML::Node key = item.begin()->first;
    const YAML::Node body = item.begin()->second;
    const std::string kind = key.Scalar();
    const std::string prefix = where + "." + kind;
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
      const std::string near = nearest(kind, kinds);
      throw CaseError(file, line_of(key), prefix,
                      "unknown stage '" + kind + "'" +
                          (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                          "; one of: confine, ramp, hold, unload");
    }
    if (!body.IsNull() && !body.IsMap()) {
      throw CaseError(file, line_of(body), prefix, "expected a mapping of stage keys");
    }
    auto has = [&](const char *k) { return body.IsMap() && body[k].IsDefined(); };
    auto conflict = [&](const char *a, const char *b, const std::string &why) {
      if (has(a) && has(b)) throw CaseError(file, line_of(body[b]), prefix + "." + b, why);
    };

    StageSpec s;
    if (kind == "confine") {
      s.type = StageType::Confine;
    } else if (kind == "ramp") {
      s.type = has("axial_stress") ? StageType::RampStress : StageType::RampStrain;
      for (const char *k : {"axial_strain_rate", "post_peak_fraction", "max_axial_strain"}) {
        conflict("axial_stress", k,
                 "a ramp is strain-controlled (axial_strain_rate, post_peak_fraction, max_axial_strain) or "
                 "stress-controlled (axial_stress, rate), not both");
      }
    } else if (kind == "hold") {
      s.type = has("until") ? StageType::HoldUntilFailure : StageType::HoldDuration;
      conflict("until", "duration", "give either duration, or until: failure with an optional max_duration");
    } else {
      s.type = StageType::Unload;
    }
    s.stage.kind = stage_kind(s.type);

    ReadContext ctx = case_ctx;
    ctx.prefix = prefix;
    stage_table(s.type).read(body, ctx, s);
    if (s.stage.name.empty()) s.stage.name = kind + "_" + std::to_string(i);
    c.stages.push_back(s);
    stages.push_back(s.stage);
    bodies.push_back(body);
    lines.push_back(body.IsMap() ? line_of(body) : line_of(key));
    c.places[prefix] = {file, line_of(key)};
  }
  // What each stage inherits from those before it (protocol/plan.h): the confining pressure persists, a
  // hold keeps the stress the stage before ended at.
  try {
    protocol::resolve_protocol(stages);
  } catch (const protocol::ProtocolError &e) {
    const std::size_t k = e.stage();
    const YAML::Node &body = bodies.at(k);
    const bool given = body.IsMap() && body[e.key()].IsDefined();
    const std::string where =
        "protocol[" + std::to_string(k) + "]." + yaml_name(c.stages.at(k).type) + "." + e.key();
    std::string what = e.what();
    if (given && e.key() == "axial_stress")
      what = format_quantity(stages[k].target_axial_stress, D::Stress) + " " + what;
    throw CaseError(file, given ? line_of(body[e.key()]) : lines.at(k), where, what);
  }
  for (std::size_t k = 0; k < stages.size(); ++k) c.stages[k].stage = stages[k];
  c.dem.protocol = stages;
  c.fem.protocol = stages;
}

}  // namespace

Case parse_case(const std::string &yaml, const std::filesystem::path &file) {
  return parse_case_node(load_yaml(yaml, file.string()), file);
}

Case parse_case_node(const YAML::Node &root, const std::filesystem::path &file) {
  const std::string file_name = file.string();
  if (root.IsNull()) {
    throw CaseError(file_name, 1, "(document)",
                    "the case file is empty; expected keys name, specimen, material, protocol, ...");
  }
  Case c;
  c.file = file;
  c.name = file.stem().string();
  ReadContext ctx;
  ctx.file = file_name;
  ctx.base_dir = file.parent_path().string();
  ctx.notes = &c.notes;
  ctx.places = &c.places;
  case_table().read(root, ctx, c);
  // Keep the FEM mesh on the specimen even when the keys take their defaults.
  c.fem.mesh.diameter = c.dem.specimen.diameter;
  c.fem.mesh.height = c.dem.specimen.height;

  const YAML::Node material = root["material"];
  read_material(material, ctx, key_line(root, "material"), c);
  ctx.reference_ucs = c.ucs > 0 ? c.ucs : c.dem.material.reference_ucs;
  read_protocol(root["protocol"], ctx, key_line(root, "protocol"), c);
  return c;
}

Case load_case(const std::filesystem::path &file) {
  const std::string text = read_text(file, file.string(), 1, "(file)", "case file");
  return parse_case(text, file);
}

std::string resolved_yaml(const Case &c) {
  YAML::Emitter out;
  out << YAML::Comment("resolved by rockcreep: every default filled in, SI units");
  out << YAML::BeginMap;
  case_table().write(out, c, "", c.notes, [&](const std::string &key, YAML::Emitter &e) {
    if (key == "material") {
      if (!c.material_file.empty()) e << YAML::Comment("from " + c.material_file.string());
      e << YAML::BeginMap;
      material_table().write(e, c, "material", c.notes);
      e << YAML::EndMap;
    } else if (key == "protocol") {
      e << YAML::BeginSeq;
      for (std::size_t i = 0; i < c.stages.size(); ++i) {
        const StageSpec &s = c.stages[i];
        const std::string kind = yaml_name(s.type);
        e << YAML::BeginMap << YAML::Key << kind << YAML::Value << YAML::BeginMap;
        stage_table(s.type).write(e, s, "protocol[" + std::to_string(i) + "]." + kind, c.notes);
        e << YAML::EndMap << YAML::EndMap;
      }
      e << YAML::EndSeq;
    }
  });
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void print_case_keys(std::ostream &os) {
  os << "# rockcreep case keys\n\n"
        "Quantities take a unit (`50 mm`, `4 h`, `10 MPa`); stresses in a protocol may be a fraction of the "
        "material's reference_ucs (`0.7 UCS`). Everything is converted to SI once, when the case is "
        "read.\n\n";
  const Case defaults;
  print_key_docs(os, case_table().title(), case_table().docs(defaults));
  print_key_docs(os, material_table().title(), material_table().docs(defaults, "material"));
  const StageSpec stage_defaults;
  for (StageType t : {StageType::Confine, StageType::RampStrain, StageType::RampStress,
                      StageType::HoldDuration, StageType::HoldUntilFailure, StageType::Unload}) {
    print_key_docs(os, stage_table(t).title(), stage_table(t).docs(stage_defaults, yaml_name(t)));
  }
}

YAML::Node load_yaml_text(const std::string &text, const std::string &file) { return load_yaml(text, file); }

void read_case_material(const YAML::Node &node, const ReadContext &ctx, int key_line, Case &c) {
  read_material(node, ctx, key_line, c);
}

std::string read_input_file(const std::filesystem::path &path, const std::string &file, int line,
                            const std::string &key, const std::string &what) {
  return read_text(path, file, line, key, what);
}

std::vector<std::string> case_scalar_keys() {
  std::vector<std::string> out;
  for (const auto &k : case_table().keys())
    if (k.kind != ValueKind::Section || k.path == "material") out.push_back(k.path);
  for (const auto &k : material_table().keys())
    if (k.kind != ValueKind::Section) out.push_back("material." + k.path);
  return out;
}

const KeySpec *material_key(const std::string &path) {
  for (const auto &k : material_table().keys())
    if (k.path == path && k.kind == ValueKind::Quantity) return &k;
  return nullptr;
}

std::vector<std::string> material_number_keys() {
  std::vector<std::string> out;
  for (const auto &k : material_table().keys())
    if (k.kind == ValueKind::Quantity) out.push_back(k.path);
  return out;
}

namespace {
const Key<Case> &material_number_key(const std::string &path) {
  for (const auto &k : material_table().keys())
    if (k.path == path && k.kind == ValueKind::Quantity) return k;
  throw std::invalid_argument("'" + path + "' is not a number-valued material key");
}
}  // namespace

double material_value(const Case &c, const std::string &path) {
  const auto v = material_number_key(path).bind.get(c);
  return v ? v->number : 0.0;
}

void set_material_value(Case &c, const std::string &path, double value) {
  Value v;
  v.number = value;
  material_number_key(path).bind.set(c, v);
}

std::vector<NumberKey> number_keys() {
  std::vector<NumberKey> out;
  const auto numeric = [](const KeySpec &k) {
    return k.kind == ValueKind::Quantity || k.kind == ValueKind::Integer;
  };
  for (const auto &k : case_table().keys())
    if (numeric(k)) out.push_back({k.path, std::nullopt, &k});
  for (const auto &k : material_table().keys())
    if (numeric(k)) out.push_back({"material." + k.path, std::nullopt, &k});
  for (StageType t : {StageType::Confine, StageType::RampStrain, StageType::RampStress,
                      StageType::HoldDuration, StageType::HoldUntilFailure, StageType::Unload}) {
    for (const auto &k : stage_table(t).keys())
      if (numeric(k)) out.push_back({k.path, t, &k});
  }
  return out;
}

}  // namespace rockcreep::coupling
