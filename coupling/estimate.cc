#include "coupling/estimate.h"

#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "coupling/case.h"
#include "coupling/json.h"
#include "coupling/report.h"
#include "coupling/run_folder.h"
#include "coupling/runner.h"
#include "coupling/schema.h"
#include "io/atomic_file.h"

#ifdef ROCKCREEP_HAVE_FEM
#include "fem/run.h"
#endif

namespace rockcreep::coupling {

namespace fs = std::filesystem;
using D = Dimension;

namespace {

template <class F>
Binding<Estimate> mesh_field(F fem::OpeningMesh::*m) {
  return field(&Estimate::config, &fem::StructureConfig::mesh, m);
}
template <class F>
Binding<Estimate> solver_field(F fem::Solver::*m) {
  return field(&Estimate::config, &fem::StructureConfig::solver, m);
}

// clang-format off
const Table<Estimate> &estimate_table() {
  static const Table<Estimate> t("Structure case (a case file with `structure:`)", joined<Estimate>({
    text<Estimate>("name", kEngine, "case name (default: the file's name without extension)", field(&Estimate::name)),
    choice<Estimate>("engine", {"fem"}, "fem", "structures run on the FEM", Binding<Estimate>{[](Estimate &, const Value &) {}, [](const Estimate &) -> std::optional<Value> { Value v; v.text = "fem"; return v; }}),
    choice<Estimate>("structure.type", {"opening", "mesh"}, kRequired, "opening: a circular tunnel, shaft or borehole in generalised plane strain; mesh: any opening, meshed in gmsh (structure.mesh.file)", field(&Estimate::type)),
    quantity<Estimate>("structure.radius", D::Length, Range::positive(), kNone, "type opening (required there): radius of the opening", mesh_field(&fem::OpeningMesh::radius)),
    file_path<Estimate>("structure.mesh.file", kNone, "type mesh (required there): a gmsh .msh file (ASCII, format 1, 2 or 4; relative to the case file) of conforming linear quadrilaterals (a 2D section in x, y, run in generalised plane strain) or hexahedra (a 3D model); its physical ids are the boundary ids", field(&Estimate::config, &fem::StructureConfig::file_mesh, &fem::FileMesh::file)),
    section<Estimate>("structure.boundaries.excavation", "a list of gmsh physical ids", kNone, "type mesh: the opening's wall (traction released over the excavation, then the support pressure); at least one"),
    section<Estimate>("structure.boundaries.far_field", "a list of gmsh physical ids", kNone, "type mesh: boundaries loaded by the in-situ traction sigma0 n"),
    section<Estimate>("structure.boundaries.fixed", "a list of gmsh physical ids", kNone, "type mesh: boundaries held (u = 0)"),
    section<Estimate>("structure.boundaries.roller", "a list of gmsh physical ids", kNone, "type mesh: planes normal to x, y or z held normally (u . n = 0; symmetry planes); every boundary id of the mesh has one role, and fixed and roller boundaries must hold the rigid-body modes (a 2D mesh symmetric about the origin may have tractions only)"),
    section<Estimate>("structure.points", "a list of {name, at: [x, y]} ([x, y, z] in 3D; m)", kNone, "type mesh: monitored points, each on a vertex of the excavation boundary (within 1% of the cells there): their displacement and convergence (along the wall's normal, towards the opening)"),
    number<Estimate>("structure.domain", Range::closed(10, 1000), "20", "type opening: radius of the modelled disc, in opening radii (its far-field error falls as its inverse square)", field(&Estimate::domain)),
    choice<Estimate>("structure.axis", {"horizontal", "vertical"}, "horizontal", "horizontal: a tunnel (section x across, y up, z along it); vertical: a shaft or borehole (x, y horizontal)", field(&Estimate::axis)),
    quantity<Estimate>("structure.azimuth", D::Angle, Range::closed(-6.283185307179586, 6.283185307179586), "0 deg", "horizontal: angle from sigma_H to the tunnel axis; vertical: from sigma_H to the section's x axis", field(&Estimate::azimuth)),
    integer<Estimate>("structure.mesh.circumferential_cells", Range::closed(8, 1024), "32", "type opening: cells around the opening before refinement (a multiple of 4; the rings follow, cells about square)", mesh_field(&fem::OpeningMesh::circumferential_cells)),
    integer<Estimate>("structure.mesh.refinements", Range::closed(0, 6), "0", "global refinements (type mesh: of the file's cells, which stay straight-sided)", mesh_field(&fem::OpeningMesh::refinements)),
    integer<Estimate>("structure.mesh.degree", Range::closed(1, 2), "2", "finite-element degree", mesh_field(&fem::OpeningMesh::degree)),
    boolean<Estimate>("structure.stop_at_spalling", "false", "end the run at the spalling onset (a point of the wall's ring of cells at critical damage)", field(&Estimate::config, &fem::StructureConfig::stop_at_spalling)),
    quantity<Estimate>("structure.slice.thickness", D::Length, Range::at_least(0), "0 m", "type opening, > 0: a 3D slice of the opening this thick along its axis (plane strain: u_z = 0 on both faces; no antiplane shear); 0: the 2D section", mesh_field(&fem::OpeningMesh::slice_thickness)),
    integer<Estimate>("structure.slice.cells", Range::closed(1, 1000), "1", "type opening: cells across the slice before refinement", mesh_field(&fem::OpeningMesh::slice_cells)),
    number<Estimate>("structure.damage_threshold", Range::left_open(0, 1), "0.3", "damage above which a point counts in the damaged zone", field(&Estimate::config, &fem::StructureConfig::damage_threshold)),
    quantity<Estimate>("in_situ.sigma_v", D::Stress, Range::closed(0, 1e10), kRequired, "vertical in-situ stress (compression positive)", field(&Estimate::sigma_v)),
    quantity<Estimate>("in_situ.sigma_H", D::Stress, Range::closed(0, 1e10), kRequired, "major horizontal in-situ stress", field(&Estimate::sigma_H)),
    quantity<Estimate>("in_situ.sigma_h", D::Stress, Range::closed(0, 1e10), kRequired, "minor horizontal in-situ stress", field(&Estimate::sigma_h)),
    section<Estimate>("material", "a mapping of material keys, or the path of a material file", kRequired, "the material; its `fem:` keys are the law (a fitted one: `rockcreep fit-fem`)"),
    section<Estimate>("protocol", "a list of stages", kRequired, "excavate, hold and support stages, in order"),
    section<Estimate>("output.fields_at", "a list of times", kNone, "times from the start of the excavation at which fields are written (and at the end)"),
    section<Estimate>("output.report_times", "a list of times", "30 d, 1 yr, 10 yr", "times at which summary.json reports the convergence and the damaged depth (those the run reaches)"),
  }, structure_solver_keys<Estimate>([](auto m) { return solver_field(m); }, "excavate and support stages")));
  return t;
}

const Table<fem::StructureStage> &excavate_table() {
  static const Table<fem::StructureStage> t("`- excavate:` the wall's traction from the in-situ stress to the support pressure", {
    quantity<fem::StructureStage>("duration", D::Time, Range::positive(), "1 h", "time the excavation takes at this section", field(&fem::StructureStage::duration)),
    quantity<fem::StructureStage>("support_pressure", D::Stress, Range::closed(0, 1e10), "0 MPa", "pressure on the wall once excavated", field(&fem::StructureStage::support_pressure)),
    text<fem::StructureStage>("name", kEngine, "stage name (default: excavate_<index>)", field(&fem::StructureStage::name)),
  });
  return t;
}

const Table<fem::StructureStage> &hold_table() {
  static const Table<fem::StructureStage> t("`- hold:` keep the support pressure (creep)", {
    quantity<fem::StructureStage>("duration", D::Time, Range::positive(), kRequired, "how long", field(&fem::StructureStage::duration)),
    text<fem::StructureStage>("name", kEngine, "stage name (default: hold_<index>)", field(&fem::StructureStage::name)),
  });
  return t;
}

const Table<fem::StructureStage> &support_table() {
  static const Table<fem::StructureStage> t("`- support:` ramp the support pressure (a lining or bolts installed)", {
    quantity<fem::StructureStage>("pressure", D::Stress, Range::closed(0, 1e10), kRequired, "support pressure at the end of the stage", field(&fem::StructureStage::support_pressure)),
    quantity<fem::StructureStage>("duration", D::Time, Range::positive(), "1 h", "time the installation takes", field(&fem::StructureStage::duration)),
    text<fem::StructureStage>("name", kEngine, "stage name (default: support_<index>)", field(&fem::StructureStage::name)),
  });
  return t;
}
// clang-format on

}  // namespace

std::vector<double> read_time_list(const YAML::Node &node, const ReadContext &ctx, const std::string &key) {
  KeySpec spec;
  spec.path = key;
  spec.kind = ValueKind::Quantity;
  spec.dimension = D::Time;
  spec.range = Range::at_least(0);
  std::vector<double> out;
  if (node.IsScalar()) {
    // "30 d, 1 yr": a comma-separated list in one scalar (the documented default is written so).
    std::stringstream ss(node.Scalar());
    std::string item;
    while (std::getline(ss, item, ',')) {
      const YAML::Node one = YAML::Load(item);
      out.push_back(read_scalar(one, spec, ctx, key).number);
    }
    return out;
  }
  if (!node.IsSequence())
    throw CaseError(ctx.file, line_of(node), key, "expected a list of times, e.g. [30 d, 1 yr]");
  for (std::size_t i = 0; i < node.size(); ++i)
    out.push_back(read_scalar(node[i], spec, ctx, key + "[" + std::to_string(i) + "]").number);
  return out;
}

namespace {

void read_stages(const YAML::Node &node, const ReadContext &ctx, int key_line, Estimate &e) {
  if (!node.IsSequence() || node.size() == 0)
    throw CaseError(ctx.file, node.IsNull() ? key_line : line_of(node), "protocol",
                    "expected a non-empty list of stages, e.g. '- excavate: {duration: 1 d}'");
  const std::vector<std::string> kinds = {"excavate", "hold", "support"};
  bool excavated = false;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node item = node[i];
    const std::string where = "protocol[" + std::to_string(i) + "]";
    if (!item.IsMap() || item.size() != 1)
      throw CaseError(
          ctx.file, line_of(item), where,
          "each stage is a one-key mapping: excavate, hold or support, e.g. '- hold: {duration: 1 yr}'");
    const YAML::Node key = item.begin()->first, body = item.begin()->second;
    const std::string kind = key.Scalar();
    if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) {
      const std::string near = nearest(kind, kinds);
      throw CaseError(ctx.file, line_of(key), where + "." + kind,
                      "unknown stage '" + kind + "'" +
                          (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                          "; one of: excavate, hold, support");
    }
    if (!body.IsNull() && !body.IsMap())
      throw CaseError(ctx.file, line_of(body), where + "." + kind, "expected a mapping of stage keys");
    fem::StructureStage s;
    s.kind = kind == "excavate" ? fem::StructureStageKind::Excavate
             : kind == "hold"   ? fem::StructureStageKind::Hold
                                : fem::StructureStageKind::Support;
    ReadContext c = ctx;
    c.prefix = where + "." + kind;
    const auto &table = kind == "excavate" ? excavate_table()
                        : kind == "hold"   ? hold_table()
                                           : support_table();
    table.read(body, c, s);
    if (s.name.empty()) s.name = kind + "_" + std::to_string(i);
    const int line = body.IsMap() ? line_of(body) : line_of(key);
    if (s.kind == fem::StructureStageKind::Excavate && excavated)
      throw CaseError(ctx.file, line, c.prefix, "the opening is excavated once (a second excavate stage)");
    if (s.kind != fem::StructureStageKind::Excavate && !excavated)
      throw CaseError(ctx.file, line, c.prefix,
                      "the protocol starts with the excavation ('- excavate: {...}')");
    excavated = true;
    e.config.protocol.push_back(s);
  }
}

// type mesh: the boundary roles and the monitored points. `lines` gets the line of each fem key
// (fem::MeshError's) for the errors of the mesh checks.
void read_mesh_structure(const YAML::Node &st, const ReadContext &ctx, Estimate &e,
                         std::map<std::string, int> &lines) {
  fem::FileMesh &fm = e.config.file_mesh;
  const YAML::Node mesh = st["mesh"];
  if (!mesh.IsDefined() || !mesh.IsMap() || !mesh["file"].IsDefined())
    throw CaseError(ctx.file, line_of(mesh.IsDefined() ? mesh : st), "structure.mesh.file",
                    "required for type mesh: a gmsh .msh file (relative to the case file)");
  lines["file_mesh.file"] = line_of(mesh["file"]);
  std::error_code ec;
  if (!fs::is_regular_file(fm.file, ec))
    throw CaseError(ctx.file, line_of(mesh["file"]), "structure.mesh.file",
                    "'" + fm.file + "': no such file");
  for (const char *k : {"circumferential_cells"})
    if (mesh[k].IsDefined())
      throw CaseError(ctx.file, line_of(mesh[k]), std::string("structure.mesh.") + k,
                      "a key of type opening; type mesh takes its cells from structure.mesh.file");
  for (const char *k : {"radius", "domain", "slice"})
    if (st[k].IsDefined())
      throw CaseError(ctx.file, line_of(st[k]), std::string("structure.") + k,
                      "a key of type opening; type mesh takes its geometry from structure.mesh.file");

  const YAML::Node b = st["boundaries"];
  if (!b.IsDefined() || !b.IsMap())
    throw CaseError(ctx.file, line_of(b.IsDefined() ? b : st), "structure.boundaries",
                    "required for type mesh: a mapping of roles to gmsh physical ids, e.g. {excavation: [1], "
                    "far_field: [2], roller: [3, 4]}");
  lines["file_mesh.boundaries"] = line_of(b);
  const std::vector<std::string> roles = {"excavation", "far_field", "fixed", "roller"};
  KeySpec id_spec;
  id_spec.kind = ValueKind::Integer;
  id_spec.range = Range::closed(0, 2147483647);
  for (const auto &kv : b) {
    const std::string role = kv.first.Scalar(), key = "structure.boundaries." + role;
    const auto at = std::find(roles.begin(), roles.end(), role);
    if (at == roles.end()) {
      const std::string near = nearest(role, roles);
      throw CaseError(ctx.file, line_of(kv.first), key,
                      "unknown role '" + role + "'" +
                          (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                          "; one of: excavation, far_field, fixed, roller");
    }
    const fem::BoundaryRole r = static_cast<fem::BoundaryRole>(at - roles.begin());
    lines["file_mesh.boundaries." + role] = line_of(kv.second);
    std::vector<YAML::Node> items;
    if (kv.second.IsScalar()) {
      items.push_back(kv.second);
    } else if (kv.second.IsSequence()) {
      for (std::size_t i = 0; i < kv.second.size(); ++i) items.push_back(kv.second[i]);
    } else {
      throw CaseError(ctx.file, line_of(kv.second), key, "expected a list of gmsh physical ids, e.g. [1, 2]");
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
      const Value v = read_scalar(items[i], id_spec, ctx, key + "[" + std::to_string(i) + "]");
      fm.boundaries.emplace_back(static_cast<unsigned>(v.integer), r);
    }
  }

  const YAML::Node pts = st["points"];
  if (!pts.IsDefined()) return;
  if (!pts.IsSequence())
    throw CaseError(ctx.file, line_of(pts), "structure.points",
                    "expected a list of points, e.g. [{name: crown, at: [0, 2.5]}]");
  KeySpec length;
  length.kind = ValueKind::Quantity;
  length.dimension = D::Length;
  length.range = Range::any();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const YAML::Node p = pts[i];
    const std::string key = "structure.points[" + std::to_string(i) + "]";
    if (!p.IsMap() || !p["name"].IsDefined() || !p["name"].IsScalar() || !p["at"].IsDefined() ||
        !p["at"].IsSequence())
      throw CaseError(ctx.file, line_of(p), key, "expected {name: <name>, at: [x, y]} ([x, y, z] in 3D)");
    for (const auto &kv : p)
      if (kv.first.Scalar() != "name" && kv.first.Scalar() != "at")
        throw CaseError(ctx.file, line_of(kv.first), key + "." + kv.first.Scalar(),
                        "unknown key; a point has name and at");
    fem::MonitoredPoint mp;
    mp.name = p["name"].Scalar();
    bool plain = !mp.name.empty();
    for (const char c : mp.name) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    if (!plain)
      throw CaseError(ctx.file, line_of(p["name"]), key + ".name",
                      "'" + mp.name + "': a point's name is letters, digits and _ (it names columns)");
    for (const auto &other : fm.points)
      if (other.name == mp.name)
        throw CaseError(ctx.file, line_of(p["name"]), key + ".name",
                        "a second point named '" + mp.name + "'");
    const YAML::Node at = p["at"];
    if (at.size() != 2 && at.size() != 3)
      throw CaseError(ctx.file, line_of(at), key + ".at", "expected [x, y] or [x, y, z] (m)");
    double xyz[3] = {0, 0, 0};
    for (std::size_t k = 0; k < at.size(); ++k) {
      const std::string item = key + ".at[" + std::to_string(k) + "]";
      // A plain number is in the mesh file's units, metres; a length may carry its unit.
      char *end = nullptr;
      const std::string text = at[k].IsScalar() ? at[k].Scalar() : "";
      const double x = std::strtod(text.c_str(), &end);
      if (!text.empty() && end && *end == '\0' && std::isfinite(x))
        xyz[k] = x;
      else
        xyz[k] = read_scalar(at[k], length, ctx, item).number;
    }
    mp.x = xyz[0], mp.y = xyz[1], mp.z = xyz[2];
    fm.points.push_back(mp);
    lines["file_mesh.points." + mp.name] = line_of(at);
  }
}

}  // namespace

