#include "coupling/pillar.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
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
Binding<PillarEstimate> mesh_field(F fem::Mesh::*m) {
  return field(&PillarEstimate::config, &fem::Config::mesh, m);
}
template <class F>
Binding<PillarEstimate> solver_field(F fem::Solver::*m) {
  return field(&PillarEstimate::config, &fem::Config::solver, m);
}

// clang-format off
const Table<PillarEstimate> &pillar_table() {
  static const Table<PillarEstimate> t("Pillar case (`structure: {type: pillar}`)", joined<PillarEstimate>({
    text<PillarEstimate>("name", kEngine, "case name (default: the file's name without extension)", field(&PillarEstimate::name)),
    choice<PillarEstimate>("engine", {"fem"}, "fem", "structures run on the FEM", Binding<PillarEstimate>{[](PillarEstimate &, const Value &) {}, [](const PillarEstimate &) -> std::optional<Value> { Value v; v.text = "fem"; return v; }}),
    choice<PillarEstimate>("structure.type", {"pillar"}, kRequired, "pillar: a square or round pillar between a rigid roof and floor", Binding<PillarEstimate>{[](PillarEstimate &, const Value &) {}, [](const PillarEstimate &) -> std::optional<Value> { Value v; v.text = "pillar"; return v; }}),
    choice<PillarEstimate>("structure.shape", {"square", "round"}, "square", "section of the pillar", field(&PillarEstimate::shape)),
    quantity<PillarEstimate>("structure.width", D::Length, Range::positive(), kRequired, "side (square) or diameter (round) of the pillar", field(&PillarEstimate::width)),
    quantity<PillarEstimate>("structure.height", D::Length, Range::positive(), kRequired, "height of the pillar (roof to floor)", field(&PillarEstimate::height)),
    number<PillarEstimate>("structure.platen_friction", Range::closed(0, 10), "0.5", "Coulomb friction coefficient between the pillar and the roof and floor, which do not move sideways (0: frictionless)", field(&PillarEstimate::friction)),
    boolean<PillarEstimate>("structure.bonded", "false", "the pillar's ends are welded to the roof and the floor (no slip at all; platen_friction is then ignored)", field(&PillarEstimate::bonded)),
    quantity<PillarEstimate>("structure.pillar_stress", D::StressOrUcs, Range::closed(0, 1e10), "0 MPa", "mean vertical stress on the pillar once mined (also as a fraction of the material's reference UCS, e.g. 0.6 UCS); 0: from in_situ.sigma_v and structure.extraction_ratio", field(&PillarEstimate::pillar_stress)),
    number<PillarEstimate>("structure.extraction_ratio", Range::right_open(0, 0.95), "0", "area mined around the pillar over the whole area: tributary-area stress sigma_v / (1 - ratio)", field(&PillarEstimate::extraction_ratio)),
    quantity<PillarEstimate>("in_situ.sigma_v", D::Stress, Range::closed(0, 1e10), "0 MPa", "vertical in-situ stress (compression positive)", field(&PillarEstimate::sigma_v)),
    integer<PillarEstimate>("structure.mesh.refinements", Range::closed(0, 5), "1", "global refinements", mesh_field(&fem::Mesh::refinements)),
    integer<PillarEstimate>("structure.mesh.degree", Range::closed(1, 2), "1", "finite-element degree", mesh_field(&fem::Mesh::degree)),
    integer<PillarEstimate>("structure.mesh.axial_cells", Range::closed(1, 64), "2", "cells over the height before refinement", mesh_field(&fem::Mesh::axial_subdivisions)),
    integer<PillarEstimate>("structure.mesh.lateral_cells", Range::closed(0, 64), "0", "square: cells across each side before refinement (even; 0: cells about cubic)", mesh_field(&fem::Mesh::lateral_subdivisions)),
    number<PillarEstimate>("structure.damage_threshold", Range::left_open(0, 1), "0.3", "damage above which a point counts in the damaged zone", field(&PillarEstimate::config, &fem::Config::damage_threshold)),
    section<PillarEstimate>("material", "a mapping of material keys, or the path of a material file", kRequired, "the material; its `fem:` keys are the law (a fitted one: `rockcreep fit-fem`)"),
    section<PillarEstimate>("protocol", "a list of stages", kRequired, "an excavate stage, then hold stages"),
    section<PillarEstimate>("output.fields_at", "a list of times", kNone, "times from the start of the excavation at which fields are written (also at the end of every stage)"),
    section<PillarEstimate>("output.report_times", "a list of times", "30 d, 1 yr, 10 yr", "times at which summary.json reports shortening, bulge and damaged zone (those the run reaches)"),
    quantity<PillarEstimate>("fem.solver.failure_strain_rate", D::StrainRate, Range::positive(), kEngine, "vertical creep rate of a hold at which the pillar has run away (collapse)", solver_field(&fem::Solver::failure_strain_rate)),
  }, structure_solver_keys<PillarEstimate>([](auto m) { return solver_field(m); }, "the excavate stage and its steps")));
  return t;
}

