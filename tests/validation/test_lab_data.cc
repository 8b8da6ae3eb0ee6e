// Lab data files in the schemas of validation/data/lab/README.md: units to SI, column maps for files in
// other layouts, and errors that name the file, line and column for malformed or inconsistent data.
#include <gtest/gtest.h>

#include <cmath>

#include "validation/lab_data.h"

using namespace rockcreep::validation;

namespace {
const std::string data_dir = ROCKCREEP_VALIDATION_DATA_DIR;

// The CsvError message of parsing `text`; fails the test when it parses.
std::string error_of(const std::string &text, const LabReadOptions &options = {}) {
  try {
    parse_lab_data(text, "mine.csv", options);
  } catch (const CsvError &e) {
    return e.what();
  }
  ADD_FAILURE() << "parsed:\n" << text;
  return {};
}
bool has(const std::string &s, const std::string &part) { return s.find(part) != std::string::npos; }

const std::string kHead = "# kind: strength\n# source: a test\n";
}  // namespace

TEST(validation_LabData, StrengthTestsInAnyUnitComeOutInSi) {
  const LabData d =
      parse_lab_data(kHead +
                         "poisson_ratio [-],sigma1_peak [MPa],sigma3 [psi],youngs_modulus_GPa,test\n"
                         "0.25,47.3,0,12.4,A\n"
                         ",98.1,1450.377,,B\n",
                     "mine.csv");
  EXPECT_EQ(d.kind, LabKind::Strength);
  EXPECT_EQ(d.source, "a test");
  ASSERT_EQ(d.strength.size(), 2u);
  EXPECT_EQ(d.strength[0].test, "A");
  EXPECT_DOUBLE_EQ(d.strength[0].sigma1_peak, 47.3e6);
  EXPECT_DOUBLE_EQ(*d.strength[0].youngs_modulus, 12.4e9);
  EXPECT_DOUBLE_EQ(*d.strength[0].poisson_ratio, 0.25);
  EXPECT_NEAR(d.strength[1].sigma3, 10e6, 1e3) << "1450.377 psi = 10 MPa";
  EXPECT_FALSE(d.strength[1].youngs_modulus.has_value()) << "an empty optional field";
  EXPECT_EQ(d.strength[1].line, 5);
}

TEST(validation_LabData, TheShippedFilesRead) {
  const LabData s = read_lab_data(data_dir + "/lab/xu2024_sandstone_strength.csv");
  ASSERT_EQ(s.strength.size(), 1u);
  EXPECT_DOUBLE_EQ(s.strength[0].sigma1_peak, 47.27e6);
  EXPECT_DOUBLE_EQ(*s.strength[0].youngs_modulus, 12.4e9);
  const LabData c = read_lab_data(data_dir + "/lab/xu2024_sandstone_dem_creep_summary.csv");
  ASSERT_EQ(c.summaries.size(), 3u);
  EXPECT_DOUBLE_EQ(*c.summaries[1].min_axial_rate, 3.32e-8);
  EXPECT_NEAR(c.summaries[2].sigma1 / 47.27e6, 0.9, 1e-9);
  EXPECT_FALSE(c.summaries[0].time_to_failure.has_value());
  // A file in another layout, through a column map: Berea's effective stresses.
  LabReadOptions berea;
  berea.kind = LabKind::Strength;
  berea.columns = {{"sigma3", "sig3_eff_MPa"}, {"sigma1_peak", "sig1_eff_MPa"}};
  const LabData b = read_lab_data(data_dir + "/lab/berea_sandstone_triaxial_bernabe_brace1990.csv", berea);
  ASSERT_EQ(b.strength.size(), 12u);
  EXPECT_DOUBLE_EQ(b.strength[0].sigma3, 10e6);
  EXPECT_DOUBLE_EQ(b.strength[0].sigma1_peak, 126e6);
  EXPECT_NE(b.source.find("Bernabe"), std::string::npos) << "the source line is kept";
  LabReadOptions dd;
  dd.kind = LabKind::Strength;
  dd.columns = {{"sigma3", "sig3_eff_MPa"}, {"sigma1_peak", "sig1_eff_MPa"}};
  EXPECT_EQ(
      read_lab_data(data_dir + "/lab/darley_dale_murrell_peak_stress_vs_pore_pressure_digitized.csv", dd)
          .strength.size(),
      14u);
}