bool is_estimate_file(const fs::path &file) {
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    return root.IsMap() && root["structure"].IsDefined();
  } catch (const std::exception &) {
    return false;  // load_case reports what is wrong with it
  }
}

fem::StressTensor section_stress(const Estimate &e) {
  const double c = std::cos(e.azimuth), s = std::sin(e.azimuth);
  fem::StressTensor t;  // rock-mechanics signs first, negated below
  if (e.axis == "horizontal") {
    t.xx = e.sigma_H * s * s + e.sigma_h * c * c;
    t.zz = e.sigma_H * c * c + e.sigma_h * s * s;
    t.xz = (e.sigma_H - e.sigma_h) * s * c;
    t.yy = e.sigma_v;
  } else {
    t.xx = e.sigma_H * c * c + e.sigma_h * s * s;
    t.yy = e.sigma_H * s * s + e.sigma_h * c * c;
    t.xy = (e.sigma_H - e.sigma_h) * s * c;
    t.zz = e.sigma_v;
  }
  // cos(90 deg) is not 0 in floating point: what rounding leaves of a stress is no stress.
  const double scale = std::max({e.sigma_v, e.sigma_H, e.sigma_h});
  for (double *x : {&t.xx, &t.yy, &t.zz, &t.xy, &t.xz, &t.yz})
    if (std::abs(*x) < 1e-12 * scale) *x = 0;
  return {-t.xx, -t.yy, -t.zz, -t.xy, -t.xz, -t.yz};
}

