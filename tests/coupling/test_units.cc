// Units: every example of the case-file convention parses to SI; wrong dimensions and bare numbers fail
// with the allowed units named.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coupling/units.h"

namespace rockcreep::coupling {
namespace {

struct Example {
  const char *text;
  Dimension dimension;
  double si;
};

void PrintTo(const Example &e, std::ostream *os) { *os << "'" << e.text << "'"; }

class coupling_UnitExamples : public ::testing::TestWithParam<Example> {};

TEST_P(coupling_UnitExamples, ParseToSi) {
  const Example &e = GetParam();
  const Quantity q = parse_quantity(e.text, e.dimension);
  EXPECT_NEAR(q.value, e.si, 1e-12 * std::abs(e.si)) << e.text;
  EXPECT_FALSE(q.ucs_fraction);
}

INSTANTIATE_TEST_SUITE_P(
    CaseFileExamples, coupling_UnitExamples,
    ::testing::Values(
        Example{"50 mm", Dimension::Length, 0.05}, Example{"0.05 m", Dimension::Length, 0.05},
        Example{"10 MPa", Dimension::Stress, 10e6}, Example{"12.4 GPa", Dimension::Stress, 12.4e9},
        Example{"4 h", Dimension::Time, 14400}, Example{"30 min", Dimension::Time, 1800},
        Example{"1e5 s", Dimension::Time, 1e5}, Example{"2 d", Dimension::Time, 172800},
        Example{"2e-5 1/s", Dimension::StrainRate, 2e-5}, Example{"1 MPa/s", Dimension::StressRate, 1e6},
        Example{"2650 kg/m^3", Dimension::Density, 2650}, Example{"8e-15 m/s", Dimension::Velocity, 8e-15},
        Example{"1e15 Pa s", Dimension::Viscosity, 1e15}, Example{"  20  MPa ", Dimension::Stress, 20e6},
        Example{"50mm", Dimension::Length, 0.05}, Example{"-3 mm", Dimension::Length, -0.003},
        Example{"0.36", Dimension::Dimensionless, 0.36}, Example{"18.5", Dimension::Dimensionless, 18.5},
        Example{"40 deg", Dimension::Angle, 40 * 3.14159265358979323846 / 180},
        Example{"0.5 rad", Dimension::Angle, 0.5}));

TEST(coupling_Units, EveryDeclaredUnitScalesByItsFactor) {
  for (Dimension d : {Dimension::Length, Dimension::Stress, Dimension::Time, Dimension::StrainRate,
                      Dimension::StressRate, Dimension::Density, Dimension::Velocity, Dimension::Viscosity}) {
    for (const Unit &u : units_of(d)) {
      EXPECT_DOUBLE_EQ(parse_quantity(std::string("2 ") + u.name, d).value, 2 * u.factor) << u.name;
    }
    EXPECT_EQ(units_of(d).front().factor, 1.0) << "the SI unit comes first: " << dimension_name(d);
  }
}

TEST(coupling_Units, UcsFractionUsesReferenceUcs) {
  const Quantity q = parse_quantity("0.7 UCS", Dimension::StressOrUcs, 47.27e6);
  EXPECT_NEAR(q.value, 0.7 * 47.27e6, 1e-6);
  ASSERT_TRUE(q.ucs_fraction);
  EXPECT_DOUBLE_EQ(*q.ucs_fraction, 0.7);
  // A stress-or-UCS key takes plain stresses too.
  EXPECT_DOUBLE_EQ(parse_quantity("30 MPa", Dimension::StressOrUcs, 47.27e6).value, 30e6);
  EXPECT_FALSE(parse_quantity("30 MPa", Dimension::StressOrUcs, 47.27e6).ucs_fraction);
}

TEST(coupling_Units, UcsFractionWithoutReferenceIsAnError) {
  EXPECT_THROW(parse_quantity("0.7 UCS", Dimension::StressOrUcs), UnitError);
}

TEST(coupling_Units, UcsIsNotAPlainStress) {
  try {
    parse_quantity("0.7 UCS", Dimension::Stress, 47e6);
    FAIL() << "expected UnitError";
  } catch (const UnitError &e) {
    EXPECT_NE(std::string(e.what()).find("Pa, kPa, MPa, GPa"), std::string::npos) << e.what();
  }
}

TEST(coupling_Units, WrongDimensionNamesTheUnitsAllowed) {
  try {
    parse_quantity("10 MPa", Dimension::Length);
    FAIL() << "expected UnitError";
  } catch (const UnitError &e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'MPa' is a stress unit"), std::string::npos) << m;
    EXPECT_NE(m.find("m, mm, cm, um, km"), std::string::npos) << m;
  }
}

TEST(coupling_Units, UnknownUnitIsAnError) {
  try {
    parse_quantity("3 furlongs", Dimension::Length);
    FAIL() << "expected UnitError";
  } catch (const UnitError &e) {
    EXPECT_NE(std::string(e.what()).find("not a known unit"), std::string::npos) << e.what();
  }
}

TEST(coupling_Units, UnitsAreCaseSensitive) {
  // mPa would be millipascal; only MPa is declared.
  EXPECT_THROW(parse_quantity("10 mPa", Dimension::Stress), UnitError);
}

TEST(coupling_Units, BareNumberWhereUnitRequiredSaysWhichUnits) {
  try {
    parse_quantity("50", Dimension::Length);
    FAIL() << "expected UnitError";
  } catch (const UnitError &e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("needs a unit"), std::string::npos) << m;
    EXPECT_NE(m.find("m, mm, cm, um, km"), std::string::npos) << m;
  }
}

TEST(coupling_Units, DimensionlessRejectsAUnit) {
  EXPECT_THROW(parse_quantity("0.3 mm", Dimension::Dimensionless), UnitError);
}

TEST(coupling_Units, NotANumberIsAnError) {
  for (const char *bad : {"abc", "", "mm", "nan", "inf mm", ".", "1e400 m", "0x10 m"}) {
    EXPECT_THROW(parse_quantity(bad, Dimension::Length), UnitError) << bad;
  }
}

TEST(coupling_Units, FormatNumberIsShortestRoundTrip) {
  for (double x : {0.05, 47.27e6, 8e-15, 1.0 / 3.0, 0.1 + 0.2, 12.4e9, -2.5, 0.0, 1e300, 2650.0}) {
    const std::string s = format_number(x);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), x) << s;
  }
  EXPECT_EQ(format_number(0.05), "0.05");
  EXPECT_EQ(format_number(47.27e6), "4.727e7");
  EXPECT_EQ(format_number(8e-15), "8e-15");
  EXPECT_EQ(format_number(2650), "2650");
}

TEST(coupling_Units, FormatQuantityWritesTheSiUnit) {
  EXPECT_EQ(format_quantity(0.05, Dimension::Length), "0.05 m");
  EXPECT_EQ(format_quantity(1e6, Dimension::StressRate), "1e6 Pa/s");
  EXPECT_EQ(format_quantity(0.7, Dimension::Dimensionless), "0.7");
  // What is written reads back to the same value.
  for (Dimension d : {Dimension::Length, Dimension::Stress, Dimension::Time, Dimension::Viscosity}) {
    EXPECT_DOUBLE_EQ(parse_quantity(format_quantity(123.456e-3, d), d).value, 123.456e-3);
  }
}

}  // namespace
}  // namespace rockcreep::coupling
