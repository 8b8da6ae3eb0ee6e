#include "coupling/fit_fem.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>

#include "analysis/compare.h"
#include "analysis/line_fit.h"
#include "coupling/run_folder.h"
#include "coupling/version.h"
#include "fem/material_point.h"
#include "fem/run.h"
#include "fem/tao_least_squares.h"
#include "io/atomic_file.h"

namespace rockcreep::coupling {

namespace fs = std::filesystem;

namespace {

std::string fmt(const char *f, double a = 0, double b = 0, double c = 0, double d = 0, double e = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, a, b, c, d, e);
  return buf;
}

double wall_clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const double kFractions[] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
constexpr int kPoints = 9;
constexpr int kResidualsPerCurve = 2 + 3 * kPoints;  // t_f, min rate, then axial, lateral, damage

// Linear interpolation of y at time x (t increasing; clamped at the ends).
double at(const std::vector<double> &t, const std::vector<double> &y, double x) {
  if (t.empty()) return 0;
  if (x <= t.front()) return y.front();
  if (x >= t.back()) return y.back();
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  const double w = t[i] > t[i - 1] ? (x - t[i - 1]) / (t[i] - t[i - 1]) : 1;
  return y[i - 1] + w * (y[i] - y[i - 1]);
}

// One hold as both engines' residuals need it: time from the hold's start, creep strain since then
// (axial), dilation since then (minus lateral), the damage measure in [0, 1] at failure.
struct HoldCurve {
  std::vector<double> t, axial, dilation, damage;
  bool failed = false;
  double t_f = -1;
  double duration = 0;  // t_f, or the last time
  analysis::CreepRates rates;
};

// The stage's samples (analysis::hold_series), its damage times damage_scale, and its creep rates.
HoldCurve hold_curve(const analysis::History &h, int stage, bool failed, double t_f, double damage_scale) {
  HoldCurve c;
  analysis::HoldSeries s = analysis::hold_series(h, stage);
  c.t = std::move(s.t), c.axial = std::move(s.axial), c.dilation = std::move(s.dilation);
  c.damage = std::move(s.damage);
  for (double &d : c.damage) d *= damage_scale;
  c.failed = failed;
  c.t_f = failed ? (t_f > 0 ? t_f : (c.t.empty() ? -1 : c.t.back())) : -1;
  c.duration = c.failed ? c.t_f : (c.t.empty() ? 0 : c.t.back());
  if (c.t.size() >= 2) {
    std::vector<double> lateral(c.dilation.size());
    for (std::size_t i = 0; i < lateral.size(); ++i) lateral[i] = -c.dilation[i];
    c.rates = analysis::creep_rates(c.t, c.axial, lateral, c.failed ? c.t_f : -1, 0.05);
  }
  return c;
}

}  // namespace

// ---- DEM run folders ---------------------------------------------------------------------------------

void FemHistory::on_sample(const fem::HistorySample &s) {
  h.time.push_back(s.time), h.stage.push_back(s.stage), h.axial_stress.push_back(s.axial_stress);
  h.confining_stress.push_back(s.confining_stress), h.axial_strain.push_back(s.axial_strain);
  h.lateral_strain.push_back(s.lateral_strain), h.volumetric_strain.push_back(s.volumetric_strain);
  h.damage.push_back(s.mean_damage);
}

DemCurve load_dem_run(const fs::path &dir) {
  std::string name;
  std::error_code ec;
  for (const char *f : {"case.yaml", "histories.h5", "summary.json"})
    if (!fs::is_regular_file(dir / f, ec))
      throw UsageError("fit-fem: " + dir.string() + " is not a finished DEM run folder (no " + f + ")");
  Case c;
  try {
    c = load_case(dir / "case.yaml");
  } catch (const std::exception &e) {
    throw UsageError(std::string("fit-fem: ") + e.what());
  }
  YAML::Node summary;
  try {
    summary = YAML::LoadFile((dir / "summary.json").string());
  } catch (const std::exception &e) {
    throw UsageError("fit-fem: " + (dir / "summary.json").string() + ": " + e.what());
  }
  if (!summary["bonds"] || !summary["status"])
    throw UsageError("fit-fem: " + (dir / "summary.json").string() +
                     " is not a DEM run's summary (no bonds)");
  const int bonds = summary["bonds"].as<int>();
  const std::string status = summary["status"].as<std::string>();
  analysis::History h;
  try {
    h = read_run_history(dir, "dem", bonds);
  } catch (const UsageError &e) {
    throw UsageError(std::string("fit-fem: ") + e.what());
  } catch (const std::exception &e) {
    throw UsageError("fit-fem: " + (dir / "histories.h5").string() + ": " + e.what());
  }
  double t_f = -1;
  const YAML::Node tf = summary["time_to_failure_s"];
  if (tf && !tf.IsNull()) t_f = tf.as<double>();
  return dem_curve(dir, c, std::move(h), bonds, status == "failed", t_f);
}

