#include "validation/lab_data.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace rockcreep::validation {

const char *to_string(LabKind k) {
  switch (k) {
    case LabKind::Strength:
      return "strength";
    case LabKind::CreepCurve:
      return "creep_curve";
    case LabKind::CreepSummary:
      return "creep_summary";
    case LabKind::StaticFatigue:
      return "static_fatigue";
  }
  return "?";
}

const std::vector<LabColumn> &lab_schema(LabKind kind) {
  static const std::vector<LabColumn> strength = {
      {"test", "text", false, "test id"},
      {"sigma3", "stress", true, "confining pressure (effective)"},
      {"sigma1_peak", "stress", true, "peak axial stress"},
      {"youngs_modulus", "stress", false, "Young's modulus (tangent at 50% of the peak)"},
      {"poisson_ratio", "ratio", false, "Poisson's ratio"},
      {"sigma1_residual", "stress", false, "residual axial stress after the peak"},
  };
  static const std::vector<LabColumn> curve = {
      {"test", "text", false, "test id (one file may hold several curves)"},
      {"stage", "integer", false, "stage of the test's programme (0, 1, ...)"},
      {"time", "time", true, "time from the start of the test"},
      {"axial_strain", "strain", true, "axial strain, shortening positive"},
      {"lateral_strain", "strain", false, "lateral strain, dilation negative"},
      {"sigma1", "stress", true, "axial stress"},
      {"sigma3", "stress", false, "confining pressure (0 when absent)"},
  };
  static const std::vector<LabColumn> summary = {
      {"test", "text", false, "test id"},
      {"sigma1", "stress", true, "axial stress of the creep stage"},
      {"sigma3", "stress", false, "confining pressure (0 when absent)"},
      {"stress_ratio", "ratio", false, "stress over the short-term strength"},
      {"min_axial_rate", "rate", false, "minimum (or secondary) axial strain rate"},
      {"min_lateral_rate", "rate", false, "minimum lateral dilation rate"},
      {"time_to_failure", "time", false, "time to failure of the creep stage"},
      {"no_failure_by", "time", false, "the stage ran this long without failing"},
  };
  static const std::vector<LabColumn> fatigue = {
      {"test", "text", false, "test id"},
      {"stress_ratio", "ratio", true, "stress over the short-term strength"},
      {"sigma3", "stress", false, "confining pressure (0 when absent)"},
      {"time_to_failure", "time", false, "time to failure"},
      {"no_failure_by", "time", false, "the test ran this long without failing (a run-out)"},
  };
  switch (kind) {
    case LabKind::Strength:
      return strength;
    case LabKind::CreepCurve:
      return curve;
    case LabKind::CreepSummary:
      return summary;
    case LabKind::StaticFatigue:
      return fatigue;
  }
  return strength;
}

std::optional<double> lab_unit_factor(const std::string &dimension, const std::string &unit) {
  static const std::map<std::string, std::map<std::string, double>> units = {
      {"stress", {{"Pa", 1}, {"kPa", 1e3}, {"MPa", 1e6}, {"GPa", 1e9}, {"psi", 6894.757293168}}},
      {"time", {{"s", 1}, {"min", 60}, {"h", 3600}, {"d", 86400}, {"yr", 31557600}}},
      {"rate",
       {{"1/s", 1},
        {"1/min", 1.0 / 60},
        {"1/h", 1.0 / 3600},
        {"1/d", 1.0 / 86400},
        {"1/yr", 1.0 / 31557600},
        {"%/s", 0.01},
        {"%/h", 0.01 / 3600}}},
      {"strain", {{"-", 1}, {"%", 0.01}, {"microstrain", 1e-6}}},
      {"ratio", {{"-", 1}, {"%", 0.01}}},
      {"text", {{"", 1}, {"-", 1}}},
      {"integer", {{"", 1}, {"-", 1}}},
  };
  const auto d = units.find(dimension);
  if (d == units.end()) return std::nullopt;
  const auto u = d->second.find(unit);
  if (u == d->second.end()) return std::nullopt;
  return u->second;
}

