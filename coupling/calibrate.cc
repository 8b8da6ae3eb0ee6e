#include "coupling/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <numeric>
#include <random>
#include <sstream>
#include <thread>

#include "coupling/least_squares.h"
#include "coupling/version.h"
#include "dem/run.h"
#include "io/atomic_file.h"
#include "validation/mohr_coulomb.h"

namespace rockcreep::coupling {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::string fmt(const char *f, double a = 0, double b = 0, double c = 0, double d = 0, double e = 0,
                double g = 0, double h = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, a, b, c, d, e, g, h);
  return buf;
}

// ---- The calibration file ----------------------------------------------------------------------------

using D = Dimension;

// clang-format off
const Table<CalibrationSpec> &calibration_table() {
  static const Table<CalibrationSpec> t("Calibration file (`rockcreep calibrate`)", {
    text<CalibrationSpec>("name", kEngine, "name of the calibrated material (default: the file's name)", field(&CalibrationSpec::name)),
    file_path<CalibrationSpec>("base_case", kRequired, "case whose specimen, material and solver settings the runs use (its protocol is replaced)", Binding<CalibrationSpec>{[](CalibrationSpec &s, const Value &v) { s.base_case_file = v.text; }, [](const CalibrationSpec &s) -> std::optional<Value> { Value v; v.text = s.base_case_file.string(); return v; }}),
    section<CalibrationSpec>("seeds", "list of integers", kNone, "packing seeds; every evaluation uses all of them (default [1, 2, 3])"),
    section<CalibrationSpec>("free", "list", kNone, "free micro-parameters: material keys, or lists of keys moved by one factor"),
    section<CalibrationSpec>("start", "mapping", kNone, "starting values of material keys (key: value with unit)"),
    quantity<CalibrationSpec>("targets.ucs", D::Stress, Range::positive(), kEngine, "uniaxial compressive strength", field(&CalibrationSpec::ucs)),
    quantity<CalibrationSpec>("targets.youngs_modulus", D::Stress, Range::positive(), kEngine, "Young's modulus at 50% of the peak", field(&CalibrationSpec::youngs_modulus)),
    number<CalibrationSpec>("targets.poisson_ratio", Range::open(0, 0.5), kEngine, "Poisson's ratio at 50% of the peak", field(&CalibrationSpec::poisson_ratio)),
    quantity<CalibrationSpec>("targets.friction_angle", D::Angle, Range::open(0, 1.5707963267948966), kEngine, "friction angle of the Mohr-Coulomb line through the peaks (ignored when targets.triaxial is given)", field(&CalibrationSpec::friction_angle)),
    number<CalibrationSpec>("targets.tensile_crack_share", Range::closed(0, 1), kNone, "share of tensile cracks up to the uniaxial peak (default: not a target)", field(&CalibrationSpec::tensile_share)),
    section<CalibrationSpec>("targets.triaxial", "list of {confining, peak}", kNone, "lab triaxial peaks: their Mohr-Coulomb line through the UCS target sets the friction angle target"),
    section<CalibrationSpec>("confinements", "list of stresses", kNone, "confining pressures of the triaxial runs (default [5 MPa, 10 MPa]; [] with a `fit` that leaves out friction_angle: none)"),
    section<CalibrationSpec>("fit", "list of target names", kNone, "the targets fitted, of ucs, youngs_modulus, poisson_ratio, friction_angle, tensile_crack_share, triaxial_peaks (each peak of targets.triaxial; default: every target; the others are measured and recorded)"),
    number<CalibrationSpec>("tolerances.ucs", Range::positive(), kEngine, "relative", field(&CalibrationSpec::tol_ucs)),
    number<CalibrationSpec>("tolerances.youngs_modulus", Range::positive(), kEngine, "relative", field(&CalibrationSpec::tol_youngs_modulus)),
    number<CalibrationSpec>("tolerances.poisson_ratio", Range::positive(), kEngine, "absolute", field(&CalibrationSpec::tol_poisson_ratio)),
    quantity<CalibrationSpec>("tolerances.friction_angle", D::Angle, Range::positive(), kEngine, "absolute", field(&CalibrationSpec::tol_friction_angle)),
    number<CalibrationSpec>("tolerances.triaxial_peak", Range::positive(), kEngine, "relative, each peak of targets.triaxial when `fit` lists triaxial_peaks", field(&CalibrationSpec::tol_triaxial_peak)),
    number<CalibrationSpec>("tolerances.tensile_crack_share", Range::positive(), kEngine, "absolute", field(&CalibrationSpec::tol_tensile_share)),
    integer<CalibrationSpec>("optimizer.max_evaluations", Range::closed(1, 1000), kEngine, "strength evaluations (each runs every seed and test) before giving up", field(&CalibrationSpec::max_evaluations)),
    integer<CalibrationSpec>("optimizer.jobs", Range::closed(1, 256), kEngine, "DEM runs at a time, one thread each (`--jobs` overrides)", field(&CalibrationSpec::jobs)),
    number<CalibrationSpec>("optimizer.jacobian_step", Range::open(0, 1), kEngine, "forward-difference step: ln-factor for multiplicative parameters, rad for angles", field(&CalibrationSpec::jacobian_step)),
    integer<CalibrationSpec>("optimizer.coarse_seeds", Range::closed(0, 1000), kEngine, "a first phase fits the mean of the first N seeds, then every seed (0: one phase on every seed)", field(&CalibrationSpec::coarse_seeds)),
    integer<CalibrationSpec>("optimizer.coarse_max_evaluations", Range::closed(1, 1000), kEngine, "evaluations of the first phase before the second begins", field(&CalibrationSpec::coarse_max_evaluations)),
    quantity<CalibrationSpec>("optimizer.small_specimen.diameter", D::Length, Range::positive(), kNone, "phase 0 fits on specimens of this diameter first (with small_specimen.height; default: no phase 0)", field(&CalibrationSpec::small_diameter)),
    quantity<CalibrationSpec>("optimizer.small_specimen.height", D::Length, Range::positive(), kNone, "height of phase 0's specimens", field(&CalibrationSpec::small_height)),
    integer<CalibrationSpec>("optimizer.small_max_evaluations", Range::closed(1, 1000), kEngine, "evaluations of phase 0 (small specimens, every seed) before the base specimen's phases", field(&CalibrationSpec::small_max_evaluations)),
    integer<CalibrationSpec>("optimizer.small_design", Range::closed(0, 1000), kEngine, "phase 0 begins with a Latin hypercube of N points about the start (factors up to e either way, angles over their bounds) and goes on from the best", field(&CalibrationSpec::small_design)),
    number<CalibrationSpec>("optimizer.small_tolerance", Range::at_least(1), kEngine, "phase 0 ends when every residual is within this many tolerances", field(&CalibrationSpec::small_tolerance)),
    integer<CalibrationSpec>("optimizer.jacobian_seeds", Range::closed(0, 1000), kEngine, "the forward differences of the Jacobian run on the first N seeds only (0: all)", field(&CalibrationSpec::jacobian_seeds)),
    number<CalibrationSpec>("optimizer.post_peak_fraction", Range::open(0, 1), kEngine, "strength runs stop when the stress falls below this fraction of the peak", field(&CalibrationSpec::post_peak_fraction)),
    section<CalibrationSpec>("creep.levels", "list of numbers", kNone, "creep stress levels as fractions of the specimen's UCS (no creep step without them)"),
    section<CalibrationSpec>("creep.axial_rates", "list of strain rates", kNone, "target secondary axial creep rate at each level"),
    section<CalibrationSpec>("creep.free", "list", kNone, "free PSC keys (default [psc.beta1, psc.beta2])"),
    section<CalibrationSpec>("creep.seeds", "list of integers", kNone, "seeds of the creep runs (default: the first of `seeds`)"),
    choice<CalibrationSpec>("creep.rate", {"secondary", "minimum"}, "secondary", "what axial_rates are: secondary (the slope over the middle third of the hold) or minimum rates", Binding<CalibrationSpec>{[](CalibrationSpec &s, const Value &v) { s.creep_minimum_rates = v.text == "minimum"; }, [](const CalibrationSpec &s) -> std::optional<Value> { Value v; v.text = s.creep_minimum_rates ? "minimum" : "secondary"; return v; }}),
    number<CalibrationSpec>("creep.rate_factor", Range::positive(), kEngine, "success: every rate within this factor of its target", field(&CalibrationSpec::rate_factor)),
    section<CalibrationSpec>("creep.check_levels", "list of numbers", kNone, "levels (fractions of UCS) run once on the calibrated material and recorded, not fitted (e.g. [0.5, 0.6], where the seed's specimen does not fail)"),
    integer<CalibrationSpec>("creep.max_evaluations", Range::closed(1, 100), kEngine, "creep evaluations before giving up", field(&CalibrationSpec::creep_max_evaluations)),
  });
  return t;
}
// clang-format on