struct CaseStage {
  std::string kind, name;
  double duration = 0;
};

const Table<CaseStage> &excavate_table() {
  static const Table<CaseStage> t("`- excavate:` (pillar) the pillar stress rises from 0 to its final value", {
    quantity<CaseStage>("duration", D::Time, Range::positive(), "1 d", "time the mining of the rooms around the pillar takes", field(&CaseStage::duration)),
    text<CaseStage>("name", kEngine, "stage name (default: excavate_<index>)", field(&CaseStage::name)),
  });
  return t;
}

const Table<CaseStage> &hold_table() {
  static const Table<CaseStage> t("`- hold:` (pillar) keep the pillar stress (creep)", {
    quantity<CaseStage>("duration", D::Time, Range::positive(), kRequired, "how long", field(&CaseStage::duration)),
    text<CaseStage>("name", kEngine, "stage name (default: hold_<index>)", field(&CaseStage::name)),
  });
  return t;
}
// clang-format on

std::vector<CaseStage> read_stages(const YAML::Node &node, const ReadContext &ctx, int key_line) {
  if (!node.IsSequence() || node.size() == 0)
    throw CaseError(ctx.file, node.IsNull() ? key_line : line_of(node), "protocol",
                    "expected a non-empty list of stages, e.g. '- excavate: {duration: 30 d}'");
  std::vector<CaseStage> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node item = node[i];
    const std::string where = "protocol[" + std::to_string(i) + "]";
    if (!item.IsMap() || item.size() != 1)
      throw CaseError(ctx.file, line_of(item), where,
                      "each stage is a one-key mapping: excavate or hold, e.g. '- hold: {duration: 10 yr}'");
    const YAML::Node key = item.begin()->first, body = item.begin()->second;
    CaseStage s;
    s.kind = key.Scalar();
    if (s.kind != "excavate" && s.kind != "hold") {
      const std::string near = nearest(s.kind, {"excavate", "hold"});
      throw CaseError(ctx.file, line_of(key), where + "." + s.kind,
                      "unknown stage '" + s.kind + "'" +
                          (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                          "; a pillar has excavate and hold stages (no support)");
    }
    if (!body.IsNull() && !body.IsMap())
      throw CaseError(ctx.file, line_of(body), where + "." + s.kind, "expected a mapping of stage keys");
    ReadContext c = ctx;
    c.prefix = where + "." + s.kind;
    (s.kind == "excavate" ? excavate_table() : hold_table()).read(body, c, s);
    if (s.name.empty()) s.name = s.kind + "_" + std::to_string(i);
    const int line = body.IsMap() ? line_of(body) : line_of(key);
    if ((s.kind == "excavate") != (i == 0))
      throw CaseError(ctx.file, line, c.prefix,
                      i == 0 ? "the protocol starts with the excavation ('- excavate: {...}')"
                             : "the pillar is excavated once, in the first stage");
    out.push_back(s);
  }
  return out;
}

}  // namespace

bool is_pillar_file(const fs::path &file) {
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    return root.IsMap() && root["structure"].IsMap() && root["structure"]["type"].IsScalar() &&
           root["structure"]["type"].Scalar() == "pillar";
  } catch (const std::exception &) {
    return false;
  }
}