namespace {

std::string trim(const std::string &s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::string units_of(const std::string &dimension) {
  static const std::map<std::string, std::string> list = {{"stress", "Pa, kPa, MPa, GPa, psi"},
                                                          {"time", "s, min, h, d, yr"},
                                                          {"rate", "1/s, 1/min, 1/h, 1/d, 1/yr, %/s, %/h"},
                                                          {"strain", "-, %, microstrain"},
                                                          {"ratio", "-, %"},
                                                          {"text", "none"},
                                                          {"integer", "none"}};
  return list.at(dimension);
}

// A header "name [unit]" or "name_unit": the name and the unit ("" when none is given).
std::pair<std::string, std::string> split_header(const std::string &h) {
  const auto open = h.find('[');
  if (open != std::string::npos && h.back() == ']')
    return {trim(h.substr(0, open)), trim(h.substr(open + 1, h.size() - open - 2))};
  const auto us = h.rfind('_');
  if (us != std::string::npos) {
    const std::string unit = h.substr(us + 1);
    for (const char *d : {"stress", "time", "rate", "strain", "ratio"})
      if (!unit.empty() && lab_unit_factor(d, unit)) return {h.substr(0, us), unit};
  }
  return {trim(h), ""};
}

std::size_t edit_distance(const std::string &a, const std::string &b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The file's columns bound to a schema: for each schema column, its index in the file and its SI factor.
class Bound {
 public:
  Bound(const CsvTable &t, LabKind kind, const LabReadOptions &options) : t_(t) {
    std::vector<std::pair<std::string, std::string>> headers;
    for (const auto &c : t.columns) headers.push_back(split_header(c));
    const auto &schema = lab_schema(kind);
    std::vector<bool> used(headers.size(), false);
    for (const LabColumn &col : schema) {
      const auto mapped = options.columns.find(col.name);
      std::optional<std::size_t> at;
      for (std::size_t i = 0; i < headers.size(); ++i) {
        const bool match =
            mapped != options.columns.end() ? t.columns[i] == mapped->second : headers[i].first == col.name;
        if (!match) continue;
        if (at)
          throw CsvError(t.path + ":" + std::to_string(header_line()) + ": column '" + col.name +
                         "' appears twice");
        at = i;
      }
      if (!at) {
        if (col.required || mapped != options.columns.end())
          throw CsvError(t.path + ":" + std::to_string(header_line()) + ": column '" +
                         (mapped != options.columns.end() ? mapped->second : col.name) + "' (" + col.meaning +
                         ") is missing; a " + to_string(kind) + " file needs " + required_list(schema));
        continue;
      }
      used[*at] = true;
      const std::string &unit = headers[*at].second;
      const auto factor = lab_unit_factor(col.dimension, unit);
      if (!factor) {
        throw CsvError(t.path + ":" + std::to_string(header_line()) + ": column '" + t.columns[*at] + "': " +
                       (unit.empty()
                            ? std::string("no unit; write it in the header, e.g. '") + col.name + " [" +
                                  units_of(col.dimension).substr(0, units_of(col.dimension).find(',')) + "]'"
                            : "unit '" + unit + "' is not a " + col.dimension + " unit") +
                       " (" + col.dimension + " units: " + units_of(col.dimension) + ")");
      }
      columns_[col.name] = {*at, *factor};
    }
    // A column that is nearly a schema name is a typo, not an extra column.
    for (std::size_t i = 0; i < headers.size(); ++i) {
      if (used[i]) continue;
      for (const LabColumn &col : schema) {
        const std::size_t d = edit_distance(headers[i].first, col.name);
        if (d > 0 && d <= 2 && !columns_.count(col.name))
          throw CsvError(t.path + ":" + std::to_string(header_line()) + ": column '" + t.columns[i] +
                         "' is not a " + to_string(kind) + " column (did you mean '" + col.name + "'?)");
      }
    }
  }

  bool has(const std::string &name) const { return columns_.count(name) > 0; }

  // The value in SI, or nullopt when the column is absent or the field empty.
  std::optional<double> optional(std::size_t row, const std::string &name) const {
    const auto c = columns_.find(name);
    if (c == columns_.end()) return std::nullopt;
    const std::string &field = t_.rows[row][c->second.first];
    if (field.empty()) return std::nullopt;
    errno = 0;
    char *end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (end != field.c_str() + field.size() || errno == ERANGE || !std::isfinite(v))
      fail(row, name, "'" + field + "' is not a finite number");
    return v * c->second.second;
  }
  double required(std::size_t row, const std::string &name) const {
    const auto v = optional(row, name);
    if (!v) fail(row, name, "empty field where a number is expected");
    return *v;
  }
  std::string text(std::size_t row, const std::string &name) const {
    const auto c = columns_.find(name);
    if (c == columns_.end()) return {};
    return t_.rows[row][c->second.first];
  }
  int integer(std::size_t row, const std::string &name) const {
    const auto v = optional(row, name);
    if (!v) return 0;
    if (*v != std::floor(*v) || *v < 0 || *v > 1e6) fail(row, name, "expected a whole number >= 0");
    return static_cast<int>(*v);
  }
  [[noreturn]] void fail(std::size_t row, const std::string &name, const std::string &what) const {
    const auto c = columns_.find(name);
    throw CsvError(t_.path + ":" + std::to_string(t_.line_numbers[row]) + ": column '" +
                   (c == columns_.end() ? name : t_.columns[c->second.first]) + "': " + what);
  }
  std::string id(std::size_t row) const {
    const std::string t = text(row, "test");
    return t.empty() ? "line " + std::to_string(t_.line_numbers[row]) : t;
  }

 private:
  int header_line() const { return t_.header_line; }
  static std::string required_list(const std::vector<LabColumn> &schema) {
    std::string s;
    for (const auto &c : schema)
      if (c.required) s += (s.empty() ? "" : ", ") + c.name;
    return s;
  }
  const CsvTable &t_;
  std::map<std::string, std::pair<std::size_t, double>> columns_;
};

std::string mpa(double pa) {
  std::ostringstream s;
  s << pa / 1e6 << " MPa";
  return s.str();
}

// At most one of time_to_failure and no_failure_by (a summary may report neither).
void one_end(const Bound &b, std::size_t r, const std::optional<double> &tf,
             const std::optional<double> &none) {
  if (tf && none) b.fail(r, "no_failure_by", "a test either failed (time_to_failure) or did not, not both");
  if ((tf && !(*tf > 0)) || (none && !(*none > 0)))
    b.fail(r, tf ? "time_to_failure" : "no_failure_by", "must be > 0");
}

}  // namespace

LabData parse_lab_data(const std::string &text, const std::string &path, const LabReadOptions &options) {
  const CsvTable t = parse_csv(text, path);
  LabData d;
  d.path = path;
  d.provenance = t.provenance;
  std::optional<LabKind> kind = options.kind;
  int comment_line = 0;
  for (const std::string &p : t.provenance) {
    ++comment_line;
    const std::string line = trim(p);
    // "source: ...", also "Original source: ..." or "Source (data file): ...": the first such line.
    const auto colon = line.find(':');
    if (d.source.empty() && colon != std::string::npos) {
      std::string label = line.substr(0, colon);
      std::transform(label.begin(), label.end(), label.begin(),
                     [](unsigned char c) { return std::tolower(c); });
      if (label.find("source") != std::string::npos) d.source = trim(line.substr(colon + 1));
    }
    if (line.rfind("kind:", 0) == 0) {
      const std::string k = trim(line.substr(5));
      std::optional<LabKind> found;
      for (LabKind c :
           {LabKind::Strength, LabKind::CreepCurve, LabKind::CreepSummary, LabKind::StaticFatigue})
        if (k == to_string(c)) found = c;
      if (!found)
        throw CsvError(path + ": '# kind: " + k +
                       "': expected one of strength, creep_curve, creep_summary, static_fatigue");
      if (!options.kind) kind = found;
    }
  }
  if (!kind)
    throw CsvError(path +
                   ":1: no '# kind:' line; the file must say what it holds (strength, creep_curve, "
                   "creep_summary, static_fatigue)");
  if (d.source.empty())
    throw CsvError(path +
                   ":1: no '# source:' line; name where the numbers come from (publication, lab, "
                   "figure digitised, ...)");
  d.kind = *kind;
  if (t.rows.empty()) throw CsvError(path + ": no data rows");
  const Bound b(t, d.kind, options);

  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const int line = t.line_numbers[r];
    switch (d.kind) {
      case LabKind::Strength: {
        StrengthTest s;
        s.test = b.id(r), s.line = line;
        s.sigma3 = b.required(r, "sigma3");
        s.sigma1_peak = b.required(r, "sigma1_peak");
        s.youngs_modulus = b.optional(r, "youngs_modulus");
        s.poisson_ratio = b.optional(r, "poisson_ratio");
        s.sigma1_residual = b.optional(r, "sigma1_residual");
        if (s.sigma3 < 0) b.fail(r, "sigma3", "must be >= 0 (compression positive)");
        if (!(s.sigma1_peak > s.sigma3))
          b.fail(r, "sigma1_peak", mpa(s.sigma1_peak) + " is not above sigma3 = " + mpa(s.sigma3));
        if (s.youngs_modulus && !(*s.youngs_modulus > 0)) b.fail(r, "youngs_modulus", "must be > 0");
        if (s.poisson_ratio && !(*s.poisson_ratio > -1 && *s.poisson_ratio < 0.5))
          b.fail(r, "poisson_ratio", "must be in (-1, 0.5)");
        if (s.sigma1_residual && (*s.sigma1_residual < s.sigma3 || *s.sigma1_residual > s.sigma1_peak))
          b.fail(r, "sigma1_residual", "must lie between sigma3 and sigma1_peak");
        d.strength.push_back(s);
        break;
      }
      case LabKind::CreepCurve: {
        CreepCurveSample s;
        s.line = line;
        s.time = b.required(r, "time");
        s.axial_strain = b.required(r, "axial_strain");
        s.lateral_strain = b.optional(r, "lateral_strain").value_or(std::numeric_limits<double>::quiet_NaN());
        s.sigma1 = b.required(r, "sigma1");
        s.sigma3 = b.optional(r, "sigma3").value_or(0.0);
        s.stage = b.integer(r, "stage");
        if (s.time < 0) b.fail(r, "time", "must be >= 0");
        if (s.sigma3 < 0) b.fail(r, "sigma3", "must be >= 0 (compression positive)");
        if (s.sigma1 < s.sigma3) b.fail(r, "sigma1", mpa(s.sigma1) + " is below sigma3 = " + mpa(s.sigma3));
        const std::string test = b.text(r, "test");
        auto curve = std::find_if(d.curves.begin(), d.curves.end(),
                                  [&](const CreepCurve &c) { return c.test == test; });
        if (curve == d.curves.end()) {
          d.curves.push_back({test, {}});
          curve = d.curves.end() - 1;
        } else {
          const CreepCurveSample &prev = curve->samples.back();
          if (s.time < prev.time)
            b.fail(
                r, "time",
                "goes back in time (line " + std::to_string(prev.line) + " is later) in test '" + test + "'");
          if (s.stage < prev.stage)
            b.fail(r, "stage", "goes back to an earlier stage in test '" + test + "'");
        }
        curve->samples.push_back(s);
        break;
      }
      case LabKind::CreepSummary: {
        CreepSummary s;
        s.test = b.id(r), s.line = line;
        s.sigma1 = b.required(r, "sigma1");
        s.sigma3 = b.optional(r, "sigma3").value_or(0.0);
        s.stress_ratio = b.optional(r, "stress_ratio");
        s.min_axial_rate = b.optional(r, "min_axial_rate");
        s.min_lateral_rate = b.optional(r, "min_lateral_rate");
        s.time_to_failure = b.optional(r, "time_to_failure");
        s.no_failure_by = b.optional(r, "no_failure_by");
        if (s.sigma3 < 0) b.fail(r, "sigma3", "must be >= 0 (compression positive)");
        if (!(s.sigma1 > s.sigma3))
          b.fail(r, "sigma1", mpa(s.sigma1) + " is not above sigma3 = " + mpa(s.sigma3));
        if (s.stress_ratio && !(*s.stress_ratio > 0 && *s.stress_ratio <= 2))
          b.fail(r, "stress_ratio", "must be in (0, 2]");
        if (s.min_axial_rate && *s.min_axial_rate < 0) b.fail(r, "min_axial_rate", "must be >= 0");
        if (s.min_lateral_rate && *s.min_lateral_rate < 0)
          b.fail(r, "min_lateral_rate", "must be >= 0 (a dilation rate)");
        one_end(b, r, s.time_to_failure, s.no_failure_by);
        d.summaries.push_back(s);
        break;
      }
      case LabKind::StaticFatigue: {
        StaticFatiguePoint s;
        s.test = b.id(r), s.line = line;
        s.stress_ratio = b.required(r, "stress_ratio");
        s.sigma3 = b.optional(r, "sigma3").value_or(0.0);
        const auto tf = b.optional(r, "time_to_failure");
        const auto none = b.optional(r, "no_failure_by");
        if (!(s.stress_ratio > 0 && s.stress_ratio <= 2)) b.fail(r, "stress_ratio", "must be in (0, 2]");
        if (s.sigma3 < 0) b.fail(r, "sigma3", "must be >= 0 (compression positive)");
        if (!tf && !none)
          b.fail(r, "time_to_failure", "give time_to_failure, or no_failure_by for a run-out");
        one_end(b, r, tf, none);
        s.failed = tf.has_value();
        s.time_to_failure = tf ? *tf : *none;
        d.fatigue.push_back(s);
        break;
      }
    }
  }
  return d;
}

LabData read_lab_data(const std::string &path, const LabReadOptions &options) {
  std::ifstream in(path);
  if (!in) throw CsvError(path + ": cannot open the file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_lab_data(buffer.str(), path, options);
}

}  // namespace rockcreep::validation