Estimate parse_estimate(const std::string &yaml, const fs::path &file) {
  const YAML::Node root = load_yaml_text(yaml, file.string());
  Estimate e;
  e.file = file;
  e.text = yaml;
  e.name = file.stem().string();
  e.config.solver.max_timestep = 30 * 86400.0;
  ReadContext ctx;
  ctx.file = file.string();
  ctx.base_dir = file.parent_path().string();
  estimate_table().read(root, ctx, e);
  // The material, read as a case reads it.
  Case c;
  read_case_material(root["material"], ctx, line_of(root), c);
  e.config.material = c.fem.material;
  e.material_name = c.material_name;
  e.material_file = c.material_file;
  read_stages(root["protocol"], ctx, line_of(root), e);
  const YAML::Node output = root["output"];
  if (output.IsDefined() && output.IsMap() && output["fields_at"].IsDefined())
    e.config.field_times = read_time_list(output["fields_at"], ctx, "output.fields_at");
  e.report_times = output.IsDefined() && output.IsMap() && output["report_times"].IsDefined()
                       ? read_time_list(output["report_times"], ctx, "output.report_times")
                       : std::vector<double>{30 * 86400.0, 31557600.0, 10 * 31557600.0};
  const YAML::Node st = root["structure"];
  fem::OpeningMesh &mesh = e.config.mesh;
  e.config.in_situ = section_stress(e);
  if (e.config.damage_threshold > e.config.material.critical_damage)
    throw CaseError(ctx.file, line_of(st), "structure.damage_threshold",
                    "above the material's critical_damage");
  if (e.type == "mesh") {
    std::map<std::string, int> lines;
    read_mesh_structure(st, ctx, e, lines);
    e.config.wall_points.clear();
#ifdef ROCKCREEP_HAVE_FEM
    try {
      e.mesh_info = fem::check_mesh_file(e.config);
    } catch (const fem::MeshError &x) {
      std::string key = x.key;
      int line = line_of(st);
      for (const auto &[k, l] : lines)
        if (key == k) line = l;
      if (key.rfind("file_mesh.points.", 0) == 0) {
        const std::string name = key.substr(17);
        for (std::size_t i = 0; i < e.config.file_mesh.points.size(); ++i)
          if (e.config.file_mesh.points[i].name == name) key = "points[" + std::to_string(i) + "].at";
      } else if (key.rfind("file_mesh.", 0) == 0) {
        key = key.substr(10);
        if (key == "file") key = "mesh.file";
      }
      throw CaseError(ctx.file, line, "structure." + key, x.message);
    }
#endif
    return e;
  }
  for (const char *k : {"boundaries", "points"})
    if (st[k].IsDefined())
      throw CaseError(ctx.file, line_of(st[k]), std::string("structure.") + k,
                      "a key of type mesh (structure.mesh.file); type opening has its wall and outer circle");
  if (st["mesh"].IsDefined() && st["mesh"].IsMap() && st["mesh"]["file"].IsDefined())
    throw CaseError(ctx.file, line_of(st["mesh"]["file"]), "structure.mesh.file",
                    "a key of type mesh; type opening builds its log-polar mesh (or say type: mesh)");
  if (!st["radius"].IsDefined())
    throw CaseError(ctx.file, line_of(st), "structure.radius",
                    "required for type opening: the opening's radius");
  mesh.outer_radius = e.domain * mesh.radius;
  if (mesh.circumferential_cells % 4 != 0)
    throw CaseError(ctx.file, line_of(st), "structure.mesh.circumferential_cells",
                    std::to_string(mesh.circumferential_cells) + " is not a multiple of 4");
  if (e.axis == "horizontal")
    e.config.wall_points = {{"springline", 0.0}, {"crown", M_PI / 2}};
  else
    e.config.wall_points = {{"wall_x", 0.0}, {"wall_y", M_PI / 2}};
  return e;
}

