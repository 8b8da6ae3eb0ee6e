#include "coupling/run_folder.h"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <system_error>

#include "coupling/json.h"
#include "coupling/version.h"
#include "io/atomic_file.h"

namespace rockcreep::coupling {

namespace {

// The folder `path` is, or the nearest existing folder above it; empty if an existing ancestor is not a
// folder.
std::filesystem::path nearest_existing(const std::filesystem::path &path) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(path, ec);
  if (ec) p = path;
  while (!std::filesystem::exists(p, ec)) {
    if (!p.has_relative_path()) return p;  // the root
    p = p.parent_path();
  }
  return std::filesystem::is_directory(p, ec) ? p : std::filesystem::path();
}

// "" if this process can create files in the existing folder `dir`, else why not.
std::string why_not_writable(const std::filesystem::path &dir) {
  if (::access(dir.c_str(), W_OK | X_OK) == 0) return "";
  return std::strerror(errno);
}

}  // namespace

void check_out_dir(const std::filesystem::path &dir, bool overwrite) {
  std::error_code ec;
  if (dir.empty()) throw UsageError("--out: an output folder is required");
  if (std::filesystem::exists(dir, ec)) {
    if (!std::filesystem::is_directory(dir, ec))
      throw UsageError("--out: '" + dir.string() + "' exists and is not a folder");
    if (!overwrite && !std::filesystem::is_empty(dir, ec)) {
      throw UsageError("--out: '" + dir.string() +
                       "' exists and is not empty (use --force to write into it)");
    }
    if (const std::string why = why_not_writable(dir); !why.empty())
      throw UsageError("--out: cannot write into the folder '" + dir.string() + "': " + why);
    return;
  }
  const std::filesystem::path base = nearest_existing(dir);
  if (base.empty())
    throw UsageError("--out: cannot create the folder '" + dir.string() + "': a part of its path is a file");
  if (const std::string why = why_not_writable(base); !why.empty())
    throw UsageError("--out: cannot create the folder '" + dir.string() + "' in '" + base.string() +
                     "': " + why);
}

void check_out_file(const std::filesystem::path &path, const std::string &option) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw UsageError(option + ": '" + path.string() + "' is a folder; name a file");
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  const std::filesystem::path base = nearest_existing(folder);
  if (base.empty())
    throw UsageError(option + ": cannot create '" + path.string() + "': a part of its path is a file");
  if (const std::string why = why_not_writable(base); !why.empty())
    throw UsageError(option + ": cannot create '" + path.string() + "': cannot write into '" + base.string() +
                     "': " + why);
}

RunFolder::RunFolder(std::filesystem::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  created_ = std::filesystem::create_directories(dir_, ec);
  if (ec) throw UsageError("--out: cannot create the folder '" + dir_.string() + "': " + ec.message());
  if (const std::string why = why_not_writable(dir_); !why.empty())
    throw UsageError("--out: cannot write into the folder '" + dir_.string() + "': " + why);
}

void RunFolder::remove(const std::vector<std::string> &names) {
  std::error_code ec;
  for (const std::string &n : names) {
    std::filesystem::remove(file(n), ec);
    std::filesystem::remove(io::part_path(file(n)), ec);
  }
}

void RunFolder::discard(const std::vector<std::string> &names) {
  remove(names);
  std::error_code ec;
  if (created_) std::filesystem::remove(dir_, ec);  // only if empty
}

// ---- run.log ---------------------------------------------------------------------------------------

namespace {
double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string utc_timestamp() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[80];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}
}  // namespace

RunLog::RunLog(std::filesystem::path path, std::function<void(const std::string &)> echo,
               const std::string &earlier)
    : path_(std::move(path)), out_(io::part_path(path_)), echo_(std::move(echo)), start_(wall_now()) {
  if (!out_) throw std::runtime_error("cannot create " + io::part_path(path_).string());
  out_ << earlier;
  if (!earlier.empty() && earlier.back() != '\n') out_ << '\n';
}

RunLog::~RunLog() {
  if (out_.is_open()) out_.close();
}

void RunLog::write(const std::string &message) {
  char elapsed[32];
  std::snprintf(elapsed, sizeof elapsed, "+%.3fs", wall_now() - start_);
  out_ << utc_timestamp() << ' ' << elapsed << ' ' << message << '\n';
  out_.flush();
  if (echo_) echo_(message);
}

void RunLog::commit() {
  if (committed_) return;
  out_.close();
  if (!out_) throw std::runtime_error("cannot write " + io::part_path(path_).string());
  io::commit_part(path_);
  committed_ = true;
}

// ---- History columns -------------------------------------------------------------------------------