[[noreturn]] void fail(const CalibrationSpec &s, const YAML::Node &n, const std::string &key,
                       const std::string &what) {
  throw CaseError(s.file.string(), line_of(n), key, what);
}

std::vector<std::uint64_t> read_seeds(const CalibrationSpec &s, const YAML::Node &n, const std::string &key) {
  if (!n.IsSequence() || n.size() == 0) fail(s, n, key, "expected a non-empty list of seeds, e.g. [1, 2, 3]");
  std::vector<std::uint64_t> out;
  for (const auto &item : n) {
    std::uint64_t v = 0;
    try {
      const std::string t = item.Scalar();
      std::size_t used = 0;
      const long long x = std::stoll(t, &used);
      if (used != t.size() || x < 0) throw std::invalid_argument(t);
      v = static_cast<std::uint64_t>(x);
    } catch (const std::exception &) {
      fail(s, item, key, "expected an integer >= 0, got '" + (item.IsScalar() ? item.Scalar() : "?") + "'");
    }
    if (std::find(out.begin(), out.end(), v) != out.end()) fail(s, item, key, "seed listed twice");
    out.push_back(v);
  }
  return out;
}

double read_quantity(const CalibrationSpec &s, const YAML::Node &n, const std::string &key, Dimension d) {
  if (!n.IsScalar()) fail(s, n, key, "expected a " + std::string(dimension_name(d)));
  try {
    return parse_quantity(n.Scalar(), d).value;
  } catch (const UnitError &e) {
    fail(s, n, key, e.what());
  }
}

std::vector<double> read_quantities(const CalibrationSpec &s, const YAML::Node &n, const std::string &key,
                                    Dimension d) {
  if (!n.IsSequence() || n.size() == 0) fail(s, n, key, "expected a non-empty list");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i)
    out.push_back(read_quantity(s, n[i], key + "[" + std::to_string(i) + "]", d));
  return out;
}

const KeySpec &free_key(const CalibrationSpec &s, const YAML::Node &n, const std::string &key) {
  const std::string path = n.IsScalar() ? n.Scalar() : "";
  const KeySpec *spec = material_key(path);
  if (!spec || path.rfind("fem.", 0) == 0 || path == "reference_ucs" || path == "density") {
    std::vector<std::string> names;
    for (const auto &k : material_number_keys())
      if (k.rfind("dem.", 0) == 0 || k.rfind("psc.", 0) == 0) names.push_back(k);
    const std::string near = nearest(path, names);
    fail(s, n, key,
         "'" + path + "' is not a DEM or PSC material key" +
             (near.empty() ? "" : " (did you mean '" + near + "'?)") +
             "; e.g. dem.bond_modulus, dem.bond_friction_angle, psc.beta2");
  }
  return *spec;
}

// The base case on phase 0's smaller specimen.
Case small_case(const CalibrationSpec &s, const Case &base) {
  Case c = base;
  c.dem.specimen.diameter = s.small_diameter;
  c.dem.specimen.height = s.small_height;
  return c;
}

FreeParameter read_free(const CalibrationSpec &s, const YAML::Node &n, const std::string &key) {
  FreeParameter p;
  std::vector<YAML::Node> items;
  if (n.IsSequence()) {
    for (const auto &i : n) items.push_back(i);
  } else {
    items.push_back(n);
  }
  if (items.empty()) fail(s, n, key, "an empty group");
  for (std::size_t i = 0; i < items.size(); ++i) {
    const KeySpec &spec = free_key(s, items[i], key);
    const bool additive = spec.dimension == Dimension::Angle;
    if (i > 0 && additive != p.additive)
      fail(s, items[i], key, "an angle cannot be tied to a key of another kind");
    p.additive = additive;
    if (std::find(p.keys.begin(), p.keys.end(), spec.path) != p.keys.end())
      fail(s, items[i], key, "key listed twice");
    p.keys.push_back(spec.path);
    const double lo = additive ? std::max(0.0, spec.range.lo) : std::max(spec.range.lo, 0.0);
    const double hi = additive ? std::min(80 * kDeg, spec.range.hi) : spec.range.hi;
    p.lo = i == 0 ? lo : std::max(p.lo, lo);
    p.hi = i == 0 ? hi : std::min(p.hi, hi);
  }
  return p;
}

}  // namespace

std::string FreeParameter::name() const {
  std::string n;
  for (const auto &k : keys) n += (n.empty() ? "" : "+") + k;
  return n;
}