Estimate load_estimate(const fs::path &file) {
  const std::string text = read_input_file(file, file.string(), 1, "(file)", "case file");
  return parse_estimate(text, file);
}

void print_estimate_keys(std::ostream &os) {
  const Estimate defaults;
  print_key_docs(os, estimate_table().title(), estimate_table().docs(defaults));
  const fem::StructureStage stage;
  print_key_docs(os, excavate_table().title(), excavate_table().docs(stage, "excavate"));
  print_key_docs(os, hold_table().title(), hold_table().docs(stage, "hold"));
  print_key_docs(os, support_table().title(), support_table().docs(stage, "support"));
}

std::string time_label(double t) {
  char b[48];
  if (t >= 31557600 * 0.999)
    std::snprintf(b, sizeof b, "%.4g yr", t / 31557600);
  else if (t >= 86400)
    std::snprintf(b, sizeof b, "%.4g d", t / 86400);
  else
    std::snprintf(b, sizeof b, "%.4g s", t);
  return b;
}

StructureRunLog::StructureRunLog(const EstimateOptions &opts, bool root)
    : opts_(opts), root_(root), start_(std::chrono::steady_clock::now()) {
  if (root_) log_.open(opts.out / "run.log", std::ios::app);
}

void StructureRunLog::message(const std::string &m) {
  if (!root_) return;
  log_ << m << "\n" << std::flush;
  if (opts_.progress) opts_.progress(m);
}

