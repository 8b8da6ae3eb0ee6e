// Configuration checks of the FEM engine: every field, its allowed range and unit in the message.
#include <cmath>
#include <sstream>
#include <string>

#include "fem/run.h"
#include "fem/structure.h"
#include "protocol/plan.h"

namespace rockcreep::fem {

namespace {

[[noreturn]] void fail(const std::string &key, double value, const std::string &allowed) {
  std::ostringstream s;
  s << "fem config: " << key << " = " << value << " is out of range (allowed: " << allowed << ")";
  throw ConfigError(s.str());
}

void require(bool ok, const std::string &key, double value, const std::string &allowed) {
  if (!ok || std::isnan(value)) fail(key, value, allowed);
}

void check_material(const Material &m) {
  require(m.youngs_modulus > 0 && std::isfinite(m.youngs_modulus), "material.youngs_modulus",
          m.youngs_modulus, "> 0 Pa");
  require(m.poisson_ratio > -1 && m.poisson_ratio < 0.5, "material.poisson_ratio", m.poisson_ratio,
          "(-1, 0.5)");
  require(m.reference_ucs > 0 && std::isfinite(m.reference_ucs), "material.reference_ucs", m.reference_ucs,
          "> 0 Pa");
  require(m.creep_rate >= 0 && std::isfinite(m.creep_rate), "material.creep_rate", m.creep_rate, ">= 0 1/s");
  require(m.stress_sensitivity >= 0 && m.stress_sensitivity <= 200, "material.stress_sensitivity",
          m.stress_sensitivity, "[0, 200]");
  require(m.creep_exponent >= 1 && m.creep_exponent <= 100, "material.creep_exponent", m.creep_exponent,
          "[1, 100]");
  require(m.creep_threshold >= 0 && std::isfinite(m.creep_threshold), "material.creep_threshold",
          m.creep_threshold, ">= 0 Pa");
  require(m.pressure_sensitivity >= 0 && m.pressure_sensitivity < 3, "material.pressure_sensitivity",
          m.pressure_sensitivity, "[0, 3)");
  require(m.dilatancy > -1.5 && m.dilatancy < 3, "material.dilatancy", m.dilatancy, "(-1.5, 3)");
  require(m.primary_modulus > 0, "material.primary_modulus", m.primary_modulus, "> 0 Pa");
  require(m.primary_viscosity > 0, "material.primary_viscosity", m.primary_viscosity,
          "> 0 Pa s (infinity switches primary creep off)");
  require(m.damage_rate >= 0 && std::isfinite(m.damage_rate), "material.damage_rate", m.damage_rate,
          ">= 0 1/s");
  require(m.damage_exponent >= 1 && m.damage_exponent <= 100, "material.damage_exponent", m.damage_exponent,
          "[1, 100]");
  require(m.damage_power >= 0 && m.damage_power <= 100, "material.damage_power", m.damage_power, "[0, 100]");
  require(m.critical_damage > 0 && m.critical_damage < 1, "material.critical_damage", m.critical_damage,
          "(0, 1)");
  require(m.nonlocal_length >= 0 && std::isfinite(m.nonlocal_length), "material.nonlocal_length",
          m.nonlocal_length, ">= 0 m");
}

void check_mesh(const Mesh &m) {
  require(m.diameter > 0 && std::isfinite(m.diameter), "mesh.diameter", m.diameter, "> 0 m");
  require(m.height > 0 && std::isfinite(m.height), "mesh.height", m.height, "> 0 m");
  if (m.shape == SectionShape::Round)
    require(m.refinements >= 1 && m.refinements <= 6, "mesh.refinements", m.refinements,
            "[1, 6] (the frictionless-end pins need the axis vertex of a refined mesh)");
  else
    require(m.refinements >= 0 && m.refinements <= 6, "mesh.refinements", m.refinements, "[0, 6]");
  require(m.degree == 1 || m.degree == 2, "mesh.degree", m.degree, "1 or 2");
  require(m.axial_subdivisions >= 1 && m.axial_subdivisions <= 64, "mesh.axial_subdivisions",
          m.axial_subdivisions, "[1, 64]");
  require(m.lateral_subdivisions == 0 || (m.lateral_subdivisions >= 2 && m.lateral_subdivisions <= 64 &&
                                          m.lateral_subdivisions % 2 == 0),
          "mesh.lateral_subdivisions", m.lateral_subdivisions, "0 (automatic) or even in [2, 64]");
  require(m.platen_friction >= 0 && m.platen_friction <= 10, "mesh.platen_friction", m.platen_friction,
          "[0, 10]");
}

void check_solver(const Solver &s) {
  require(s.initial_timestep > 0 && std::isfinite(s.initial_timestep), "solver.initial_timestep",
          s.initial_timestep, "> 0 s");
  require(s.max_timestep >= s.initial_timestep, "solver.max_timestep", s.max_timestep,
          ">= solver.initial_timestep");
  require(s.min_timestep > 0 && s.min_timestep <= s.initial_timestep, "solver.min_timestep", s.min_timestep,
          "(0, solver.initial_timestep]");
  require(s.max_inelastic_increment > 0, "solver.max_inelastic_increment", s.max_inelastic_increment, "> 0");
  require(s.max_damage_increment > 0 && s.max_damage_increment < 1, "solver.max_damage_increment",
          s.max_damage_increment, "(0, 1)");
  require(s.newton_tolerance > 0 && s.newton_tolerance < 1, "solver.newton_tolerance", s.newton_tolerance,
          "(0, 1)");
  require(s.max_newton_iterations >= 1 && s.max_newton_iterations <= 1000, "solver.max_newton_iterations",
          s.max_newton_iterations, "[1, 1000]");
  require(s.max_time > 0, "solver.max_time", s.max_time, "> 0 s");
  require(s.min_steps_per_ramp >= 1 && s.min_steps_per_ramp <= 100000, "solver.min_steps_per_ramp",
          s.min_steps_per_ramp, "[1, 100000]");
  require(s.linear_tolerance > 0 && s.linear_tolerance < 1, "solver.linear_tolerance", s.linear_tolerance,
          "(0, 1)");
  require(s.stable_strain_rate >= 0, "solver.stable_strain_rate", s.stable_strain_rate, ">= 0 1/s");
  require(s.failure_strain_rate > 0, "solver.failure_strain_rate", s.failure_strain_rate, "> 0 1/s");
  require(s.field_output_every >= 0, "solver.field_output_every", s.field_output_every, ">= 0");
  require(s.checkpoint_interval >= 0, "solver.checkpoint_interval", s.checkpoint_interval, ">= 0 s");
}

void check_fem_stage(const Stage &st, std::size_t i) {
  try {
    protocol::check_stage(st, i);
  } catch (const protocol::ProtocolError &e) {
    throw ConfigError(std::string("fem config: ") + e.what());
  }
}

}  // namespace

void validate(const Config &config) {
  check_material(config.material);
  check_mesh(config.mesh);
  check_solver(config.solver);
  require(config.damage_threshold > 0 && config.damage_threshold <= 1, "damage_threshold",
          config.damage_threshold, "(0, 1]");
  if (config.protocol.empty())
    throw ConfigError("fem config: protocol is empty (allowed: at least one stage)");
  for (std::size_t i = 0; i < config.protocol.size(); ++i) check_fem_stage(config.protocol[i], i);
}

const char *to_string(StructureStageKind k) {
  switch (k) {
    case StructureStageKind::Excavate:
      return "excavate";
    case StructureStageKind::Hold:
      return "hold";
    case StructureStageKind::Support:
      return "support";
  }
  return "?";
}

namespace {

// The log-polar opening's mesh, in-situ stress, damage threshold and wall points.
void check_opening(const StructureConfig &config) {
  const OpeningMesh &m = config.mesh;
  const StressTensor &t = config.in_situ;
  require(m.radius > 0 && std::isfinite(m.radius), "mesh.radius", m.radius, "> 0 m");
  require(
      m.outer_radius >= 10 * m.radius && m.outer_radius <= 1000 * m.radius && std::isfinite(m.outer_radius),
      "mesh.outer_radius", m.outer_radius, "[10, 1000] x mesh.radius");
  require(m.circumferential_cells >= 8 && m.circumferential_cells <= 1024 && m.circumferential_cells % 4 == 0,
          "mesh.circumferential_cells", m.circumferential_cells, "a multiple of 4 in [8, 1024]");
  require(m.refinements >= 0 && m.refinements <= 6, "mesh.refinements", m.refinements, "[0, 6]");
  require(m.degree == 1 || m.degree == 2, "mesh.degree", m.degree, "1 or 2");
  require(m.slice_thickness >= 0 && m.slice_thickness <= 100 * m.outer_radius, "mesh.slice_thickness",
          m.slice_thickness, "0 (a 2D section) or a thickness up to 100 x mesh.outer_radius");
  require(m.slice_cells >= 1 && m.slice_cells <= 1000, "mesh.slice_cells", m.slice_cells, "[1, 1000]");
  if (m.slice_thickness > 0 && (t.xz != 0 || t.yz != 0))
    throw ConfigError(
        "fem config: in_situ: a slice holds u_z = 0 on its faces and cannot carry the antiplane shears "
        "xz, yz of an opening oblique to the principal stresses; use the 2D section (slice_thickness 0)");
  for (const double x : {t.xx, t.yy, t.zz, t.xy, t.xz, t.yz})
    require(std::isfinite(x) && std::abs(x) < 1e12, "in_situ", x, "finite stresses below 1e12 Pa");
  require(config.damage_threshold > 0 && config.damage_threshold <= config.material.critical_damage,
          "damage_threshold", config.damage_threshold, "(0, material.critical_damage]");
  const double step = 2 * M_PI / m.circumferential_cells;
  for (const WallPoint &p : config.wall_points) {
    const double k = p.angle / step;
    require(std::isfinite(p.angle) && std::abs(k - std::round(k)) < 1e-6, "wall_points." + p.name, p.angle,
            "an angle on a mesh vertex: a multiple of 360/circumferential_cells degrees, in rad");
  }
}

}  // namespace

void validate(const StructureConfig &config) {
  check_material(config.material);
  check_solver(config.solver);
  const OpeningMesh &m = config.mesh;
  const StressTensor &t = config.in_situ;
  if (!config.file_mesh.file.empty()) {
    require(m.refinements >= 0 && m.refinements <= 6, "mesh.refinements", m.refinements, "[0, 6]");
    require(m.degree == 1 || m.degree == 2, "mesh.degree", m.degree, "1 or 2");
    for (const double x : {t.xx, t.yy, t.zz, t.xy, t.xz, t.yz})
      require(std::isfinite(x) && std::abs(x) < 1e12, "in_situ", x, "finite stresses below 1e12 Pa");
    require(config.damage_threshold > 0 && config.damage_threshold <= config.material.critical_damage,
            "damage_threshold", config.damage_threshold, "(0, material.critical_damage]");
    for (const MonitoredPoint &p : config.file_mesh.points)
      require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z), "file_mesh.points." + p.name,
              p.x, "finite coordinates, m");
    try {
      check_mesh_file(config);
    } catch (const MeshError &e) {
      throw ConfigError("fem config: " + e.key + ": " + e.message);
    }
  } else {
    check_opening(config);
  }
  for (const double t : config.field_times) require(t >= 0 && std::isfinite(t), "field_times", t, ">= 0 s");
  if (config.protocol.empty())
    throw ConfigError("fem config: protocol is empty (allowed: at least one stage)");
  bool excavated = false;
  for (std::size_t i = 0; i < config.protocol.size(); ++i) {
    const StructureStage &st = config.protocol[i];
    const std::string key = "protocol[" + std::to_string(i) + "]";
    require(st.duration > 0 && std::isfinite(st.duration), key + ".duration", st.duration, "> 0 s, finite");
    require(st.support_pressure >= 0 && std::isfinite(st.support_pressure), key + ".support_pressure",
            st.support_pressure, ">= 0 Pa");
    if (st.kind == StructureStageKind::Excavate && excavated)
      throw ConfigError("fem config: " + key + ": the opening is excavated once (a second excavate stage)");
    if (st.kind == StructureStageKind::Support && !excavated)
      throw ConfigError("fem config: " + key +
                        ": support comes after the excavation (an excavate stage first)");
    excavated = excavated || st.kind == StructureStageKind::Excavate;
  }
}

}  // namespace rockcreep::fem
