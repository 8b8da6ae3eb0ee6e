#include "coupling/units.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace rockcreep::coupling {

namespace {

// clang-format off
const std::vector<Unit> kDimensionless = {};
const std::vector<Unit> kLength = {{"m", 1}, {"mm", 1e-3}, {"cm", 1e-2}, {"um", 1e-6}, {"km", 1e3}};
const std::vector<Unit> kStress = {{"Pa", 1}, {"kPa", 1e3}, {"MPa", 1e6}, {"GPa", 1e9}};
const std::vector<Unit> kStressOrUcs = {{"Pa", 1}, {"kPa", 1e3}, {"MPa", 1e6}, {"GPa", 1e9}, {"UCS", 0}};
const std::vector<Unit> kTime = {{"s", 1}, {"ms", 1e-3}, {"min", 60}, {"h", 3600}, {"d", 86400}, {"yr", 31557600}};
const std::vector<Unit> kStrainRate = {{"1/s", 1}, {"1/min", 1.0 / 60}, {"1/h", 1.0 / 3600},
                                       {"1/d", 1.0 / 86400}};
const std::vector<Unit> kStressRate = {{"Pa/s", 1}, {"kPa/s", 1e3}, {"MPa/s", 1e6}, {"MPa/min", 1e6 / 60},
                                       {"MPa/h", 1e6 / 3600}, {"GPa/s", 1e9}};
const std::vector<Unit> kDensity = {{"kg/m^3", 1}, {"kg/m3", 1}, {"g/cm^3", 1e3}, {"g/cm3", 1e3}};
const std::vector<Unit> kVelocity = {{"m/s", 1}, {"mm/s", 1e-3}, {"mm/min", 1e-3 / 60}, {"um/s", 1e-6}};
const std::vector<Unit> kViscosity = {{"Pa s", 1}, {"MPa s", 1e6}, {"GPa s", 1e9}, {"GPa h", 1e9 * 3600}};
const std::vector<Unit> kAngle = {{"rad", 1}, {"deg", 3.14159265358979323846 / 180}};
// clang-format on

const Dimension kAllDimensions[] = {Dimension::Length,     Dimension::Stress,     Dimension::Time,
                                    Dimension::StrainRate, Dimension::StressRate, Dimension::Density,
                                    Dimension::Velocity,   Dimension::Viscosity,  Dimension::Angle};

std::string trim(const std::string &s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// Collapses runs of blanks to one space ("Pa  s" -> "Pa s").
std::string squeeze(const std::string &s) {
  std::string out;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

// Length of the decimal number at the start of s ([+-]digits[.digits][(e|E)[+-]digits]); 0 if none.
std::size_t number_length(const std::string &s) {
  std::size_t i = 0, digits = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  }
  if (digits == 0) return 0;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    std::size_t j = i + 1;
    if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
    std::size_t exp_digits = 0;
    while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j, ++exp_digits;
    if (exp_digits > 0) i = j;
  }
  return i;
}

std::string example(Dimension d) {
  switch (d) {
    case Dimension::Dimensionless:
      return "0.5";
    case Dimension::Length:
      return "50 mm";
    case Dimension::Stress:
      return "10 MPa";
    case Dimension::StressOrUcs:
      return "30 MPa' or '0.7 UCS";
    case Dimension::Time:
      return "4 h";
    case Dimension::StrainRate:
      return "2e-5 1/s";
    case Dimension::StressRate:
      return "1 MPa/s";
    case Dimension::Density:
      return "2650 kg/m^3";
    case Dimension::Velocity:
      return "8e-15 m/s";
    case Dimension::Viscosity:
      return "1e15 Pa s";
    case Dimension::Angle:
      return "40 deg";
  }
  return "";
}

}  // namespace