// clang-format off
const std::vector<HistoryColumn<dem::HistorySample>> &dem_history_columns() {
  using S = dem::HistorySample;
  static const std::vector<HistoryColumn<S>> c = {
    {"step", "1", [](const S &s) { return static_cast<double>(s.step); }},
    {"time", "s", [](const S &s) { return s.time; }},
    {"creep_time", "s", [](const S &s) { return s.creep_time; }},
    {"stage", "1", [](const S &s) { return static_cast<double>(s.stage); }},
    {"axial_stress", "Pa", [](const S &s) { return s.axial_stress; }},
    {"confining_stress", "Pa", [](const S &s) { return s.confining_stress; }},
    {"axial_strain", "1", [](const S &s) { return s.axial_strain; }},
    {"lateral_strain", "1", [](const S &s) { return s.lateral_strain; }},
    {"volumetric_strain", "1", [](const S &s) { return s.volumetric_strain; }},
    {"cracks_tensile", "1", [](const S &s) { return static_cast<double>(s.cracks_tensile); }},
    {"cracks_shear", "1", [](const S &s) { return static_cast<double>(s.cracks_shear); }},
    {"unbalanced_ratio", "1", [](const S &s) { return s.unbalanced_ratio; }},
    {"kinetic_energy", "J", [](const S &s) { return s.kinetic_energy; }},
    {"strain_energy", "J", [](const S &s) { return s.strain_energy; }},
  };
  return c;
}

const std::vector<HistoryColumn<fem::HistorySample>> &fem_history_columns() {
  using S = fem::HistorySample;
  static const std::vector<HistoryColumn<S>> c = {
    {"step", "1", [](const S &s) { return static_cast<double>(s.step); }},
    {"time", "s", [](const S &s) { return s.time; }},
    {"stage", "1", [](const S &s) { return static_cast<double>(s.stage); }},
    {"axial_stress", "Pa", [](const S &s) { return s.axial_stress; }},
    {"confining_stress", "Pa", [](const S &s) { return s.confining_stress; }},
    {"axial_strain", "1", [](const S &s) { return s.axial_strain; }},
    {"lateral_strain", "1", [](const S &s) { return s.lateral_strain; }},
    {"volumetric_strain", "1", [](const S &s) { return s.volumetric_strain; }},
    {"max_damage", "1", [](const S &s) { return s.max_damage; }},
    {"mean_damage", "1", [](const S &s) { return s.mean_damage; }},
    {"damaged_fraction", "1", [](const S &s) { return s.damaged_fraction; }},
    {"yielded_fraction", "1", [](const S &s) { return s.yielded_fraction; }},
    {"damaged_depth", "m", [](const S &s) { return s.damaged_depth; }},
    {"yielded_depth", "m", [](const S &s) { return s.yielded_depth; }},
    {"max_surface_damage", "1", [](const S &s) { return s.max_surface_damage; }},
  };
  return c;
}

const std::vector<HistoryColumn<dem::Crack>> &crack_columns() {
  using C = dem::Crack;
  static const std::vector<HistoryColumn<C>> c = {
    {"time_s", "s", [](const C &k) { return k.time; }},
    {"creep_time_s", "s", [](const C &k) { return k.creep_time; }},
    {"x", "m", [](const C &k) { return k.position.x; }},
    {"y", "m", [](const C &k) { return k.position.y; }},
    {"z", "m", [](const C &k) { return k.position.z; }},
    {"nx", "1", [](const C &k) { return k.normal.x; }},
    {"ny", "1", [](const C &k) { return k.normal.y; }},
    {"nz", "1", [](const C &k) { return k.normal.z; }},
    {"mode", "0 tensile, 1 shear", [](const C &k) { return static_cast<double>(static_cast<int>(k.mode)); }, ColumnType::Int64},
    {"bond_radius_m", "m", [](const C &k) { return k.bond_radius; }},
    {"stage", "1", [](const C &k) { return static_cast<double>(k.stage); }, ColumnType::Int64},
    {"ball_i", "1", [](const C &k) { return static_cast<double>(k.ball_i); }, ColumnType::Int64},
    {"ball_j", "1", [](const C &k) { return static_cast<double>(k.ball_j); }, ColumnType::Int64},
  };
  return c;
}
// clang-format on

// ---- summary.json ----------------------------------------------------------------------------------

const char *fem_status_name(fem::RunStatus s) { return protocol::to_string(s); }