PillarEstimate parse_pillar(const std::string &yaml, const fs::path &file) {
  const YAML::Node root = load_yaml_text(yaml, file.string());
  PillarEstimate p;
  p.file = file;
  p.text = yaml;
  p.name = file.stem().string();
  p.config.solver.max_timestep = 30 * 86400.0;
  ReadContext ctx;
  ctx.file = file.string();
  ctx.base_dir = file.parent_path().string();
  // The material first, so that the pillar stress can be given as a fraction of its UCS.
  Case c;
  read_case_material(root["material"], ctx, line_of(root), c);
  ctx.reference_ucs = c.fem.material.reference_ucs;
  pillar_table().read(root, ctx, p);
  p.config.material = c.fem.material;
  p.material_name = c.material_name;
  p.material_file = c.material_file;

  const int line = line_of(root["structure"]);
  fem::Mesh &mesh = p.config.mesh;
  mesh.shape = p.shape == "round" ? fem::SectionShape::Round : fem::SectionShape::Square;
  mesh.diameter = p.width;
  mesh.height = p.height;
  mesh.bonded_ends = p.bonded;
  mesh.platen_friction = p.bonded ? 0 : p.friction;
  mesh.rigid_platens = true;
  if (mesh.shape == fem::SectionShape::Round && mesh.refinements < 1)
    throw CaseError(ctx.file, line, "structure.mesh.refinements", "a round pillar needs at least 1");
  if (mesh.lateral_subdivisions % 2 != 0)
    throw CaseError(ctx.file, line, "structure.mesh.lateral_cells",
                    std::to_string(mesh.lateral_subdivisions) + " is odd (allowed: 0 or even in [2, 64])");
  if (p.width / p.height < 0.1 || p.width / p.height > 20)
    throw CaseError(ctx.file, line, "structure.width",
                    "width / height " + std::to_string(p.width / p.height) + " is outside [0.1, 20]");
  if (p.pillar_stress == 0) {
    if (p.sigma_v == 0)
      throw CaseError(ctx.file, line, "structure.pillar_stress",
                      "give the pillar stress, or in_situ.sigma_v (with structure.extraction_ratio)");
    p.pillar_stress = p.sigma_v / (1 - p.extraction_ratio);
  } else if (p.sigma_v > 0 || p.extraction_ratio > 0) {
    throw CaseError(ctx.file, line, "structure.pillar_stress",
                    "given with in_situ.sigma_v or structure.extraction_ratio: give one or the other");
  }
  if (p.config.damage_threshold > p.config.material.critical_damage)
    throw CaseError(ctx.file, line, "structure.damage_threshold", "above the material's critical_damage");

  const YAML::Node output = root["output"];
  if (output.IsDefined() && output.IsMap() && output["fields_at"].IsDefined())
    p.field_times = read_time_list(output["fields_at"], ctx, "output.fields_at");
  p.report_times = output.IsDefined() && output.IsMap() && output["report_times"].IsDefined()
                       ? read_time_list(output["report_times"], ctx, "output.report_times")
                       : std::vector<double>{30 * 86400.0, 31557600.0, 10 * 31557600.0};
  std::sort(p.field_times.begin(), p.field_times.end());

  // The FEM's protocol: a stress ramp, then holds, each split where fields are asked for.
  const std::vector<CaseStage> stages = read_stages(root["protocol"], ctx, line_of(root));
  double t = 0;
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const CaseStage &s = stages[i];
    p.stage_names.push_back(s.name);
    if (s.kind == "excavate") {
      fem::Stage st;
      st.kind = fem::StageKind::LoadStress;
      st.name = s.name;
      st.target_axial_stress = p.pillar_stress;
      st.stress_rate = p.pillar_stress / s.duration;
      p.config.protocol.push_back(st);
      p.case_stage.push_back(static_cast<int>(i));
      t += s.duration;
      continue;
    }
    const double end = t + s.duration;
    for (double cut : p.field_times) {
      if (cut <= t * (1 + 1e-12) || cut >= end * (1 - 1e-12)) continue;
      fem::Stage st;
      st.kind = fem::StageKind::Hold;
      st.name = s.name;
      st.duration = cut - t;
      p.config.protocol.push_back(st);
      p.case_stage.push_back(static_cast<int>(i));
      t = cut;
    }
    fem::Stage st;
    st.kind = fem::StageKind::Hold;
    st.name = s.name;
    st.duration = end - t;
    p.config.protocol.push_back(st);
    p.case_stage.push_back(static_cast<int>(i));
    t = end;
  }
  return p;
}

