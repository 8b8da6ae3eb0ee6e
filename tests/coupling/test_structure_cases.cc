// Structure case files read into engine configurations (coupling/estimate.h, coupling/pillar.h): what the
// keys become, the defaults of sections left out, and bad input refused with the key named.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "coupling/case.h"
#include "coupling/estimate.h"
#include "coupling/pillar.h"
#include "test_util.h"

namespace fs = std::filesystem;
using namespace rockcreep::coupling;
using rockcreep::coupling::testing::source_dir;

namespace {

std::string material_line() {
  return "material: " +
         (source_dir() / "validation" / "materials" / "xu2024_sandstone_fem_fit.yaml").string() + "\n";
}

std::string pillar_case(const std::string &structure_extra, const std::string &rest = "") {
  return "structure:\n  type: pillar\n  width: 8 m\n  height: 4 m\n" + structure_extra + material_line() +
         "protocol:\n  - excavate: {duration: 30 d}\n  - hold: {duration: 10 yr}\n" + rest;
}

std::string error_of(const std::string &yaml) {
  try {
    parse_pillar(yaml, "bad.yaml");
  } catch (const CaseError &e) {
    return e.what();
  }
  ADD_FAILURE() << "no CaseError for:\n" << yaml;
  return {};
}

}  // namespace

// Tributary-area stress, the defaults, and the FEM protocol: a stress ramp over the excavation, then the
// hold split at each field time (the FEM writes fields at every stage end).
TEST(coupling_StructureCases, PillarCaseBecomesTheFemPrism) {
  const PillarEstimate p =
      parse_pillar(pillar_case("  extraction_ratio: 0.6\n",
                               "in_situ: {sigma_v: 10 MPa}\noutput: {fields_at: [1 yr, 2 yr]}\n"),
                   "pillar.yaml");
  EXPECT_DOUBLE_EQ(p.pillar_stress, 10e6 / 0.4);
  const rockcreep::fem::Config &c = p.config;
  EXPECT_EQ(c.mesh.shape, rockcreep::fem::SectionShape::Square);
  EXPECT_DOUBLE_EQ(c.mesh.diameter, 8.0);
  EXPECT_DOUBLE_EQ(c.mesh.height, 4.0);
  EXPECT_DOUBLE_EQ(c.mesh.platen_friction, 0.5);
  EXPECT_TRUE(c.mesh.rigid_platens);
  EXPECT_FALSE(c.mesh.bonded_ends);
  ASSERT_EQ(c.protocol.size(), 4u);  // ramp, hold to 1 yr, to 2 yr, to the end
  EXPECT_EQ(c.protocol[0].kind, rockcreep::fem::StageKind::LoadStress);
  EXPECT_DOUBLE_EQ(c.protocol[0].target_axial_stress, 25e6);
  EXPECT_DOUBLE_EQ(c.protocol[0].stress_rate, 25e6 / (30 * 86400.0));
  const double year = 31557600, excavation = 30 * 86400.0;
  EXPECT_DOUBLE_EQ(c.protocol[1].duration, year - excavation);
  EXPECT_DOUBLE_EQ(c.protocol[2].duration, year);
  EXPECT_NEAR(c.protocol[3].duration, 8 * year + excavation, 1e-6);
  EXPECT_EQ(p.case_stage, (std::vector<int>{0, 1, 1, 1}));
  ASSERT_EQ(p.report_times.size(), 3u);  // the documented default: 30 d, 1 yr, 10 yr
  EXPECT_DOUBLE_EQ(p.report_times[2], 10 * year);
}

TEST(coupling_StructureCases, PillarStressAsAFractionOfTheUcs) {
  const PillarEstimate p = parse_pillar(pillar_case("  pillar_stress: 0.5 UCS\n  bonded: true\n"), "p.yaml");
  EXPECT_NEAR(p.pillar_stress, 0.5 * 47.27e6, 1);
  EXPECT_TRUE(p.config.mesh.bonded_ends);
  EXPECT_EQ(p.config.mesh.platen_friction, 0);
}

TEST(coupling_StructureCases, BadPillarCasesNameTheKey) {
  EXPECT_NE(error_of(pillar_case("")).find("structure.pillar_stress"), std::string::npos);
  EXPECT_NE(error_of(pillar_case("  pillar_stress: 20 MPa\n", "in_situ: {sigma_v: 10 MPa}\n"))
                .find("give one or the other"),
            std::string::npos);
  EXPECT_NE(error_of(pillar_case("  pillar_stress: 20 MPa\n  shape: hexagonal\n")).find("structure.shape"),
            std::string::npos);
  EXPECT_NE(error_of(pillar_case("  pillar_stress: 20 MPa\n  platen_friction: -1\n"))
                .find("structure.platen_friction"),
            std::string::npos);
  EXPECT_NE(error_of(pillar_case("  pillar_stress: 20 MPa\n  extraction_ratio: 0.99\n",
                                 "in_situ: {sigma_v: 10 MPa}\n"))
                .find("structure.extraction_ratio"),
            std::string::npos);
  EXPECT_NE(error_of(pillar_case("  pillar_stress: 20 MPa\n  mesh: {lateral_cells: 3}\n"))
                .find("structure.mesh.lateral_cells"),
            std::string::npos);
  EXPECT_NE(error_of(pillar_case("  pillar_stress: 20 MPa\n  width: 100 m\n")).find("structure.width"),
            std::string::npos);
  std::string support = pillar_case("  pillar_stress: 20 MPa\n");
  support.replace(support.find("hold: {duration: 10 yr}"), 23, "support: {pressure: 1 MPa}");
  EXPECT_NE(error_of(support).find("no support"), std::string::npos);
}

// An opening case without `output:` takes the documented report times (the section's default used to
// reach the table's binding, which sections have none of).
TEST(coupling_StructureCases, OpeningCaseWithoutOutputTakesTheDefaults) {
  const Estimate e = parse_estimate(
      "structure: {type: opening, radius: 3 m}\n"
      "in_situ: {sigma_v: 19 MPa, sigma_H: 16 MPa, sigma_h: 7 MPa}\n" +
          material_line() + "protocol:\n  - excavate: {duration: 1 d}\n",
      "t.yaml");
  ASSERT_EQ(e.report_times.size(), 3u);
  EXPECT_DOUBLE_EQ(e.report_times[0], 30 * 86400.0);
  EXPECT_TRUE(e.config.field_times.empty());
}

// Sections left out of a case are refused by name, not by the YAML library's "invalid node".
TEST(coupling_StructureCases, MissingSectionsOfAMeshCaseNameTheKey) {
  const std::string mesh = (source_dir() / "validation" / "meshes" / "horseshoe_half.msh").string();
  const std::string head = "structure:\n  type: mesh\n";
  const std::string rest = "in_situ: {sigma_v: 19 MPa, sigma_H: 16 MPa, sigma_h: 7 MPa}\n" + material_line() +
                           "protocol:\n  - excavate: {duration: 1 d}\n";
  auto error = [](const std::string &yaml) -> std::string {
    try {
      parse_estimate(yaml, "m.yaml");
    } catch (const CaseError &e) {
      return e.what();
    }
    ADD_FAILURE() << "no CaseError for:\n" << yaml;
    return {};
  };
  EXPECT_NE(error(head + rest).find("structure.mesh.file"), std::string::npos);
  EXPECT_NE(error(head + "  mesh: {file: " + mesh + "}\n" + rest).find("structure.boundaries"),
            std::string::npos);
}
