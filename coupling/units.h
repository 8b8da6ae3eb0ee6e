// Quantities with units in case files ("50 mm", "4 h", "0.7 UCS"), parsed to SI once.
// Every case key declares one Dimension; a unit of another dimension, or a bare number where a unit is
// required, is an error that lists the units allowed for that key.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rockcreep::coupling {

enum class Dimension {
  Dimensionless,  // plain number, no unit
  Length,         // m
  Stress,         // Pa
  StressOrUcs,    // Pa, or a fraction of the material's reference_ucs ("0.7 UCS")
  Time,           // s
  StrainRate,     // 1/s
  StressRate,     // Pa/s
  Density,        // kg/m^3
  Velocity,       // m/s
  Viscosity,      // Pa s
  Angle           // rad
};

// A unit and its factor to SI: value_SI = number * factor.
struct Unit {
  const char *name;
  double factor;
};

// Thrown when a quantity does not parse; the message says what was wrong and what is allowed, without
// naming the file or key (the caller adds those).
struct UnitError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A parsed quantity. For Dimension::StressOrUcs, ucs_fraction is set when the text was "<x> UCS" and
// value is then x * reference_ucs.
struct Quantity {
  double value = 0;  // SI
  std::optional<double> ucs_fraction;
};

// Units accepted for a dimension, SI unit first.
const std::vector<Unit> &units_of(Dimension d);
// The SI unit written after resolved values ("m", "Pa", ...); empty for Dimensionless.
const char *si_unit(Dimension d);
// A human name: "length", "stress", ...
const char *dimension_name(Dimension d);
// "m, mm, cm, um, km" (and "UCS" for StressOrUcs), or "none (a plain number)".
std::string allowed_units(Dimension d);

// Parses "50 mm", "1e5 s", "2e-5 1/s", "0.7 UCS" (space between number and unit optional). A bare
// number is accepted only for Dimensionless. reference_ucs is needed only for "UCS" fractions.
Quantity parse_quantity(const std::string &text, Dimension d, std::optional<double> reference_ucs = {});

// Shortest text that reads back to exactly x ("0.05", "47270000", "8e-15").
std::string format_number(double x);
// "0.05 m"; a plain number for Dimensionless.
std::string format_quantity(double value, Dimension d);

}  // namespace rockcreep::coupling