DemCurve dem_curve(const fs::path &dir, const Case &c, analysis::History h, int bonds, bool failed,
                   double t_f) {
  try {
    h.check();
  } catch (const std::invalid_argument &e) {
    throw UsageError("fit-fem: " + dir.string() + ": " + e.what());
  }
  DemCurve d;
  d.dir = dir;
  d.c = c;
  d.name = !dir.filename().empty() ? dir.filename().string() : c.name;
  d.bonds = bonds;
  d.history = std::move(h);
  const analysis::History &hh = d.history;
  for (std::size_t k = 0; k < d.c.stages.size(); ++k) {
    const StageType t = d.c.stages[k].type;
    if (t != StageType::HoldDuration && t != StageType::HoldUntilFailure) continue;
    if (std::find(hh.stage.begin(), hh.stage.end(), static_cast<int>(k)) != hh.stage.end())
      d.hold = static_cast<int>(k);
  }
  if (d.hold < 0) throw UsageError("fit-fem: " + dir.string() + ": the run has no hold stage with samples");
  d.failed = failed && !hh.stage.empty() && hh.stage.back() == d.hold;
  if (d.failed) d.t_f = t_f > 0 ? t_f : analysis::time_to_failure(hh, d.hold);
  d.duration = d.failed ? d.t_f : analysis::time_to_failure(hh, d.hold);
  const fem::Stage &hs = d.c.fem.protocol.at(static_cast<std::size_t>(d.hold));
  d.sigma3 = hs.confining_pressure;
  d.sigma1 = hs.target_axial_stress;
  if (!(d.sigma1 > 0)) {  // a hold that keeps the previous stage's stress
    for (int k = d.hold - 1; k >= 0 && !(d.sigma1 > 0); --k)
      d.sigma1 = d.c.fem.protocol[static_cast<std::size_t>(k)].target_axial_stress;
  }
  std::vector<analysis::StageInfo> info;
  for (std::size_t k = 0; k < d.c.stages.size(); ++k)
    info.push_back({d.c.dem.protocol[k].name, yaml_name(d.c.stages[k].type), static_cast<int>(k) == d.hold});
  for (const auto &s : analysis::summarize_stages(hh, info, d.failed ? d.hold : -1, d.t_f))
    if (s.index == d.hold) d.summary = s;
  return d;
}

// ---- The fit -------------------------------------------------------------------------------------------