bool StructureRunLog::stop_requested() const {
  if (opts_.stop && opts_.stop->load()) return true;
  return opts_.max_wall_time > 0 &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >
             opts_.max_wall_time;
}

#ifdef ROCKCREEP_HAVE_FEM
void open_structure_folder(const EstimateOptions &opts, const std::string &case_text) {
  if (fem::world().rank == 0) {
    check_out_dir(opts.out, opts.overwrite);
    fs::create_directories(opts.out / "fields");
    io::write_file_atomically(opts.out / "case.yaml", case_text);
  }
  fem::broadcast_from_root(true);
}

namespace {

std::string mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", 1e3 * m);
  return b;
}

// Linear interpolation of the samples at time t (t within the run).
fem::StructureSample at_time(const std::vector<fem::StructureSample> &samples, double t) {
  auto it = std::lower_bound(samples.begin(), samples.end(), t,
                             [](const fem::StructureSample &s, double x) { return s.time < x; });
  if (it == samples.begin()) return *it;
  if (it == samples.end()) return samples.back();
  const fem::StructureSample &b = *it, &a = *(it - 1);
  const double w = b.time > a.time ? (t - a.time) / (b.time - a.time) : 1.0;
  fem::StructureSample s = b;
  s.time = t;
  for (std::size_t k = 0; k < s.convergence.size(); ++k)
    s.convergence[k] = a.convergence[k] + w * (b.convergence[k] - a.convergence[k]);
  for (std::size_t k = 0; k < s.displacement.size() && k < a.displacement.size(); ++k)
    for (int c = 0; c < 3; ++c)
      s.displacement[k][c] = a.displacement[k][c] + w * (b.displacement[k][c] - a.displacement[k][c]);
  s.damaged_depth = a.damaged_depth + w * (b.damaged_depth - a.damaged_depth);
  s.yielded_depth = a.yielded_depth + w * (b.yielded_depth - a.yielded_depth);
  s.damaged_measure = a.damaged_measure + w * (b.damaged_measure - a.damaged_measure);
  s.yielded_measure = a.yielded_measure + w * (b.yielded_measure - a.yielded_measure);
  s.max_damage = a.max_damage + w * (b.max_damage - a.max_damage);
  return s;
}