TEST(validation_LabData, CreepCurvesAreSplitByTestAndKeptInOrder) {
  const LabData d = parse_lab_data(
      "# kind: creep_curve\n# source: lab\n"
      "test,stage,time [h],axial_strain [%],lateral_strain [microstrain],sigma1 [MPa],sigma3 [MPa]\n"
      "a,0,0,0.10,-50,30,5\n"
      "a,0,1,0.12,-60,30,5\n"
      "b,0,0,0.20,,40,0\n"
      "a,1,2,0.20,-90,35,5\n",
      "mine.csv");
  ASSERT_EQ(d.curves.size(), 2u);
  EXPECT_EQ(d.curves[0].test, "a");
  ASSERT_EQ(d.curves[0].samples.size(), 3u);
  EXPECT_DOUBLE_EQ(d.curves[0].samples[1].time, 3600);
  EXPECT_DOUBLE_EQ(d.curves[0].samples[1].axial_strain, 0.0012);
  EXPECT_DOUBLE_EQ(d.curves[0].samples[1].lateral_strain, -60e-6);
  EXPECT_EQ(d.curves[0].samples[2].stage, 1);
  EXPECT_TRUE(std::isnan(d.curves[1].samples[0].lateral_strain)) << "no lateral strain given";
}

TEST(validation_LabData, SummariesAndFatiguePointsSayWhetherTheTestFailed) {
  const LabData s = parse_lab_data(
      "# kind: creep_summary\n# source: lab\n"
      "sigma1 [MPa],min_axial_rate [1/h],time_to_failure [d],no_failure_by [d]\n"
      "40,3.6e-5,2,\n"
      "30,,,30\n",
      "mine.csv");
  ASSERT_EQ(s.summaries.size(), 2u);
  EXPECT_DOUBLE_EQ(*s.summaries[0].min_axial_rate, 1e-8);
  EXPECT_DOUBLE_EQ(*s.summaries[0].time_to_failure, 172800);
  EXPECT_DOUBLE_EQ(*s.summaries[1].no_failure_by, 30 * 86400.0);
  EXPECT_EQ(s.summaries[1].test, "line 5") << "rows without an id are named by their line";
  const LabData f = parse_lab_data(
      "# kind: static_fatigue\n# source: lab\nstress_ratio [%],time_to_failure [s],no_failure_by [yr]\n"
      "90,1e4,\n70,,1\n",
      "mine.csv");
  ASSERT_EQ(f.fatigue.size(), 2u);
  EXPECT_DOUBLE_EQ(f.fatigue[0].stress_ratio, 0.9);
  EXPECT_TRUE(f.fatigue[0].failed);
  EXPECT_FALSE(f.fatigue[1].failed);
  EXPECT_DOUBLE_EQ(f.fatigue[1].time_to_failure, 31557600);
}