PillarEstimate load_pillar(const fs::path &file) {
  const std::string text = read_input_file(file, file.string(), 1, "(file)", "case file");
  return parse_pillar(text, file);
}

void print_pillar_keys(std::ostream &os) {
  const PillarEstimate defaults;
  print_key_docs(os, pillar_table().title(), pillar_table().docs(defaults));
  const CaseStage stage;
  print_key_docs(os, excavate_table().title(), excavate_table().docs(stage, "excavate"));
  print_key_docs(os, hold_table().title(), hold_table().docs(stage, "hold"));
}

#ifdef ROCKCREEP_HAVE_FEM
namespace {

// What a pillar reports at one time: vertical shortening and the outward bulge of its sides at
// mid-height (mm), the damaged and yielded zones.
struct PillarPoint {
  double time = 0, stress = 0, shortening = 0, bulge = 0;
  double damaged_fraction = 0, damaged_depth = 0, yielded_fraction = 0, yielded_depth = 0;
  double mean_damage = 0, max_damage = 0, max_surface_damage = 0;
  int stage = 0;
};

PillarPoint point_of(const PillarEstimate &p, const fem::HistorySample &s) {
  PillarPoint x;
  x.time = s.time, x.stage = s.stage, x.stress = s.axial_stress;
  x.shortening = s.axial_strain * p.height;
  x.bulge = -s.lateral_strain * p.width / 2;
  x.damaged_fraction = s.damaged_fraction, x.damaged_depth = s.damaged_depth;
  x.yielded_fraction = s.yielded_fraction, x.yielded_depth = s.yielded_depth;
  x.mean_damage = s.mean_damage, x.max_damage = s.max_damage, x.max_surface_damage = s.max_surface_damage;
  return x;
}

// Linear interpolation between the points at time t (within the run).
PillarPoint at_time(const std::vector<PillarPoint> &points, double t) {
  auto it = std::lower_bound(points.begin(), points.end(), t,
                             [](const PillarPoint &s, double x) { return s.time < x; });
  if (it == points.begin()) return *it;
  if (it == points.end()) return points.back();
  const PillarPoint &b = *it, &a = *(it - 1);
  const double w = b.time > a.time ? (t - a.time) / (b.time - a.time) : 1.0;
  auto mix = [w](double u, double v) { return u + w * (v - u); };
  PillarPoint s = b;
  s.time = t;
  s.stress = mix(a.stress, b.stress), s.shortening = mix(a.shortening, b.shortening);
  s.bulge = mix(a.bulge, b.bulge);
  s.damaged_fraction = mix(a.damaged_fraction, b.damaged_fraction);
  s.damaged_depth = mix(a.damaged_depth, b.damaged_depth);
  s.yielded_fraction = mix(a.yielded_fraction, b.yielded_fraction);
  s.yielded_depth = mix(a.yielded_depth, b.yielded_depth);
  s.mean_damage = mix(a.mean_damage, b.mean_damage), s.max_damage = mix(a.max_damage, b.max_damage);
  s.max_surface_damage = mix(a.max_surface_damage, b.max_surface_damage);
  return s;
}

class PillarWriter : public fem::Observer {
 public:
  PillarWriter(const PillarEstimate &p, const EstimateOptions &opts, bool root)
      : p_(p), opts_(opts), root_(root), log_(opts, root) {
    if (!root_) return;
    history_.open(io::part_path(opts.out / "history.csv"));
    history_ << "time_s,time_d,stage,pillar_stress_MPa,shortening_mm,bulge_mm,mean_damage,max_damage,"
                "max_surface_damage,damaged_fraction,damaged_depth_m,yielded_fraction,yielded_depth_m\n";
  }
  void on_message(const std::string &m) override { log_.message(m); }
  void on_sample(const fem::HistorySample &s) override {
    PillarPoint x = point_of(p_, s);
    x.stage = p_.case_stage.at(static_cast<std::size_t>(std::max(0, s.stage)));
    points.push_back(x);
    if (!root_) return;
    char b[400];
    std::snprintf(b, sizeof b, "%.9g,%.9g,%d,%.6g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", x.time,
                  x.time / 86400, x.stage, x.stress / 1e6, 1e3 * x.shortening, 1e3 * x.bulge, x.mean_damage,
                  x.max_damage, x.max_surface_damage, x.damaged_fraction, x.damaged_depth, x.yielded_fraction,
                  x.yielded_depth);
    history_ << b;
    if (++rows_ % 50 == 0) history_.flush();
  }
  std::string field_output_stem() override { return (opts_.out / "fields" / "pillar").string(); }
  bool stop_requested() override { return log_.stop_requested(); }
  void close() {
    if (!root_) return;
    history_.close();
    io::commit_part(opts_.out / "history.csv");
  }
  std::vector<PillarPoint> points;