class EstimateWriter : public fem::StructureObserver {
 public:
  EstimateWriter(const Estimate &e, const EstimateOptions &opts, bool root)
      : e_(e), opts_(opts), root_(root), mesh_(e.type == "mesh"), log_(opts, root) {
    if (!root_) return;
    history_.open(io::part_path(opts.out / "history.csv"));
    history_ << "time_s,time_d,stage,excavated,support_pressure_MPa";
    if (mesh_) {
      for (const auto &p : e.config.file_mesh.points) history_ << ",convergence_" << p.name << "_mm";
      for (const auto &p : e.config.file_mesh.points)
        history_ << ",ux_" << p.name << "_mm,uy_" << p.name << "_mm,uz_" << p.name << "_mm";
      const char *m = measure_name();
      history_ << ",damaged_" << m << ",yielded_" << m << ",max_damage,max_wall_damage\n";
      return;
    }
    for (const auto &p : e.config.wall_points) history_ << ",convergence_" << p.name << "_mm";
    history_ << ",damaged_depth_m,yielded_depth_m,max_damage,max_wall_damage\n";
    profiles_.open(io::part_path(opts.out / "profiles.csv"));
    profiles_
        << "stage,time_s,ray,radius_m,depth_m,angle_deg,sigma_rr_MPa,sigma_tt_MPa,sigma_zz_MPa,sigma_rt_MPa,"
           "sigma_rz_MPa,sigma_tz_MPa,damage,equivalent_stress_MPa\n";
  }
  void on_message(const std::string &m) override { log_.message(m); }
  void on_sample(const fem::StructureSample &s) override {
    samples.push_back(s);
    if (!root_) return;
    char b[256];
    std::snprintf(b, sizeof b, "%.9g,%.9g,%d,%.6g,%.6g", s.time, s.time / 86400, s.stage, s.excavated,
                  s.support_pressure / 1e6);
    history_ << b;
    for (const double u : s.convergence) {
      std::snprintf(b, sizeof b, ",%.9g", 1e3 * u);
      history_ << b;
    }
    for (const auto &u : s.displacement) {
      std::snprintf(b, sizeof b, ",%.9g,%.9g,%.9g", 1e3 * u[0], 1e3 * u[1], 1e3 * u[2]);
      history_ << b;
    }
    if (mesh_)
      std::snprintf(b, sizeof b, ",%.6g,%.6g,%.6g,%.6g\n", s.damaged_measure, s.yielded_measure, s.max_damage,
                    s.max_wall_damage);
    else
      std::snprintf(b, sizeof b, ",%.6g,%.6g,%.6g,%.6g\n", s.damaged_depth, s.yielded_depth, s.max_damage,
                    s.max_wall_damage);
    history_ << b;
    if (++rows_ % 50 == 0) history_.flush();
  }
  void on_profile(int stage, double time, const std::vector<fem::ProfilePoint> &points) override {
    if (!root_) return;
    const double a = e_.config.mesh.radius;
    for (const auto &p : points) {
      char b[400];
      std::snprintf(b, sizeof b, "%d,%.9g,%s,%.6g,%.6g,%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.5g,%.6g\n", stage,
                    time, e_.config.wall_points.at(p.ray).name.c_str(), p.radius, p.radius - a,
                    p.angle * 180 / M_PI, p.sigma_rr / 1e6, p.sigma_tt / 1e6, p.sigma_zz / 1e6,
                    p.sigma_rt / 1e6, p.sigma_rz / 1e6, p.sigma_tz / 1e6, p.damage,
                    p.equivalent_stress / 1e6);
      profiles_ << b;
    }
    profiles_.flush();
  }
  std::string field_output_stem() override {
    return (opts_.out / "fields" / (mesh_ ? "structure" : "opening")).string();
  }
  // history.csv's name of the damaged and yielded measure: an area of a section, a volume in 3D.
  const char *measure_name() const { return e_.mesh_info.dimension == 3 ? "volume_m3" : "area_m2"; }
  bool stop_requested() override { return log_.stop_requested(); }
  void close() {
    if (!root_) return;
    history_.close();
    io::commit_part(opts_.out / "history.csv");
    if (mesh_) return;
    profiles_.close();
    io::commit_part(opts_.out / "profiles.csv");
  }
  std::vector<fem::StructureSample> samples;

