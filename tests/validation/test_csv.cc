#include <gtest/gtest.h>

#include "validation/csv.h"

using rockcreep::validation::CsvError;
using rockcreep::validation::parse_csv;
using rockcreep::validation::read_csv;

namespace {
const std::string data_dir = ROCKCREEP_VALIDATION_DATA_DIR;

// Expects `f` to throw CsvError whose message contains every string in `parts`.
template <class F>
void expect_error(F f, const std::vector<std::string> &parts) {
  try {
    f();
    FAIL() << "no CsvError thrown";
  } catch (const CsvError &e) {
    const std::string what = e.what();
    for (const auto &p : parts)
      EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
  }
}
}  // namespace

TEST(validation_Csv, KeepsProvenanceAndParsesColumns) {
  const auto t =
      parse_csv("# Source: somebody 1990\n#Units: MPa\na,b,c\n1,2.5,x\n3,-4e1,\"y, z\"\n", "mem.csv");
  ASSERT_EQ(t.provenance.size(), 2u);
  EXPECT_EQ(t.provenance[0], "Source: somebody 1990");
  EXPECT_EQ(t.provenance[1], "Units: MPa");
  ASSERT_EQ(t.columns.size(), 3u);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.number(0, "b"), 2.5);
  EXPECT_DOUBLE_EQ(t.number(1, "b"), -40);
  EXPECT_EQ(t.text(1, "c"), "y, z");
  EXPECT_EQ(t.numbers("a"), (std::vector<double>{1, 3}));
}

TEST(validation_Csv, BadNumberNamesFileRowAndColumn) {
  const auto t = parse_csv("# x\na,b\n1,2\n3,abc\n", "bad.csv");
  expect_error([&] { t.number(1, "b"); }, {"bad.csv", ":4", "'b'", "abc"});
  expect_error([&] { t.numbers("b"); }, {"bad.csv", ":4", "'b'"});
  expect_error([&] { t.number(0, "nope"); }, {"bad.csv", "'nope'"});
}

TEST(validation_Csv, WrongFieldCountAndMissingFile) {
  expect_error([] { parse_csv("a,b\n1,2,3\n", "short.csv"); }, {"short.csv:2", "3 fields"});
  expect_error([] { parse_csv("# only comments\n", "empty.csv"); }, {"empty.csv", "no header"});
  expect_error([] { read_csv("/nonexistent/file.csv"); }, {"/nonexistent/file.csv", "cannot open"});
  expect_error([] { parse_csv("a\n\"open\n", "q.csv"); }, {"q.csv:2", "unterminated"});
}

TEST(validation_Csv, EveryCommittedDataFileParsesWithItsSource) {
  for (const char *f : {"lab/berea_sandstone_triaxial_bernabe_brace1990.csv",
                        "lab/darley_dale_murrell_peak_stress_vs_pore_pressure_digitized.csv",
                        "lab/rock_fracture_toughness_KIc_compilation_rae.csv", "seed/protocols.csv",
                        "seed/reference_results.csv", "seed/table1_psc_sensitivity.csv",
                        "seed/table2_micro_parameters.csv"}) {
    const auto t = read_csv(data_dir + "/" + f);
    EXPECT_FALSE(t.provenance.empty()) << f;
    EXPECT_GT(t.size(), 0u) << f;
  }
  const auto berea = read_csv(data_dir + "/lab/berea_sandstone_triaxial_bernabe_brace1990.csv");
  EXPECT_NE(berea.provenance[1].find("Bernabe"), std::string::npos);
  EXPECT_EQ(berea.size(), 12u);
}
