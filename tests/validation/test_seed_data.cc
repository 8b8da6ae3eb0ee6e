#include <gtest/gtest.h>

#include "validation/seed_data.h"

using namespace rockcreep::validation;

namespace {
const std::string data_dir = ROCKCREEP_VALIDATION_DATA_DIR;
}

TEST(validation_SeedData, ReferenceResultsInSI) {
  const auto ref = load_reference_results(data_dir + "/seed/reference_results.csv");
  EXPECT_EQ(ref.rows.size(), 10u);
  EXPECT_FALSE(ref.provenance.empty());
  EXPECT_DOUBLE_EQ(ref.find("uniaxial_compressive_strength", "dry 50x100 mm").value_si, 47.27e6);
  EXPECT_DOUBLE_EQ(ref.find("youngs_modulus", "dry 50x100 mm").value_si, 12.4e9);
  EXPECT_DOUBLE_EQ(ref.find("axial_creep_strain_rate", "80% UCS").value_si, 3.32e-8);
  EXPECT_EQ(ref.find("lateral_creep_strain_rate", "90% UCS").source, "seed_dem");
  const auto &none = ref.find("failure", "50% and 60% UCS");
  EXPECT_FALSE(none.numeric);
  EXPECT_NE(none.text.find("none"), std::string::npos);
  EXPECT_THROW(ref.find("axial_creep_strain_rate", "99% UCS"), CsvError);
}

TEST(validation_SeedData, Table1Schemes) {
  const auto t = load_table1(data_dir + "/seed/table1_psc_sensitivity.csv");
  ASSERT_EQ(t.schemes.size(), 18u);
  EXPECT_EQ(t.schemes[0].scheme, 1);
  EXPECT_DOUBLE_EQ(t.schemes[0].activation_stress, 10e6);
  EXPECT_DOUBLE_EQ(t.schemes[0].beta1, 10e-15);
  EXPECT_DOUBLE_EQ(t.schemes[0].beta2, 15);
  EXPECT_DOUBLE_EQ(t.schemes[6].beta1, 1e-15);
  EXPECT_DOUBLE_EQ(t.schemes[17].activation_stress, 25e6);
  for (std::size_t i = 0; i < t.schemes.size(); ++i) EXPECT_EQ(t.schemes[i].scheme, int(i) + 1);
}

TEST(validation_SeedData, UnitFactors) {
  EXPECT_DOUBLE_EQ(si_factor("MPa"), 1e6);
  EXPECT_DOUBLE_EQ(si_factor("h"), 3600);
  EXPECT_THROW(si_factor("furlong"), CsvError);
}