const std::vector<Unit> &units_of(Dimension d) {
  switch (d) {
    case Dimension::Dimensionless:
      return kDimensionless;
    case Dimension::Length:
      return kLength;
    case Dimension::Stress:
      return kStress;
    case Dimension::StressOrUcs:
      return kStressOrUcs;
    case Dimension::Time:
      return kTime;
    case Dimension::StrainRate:
      return kStrainRate;
    case Dimension::StressRate:
      return kStressRate;
    case Dimension::Density:
      return kDensity;
    case Dimension::Velocity:
      return kVelocity;
    case Dimension::Viscosity:
      return kViscosity;
    case Dimension::Angle:
      return kAngle;
  }
  return kDimensionless;
}

const char *si_unit(Dimension d) {
  if (d == Dimension::Dimensionless) return "";
  return units_of(d).front().name;
}

const char *dimension_name(Dimension d) {
  switch (d) {
    case Dimension::Dimensionless:
      return "plain number";
    case Dimension::Length:
      return "length";
    case Dimension::Stress:
      return "stress";
    case Dimension::StressOrUcs:
      return "stress";
    case Dimension::Time:
      return "time";
    case Dimension::StrainRate:
      return "strain rate";
    case Dimension::StressRate:
      return "stress rate";
    case Dimension::Density:
      return "density";
    case Dimension::Velocity:
      return "velocity";
    case Dimension::Viscosity:
      return "viscosity";
    case Dimension::Angle:
      return "angle";
  }
  return "?";
}

std::string allowed_units(Dimension d) {
  if (d == Dimension::Dimensionless) return "none (a plain number)";
  std::string out;
  for (const Unit &u : units_of(d)) {
    if (!out.empty()) out += ", ";
    out += u.name;
  }
  return out;
}

Quantity parse_quantity(const std::string &raw, Dimension d, std::optional<double> reference_ucs) {
  const std::string text = trim(raw);
  const std::size_t n = number_length(text);
  if (n == 0) {
    throw UnitError("expected a " + std::string(dimension_name(d)) + " such as '" + example(d) + "', got '" +
                    text + "'");
  }
  const double number = std::strtod(text.substr(0, n).c_str(), nullptr);
  if (!std::isfinite(number)) throw UnitError("'" + text + "' is not a finite number");
  const std::string unit = squeeze(trim(text.substr(n)));

  if (d == Dimension::Dimensionless) {
    if (!unit.empty()) throw UnitError("takes a plain number without a unit, got '" + text + "'");
    return {number, std::nullopt};
  }
  if (unit.empty()) {
    throw UnitError("needs a unit (" + std::string(dimension_name(d)) + ": " + allowed_units(d) +
                    "), e.g. '" + example(d) + "'; got the bare number '" + text + "'");
  }
  for (const Unit &u : units_of(d)) {
    if (unit != u.name) continue;
    if (d == Dimension::StressOrUcs && unit == "UCS") {
      if (!reference_ucs) throw UnitError("'" + text + "' needs the material's reference_ucs");
      return {number * *reference_ucs, number};
    }
    return {number * u.factor, std::nullopt};
  }
  // Say which dimension the unit belongs to, if any: "'MPa' is a stress unit".
  std::string belongs;
  for (Dimension other : kAllDimensions) {
    for (const Unit &u : units_of(other)) {
      if (unit == u.name) belongs = " is a " + std::string(dimension_name(other)) + " unit";
    }
  }
  if (belongs.empty()) belongs = " is not a known unit";
  throw UnitError("'" + unit + "'" + belongs + "; a " + dimension_name(d) + " takes " + allowed_units(d));
}

std::string format_number(double x) {
  char buf[40];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  // "4.727e+07" -> "4.727e7", "1e-08" -> "1e-8".
  std::string s = buf;
  const std::size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mantissa = s.substr(0, e), exponent = s.substr(e + 1);
  std::string sign;
  if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
    if (exponent[0] == '-') sign = "-";
    exponent.erase(0, 1);
  }
  while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
  return mantissa + "e" + sign + exponent;
}

std::string format_quantity(double value, Dimension d) {
  if (d == Dimension::Dimensionless) return format_number(value);
  return format_number(value) + " " + si_unit(d);
}

}  // namespace rockcreep::coupling