namespace {

struct ParameterSpec {
  std::string key;  // fem.*
  bool log_scale;
  double lower, upper;  // SI bounds
  double unit;          // linear keys: the scaled unit (SI per unit of x)
};

// The bounds lie within each key's range (case.cc), so that a fitted material reads back.
const std::vector<ParameterSpec> &parameter_specs() {
  static const std::vector<ParameterSpec> p = [] {
    const std::vector<ParameterSpec> specs = {
        {"fem.creep_rate", true, 1e-20, 1e2, 0},          {"fem.stress_sensitivity", true, 0.1, 200, 0},
        {"fem.creep_exponent", true, 1, 100, 0},          {"fem.creep_threshold", false, 0, 200e6, 5e6},
        {"fem.pressure_sensitivity", false, 0, 2.9, 0.2}, {"fem.dilatancy", false, 0, 2.9, 0.5},
        {"fem.primary_modulus", true, 1e7, 1e14, 0},      {"fem.primary_viscosity", true, 1e8, 1e22, 0},
        {"fem.damage_rate", true, 1e-20, 1e6, 0},         {"fem.damage_exponent", true, 1, 100, 0},
        {"fem.damage_power", true, 0.05, 50, 0},          {"fem.critical_damage", false, 0.05, 0.99, 0.05},
    };
    for (const ParameterSpec &s : specs) {
      const KeySpec *k = material_key(s.key);
      if (!k || !k->range.contains(s.lower) || !k->range.contains(s.upper))
        throw std::logic_error("fit-fem: the bounds of " + s.key + " leave the key's range");
    }
    return specs;
  }();
  return p;
}

const ParameterSpec &spec_of(const std::string &key) {
  for (const auto &s : parameter_specs())
    if (s.key == key) return s;
  std::string known;
  for (const auto &s : parameter_specs()) known += (known.empty() ? "" : ", ") + s.key;
  throw UsageError("fit-fem: --fit: '" + key + "' is not a fittable FEM key (one of: " + known + ")");
}

double get(const fem::Material &m, const std::string &key) {
  Case c;
  c.fem.material = m;
  return material_value(c, key);
}
void put(fem::Material &m, const std::string &key, double v) {
  Case c;
  c.fem.material = m;
  set_material_value(c, key, v);
  m = c.fem.material;
}

// The 0-D driver on one run's protocol up to its hold, with material m; the hold is cut at `limit`.
struct Simulated {
  analysis::History history;
  fem::Result result;
};
Simulated simulate(const DemCurve &d, const fem::Material &m, double limit) {
  fem::Config cfg = d.c.fem;
  cfg.material = m;
  cfg.protocol.resize(static_cast<std::size_t>(d.hold) + 1);
  fem::Stage &hold = cfg.protocol.back();
  hold.duration = std::min(hold.duration, limit);
  cfg.solver.max_time = std::numeric_limits<double>::max();
  FemHistory obs;
  // ARKODE steps by accuracy; the FEM's step cap (solver.max_timestep, a day) would only make a hold of
  // years slow. A hold gets at least 200 steps.
  fem::MaterialPointOptions mo;
  mo.max_step = std::max(cfg.solver.max_timestep, hold.duration / 200);
  if (!std::isfinite(mo.max_step)) mo.max_step = cfg.solver.max_timestep;
  Simulated s;
  s.result = fem::run_material_point(cfg, obs, mo);
  s.history = std::move(obs.h);
  return s;
}

// The FEM's damage measure: the damage grown in the hold over that grown by its failure (as the DEM's),
// or over the critical damage when it did not fail.
HoldCurve fem_hold(const DemCurve &d, const Simulated &s, double critical_damage) {
  const bool failed = s.result.status == fem::RunStatus::Failed && !s.history.stage.empty() &&
                      s.history.stage.back() == d.hold;
  const HoldCurve raw = hold_curve(s.history, d.hold, failed, s.result.time_to_failure, 1.0);
  const double last = raw.damage.empty() ? 0 : raw.damage.back();
  return hold_curve(s.history, d.hold, failed, s.result.time_to_failure,
                    failed && last > 0 ? 1 / last : 1 / critical_damage);
}

HoldCurve dem_hold(const DemCurve &d) {
  // bonds broken in the hold before the collapse (analysis::before_collapse), as a fraction of those
  // installed, then of those broken by the last sample before it
  const analysis::History h = d.failed ? analysis::before_collapse(d.history, d.hold, d.t_f) : d.history;
  const HoldCurve raw = hold_curve(h, d.hold, d.failed, d.t_f, 1.0);
  const double last = raw.damage.empty() ? 0 : raw.damage.back();
  return hold_curve(h, d.hold, d.failed, d.t_f, last > 0 ? 1 / last : 1.0);
}

double safe_log_ratio(double a, double b, double floor) {
  return std::log(std::max(a, floor) / std::max(b, floor));
}

// The residuals of one run (kResidualsPerCurve of them), and its comparison numbers.
void curve_residuals(const DemCurve &d, const HoldCurve &dem, const Simulated &s, double critical_damage,
                     double damage_tolerance, double *r, CurveComparison *cmp) {
  const HoldCurve f = fem_hold(d, s, critical_damage);
  const double lt = std::log(1.25), ll = std::log(1.5);
  if (f.t.size() < 2) {  // no hold: the FEM failed on the ramp
    for (int i = 0; i < kResidualsPerCurve; ++i) r[i] = 10;
    if (cmp) cmp->fem_t_f = 0;
    return;
  }
  const double T_dem = dem.duration, T_fem = f.duration;
  if (dem.failed) {
    r[0] = std::log(std::max(T_fem, 1e-3) / T_dem) / lt;  // an FEM that did not fail: its time limit
  } else {
    r[0] = f.failed ? std::log(T_dem / std::max(T_fem, 1e-3)) / lt : 0;
  }
  const double floor = 1e-9;
  r[1] = safe_log_ratio(f.rates.min_axial, dem.rates.min_axial, 1e-14) / ll;
  double rms = 0;
  for (int k = 0; k < kPoints; ++k) {
    const double tf = kFractions[k] * (dem.failed ? T_fem : T_dem), td = kFractions[k] * T_dem;
    const double la = safe_log_ratio(at(f.t, f.axial, tf), at(dem.t, dem.axial, td), floor);
    r[2 + k] = la / lt;
    r[2 + kPoints + k] = safe_log_ratio(at(f.t, f.dilation, tf), at(dem.t, dem.dilation, td), floor) / ll;
    r[2 + 2 * kPoints + k] = dem.failed && damage_tolerance > 0
                                 ? (at(f.t, f.damage, tf) - at(dem.t, dem.damage, td)) / damage_tolerance
                                 : 0;
    rms += la * la;
  }
  if (cmp) {
    cmp->fem_t_f = f.failed ? f.t_f : -1;
    cmp->fem_min_rate = f.rates.min_axial;
    cmp->fem_secondary_rate = f.rates.secondary_axial;
    cmp->fem_secondary_lateral = f.rates.secondary_lateral;
    cmp->rms_log_strain = std::sqrt(rms / kPoints);
  }
}

CurveComparison comparison_of(const DemCurve &d, const HoldCurve &dem, bool fitted) {
  CurveComparison c;
  c.name = d.name;
  c.fitted = fitted;
  c.sigma1 = d.sigma1, c.sigma3 = d.sigma3;
  c.dem_t_f = d.failed ? d.t_f : -1;
  c.dem_min_rate = dem.rates.min_axial;
  c.dem_secondary_rate = dem.rates.secondary_axial;
  c.dem_secondary_lateral = dem.rates.secondary_lateral;
  return c;
}

// E and nu over the middle of the loading ramp before the hold (tangent values).
bool ramp_elastic(const DemCurve &d, double &E, double &nu) {
  int ramp = -1;
  for (int k = d.hold - 1; k >= 0 && ramp < 0; --k)
    if (d.c.stages[static_cast<std::size_t>(k)].type == StageType::RampStress) ramp = k;
  if (ramp < 0) return false;
  const analysis::History &h = d.history;
  double s0 = std::numeric_limits<double>::quiet_NaN(), s1 = 0;
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h.stage[i] == ramp) {
      if (std::isnan(s0)) s0 = h.axial_stress[i];
      s1 = h.axial_stress[i];
    }
  std::vector<double> ea, sa, el;
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (h.stage[i] != ramp) continue;
    const double u = (h.axial_stress[i] - s0) / (s1 - s0);
    if (u < 0.3 || u > 0.7) continue;
    ea.push_back(h.axial_strain[i]), sa.push_back(h.axial_stress[i]), el.push_back(h.lateral_strain[i]);
  }
  const analysis::LineFit fe = analysis::fit_line(ea, sa), fl = analysis::fit_line(ea, el);
  if (!fe.ok || !fl.ok || !(fe.slope > 0)) return false;
  E = fe.slope, nu = -fl.slope;
  return true;
}

