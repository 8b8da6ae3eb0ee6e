#include "coupling/validate.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

#include "analysis/creep.h"
#include "analysis/creep_laws.h"
#include "analysis/stages.h"
#include "coupling/calibrate.h"
#include "coupling/json.h"
#include "coupling/report.h"
#include "coupling/runner.h"
#include "coupling/schema.h"
#include "coupling/study.h"
#include "coupling/study_run.h"
#include "coupling/units.h"
#include "coupling/version.h"
#include "io/atomic_file.h"
#include "validation/mohr_coulomb.h"
#ifdef ROCKCREEP_HAVE_FEM
#include "coupling/fit_fem.h"
#include "fem/material_point.h"
#endif

namespace rockcreep::coupling {

namespace fs = std::filesystem;
using validation::LabKind;

namespace {

constexpr double kDeg = 0.017453292519943295;
constexpr double kYear = 31557600.0;

std::string fmt(const char *f, double a = 0, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// ---- The suite file ----------------------------------------------------------------------------------

[[noreturn]] void fail(const fs::path &file, const YAML::Node &n, const std::string &key,
                       const std::string &what) {
  throw CaseError(file.string(), line_of(n), key, what);
}

void check_keys(const fs::path &file, const YAML::Node &n, const std::string &prefix,
                const std::vector<std::string> &allowed) {
  if (!n.IsMap()) fail(file, n, prefix.empty() ? "(document)" : prefix, "expected a mapping");
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    const std::string near = nearest(k, allowed);
    fail(file, it->first, prefix.empty() ? k : prefix + "." + k,
         "unknown key" + (near.empty() ? std::string() : " (did you mean '" + near + "'?)"));
  }
}

double quantity(const fs::path &file, const YAML::Node &n, const std::string &key, Dimension d) {
  if (!n.IsScalar()) fail(file, n, key, std::string("expected a ") + dimension_name(d));
  try {
    return parse_quantity(n.Scalar(), d).value;
  } catch (const UnitError &e) {
    fail(file, n, key, e.what());
  }
}

double positive(const fs::path &file, const YAML::Node &n, const std::string &key, Dimension d) {
  const double v = quantity(file, n, key, d);
  if (!(v > 0) || !std::isfinite(v)) fail(file, n, key, "must be > 0");
  return v;
}

int integer(const fs::path &file, const YAML::Node &n, const std::string &key, int lo, int hi) {
  int v = 0;
  try {
    v = n.as<int>();
  } catch (const std::exception &) {
    fail(file, n, key, "expected an integer");
  }
  if (v < lo || v > hi)
    fail(file, n, key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

std::string text(const fs::path &file, const YAML::Node &n, const std::string &key) {
  if (!n.IsScalar()) fail(file, n, key, "expected a text");
  return n.Scalar();
}

const SuiteDataset *find_dataset(const ValidationSuite &s, const std::string &name) {
  for (const auto &d : s.datasets)
    if (d.name == name) return &d;
  return nullptr;
}

std::vector<std::string> test_ids(const validation::LabData &d) {
  std::vector<std::string> ids;
  for (const auto &t : d.strength) ids.push_back(t.test);
  for (const auto &t : d.summaries) ids.push_back(t.test);
  for (const auto &t : d.fatigue) ids.push_back(t.test);
  for (const auto &t : d.curves) ids.push_back(t.test);
  return ids;
}

std::vector<TestSelection> read_selection(const ValidationSuite &s, const YAML::Node &n,
                                          const std::string &key, bool strength) {
  std::vector<TestSelection> out;
  const auto one = [&](const YAML::Node &m, const std::string &k) {
    check_keys(s.file, m, k, {"dataset", "tests", "sigma3_min", "sigma3_max"});
    TestSelection t;
    t.line = line_of(m);
    if (!m["dataset"]) fail(s.file, m, k + ".dataset", "is required: the name of one of `datasets`");
    t.dataset = text(s.file, m["dataset"], k + ".dataset");
    const SuiteDataset *d = find_dataset(s, t.dataset);
    if (!d) {
      std::vector<std::string> names;
      for (const auto &x : s.datasets) names.push_back(x.name);
      const std::string near = nearest(t.dataset, names);
      fail(s.file, m["dataset"], k + ".dataset",
           "'" + t.dataset + "' is not a dataset of this suite" +
               (near.empty() ? std::string() : " (did you mean '" + near + "'?)"));
    }
    const LabKind kind = d->data.kind;
    if (strength && kind != LabKind::Strength)
      fail(s.file, m["dataset"], k + ".dataset",
           "'" + t.dataset + "' holds " + validation::to_string(kind) + " data, not strength tests");
    if (!strength && kind != LabKind::CreepSummary && kind != LabKind::StaticFatigue &&
        kind != LabKind::CreepCurve)
      fail(s.file, m["dataset"], k + ".dataset",
           "'" + t.dataset + "' holds " + validation::to_string(kind) +
               " data; creep steps take creep_summary, creep_curve or static_fatigue datasets");
    if (m["tests"]) {
      const YAML::Node l = m["tests"];
      if (!l.IsSequence() || l.size() == 0)
        fail(s.file, l, k + ".tests", "expected a non-empty list of test ids");
      const std::vector<std::string> ids = test_ids(d->data);
      for (std::size_t i = 0; i < l.size(); ++i) {
        const std::string id = text(s.file, l[i], k + ".tests[" + std::to_string(i) + "]");
        if (std::find(ids.begin(), ids.end(), id) == ids.end())
          fail(s.file, l[i], k + ".tests[" + std::to_string(i) + "]",
               "'" + id + "' is not a test of " + d->file.string() + " (tests: " +
                   (ids.size() > 8 ? ids.front() + " ... " + ids.back() : [&] {
                     std::string a;
                     for (const auto &x : ids) a += (a.empty() ? "" : ", ") + x;
                     return a;
                   }()) +
                   ")");
        t.tests.push_back(id);
      }
    }
    if (m["sigma3_min"])
      t.sigma3_min = quantity(s.file, m["sigma3_min"], k + ".sigma3_min", Dimension::Stress);
    if (m["sigma3_max"])
      t.sigma3_max = quantity(s.file, m["sigma3_max"], k + ".sigma3_max", Dimension::Stress);
    if (t.sigma3_max < t.sigma3_min) fail(s.file, m, k, "sigma3_max is below sigma3_min");
    out.push_back(t);
  };
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) one(n[i], key + "[" + std::to_string(i) + "]");
  } else {
    one(n, key);
  }
  return out;
}

std::vector<std::uint64_t> read_seed_list(const fs::path &file, const YAML::Node &n, const std::string &key) {
  if (!n.IsSequence() || n.size() == 0) fail(file, n, key, "expected a non-empty list of seeds, e.g. [1, 2]");
  std::vector<std::uint64_t> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    std::uint64_t v = 0;
    try {
      const long long x = n[i].as<long long>();
      if (x < 1) throw std::invalid_argument("");
      v = static_cast<std::uint64_t>(x);
    } catch (const std::exception &) {
      fail(file, n[i], key + "[" + std::to_string(i) + "]", "expected a seed >= 1");
    }
    out.push_back(v);
  }
  return out;
}

// A lab creep curve as a creep-test summary: its creep stage is the last stage (of the `stage` column)
// with at least five samples whose sigma1 stays within 2% of its mean; rates from analysis::creep_rates on
// that stage. The test failed in it when it is the test's last stage and the axial rate over its last 5% of
// time is at least three times the minimum rate (tertiary creep); then t_f is its last time, otherwise
// the stage's duration is a run-out ("no failure by").
std::optional<validation::CreepSummary> curve_summary(const validation::CreepCurve &c, std::string &why,
                                                      double &t_min) {
  std::map<int, std::vector<const validation::CreepCurveSample *>> stages;
  for (const auto &x : c.samples) stages[x.stage].push_back(&x);
  const validation::CreepCurveSample *none = nullptr;
  int chosen = -1;
  for (const auto &[k, v] : stages) {
    if (v.size() < 5) continue;
    double lo = 1e300, hi = -1e300, sum = 0;
    for (const auto *x : v) lo = std::min(lo, x->sigma1), hi = std::max(hi, x->sigma1), sum += x->sigma1;
    if (sum > 0 && hi - lo <= 0.02 * sum / v.size()) chosen = k;
  }
  (void)none;
  if (chosen < 0) {
    why = "no creep stage (a stage of five samples or more at constant sigma1, within 2%)";
    return std::nullopt;
  }
  const auto &v = stages.at(chosen);
  std::vector<double> t, ax, lat;
  bool has_lat = true;
  double s1 = 0, s3 = 0;
  for (const auto *x : v) {
    t.push_back(x->time - v.front()->time), ax.push_back(x->axial_strain);
    has_lat = has_lat && std::isfinite(x->lateral_strain);
    lat.push_back(std::isfinite(x->lateral_strain) ? x->lateral_strain : 0.0);
    s1 += x->sigma1 / v.size(), s3 += x->sigma3 / v.size();
  }
  const double T = t.back();
  if (!(T > 0)) {
    why = "its creep stage has no duration";
    return std::nullopt;
  }
  const analysis::CreepRates r = analysis::creep_rates(t, ax, lat, 0.05);
  if (!(r.min_axial > 0)) {
    why = "its creep stage has no positive axial creep rate";
    return std::nullopt;
  }
  // The rate over the last 5% of the stage
  std::size_t i0 = t.size() - 1;
  while (i0 > 0 && t[i0] > 0.95 * T) --i0;
  const double end_rate = t.back() > t[i0] ? (ax.back() - ax[i0]) / (t.back() - t[i0]) : 0.0;
  const bool last_stage = chosen == stages.rbegin()->first;
  validation::CreepSummary out;
  out.test = c.test, out.sigma1 = s1, out.sigma3 = s3;
  out.min_axial_rate = r.min_axial;
  if (has_lat && r.min_lateral > 0) out.min_lateral_rate = r.min_lateral;
  if (last_stage && end_rate >= 3 * r.min_axial)
    out.time_to_failure = T;
  else
    out.no_failure_by = T;
  out.line = v.front()->line;
  t_min = r.time_of_min_axial;
  return out;
}

}  // namespace