CalibrationSpec load_calibration(const std::filesystem::path &file) {
  CalibrationSpec s;
  s.file = file;
  s.name = file.stem().string();
  const std::string text = read_input_file(file, file.string(), 1, "(file)", "calibration file");
  const YAML::Node root = load_yaml_text(text, file.string());
  if (root.IsNull()) throw CaseError(file.string(), 1, "(document)", "the calibration file is empty");
  ReadContext ctx;
  ctx.file = file.string();
  ctx.base_dir = file.parent_path().string();
  calibration_table().read(root, ctx, s);
  s.base = load_case(s.base_case_file);
  s.seeds =
      root["seeds"].IsDefined() ? read_seeds(s, root["seeds"], "seeds") : std::vector<std::uint64_t>{1, 2, 3};
  if (root["free"].IsDefined()) {
    const YAML::Node f = root["free"];
    if (!f.IsSequence()) fail(s, f, "free", "expected a list of material keys (or lists of keys)");
    for (std::size_t i = 0; i < f.size(); ++i) {
      FreeParameter p = read_free(s, f[i], "free[" + std::to_string(i) + "]");
      for (const auto &q : s.free)
        for (const auto &k : p.keys)
          if (std::find(q.keys.begin(), q.keys.end(), k) != q.keys.end())
            fail(s, f[i], "free[" + std::to_string(i) + "]", "'" + k + "' is already free");
      s.free.push_back(p);
    }
  }
  if (root["start"].IsDefined()) {
    const YAML::Node st = root["start"];
    if (!st.IsMap()) fail(s, st, "start", "expected a mapping of material keys to values");
    for (auto it = st.begin(); it != st.end(); ++it) {
      const std::string key = "start." + it->first.Scalar();
      const KeySpec &spec = free_key(s, it->first, key);
      const double v = read_quantity(s, it->second, key, spec.dimension);
      if (!spec.range.contains(v)) fail(s, it->second, key, "must be " + spec.range.describe(spec.dimension));
      set_material_value(s.base, spec.path, v);
      s.start[spec.path] = v;
    }
  }
  const YAML::Node targets = root["targets"];
  if (targets.IsDefined() && targets["triaxial"].IsDefined()) {
    const YAML::Node tx = targets["triaxial"];
    if (!tx.IsSequence() || tx.size() == 0)
      fail(s, tx, "targets.triaxial", "expected a list of {confining, peak}");
    for (std::size_t i = 0; i < tx.size(); ++i) {
      const std::string key = "targets.triaxial[" + std::to_string(i) + "]";
      if (!tx[i].IsMap() || !tx[i]["confining"] || !tx[i]["peak"])
        fail(s, tx[i], key, "expected {confining: <stress>, peak: <stress>}");
      s.triaxial_peaks.push_back({read_quantity(s, tx[i]["confining"], key + ".confining", D::Stress),
                                  read_quantity(s, tx[i]["peak"], key + ".peak", D::Stress)});
    }
    std::vector<double> s3{0.0}, s1{s.ucs};
    for (const auto &[a, b] : s.triaxial_peaks) s3.push_back(a), s1.push_back(b);
    try {
      s.friction_angle = validation::fit_mohr_coulomb(s3, s1).friction_angle;
    } catch (const std::invalid_argument &e) {
      fail(s, tx, "targets.triaxial", std::string("no friction angle from these peaks: ") + e.what());
    }
  }
  if (root["fit"].IsDefined()) {
    const YAML::Node f = root["fit"];
    if (!f.IsSequence() || f.size() == 0)
      fail(s, f, "fit", "expected a non-empty list of targets, e.g. [ucs, youngs_modulus]");
    s.fit_ucs = s.fit_youngs_modulus = s.fit_poisson_ratio = s.fit_friction_angle = false;
    bool share = false;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::string t = f[i].IsScalar() ? f[i].Scalar() : "";
      bool *flag = t == "ucs"                   ? &s.fit_ucs
                   : t == "youngs_modulus"      ? &s.fit_youngs_modulus
                   : t == "poisson_ratio"       ? &s.fit_poisson_ratio
                   : t == "friction_angle"      ? &s.fit_friction_angle
                   : t == "tensile_crack_share" ? &share
                   : t == "triaxial_peaks"      ? &s.fit_triaxial_peaks
                                                : nullptr;
      const std::string key = "fit[" + std::to_string(i) + "]";
      if (!flag)
        fail(s, f[i], key,
             "'" + t +
                 "' is not a target; the targets are ucs, youngs_modulus, poisson_ratio, friction_angle, "
                 "tensile_crack_share, triaxial_peaks");
      if (*flag) fail(s, f[i], key, "'" + t + "' is listed twice");
      *flag = true;
    }
    if (share && s.tensile_share < 0)
      fail(s, f, "fit", "tensile_crack_share is fitted but targets.tensile_crack_share is not given");
    if (!share) s.tensile_share = -1;
    if (s.fit_triaxial_peaks && s.triaxial_peaks.empty())
      fail(s, f, "fit", "triaxial_peaks is fitted but targets.triaxial gives no peaks");
  }
  if (root["confinements"].IsDefined() && root["confinements"].IsSequence() &&
      root["confinements"].size() == 0) {
    if (s.fit_friction_angle)
      fail(s, root["confinements"], "confinements",
           "the friction angle target needs triaxial runs (or a `fit` list without friction_angle)");
    s.confinements.clear();
  } else if (root["confinements"].IsDefined()) {
    s.confinements = read_quantities(s, root["confinements"], "confinements", D::Stress);
    for (double c : s.confinements)
      if (!(c > 0)) fail(s, root["confinements"], "confinements", "every confining pressure must be > 0");
  }
  if (s.fit_triaxial_peaks)
    for (const auto &peak : s.triaxial_peaks) {
      const double s3 = peak.first;
      if (!(s3 > 0))
        fail(s, targets["triaxial"], "targets.triaxial",
             "a fitted triaxial peak needs a confining pressure > 0 (a uniaxial peak is the ucs target)");
      if (std::none_of(s.confinements.begin(), s.confinements.end(),
                       [&](double c) { return std::fabs(c - s3) <= 1e-6 * s3; }))
        s.confinements.push_back(s3);
    }
  const YAML::Node creep = root["creep"];
  if (creep.IsDefined() && creep.IsMap()) {
    if (creep["levels"].IsDefined()) {
      s.creep_levels = read_quantities(s, creep["levels"], "creep.levels", D::Dimensionless);
      for (double l : s.creep_levels)
        if (!(l > 0 && l < 1)) fail(s, creep["levels"], "creep.levels", "every level must be in (0, 1)");
      if (!creep["axial_rates"].IsDefined())
        fail(s, creep, "creep.axial_rates", "is required with creep.levels");
      s.creep_axial_rates = read_quantities(s, creep["axial_rates"], "creep.axial_rates", D::StrainRate);
      if (s.creep_axial_rates.size() != s.creep_levels.size())
        fail(s, creep["axial_rates"], "creep.axial_rates", "needs one rate per level");
      for (double r : s.creep_axial_rates)
        if (!(r > 0)) fail(s, creep["axial_rates"], "creep.axial_rates", "every rate must be > 0");
    }
    if (creep["free"].IsDefined()) {
      const YAML::Node f = creep["free"];
      if (!f.IsSequence() || f.size() == 0) fail(s, f, "creep.free", "expected a list of psc keys");
      s.creep_free.clear();
      for (std::size_t i = 0; i < f.size(); ++i) {
        const std::string key = "creep.free[" + std::to_string(i) + "]";
        const KeySpec &spec = free_key(s, f[i], key);
        if (spec.path.rfind("psc.", 0) != 0) fail(s, f[i], key, "creep calibration frees psc keys only");
        s.creep_free.push_back(spec.path);
      }
    }
    if (creep["check_levels"].IsDefined()) {
      s.creep_check_levels =
          read_quantities(s, creep["check_levels"], "creep.check_levels", D::Dimensionless);
      for (double l : s.creep_check_levels)
        if (!(l > 0 && l < 1))
          fail(s, creep["check_levels"], "creep.check_levels", "every level must be in (0, 1)");
      if (s.creep_levels.empty())
        fail(s, creep["check_levels"], "creep.check_levels",
             "needs creep.levels (the fitted levels) beside it");
    }
    s.creep_seeds = creep["seeds"].IsDefined() ? read_seeds(s, creep["seeds"], "creep.seeds")
                                               : std::vector<std::uint64_t>{s.seeds.front()};
  }
  const YAML::Node small = root["optimizer"].IsDefined() ? root["optimizer"]["small_specimen"] : YAML::Node();
  if ((s.small_diameter > 0) != (s.small_height > 0))
    fail(s, small, "optimizer.small_specimen", "needs both diameter and height");
  if (s.small_diameter > 0) {
    if (s.small_diameter > s.base.dem.specimen.diameter || s.small_height > s.base.dem.specimen.height)
      fail(s, small, "optimizer.small_specimen",
           fmt("must not be larger than the base case's specimen (%.4g x %.4g mm)",
               s.base.dem.specimen.diameter * 1e3, s.base.dem.specimen.height * 1e3));
    if (s.free.empty()) fail(s, small, "optimizer.small_specimen", "needs free micro-parameters (`free`)");
  }
  if (s.small_design > 0 && !(s.small_diameter > 0))
    fail(s, root["optimizer"]["small_design"], "optimizer.small_design", "needs optimizer.small_specimen");
  if (s.small_design >= s.small_max_evaluations && s.small_diameter > 0)
    fail(s, root["optimizer"]["small_design"], "optimizer.small_design",
         "must be less than optimizer.small_max_evaluations (" + std::to_string(s.small_max_evaluations) +
             "): the design counts as phase 0 evaluations");
  if (s.free.empty() && s.creep_levels.empty())
    throw CaseError(s.file.string(), line_of(root), "free",
                    "nothing to calibrate: give `free` keys or `creep` targets");
  // The engines check the starting configuration before anything runs.
  try {
    dem::validate(s.base.dem);
  } catch (const dem::ConfigError &e) {
    throw CaseError(s.file.string(), line_of(root["start"].IsDefined() ? root["start"] : root), "start",
                    std::string("the starting material is not valid: ") + e.what());
  }
  if (s.small_diameter > 0) {
    try {
      dem::validate(small_case(s, s.base).dem);
    } catch (const dem::ConfigError &e) {
      fail(s, small, "optimizer.small_specimen", std::string("not a valid specimen: ") + e.what());
    }
  }
  return s;
}

double tensile_share_residual(double share, double target, double tol) {
  auto y = [](double p) { return std::asin(std::sqrt(std::clamp(p, 0.0, 1.0))); };
  const double d = y(share) - y(target);
  const double w = d >= 0 ? y(target + tol) - y(target) : y(target) - y(target - tol);
  return w > 0 ? d / w : (share - target) / tol;
}