// The law's stress function g(x) of x = (s - threshold) / reference_ucs: exp(c x) - 1 or x^c.
double stress_function(bool exponential, double c, double x) {
  return exponential ? std::expm1(std::min(c * x, 700.0)) : std::pow(x, c);
}

// A start for (constant, exponent) of a law value ~ constant g(x): the exponent on a log grid that best
// explains ln(value) - ln g(x) as one constant over the runs (least squares), then that constant.
// False with fewer than two distinct x.
bool start_from_levels(const std::vector<double> &x, const std::vector<double> &value, bool exponential,
                       double lo, double hi, double &constant, double &exponent, double *misfit = nullptr) {
  if (x.size() < 2 || *std::max_element(x.begin(), x.end()) <= *std::min_element(x.begin(), x.end()) * 1.001)
    return false;
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 400; ++i) {
    const double c = lo * std::pow(hi / lo, i / 400.0);
    double mean = 0, var = 0;
    for (std::size_t k = 0; k < x.size(); ++k)
      mean += std::log(value[k]) - std::log(stress_function(exponential, c, x[k]));
    mean /= static_cast<double>(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double d = std::log(value[k]) - std::log(stress_function(exponential, c, x[k])) - mean;
      var += d * d;
    }
    if (var < best) best = var, exponent = c, constant = std::exp(mean);
  }
  if (misfit) *misfit = best;
  return std::isfinite(best);
}

std::string stress_text(double s) { return fmt("%.4g MPa", s / 1e6); }
std::string time_text(double t) { return t < 0 ? std::string("none") : fmt("%.4g s", t); }

std::string value_text(const std::string &key, double v) {
  const KeySpec *k = material_key(key);
  switch (k ? k->dimension : Dimension::Dimensionless) {
    case Dimension::Stress:
      return std::fabs(v) >= 1e9 ? fmt("%.6g GPa", v / 1e9) : fmt("%.6g MPa", v / 1e6);
    case Dimension::StrainRate:
      return fmt("%.6g 1/s", v);
    case Dimension::Viscosity:
      return fmt("%.6g Pa s", v);
    default:
      return fmt("%.6g", v);
  }
}

std::string today_utc() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", std::gmtime(&t));
  return buf;
}

YAML::Node comparison_node(const CurveComparison &c) {
  YAML::Node n;
  n["run"] = c.name;
  n["axial_stress"] = stress_text(c.sigma1);
  n["confining_stress"] = stress_text(c.sigma3);
  n["dem_time_to_failure"] = time_text(c.dem_t_f);
  n["fem_time_to_failure"] = time_text(c.fem_t_f);
  if (c.dem_t_f > 0 && c.fem_t_f > 0)
    n["time_to_failure_error"] = fmt("%+.1f%%", 100 * (c.fem_t_f / c.dem_t_f - 1));
  n["dem_min_axial_rate"] = fmt("%.4g 1/s", c.dem_min_rate);
  n["fem_min_axial_rate"] = fmt("%.4g 1/s", c.fem_min_rate);
  if (c.dem_min_rate > 0) n["min_rate_ratio"] = fmt("%.3f", c.fem_min_rate / c.dem_min_rate);
  n["dem_secondary_axial_rate"] = fmt("%.4g 1/s", c.dem_secondary_rate);
  n["fem_secondary_axial_rate"] = fmt("%.4g 1/s", c.fem_secondary_rate);
  n["dem_secondary_lateral_rate"] = fmt("%.4g 1/s", c.dem_secondary_lateral);
  n["fem_secondary_lateral_rate"] = fmt("%.4g 1/s", c.fem_secondary_lateral);
  n["rms_log_creep_strain"] = fmt("%.3f", c.rms_log_strain);
  return n;
}

}  // namespace

FitFemResult fit_fem(const FitFemOptions &opts) {
  if (opts.runs.empty()) throw UsageError("fit-fem: name at least one DEM run folder to fit");
  std::vector<DemCurve> runs, held;
  for (const auto &p : opts.runs) runs.push_back(load_dem_run(p));
  for (const auto &p : opts.predict) held.push_back(load_dem_run(p));
  return fit_fem(runs, held, opts);
}