ValidationSuite load_suite(const fs::path &file) {
  ValidationSuite s;
  s.file = file;
  s.name = file.stem().string();
  const std::string txt = read_input_file(file, file.string(), 1, "(file)", "suite file");
  const YAML::Node root = load_yaml_text(txt, file.string());
  if (root.IsNull()) throw CaseError(file.string(), 1, "(document)", "the suite file is empty");
  check_keys(file, root, "",
             {"name", "title", "base_case", "quick", "datasets", "calibrate_on", "predict", "uniaxial_up_to",
              "calibration", "seeds", "fem_fit", "dem", "tolerances", "jobs"});
  const fs::path dir = file.parent_path();
  if (root["name"]) s.name = text(file, root["name"], "name");
  for (char ch : s.name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
      fail(file, root["name"], "name", "'" + s.name + "': letters, digits, '_' and '-' only");
  s.title = root["title"] ? text(file, root["title"], "title") : s.name;
  if (!root["base_case"])
    fail(file, root, "base_case", "is required: the case whose specimen and material the runs use");
  s.base_case_file = (dir / text(file, root["base_case"], "base_case")).lexically_normal();
  s.base = load_case(s.base_case_file);
  if (!runs_dem(s.base.engine))
    fail(file, root["base_case"], "base_case", "the base case must run the DEM (engine: dem or both)");
  if (root["quick"]) {
    s.quick = dir / text(file, root["quick"], "quick");
    if (!fs::is_regular_file(s.quick))
      fail(file, root["quick"], "quick", s.quick.string() + ": no such file");
  }
  // Datasets
  const YAML::Node ds = root["datasets"];
  if (!ds || !ds.IsMap() || ds.size() == 0)
    fail(file, ds ? ds : root, "datasets",
         "is required: a mapping of dataset names to {file, kind, columns}");
  for (auto it = ds.begin(); it != ds.end(); ++it) {
    const std::string name = it->first.Scalar();
    const std::string key = "datasets." + name;
    const YAML::Node d = it->second;
    check_keys(file, d, key, {"file", "kind", "columns", "rates"});
    if (!d["file"]) fail(file, d, key + ".file", "is required: the lab data file (CSV)");
    SuiteDataset sd;
    sd.name = name;
    sd.file = (dir / text(file, d["file"], key + ".file")).lexically_normal();
    validation::LabReadOptions ro;
    if (d["kind"]) {
      const std::string k = text(file, d["kind"], key + ".kind");
      bool found = false;
      for (LabKind lk :
           {LabKind::Strength, LabKind::CreepCurve, LabKind::CreepSummary, LabKind::StaticFatigue})
        if (k == validation::to_string(lk)) ro.kind = lk, found = true;
      if (!found)
        fail(file, d["kind"], key + ".kind",
             "'" + k + "' is not a kind; one of strength, creep_curve, creep_summary, static_fatigue");
    }
    if (d["columns"]) {
      const YAML::Node c = d["columns"];
      if (!c.IsMap())
        fail(file, c, key + ".columns", "expected a mapping of schema names to the file's headers");
      for (auto ci = c.begin(); ci != c.end(); ++ci)
        ro.columns[ci->first.Scalar()] = text(file, ci->second, key + ".columns." + ci->first.Scalar());
    }
    if (d["rates"]) {
      const std::string r = text(file, d["rates"], key + ".rates");
      if (r != "minimum" && r != "secondary")
        fail(file, d["rates"], key + ".rates", "'" + r + "' is not a rate; one of minimum, secondary");
      sd.secondary_rates = r == "secondary";
    }
    if (!fs::is_regular_file(sd.file))
      fail(file, d["file"], key + ".file", sd.file.string() + ": no such file");
    sd.data = validation::read_lab_data(sd.file.string(), ro);
    if (sd.data.kind == LabKind::CreepCurve) {
      for (const auto &c : sd.data.curves) {
        std::string why;
        double t_min = -1;
        const auto sum = curve_summary(c, why, t_min);
        if (!sum) fail(file, d, key, sd.file.string() + ": test '" + c.test + "': " + why);
        sd.data.summaries.push_back(*sum);
        sd.curve_time_of_minimum[c.test] = t_min;
      }
    }
    s.datasets.push_back(std::move(sd));
  }
  // Selections
  const YAML::Node cal = root["calibrate_on"];
  if (!cal) fail(file, root, "calibrate_on", "is required: the strength (and creep) tests to calibrate on");
  check_keys(file, cal, "calibrate_on", {"strength", "creep"});
  if (!cal["strength"])
    fail(file, cal, "calibrate_on.strength", "is required: the strength tests the DEM is calibrated on");
  s.calibrate_strength = read_selection(s, cal["strength"], "calibrate_on.strength", true);
  if (cal["creep"]) s.calibrate_creep = read_selection(s, cal["creep"], "calibrate_on.creep", false);
  if (const YAML::Node p = root["predict"]) {
    check_keys(file, p, "predict", {"strength", "creep"});
    if (p["strength"]) s.predict_strength = read_selection(s, p["strength"], "predict.strength", true);
    if (p["creep"]) s.predict_creep = read_selection(s, p["creep"], "predict.creep", false);
  }
  if (root["uniaxial_up_to"])
    s.uniaxial_up_to = quantity(file, root["uniaxial_up_to"], "uniaxial_up_to", Dimension::Stress);
  // Calibration block: a calibration file without base_case and targets
  if (!root["calibration"])
    fail(file, root, "calibration", "is required: the free micro-parameters and the optimiser");
  {
    const YAML::Node c = root["calibration"];
    check_keys(file, c, "calibration",
               {"seeds", "free", "start", "confinements", "optimizer", "creep", "tolerances"});
    if (c["creep"])
      check_keys(file, c["creep"], "calibration.creep",
                 {"free", "seeds", "max_evaluations", "rate_factor", "check_levels"});
    YAML::Emitter e;
    e << c;
    s.calibration_yaml = e.c_str();
    if (c["seeds"]) s.seeds = {read_seed_list(file, c["seeds"], "calibration.seeds").front()};
  }
  if (root["seeds"]) s.seeds = read_seed_list(file, root["seeds"], "seeds");
  if (s.seeds.empty()) s.seeds = {1};
  if (const YAML::Node f = root["fem_fit"]) {
    check_keys(file, f, "fem_fit",
               {"levels", "stress_law", "damage_law", "max_evaluations", "damage_tolerance", "confirm_3d",
                "strain_rate"});
    if (f["levels"]) {
      const YAML::Node l = f["levels"];
      if (!l.IsSequence() || l.size() == 0)
        fail(file, l, "fem_fit.levels", "expected a list of fractions of UCS");
      s.fem_levels.clear();
      for (std::size_t i = 0; i < l.size(); ++i) {
        const double v =
            quantity(file, l[i], "fem_fit.levels[" + std::to_string(i) + "]", Dimension::Dimensionless);
        if (!(v > 0 && v < 1))
          fail(file, l[i], "fem_fit.levels[" + std::to_string(i) + "]", "must be in (0, 1)");
        s.fem_levels.push_back(v);
      }
    }
    if (f["stress_law"]) s.stress_law = text(file, f["stress_law"], "fem_fit.stress_law");
    if (f["damage_law"]) s.damage_law = text(file, f["damage_law"], "fem_fit.damage_law");
    if (f["max_evaluations"])
      s.fem_max_evaluations = integer(file, f["max_evaluations"], "fem_fit.max_evaluations", 10, 100000);
    if (f["damage_tolerance"]) {
      s.damage_tolerance =
          quantity(file, f["damage_tolerance"], "fem_fit.damage_tolerance", Dimension::Dimensionless);
      if (!(s.damage_tolerance >= 0))
        fail(file, f["damage_tolerance"], "fem_fit.damage_tolerance", "must be >= 0");
    }
    if (f["confirm_3d"]) {
      try {
        s.fem_confirm_3d = f["confirm_3d"].as<bool>();
      } catch (const std::exception &) {
        fail(file, f["confirm_3d"], "fem_fit.confirm_3d", "expected true or false");
      }
    }
    if (f["strain_rate"])
      s.fem_strain_rate = positive(file, f["strain_rate"], "fem_fit.strain_rate", Dimension::StrainRate);
  }
  if (const YAML::Node d = root["dem"]) {
    check_keys(file, d, "dem", {"ramp_rate", "creep_max_duration"});
    if (d["ramp_rate"]) {
      s.ramp_rate = positive(file, d["ramp_rate"], "dem.ramp_rate", Dimension::StrainRate);
      if (s.ramp_rate > 10) fail(file, d["ramp_rate"], "dem.ramp_rate", "must be at most 10 1/s");
    }
    if (d["creep_max_duration"])
      s.creep_max_duration =
          positive(file, d["creep_max_duration"], "dem.creep_max_duration", Dimension::Time);
  }
  if (const YAML::Node t = root["tolerances"]) {
    check_keys(file, t, "tolerances",
               {"ucs", "youngs_modulus", "poisson_ratio", "triaxial_peak", "friction_angle", "cohesion",
                "creep_rate_factor", "lateral_rate_factor", "time_to_failure_factor", "monkman_grant_factor",
                "monkman_grant_spread", "semi_log_slope"});
    const auto num = [&](const char *k, double &v, Dimension d, bool factor) {
      if (!t[k]) return;
      v = positive(file, t[k], std::string("tolerances.") + k, d);
      if (factor && !(v > 1)) fail(file, t[k], std::string("tolerances.") + k, "a factor must be > 1");
    };
    num("ucs", s.tol.ucs, Dimension::Dimensionless, false);
    num("youngs_modulus", s.tol.youngs_modulus, Dimension::Dimensionless, false);
    num("poisson_ratio", s.tol.poisson_ratio, Dimension::Dimensionless, false);
    num("triaxial_peak", s.tol.triaxial_peak, Dimension::Dimensionless, false);
    num("friction_angle", s.tol.friction_angle, Dimension::Angle, false);
    num("cohesion", s.tol.cohesion, Dimension::Dimensionless, false);
    num("creep_rate_factor", s.tol.creep_rate_factor, Dimension::Dimensionless, true);
    num("lateral_rate_factor", s.tol.lateral_rate_factor, Dimension::Dimensionless, true);
    num("time_to_failure_factor", s.tol.time_to_failure_factor, Dimension::Dimensionless, true);
    num("monkman_grant_factor", s.tol.monkman_grant_factor, Dimension::Dimensionless, true);
    num("monkman_grant_spread", s.tol.monkman_grant_spread, Dimension::Dimensionless, false);
    num("semi_log_slope", s.tol.semi_log_slope, Dimension::Dimensionless, false);
  }
  if (root["jobs"]) s.jobs = integer(file, root["jobs"], "jobs", 1, 256);
  // Creep tests that need the UCS: a stress ratio refers to the specimen's own
  for (const auto &sel : s.calibrate_creep) {
    const SuiteDataset *d = find_dataset(s, sel.dataset);
    if (d->data.kind == LabKind::StaticFatigue)
      fail(file, root["calibrate_on"]["creep"], "calibrate_on.creep",
           "the creep calibration fits minimum rates: '" + sel.dataset +
               "' is static-fatigue data (predict it)");
  }
  return s;
}

// ---- The tests a suite touches ------------------------------------------------------------------------

namespace {

std::string safe_id(const std::string &s) {
  std::string o;
  for (char c : s) o += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return o;
}

struct StrengthItem {
  std::string dataset, test, id;  // id: <dataset>_<test>, a case name
  bool calibrate = false;
  validation::StrengthTest t;
  bool uniaxial = false;
  // results
  std::optional<double> dem_peak, dem_e, dem_nu, fem_peak;
};

struct CreepItem {
  std::string dataset, test, id;
  bool calibrate = false;
  bool fem_only_fit = false;  // a DEM run for the FEM fit, no lab test
  bool secondary = false;     // the lab's rates are secondary rates (else minimum rates)
  double sigma1 = 0, sigma3 = 0;
  std::optional<double> ratio;  // stress over the UCS
  std::optional<double> lab_min_axial, lab_min_lateral, lab_t_f, lab_no_failure_by;
  std::optional<double> lab_t_min;  // s, the time of the minimum rate (creep curves)
  double max_duration = 0;
  // results
  struct Engine {
    bool ran = false, failed = false;
    double sigma1 = 0;
    double min_axial = 0, secondary_axial = 0, min_lateral = 0, secondary_lateral = 0;
    double t_f = -1, t_min = -1, duration = 0;
    std::string status;
  } dem, fem;
  fs::path run_dir;
};

bool selected(const TestSelection &sel, const std::string &dataset, const std::string &test, double sigma3) {
  if (sel.dataset != dataset) return false;
  if (!sel.tests.empty()) return std::find(sel.tests.begin(), sel.tests.end(), test) != sel.tests.end();
  return sigma3 >= sel.sigma3_min - 1e-9 && sigma3 <= sel.sigma3_max + 1e-9;
}
bool any_selected(const std::vector<TestSelection> &sels, const std::string &dataset, const std::string &test,
                  double sigma3) {
  return std::any_of(sels.begin(), sels.end(),
                     [&](const TestSelection &s) { return selected(s, dataset, test, sigma3); });
}

std::vector<StrengthItem> strength_items(const ValidationSuite &s) {
  std::vector<StrengthItem> out;
  for (const auto &d : s.datasets) {
    if (d.data.kind != LabKind::Strength) continue;
    for (const auto &t : d.data.strength) {
      const bool cal = any_selected(s.calibrate_strength, d.name, t.test, t.sigma3);
      const bool pred = !cal && any_selected(s.predict_strength, d.name, t.test, t.sigma3);
      if (!cal && !pred) continue;
      StrengthItem it;
      it.dataset = d.name, it.test = t.test, it.id = safe_id(d.name + "_" + t.test);
      it.calibrate = cal, it.t = t, it.uniaxial = t.sigma3 <= s.uniaxial_up_to;
      out.push_back(it);
    }
  }
  return out;
}

// Case names: the test's id, or <dataset>_<id> where two datasets share an id (or an id is "ucs").
template <class A, class B>
void unique_ids(std::vector<A> &a, std::vector<B> &b) {
  std::map<std::string, int> count;
  for (const auto &x : a) ++count[x.test];
  for (const auto &x : b) ++count[x.test];
  const auto name = [&](const std::string &dataset, const std::string &test) {
    return safe_id(count[test] > 1 || test == "ucs" ? dataset + "_" + test : test);
  };
  for (auto &x : a) x.id = name(x.dataset, x.test);
  for (auto &x : b) x.id = name(x.dataset, x.test);
}

std::vector<CreepItem> creep_items(const ValidationSuite &s) {
  std::vector<CreepItem> out;
  for (const auto &d : s.datasets) {
    for (const auto &t : d.data.summaries) {
      const bool cal = any_selected(s.calibrate_creep, d.name, t.test, t.sigma3);
      const bool pred = !cal && any_selected(s.predict_creep, d.name, t.test, t.sigma3);
      if (!cal && !pred) continue;
      CreepItem it;
      it.dataset = d.name, it.test = t.test, it.id = safe_id(d.name + "_" + t.test), it.calibrate = cal;
      it.sigma1 = t.sigma1, it.sigma3 = t.sigma3, it.ratio = t.stress_ratio;
      it.lab_min_axial = t.min_axial_rate, it.lab_min_lateral = t.min_lateral_rate;
      it.lab_t_f = t.time_to_failure, it.lab_no_failure_by = t.no_failure_by;
      it.secondary = d.secondary_rates;
      if (d.curve_time_of_minimum.count(t.test) && d.curve_time_of_minimum.at(t.test) >= 0)
        it.lab_t_min = d.curve_time_of_minimum.at(t.test);
      out.push_back(it);
    }
    for (const auto &t : d.data.fatigue) {
      if (!any_selected(s.predict_creep, d.name, t.test, t.sigma3)) continue;
      CreepItem it;
      it.dataset = d.name, it.test = t.test, it.id = safe_id(d.name + "_" + t.test);
      it.sigma3 = t.sigma3, it.ratio = t.stress_ratio;
      if (t.failed)
        it.lab_t_f = t.time_to_failure;
      else
        it.lab_no_failure_by = t.time_to_failure;
      out.push_back(it);
    }
  }
  for (auto &c : out) {
    c.max_duration = c.lab_no_failure_by ? *c.lab_no_failure_by : s.creep_max_duration;
    // A stress ratio refers to the specimen's own UCS, which a confined test cannot use.
    if (!(c.sigma1 > 0) && !(c.ratio && c.sigma3 == 0))
      throw CaseError(
          s.file.string(), 1, "predict.creep",
          "test '" + c.test + "' of " + c.dataset +
              " is confined and gives no sigma1: its stress ratio cannot be turned into a stress");
  }
  return out;
}

// ---- Calibration file ----------------------------------------------------------------------------------

struct Targets {
  std::optional<double> ucs, e, nu;
  std::vector<std::pair<double, double>> triaxial;  // (sigma3, sigma1)
  std::vector<double> creep_levels, creep_rates;
  bool minimum_rates = false;
  std::vector<std::string> fit;
};

double mean(const std::vector<double> &v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

Targets calibration_targets(const ValidationSuite &s, const std::vector<StrengthItem> &strength,
                            const std::vector<CreepItem> &creep) {
  Targets t;
  std::vector<double> u, e, nu;
  for (const auto &it : strength) {
    if (!it.calibrate) continue;
    if (it.uniaxial) {
      u.push_back(it.t.sigma1_peak);
      if (it.t.youngs_modulus) e.push_back(*it.t.youngs_modulus);
      if (it.t.poisson_ratio) nu.push_back(*it.t.poisson_ratio);
    } else {
      t.triaxial.push_back({it.t.sigma3, it.t.sigma1_peak});
    }
  }
  if (!u.empty()) t.ucs = mean(u), t.fit.push_back("ucs");
  if (!e.empty()) t.e = mean(e), t.fit.push_back("youngs_modulus");
  if (!nu.empty()) t.nu = mean(nu), t.fit.push_back("poisson_ratio");
  if (!t.triaxial.empty()) t.fit.push_back("triaxial_peaks");
  if (t.fit.empty())
    throw CaseError(s.file.string(), s.calibrate_strength.front().line, "calibrate_on.strength",
                    "selects no strength test");
  for (const auto &c : creep) {
    if (!c.calibrate) continue;
    if (!c.lab_min_axial || !(*c.lab_min_axial > 0))
      throw CaseError(s.file.string(), s.calibrate_creep.front().line, "calibrate_on.creep",
                      "test '" + c.test + "' has no min_axial_rate to calibrate on");
    if (c.sigma3 > 0)
      throw CaseError(
          s.file.string(), s.calibrate_creep.front().line, "calibrate_on.creep",
          "test '" + c.test + "' is confined: the creep calibration fits uniaxial creep (predict it)");
    double r = c.ratio ? *c.ratio : 0;
    if (!c.ratio && t.ucs) r = c.sigma1 / *t.ucs;
    if (!(r > 0 && r < 1))
      throw CaseError(
          s.file.string(), s.calibrate_creep.front().line, "calibrate_on.creep",
          "test '" + c.test + "' needs a stress_ratio in (0, 1) (or a uniaxial test to refer sigma1 to)");
    if (!t.creep_levels.empty() && t.minimum_rates == c.secondary)
      throw CaseError(s.file.string(), s.calibrate_creep.front().line, "calibrate_on.creep",
                      "the tests calibrated on mix minimum and secondary rates (their datasets' `rates`)");
    t.minimum_rates = !c.secondary;
    t.creep_levels.push_back(r), t.creep_rates.push_back(*c.lab_min_axial);
  }
  return t;
}

std::string q(double v, const char *unit, double scale) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g %s", v / scale, unit);
  return b;
}

std::string calibration_file_text(const ValidationSuite &s, const fs::path &base_case, const Targets &t) {
  YAML::Node c = YAML::Load(s.calibration_yaml);
  c["name"] = s.name;
  c["base_case"] = fs::absolute(base_case).string();
  YAML::Node tg;
  tg["ucs"] = q(t.ucs.value_or(s.base.ucs > 0 ? s.base.ucs : 47.27e6), "MPa", 1e6);
  if (t.e) tg["youngs_modulus"] = q(*t.e, "GPa", 1e9);
  if (t.nu) tg["poisson_ratio"] = *t.nu;
  for (const auto &[s3, s1] : t.triaxial) {
    YAML::Node p;
    p["confining"] = q(s3, "MPa", 1e6);
    p["peak"] = q(s1, "MPa", 1e6);
    tg["triaxial"].push_back(p);
  }
  c["targets"] = tg;
  for (const auto &f : t.fit) c["fit"].push_back(f);
  YAML::Node tol = c["tolerances"];
  if (!tol["ucs"]) tol["ucs"] = s.tol.ucs;
  if (!tol["youngs_modulus"]) tol["youngs_modulus"] = s.tol.youngs_modulus;
  if (!tol["poisson_ratio"]) tol["poisson_ratio"] = s.tol.poisson_ratio;
  if (!tol["triaxial_peak"]) tol["triaxial_peak"] = s.tol.triaxial_peak / 2;
  c["tolerances"] = tol;
  if (!c["confinements"]) c["confinements"] = YAML::Load("[]");
  if (!t.creep_levels.empty()) {
    YAML::Node cr = c["creep"];
    for (double l : t.creep_levels) cr["levels"].push_back(l);
    for (double r : t.creep_rates) cr["axial_rates"].push_back(q(r, "1/s", 1));
    if (!cr["rate_factor"]) cr["rate_factor"] = s.tol.creep_rate_factor;
    if (t.minimum_rates) cr["rate"] = "minimum";
    c["creep"] = cr;
  } else if (c["creep"]) {
    c.remove("creep");
  }
  YAML::Emitter e;
  e << c;
  return "# Written by `rockcreep validate " + s.file.string() +
         "`: the suite's calibration block with targets from the calibrate_on data.\n" +
         std::string(e.c_str()) + "\n";
}

std::string slurp(const fs::path &p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// ---- The DEM runs --------------------------------------------------------------------------------------

std::string stress_text(double v) { return q(v, "MPa", 1e6); }

std::string strength_protocol(const ValidationSuite &s, double sigma3, double expected_peak) {
  // A cap on the strain well past the peak: the lab peak over a soft 5 GPa modulus, at least 2%.
  const double cap = std::min(0.3, std::max(0.02, 0.01 + expected_peak / 5e9));
  std::string p = "[";
  if (sigma3 > 0) p += "{confine: {pressure: " + stress_text(sigma3) + "}}, ";
  p += "{ramp: {axial_strain_rate: " + q(s.ramp_rate, "1/s", 1) +
       ", post_peak_fraction: 0.8, max_axial_strain: " + fmt("%.4g", cap) + "}}]";
  return p;
}

std::string creep_protocol(double sigma3, const std::string &stress, double max_duration) {
  std::string p = "[";
  if (sigma3 > 0) p += "{confine: {pressure: " + stress_text(sigma3) + "}}, ";
  p += "{ramp: {axial_stress: " + stress +
       "}}, {hold: {until: failure, max_duration: " + q(max_duration, "s", 1) + "}}]";
  return p;
}

// The base case with the calibrated material, as a mapping for the study's `base`.
std::string base_yaml(const Case &base, const fs::path &material) {
  YAML::Node n = YAML::Load(resolved_yaml(base));
  n["material"] = fs::absolute(material).string();
  n["name"] = "validate_base";
  n["output"]["snapshots"] = 0;
  n.remove("protocol");
  n["protocol"] = YAML::Load("[{ramp: {axial_strain_rate: 0.5 1/s}}]");
  YAML::Emitter e;
  e << n;
  return e.c_str();
}

std::string indent(const std::string &s, int n) {
  std::string pad(n, ' '), o;
  std::stringstream ss(s);
  std::string line;
  while (std::getline(ss, line)) o += pad + line + "\n";
  return o;
}

std::string seed_list(const std::vector<std::uint64_t> &seeds) {
  std::string o = "[";
  for (std::size_t i = 0; i < seeds.size(); ++i) o += (i ? ", " : "") + std::to_string(seeds[i]);
  return o + "]";
}

std::string study_text(const ValidationSuite &s, const fs::path &material,
                       const std::vector<StrengthItem> &strength, const std::vector<CreepItem> &creep) {
  std::string y = "# Written by `rockcreep validate " + s.file.string() +
                  "`: the suite's DEM runs.\nname: " + s.name +
                  "_runs\nucs_case: ucs\nseeds: " + seed_list(s.seeds) + "\nbase:\n" +
                  indent(base_yaml(s.base, material), 2) + "cases:\n";
  double lab_ucs = 0;
  for (const auto &it : strength)
    if (it.uniaxial) lab_ucs = std::max(lab_ucs, it.t.sigma1_peak);
  y += "  - name: ucs\n    protocol: " + strength_protocol(s, 0, lab_ucs > 0 ? lab_ucs : 1e8) + "\n";
  for (const auto &it : strength) {
    if (it.uniaxial) continue;
    y += "  - name: " + it.id + "\n    protocol: " + strength_protocol(s, it.t.sigma3, it.t.sigma1_peak) +
         "\n";
  }
  for (const auto &c : creep) {
    const std::string stress = c.ratio && c.sigma3 == 0 ? fmt("%.6g UCS", *c.ratio) : stress_text(c.sigma1);
    y += "  - name: " + c.id + "\n    protocol: " + creep_protocol(c.sigma3, stress, c.max_duration) + "\n";
  }
  return y;
}

// The folder of a study case on a seed (names get _s<seed> with several seeds).
fs::path run_dir(const fs::path &runs, const std::string &name, const ValidationSuite &s,
                 std::uint64_t seed) {
  return runs / (s.seeds.size() > 1 ? name + "_s" + std::to_string(seed) : name);
}

struct DemRun {
  bool ok = false;
  std::string status;
  double peak = 0, e = 0, nu = 0, ucs = 0;
  double t_f = -1;
  analysis::StageSummary hold;
  bool has_hold = false;
};

DemRun read_dem_run(const fs::path &dir) {
  DemRun r;
  std::error_code ec;
  if (!fs::is_regular_file(dir / "summary.json", ec)) return r;
  YAML::Node j;
  try {
    j = YAML::LoadFile((dir / "summary.json").string());
  } catch (const std::exception &) {
    return r;
  }
  const auto num = [&](const char *k) {
    const YAML::Node n = j[k];
    return n && !n.IsNull() ? n.as<double>() : 0.0;
  };
  r.status = j["status"] ? j["status"].as<std::string>() : "";
  r.ok = r.status != "error" && r.status != "stopped" && j["peak_axial_stress_pa"];
  r.peak = num("peak_axial_stress_pa"), r.e = num("youngs_modulus_pa"), r.nu = num("poisson_ratio");
  r.ucs = num("ucs_pa");
  const YAML::Node tf = j["time_to_failure_s"];
  if (tf && !tf.IsNull()) r.t_f = tf.as<double>();
  if (const YAML::Node st = j["stages"]) {
    for (const auto &x : st) {
      if (!x["kind"] || x["kind"].as<std::string>() != "hold") continue;
      analysis::StageSummary h;
      h.hold = true;
      h.failed = x["failed"] && x["failed"].as<bool>();
      if (x["time_to_failure_s"] && !x["time_to_failure_s"].IsNull())
        h.time_to_failure = x["time_to_failure_s"].as<double>();
      h.start_time = x["start_time_s"].as<double>(), h.end_time = x["end_time_s"].as<double>();
      h.axial_stress_start = x["axial_stress_start_pa"].as<double>();
      const auto get = [&](const char *k) { return x[k] && !x[k].IsNull() ? x[k].as<double>() : 0.0; };
      h.rates.min_axial = get("min_axial_strain_rate_per_s");
      h.rates.secondary_axial = get("secondary_axial_strain_rate_per_s");
      h.rates.min_lateral = get("min_lateral_strain_rate_per_s");
      h.rates.secondary_lateral = get("secondary_lateral_strain_rate_per_s");
      h.rates.time_of_min_axial = x["time_of_min_axial_rate_s"] && !x["time_of_min_axial_rate_s"].IsNull()
                                      ? x["time_of_min_axial_rate_s"].as<double>()
                                      : -1;
      r.hold = h, r.has_hold = true;
    }
  }
  return r;
}

// ---- FEM predictions -----------------------------------------------------------------------------------

#ifdef ROCKCREEP_HAVE_FEM
// The case's FEM with no time limit, its protocol cleared, then confined to sigma3 (if > 0) at 1 MPa/s.
fem::Config fem_config(const Case &c, double sigma3) {
  fem::Config cfg = c.fem;
  cfg.solver.max_time = std::numeric_limits<double>::max();
  cfg.protocol.clear();
  if (sigma3 > 0) {
    fem::Stage conf;
    conf.kind = fem::StageKind::Confine;
    conf.confining_pressure = sigma3;
    conf.stress_rate = 1e6;
    cfg.protocol.push_back(conf);
  }
  return cfg;
}

double fem_peak(const Case &c, double sigma3, double strain_rate) {
  fem::Config cfg = fem_config(c, sigma3);
  fem::Stage ramp;
  ramp.kind = fem::StageKind::LoadStrain;
  ramp.axial_strain_rate = strain_rate;
  ramp.post_peak_fraction = 0.8;
  ramp.max_axial_strain = 0.2;
  cfg.protocol.push_back(ramp);
  FemHistory obs;
  fem::MaterialPointOptions mo;
  const fem::Result r = fem::run_material_point(cfg, obs, mo);
  return r.peak_axial_stress;
}

CreepItem::Engine fem_creep(const Case &c, double sigma3, double sigma1, double max_duration) {
  fem::Config cfg = fem_config(c, sigma3);
  fem::Stage ramp;
  ramp.kind = fem::StageKind::LoadStress;
  ramp.target_axial_stress = sigma1;
  ramp.stress_rate = 1e6;
  cfg.protocol.push_back(ramp);
  fem::Stage hold;
  hold.kind = fem::StageKind::Hold;
  hold.target_axial_stress = sigma1;
  hold.until_failure = true;
  hold.duration = max_duration;
  cfg.protocol.push_back(hold);
  FemHistory obs;
  fem::MaterialPointOptions mo;
  mo.max_step = std::max(cfg.solver.max_timestep, std::min(max_duration, 1e3 * kYear) / 200);
  const fem::Result r = fem::run_material_point(cfg, obs, mo);
  std::vector<analysis::StageInfo> info;
  for (const auto &st : cfg.protocol)
    info.push_back(
        {st.name, st.kind == fem::StageKind::Hold ? "hold" : "ramp", st.kind == fem::StageKind::Hold});
  const int hs = static_cast<int>(cfg.protocol.size()) - 1;
  const bool failed = r.status == fem::RunStatus::Failed;
  const auto sums = analysis::summarize_stages(obs.h, info, failed ? hs : -1, r.time_to_failure);
  CreepItem::Engine e;
  e.ran = true, e.failed = failed, e.sigma1 = sigma1, e.status = protocol::to_string(r.status);
  e.t_f = failed ? r.time_to_failure : -1;
  for (const auto &s : sums) {
    if (s.index != hs) continue;
    e.min_axial = s.rates.min_axial, e.secondary_axial = s.rates.secondary_axial;
    e.min_lateral = s.rates.min_lateral, e.secondary_lateral = s.rates.secondary_lateral;
    e.t_min = s.rates.time_of_min_axial;
    e.duration = s.end_time - s.start_time;
  }
  return e;
}
#endif

// ---- Checks --------------------------------------------------------------------------------------------

std::string signed_pct(double x) { return fmt("%+.1f%%", 100 * x); }
std::string factor_text(double ratio) { return ratio >= 1 ? fmt("x%.2f", ratio) : fmt("/%.2f", 1 / ratio); }

struct CheckBuilder {
  std::vector<ValidationCheck> rows;

  // A relative check: |engine / lab - 1| <= tol.
  ValidationCheck &relative(const std::string &group, const std::string &quantity, const std::string &test,
                            const std::string &unit, double scale, std::optional<double> lab,
                            std::optional<double> dem, std::optional<double> fem, double tol) {
    ValidationCheck &c = add(group, quantity, test, unit, scale, lab, dem, fem);
    c.tolerance = fmt("±%.3g%%", 100 * tol);
    judge(c, lab, dem, fem, [&](double v, double l, std::string &error, std::optional<bool> &pass) {
      if (l == 0) return;
      const double e = v / l - 1;
      error = signed_pct(e), pass = std::fabs(e) <= tol * (1 + 1e-9);
    });
    return c;
  }
  ValidationCheck &absolute(const std::string &group, const std::string &quantity, const std::string &test,
                            const std::string &unit, double scale, std::optional<double> lab,
                            std::optional<double> dem, std::optional<double> fem, double tol) {
    ValidationCheck &c = add(group, quantity, test, unit, scale, lab, dem, fem);
    c.tolerance = fmt("±%.3g", tol / scale) + (unit == "-" ? "" : " " + unit);
    judge(c, lab, dem, fem, [&](double v, double l, std::string &error, std::optional<bool> &pass) {
      error = fmt("%+.3g", (v - l) / scale), pass = std::fabs(v - l) <= tol * (1 + 1e-9);
    });
    return c;
  }
  // Within a factor: max(engine/lab, lab/engine) <= factor.
  ValidationCheck &factor(const std::string &group, const std::string &quantity, const std::string &test,
                          const std::string &unit, std::optional<double> lab, std::optional<double> dem,
                          std::optional<double> fem, double f) {
    ValidationCheck &c = add(group, quantity, test, unit, 1, lab, dem, fem);
    c.tolerance = fmt("within x%.3g", f);
    judge(c, lab, dem, fem, [&](double v, double l, std::string &error, std::optional<bool> &pass) {
      if (!(l > 0)) return;
      error = v > 0 ? factor_text(v / l) : "none";
      pass = v > 0 && std::max(v / l, l / v) <= f * (1 + 1e-9);
    });
    return c;
  }
  ValidationCheck &info(const std::string &group, const std::string &quantity, const std::string &test,
                        const std::string &unit, std::optional<double> lab, std::optional<double> dem,
                        std::optional<double> fem, const std::string &note) {
    ValidationCheck &c = add(group, quantity, test, unit, 1, lab, dem, fem);
    c.status = "info", c.note = note;
    return c;
  }

 private:
  // A new row with the values in `unit` (SI / scale).
  ValidationCheck &add(const std::string &group, const std::string &quantity, const std::string &test,
                       const std::string &unit, double scale, std::optional<double> lab,
                       std::optional<double> dem, std::optional<double> fem) {
    ValidationCheck c;
    c.group = group, c.quantity = quantity, c.test = test, c.unit = unit;
    if (lab) c.lab = *lab / scale;
    if (dem) c.dem = *dem / scale;
    if (fem) c.fem = *fem / scale;
    rows.push_back(c);
    return rows.back();
  }
  // Each engine's error and verdict against the lab, where both have a value (SI).
  template <class Verdict>
  static void judge(ValidationCheck &c, std::optional<double> lab, std::optional<double> dem,
                    std::optional<double> fem, Verdict verdict) {
    if (lab && dem) verdict(*dem, *lab, c.dem_error, c.dem_pass);
    if (lab && fem) verdict(*fem, *lab, c.fem_error, c.fem_pass);
  }
};

// The verdict of a row from its engines' verdicts; a calibrated-on row that misses is "not reached".
void settle(ValidationCheck &c, bool calibrated) {
  if (c.status == "info") return;
  const bool any = c.dem_pass.has_value() || c.fem_pass.has_value();
  if (!any) {
    c.status = "not run";
    return;
  }
  const bool ok = c.dem_pass.value_or(true) && c.fem_pass.value_or(true);
  if (ok)
    c.status = "pass";
  else if (calibrated && c.dem_pass == false)
    c.status = "not reached";
  else
    c.status = "fail";
}

std::string today() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", std::gmtime(&t));
  return buf;
}

void opt_value(JsonWriter &j, const std::string &k, std::optional<double> v) {
  j.key(k);
  if (v && std::isfinite(*v))
    j.value(*v);
  else
    j.null();
}

struct Envelope {
  bool ok = false;
  validation::MohrCoulombFit fit;
};
Envelope envelope(const std::vector<double> &s3, const std::vector<double> &s1) {
  Envelope e;
  std::set<double> distinct(s3.begin(), s3.end());
  if (distinct.size() < 2) return e;
  try {
    e.fit = validation::fit_mohr_coulomb(s3, s1), e.ok = true;
  } catch (const std::invalid_argument &) {
  }
  return e;
}

void envelope_json(JsonWriter &j, const std::string &k, const Envelope &e) {
  j.key(k);
  if (!e.ok) {
    j.null();
    return;
  }
  j.begin_object();
  j.field("friction_angle_deg", e.fit.friction_angle / kDeg).field("cohesion", e.fit.cohesion);
  j.field("ucs", e.fit.intercept).field("slope", e.fit.slope).field("points", e.fit.points);
  j.field("r_squared", e.fit.r_squared);
  j.end_object();
}

struct Laws {
  std::string engine;
  analysis::MonkmanGrant mg;
  analysis::MinimumTimeLaw mt;
  analysis::SemiLogRateLaw sl;
  int tests = 0;
};

}  // namespace

std::string checks_table(const std::vector<ValidationCheck> &checks) {
  const auto num = [](const std::optional<double> &v) { return v ? fmt("%.4g", *v) : std::string("-"); };
  std::vector<std::vector<std::string>> rows = {{"group", "quantity", "test", "unit", "lab", "DEM", "FEM",
                                                 "DEM err", "FEM err", "tolerance", "status"}};
  for (const auto &c : checks)
    rows.push_back({c.group, c.quantity, c.test, c.unit, num(c.lab), num(c.dem), num(c.fem),
                    c.dem_error.empty() ? "-" : c.dem_error, c.fem_error.empty() ? "-" : c.fem_error,
                    c.tolerance.empty() ? "-" : c.tolerance, c.status});
  std::vector<std::size_t> w(rows[0].size(), 0);
  const auto width = [](const std::string &s) {
    std::size_t n = 0;
    for (unsigned char ch : s) n += (ch & 0xC0) != 0x80;  // UTF-8 code points
    return n;
  };
  for (const auto &r : rows)
    for (std::size_t i = 0; i < r.size(); ++i) w[i] = std::max(w[i], width(r[i]));
  std::string out;
  for (const auto &r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) out += r[i] + std::string(w[i] - width(r[i]) + 2, ' ');
    out.erase(out.find_last_not_of(' ') + 1);
    out += "\n";
  }
  return out;
}