// ---- Running the tests --------------------------------------------------------------------------------

namespace {

// A DEM run without a run folder: keeps what a calibration needs.
class QuietObserver : public dem::Observer {
 public:
  explicit QuietObserver(const std::atomic<bool> *stop) : stop_(stop) {}
  void on_sample(const dem::HistorySample &h) override {
    if (h.axial_stress > peak_) {
      peak_ = h.axial_stress;
      const double total = static_cast<double>(h.cracks_tensile + h.cracks_shear);
      share_at_peak_ = total > 0 ? h.cracks_tensile / total : 0.0;
    }
    last_creep_time = h.creep_time;
  }
  bool stop_requested() override { return stop_ && stop_->load(); }
  double share_at_peak() const { return share_at_peak_; }
  double last_creep_time = 0;  // s, of the last sample

 private:
  const std::atomic<bool> *stop_;
  double peak_ = -1e300, share_at_peak_ = 0;
};

struct StrengthRun {
  double peak = 0, youngs_modulus = 0, poisson_ratio = 0, tensile_share = 0;
};

dem::Config run_config(const Case &c, std::uint64_t seed, const std::optional<dem::Packing> &packing) {
  dem::Config cfg = c.dem;
  cfg.specimen.seed = seed;
  cfg.specimen.packing = packing;
  cfg.solver.threads = 1;
  cfg.solver.max_wall_time = 0;
  cfg.output.snapshot_count = 0;
  return cfg;
}

double ramp_rate(const Case &c) {
  for (const auto &st : c.dem.protocol)
    if (st.kind == dem::StageKind::LoadStrain) return st.axial_strain_rate;
  return 0.5;
}

StrengthRun strength_run(const Case &c, std::uint64_t seed, const std::optional<dem::Packing> &packing,
                         double confining, double post_peak, const std::atomic<bool> *stop) {
  dem::Config cfg = run_config(c, seed, packing);
  cfg.protocol.clear();
  if (confining > 0) {
    dem::Stage conf;
    conf.kind = dem::StageKind::Confine;
    conf.confining_pressure = confining;
    cfg.protocol.push_back(conf);
  }
  dem::Stage ramp;
  ramp.kind = dem::StageKind::LoadStrain;
  ramp.axial_strain_rate = ramp_rate(c);
  ramp.post_peak_fraction = post_peak;
  ramp.max_axial_strain = 0.05;
  cfg.protocol.push_back(ramp);
  QuietObserver obs(stop);
  const dem::Result r = dem::run(cfg, obs);
  if (r.status == dem::RunStatus::Stopped) throw std::runtime_error("calibration stopped");
  return {r.peak_axial_stress, r.youngs_modulus, r.poisson_ratio, obs.share_at_peak()};
}

struct CreepRun {
  double axial_rate = 0, lateral_rate = 0, time_to_failure = -1;
  bool failed = false;
  dem::RunStatus status = dem::RunStatus::Completed;
  double creep_time = 0;  // s the hold ran
};

CreepRun creep_run(const Case &c, std::uint64_t seed, const std::optional<dem::Packing> &packing,
                   double stress, const std::atomic<bool> *stop, bool minimum_rates) {
  dem::Config cfg = run_config(c, seed, packing);
  cfg.protocol.clear();
  dem::Stage ramp;
  ramp.kind = dem::StageKind::LoadStress;
  ramp.target_axial_stress = stress;
  ramp.stress_rate = 1e6;
  dem::Stage hold;
  hold.kind = dem::StageKind::Hold;
  hold.target_axial_stress = stress;
  hold.until_failure = true;
  hold.duration = 1000 * 31557600.0;
  cfg.protocol = {ramp, hold};
  QuietObserver obs(stop);
  const dem::Result r = dem::run(cfg, obs);
  if (r.status == dem::RunStatus::Stopped) throw std::runtime_error("calibration stopped");
  CreepRun out;
  out.axial_rate = minimum_rates ? r.min_axial_strain_rate : r.secondary_axial_strain_rate;
  out.lateral_rate = minimum_rates ? r.min_lateral_strain_rate : r.secondary_lateral_strain_rate;
  out.time_to_failure = r.time_to_failure, out.failed = r.status == dem::RunStatus::Failed;
  out.status = r.status;
  out.creep_time = obs.last_creep_time;
  return out;
}

// Runs the tasks `jobs` at a time; the first exception is rethrown after all have ended.
void run_parallel(std::vector<std::function<void()>> &tasks, int jobs) {
  std::size_t next = 0;
  std::mutex m;
  std::exception_ptr error;
  auto worker = [&]() {
    for (;;) {
      std::size_t k;
      {
        std::lock_guard<std::mutex> lock(m);
        if (next >= tasks.size() || error) return;
        k = next++;
      }
      try {
        tasks[k]();
      } catch (...) {
        std::lock_guard<std::mutex> lock(m);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::max(1, std::min<int>(jobs, static_cast<int>(tasks.size()))); ++j)
    pool.emplace_back(worker);
  for (auto &t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

double mean(const std::vector<double> &v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}
double sample_sd(const std::vector<double> &v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

using Packings = std::map<std::uint64_t, std::optional<dem::Packing>>;

StrengthOutcome evaluate_strength(const CalibrationSpec &spec, const Case &c, const Packings &packings,
                                  int jobs, const std::atomic<bool> *stop, std::size_t seed_count = 0) {
  const std::size_t ns = seed_count > 0 ? std::min(seed_count, spec.seeds.size()) : spec.seeds.size();
  const std::size_t nt = 1 + spec.confinements.size();
  std::vector<StrengthRun> runs(ns * nt);
  std::vector<std::function<void()>> tasks;
  // Longest first (triaxial), so the pool ends together.
  for (std::size_t t = nt; t-- > 0;)
    for (std::size_t k = 0; k < ns; ++k)
      tasks.push_back([&, k, t]() {
        const std::uint64_t seed = spec.seeds[k];
        const double conf = t == 0 ? 0.0 : spec.confinements[t - 1];
        runs[k * nt + t] = strength_run(c, seed, packings.at(seed), conf, spec.post_peak_fraction, stop);
      });
  run_parallel(tasks, jobs);
  StrengthOutcome o;
  std::vector<double> shares, cohesions;
  o.peaks.assign(spec.confinements.size(), 0.0);
  for (std::size_t k = 0; k < ns; ++k) {
    const StrengthRun &u = runs[k * nt];
    o.seed_ucs.push_back(u.peak);
    o.seed_youngs_modulus.push_back(u.youngs_modulus);
    o.seed_poisson_ratio.push_back(u.poisson_ratio);
    shares.push_back(u.tensile_share);
    std::vector<double> s3{0.0}, s1{u.peak};
    for (std::size_t t = 1; t < nt; ++t) {
      s3.push_back(spec.confinements[t - 1]);
      s1.push_back(runs[k * nt + t].peak);
      o.peaks[t - 1] += runs[k * nt + t].peak / ns;
    }
    double phi = 0, coh = 0;
    try {
      const auto fit = validation::fit_mohr_coulomb(s3, s1);
      phi = fit.friction_angle, coh = fit.cohesion;
    } catch (const std::invalid_argument &) {
      phi = 0, coh = 0;  // peaks that do not rise with confinement: no friction
    }
    o.seed_friction_angle.push_back(phi);
    cohesions.push_back(coh);
  }
  o.ucs = mean(o.seed_ucs), o.ucs_sd = sample_sd(o.seed_ucs);
  o.youngs_modulus = mean(o.seed_youngs_modulus), o.youngs_modulus_sd = sample_sd(o.seed_youngs_modulus);
  o.poisson_ratio = mean(o.seed_poisson_ratio), o.poisson_ratio_sd = sample_sd(o.seed_poisson_ratio);
  o.friction_angle = mean(o.seed_friction_angle), o.friction_angle_sd = sample_sd(o.seed_friction_angle);
  o.cohesion = mean(cohesions);
  o.tensile_share = mean(shares);
  return o;
}

std::vector<double> strength_residuals(const CalibrationSpec &s, const StrengthOutcome &o) {
  // UCS and E as log ratios: a factor off is the same residual above and below the target, and a power
  // law in the micro-parameters (E grows in proportion to the moduli) is linear in their logs.
  const auto log_ratio = [](double v, double target, double tol) {
    return v > 0 ? std::log(v / target) / std::log1p(tol) : -1e3;
  };
  std::vector<double> r;
  if (s.fit_ucs) r.push_back(log_ratio(o.ucs, s.ucs, s.tol_ucs));
  if (s.fit_youngs_modulus) r.push_back(log_ratio(o.youngs_modulus, s.youngs_modulus, s.tol_youngs_modulus));
  if (s.fit_poisson_ratio) r.push_back((o.poisson_ratio - s.poisson_ratio) / s.tol_poisson_ratio);
  if (s.fit_friction_angle) r.push_back((o.friction_angle - s.friction_angle) / s.tol_friction_angle);
  if (s.fit_triaxial_peaks)
    for (const auto &[s3, s1] : s.triaxial_peaks)
      for (std::size_t i = 0; i < s.confinements.size() && i < o.peaks.size(); ++i)
        if (std::fabs(s.confinements[i] - s3) <= 1e-6 * s3) {
          r.push_back(log_ratio(o.peaks[i], s1, s.tol_triaxial_peak));
          break;
        }
  if (s.tensile_share >= 0)
    r.push_back(tensile_share_residual(o.tensile_share, s.tensile_share, s.tol_tensile_share));
  return r;
}

std::string describe_strength(const StrengthOutcome &o) {
  return fmt(
      "UCS %.2f MPa, E %.2f GPa, nu %.3f, friction angle %.1f deg, cohesion %.2f MPa, tensile share %.2f",
      o.ucs / 1e6, o.youngs_modulus / 1e9, o.poisson_ratio, o.friction_angle / kDeg, o.cohesion / 1e6,
      o.tensile_share);
}

bool all_within(const std::vector<double> &r) {
  return std::all_of(r.begin(), r.end(), [](double x) { return std::fabs(x) <= 1.0; });
}

// ---- Parameters <-> material -----------------------------------------------------------------------------

// Rounds to 4 significant digits: the values written to the material file are those evaluated.
double round4(double v) {
  if (v == 0 || !std::isfinite(v)) return v;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return std::strtod(buf, nullptr);
}

// For multiplicative parameters x = ln(value/start) of the group's first key; every key of the group gets
// start x exp(x). Angles: x = value (rad).
Case apply(const Case &base, const std::vector<FreeParameter> &free,
           const std::map<std::string, double> &start, const std::vector<double> &x) {
  Case c = base;
  for (std::size_t j = 0; j < free.size(); ++j)
    for (const auto &k : free[j].keys) {
      const double v = free[j].additive ? x[j] : start.at(k) * std::exp(x[j]);
      const double shown = free[j].additive ? round4(v / kDeg) * kDeg : round4(v);
      set_material_value(c, k, shown);
    }
  return c;
}

std::string describe_parameters(const Case &c, const std::vector<FreeParameter> &free) {
  std::string out;
  for (const auto &p : free)
    for (const auto &k : p.keys) {
      const KeySpec *spec = material_key(k);
      const double v = material_value(c, k);
      std::string t;
      if (spec->dimension == Dimension::Angle)
        t = fmt("%.4g deg", v / kDeg);
      else if (spec->dimension == Dimension::Stress)
        t = v >= 1e9 ? fmt("%.4g GPa", v / 1e9) : fmt("%.4g MPa", v / 1e6);
      else if (spec->dimension == Dimension::Velocity)
        t = fmt("%.4g m/s", v);
      else
        t = fmt("%.4g", v);
      out += (out.empty() ? "" : ", ") + k.substr(k.find('.') + 1) + " " + t;
    }
  return out;
}

std::string describe_residuals(const std::vector<double> &r) {
  std::string out = "residuals (miss/tolerance)";
  for (double v : r) out += fmt(" %+.2f", v);
  return out + fmt(", |r| %.3g", std::sqrt(norm2(r)));
}

Packings make_packings(const Case &c, const std::vector<std::uint64_t> &seeds, int jobs,
                       const std::atomic<bool> *stop) {
  Packings out;
  std::vector<std::function<void()>> tasks;
  std::mutex m;
  for (auto seed : seeds) {
    out[seed] = std::nullopt;
    tasks.push_back([&, seed]() {
      QuietObserver obs(stop);
      dem::Packing p = dem::generate_packing(run_config(c, seed, std::nullopt), obs);
      std::lock_guard<std::mutex> lock(m);
      out[seed] = std::move(p);
    });
  }
  run_parallel(tasks, jobs);
  return out;
}

// n points of a Latin hypercube in [0, 1]^d: each dimension's n strata hold one point each, at a random
// place in the stratum; the strata are matched by random permutations (a fixed seed: the same points on
// every machine).
std::vector<std::vector<double>> latin_hypercube(int n, std::size_t d, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto uniform = [&]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  std::vector<std::vector<double>> u(n, std::vector<double>(d));
  for (std::size_t j = 0; j < d; ++j) {
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[rng() % static_cast<std::uint64_t>(i + 1)]);
    for (int i = 0; i < n; ++i) u[i][j] = (perm[i] + uniform()) / n;
  }
  return u;
}

std::string today() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", std::gmtime(&t));
  return buf;
}

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

// ---- The calibration ------------------------------------------------------------------------------------

CalibrationResult calibrate(const CalibrationSpec &spec, const CalibrateOptions &opts) {
  const double t0 = wall_now();
  auto log = [&](const std::string &m) {
    if (opts.log) opts.log(m + fmt(" [%.0f s]", wall_now() - t0));
  };
  const int jobs = opts.jobs > 0 ? opts.jobs : spec.jobs;
  CalibrationResult res;

  // Strength: packings once per seed (starting material), then the optimiser.
  std::map<std::string, double> start;
  for (const auto &p : spec.free)
    for (const auto &k : p.keys) start[k] = material_value(spec.base, k);
  std::vector<double> x0(spec.free.size());
  LeastSquaresProblem prob;
  prob.n = spec.free.size();
  for (std::size_t j = 0; j < prob.n; ++j) {
    const FreeParameter &p = spec.free[j];
    const double s = start.at(p.keys.front());
    if (p.additive) {
      x0[j] = s;
      prob.lo.push_back(p.lo), prob.hi.push_back(p.hi);
    } else {
      x0[j] = 0;
      // Bounds of every key of the group, as ln-factors of its start.
      double lo = -std::log(1e3), hi = std::log(1e3);
      for (const auto &k : p.keys) {
        const double sk = start.at(k);
        if (p.lo > 0) lo = std::max(lo, std::log(p.lo / sk));
        if (std::isfinite(p.hi)) hi = std::min(hi, std::log(p.hi / sk));
      }
      prob.lo.push_back(lo), prob.hi.push_back(hi);
    }
    prob.fd_step.push_back(spec.jacobian_step);
    // A trust-region unit of 1 in ln (a factor e) and 0.25 rad (14 degrees) for angles.
    prob.scale.push_back(p.additive ? 0.25 : 1.0);
  }
  Case current = spec.base;
  if (!spec.free.empty()) {
    log("calibrate: " + std::to_string(spec.seeds.size()) + " packings (genesis once per seed)");
    const Packings packings = make_packings(spec.base, spec.seeds, jobs, opts.stop);
    int evaluation = 0, jacobian_evaluation = 0;
    std::map<std::vector<double>, StrengthOutcome> outcomes;
    prob.residuals = [&](const std::vector<double> &x) {
      const Case c = apply(spec.base, spec.free, start, x);
      const StrengthOutcome o = evaluate_strength(spec, c, packings, jobs, opts.stop);
      outcomes[x] = o;
      const std::vector<double> r = strength_residuals(spec, o);
      log(fmt("calibrate: evaluation %.0f: ", ++evaluation) + describe_parameters(c, spec.free));
      log("calibrate:   " + describe_strength(o) + "; " + describe_residuals(r));
      return r;
    };
    // Residuals on the first `ns` seeds, logged as "<label> <count> (<ns> seeds)".
    auto on_first_seeds = [&](const char *label, int ns, int *count) {
      return [&, label, ns, count](const std::vector<double> &x) {
        const Case c = apply(spec.base, spec.free, start, x);
        const StrengthOutcome o = evaluate_strength(spec, c, packings, jobs, opts.stop, ns);
        const std::vector<double> r = strength_residuals(spec, o);
        log(std::string("calibrate: ") + label + fmt(" %.0f", ++*count) + fmt(" (%.0f seeds): ", ns) +
            describe_parameters(c, spec.free));
        log("calibrate:   " + describe_strength(o) + "; " + describe_residuals(r));
        return r;
      };
    };
    if (spec.jacobian_seeds > 0 && static_cast<std::size_t>(spec.jacobian_seeds) < spec.seeds.size())
      prob.jacobian_residuals = on_first_seeds("difference", spec.jacobian_seeds, &jacobian_evaluation);
    prob.done = all_within;
    if (spec.small_diameter > 0) {
      // Phase 0: every seed on the small specimens (their own packings), forward differences included
      // (a small specimen scatters more from seed to seed, so no one seed stands for the mean).
      const Case small_base = small_case(spec, spec.base);
      log(fmt("calibrate: phase 0 on %.4g x %.4g mm specimens, ", spec.small_diameter * 1e3,
              spec.small_height * 1e3) +
          std::to_string(spec.seeds.size()) + " seeds (genesis once per seed)");
      const Packings small_packings = make_packings(small_base, spec.seeds, jobs, opts.stop);
      std::map<std::vector<double>, StrengthOutcome> small_outcomes;
      LeastSquaresProblem small = prob;
      small.jacobian_residuals = nullptr;
      small.done = [&](const std::vector<double> &r) {
        return std::all_of(r.begin(), r.end(),
                           [&](double v) { return std::fabs(v) <= spec.small_tolerance; });
      };
      small.residuals = [&](const std::vector<double> &x) {
        const Case c = apply(small_base, spec.free, start, x);
        const StrengthOutcome o = evaluate_strength(spec, c, small_packings, jobs, opts.stop);
        small_outcomes[x] = o;
        const std::vector<double> r = strength_residuals(spec, o);
        log(fmt("calibrate: small evaluation %.0f: ", ++res.small_evaluations) +
            describe_parameters(c, spec.free));
        log("calibrate:   " + describe_strength(o) + "; " + describe_residuals(r));
        return r;
      };
      int budget = spec.small_max_evaluations;
      if (spec.small_design > 0) {
        // The design and the start; the optimiser goes on from the best (its first evaluation is that
        // point's, not run again).
        std::vector<std::vector<double>> points{x0};
        for (const auto &u : latin_hypercube(spec.small_design, prob.n, 1)) {
          std::vector<double> x(prob.n);
          for (std::size_t j = 0; j < prob.n; ++j)
            x[j] = spec.free[j].additive ? prob.lo[j] + u[j] * (prob.hi[j] - prob.lo[j])
                                         : std::clamp(x0[j] + 2.0 * u[j] - 1.0, prob.lo[j], prob.hi[j]);
          points.push_back(x);
        }
        log(fmt("calibrate: phase 0 design: the start and %.0f points of a Latin hypercube",
                spec.small_design));
        std::vector<std::vector<double>> rs;
        double best = 1e300;
        for (const auto &x : points) {
          rs.push_back(small.residuals(x));
          if (norm2(rs.back()) < best) best = norm2(rs.back()), x0 = x;
        }
        budget -= spec.small_design;  // the optimiser counts its first evaluation (the best point's) again
        // With at least n + 1 points, the Jacobian is the slope of a linear fit of the residuals over the
        // design: it sees the whole region the design spans (and averages the scatter out), where forward
        // differences at one point far from the targets see only that point's neighbourhood.
        if (points.size() >= prob.n + 1) {
          small.initial_jacobian = linear_fit_slopes(points, rs);
          log("calibrate: phase 0 Jacobian from a linear fit over the design");
        }
      }
      const auto run_small = small.residuals;
      small.residuals = [&, run_small](const std::vector<double> &x) {
        if (small_outcomes.count(x)) return strength_residuals(spec, small_outcomes.at(x));
        return run_small(x);
      };
      const LeastSquaresSolution zero = minimise(small, x0, budget, log);
      res.small_strength = small_outcomes.at(zero.x);
      x0 = zero.x;
      prob.initial_jacobian = zero.jacobian;  // a fresh trust radius: the specimens' offset is large
      log("calibrate: phase 0 best: " + describe_strength(*res.small_strength) +
          "; on to the base case's specimen from there, with its Jacobian");
    }
    if (spec.coarse_seeds > 0 && static_cast<std::size_t>(spec.coarse_seeds) < spec.seeds.size()) {
      const int ns = spec.coarse_seeds;
      LeastSquaresProblem coarse = prob;
      coarse.residuals = on_first_seeds("coarse evaluation", ns, &res.coarse_evaluations);
      if (spec.jacobian_seeds >= ns) coarse.jacobian_residuals = nullptr;  // no cheaper residuals than these
      log(fmt("calibrate: phase 1 on the first %.0f seeds", ns));
      const LeastSquaresSolution first = minimise(coarse, x0, spec.coarse_max_evaluations, log);
      res.jacobian_evaluations += first.jacobian_evaluations;
      x0 = first.x;
      prob.initial_jacobian = first.jacobian;
      prob.initial_radius = first.radius;  // the same specimens: the seeds' offset is small
      log(fmt("calibrate: phase 2 on all %.0f seeds, from the best point of phase 1", spec.seeds.size()));
    }
    const LeastSquaresSolution sol = minimise(prob, x0, spec.max_evaluations, log);
    res.evaluations = sol.evaluations;
    res.jacobian_evaluations += sol.jacobian_evaluations;
    current = apply(spec.base, spec.free, start, sol.x);
    // Every evaluation builds the specimens a fresh run builds (genesis steps 1-2 do not depend on the
    // micro-parameters, and the rest runs as in a fresh run), so the best evaluation is the result.
    res.strength = outcomes.at(sol.x);
  } else {
    Packings fresh;
    for (auto seed : spec.seeds) fresh[seed] = std::nullopt;
    res.strength = evaluate_strength(spec, current, fresh, jobs, opts.stop);
  }
  const std::vector<double> rc = strength_residuals(spec, res.strength);
  res.strength_fitted = !spec.free.empty();
  res.strength_met = all_within(rc);
  log("calibrate: " +
      (res.strength_fitted ? "best after " + std::to_string(res.evaluations) +
                                 " evaluations: " + describe_parameters(current, spec.free) + "; "
                           : std::string("strength (nothing free): ")) +
      describe_strength(res.strength) + "; " + describe_residuals(rc) +
      (res.strength_met ? " (targets met)" : " (targets NOT met)"));
  for (const auto &p : spec.free)
    for (const auto &k : p.keys) res.values[k] = material_value(current, k);

  // Creep: beta1 in closed form (rates scale exactly with it), the other PSC keys by the optimiser.
  if (!spec.creep_levels.empty()) {
    const double ucs = res.strength.ucs;
    const Packings packings = make_packings(current, spec.creep_seeds, jobs, opts.stop);
    const bool beta1_free =
        std::find(spec.creep_free.begin(), spec.creep_free.end(), "psc.beta1") != spec.creep_free.end();
    std::vector<FreeParameter> others;
    for (const auto &k : spec.creep_free) {
      if (k == "psc.beta1") continue;
      FreeParameter p;
      p.keys = {k};
      const KeySpec *ks = material_key(k);
      p.lo = std::max(ks->range.lo, 0.0), p.hi = ks->range.hi;
      others.push_back(p);
    }
    std::map<std::string, double> cstart;
    for (const auto &p : others)
      cstart[p.keys.front()] = std::max(material_value(current, p.keys.front()), 1e-30);
    const std::size_t nl = spec.creep_levels.size();
    double beta1 = material_value(current, "psc.beta1");
    const double beta1_base = beta1;
    int evaluation = 0;
    auto evaluate = [&](const Case &c) {
      const std::size_t ns = spec.creep_seeds.size();
      std::vector<CreepRun> runs(nl * ns);
      std::vector<std::function<void()>> tasks;
      for (std::size_t l = 0; l < nl; ++l)
        for (std::size_t k = 0; k < ns; ++k)
          tasks.push_back([&, l, k]() {
            const auto seed = spec.creep_seeds[k];
            runs[l * ns + k] = creep_run(c, seed, packings.at(seed), spec.creep_levels[l] * ucs, opts.stop,
                                         spec.creep_minimum_rates);
          });
      run_parallel(tasks, jobs);
      CreepOutcome o;
      for (std::size_t l = 0; l < nl; ++l) {
        std::vector<double> a, lat, tf;
        int failed = 0;
        for (std::size_t k = 0; k < ns; ++k) {
          const CreepRun &u = runs[l * ns + k];
          a.push_back(std::max(u.axial_rate, 1e-300)), lat.push_back(u.lateral_rate);
          if (u.failed) tf.push_back(u.time_to_failure), ++failed;
        }
        // Rates span decades between seeds: geometric means.
        double la = 0;
        for (double v : a) la += std::log(v);
        o.axial_rates.push_back(std::exp(la / ns));
        o.lateral_rates.push_back(mean(lat));
        o.times_to_failure.push_back(tf.empty() ? -1 : mean(tf));
        o.failed.push_back(failed);
      }
      return o;
    };
    auto misfits = [&](const CreepOutcome &o) {
      std::vector<double> d;
      for (std::size_t l = 0; l < nl; ++l)
        d.push_back(std::log(o.axial_rates[l] / spec.creep_axial_rates[l]) / std::log(spec.rate_factor));
      return d;
    };
    // The closed-form beta1: the shift that zeroes the mean log misfit.
    auto beta1_shift = [&](const std::vector<double> &d) {
      return beta1_free ? std::exp(-mean(d) * std::log(spec.rate_factor)) : 1.0;
    };
    auto scaled = [](CreepOutcome o, double f) {
      for (auto &v : o.axial_rates) v *= f;
      for (auto &v : o.lateral_rates) v *= f;
      for (auto &v : o.times_to_failure)
        if (v > 0) v /= f;
      return o;
    };
    LeastSquaresProblem cp;
    cp.n = others.size();
    std::vector<double> cx0(cp.n, 0.0);
    for (std::size_t j = 0; j < cp.n; ++j) {
      const double s = cstart.at(others[j].keys.front());
      cp.lo.push_back(others[j].lo > 0 ? std::log(others[j].lo / s) : -std::log(1e3));
      cp.hi.push_back(std::isfinite(others[j].hi) ? std::log(others[j].hi / s) : std::log(1e3));
      cp.lo.back() = std::max(cp.lo.back(), -std::log(10.0));
      cp.hi.back() = std::min(cp.hi.back(), std::log(10.0));
      cp.fd_step.push_back(spec.jacobian_step);
    }
    std::map<std::vector<double>, std::pair<CreepOutcome, double>> seen;  // x -> (outcome, beta1 shift)
    cp.residuals = [&](const std::vector<double> &x) {
      Case c = apply(current, others, cstart, x);
      set_material_value(c, "psc.beta1", beta1);
      const CreepOutcome o = evaluate(c);
      const std::vector<double> d = misfits(o);
      const double f = beta1_shift(d);
      seen[x] = {o, f};
      std::vector<double> r;
      for (double v : d) r.push_back(v + std::log(f) / std::log(spec.rate_factor));
      std::string line = fmt("calibrate: creep evaluation %.0f: ", ++evaluation) +
                         describe_parameters(c, others) + fmt(" beta1 %.4g m/s ->", beta1) +
                         fmt(" %.4g m/s;", round4(beta1 * f));
      for (std::size_t l = 0; l < nl; ++l)
        line += fmt(" %.0f%%: axial %.3g (target %.3g) lateral %.3g 1/s, failed %.0f;",
                    100 * spec.creep_levels[l], o.axial_rates[l] * f, spec.creep_axial_rates[l],
                    o.lateral_rates[l] * f, o.failed[l]);
      log(line + " " + describe_residuals(r));
      return r;
    };
    cp.done = all_within;
    const LeastSquaresSolution sol = minimise(cp, cx0, spec.creep_max_evaluations, log);
    const auto &[outcome, shift] = seen.at(sol.x);
    current = apply(current, others, cstart, sol.x);
    const double beta1_evaluated = beta1;
    beta1 = round4(beta1 * shift);
    set_material_value(current, "psc.beta1", beta1);
    // The rates at the written beta1, by the exact scaling.
    res.creep = scaled(outcome, beta1 / beta1_evaluated);
    res.creep_met = all_within(sol.r);
    res.beta1_ratio = beta1 / beta1_base;
    for (const auto &p : others) res.values[p.keys.front()] = material_value(current, p.keys.front());
    res.values["psc.beta1"] = beta1;
    std::string line =
        "calibrate: creep: beta1 " + fmt("%.4g m/s (x%.4g of the start)", beta1, res.beta1_ratio);
    for (std::size_t l = 0; l < nl; ++l)
      line += fmt("; %.0f%%: axial %.3g lateral %.3g 1/s (lateral/axial %.2f)", 100 * spec.creep_levels[l],
                  res.creep->axial_rates[l], res.creep->lateral_rates[l],
                  res.creep->lateral_rates[l] / res.creep->axial_rates[l]);
    log(line + (res.creep_met ? " (targets met)" : " (targets NOT met)"));
    // The check levels, once, on the written material.
    if (!spec.creep_check_levels.empty()) {
      const std::size_t ns = spec.creep_seeds.size(), nc = spec.creep_check_levels.size();
      std::vector<CreepRun> runs(nc * ns);
      std::vector<std::function<void()>> tasks;
      for (std::size_t l = 0; l < nc; ++l)
        for (std::size_t k = 0; k < ns; ++k)
          tasks.push_back([&, l, k]() {
            const auto seed = spec.creep_seeds[k];
            runs[l * ns + k] = creep_run(current, seed, packings.at(seed), spec.creep_check_levels[l] * ucs,
                                         opts.stop, spec.creep_minimum_rates);
          });
      run_parallel(tasks, jobs);
      std::string check = "calibrate: creep check:";
      for (std::size_t l = 0; l < nc; ++l)
        for (std::size_t k = 0; k < ns; ++k) {
          const CreepRun &u = runs[l * ns + k];
          CreepCheck c;
          c.level = spec.creep_check_levels[l], c.seed = spec.creep_seeds[k];
          c.status = dem::to_string(u.status);
          c.time_to_failure = u.failed ? u.time_to_failure : -1;
          c.creep_time = u.creep_time, c.axial_rate = u.axial_rate;
          res.creep_checks.push_back(c);
          check += fmt(" %.0f%%", 100 * c.level) + fmt(" (seed %.0f): ", static_cast<double>(c.seed)) +
                   c.status +
                   (u.failed ? fmt(" at t_f %.3g s;", c.time_to_failure)
                             : fmt(" after %.3g s of creep;", c.creep_time));
        }
      log(check);
    }
  }
  res.material = current;
  res.wall_time = wall_now() - t0;
  if (!opts.out.empty()) io::write_file_atomically(opts.out, calibrated_material_yaml(spec, res));
  return res;
}

// ---- The material file ---------------------------------------------------------------------------------

namespace {

std::string pretty(double v, Dimension d) {
  switch (d) {
    case Dimension::Angle:
      return fmt("%.4g deg", v / kDeg);
    case Dimension::Stress:
      return std::fabs(v) >= 1e9 ? fmt("%.4g GPa", v / 1e9) : fmt("%.4g MPa", v / 1e6);
    case Dimension::Velocity:
      return fmt("%.4g m/s", v);
    case Dimension::StrainRate:
      return fmt("%.4g 1/s", v);
    case Dimension::Time:
      return fmt("%.4g s", v);
    default:
      return fmt("%.4g", v);
  }
}

void set_path(YAML::Node root, const std::string &path, const std::string &value) {
  const auto dot = path.find('.');
  if (dot == std::string::npos) {
    root[path] = value;
    return;
  }
  YAML::Node sub = root[path.substr(0, dot)];
  sub[path.substr(dot + 1)] = value;
}

}  // namespace

std::string calibrated_material_yaml(const CalibrationSpec &spec, const CalibrationResult &res) {
  YAML::Node root;
  const Case &base = spec.base;
  if (!base.material_file.empty()) {
    root = load_yaml_text(
        read_input_file(base.material_file, base.material_file.string(), 1, "material", "material file"),
        base.material_file.string());
  }
  root["name"] = spec.name;
  // Every calibrated key (free strength keys and the PSC keys) as the runs had it.
  for (const auto &[k, v] : res.values) set_path(root, k, pretty(v, material_key(k)->dimension));
  // Start values of keys that were not free are part of the material too.
  for (const auto &[k, v] : spec.start)
    if (!res.values.count(k)) set_path(root, k, pretty(v, material_key(k)->dimension));
  YAML::Node rec;
  rec["tool"] = std::string("rockcreep ") + version() + " (" + build_id() + ") calibrate";
  rec["date"] = today();
  rec["calibration_file"] = spec.file.string();
  rec["base_case"] = spec.base_case_file.string();
  rec["specimen"] = fmt("%.4g x %.4g mm, resolution %.3g", base.dem.specimen.diameter * 1e3,
                        base.dem.specimen.height * 1e3, base.dem.specimen.resolution_scale);
  for (auto s : spec.seeds) rec["seeds"].push_back(s);
  for (const auto &p : spec.free) rec["free"].push_back(p.name());
  YAML::Node t = rec["targets"];
  if (spec.fit_ucs) t["ucs"] = pretty(spec.ucs, Dimension::Stress);
  if (spec.fit_youngs_modulus) t["youngs_modulus"] = pretty(spec.youngs_modulus, Dimension::Stress);
  if (spec.fit_poisson_ratio) t["poisson_ratio"] = fmt("%.3g", spec.poisson_ratio);
  if (spec.fit_friction_angle) t["friction_angle"] = pretty(spec.friction_angle, Dimension::Angle);
  if (spec.tensile_share >= 0) t["tensile_crack_share"] = fmt("%.3g", spec.tensile_share);
  if (spec.fit_triaxial_peaks)
    for (const auto &[s3, s1] : spec.triaxial_peaks)
      t["triaxial_peaks"][fmt("%.4g MPa", s3 / 1e6)] = pretty(s1, Dimension::Stress);
  for (const auto &[name, fitted] :
       std::vector<std::pair<const char *, bool>>{{"ucs", spec.fit_ucs},
                                                  {"youngs_modulus", spec.fit_youngs_modulus},
                                                  {"poisson_ratio", spec.fit_poisson_ratio},
                                                  {"friction_angle", spec.fit_friction_angle},
                                                  {"tensile_crack_share", spec.tensile_share >= 0},
                                                  {"triaxial_peaks", spec.fit_triaxial_peaks}})
    if (fitted) rec["fitted_targets"].push_back(std::string(name));
  const StrengthOutcome &o = res.strength;
  YAML::Node r = rec["reached"];
  r["ucs"] = fmt("%.2f MPa (sd %.2f)", o.ucs / 1e6, o.ucs_sd / 1e6);
  r["youngs_modulus"] = fmt("%.2f GPa (sd %.2f)", o.youngs_modulus / 1e9, o.youngs_modulus_sd / 1e9);
  r["poisson_ratio"] = fmt("%.3f (sd %.3f)", o.poisson_ratio, o.poisson_ratio_sd);
  r["friction_angle"] = fmt("%.1f deg (sd %.1f)", o.friction_angle / kDeg, o.friction_angle_sd / kDeg);
  r["cohesion"] = fmt("%.2f MPa", o.cohesion / 1e6);
  r["tensile_crack_share"] = fmt("%.2f", o.tensile_share);
  for (std::size_t i = 0; i < spec.confinements.size(); ++i)
    r["triaxial_peaks"][fmt("%.4g MPa", spec.confinements[i] / 1e6)] = fmt("%.2f MPa", o.peaks[i] / 1e6);
  if (res.strength_fitted) rec["strength_targets_met"] = res.strength_met;
  for (std::size_t k = 0; k < spec.seeds.size() && k < o.seed_ucs.size(); ++k) {
    YAML::Node row;
    row["seed"] = spec.seeds[k];
    row["ucs"] = fmt("%.2f MPa", o.seed_ucs[k] / 1e6);
    row["youngs_modulus"] = fmt("%.2f GPa", o.seed_youngs_modulus[k] / 1e9);
    row["poisson_ratio"] = fmt("%.3f", o.seed_poisson_ratio[k]);
    row["friction_angle"] = fmt("%.1f deg", o.seed_friction_angle[k] / kDeg);
    rec["reached_per_seed"].push_back(row);
  }
  rec["evaluations"] = res.evaluations;
  rec["jacobian_evaluations"] = res.jacobian_evaluations;
  rec["coarse_evaluations"] = res.coarse_evaluations;
  if (res.small_strength) {
    YAML::Node z = rec["small_specimens"];
    z["specimen"] = fmt("%.4g x %.4g mm", spec.small_diameter * 1e3, spec.small_height * 1e3);
    z["evaluations"] = res.small_evaluations;
    const StrengthOutcome &so = *res.small_strength;
    z["reached"] =
        fmt("UCS %.2f MPa, E %.2f GPa, nu %.3f, ", so.ucs / 1e6, so.youngs_modulus / 1e9, so.poisson_ratio) +
        fmt("friction angle %.1f deg, tensile share %.2f", so.friction_angle / kDeg, so.tensile_share);
  }
  if (res.creep) {
    YAML::Node c = rec["creep"];
    for (std::size_t l = 0; l < spec.creep_levels.size(); ++l) {
      YAML::Node row;
      row["level"] = fmt("%.2f UCS", spec.creep_levels[l]);
      row["target_axial_rate"] = pretty(spec.creep_axial_rates[l], Dimension::StrainRate);
      row["axial_rate"] = pretty(res.creep->axial_rates[l], Dimension::StrainRate);
      row["lateral_rate"] = pretty(res.creep->lateral_rates[l], Dimension::StrainRate);
      row["lateral_to_axial"] = fmt("%.2f", res.creep->lateral_rates[l] / res.creep->axial_rates[l]);
      row["time_to_failure"] = res.creep->times_to_failure[l] > 0
                                   ? pretty(res.creep->times_to_failure[l], Dimension::Time)
                                   : "none";
      c["levels"].push_back(row);
    }
    for (auto s : spec.creep_seeds) c["seeds"].push_back(s);
    c["rate"] = std::string(spec.creep_minimum_rates ? "minimum" : "secondary");
    c["beta1_relative_to_start"] = fmt("%.4g", res.beta1_ratio);
    c["targets_met"] = res.creep_met;
    for (const auto &k : res.creep_checks) {
      YAML::Node row;
      row["level"] = fmt("%.2f UCS", k.level);
      row["seed"] = k.seed;
      row["status"] = k.status;
      if (k.time_to_failure > 0) row["time_to_failure"] = pretty(k.time_to_failure, Dimension::Time);
      row["creep_time"] = pretty(k.creep_time, Dimension::Time);
      row["axial_rate"] = pretty(k.axial_rate, Dimension::StrainRate);
      c["checks"].push_back(row);
    }
  }
  rec["wall_time"] = fmt("%.0f s", res.wall_time);
  root["calibration"] = rec;
  YAML::Emitter e;
  e << root;
  return "# Written by `rockcreep calibrate " + spec.file.string() +
         "`: the base material with the calibrated\n# micro-parameters; `calibration` records the targets, "
         "the values reached (means over the seeds) and how.\n" +
         std::string(e.c_str()) + "\n";
}

}  // namespace rockcreep::coupling