FitFemResult fit_fem(const std::vector<DemCurve> &runs, const std::vector<DemCurve> &held,
                     const FitFemOptions &opts) {
  const double t0 = wall_clock();
  auto log = [&opts](const std::string &m) {
    if (opts.log) opts.log(m);
  };
  if (runs.empty()) throw UsageError("fit-fem: name at least one DEM run folder to fit");
  bool confined = false;
  for (const auto &d : runs) confined = confined || d.sigma3 > 0;

  FitFemResult res;
  fem::Material m = runs.front().c.fem.material;
  const fem::Material as_given = m;  // the run's material, before the start estimates
  if (!opts.stress_law.empty()) {
    if (opts.stress_law != "exponential" && opts.stress_law != "power")
      throw UsageError("fit-fem: --stress-law: '" + opts.stress_law + "' is not one of: exponential, power");
    m.stress_law = opts.stress_law == "power" ? fem::CreepStressLaw::Power : fem::CreepStressLaw::Exponential;
  }
  if (!opts.damage_law.empty()) {
    if (opts.damage_law != "exponential" && opts.damage_law != "power")
      throw UsageError("fit-fem: --damage-law: '" + opts.damage_law + "' is not one of: power, exponential");
    m.damage_law =
        opts.damage_law == "power" ? fem::DamageStressLaw::Power : fem::DamageStressLaw::Exponential;
  }
  // 1. Elastic constants from the ramps.
  double sum_e = 0, sum_nu = 0;
  int n_e = 0;
  for (const auto &d : runs) {
    double E, nu;
    if (ramp_elastic(d, E, nu)) sum_e += E, sum_nu += nu, ++n_e;
  }
  if (n_e > 0) {
    m.youngs_modulus = sum_e / n_e;
    m.poisson_ratio = sum_nu / n_e;
    log(fmt("fit-fem: elastic constants from %.0f ramps: E = %.4g GPa, nu = %.3f", n_e,
            m.youngs_modulus / 1e9, m.poisson_ratio));
  } else {
    log("fit-fem: no stress ramp before the holds: E and nu are held at the starting values");
  }
  res.youngs_modulus = m.youngs_modulus, res.poisson_ratio = m.poisson_ratio;

  // 2. Which keys move.
  std::vector<std::string> keys = opts.parameters;
  if (keys.empty()) {
    keys = {"fem.creep_rate",
            m.stress_law == fem::CreepStressLaw::Power ? "fem.creep_exponent" : "fem.stress_sensitivity",
            "fem.dilatancy",
            "fem.primary_modulus",
            "fem.primary_viscosity",
            "fem.damage_rate",
            "fem.damage_exponent",
            "fem.damage_power"};
    if (confined) keys.push_back("fem.pressure_sensitivity");
  }
  std::vector<const ParameterSpec *> free;
  for (const auto &k : keys) {
    const ParameterSpec &s = spec_of(k);
    if (std::find(free.begin(), free.end(), &s) != free.end())
      throw UsageError("fit-fem: --fit names " + k + " twice");
    free.push_back(&s);
  }
  // A start for the stress dependence from the levels (when its keys are free): a hold at constant stress
  // fails after about 1 / ((k + 1) B(s)) (damage), and creeps at about phi(s) (1 - beta/3) axially with
  // a dilation rate phi (1/2 + beta/3) (fem/LAW.md section 2); the optimiser refines from there.
  {
    auto is_free = [&](const char *k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); };
    const bool exp_damage = m.damage_law == fem::DamageStressLaw::Exponential;
    const bool exp_creep = m.stress_law == fem::CreepStressLaw::Exponential;
    // A hold that crept to failure in the DEM below the law's threshold would never move the law: the
    // start takes the threshold down to half the lowest such equivalent stress.
    auto threshold_for = [&](double mu) {
      double lowest = std::numeric_limits<double>::infinity();
      for (const auto &d : runs) {
        const double q = d.sigma1 - d.sigma3, p = (d.sigma1 + 2 * d.sigma3) / 3;
        if (d.failed) lowest = std::min(lowest, q - mu * p);
      }
      return std::isfinite(lowest) && lowest <= m.creep_threshold ? std::max(0.0, 0.5 * lowest)
                                                                  : m.creep_threshold;
    };
    std::vector<double> xs, tfs, rates, ratios;
    auto levels = [&](double mu, double threshold) {
      xs.clear(), tfs.clear(), rates.clear(), ratios.clear();
      for (const auto &d : runs) {
        const double q = d.sigma1 - d.sigma3, p = (d.sigma1 + 2 * d.sigma3) / 3;
        const double x = (q - mu * p - threshold) / m.reference_ucs;
        if (!(x > 0) || !d.failed) continue;
        const HoldCurve h = dem_hold(d);
        if (!(h.rates.secondary_axial > 0) || !(h.rates.secondary_lateral > 0)) continue;
        xs.push_back(x), tfs.push_back(1 / d.t_f), rates.push_back(h.rates.secondary_axial);
        ratios.push_back(h.rates.secondary_lateral / h.rates.secondary_axial);
      }
    };
    double c = 0, e = 0;
    // With confined runs, the pressure sensitivity that best puts every run's t_f on one curve of the
    // equivalent stress (0 to 2.5 in steps of 0.02).
    if (confined && is_free("fem.pressure_sensitivity")) {
      double best = std::numeric_limits<double>::infinity(), best_mu = m.pressure_sensitivity;
      for (int i = 0; i <= 125; ++i) {
        const double mu = 0.02 * i;
        levels(mu, threshold_for(mu));
        double misfit;
        if (xs.size() == runs.size() && start_from_levels(xs, tfs, exp_damage, 1, 100, c, e, &misfit) &&
            misfit < best)
          best = misfit, best_mu = mu;
      }
      if (std::isfinite(best)) {
        m.pressure_sensitivity = best_mu;
        log(fmt("fit-fem: start from the confined runs' t_f: pressure_sensitivity %.3g", best_mu));
      }
    }
    const double threshold = threshold_for(m.pressure_sensitivity);
    if (threshold != m.creep_threshold) {
      log(
          fmt("fit-fem: a failed hold's equivalent stress is below the law's threshold (%.4g MPa): the "
              "threshold starts at %.4g MPa, half the lowest",
              m.creep_threshold / 1e6, threshold / 1e6));
      m.creep_threshold = threshold;
    }
    levels(m.pressure_sensitivity, m.creep_threshold);
    if (is_free("fem.damage_rate") && is_free("fem.damage_exponent") &&
        start_from_levels(xs, tfs, exp_damage, 1, 100, c, e)) {
      m.damage_exponent = e;
      m.damage_rate = c / (m.damage_power + 1);
      log(fmt("fit-fem: start from the levels' t_f: damage_rate %.4g 1/s, damage_exponent %.4g",
              m.damage_rate, e));
    }
    if (is_free("fem.dilatancy") && !ratios.empty()) {
      double rho = 0;
      for (double r : ratios) rho += r / ratios.size();
      m.dilatancy = std::clamp(3 * (rho - 0.5) / (1 + rho), 0.0, 2.9);
      log(fmt("fit-fem: start from the levels' lateral/axial rates (%.3g): dilatancy %.4g", rho,
              m.dilatancy));
    }
    const char *sens = exp_creep ? "fem.stress_sensitivity" : "fem.creep_exponent";
    if (is_free("fem.creep_rate") && is_free(sens) &&
        start_from_levels(xs, rates, exp_creep, exp_creep ? 0.5 : 0.5, exp_creep ? 200 : 50, c, e)) {
      (exp_creep ? m.stress_sensitivity : m.creep_exponent) = e;
      m.creep_rate = c / std::max(0.05, 1 - m.dilatancy / 3);
      log(fmt("fit-fem: start from the levels' secondary rates: creep_rate %.4g 1/s, ", m.creep_rate) + sens +
          fmt(" %.4g", e));
    }
  }
  const fem::Material start = m;
  for (const auto &s : parameter_specs()) {
    FittedParameter p;
    p.key = s.key;
    p.log_scale = s.log_scale;
    p.start = p.value = get(start, s.key);
    p.material = get(as_given, s.key);
    p.fitted = std::find(free.begin(), free.end(), &s) != free.end();
    if (!p.fitted) {
      if (s.key == "fem.pressure_sensitivity" && !confined)
        p.why_held = "no fitted run is confined: confinement alone determines it";
      else if ((s.key == "fem.creep_exponent" && m.stress_law != fem::CreepStressLaw::Power) ||
               (s.key == "fem.stress_sensitivity" && m.stress_law == fem::CreepStressLaw::Power))
        p.why_held = "not used by this stress law";
      else
        p.why_held = "not fitted (name it in --fit to fit it)";
    }
    if (p.fitted && s.log_scale && !(p.start > 0))
      throw UsageError("fit-fem: " + s.key + " starts at " + value_text(s.key, p.start) +
                       ": a key fitted in ln must start above 0");
    res.parameters.push_back(p);
  }
  const int n = static_cast<int>(free.size());
  auto to_material = [&](const std::vector<double> &x) {
    fem::Material mm = m;
    for (int i = 0; i < n; ++i) {
      const ParameterSpec &s = *free[i];
      const double p0 = get(start, s.key);
      put(mm, s.key, s.log_scale ? p0 * std::exp(x[i]) : p0 + x[i] * s.unit);
    }
    return mm;
  };
  std::vector<double> x0(n, 0.0), lo(n), hi(n);
  for (int i = 0; i < n; ++i) {
    const ParameterSpec &s = *free[i];
    const double p0 = get(start, s.key);
    lo[i] = s.log_scale ? std::log(s.lower / p0) : (s.lower - p0) / s.unit;
    hi[i] = s.log_scale ? std::log(s.upper / p0) : (s.upper - p0) / s.unit;
    if (lo[i] > 0 || hi[i] < 0)
      throw UsageError("fit-fem: " + s.key + " starts at " + value_text(s.key, p0) + ", outside [" +
                       value_text(s.key, s.lower) + ", " + value_text(s.key, s.upper) + "]");
  }
  std::vector<HoldCurve> dem_curves;
  for (const auto &d : runs) dem_curves.push_back(dem_hold(d));
  const int m_res = static_cast<int>(runs.size()) * kResidualsPerCurve;
  // A hold the FEM does not fail within 30 x the DEM's t_f counts as not failing.
  auto limit_of = [](const DemCurve &d) { return d.failed ? 30 * d.t_f : d.duration; };
  int evaluations = 0;
  auto residual = [&](const std::vector<double> &x, std::vector<double> &r) {
    const fem::Material mm = to_material(x);
    r.assign(static_cast<std::size_t>(m_res), 0.0);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      double *rk = r.data() + k * kResidualsPerCurve;
      try {
        const Simulated s = simulate(runs[k], mm, limit_of(runs[k]));
        curve_residuals(runs[k], dem_curves[k], s, mm.critical_damage, opts.damage_tolerance, rk, nullptr);
      } catch (const std::exception &) {  // the integrator gave up on this law: as bad as it gets
        for (int i = 0; i < kResidualsPerCurve; ++i) rk[i] = 10;
      }
    }
    ++evaluations;
  };
  std::vector<double> r0;
  const double e0 = wall_clock();
  residual(x0, r0);
  std::int64_t steps0 = 0;
  for (const auto &d : runs) steps0 += simulate(d, to_material(x0), limit_of(d)).result.steps;
  log(fmt("fit-fem: one evaluation (%.0f curves on the 0-D driver, %.0f steps) takes %.3g s", runs.size(),
          static_cast<double>(steps0), (wall_clock() - e0) / 2));
  double n0 = 0;
  for (double v : r0) n0 += v * v;
  res.start_norm = std::sqrt(n0);
  log(fmt("fit-fem: %.0f runs, %.0f residuals, %.0f parameters; |r| at the start %.4g", runs.size(), m_res, n,
          res.start_norm));
  fem::TaoLeastSquaresOptions to;
  to.max_evaluations = opts.max_evaluations;
  to.initial_radius = 0.5;
  const fem::TaoLeastSquaresResult tr = fem::tao_least_squares(
      residual, x0, lo, hi, m_res, to, [&](int it, double norm, const std::vector<double> &x) {
        std::string line =
            fmt("fit-fem: iteration %.0f, %.0f evaluations, |r| = %.5g:", it, evaluations, norm);
        const fem::Material mm = to_material(x);
        for (int i = 0; i < n; ++i)
          line += " " + free[i]->key.substr(4) + " " + value_text(free[i]->key, get(mm, free[i]->key));
        log(line);
      });
  res.tao_reason = tr.reason;
  res.evaluations = evaluations;
  res.residual_norm = tr.norm;
  res.residuals = m_res;
  res.material = to_material(tr.x);
  log("fit-fem: TAO " + tr.reason +
      fmt(" after %.0f evaluations: |r| %.4g -> %.4g", evaluations, res.start_norm, tr.norm));

  // 3. Uncertainty from the Jacobian at the optimum.
  {
    Eigen::MatrixXd J(m_res, n);
    const double h = 1e-3;
    for (int i = 0; i < n; ++i) {
      std::vector<double> xp = tr.x, xm = tr.x, rp, rm;
      xp[i] += h, xm[i] -= h;
      residual(xp, rp);
      residual(xm, rm);
      for (int k = 0; k < m_res; ++k) J(k, i) = (rp[k] - rm[k]) / (2 * h);
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd sv = svd.singularValues();
    const Eigen::MatrixXd V = svd.matrixV();
    // The residuals are in tolerances: a scatter below one tolerance is no better known than one.
    const double s2 = std::max(1.0, m_res > n ? tr.norm * tr.norm / (m_res - n) : 1.0);
    const double smax = sv.size() > 0 ? sv(0) : 0;
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < sv.size(); ++k) {
      if (sv(k) > 1e-12 * smax) cov += s2 / (sv(k) * sv(k)) * V.col(k) * V.col(k).transpose();
      res.singular_values.push_back(sv(k));
      if (!(sv(k) > 1e-3 * smax) || !(sv(k) > 0.1)) {
        std::string words =
            fmt("singular value %.3g (%.2g of the largest):", sv(k), smax > 0 ? sv(k) / smax : 0);
        for (int i = 0; i < n; ++i)
          if (std::fabs(V(i, k)) > 0.2) words += fmt(" %+.2f ", V(i, k)) + free[i]->key.substr(4);
        res.undetermined.push_back(words);
      }
    }
    res.correlation.assign(n, std::vector<double>(n, 0.0));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        res.correlation[i][j] =
            cov(i, i) > 0 && cov(j, j) > 0 ? cov(i, j) / std::sqrt(cov(i, i) * cov(j, j)) : 0;
    for (int i = 0; i < n; ++i) {
      for (auto &p : res.parameters)
        if (p.key == free[i]->key) {
          p.value = get(res.material, p.key);
          p.error = std::sqrt(std::max(0.0, cov(i, i)));
          bool in_null = false;
          for (int k = 0; k < sv.size(); ++k)
            if ((!(sv(k) > 1e-3 * smax) || !(sv(k) > 0.1)) && std::fabs(V(i, k)) > 0.2) in_null = true;
          p.determined = !in_null && p.error <= 1;
        }
    }
  }

  // 4. Fitted and held-out runs with the fitted law.
  auto compare = [&](const DemCurve &d, bool fitted) {
    const HoldCurve dem = dem_hold(d);
    CurveComparison c = comparison_of(d, dem, fitted);
    std::vector<double> r(kResidualsPerCurve);
    const Simulated s = simulate(d, res.material, limit_of(d));
    curve_residuals(d, dem, s, res.material.critical_damage, opts.damage_tolerance, r.data(), &c);
    return c;
  };
  for (const auto &d : runs) res.curves.push_back(compare(d, true));
  for (const auto &d : held) res.curves.push_back(compare(d, false));
  for (const auto &c : res.curves) {
    std::string line = "fit-fem: " + std::string(c.fitted ? "fitted   " : "predicted") + " " + c.name +
                       ": t_f DEM " + time_text(c.dem_t_f) + ", FEM " + time_text(c.fem_t_f);
    if (c.dem_t_f > 0 && c.fem_t_f > 0) line += fmt(" (%+.1f%%)", 100 * (c.fem_t_f / c.dem_t_f - 1));
    line += fmt("; min axial rate DEM %.3g, FEM %.3g 1/s (x%.2f); RMS ln creep strain %.3f", c.dem_min_rate,
                c.fem_min_rate, c.dem_min_rate > 0 ? c.fem_min_rate / c.dem_min_rate : 0, c.rms_log_strain);
    log(line);
  }

  // 5. The 3D cylinder on the first fitted run.
  if (opts.confirm_3d) {
    const DemCurve &d = runs.front();
    fem::Config cfg = d.c.fem;
    cfg.material = res.material;
    cfg.protocol.resize(static_cast<std::size_t>(d.hold) + 1);
    cfg.protocol.back().duration = std::min(cfg.protocol.back().duration, limit_of(d));
    cfg.mesh.refinements = opts.refinements_3d;
    cfg.solver.max_time = std::max(cfg.solver.max_time, 1.01 * limit_of(d));
    cfg.solver.max_timestep = std::max(cfg.solver.max_timestep, limit_of(d) / 400);
    cfg.mesh.bonded_ends = false;
    FemHistory obs;
    log(fmt("fit-fem: 3D check: the cylinder (refinements %.0f, frictionless ends) on ",
            opts.refinements_3d) +
        d.name);
    Simulated s3;
    s3.result = fem::run(cfg, obs);
    s3.history = std::move(obs.h);
    const HoldCurve dem = dem_hold(d);
    res.curve_3d = comparison_of(d, dem, true);
    std::vector<double> r(kResidualsPerCurve);
    curve_residuals(d, dem, s3, res.material.critical_damage, opts.damage_tolerance, r.data(), &res.curve_3d);
    res.t_f_0d_for_3d = res.curves.front().fem_t_f;
    res.confirmed_3d = true;
    log("fit-fem: 3D check: t_f " + time_text(res.curve_3d.fem_t_f) + " (0-D " +
        time_text(res.t_f_0d_for_3d) + ", DEM " + time_text(res.curve_3d.dem_t_f) +
        fmt("), min axial rate %.3g 1/s (0-D %.3g)", res.curve_3d.fem_min_rate,
            res.curves.front().fem_min_rate));
  }
  res.wall_time = wall_clock() - t0;

  // 6. The material file.
  if (!opts.out.empty()) {
    YAML::Node root = YAML::Load(resolved_yaml(runs.front().c))["material"];
    root["name"] = root["name"].as<std::string>() + "_fem_fit";
    YAML::Node femn = root["fem"];
    femn["youngs_modulus"] = value_text("fem.youngs_modulus", res.material.youngs_modulus);
    femn["poisson_ratio"] = fmt("%.4g", res.material.poisson_ratio);
    femn["stress_law"] = res.material.stress_law == fem::CreepStressLaw::Power ? "power" : "exponential";
    femn["damage_law"] = res.material.damage_law == fem::DamageStressLaw::Power ? "power" : "exponential";
    for (const auto &p : res.parameters) femn[p.key.substr(4)] = value_text(p.key, get(res.material, p.key));
    YAML::Node rec;
    rec["tool"] = std::string("rockcreep ") + version() + " (" + build_id() + ") fit-fem";
    rec["date"] = today_utc();
    rec["driver"] = "0-D material point (SUNDIALS ARKODE), PETSc TAO " + std::string("pounders");
    for (const auto &d : runs) rec["fitted_runs"].push_back(d.dir.string());
    for (const auto &d : held) rec["predicted_runs"].push_back(d.dir.string());
    rec["elastic_from_ramps"] = fmt("E %.4g GPa, nu %.4g", res.youngs_modulus / 1e9, res.poisson_ratio);
    rec["damage_tolerance"] = opts.damage_tolerance > 0 ? fmt("%.3g", opts.damage_tolerance) : "off";
    rec["damage_map"] =
        "d_DEM = bonds broken since the hold's start / bonds broken in the hold before the collapse; "
        "compared with the FEM's damage grown since the hold's start / grown by its failure";
    rec["residuals"] = res.residuals;
    rec["evaluations"] = res.evaluations;
    rec["tao_reason"] = res.tao_reason;
    rec["residual_norm_start"] = fmt("%.4g", res.start_norm);
    rec["residual_norm"] = fmt("%.4g", res.residual_norm);
    rec["residual_rms"] = fmt("%.4g", res.residual_norm / std::sqrt(static_cast<double>(res.residuals)));
    for (const auto &p : res.parameters) {
      YAML::Node row;
      row["key"] = p.key;
      if (p.material != p.start) row["material"] = value_text(p.key, p.material);  // before the estimates
      row["start"] = value_text(p.key, p.start);
      row["value"] = value_text(p.key, get(res.material, p.key));
      if (p.fitted) {
        row["standard_error"] = p.log_scale ? fmt("x/ %.4g", std::exp(p.error))
                                            : value_text(p.key, p.error * spec_of(p.key).unit);
        row["determined"] = p.determined;
      } else {
        row["held"] = p.why_held;
      }
      rec["parameters"].push_back(row);
    }
    for (double s : res.singular_values) rec["singular_values"].push_back(fmt("%.4g", s));
    for (const auto &u : res.undetermined) rec["undetermined_directions"].push_back(u);
    for (int i = 0; i < n; ++i) {
      YAML::Node row;
      for (int j = 0; j < n; ++j) row[free[j]->key.substr(4)] = fmt("%.2f", res.correlation[i][j]);
      rec["correlation"][free[i]->key.substr(4)] = row;
    }
    for (const auto &c : res.curves) rec[c.fitted ? "fitted" : "predicted"].push_back(comparison_node(c));
    if (res.confirmed_3d) {
      YAML::Node c3 = comparison_node(res.curve_3d);
      c3["refinements"] = opts.refinements_3d;
      c3["fem_0d_time_to_failure"] = time_text(res.t_f_0d_for_3d);
      rec["check_3d"] = c3;
    }
    rec["wall_time"] = fmt("%.1f s", res.wall_time);
    root["fem_fit"] = rec;
    YAML::Emitter e;
    e << root;
    io::write_file_atomically(opts.out, "# Written by `rockcreep fit-fem`: the material of " +
                                            runs.front().dir.string() +
                                            " with the FEM law fitted to the DEM runs in `fem_fit`.\n" +
                                            std::string(e.c_str()) + "\n");
    log("fit-fem: wrote " + opts.out.string());
  }
  return res;
}

}  // namespace rockcreep::coupling