ValidationOutcome validate(const ValidationSuite &s, const ValidateOptions &opts) {
  ValidationOutcome outcome;
  const auto log = [&](const std::string &m) {
    if (opts.log) opts.log("validate: " + m);
  };
  const auto stopped = [&]() { return opts.stop && opts.stop->load(); };
  const fs::path dir = opts.out;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw UsageError("validate: --out " + dir.string() + " is not a folder");
  const fs::path parent = fs::absolute(dir).parent_path();
  if (!fs::is_directory(parent))
    throw UsageError("validate: the folder of --out, " + parent.string() + ", does not exist");
  std::vector<StrengthItem> strength = strength_items(s);
  std::vector<CreepItem> creep = creep_items(s);
  unique_ids(strength, creep);
  const Targets targets = calibration_targets(s, strength, creep);
  fs::create_directories(dir);
  const int jobs = opts.jobs > 0 ? opts.jobs : s.jobs;

  // 1. Calibration
  const fs::path cal_file = dir / "calibration.yaml", material = dir / "material.yaml";
  const std::string cal_text = calibration_file_text(s, s.base_case_file, targets);
  if (fs::is_regular_file(material) && fs::is_regular_file(cal_file) && slurp(cal_file) == cal_text) {
    log("calibration: reusing " + material.string() + " (the calibration file is unchanged)");
  } else {
    fs::remove(material, ec);
    io::write_file_atomically(cal_file, cal_text);
    const CalibrationSpec spec = load_calibration(cal_file);
    CalibrateOptions co;
    co.out = material;
    co.jobs = jobs;
    co.log = [&](const std::string &m) { log(m); };
    co.stop = opts.stop;
    log("calibration: " + std::to_string(spec.free.size()) + " free micro-parameters, targets: " + [&] {
      std::string a;
      for (const auto &f : targets.fit) a += (a.empty() ? "" : ", ") + f;
      return a + (targets.creep_levels.empty()
                      ? ""
                      : ", creep rates at " + std::to_string(targets.creep_levels.size()) + " levels");
    }());
    try {
      calibrate(spec, co);
    } catch (const std::exception &e) {
      if (stopped()) {
        log("stopped during the calibration; run the same command again to go on");
        outcome.exit_status = 1;
        return outcome;
      }
      throw;
    }
  }
  if (stopped()) {
    outcome.exit_status = 1;
    return outcome;
  }
  YAML::Node cal_record;
  try {
    cal_record = YAML::LoadFile(material.string())["calibration"];
  } catch (const std::exception &) {
  }

  // 2. DEM runs. Without creep data to calibrate on, the FEM is fitted to DEM creep runs at fem_levels.
  const bool fem_built = Engines::fem_built();
  std::vector<CreepItem> runs = creep;
  if (fem_built && targets.creep_levels.empty()) {
    for (double l : s.fem_levels) {
      CreepItem it;
      it.dataset = "fem_fit", it.test = fmt("%.0f", 100 * l), it.id = "fem_fit_" + it.test;
      it.fem_only_fit = true, it.ratio = l, it.max_duration = s.creep_max_duration;
      runs.push_back(it);
    }
  }
  const fs::path runs_dir = dir / "runs";
  const std::string st_text = study_text(s, material, strength, runs);
  io::write_file_atomically(dir / "study.yaml", st_text);
  {
    const Study study = parse_study(st_text, dir / "study.yaml");
    StudyOptions so;
    so.out = runs_dir;
    so.jobs = jobs;
    so.specimens = runs_dir / "specimens";
    so.stop = opts.stop;
    so.launcher = process_launcher(opts.exe);
    std::ostringstream quiet;
    so.log = opts.study_log ? opts.study_log : &quiet;
    so.status_interval = 60;
    log("DEM runs: " + std::to_string(study.cases.size()) + " cases into " + runs_dir.string());
    const int rc = run_study(study, so);
    if (stopped()) {
      log("stopped during the DEM runs; run the same command again to go on");
      outcome.exit_status = 1;
      return outcome;
    }
    if (rc != 0)
      log("some DEM runs failed (see " + (runs_dir / "study.json").string() + "); their checks are not run");
  }
  // DEM results, means over the seeds
  std::vector<double> dem_ucs, dem_e, dem_nu;
  for (auto seed : s.seeds) {
    const DemRun r = read_dem_run(run_dir(runs_dir, "ucs", s, seed));
    if (r.ok) dem_ucs.push_back(r.peak), dem_e.push_back(r.e), dem_nu.push_back(r.nu);
  }
  for (auto &it : strength) {
    if (it.uniaxial) {
      if (!dem_ucs.empty()) it.dem_peak = mean(dem_ucs), it.dem_e = mean(dem_e), it.dem_nu = mean(dem_nu);
      continue;
    }
    std::vector<double> p;
    for (auto seed : s.seeds) {
      const DemRun r = read_dem_run(run_dir(runs_dir, it.id, s, seed));
      if (r.ok) p.push_back(r.peak);
    }
    if (!p.empty()) it.dem_peak = mean(p);
  }
  for (auto &c : runs) {
    c.run_dir = run_dir(runs_dir, c.id, s, s.seeds.front());
    // Rates as geometric means and t_f as means over the seeds that ran.
    int n = 0, nf = 0;
    double la = 0, lsa = 0, ll = 0, lsl = 0, lt = 0, tf = 0, tmin = 0, dur = 0, sig = 0;
    bool all_failed = true;
    for (auto seed : s.seeds) {
      const DemRun r = read_dem_run(run_dir(runs_dir, c.id, s, seed));
      if (!r.ok || !r.has_hold) continue;
      ++n;
      la += std::log(std::max(r.hold.rates.min_axial, 1e-300));
      lsa += std::log(std::max(r.hold.rates.secondary_axial, 1e-300));
      ll += std::log(std::max(r.hold.rates.min_lateral, 1e-300));
      lsl += std::log(std::max(r.hold.rates.secondary_lateral, 1e-300));
      sig += r.hold.axial_stress_start;
      dur += r.hold.end_time - r.hold.start_time;
      if (r.hold.failed) {
        ++nf, tf += r.hold.time_to_failure;
        if (r.hold.rates.time_of_min_axial >= 0) tmin += r.hold.rates.time_of_min_axial;
        lt += 1;
      } else {
        all_failed = false;
      }
    }
    if (n == 0) continue;
    c.dem.ran = true, c.dem.failed = all_failed && nf > 0;
    c.dem.min_axial = std::exp(la / n), c.dem.secondary_axial = std::exp(lsa / n),
    c.dem.min_lateral = std::exp(ll / n);
    c.dem.secondary_lateral = std::exp(lsl / n);
    c.dem.sigma1 = sig / n, c.dem.duration = dur / n;
    c.dem.t_f = c.dem.failed ? tf / nf : -1;
    c.dem.t_min = c.dem.failed && lt > 0 ? tmin / nf : -1;
    c.dem.status = c.dem.failed ? "failed" : "did not fail";
  }

  // 3-4. FEM fit and predictions
  std::string fem_note;
  fs::path fem_material;
  bool fem_fit_confined = false;  // a DEM run the FEM is fitted to was confined
#ifdef ROCKCREEP_HAVE_FEM
  if (fem_built && !stopped()) {
    std::vector<fs::path> fit_runs, held_runs;
    for (const auto &c : runs) {
      if (!c.dem.ran) continue;
      if (c.calibrate || c.fem_only_fit) {
        (c.dem.failed ? fit_runs : held_runs).push_back(c.run_dir);
        fem_fit_confined = fem_fit_confined || (c.dem.failed && c.sigma3 > 0);
      }
    }
    fem_material = dir / "material_fem.yaml";
    if (fit_runs.empty()) {
      fem_note = "no DEM creep run failed to fit the FEM to";
      fem_material.clear();
    } else {
      std::string key = "runs:";
      for (const auto &r : fit_runs)
        key += " " + r.string() + "@" + std::to_string(std::hash<std::string>{}(slurp(r / "summary.json")));
      key += fmt("\nmax_evaluations %.0f damage_tolerance %.6g", s.fem_max_evaluations, s.damage_tolerance);
      key += "\nlaws " + s.stress_law + " " + s.damage_law + (s.fem_confirm_3d ? " 3d" : "") + "\n";
      const fs::path key_file = dir / "fem_fit.inputs";
      if (fs::is_regular_file(fem_material) && fs::is_regular_file(key_file) && slurp(key_file) == key) {
        log("FEM fit: reusing " + fem_material.string() + " (the same DEM runs)");
      } else {
        FitFemOptions fo;
        fo.runs = fit_runs;
        fo.out = fem_material;
        fo.stress_law = s.stress_law, fo.damage_law = s.damage_law;
        fo.max_evaluations = s.fem_max_evaluations;
        fo.damage_tolerance = s.damage_tolerance;
        fo.confirm_3d = s.fem_confirm_3d;
        fo.log = [&](const std::string &m) { log(m); };
        log("FEM fit to " + std::to_string(fit_runs.size()) + " DEM creep runs");
        try {
          fit_fem(fo);
          io::write_file_atomically(key_file, key);
        } catch (const std::exception &e) {
          fem_note = std::string("the FEM fit failed: ") + e.what();
          log(fem_note);
          fem_material.clear();
        }
      }
    }
    if (!fem_material.empty()) {
      // The base case with the fitted material
      YAML::Node n = YAML::Load(resolved_yaml(s.base));
      n["material"] = fs::absolute(fem_material).string();
      n["engine"] = "fem";
      YAML::Emitter e;
      e << n;
      const Case fc = parse_case(e.c_str(), dir / "fem_case.yaml");
      log("FEM predictions on the 0-D driver");
      for (auto &it : strength) {
        try {
          it.fem_peak = fem_peak(fc, it.uniaxial ? 0.0 : it.t.sigma3, s.fem_strain_rate);
        } catch (const std::exception &ex) {
          log("FEM strength test " + it.id + ": " + ex.what());
        }
      }
      for (auto &c : runs) {
        const double sigma1 = c.dem.ran ? c.dem.sigma1 : c.sigma1;
        if (!(sigma1 > c.sigma3)) continue;
        try {
          c.fem = fem_creep(fc, c.sigma3, sigma1, c.max_duration);
        } catch (const std::exception &ex) {
          log("FEM creep test " + c.id + ": " + ex.what());
        }
      }
    }
  }
#endif
  if (!fem_built) fem_note = "this rockcreep was built without the FEM";
  for (std::size_t i = 0; i < creep.size(); ++i) creep[i] = runs[i];  // the lab's tests, with their results

  // 5. Checks
  CheckBuilder cb;
  std::optional<double> fem_e, fem_nu;
  if (!fem_material.empty()) {
    try {
      const YAML::Node m = YAML::LoadFile(fem_material.string())["fem"];
      fem_e = parse_quantity(m["youngs_modulus"].as<std::string>(), Dimension::Stress).value;
      fem_nu = m["poisson_ratio"].as<double>();
    } catch (const std::exception &) {
    }
  }
  const auto reached = [&](const char *k) {
    return cal_record && cal_record["reached"] && cal_record["reached"][k]
               ? cal_record["reached"][k].as<std::string>()
               : std::string();
  };
  const std::string bond_phi = [&] {
    try {
      const YAML::Node m = YAML::LoadFile(material.string());
      return m["dem"]["bond_friction_angle"].as<std::string>();
    } catch (const std::exception &) {
      return std::string("?");
    }
  }();
  // Calibration and strength
  std::vector<double> lab_s3, lab_s1, dem_s3, dem_s1, fem_s3, fem_s1;
  for (const auto &it : strength) {
    const double s3 = it.uniaxial ? 0.0 : it.t.sigma3;
    lab_s3.push_back(it.t.sigma3), lab_s1.push_back(it.t.sigma1_peak);
    if (it.dem_peak) dem_s3.push_back(s3), dem_s1.push_back(*it.dem_peak);
    if (it.fem_peak && *it.fem_peak > 0) fem_s3.push_back(s3), fem_s1.push_back(*it.fem_peak);
  }
  // The uniaxial tests as one row (their mean), the confined ones each.
  {
    std::vector<double> u, e, nu;
    bool cal = false;
    for (const auto &it : strength)
      if (it.uniaxial) {
        u.push_back(it.t.sigma1_peak), cal = cal || it.calibrate;
        if (it.t.youngs_modulus) e.push_back(*it.t.youngs_modulus);
        if (it.t.poisson_ratio) nu.push_back(*it.t.poisson_ratio);
      }
    std::optional<double> fem_u;
    for (const auto &it : strength)
      if (it.uniaxial && it.fem_peak && *it.fem_peak > 0) fem_u = *it.fem_peak;
    const std::optional<double> du = dem_ucs.empty() ? std::nullopt : std::optional<double>(mean(dem_ucs));
    const std::string grp = cal ? "calibration" : "strength";
    const std::string tests = u.size() == 1 ? "uniaxial" : fmt("uniaxial (mean of %.0f)", u.size());
    if (!u.empty()) {
      auto &c = cb.relative(grp, "UCS", tests, "MPa", 1e6, mean(u), du, fem_u,
                            cal ? s.tol.ucs : s.tol.triaxial_peak);
      if (cal && c.dem_pass == false) c.note = "calibration's best: " + reached("ucs");
      if (!fem_u && !fem_note.empty()) c.note += (c.note.empty() ? "" : "; ") + ("FEM: " + fem_note);
      if (fem_u) c.note += (c.note.empty() ? "" : "; ") + fmt("FEM at %.3g 1/s", s.fem_strain_rate);
      settle(c, cal);
    } else if (du) {
      auto &c =
          cb.info("strength", "UCS", "uniaxial", "MPa", std::nullopt, *du / 1e6,
                  fem_u ? std::optional<double>(*fem_u / 1e6) : std::nullopt, "no uniaxial test in the data");
      (void)c;
    }
    std::optional<double> de, dn;
    if (!dem_e.empty()) de = mean(dem_e);
    if (!dem_nu.empty()) dn = mean(dem_nu);
    if (!e.empty()) {
      auto &c = cb.relative(cal ? "calibration" : "strength", "Young's modulus", "uniaxial", "GPa", 1e9,
                            mean(e), de, fem_e, s.tol.youngs_modulus);
      if (cal && c.dem_pass == false) c.note = "calibration's best: " + reached("youngs_modulus");
      settle(c, cal);
    } else if (de) {
      cb.info("strength", "Young's modulus", "uniaxial", "GPa", std::nullopt, *de / 1e9,
              fem_e ? std::optional<double>(*fem_e / 1e9) : std::nullopt,
              "not in the data; the starting material's moduli");
    }
    if (!nu.empty()) {
      auto &c = cb.absolute(cal ? "calibration" : "strength", "Poisson's ratio", "uniaxial", "-", 1, mean(nu),
                            dn, fem_nu, s.tol.poisson_ratio);
      if (cal && c.dem_pass == false) c.note = "calibration's best: " + reached("poisson_ratio");
      settle(c, cal);
    }
  }
  for (const auto &it : strength) {
    if (it.uniaxial) continue;
    auto &c = cb.relative(it.calibrate ? "calibration" : "strength", "peak sigma1",
                          it.test + fmt(" (sigma3 %.4g MPa)", it.t.sigma3 / 1e6), "MPa", 1e6,
                          it.t.sigma1_peak, it.dem_peak, it.fem_peak, s.tol.triaxial_peak);
    if (!it.dem_peak) c.note = "the DEM run did not finish";
    settle(c, it.calibrate);
  }
  const Envelope lab_env = envelope(lab_s3, lab_s1), dem_env = envelope(dem_s3, dem_s1),
                 fem_env = envelope(fem_s3, fem_s1);
  if (lab_env.ok) {
    const auto val = [](const Envelope &e) {
      return e.ok ? std::optional<double>(e.fit.friction_angle) : std::nullopt;
    };
    auto &c = cb.absolute("strength", "friction angle", "envelope", "deg", kDeg, lab_env.fit.friction_angle,
                          val(dem_env), val(fem_env), s.tol.friction_angle);
    // Calibrated on: the friction angle itself, or confined peaks with the bond friction angle free.
    bool friction_fitted = false, phi_free = false;
    if (cal_record && cal_record["fitted_targets"])
      for (const auto &t : cal_record["fitted_targets"])
        friction_fitted = friction_fitted || t.as<std::string>() == "friction_angle";
    if (cal_record && cal_record["free"])
      for (const auto &f : cal_record["free"])
        phi_free = phi_free || f.as<std::string>().find("dem.bond_friction_angle") != std::string::npos;
    if (c.dem_pass == false) {
      c.note = "the closest the DEM reaches: " + fmt("%.1f deg", dem_env.fit.friction_angle / kDeg) +
               " (bond friction angle " + bond_phi + ")";
      if (friction_fitted)
        c.note += "; calibrated on, the calibration's best: " + reached("friction_angle");
      else if (!phi_free)
        c.note +=
            "; the calibration held the bond friction angle, so the envelope's slope is the starting "
            "material's (free dem.bond_friction_angle and calibrate on confined peaks to move it)";
      else
        c.note += "; the calibrated bond friction angle, fitted without this envelope";
    }
    if (c.fem_pass == false && !fem_fit_confined)
      c.note += std::string(c.note.empty() ? "" : "; ") +
                "FEM: fitted to uniaxial creep only, so its pressure sensitivity is the starting material's";
    settle(c, friction_fitted);
    const auto coh = [](const Envelope &e) {
      return e.ok ? std::optional<double>(e.fit.cohesion) : std::nullopt;
    };
    auto &k = cb.relative("strength", "cohesion", "envelope", "MPa", 1e6, lab_env.fit.cohesion, coh(dem_env),
                          coh(fem_env), s.tol.cohesion);
    settle(k, false);
  }
  // Creep
  const auto opt_pos = [](double v) { return v > 0 ? std::optional<double>(v) : std::nullopt; };
  for (const auto &c : creep) {
    const std::string grp = c.calibrate ? "calibration" : "creep";
    const std::string test =
        c.test + (c.ratio ? fmt(" (%.0f%% UCS", 100 * *c.ratio) +
                                (c.sigma3 > 0 ? fmt(", sigma3 %.3g MPa)", c.sigma3 / 1e6) : ")")
                          : fmt(" (sigma1 %.4g MPa)", c.sigma1 / 1e6));
    const std::optional<double> da =
        c.dem.ran ? opt_pos(c.secondary ? c.dem.secondary_axial : c.dem.min_axial) : std::nullopt;
    const std::optional<double> fa =
        c.fem.ran ? opt_pos(c.secondary ? c.fem.secondary_axial : c.fem.min_axial) : std::nullopt;
    const std::string kind = c.secondary ? "secondary" : "min";
    if (c.lab_min_axial) {
      auto &r =
          cb.factor(grp, kind + " axial rate", test, "1/s", c.lab_min_axial, da, fa, s.tol.creep_rate_factor);
      if (!c.dem.ran) r.note = "the DEM run did not finish";
      settle(r, c.calibrate);
    }
    if (c.lab_min_lateral) {
      const auto lateral = [&](const CreepItem::Engine &e) {
        return e.ran ? opt_pos(c.secondary ? e.secondary_lateral : e.min_lateral) : std::nullopt;
      };
      auto &r = cb.factor("creep", kind + " lateral rate", test, "1/s", c.lab_min_lateral, lateral(c.dem),
                          lateral(c.fem), s.tol.lateral_rate_factor);
      settle(r, false);
    }
    if (c.lab_t_f) {
      auto &r = cb.factor("creep", "time to failure", test, "s", c.lab_t_f,
                          c.dem.ran ? std::optional<double>(c.dem.t_f) : std::nullopt,
                          c.fem.ran ? std::optional<double>(c.fem.t_f) : std::nullopt,
                          s.tol.time_to_failure_factor);
      if (c.dem.ran && !c.dem.failed) r.note = fmt("the DEM did not fail in %.3g s", c.dem.duration);
      settle(r, false);
    } else if (c.lab_no_failure_by) {
      ValidationCheck r;
      r.group = "creep", r.quantity = "no failure by", r.test = test, r.unit = "s",
      r.lab = *c.lab_no_failure_by;
      r.tolerance = "no failure";
      if (c.dem.ran)
        r.dem = c.dem.failed ? c.dem.t_f : c.dem.duration, r.dem_pass = !c.dem.failed,
        r.dem_error = c.dem.failed ? "failed" : "-";
      if (c.fem.ran)
        r.fem = c.fem.failed ? c.fem.t_f : c.fem.duration, r.fem_pass = !c.fem.failed,
        r.fem_error = c.fem.failed ? "failed" : "-";
      cb.rows.push_back(r);
      settle(cb.rows.back(), false);
    }
  }
  // Empirical laws, on each engine's creep set (the lab's and the engines' tests the data hold)
  std::vector<Laws> laws;
  {
    const auto law_set = [&](const std::string &engine) {
      Laws L;
      L.engine = engine;
      std::vector<double> rates, tfs, tmins, tf_min, stress, srates;
      // The lab's tests; the engines' runs of them and of the FEM fit's levels.
      for (const auto &c : engine == "lab" ? creep : runs) {
        double rate = 0, srate = 0, tf = -1, tmin = -1, sig = 0;
        if (engine == "lab") {
          if (c.fem_only_fit) continue;
          rate = srate = c.lab_min_axial.value_or(0), tf = c.lab_t_f.value_or(-1);
          tmin = c.lab_t_min.value_or(-1);
          sig = c.ratio && c.sigma1 == 0 ? 0 : c.sigma1;
        } else {
          const CreepItem::Engine &e = engine == "dem" ? c.dem : c.fem;
          if (!e.ran) continue;
          rate = e.min_axial, tf = e.t_f, tmin = e.t_min, sig = e.sigma1;
          srate = c.secondary ? e.secondary_axial : e.min_axial;
        }
        if (c.sigma3 > 0) continue;  // the laws over uniaxial levels
        ++L.tests;
        if (rate > 0 && tf > 0) rates.push_back(rate), tfs.push_back(tf);
        if (tmin > 0 && tf > 0) tmins.push_back(tmin), tf_min.push_back(tf);
        if (srate > 0 && sig > 0) stress.push_back(sig), srates.push_back(srate);
      }
      L.mg = analysis::monkman_grant(rates, tfs);
      L.mt = analysis::minimum_time_law(tmins, tf_min);
      L.sl = analysis::semi_log_rate_law(stress, srates);
      return L;
    };
    for (const char *e : {"lab", "dem", "fem"}) {
      if (std::string(e) == "fem" && !fem_built) continue;
      Laws L = law_set(e);
      if (L.tests > 0) laws.push_back(L);
    }
    const auto find = [&](const char *e) -> const Laws * {
      for (const auto &L : laws)
        if (L.engine == e) return &L;
      return nullptr;
    };
    const Laws *lab = find("lab"), *dem = find("dem"), *fem = find("fem");
    const auto mg_c = [](const Laws *L) {
      return L && L->mg.tests >= 2 ? std::optional<double>(L->mg.constant) : std::nullopt;
    };
    const auto mg_s = [](const Laws *L) {
      return L && L->mg.tests >= 2 ? std::optional<double>(L->mg.log10_spread) : std::nullopt;
    };
    const auto sl = [](const Laws *L) {
      return L && L->sl.ok ? std::optional<double>(L->sl.slope * 1e6) : std::nullopt;
    };
    if (mg_c(lab)) {
      auto &r = cb.factor("law", "Monkman-Grant constant", "creep set", "-", mg_c(lab), mg_c(dem), mg_c(fem),
                          s.tol.monkman_grant_factor);
      settle(r, false);
    } else if (mg_c(dem) || mg_c(fem)) {
      cb.info("law", "Monkman-Grant constant", "creep set", "-", std::nullopt, mg_c(dem), mg_c(fem),
              "the lab tests give no t_f");
    }
    if (mg_s(dem) || mg_s(fem)) {
      ValidationCheck r;
      r.group = "law", r.quantity = "Monkman-Grant spread", r.test = "creep set", r.unit = "decades";
      r.lab = mg_s(lab), r.dem = mg_s(dem), r.fem = mg_s(fem);
      r.tolerance = fmt("<= %.3g", s.tol.monkman_grant_spread);
      if (r.dem) r.dem_pass = *r.dem <= s.tol.monkman_grant_spread;
      if (r.fem) r.fem_pass = *r.fem <= s.tol.monkman_grant_spread;
      r.note = "rate_min x t_f constant over the levels";
      cb.rows.push_back(r);
      settle(cb.rows.back(), false);
    }
    if (sl(lab)) {
      auto &r = cb.relative("law", "semi-log slope", "creep set", "decades/MPa", 1, sl(lab), sl(dem), sl(fem),
                            s.tol.semi_log_slope);
      r.note = "log10 min axial rate against sigma1";
      settle(r, false);
    } else if (sl(dem) || sl(fem)) {
      cb.info("law", "semi-log slope", "creep set", "decades/MPa", std::nullopt, sl(dem), sl(fem),
              "fewer than two lab rates");
    }
    const auto mt = [](const Laws *L) {
      return L && L->mt.tests >= 1 ? std::optional<double>(L->mt.mean_ratio) : std::nullopt;
    };
    if (mt(dem) || mt(fem))
      cb.info("law", "t_min / t_f", "creep set", "-", mt(lab), mt(dem), mt(fem),
              "time of the minimum rate over t_f, mean over the levels");
  }
  for (auto &r : cb.rows) {
    if (r.dem_pass) ++outcome.dem_checked, outcome.dem_passed += *r.dem_pass;
    if (r.fem_pass) ++outcome.fem_checked, outcome.fem_passed += *r.fem_pass;
    if (r.status == "pass") ++outcome.passed;
    if (r.status == "fail") ++outcome.failed;
    if (r.status == "not reached") ++outcome.not_reached;
    if (r.status == "not run") ++outcome.not_run;
  }
  outcome.checks = cb.rows;

  // validation.json
  JsonWriter j;
  j.begin_object();
  j.field("suite", s.name)
      .field("title", s.title)
      .field("suite_file", s.file.string())
      .field("quick", opts.quick);
  j.field("tool", std::string("rockcreep ") + version() + " (" + build_id() + ")").field("date", today());
  j.field("specimen", fmt("%.4g x %.4g mm, resolution %.3g", s.base.dem.specimen.diameter * 1e3,
                          s.base.dem.specimen.height * 1e3, s.base.dem.specimen.resolution_scale));
  j.key("seeds").begin_array();
  for (auto seed : s.seeds) j.value(static_cast<std::int64_t>(seed));
  j.end_array();
  j.field("fem_built", fem_built);
  if (!fem_note.empty()) j.field("fem_note", fem_note);
  j.field("material", std::string("material.yaml"));
  j.key("fem_material");
  if (fem_material.empty())
    j.null();
  else
    j.value(std::string("material_fem.yaml"));
  j.key("datasets").begin_array();
  for (const auto &d : s.datasets) {
    bool cal = false, pred = false;
    for (const auto &it : strength)
      if (it.dataset == d.name) (it.calibrate ? cal : pred) = true;
    for (const auto &c : creep)
      if (c.dataset == d.name) (c.calibrate ? cal : pred) = true;
    if (!cal && !pred) continue;
    j.begin_object()
        .field("name", d.name)
        .field("file", d.file.string())
        .field("kind", validation::to_string(d.data.kind));
    j.field("source", d.data.source).field("role", cal && pred ? "both" : cal ? "calibrate" : "predict");
    j.field("tests", static_cast<int>(test_ids(d.data).size()));
    j.end_object();
  }
  j.end_array();
  j.key("strength").begin_array();
  for (const auto &it : strength) {
    j.begin_object()
        .field("dataset", it.dataset)
        .field("test", it.test)
        .field("role", it.calibrate ? "calibrate" : "predict");
    j.field("sigma3", it.t.sigma3).field("lab_peak", it.t.sigma1_peak);
    opt_value(j, "dem_peak", it.dem_peak);
    opt_value(j, "fem_peak", it.fem_peak && *it.fem_peak > 0 ? it.fem_peak : std::nullopt);
    opt_value(j, "lab_youngs_modulus", it.t.youngs_modulus);
    opt_value(j, "dem_youngs_modulus", it.uniaxial ? it.dem_e : std::nullopt);
    opt_value(j, "fem_youngs_modulus", fem_e);
    j.end_object();
  }
  j.end_array();
  j.key("envelopes").begin_object();
  envelope_json(j, "lab", lab_env);
  envelope_json(j, "dem", dem_env);
  envelope_json(j, "fem", fem_env);
  j.end_object();
  const auto engine_json = [&](const CreepItem::Engine &e) {
    if (!e.ran) {
      j.null();
      return;
    }
    j.begin_object();
    opt_value(j, "min_axial_rate", e.min_axial > 0 ? std::optional<double>(e.min_axial) : std::nullopt);
    opt_value(j, "secondary_axial_rate",
              e.secondary_axial > 0 ? std::optional<double>(e.secondary_axial) : std::nullopt);
    opt_value(j, "min_lateral_rate", e.min_lateral > 0 ? std::optional<double>(e.min_lateral) : std::nullopt);
    opt_value(j, "secondary_lateral_rate",
              e.secondary_lateral > 0 ? std::optional<double>(e.secondary_lateral) : std::nullopt);
    opt_value(j, "time_to_failure", e.t_f > 0 ? std::optional<double>(e.t_f) : std::nullopt);
    opt_value(j, "time_of_minimum", e.t_min > 0 ? std::optional<double>(e.t_min) : std::nullopt);
    j.field("failed", e.failed).field("duration", e.duration).field("sigma1", e.sigma1);
    j.end_object();
  };
  j.key("creep").begin_array();
  for (const auto &c : runs) {
    j.begin_object().field("dataset", c.dataset).field("test", c.test);
    j.field("role", c.fem_only_fit ? "fem_fit" : c.calibrate ? "calibrate" : "predict");
    j.field("sigma1", c.dem.ran ? (c.sigma1 > 0 ? c.sigma1 : c.dem.sigma1) : c.sigma1)
        .field("sigma3", c.sigma3);
    opt_value(j, "stress_ratio", c.ratio);
    j.field("rates", c.secondary ? "secondary" : "minimum");
    j.key("lab");
    if (c.fem_only_fit) {
      j.null();
    } else {
      j.begin_object();
      opt_value(j, "min_axial_rate", c.lab_min_axial);
      opt_value(j, "min_lateral_rate", c.lab_min_lateral);
      opt_value(j, "time_to_failure", c.lab_t_f);
      opt_value(j, "no_failure_by", c.lab_no_failure_by);
      opt_value(j, "time_of_minimum", c.lab_t_min);
      j.end_object();
    }
    j.key("dem");
    engine_json(c.dem);
    j.key("fem");
    engine_json(c.fem);
    j.end_object();
  }
  j.end_array();
  j.key("static_fatigue").begin_array();
  for (const auto &d : s.datasets)
    for (const auto &p : d.data.fatigue) {
      if (!any_selected(s.predict_creep, d.name, p.test, p.sigma3)) continue;
      j.begin_object().field("dataset", d.name).field("test", p.test).field("stress_ratio", p.stress_ratio);
      j.field("sigma3", p.sigma3)
          .field("time_to_failure", p.time_to_failure)
          .field("failed", p.failed)
          .end_object();
    }
  j.end_array();
  j.key("laws").begin_array();
  for (const auto &L : laws) {
    j.begin_object().field("engine", L.engine).field("tests", L.tests);
    j.key("monkman_grant");
    if (L.mg.tests >= 2) {
      j.begin_object().field("constant", L.mg.constant).field("log10_spread", L.mg.log10_spread);
      j.field("exponent", L.mg.exponent).field("tests", static_cast<int>(L.mg.tests)).end_object();
    } else {
      j.null();
    }
    j.key("minimum_time");
    if (L.mt.tests >= 1) {
      j.begin_object()
          .field("mean_ratio", L.mt.mean_ratio)
          .field("min_ratio", L.mt.min_ratio)
          .field("max_ratio", L.mt.max_ratio);
      j.field("log_slope", L.mt.log_slope).field("tests", static_cast<int>(L.mt.tests)).end_object();
    } else {
      j.null();
    }
    j.key("semi_log");
    if (L.sl.ok) {
      j.begin_object().field("slope_per_mpa", L.sl.slope * 1e6).field("r_squared", L.sl.r_squared);
      j.field("tests", static_cast<int>(L.sl.tests)).end_object();
    } else {
      j.null();
    }
    j.end_object();
  }
  j.end_array();
  j.key("checks").begin_array();
  for (const auto &c : outcome.checks) {
    j.begin_object()
        .field("group", c.group)
        .field("quantity", c.quantity)
        .field("test", c.test)
        .field("unit", c.unit);
    opt_value(j, "lab", c.lab);
    opt_value(j, "dem", c.dem);
    opt_value(j, "fem", c.fem);
    j.field("dem_error", c.dem_error).field("fem_error", c.fem_error).field("tolerance", c.tolerance);
    j.key("dem_pass");
    if (c.dem_pass)
      j.value(*c.dem_pass);
    else
      j.null();
    j.key("fem_pass");
    if (c.fem_pass)
      j.value(*c.fem_pass);
    else
      j.null();
    j.field("status", c.status).field("note", c.note).end_object();
  }
  j.end_array();
  j.key("summary").begin_object();
  j.field("checks", static_cast<int>(outcome.checks.size()))
      .field("passed", outcome.passed)
      .field("failed", outcome.failed);
  j.field("not_reached", outcome.not_reached).field("not_run", outcome.not_run);
  j.field("dem_checked", outcome.dem_checked).field("dem_passed", outcome.dem_passed);
  j.field("fem_checked", outcome.fem_checked).field("fem_passed", outcome.fem_passed).end_object();
  j.end_object();
  io::write_file_atomically(dir / "validation.json", j.str() + "\n");

  // checks.csv and checks.md
  {
    const auto csv = [](const std::string &v) {
      if (v.find_first_of(",\"\n") == std::string::npos) return v;
      std::string o = "\"";
      for (char ch : v) o += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      return o + "\"";
    };
    const auto num = [](const std::optional<double> &v) { return v ? fmt("%.6g", *v) : std::string(); };
    const auto pass = [](const std::optional<bool> &v) {
      return v ? std::string(*v ? "pass" : "fail") : std::string();
    };
    std::string out =
        "group,quantity,test,unit,lab,dem,fem,dem_error,fem_error,tolerance,dem_pass,fem_pass,status,note\n";
    std::string md =
        "| group | quantity | test | unit | lab | DEM | FEM | DEM error | FEM error | tolerance | status | "
        "note |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    const auto n4 = [](const std::optional<double> &v) { return v ? fmt("%.4g", *v) : std::string("—"); };
    for (const auto &c : outcome.checks) {
      out += csv(c.group) + "," + csv(c.quantity) + "," + csv(c.test) + "," + csv(c.unit) + "," + num(c.lab) +
             "," + num(c.dem) + "," + num(c.fem) + "," + csv(c.dem_error) + "," + csv(c.fem_error) + "," +
             csv(c.tolerance) + "," + pass(c.dem_pass) + "," + pass(c.fem_pass) + "," + csv(c.status) + "," +
             csv(c.note) + "\n";
      md += "| " + c.group + " | " + c.quantity + " | " + c.test + " | " + c.unit + " | " + n4(c.lab) +
            " | " + n4(c.dem) + " | " + n4(c.fem) + " | " + c.dem_error + " | " + c.fem_error + " | " +
            c.tolerance + " | " + c.status + " | " + c.note + " |\n";
    }
    io::write_file_atomically(dir / "checks.csv", out);
    io::write_file_atomically(dir / "checks.md", md);
  }
  // The report page
  const fs::path script = report_script().parent_path() / "validation.py";
  if (fs::is_regular_file(script)) {
    const int rc = run_python(script, {dir.string(), "--out", (dir / "report").string(), "--version",
                                       std::string(version()) + " (" + build_id() + ")"});
    if (rc != 0) {
      log("the report page failed (exit " + std::to_string(rc) + ")");
      outcome.exit_status = 1;
    } else {
      log("report: " + (dir / "report" / "index.html").string());
    }
  } else {
    log("no report script at " + script.string() +
        " (set ROCKCREEP_REPORT_SCRIPT to report/report.py of the sources)");
    outcome.exit_status = 1;
  }
  return outcome;
}

}  // namespace rockcreep::coupling
