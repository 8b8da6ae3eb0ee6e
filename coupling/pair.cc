#include "coupling/pair.h"

#include <cmath>

#include "coupling/json.h"
#include "coupling/report.h"
#include "coupling/version.h"
#include "io/atomic_file.h"

namespace rockcreep::coupling {

namespace fs = std::filesystem;

namespace {

// The stage a run ended in, -1 without samples.
int last_stage(const analysis::History &h) { return h.stage.empty() ? -1 : h.stage.back(); }

void ratio(JsonWriter &j, const std::string &key, double b, double a) {
  j.key(key);
  if (a > 0 && b > 0 && std::isfinite(a) && std::isfinite(b)) {
    j.value(b / a);
  } else {
    j.null();
  }
}

void turning(JsonWriter &j, const std::string &key, const analysis::TurningPoint &p, double T) {
  j.key(key);
  if (!p.found) {
    j.null();
    return;
  }
  j.begin_object();
  j.field("time_s", p.time).field("t_over_duration", T > 0 ? p.time / T : 0);
  j.field("volumetric_strain", p.volumetric_strain);
  j.end_object();
}

void nullable(JsonWriter &j, const std::string &key, double v) {
  j.key(key);
  if (v >= 0) {
    j.value(v);
  } else {
    j.null();
  }
}

}  // namespace

PairOutcome run_pair(const Case &c, const Engines &engines, const PairOptions &opts) {
  Case cd = c, cf = c;
  cd.engine = Engine::Dem;
  cf.engine = Engine::Fem;
  validate_case(cd, engines);
  validate_case(cf, engines);
  check_out_dir(opts.out, opts.overwrite);
  fs::create_directories(opts.out);
  for (const char *f : {"comparison.json", "comparison.png"}) {
    std::error_code ec;
    fs::remove(opts.out / f, ec);
  }
  PairOutcome p;
  RunOptions ro;
  ro.overwrite = true;  // the folders are this pair's (checked above)
  ro.progress = opts.progress;
  ro.stop = opts.stop;
  ro.specimens = opts.specimens;
  ro.out = opts.out / "dem";
  if (opts.progress) opts.progress("pair: the DEM into " + ro.out.string());
  p.dem = run_case(cd, engines, ro);
  if (p.dem.exit_status != 0) {
    p.exit_status = p.dem.exit_status;
    return p;
  }
  ro.out = opts.out / "fem";
  if (opts.progress) opts.progress("pair: the FEM into " + ro.out.string());
  p.fem = run_case(cf, engines, ro);
  if (p.fem.exit_status != 0) {
    p.exit_status = p.fem.exit_status;
    return p;
  }
  const int bonds = p.dem.summary.dem ? p.dem.summary.dem->bonds_installed : 0;
  const analysis::History hd = read_run_history(opts.out / "dem", "dem", bonds);
  const analysis::History hf = read_run_history(opts.out / "fem", "fem", 0);
  const bool dem_failed = p.dem.summary.status == "failed";
  const bool fem_failed = p.fem.summary.status == "failed";
  for (std::size_t k = 0; k < c.stages.size(); ++k) {
    const StageType t = c.stages[k].type;
    if (t != StageType::HoldDuration && t != StageType::HoldUntilFailure) continue;
    const int s = static_cast<int>(k);
    const double tfd = dem_failed && last_stage(hd) == s ? p.dem.summary.dem_time_to_failure : -1;
    const double tff = fem_failed && last_stage(hf) == s ? p.fem.summary.fem->time_to_failure : -1;
    PairedHold h;
    h.name = c.stages[k].stage.name;
    // The DEM's collapse at t_f is not creep (analysis::before_collapse).
    h.comparison =
        analysis::compare_holds(tfd > 0 ? analysis::before_collapse(hd, s, tfd) : hd, hf, s, tfd, tff);
    if (h.comparison.stage >= 0 && (h.comparison.duration_a > 0 || h.comparison.duration_b > 0))
      p.holds.push_back(h);
  }
  io::write_file_atomically(opts.out / "comparison.json", comparison_json(c, p));
  if (opts.progress) opts.progress("pair: wrote " + (opts.out / "comparison.json").string());
  if (opts.figure) {
    const fs::path script = report_script().parent_path() / "pair_figure.py";
    const int code = run_python(script, {opts.out.string()});
    if (code != 0) {
      if (opts.progress) opts.progress("pair: the figure could not be drawn (" + script.string() + ")");
      p.exit_status = 1;
    } else if (opts.progress) {
      opts.progress("pair: wrote " + (opts.out / "comparison.png").string());
    }
  }
  return p;
}

std::string comparison_json(const Case &c, const PairOutcome &p) {
  JsonWriter j;
  j.begin_object();
  j.field("case", c.name);
  j.field("code_version", std::string("rockcreep ") + version() + " (" + build_id() + ")");
  j.field("dem_status", p.dem.summary.status).field("fem_status", p.fem.summary.status);
  j.field("dem_run", "dem").field("fem_run", "fem");
  j.field("times", "DEM: creep time (its ramps take none); FEM: time; both from each hold's start");
  j.key("holds").begin_array();
  for (const PairedHold &h : p.holds) {
    const analysis::HoldComparison &x = h.comparison;
    j.begin_object();
    j.field("stage", x.stage).field("name", h.name);
    nullable(j, "dem_time_to_failure_s", x.t_f_a);
    nullable(j, "fem_time_to_failure_s", x.t_f_b);
    ratio(j, "time_to_failure_ratio", x.t_f_b, x.t_f_a);
    j.field("dem_duration_s", x.duration_a).field("fem_duration_s", x.duration_b);
    j.field("dem_min_axial_strain_rate_per_s", x.rates_a.min_axial);
    j.field("fem_min_axial_strain_rate_per_s", x.rates_b.min_axial);
    ratio(j, "min_axial_rate_ratio", x.rates_b.min_axial, x.rates_a.min_axial);
    j.field("dem_secondary_axial_strain_rate_per_s", x.rates_a.secondary_axial);
    j.field("fem_secondary_axial_strain_rate_per_s", x.rates_b.secondary_axial);
    ratio(j, "secondary_axial_rate_ratio", x.rates_b.secondary_axial, x.rates_a.secondary_axial);
    ratio(j, "min_lateral_rate_ratio", x.rates_b.min_lateral, x.rates_a.min_lateral);
    ratio(j, "secondary_lateral_rate_ratio", x.rates_b.secondary_lateral, x.rates_a.secondary_lateral);
    j.field("rms_log_axial_creep_strain", x.rms_log_axial);
    j.field("rms_log_lateral_creep_strain", x.rms_log_lateral);
    turning(j, "dem_volumetric_turning_point", x.turning_a, x.duration_a);
    turning(j, "fem_volumetric_turning_point", x.turning_b, x.duration_b);
    j.key("damage").begin_object();
    j.key("t_over_duration").begin_array();
    for (double f : x.fractions) j.value(f);
    j.end_array();
    j.key("dem_broken_bond_fraction").begin_array();
    for (double d : x.damage_a) j.value(d);
    j.end_array();
    j.key("fem_mean_damage").begin_array();
    for (double d : x.damage_b) j.value(d);
    j.end_array();
    j.end_object();
    j.end_object();
  }
  j.end_array();
  j.end_object();
  return j.str();
}

}  // namespace rockcreep::coupling