TEST(validation_LabData, MalformedFilesNameFileLineAndColumn) {
  // What the file is and where it comes from must be said.
  EXPECT_TRUE(has(error_of("# source: x\nsigma3 [MPa],sigma1_peak [MPa]\n0,40\n"), "no '# kind:' line"));
  EXPECT_TRUE(
      has(error_of("# kind: strength\nsigma3 [MPa],sigma1_peak [MPa]\n0,40\n"), "no '# source:' line"));
  EXPECT_TRUE(has(error_of("# kind: strenght\n# source: x\nsigma3 [MPa]\n0\n"), "expected one of strength"));
  // Columns: missing, without a unit, with a unit of the wrong kind, a typo, twice.
  std::string e = error_of(kHead + "sigma3 [MPa]\n0\n");
  EXPECT_TRUE(has(e, "mine.csv:3: column 'sigma1_peak'")) << e;
  EXPECT_TRUE(has(e, "needs sigma3, sigma1_peak")) << e;
  e = error_of(kHead + "sigma3,sigma1_peak [MPa]\n0,40\n");
  EXPECT_TRUE(has(e, "mine.csv:3: column 'sigma3': no unit")) << e;
  e = error_of(kHead + "sigma3 [MPa],sigma1_peak [h]\n0,40\n");
  EXPECT_TRUE(has(e, "unit 'h' is not a stress unit")) << e;
  EXPECT_TRUE(has(e, "MPa")) << e;
  e = error_of(kHead + "sigma3 [MPa],sigma1_peak [MPa],youngs_modulos [GPa]\n0,40,12\n");
  EXPECT_TRUE(has(e, "did you mean 'youngs_modulus'")) << e;
  e = error_of(kHead + "sigma3 [MPa],sigma1_peak [MPa],sigma3_MPa\n0,40,0\n");
  EXPECT_TRUE(has(e, "appears twice")) << e;
  // Values: not a number, empty where required, inconsistent.
  e = error_of(kHead + "sigma3 [MPa],sigma1_peak [MPa]\n0,40\n5,4O\n");
  EXPECT_TRUE(has(e, "mine.csv:5: column 'sigma1_peak [MPa]': '4O' is not a finite number")) << e;
  e = error_of(kHead + "sigma3 [MPa],sigma1_peak [MPa]\n0,\n");
  EXPECT_TRUE(has(e, "mine.csv:4: column 'sigma1_peak [MPa]': empty field")) << e;
  e = error_of(kHead + "sigma3 [MPa],sigma1_peak [MPa]\n10,4\n");
  EXPECT_TRUE(has(e, "mine.csv:4: column 'sigma1_peak [MPa]': 4 MPa is not above sigma3 = 10 MPa")) << e;
  e = error_of(kHead + "sigma3 [MPa],sigma1_peak [MPa],poisson_ratio [-]\n0,40,0.7\n");
  EXPECT_TRUE(has(e, "column 'poisson_ratio [-]': must be in (-1, 0.5)")) << e;
  e = error_of(
      "# kind: creep_curve\n# source: x\ntime [s],axial_strain [-],sigma1 "
      "[MPa]\n0,0,30\n10,1e-4,30\n5,2e-4,30\n");
  EXPECT_TRUE(has(e, "mine.csv:6: column 'time [s]': goes back in time")) << e;
  e = error_of(
      "# kind: creep_summary\n# source: x\nsigma1 [MPa],time_to_failure [h],no_failure_by [h]\n40,2,3\n");
  EXPECT_TRUE(has(e, "mine.csv:4: column 'no_failure_by [h]'")) << e;
  EXPECT_TRUE(has(e, "not both")) << e;
  e = error_of("# kind: static_fatigue\n# source: x\nstress_ratio [-],time_to_failure [h]\n0.9,\n");
  EXPECT_TRUE(has(e, "mine.csv:4: column 'time_to_failure [h]'")) << e;
  e = error_of("# kind: static_fatigue\n# source: x\nstress_ratio [-],time_to_failure [h]\n9,1\n");
  EXPECT_TRUE(has(e, "must be in (0, 2]")) << e;
  // A column map that names a column the file lacks.
  LabReadOptions o;
  o.columns = {{"sigma3", "Pc_MPa"}};
  e = error_of(kHead + "sigma3 [MPa],sigma1_peak [MPa]\n0,40\n", o);
  EXPECT_TRUE(has(e, "column 'Pc_MPa'")) << e;
  EXPECT_TRUE(has(error_of(kHead + "sigma3 [MPa],sigma1_peak [MPa]\n"), "no data rows"));
}