 private:
  const PillarEstimate &p_;
  const EstimateOptions &opts_;
  bool root_;
  StructureRunLog log_;
  std::ofstream history_;
  long rows_ = 0;
};

std::string summary(const PillarEstimate &p, const fem::Result &r, const std::vector<PillarPoint> &points) {
  const fem::Material &m = p.config.material;
  JsonWriter j;
  j.begin_object();
  j.field("name", p.name).field("kind", "structure estimate").field("engine", "fem");
  j.field("status", protocol::to_string(r.status));
  j.key("structure").begin_object();
  j.field("type", "pillar").field("shape", p.shape).field("width_m", p.width).field("height_m", p.height);
  j.field("width_to_height", p.width / p.height);
  if (p.bonded)
    j.field("ends", "bonded");
  else
    j.field("ends", "frictional").field("platen_friction", p.friction);
  j.field("refinements", p.config.mesh.refinements).field("degree", p.config.mesh.degree);
  j.field("damage_threshold", p.config.damage_threshold);
  j.end_object();
  j.field("pillar_stress_MPa", p.pillar_stress / 1e6);
  if (p.sigma_v > 0) j.field("sigma_v_MPa", p.sigma_v / 1e6).field("extraction_ratio", p.extraction_ratio);
  j.field("reference_ucs_MPa", m.reference_ucs / 1e6)
      .field("pillar_stress_over_ucs", p.pillar_stress / m.reference_ucs);
  j.field("material", p.material_name);
  if (!p.material_file.empty()) j.field("material_file", p.material_file.string());
  j.field("dofs", r.dofs).field("steps", r.steps).field("newton_iterations", r.newton_iterations);
  j.field("linear_iterations", r.linear_iterations).field("wall_time_s", r.wall_time);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  j.field("peak_memory_rank0_MiB", static_cast<double>(usage.ru_maxrss) / 1024);
  // Spalling onset: a point of the cells at the pillar's sides reaches critical damage.
  const PillarPoint *spall = nullptr;
  for (const auto &x : points)
    if (!spall && x.max_surface_damage >= m.critical_damage) spall = &x;
  if (spall) {
    j.field("spalling_time_s", spall->time).field("spalling_time_d", spall->time / 86400);
    j.field("spalling_damaged_depth_m", spall->damaged_depth);
  } else {
    j.key("spalling_time_s").null();
  }
  if (r.status == fem::RunStatus::Failed && !points.empty())
    j.field("collapse_time_s", points.back().time).field("collapse_time_d", points.back().time / 86400);
  else
    j.key("collapse_time_s").null();
  auto point_object = [&](const PillarPoint &x) {
    j.begin_object();
    j.field("time_s", x.time).field("time", time_label(x.time));
    j.field("pillar_stress_MPa", x.stress / 1e6);
    j.field("shortening_mm", 1e3 * x.shortening).field("bulge_mm", 1e3 * x.bulge);
    j.field("damaged_fraction", x.damaged_fraction).field("damaged_depth_m", x.damaged_depth);
    j.field("yielded_fraction", x.yielded_fraction).field("yielded_depth_m", x.yielded_depth);
    j.field("mean_damage", x.mean_damage).field("max_damage", x.max_damage);
    j.end_object();
  };
  j.key("at_times").begin_array();
  for (const double t : p.report_times)
    if (!points.empty() && t <= points.back().time * (1 + 1e-12)) point_object(at_time(points, t));
  j.end_array();
  j.key("stages").begin_array();
  for (std::size_t i = 0; i < p.stage_names.size(); ++i) {
    const PillarPoint *last = nullptr;
    for (const auto &x : points)
      if (x.stage == static_cast<int>(i)) last = &x;
    if (!last) continue;
    j.begin_object();
    j.field("name", p.stage_names[i]).field("kind", i == 0 ? "excavate" : "hold");
    j.key("end");
    point_object(*last);
    j.end_object();
  }
  j.end_array();
  if (!points.empty()) {
    j.key("final");
    point_object(points.back());
  }
  j.end_object();
  return j.str() + "\n";
}

}  // namespace