analysis::History read_run_history(const std::filesystem::path &dir, const std::string &engine, int bonds) {
  const bool dem = engine == "dem";
  const std::filesystem::path file = dir / "histories.h5";
  const Hdf5Table t = read_hdf5_table(file, engine);
  std::vector<std::string> need = {dem ? "creep_time" : "time", "stage",        "axial_stress",
                                   "confining_stress",          "axial_strain", "lateral_strain",
                                   "volumetric_strain"};
  if (dem) {
    need.push_back("cracks_tensile"), need.push_back("cracks_shear");
  } else {
    need.push_back("mean_damage");
  }
  for (const auto &col : need)
    if (!t.data.count(col)) throw UsageError(file.string() + ": /" + engine + " has no column " + col);
  analysis::History h;
  h.time = t.data.at(dem ? "creep_time" : "time");
  for (double s : t.data.at("stage")) h.stage.push_back(static_cast<int>(s));
  h.axial_stress = t.data.at("axial_stress");
  h.confining_stress = t.data.at("confining_stress");
  h.axial_strain = t.data.at("axial_strain");
  h.lateral_strain = t.data.at("lateral_strain");
  h.volumetric_strain = t.data.at("volumetric_strain");
  if (dem) {
    const auto &ct = t.data.at("cracks_tensile"), &cs = t.data.at("cracks_shear");
    for (std::size_t i = 0; i < ct.size(); ++i) h.damage.push_back(bonds > 0 ? (ct[i] + cs[i]) / bonds : 0);
  } else {
    h.damage = t.data.at("mean_damage");
  }
  return h;
}

namespace {

// One entry of a `stages` list (analysis/stages.h); the same keys for every engine. Strains and stresses
// in rock-mechanics signs; times in the engine's time (the DEM's creep time).
void write_stages(JsonWriter &j, const std::vector<analysis::StageSummary> &stages) {
  j.begin_array();
  for (const analysis::StageSummary &s : stages) {
    j.begin_object();
    j.field("index", s.index).field("name", s.name).field("kind", s.kind).field("samples", s.samples);
    j.field("start_time_s", s.start_time).field("end_time_s", s.end_time);
    j.field("duration_s", s.end_time - s.start_time);
    j.field("axial_stress_start_pa", s.axial_stress_start).field("axial_stress_end_pa", s.axial_stress_end);
    j.field("confining_stress_pa", s.confining_stress_end);
    j.field("axial_strain_start", s.axial_strain_start).field("axial_strain_end", s.axial_strain_end);
    j.field("lateral_strain_start", s.lateral_strain_start).field("lateral_strain_end", s.lateral_strain_end);
    j.field("volumetric_strain_start", s.volumetric_strain_start)
        .field("volumetric_strain_end", s.volumetric_strain_end);
    j.field("damage_start", s.damage_start).field("damage_end", s.damage_end);
    if (s.hold) {
      j.field("failed", s.failed);
      j.key("time_to_failure_s");
      if (s.failed) {
        j.value(s.time_to_failure);
      } else {
        j.null();
      }
      const analysis::CreepRates &r = s.rates;
      j.field("min_axial_strain_rate_per_s", r.min_axial);
      j.field("secondary_axial_strain_rate_per_s", r.secondary_axial);
      j.field("min_lateral_strain_rate_per_s", r.min_lateral);
      j.field("secondary_lateral_strain_rate_per_s", r.secondary_lateral);
      j.key("time_of_min_axial_rate_s");
      if (r.time_of_min_axial >= 0) {
        j.value(r.time_of_min_axial);
      } else {
        j.null();
      }
      j.key("volumetric_turning_point");
      if (s.turning.found) {
        j.begin_object();
        j.field("time_s", s.turning.time).field("volumetric_strain", s.turning.volumetric_strain);
        j.field("dilation_after", s.turning.dilation_after);
        j.end_object();
      } else {
        j.null();
      }
      j.key("damage_growth").begin_array();
      for (const analysis::GrowthPoint &g : s.damage_growth) {
        j.begin_object();
        j.field("t_over_tf", g.fraction).field("damage", g.value);
        j.end_object();
      }
      j.end_array();
    }
    j.end_object();
  }
  j.end_array();
}

}  // namespace