 private:
  const Estimate &e_;
  const EstimateOptions &opts_;
  bool root_, mesh_;
  StructureRunLog log_;
  std::ofstream history_, profiles_;
  long rows_ = 0;
};

std::string summary(const Estimate &e, const fem::StructureResult &r,
                    const std::vector<fem::StructureSample> &samples) {
  const bool mesh = e.type == "mesh";
  std::vector<std::string> pts;
  for (const auto &p : e.config.wall_points) pts.push_back(p.name);
  for (const auto &p : e.config.file_mesh.points) pts.push_back(p.name);
  const std::string measure = e.mesh_info.dimension == 3 ? "volume_m3" : "area_m2";
  JsonWriter j;
  j.begin_object();
  j.field("name", e.name).field("kind", "structure estimate").field("engine", "fem");
  j.field("status", protocol::to_string(r.status));
  j.key("structure").begin_object();
  if (mesh) {
    const fem::MeshFileInfo &info = e.mesh_info;
    j.field("type", e.type).field("mesh_file", e.config.file_mesh.file);
    j.field("dimension", info.dimension).field("file_cells", static_cast<std::int64_t>(info.cells));
    j.field("axis", e.axis).field("azimuth_deg", e.azimuth * 180 / M_PI);
    j.key("boundaries").begin_object();
    for (const fem::BoundaryRole role : {fem::BoundaryRole::Excavation, fem::BoundaryRole::FarField,
                                         fem::BoundaryRole::Fixed, fem::BoundaryRole::Roller}) {
      j.key(fem::to_string(role)).begin_array();
      for (const auto &[id, r2] : e.config.file_mesh.boundaries)
        if (r2 == role) j.value(static_cast<std::int64_t>(id));
      j.end_array();
    }
    j.end_object();
    j.field("rigid_body_modes", info.point_symmetric ? "point symmetry (tractions only)"
                                : info.pin_z         ? "fixed and roller boundaries, u_z held at one vertex"
                                                     : "fixed and roller boundaries");
    j.key("points").begin_object();
    for (std::size_t k = 0; k < info.points.size(); ++k) {
      j.key(e.config.file_mesh.points[k].name).begin_object();
      j.key("vertex_m").begin_array();
      for (int c = 0; c < info.dimension; ++c) j.value(info.points[k].at[c]);
      j.end_array();
      j.key("normal").begin_array();
      for (int c = 0; c < info.dimension; ++c) j.value(info.points[k].normal[c]);
      j.end_array();
      j.end_object();
    }
    j.end_object();
    j.field("refinements", e.config.mesh.refinements);
  } else {
    j.field("type", e.type)
        .field("radius_m", e.config.mesh.radius)
        .field("outer_radius_m", e.config.mesh.outer_radius);
    j.field("axis", e.axis).field("azimuth_deg", e.azimuth * 180 / M_PI);
    j.field("cells_around", e.config.mesh.circumferential_cells)
        .field("refinements", e.config.mesh.refinements);
  }
  j.field("degree", e.config.mesh.degree).field("damage_threshold", e.config.damage_threshold);
  j.end_object();
  const fem::StressTensor &s = e.config.in_situ;
  j.key("in_situ_MPa").begin_object();
  j.field("sigma_v", e.sigma_v / 1e6).field("sigma_H", e.sigma_H / 1e6).field("sigma_h", e.sigma_h / 1e6);
  j.field("section_xx", -s.xx / 1e6).field("section_yy", -s.yy / 1e6).field("section_zz", -s.zz / 1e6);
  j.field("section_xy", -s.xy / 1e6).field("section_xz", -s.xz / 1e6).field("section_yz", -s.yz / 1e6);
  j.end_object();
  // Kirsch's largest elastic hoop stress at the unsupported wall: 3 sigma_1 - sigma_2 of the in-plane
  // principal stresses.
  const double mean = -(s.xx + s.yy) / 2, radius = std::hypot((s.xx - s.yy) / 2, s.xy);
  const double hoop = 3 * (mean + radius) - (mean - radius);
  if (!mesh) j.field("elastic_wall_hoop_stress_MPa", hoop / 1e6);
  j.field("reference_ucs_MPa", e.config.material.reference_ucs / 1e6);
  if (!mesh) j.field("hoop_stress_over_ucs", hoop / e.config.material.reference_ucs);
  j.field("material", e.material_name);
  if (!e.material_file.empty()) j.field("material_file", e.material_file.string());
  j.field("dofs", r.dofs).field("steps", r.steps).field("newton_iterations", r.newton_iterations);
  j.field("linear_iterations", r.linear_iterations).field("wall_time_s", r.wall_time);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  j.field("peak_memory_rank0_MiB", static_cast<double>(usage.ru_maxrss) / 1024);
  if (r.spalling_time >= 0) {
    j.field("spalling_time_s", r.spalling_time).field("spalling_time_d", r.spalling_time / 86400);
    if (mesh)
      j.field("spalling_damaged_" + measure, r.spalling_damaged_measure);
    else
      j.field("spalling_damaged_depth_m", r.spalling_damaged_depth);
  } else {
    j.key("spalling_time_s").null();
  }
  if (r.failure_time >= 0)
    j.field("collapse_time_s", r.failure_time);
  else
    j.key("collapse_time_s").null();
  auto sample_object = [&](const fem::StructureSample &x) {
    j.begin_object();
    j.field("time_s", x.time).field("time", time_label(x.time));
    j.key("convergence_mm").begin_object();
    for (std::size_t k = 0; k < pts.size(); ++k) j.field(pts[k], 1e3 * x.convergence.at(k));
    j.end_object();
    if (mesh) {
      j.key("displacement_mm").begin_object();
      for (std::size_t k = 0; k < pts.size() && k < x.displacement.size(); ++k) {
        j.key(pts[k]).begin_array();
        for (int c = 0; c < 3; ++c) j.value(1e3 * x.displacement[k][c]);
        j.end_array();
      }
      j.end_object();
      j.field("damaged_" + measure, x.damaged_measure).field("yielded_" + measure, x.yielded_measure);
      j.field("max_damage", x.max_damage).field("max_wall_damage", x.max_wall_damage);
    } else {
      j.field("damaged_depth_m", x.damaged_depth).field("yielded_depth_m", x.yielded_depth);
      j.field("max_damage", x.max_damage);
    }
    j.end_object();
  };
  j.key("at_times").begin_array();
  for (const double t : e.report_times)
    if (!samples.empty() && t <= samples.back().time * (1 + 1e-12)) sample_object(at_time(samples, t));
  j.end_array();
  j.key("stages").begin_array();
  for (std::size_t i = 0; i < e.config.protocol.size(); ++i) {
    const fem::StructureSample *last = nullptr;
    for (const auto &x : samples)
      if (x.stage == static_cast<int>(i)) last = &x;
    if (!last) continue;
    j.begin_object();
    j.field("name", e.config.protocol[i].name).field("kind", fem::to_string(e.config.protocol[i].kind));
    j.key("end");
    sample_object(*last);
    j.end_object();
  }
  j.end_array();
  j.key("final");
  sample_object(r.final_sample);
  j.end_object();
  return j.str() + "\n";
}

}  // namespace