int run_pillar(const PillarEstimate &p, const EstimateOptions &opts) {
  try {
    fem::validate(p.config);
  } catch (const fem::ConfigError &x) {
    throw EngineConfigError(std::string("fem: ") + x.what());
  }
  const fem::World w = fem::world();
  const bool root = w.rank == 0;
  open_structure_folder(opts, p.text);
  PillarWriter writer(p, opts, root);
  if (w.size > 1) writer.on_message("fem: " + std::to_string(w.size) + " MPI ranks");
  char line[320];
  char ends[64] = "bonded";
  if (!p.bonded) std::snprintf(ends, sizeof ends, "friction %g", p.friction);
  std::snprintf(line, sizeof line,
                "pillar: %s %.4g x %.4g m (w/h %.3g), %s ends, pillar stress %.4g MPa (%.3g of the reference "
                "UCS)",
                p.shape.c_str(), p.width, p.height, p.width / p.height, ends, p.pillar_stress / 1e6,
                p.pillar_stress / p.config.material.reference_ucs);
  writer.on_message(line);
  fem::Result r;
  std::string error;
  try {
    r = fem::run(p.config, writer);
  } catch (const std::exception &ex) {
    error = ex.what();
    r.status = fem::RunStatus::Failed;
  }
  writer.close();
  if (!root) return error.empty() ? 0 : 1;
  std::string text = summary(p, r, writer.points);
  if (!error.empty()) text.insert(text.rfind('}'), ",\n  \"error\": " + JsonWriter::quote(error) + "\n");
  io::write_file_atomically(opts.out / "summary.json", text);
  if (!writer.points.empty()) {
    const fs::path script = report_script().parent_path() / "pillar_figure.py";
    if (run_python(script, {opts.out.string()}) != 0)
      writer.on_message("estimate: the figure was not drawn (see the lines above)");
  }
  if (!writer.points.empty()) {
    const PillarPoint &f = writer.points.back();
    std::snprintf(line, sizeof line,
                  "estimate: %s at t = %s; shortening %.4g mm, bulge %.4g mm, damaged depth %.3g m",
                  protocol::to_string(r.status), time_label(f.time).c_str(), 1e3 * f.shortening,
                  1e3 * f.bulge, f.damaged_depth);
    writer.on_message(line);
  }
  if (!error.empty()) writer.on_message("estimate: " + error);
  return error.empty() && (r.status == fem::RunStatus::Completed || r.status == fem::RunStatus::Failed) ? 0
                                                                                                        : 1;
}
#else
int run_pillar(const PillarEstimate &, const EstimateOptions &) {
  throw UsageError("run: this rockcreep was built without the FEM (structures run on the FEM)");
}
#endif

}  // namespace rockcreep::coupling