std::string summary_json(const RunSummary &s) {
  JsonWriter j;
  j.begin_object();
  j.field("case", s.case_name).field("engine", s.engine).field("status", s.status);
  j.field("code_version", std::string("rockcreep ") + version() + " (" + build_id() + ")");
  if (!s.error.empty()) j.field("error", s.error);
  j.field("wall_time_s", s.wall_time);
  if (s.dem) {
    const dem::Result &r = *s.dem;
    j.field("dem_status", dem::to_string(r.status));
    j.key("ucs_pa");
    if (r.confining_stress == 0) {
      j.value(r.peak_axial_stress);
    } else {
      j.null();  // a confined test has a peak stress, not a UCS
    }
    j.field("peak_axial_stress_pa", r.peak_axial_stress);
    j.field("axial_strain_at_peak", r.axial_strain_at_peak);
    j.field("confining_stress_pa", r.confining_stress);
    j.field("youngs_modulus_pa", r.youngs_modulus);
    j.field("poisson_ratio", r.poisson_ratio);
    j.field("porosity", r.porosity);
    j.field("porosity_interior", r.porosity_interior);  // 2 Rmax in from the lateral surface and the ends
    j.field("balls", r.balls);
    j.field("bonds", r.bonds_installed);
    if (!s.specimen_file.empty()) {
      j.key("specimen").begin_object();
      j.field("file", s.specimen_file).field("reused", s.specimen_reused);
      j.end_object();
    }
    j.field("floaters_grown", r.floaters_grown);
    j.field("floaters_removed", r.floaters_removed);
    j.field("floater_radius_growth", r.floater_growth);  // mean final / original radius of grown floaters
    j.field("coordination", r.coordination);             // 2 x ball-ball contacts / balls, at bonding
    j.field("bond_coordination", r.bond_coordination);   // 2 x bonds / balls
    j.field("timestep_s", r.timestep);
    j.field("cracks_tensile", r.cracks_tensile);
    j.field("cracks_shear", r.cracks_shear);
    j.field("cracks_total", r.cracks_tensile + r.cracks_shear);
    j.key("time_to_failure_s");
    if (s.dem_time_to_failure >= 0) {
      j.value(s.dem_time_to_failure);
    } else {
      j.null();
    }
    j.field("peak_deviatoric_stress_pa", r.peak_axial_stress - r.confining_stress);
    j.field("min_axial_strain_rate_per_s", r.min_axial_strain_rate);
    j.field("secondary_axial_strain_rate_per_s", r.secondary_axial_strain_rate);
    j.field("min_lateral_strain_rate_per_s", r.min_lateral_strain_rate);
    j.field("secondary_lateral_strain_rate_per_s", r.secondary_lateral_strain_rate);
    // Cracks of the hold that failed vs normalised creep time (seed Fig. 13); the last point includes
    // the collapse.
    j.field("creep_cracks_before_collapse", r.creep_cracks_before_collapse);
    j.field("creep_cracks_tensile_before_collapse", r.creep_cracks_tensile_before_collapse);
    j.field("creep_cracks_shear_before_collapse", r.creep_cracks_shear_before_collapse);
    j.field("collapse_cracks_tensile", r.collapse_cracks_tensile);
    j.field("collapse_cracks_shear", r.collapse_cracks_shear);
    j.key("crack_growth");
    j.begin_array();
    for (const auto &g : r.crack_growth) {
      j.begin_object();
      j.field("t_over_tf", g.fraction).field("tensile", g.tensile).field("shear", g.shear);
      j.end_object();
    }
    j.end_array();
    j.field("creep_steps", r.creep_steps);
    j.field("creep_mechanical_steps", r.creep_mechanical_steps);
    j.field("steps", r.steps);
    j.field("mechanical_time_s", r.mechanical_time);
    j.field("dem_wall_time_s", r.wall_time);
    j.field("history_samples", s.dem_samples);
    j.field("snapshots", s.dem_snapshots);
    // Per stage, from the history table (analysis/stages.h); damage is the broken-bond fraction.
    j.key("stages");
    write_stages(j, s.dem_stages);
  }
  if (s.fem) {
    const fem::Result &r = *s.fem;
    j.field("fem_status", fem_status_name(r.status));
    j.key("fem_time_to_failure_s");
    if (r.time_to_failure >= 0) {
      j.value(r.time_to_failure);
    } else {
      j.null();
    }
    j.field("fem_peak_axial_stress_pa", r.peak_axial_stress);
    j.field("fem_min_axial_strain_rate_per_s", r.min_axial_strain_rate);
    j.field("fem_secondary_axial_strain_rate_per_s", r.secondary_axial_strain_rate);
    j.field("fem_min_lateral_strain_rate_per_s", r.min_lateral_strain_rate);
    j.field("fem_secondary_lateral_strain_rate_per_s", r.secondary_lateral_strain_rate);
    j.field("fem_dofs", r.dofs);
    j.field("fem_steps", r.steps);
    j.field("fem_newton_iterations", r.newton_iterations);
    j.field("fem_linear_iterations", r.linear_iterations);
    j.field("fem_wall_time_s", r.wall_time);
    j.field("fem_history_samples", s.fem_samples);
    // Per stage, the same keys as the DEM's `stages`; damage is the mean damage.
    j.key("fem_stages");
    write_stages(j, s.fem_stages);
  }
  j.end_object();
  return j.str();
}

}  // namespace rockcreep::coupling