int run_estimate(const Estimate &e, const EstimateOptions &opts) {
  try {
    fem::validate(e.config);
  } catch (const fem::ConfigError &x) {
    throw EngineConfigError(std::string("fem: ") + x.what());
  }
  const fem::World w = fem::world();
  const bool root = w.rank == 0;
  open_structure_folder(opts, e.text);
  EstimateWriter writer(e, opts, root);
  if (w.size > 1) writer.on_message("fem: " + std::to_string(w.size) + " MPI ranks");
  fem::StructureResult r;
  std::string error;
  try {
    r = fem::run_opening(e.config, writer);
  } catch (const std::exception &ex) {
    error = ex.what();
    r.status = fem::RunStatus::Failed;
  }
  writer.close();
  if (!root) return error.empty() ? 0 : 1;
  std::string text = summary(e, r, writer.samples);
  if (!error.empty()) text.insert(text.rfind('}'), ",\n  \"error\": " + JsonWriter::quote(error) + "\n");
  io::write_file_atomically(opts.out / "summary.json", text);
  if (!writer.samples.empty()) {
    const fs::path script = report_script().parent_path() / "estimate_figure.py";
    if (run_python(script, {opts.out.string()}) != 0)
      writer.on_message("estimate: the figure was not drawn (see the lines above)");
  }
  char line[256];
  const auto &f = r.final_sample;
  const std::string spalling = r.spalling_time >= 0 ? ", spalling from " + time_label(r.spalling_time) : "";
  if (e.type == "mesh")
    std::snprintf(line, sizeof line, "estimate: %s at t = %s; %s convergence %s mm, damaged %s %.3g m%d%s",
                  protocol::to_string(r.status), time_label(f.time).c_str(),
                  e.config.file_mesh.points.empty() ? "-" : e.config.file_mesh.points[0].name.c_str(),
                  f.convergence.empty() ? "-" : mm(f.convergence[0]).c_str(),
                  e.mesh_info.dimension == 3 ? "volume" : "area", f.damaged_measure, e.mesh_info.dimension,
                  spalling.c_str());
  else
    std::snprintf(line, sizeof line, "estimate: %s at t = %s; %s convergence %s mm, damaged depth %.3g m%s",
                  protocol::to_string(r.status), time_label(f.time).c_str(),
                  e.config.wall_points.empty() ? "-" : e.config.wall_points[0].name.c_str(),
                  f.convergence.empty() ? "-" : mm(f.convergence[0]).c_str(), f.damaged_depth,
                  spalling.c_str());
  writer.on_message(line);
  if (!error.empty()) writer.on_message("estimate: " + error);
  return error.empty() && (r.status == fem::RunStatus::Completed || r.status == fem::RunStatus::Failed) ? 0
                                                                                                        : 1;
}
#else
int run_estimate(const Estimate &, const EstimateOptions &) {
  throw UsageError("run: this rockcreep was built without the FEM (structures run on the FEM)");
}
#endif

}  // namespace rockcreep::coupling
