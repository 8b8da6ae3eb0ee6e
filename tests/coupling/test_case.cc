// The case schema: the shipped cases and material, the mapping to dem::Config and fem::Config, the
// protocol rules, and one test per class of input error (file, line and key named).
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "coupling/calibrate.h"
#include "coupling/case.h"
#include "coupling/runner.h"
#include "test_util.h"

namespace rockcreep::coupling {
namespace {

using testing::minimal_case;
using testing::ScratchDir;
using testing::source_dir;
using testing::write_text;

CaseError case_error(const std::string &yaml, const std::filesystem::path &file = "bad.yaml") {
  try {
    parse_case(yaml, file);
  } catch (const CaseError &e) {
    return e;
  }
  ADD_FAILURE() << "no CaseError for:\n" << yaml;
  return CaseError("", 0, "", "");
}

bool contains(const std::string &s, const std::string &part) { return s.find(part) != std::string::npos; }

// ---- The shipped material and cases ------------------------------------------------------------------

// Seed Table 2 (validation/data/seed/table2_micro_parameters.csv) as parameter -> value in SI.
std::map<std::string, double> seed_table2() {
  std::ifstream in(source_dir() / "validation/data/seed/table2_micro_parameters.csv");
  std::map<std::string, double> t;
  const std::map<std::string, double> to_si = {
      {"mm", 1e-3}, {"GPa", 1e9}, {"MPa", 1e6}, {"m/s", 1}, {"-", 1}};
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line.rfind("parameter,", 0) == 0) continue;
    std::stringstream ss(line);
    std::string name, value, unit;
    std::getline(ss, name, ',');
    std::getline(ss, value, ',');
    std::getline(ss, unit, ',');
    t[name] = std::stod(value) * to_si.at(unit);
  }
  return t;
}

TEST(coupling_CaseFiles, MaterialMatchesSeedTable2) {
  const std::map<std::string, double> t = seed_table2();
  ASSERT_GE(t.size(), 11u);
  const Case c = load_case(source_dir() / "validation/calibration/ucs_table2.yaml");
  const dem::Material &m = c.dem.material;
  EXPECT_EQ(c.material_name, "xu2024_sandstone_table2");
  EXPECT_DOUBLE_EQ(m.radius_min, t.at("min_particle_radius"));
  EXPECT_DOUBLE_EQ(m.radius_ratio, t.at("max_to_min_radius_ratio"));
  EXPECT_DOUBLE_EQ(m.contact_modulus, t.at("particle_effective_modulus_Ec"));
  EXPECT_DOUBLE_EQ(m.contact_kratio, t.at("normal_to_shear_stiffness_ratio"));
  EXPECT_DOUBLE_EQ(m.friction, t.at("particle_friction_coefficient"));
  EXPECT_DOUBLE_EQ(m.platen_friction, t.at("wall_friction_coefficient"));
  EXPECT_DOUBLE_EQ(m.bond_tensile_strength, t.at("parallel_bond_tensile_strength"));
  EXPECT_DOUBLE_EQ(m.bond_shear_strength, t.at("parallel_bond_shear_strength"));
  EXPECT_DOUBLE_EQ(m.psc_beta1, t.at("psc_beta1"));
  EXPECT_DOUBLE_EQ(m.psc_beta2, t.at("psc_beta2"));
  EXPECT_DOUBLE_EQ(m.psc_activation_stress, t.at("psc_activation_stress_sigma_a"));
  EXPECT_DOUBLE_EQ(c.dem.specimen.diameter, t.at("specimen_diameter"));
  EXPECT_DOUBLE_EQ(c.dem.specimen.height, t.at("specimen_height"));
  EXPECT_DOUBLE_EQ(m.reference_ucs, 47.27e6);
  EXPECT_DOUBLE_EQ(c.fem.material.reference_ucs, 47.27e6);
  EXPECT_DOUBLE_EQ(m.density, 2650);
  EXPECT_DOUBLE_EQ(c.fem.material.youngs_modulus, 12.4e9);
  EXPECT_DOUBLE_EQ(c.fem.material.poisson_ratio, 0.29);
  EXPECT_EQ(c.fem.material.stress_law, fem::CreepStressLaw::Exponential);
  EXPECT_DOUBLE_EQ(c.fem.material.primary_viscosity, 1e15);
}

TEST(coupling_CaseFiles, UcsIsAStrainControlledRampToPostPeak) {
  const Case c = load_case(source_dir() / "validation/cases/ucs.yaml");
  EXPECT_EQ(c.name, "ucs");
  EXPECT_EQ(c.engine, Engine::Dem);
  ASSERT_EQ(c.dem.protocol.size(), 1u);
  const dem::Stage &s = c.dem.protocol[0];
  EXPECT_EQ(s.kind, dem::StageKind::LoadStrain);
  EXPECT_DOUBLE_EQ(s.axial_strain_rate, 0.5);
  EXPECT_DOUBLE_EQ(s.post_peak_fraction, 0.7);
  EXPECT_DOUBLE_EQ(s.confining_pressure, 0);
  EXPECT_EQ(c.fem.protocol.at(0).kind, fem::StageKind::LoadStrain);
  EXPECT_DOUBLE_EQ(c.fem.protocol.at(0).axial_strain_rate, 0.5);
}

TEST(coupling_CaseFiles, TriaxialCasesConfineThenRampWithPressureKept) {
  for (int p : {5, 10, 20}) {
    const Case c = load_case(source_dir() / ("validation/cases/triaxial_" + std::to_string(p) + ".yaml"));
    ASSERT_EQ(c.dem.protocol.size(), 2u) << p;
    EXPECT_EQ(c.dem.protocol[0].kind, dem::StageKind::Confine);
    EXPECT_EQ(c.dem.protocol[1].kind, dem::StageKind::LoadStrain);
    EXPECT_DOUBLE_EQ(c.dem.protocol[0].confining_pressure, p * 1e6);
    EXPECT_DOUBLE_EQ(c.dem.protocol[1].confining_pressure, p * 1e6) << "confine persists";
    EXPECT_DOUBLE_EQ(c.fem.protocol[1].confining_pressure, p * 1e6);
  }
}

// The UCS the creep cases refer to: the calibrated default material's, the mean over its calibration seeds
// (validation/materials/xu2024_sandstone.yaml, calibration.reached.ucs), which the cases give to three
// digits.
double default_specimen_ucs() {
  const std::string text = testing::read_text(source_dir() / "validation/materials/xu2024_sandstone.yaml");
  const auto reached = text.find("\n  reached:\n    ucs: ");
  if (reached == std::string::npos) return 0.0;
  return std::stod(text.substr(reached + std::string("\n  reached:\n    ucs: ").size())) * 1e6;
}

TEST(coupling_CaseFiles, CreepUniaxialCasesHoldAtFractionsOfTheDemSpecimensUcs) {
  const double reached = default_specimen_ucs();
  ASSERT_GT(reached, 30e6) << "no calibration.reached.ucs in the default material";
  for (int p : {50, 60, 70, 75, 80, 85, 90}) {
    const Case c =
        load_case(source_dir() / ("validation/cases/creep_uniaxial_" + std::to_string(p) + ".yaml"));
    EXPECT_NEAR(c.ucs, reached, 0.05e6) << p;
    EXPECT_DOUBLE_EQ(c.dem.material.reference_ucs, 47.27e6) << "the material keeps the lab UCS";
    ASSERT_EQ(c.dem.protocol.size(), 2u) << p;
    EXPECT_EQ(c.dem.protocol[0].kind, dem::StageKind::LoadStress);
    EXPECT_NEAR(c.dem.protocol[0].target_axial_stress, p / 100.0 * c.ucs, 1.0) << p;
    EXPECT_EQ(c.dem.protocol[1].kind, dem::StageKind::Hold);
    EXPECT_TRUE(c.dem.protocol[1].until_failure);
    EXPECT_NEAR(c.dem.protocol[1].target_axial_stress, p / 100.0 * c.ucs, 1.0) << p;
    EXPECT_DOUBLE_EQ(c.dem.protocol[1].duration, 1000 * 31557600.0) << "max_duration: 1000 yr";
    EXPECT_EQ(c.dem.solver.creep_scheme, "fast");
  }
}

TEST(coupling_CaseFiles, CaseUcsKeyRescalesUcsFractionsOnly) {
  const std::string body =
      "material: ../../../validation/materials/xu2024_sandstone.yaml\n"
      "protocol:\n  - ramp: {axial_stress: 0.5 UCS}\n  - hold: {duration: 1 h}\n";
  const std::filesystem::path where = testing::data_dir() / "x.yaml";
  const Case lab = parse_case(body, where);
  const Case own = parse_case("ucs: 40 MPa\n" + body, where);
  EXPECT_DOUBLE_EQ(lab.dem.protocol[0].target_axial_stress, 0.5 * 47.27e6);
  EXPECT_DOUBLE_EQ(own.dem.protocol[0].target_axial_stress, 20e6);
  EXPECT_DOUBLE_EQ(own.dem.material.reference_ucs, 47.27e6);
  // The resolved case keeps the key, and reads back to the same stresses.
  const Case again = parse_case(resolved_yaml(own), where);
  EXPECT_DOUBLE_EQ(again.ucs, 40e6);
  EXPECT_DOUBLE_EQ(again.dem.protocol[0].target_axial_stress, 20e6);
  EXPECT_THROW(parse_case("ucs: -4 MPa\n" + body, where), CaseError);
}

TEST(coupling_CaseFiles, CreepSchemeIsOneOfTheRegisteredNames) {
  const std::string body =
      "material: ../../../validation/materials/xu2024_sandstone.yaml\n"
      "protocol:\n  - ramp: {axial_stress: 10 MPa}\n";
  const std::filesystem::path where = testing::data_dir() / "x.yaml";
  EXPECT_EQ(parse_case(body, where).dem.solver.creep_scheme, "fast") << "the default";
  EXPECT_EQ(parse_case("dem: {solver: {creep_scheme: reference}}\n" + body, where).dem.solver.creep_scheme,
            "reference");
  try {
    parse_case("dem: {solver: {creep_scheme: fsat}}\n" + body, where);
    FAIL() << "a misspelt scheme is accepted";
  } catch (const CaseError &e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("x.yaml:1: dem.solver.creep_scheme"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'fast'"), std::string::npos) << m;
  }
}

TEST(coupling_CaseFiles, DefaultMaterialIsTable2WithTheCalibratedKeys) {
  // xu2024_sandstone.yaml is what `rockcreep calibrate validation/calibration/xu2024_sandstone.yaml` wrote:
  // Table 2 (xu2024_sandstone_table2.yaml) in every key the calibration does not set, the calibrated values
  // in the others, and the record of how they were reached.
  auto material_of = [](const std::string &file) {
    return parse_case(
        "material: ../../../validation/materials/" + file + "\nprotocol:\n  - ramp: {axial_stress: 10 MPa}\n",
        testing::data_dir() / "x.yaml");
  };
  const Case table2 = material_of("xu2024_sandstone_table2.yaml");
  const Case calibrated = material_of("xu2024_sandstone.yaml");
  EXPECT_EQ(calibrated.material_name, "xu2024_sandstone");
  const CalibrationSpec spec =
      load_calibration(source_dir() / "validation/calibration/xu2024_sandstone.yaml");
  std::set<std::string> set_by_calibration(spec.creep_free.begin(), spec.creep_free.end());
  for (const auto &p : spec.free) set_by_calibration.insert(p.keys.begin(), p.keys.end());
  for (const auto &[k, v] : spec.start) set_by_calibration.insert(k);
  int same = 0, differ = 0;
  for (const std::string &k : material_number_keys()) {
    if (set_by_calibration.count(k)) {
      differ += material_value(calibrated, k) != material_value(table2, k);
    } else {
      EXPECT_DOUBLE_EQ(material_value(calibrated, k), material_value(table2, k)) << k;
      ++same;
    }
  }
  EXPECT_GT(same, 20);
  EXPECT_GE(differ, 5);
  const std::string text = testing::read_text(source_dir() / "validation/materials/xu2024_sandstone.yaml");
  EXPECT_NE(text.find("calibration:"), std::string::npos);
  EXPECT_NE(text.find("strength_targets_met: true"), std::string::npos);
}

TEST(coupling_CaseFiles, SmallTestCaseIsSmall) {
  const Case c = load_case(testing::data_dir() / "small_ucs.yaml");
  EXPECT_DOUBLE_EQ(c.dem.specimen.diameter, 0.02);
  EXPECT_DOUBLE_EQ(c.dem.specimen.height, 0.04);
  EXPECT_DOUBLE_EQ(c.fem.mesh.diameter, 0.02) << "the FEM mesh follows the specimen";
  EXPECT_EQ(c.dem.specimen.seed, 7u);
}

// ---- Mapping and defaults --------------------------------------------------------------------------------

TEST(coupling_Case, DefaultsAreTheEngineDefaults) {
  const Case c = parse_case(minimal_case(), "some/dir/my_case.yaml");
  EXPECT_EQ(c.name, "tiny");
  EXPECT_EQ(c.engine, Engine::Dem);
  const dem::Config d;
  EXPECT_EQ(c.dem.genesis.target_porosity, d.genesis.target_porosity);
  EXPECT_EQ(c.dem.genesis.max_steps, d.genesis.max_steps);
  EXPECT_EQ(c.dem.solver.local_damping, d.solver.local_damping);
  EXPECT_EQ(c.dem.solver.servo_max_velocity, d.solver.servo_max_velocity);
  EXPECT_EQ(c.dem.material.contact_modulus, d.material.contact_modulus);
  EXPECT_EQ(c.dem.output.snapshot_count, d.output.snapshot_count);
  EXPECT_EQ(c.dem.specimen.resolution_scale, 1.0);
  EXPECT_DOUBLE_EQ(c.dem.material.reference_ucs, 40e6);
  EXPECT_DOUBLE_EQ(c.fem.material.reference_ucs, 40e6);
  const fem::Config f;
  EXPECT_EQ(c.fem.solver.max_timestep, f.solver.max_timestep);
  EXPECT_EQ(c.fem.mesh.refinements, f.mesh.refinements);
  EXPECT_DOUBLE_EQ(c.dem.protocol.at(0).max_axial_strain, 0.02);
}

TEST(coupling_Case, NameDefaultsToTheFileStem) {
  std::string yaml = minimal_case();
  yaml.erase(0, yaml.find('\n') + 1);  // drop "name:"
  EXPECT_EQ(parse_case(yaml, "cases/creep_70.yaml").name, "creep_70");
}

TEST(coupling_Case, EngineSectionsMapOneToOne) {
  const Case c = parse_case(
      minimal_case("engine: both\n"
                   "dem:\n"
                   "  genesis: {target_porosity: 0.4, min_contacts: 4, isotropic_stress: 0.2 MPa}\n"
                   "  solver: {local_damping: 0.5, threads: 3, average_ratio: true,\n"
                   "           fixed_timestep: 1e-7 s, servo_max_velocity: 0.1 m/s}\n"
                   "fem:\n"
                   "  mesh: {refinements: 2, degree: 2, bonded_ends: true}\n"
                   "  solver: {max_timestep: 1 h, max_newton_iterations: 30}\n"
                   "output: {snapshots: 0}\n"),
      "x.yaml");
  EXPECT_EQ(c.engine, Engine::Both);
  EXPECT_DOUBLE_EQ(c.dem.genesis.target_porosity, 0.4);
  EXPECT_EQ(c.dem.genesis.min_contacts, 4);
  EXPECT_DOUBLE_EQ(c.dem.genesis.isotropic_stress, 0.2e6);
  EXPECT_DOUBLE_EQ(c.dem.solver.local_damping, 0.5);
  EXPECT_EQ(c.dem.solver.threads, 3);
  EXPECT_TRUE(c.dem.solver.average_ratio);
  EXPECT_DOUBLE_EQ(c.dem.solver.fixed_timestep, 1e-7);
  EXPECT_DOUBLE_EQ(c.dem.solver.servo_max_velocity, 0.1);
  EXPECT_EQ(c.fem.mesh.refinements, 2);
  EXPECT_EQ(c.fem.mesh.degree, 2);
  EXPECT_TRUE(c.fem.mesh.bonded_ends);
  EXPECT_DOUBLE_EQ(c.fem.solver.max_timestep, 3600);
  EXPECT_EQ(c.fem.solver.max_newton_iterations, 30);
  EXPECT_EQ(c.dem.output.snapshot_count, 0);
}

TEST(coupling_Case, EveryMaterialKeyReachesItsField) {
  const Case c = parse_case(
      "specimen: {diameter: 50 mm}\n"
      "material:\n"
      "  name: m\n  reference_ucs: 50 MPa\n  density: 2.5 g/cm^3\n"
      "  dem: {radius_min: 1.5 mm, radius_ratio: 1.5, contact_modulus: 8 GPa, contact_kratio: 2.5, friction: "
      "0.4,\n"
      "        platen_friction: 0.2, lateral_wall_friction: 0.1, bond_modulus: 7 GPa, bond_kratio: 2.6,\n"
      "        bond_radius_multiplier: 0.9, bond_tensile_strength: 60 MPa, bond_shear_strength: 35 MPa,\n"
      "        bond_tensile_strength_sd: 6 MPa, bond_shear_strength_sd: 3.5 MPa, bond_strength_truncation: "
      "2.5,\n"
      "        bond_friction_angle: 40 deg}\n"
      "  psc: {beta1: 9e-15 m/s, beta2: 19, activation_stress: 11 MPa}\n"
      "  fem: {youngs_modulus: 13 GPa, poisson_ratio: 0.25, stress_law: power, creep_rate: 2e-12 1/s,\n"
      "        stress_sensitivity: 21, creep_exponent: 4, creep_threshold: 21 MPa, pressure_sensitivity: "
      "0.5,\n"
      "        dilatancy: 0.2, primary_modulus: 50 GPa, primary_viscosity: 2e15 Pa s, damage_rate: 2e-7 "
      "1/s,\n"
      "        damage_exponent: 5, damage_power: 3, critical_damage: 0.8, damage_enabled: false,\n"
      "        nonlocal_length: 4 mm}\n"
      "protocol: [{ramp: {axial_strain_rate: 0.05 1/s}}]\n",
      "m.yaml");
  const dem::Material &d = c.dem.material;
  EXPECT_EQ(c.material_name, "m");
  EXPECT_DOUBLE_EQ(d.reference_ucs, 50e6);
  EXPECT_DOUBLE_EQ(d.density, 2500);
  EXPECT_DOUBLE_EQ(d.radius_min, 1.5e-3);
  EXPECT_DOUBLE_EQ(d.radius_ratio, 1.5);
  EXPECT_DOUBLE_EQ(d.contact_modulus, 8e9);
  EXPECT_DOUBLE_EQ(d.contact_kratio, 2.5);
  EXPECT_DOUBLE_EQ(d.friction, 0.4);
  EXPECT_DOUBLE_EQ(d.platen_friction, 0.2);
  EXPECT_DOUBLE_EQ(d.lateral_wall_friction, 0.1);
  EXPECT_DOUBLE_EQ(d.bond_modulus, 7e9);
  EXPECT_DOUBLE_EQ(d.bond_kratio, 2.6);
  EXPECT_DOUBLE_EQ(d.bond_radius_multiplier, 0.9);
  EXPECT_DOUBLE_EQ(d.bond_tensile_strength, 60e6);
  EXPECT_DOUBLE_EQ(d.bond_shear_strength, 35e6);
  EXPECT_DOUBLE_EQ(d.bond_tensile_strength_sd, 6e6);
  EXPECT_DOUBLE_EQ(d.bond_shear_strength_sd, 3.5e6);
  EXPECT_DOUBLE_EQ(d.bond_strength_truncation, 2.5);
  EXPECT_DOUBLE_EQ(d.bond_friction_angle, 40 * 3.14159265358979323846 / 180);
  EXPECT_DOUBLE_EQ(d.psc_beta1, 9e-15);
  EXPECT_DOUBLE_EQ(d.psc_beta2, 19);
  EXPECT_DOUBLE_EQ(d.psc_activation_stress, 11e6);
  const fem::Material &f = c.fem.material;
  EXPECT_DOUBLE_EQ(f.reference_ucs, 50e6);
  EXPECT_DOUBLE_EQ(f.youngs_modulus, 13e9);
  EXPECT_DOUBLE_EQ(f.poisson_ratio, 0.25);
  EXPECT_EQ(f.stress_law, fem::CreepStressLaw::Power);
  EXPECT_DOUBLE_EQ(f.creep_rate, 2e-12);
  EXPECT_DOUBLE_EQ(f.stress_sensitivity, 21);
  EXPECT_DOUBLE_EQ(f.creep_exponent, 4);
  EXPECT_DOUBLE_EQ(f.creep_threshold, 21e6);
  EXPECT_DOUBLE_EQ(f.pressure_sensitivity, 0.5);
  EXPECT_DOUBLE_EQ(f.dilatancy, 0.2);
  EXPECT_DOUBLE_EQ(f.primary_modulus, 50e9);
  EXPECT_DOUBLE_EQ(f.primary_viscosity, 2e15);
  EXPECT_DOUBLE_EQ(f.damage_rate, 2e-7);
  EXPECT_DOUBLE_EQ(f.damage_exponent, 5);
  EXPECT_DOUBLE_EQ(f.damage_power, 3);
  EXPECT_DOUBLE_EQ(f.critical_damage, 0.8);
  EXPECT_FALSE(f.damage_enabled);
  EXPECT_DOUBLE_EQ(f.nonlocal_length, 4e-3);
}

TEST(coupling_Case, ProtocolOfCreepStagesWithUcsFractions) {
  const Case c = parse_case(
      "material: {reference_ucs: 50 MPa}\n"
      "protocol:\n"
      "  - confine: {pressure: 5 MPa}\n"
      "  - ramp: {axial_stress: 0.7 UCS, rate: 0.5 MPa/s}\n"
      "  - hold: {duration: 4 h, name: creep_70}\n"
      "  - unload: {axial_stress: 0.5 UCS}\n"
      "  - hold: {duration: 1 h}\n"
      "  - ramp: {axial_stress: 45 MPa}\n"
      "  - hold: {until: failure, max_duration: 2 d}\n",
      "creep.yaml");
  const auto &p = c.dem.protocol;
  ASSERT_EQ(p.size(), 7u);
  EXPECT_EQ(p[1].kind, dem::StageKind::LoadStress);
  EXPECT_DOUBLE_EQ(p[1].target_axial_stress, 35e6);
  EXPECT_DOUBLE_EQ(p[1].stress_rate, 0.5e6);
  EXPECT_EQ(p[2].kind, dem::StageKind::Hold);
  EXPECT_EQ(p[2].name, "creep_70");
  EXPECT_DOUBLE_EQ(p[2].duration, 14400);
  EXPECT_FALSE(p[2].until_failure);
  EXPECT_DOUBLE_EQ(p[2].target_axial_stress, 35e6) << "a hold keeps the stress of the stage before";
  EXPECT_EQ(p[3].kind, dem::StageKind::Unload);
  EXPECT_DOUBLE_EQ(p[3].target_axial_stress, 25e6);
  EXPECT_DOUBLE_EQ(p[3].stress_rate, 1e6) << "default rate 1 MPa/s";
  EXPECT_DOUBLE_EQ(p[4].target_axial_stress, 25e6);
  EXPECT_TRUE(p[6].until_failure);
  EXPECT_DOUBLE_EQ(p[6].duration, 2 * 86400);
  EXPECT_DOUBLE_EQ(p[6].target_axial_stress, 45e6);
  for (const dem::Stage &s : p) EXPECT_DOUBLE_EQ(s.confining_pressure, 5e6) << s.name;
  EXPECT_EQ(p[0].name, "confine_0");
  EXPECT_EQ(p[5].name, "ramp_5");
  // The FEM sees the same programme.
  ASSERT_EQ(c.fem.protocol.size(), 7u);
  EXPECT_EQ(c.fem.protocol[6].kind, fem::StageKind::Hold);
  EXPECT_TRUE(c.fem.protocol[6].until_failure);
  EXPECT_DOUBLE_EQ(c.fem.protocol[1].target_axial_stress, 35e6);
  EXPECT_DOUBLE_EQ(c.fem.protocol[3].confining_pressure, 5e6);
  EXPECT_EQ(c.notes.at("protocol[1].ramp.axial_stress"), "0.7 UCS");
}

TEST(coupling_Case, HoldUntilFailureWithoutLimitIsUnbounded) {
  const Case c = parse_case(
      "material: {reference_ucs: 50 MPa}\nprotocol:\n  - ramp: {axial_stress: 40 MPa}\n  - hold: {until: "
      "failure}\n",
      "x.yaml");
  EXPECT_TRUE(std::isinf(c.dem.protocol[1].duration));
  EXPECT_TRUE(c.dem.protocol[1].until_failure);
}

TEST(coupling_Case, HoldAfterStrainRampNeedsItsStress) {
  const CaseError e = case_error(minimal_case("  - hold: {duration: 1 h}\n"));
  EXPECT_EQ(e.key(), "protocol[1].hold.axial_stress");
  EXPECT_EQ(e.line(), 6);
  EXPECT_TRUE(contains(e.message(), "strain-controlled")) << e.what();
  // Given explicitly, it is fine.
  EXPECT_NO_THROW(parse_case(minimal_case("  - hold: {duration: 1 h, axial_stress: 0.5 UCS}\n"), "x.yaml"));
}

TEST(coupling_Case, RampIsStrainOrStressControlledNotBoth) {
  const CaseError e = case_error(
      "material: {reference_ucs: 50 MPa}\nprotocol:\n  - ramp: {axial_stress: 40 MPa, axial_strain_rate: 1 "
      "1/s}\n");
  EXPECT_EQ(e.key(), "protocol[0].ramp.axial_strain_rate");
  EXPECT_TRUE(contains(e.message(), "not both"));
}

TEST(coupling_Case, HoldIsDurationOrUntilFailureNotBoth) {
  const CaseError e = case_error(
      "material: {reference_ucs: 50 MPa}\nprotocol:\n  - ramp: {axial_stress: 40 MPa}\n  - hold: {until: "
      "failure, duration: 1 h}\n");
  EXPECT_EQ(e.key(), "protocol[1].hold.duration");
  EXPECT_EQ(case_error("material: {reference_ucs: 50 MPa}\nprotocol:\n  - ramp: {axial_stress: 40 MPa}\n  - "
                       "hold: {until: collapse}\n")
                .key(),
            "protocol[1].hold.until");
}

TEST(coupling_Case, UnloadMustGoDown) {
  const CaseError e = case_error(
      "material: {reference_ucs: 50 MPa}\nprotocol:\n  - ramp: {axial_stress: 20 MPa}\n  - unload: "
      "{axial_stress: 30 MPa}\n");
  EXPECT_EQ(e.key(), "protocol[1].unload.axial_stress");
  EXPECT_TRUE(contains(e.message(), "above the current axial stress"));
}

TEST(coupling_Case, UnknownStageSuggestsTheNearest) {
  const CaseError e = case_error("material: {reference_ucs: 50 MPa}\nprotocol:\n  - hodl: {duration: 1 h}\n");
  EXPECT_EQ(e.key(), "protocol[0].hodl");
  EXPECT_EQ(e.line(), 3);
  EXPECT_TRUE(contains(e.message(), "did you mean 'hold'"));
}

TEST(coupling_Case, StageMustBeAOneKeyMapping) {
  EXPECT_EQ(case_error("material: {reference_ucs: 50 MPa}\nprotocol:\n  - ramp\n").key(), "protocol[0]");
  EXPECT_EQ(case_error("material: {reference_ucs: 50 MPa}\nprotocol: []\n").key(), "protocol");
  EXPECT_EQ(
      case_error("material: {reference_ucs: 50 MPa}\nprotocol:\n  - {confine: {pressure: 1 MPa}, hold: {}}\n")
          .key(),
      "protocol[0]");
}

TEST(coupling_Case, UnknownKeyInsideAStage) {
  const CaseError e = case_error(minimal_case("  - confine: {presure: 5 MPa}\n"));
  EXPECT_EQ(e.key(), "protocol[1].confine.presure");
  EXPECT_TRUE(contains(e.message(), "did you mean 'pressure'"));
}

// ---- One test per class of input error ----------------------------------------------------------------

TEST(coupling_CaseErrors, UnknownKeyMisspeltDiameter) {
  const CaseError e = case_error(
      "name: x\nspecimen:\n  diamter: 50 mm\nmaterial: {reference_ucs: 40 MPa}\n"
      "protocol: [{ramp: {axial_strain_rate: 1 1/s}}]\n",
      "cases/x.yaml");
  EXPECT_EQ(
      std::string(e.what()).rfind("cases/x.yaml:3: specimen.diamter: unknown key 'diamter' (did you mean "
                                  "'diameter'?)",
                                  0),
      0u)
      << e.what();
}

TEST(coupling_CaseErrors, WrongType) {
  const CaseError e = case_error(minimal_case("output: {snapshots: [1, 2]}\n"));
  EXPECT_EQ(e.key(), "output.snapshots");
  EXPECT_EQ(e.line(), 6);
  EXPECT_TRUE(contains(e.message(), "got a list; expected an integer")) << e.what();
  EXPECT_EQ(case_error(minimal_case("specimen: 5\n")).key(), "specimen");
  EXPECT_EQ(case_error(minimal_case("output: {snapshots: many}\n")).key(), "output.snapshots");
}

TEST(coupling_Case, GenesisFloatersGrowByDefaultOrAreDeleted) {
  const Case grow = parse_case(minimal_case(), "x.yaml");
  EXPECT_EQ(grow.dem.genesis.floaters, dem::FloaterTreatment::Grow);
  const Case del =
      parse_case(minimal_case("dem: {genesis: {floaters: delete, floater_max_growth: 1.2}}\n"), "x.yaml");
  EXPECT_EQ(del.dem.genesis.floaters, dem::FloaterTreatment::Delete);
  EXPECT_DOUBLE_EQ(del.dem.genesis.floater_max_growth, 1.2);
  // The resolved case says which, and reads back the same.
  const std::string resolved = resolved_yaml(del);
  EXPECT_TRUE(contains(resolved, "floaters: delete")) << resolved;
  EXPECT_EQ(parse_case(resolved, "x.yaml").dem.genesis.floaters, dem::FloaterTreatment::Delete);
  EXPECT_TRUE(contains(resolved_yaml(grow), "floaters: grow"));
  // A misspelled value names the key and the choices.
  const CaseError e = case_error(minimal_case("dem: {genesis: {floaters: remove}}\n"));
  EXPECT_EQ(e.key(), "dem.genesis.floaters");
  EXPECT_TRUE(contains(e.message(), "grow")) << e.what();
  EXPECT_TRUE(contains(e.message(), "delete")) << e.what();
  EXPECT_EQ(case_error(minimal_case("dem: {genesis: {floater_max_growth: 5}}\n")).key(),
            "dem.genesis.floater_max_growth");
}

TEST(coupling_CaseErrors, MissingRequiredValue) {
  const CaseError no_protocol = case_error("name: x\nmaterial: {reference_ucs: 40 MPa}\n");
  EXPECT_EQ(no_protocol.key(), "protocol");
  EXPECT_TRUE(contains(no_protocol.message(), "required"));
  const CaseError no_ucs =
      case_error("material: {density: 2600 kg/m^3}\nprotocol: [{ramp: {axial_strain_rate: 1 1/s}}]\n");
  EXPECT_EQ(no_ucs.key(), "material.reference_ucs");
  EXPECT_EQ(no_ucs.line(), 1);
  const CaseError no_rate = case_error("material: {reference_ucs: 40 MPa}\nprotocol:\n  - ramp: {}\n");
  EXPECT_EQ(no_rate.key(), "protocol[0].ramp.axial_strain_rate");
  EXPECT_EQ(no_rate.line(), 3);
}

TEST(coupling_CaseErrors, OutOfRange) {
  const CaseError e = case_error(minimal_case("dem: {genesis: {target_porosity: 1.2}}\n"));
  EXPECT_EQ(e.key(), "dem.genesis.target_porosity");
  EXPECT_TRUE(contains(e.message(), "must be in (0.2, 0.8)")) << e.what();
  EXPECT_TRUE(contains(case_error(minimal_case("", "resolution: 1.5")).message(), "in (0, 1]"));
  EXPECT_TRUE(contains(case_error(minimal_case("", "seed: -1")).message(), ">= 0"));
  EXPECT_TRUE(contains(case_error(minimal_case("fem: {mesh: {degree: 3}}\n")).message(), "in [1, 2]"));
}

TEST(coupling_CaseErrors, IntegersTooLargeForTheirFieldAreRefusedNotWrapped) {
  // Each key's field is an int: 2^31 used to become -2^31 and 2^32 + 1 became 1.
  for (const auto &[yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"output: {snapshots: 2147483648}\n", "output.snapshots"},
           {"dem: {genesis: {max_steps: 4294967297}}\n", "dem.genesis.max_steps"},
           {"dem: {solver: {threads: 4294967297}}\n", "dem.solver.threads"},
           {"dem: {solver: {creep_max_equilibrium_steps: 4294967299}}\n",
            "dem.solver.creep_max_equilibrium_steps"},
           {"dem: {solver: {sample_interval: 2147483648}}\n", "dem.solver.sample_interval"}}) {
    const CaseError e = case_error(minimal_case(yaml));
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_TRUE(contains(e.message(), "2147483647")) << e.what();  // the range says what the field holds
  }
  // The largest value the field holds is taken as given.
  EXPECT_EQ(parse_case(minimal_case("output: {snapshots: 2147483647}\n"), "x.yaml").dem.output.snapshot_count,
            2147483647);
  // The seed is 64-bit.
  EXPECT_EQ(parse_case(minimal_case("", "seed: 4294967297"), "x.yaml").dem.specimen.seed, 4294967297ull);
}

TEST(coupling_CaseErrors, ValuesThatOverflowInSiUnitsAreRefused) {
  const CaseError e = case_error(
      "specimen: {diameter: 1e306 km, height: 40 mm}\nmaterial: {reference_ucs: 40 MPa}\nprotocol: [{ramp: "
      "{axial_strain_rate: 1 1/s}}]\n");
  EXPECT_EQ(e.key(), "specimen.diameter");
  EXPECT_TRUE(contains(e.message(), "not a finite number in SI units")) << e.what();
  const CaseError g = case_error(minimal_case("dem: {genesis: {contact_modulus: 1e300 GPa}}\n"));
  EXPECT_EQ(g.key(), "dem.genesis.contact_modulus");
  EXPECT_TRUE(contains(g.message(), "finite")) << g.what();
}

// Bytes that are not UTF-8 text used to pass into names (a summary.json that was not JSON), and a NUL cut
// a value short ("20<NUL> mm" read as 20 mm): each is refused with its line and column.
TEST(coupling_CaseErrors, BytesThatAreNotUtf8TextAreRefusedWithTheirLineAndColumn) {
  const std::string good = minimal_case();  // five lines
  for (const auto &[bad, what] : std::vector<std::pair<std::string, std::string>>{
           {"name: ab\xff\xfe"
            "cd\n",
            "not UTF-8"},
           {"name: a\xc0\xaf\n", "overlong"},
           {"name: a\xed\xa0\x80\n", "not a Unicode character"},  // a UTF-16 surrogate
           {"name: a\xe2\x82\n", "incomplete"},
           {std::string("name: a\0b\n", 10), "NUL"}}) {
    const CaseError e = case_error(good.substr(good.find('\n') + 1) + bad);
    EXPECT_EQ(e.key(), "(bytes)") << e.what();
    EXPECT_EQ(e.line(), 5) << e.what();
    EXPECT_TRUE(contains(e.message(), what)) << e.what();
    EXPECT_TRUE(contains(e.message(), "column ")) << e.what();
  }
  const CaseError nul = case_error([] {
    const char text[] = "specimen: {diameter: 20\0 mm, height: 40 mm}\n";
    return std::string(text, sizeof text - 1);
  }());
  EXPECT_TRUE(contains(nul.message(), "column 24")) << nul.what();
  // UTF-8 text is read as it is.
  EXPECT_EQ(parse_case("name: gr\xc3\xa8s \xcf\x83"
                       "3 \xf0\x9f\xaa\xa8\n" +
                           good.substr(good.find('\n') + 1),
                       "x.yaml")
                .name,
            "gr\xc3\xa8s \xcf\x83"
            "3 \xf0\x9f\xaa\xa8");
}

// A FIFO as the material file used to block `check` for ever; anything but a regular file is refused.
TEST(coupling_CaseErrors, MaterialThatIsNotARegularFileIsRefusedWithoutReadingIt) {
  ScratchDir dir;
  const auto fifo = dir / "material.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  write_text(dir / "case.yaml",
             "specimen: {diameter: 20 mm, height: 40 mm}\nmaterial: material.fifo\n"
             "protocol: [{ramp: {axial_strain_rate: 0.05 1/s}}]\n");
  try {
    load_case(dir / "case.yaml");
    ADD_FAILURE() << "a FIFO was read as a material file";
  } catch (const CaseError &e) {
    EXPECT_EQ(e.key(), "material");
    EXPECT_EQ(e.line(), 2);
    EXPECT_TRUE(contains(e.message(), "not a regular file")) << e.what();
  }
}

TEST(coupling_CaseErrors, WrongUnitAndBareNumber) {
  const CaseError unit = case_error(
      "specimen: {diameter: 10 MPa}\nmaterial: {reference_ucs: 40 MPa}\nprotocol: [{ramp: "
      "{axial_strain_rate: 1 1/s}}]\n");
  EXPECT_EQ(unit.key(), "specimen.diameter");
  EXPECT_TRUE(contains(unit.message(), "m, mm, cm, um, km"));
  const CaseError bare = case_error(
      "specimen: {diameter: 50}\nmaterial: {reference_ucs: 40 MPa}\nprotocol: [{ramp: {axial_strain_rate: 1 "
      "1/s}}]\n");
  EXPECT_TRUE(contains(bare.message(), "needs a unit")) << bare.what();
  // A UCS fraction where only a stress is allowed.
  EXPECT_TRUE(contains(case_error(minimal_case("  - confine: {pressure: 0.2 UCS}\n")).message(), "Pa, kPa"));
}

TEST(coupling_CaseErrors, MalformedYaml) {
  const CaseError e = case_error("name: x\nspecimen: {diameter: 50 mm\nmaterial: x\n");
  EXPECT_EQ(e.key(), "(syntax)");
  EXPECT_GE(e.line(), 2);
  EXPECT_TRUE(contains(e.message(), "malformed YAML"));
  EXPECT_EQ(case_error("", "empty.yaml").key(), "(document)");
}

TEST(coupling_CaseErrors, MissingMaterialFile) {
  ScratchDir dir;
  const CaseError e = case_error(
      "name: x\nmaterial: ../materials/nope.yaml\nprotocol: [{ramp: {axial_strain_rate: 1 1/s}}]\n",
      dir / "cases/x.yaml");
  EXPECT_EQ(e.file(), (dir / "cases/x.yaml").string());
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.key(), "material");
  EXPECT_TRUE(contains(e.message(), "cannot read material file")) << e.what();
  EXPECT_TRUE(contains(e.message(), (dir / "materials/nope.yaml").string())) << e.what();
}

TEST(coupling_CaseErrors, ErrorInsideMaterialFileNamesThatFile) {
  ScratchDir dir;
  write_text(dir / "materials/m.yaml", "reference_ucs: 40 MPa\ndem:\n  friction: -0.3\n");
  const CaseError e =
      case_error("material: ../materials/m.yaml\nprotocol: [{ramp: {axial_strain_rate: 1 1/s}}]\n",
                 dir / "cases/x.yaml");
  EXPECT_EQ(e.file(), (dir / "materials/m.yaml").string());
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "material.dem.friction");
}

// An empty value's node is marked at the token after it: `diameter:` used to name the next line, and an
// empty `protocol:` the document's first key.
TEST(coupling_CaseErrors, EmptyValueNamesItsOwnLine) {
  const CaseError d = case_error(
      "name: x\nspecimen:\n  diameter:\n  height: 40 mm\nmaterial: {reference_ucs: 40 MPa}\nprotocol: "
      "[{ramp: "
      "{axial_strain_rate: 1 1/s}}]\n");
  EXPECT_EQ(d.key(), "specimen.diameter");
  EXPECT_EQ(d.line(), 3) << d.what();
  EXPECT_TRUE(contains(d.message(), "has no value")) << d.what();
  const CaseError p =
      case_error("name: x\nmaterial: {reference_ucs: 40 MPa}\nprotocol:\noutput: {snapshots: 0}\n");
  EXPECT_EQ(p.key(), "protocol");
  EXPECT_EQ(p.line(), 3) << p.what();
  const CaseError m = case_error(
      "name: x\nspecimen: {diameter: 20 mm}\nmaterial:\nprotocol: [{ramp: "
      "{axial_strain_rate: 1 1/s}}]\n");
  EXPECT_EQ(m.key(), "material");
  EXPECT_EQ(m.line(), 3) << m.what();
}

// What an engine refuses is placed at the key that gave it: `radius_min: 30 mm` in a material file used
// to be reported against the case file as "specimen.diameter = 0.02: ..." without a line.
TEST(coupling_CaseErrors, EngineRejectionNamesTheFileLineAndKeyThatGaveIt) {
  ScratchDir dir;
  write_text(dir / "materials/m.yaml", "reference_ucs: 40 MPa\ndem:\n  radius_min: 30 mm\n");
  const Engines engines = Engines::builtin();
  const auto placed = [&](const std::string &yaml) {
    const Case c = parse_case(yaml, dir / "cases/x.yaml");
    try {
      validate_case(c, engines);
    } catch (const CaseError &e) {
      return e;
    }
    ADD_FAILURE() << "no CaseError for:\n" << yaml;
    return CaseError("", 0, "", "");
  };
  const std::string protocol = "protocol: [{ramp: {axial_strain_rate: 1 1/s}}]\n";
  // The diameter is given: its line, and where the radius comes from.
  const CaseError d = placed("specimen:\n  diameter: 20 mm\nmaterial: ../materials/m.yaml\n" + protocol);
  EXPECT_EQ(d.file(), (dir / "cases/x.yaml").string());
  EXPECT_EQ(d.line(), 2);
  EXPECT_EQ(d.key(), "specimen.diameter");
  EXPECT_TRUE(contains(d.message(), "6 x the largest ball radius, 6 x 0.0375 m = 0.225 m")) << d.what();
  EXPECT_TRUE(contains(d.message(),
                       "material.dem.radius_min is given at " + (dir / "materials/m.yaml").string() + ":3"))
      << d.what();
  // The diameter takes its default: the radius's line in the material file.
  const CaseError r = placed("material: ../materials/m.yaml\n" + protocol);
  EXPECT_EQ(r.file(), (dir / "materials/m.yaml").string());
  EXPECT_EQ(r.line(), 3);
  EXPECT_EQ(r.key(), "material.dem.radius_min");
  EXPECT_TRUE(contains(r.message(), "specimen.diameter (default) = 0.05")) << r.what();
  // Balls too small for the ball count, from the material file: placed there too.
  write_text(dir / "materials/fine.yaml", "reference_ucs: 40 MPa\ndem:\n  radius_min: 0.01 mm\n");
  const CaseError f = placed("material: ../materials/fine.yaml\n" + protocol);
  EXPECT_EQ(f.file(), (dir / "materials/fine.yaml").string());
  EXPECT_EQ(f.line(), 3);
  EXPECT_EQ(f.key(), "material.dem.radius_min");
  EXPECT_TRUE(
      contains(f.message(), "specimen.diameter (default) = 0.05: must be a specimen of at most ~5 million"))
      << f.what();
  // A specimen too large for the ball count names its size, unless the resolution alone makes it so.
  const auto sized = [&](const std::string &specimen) {
    return "name: x\nspecimen: {" + specimen + "}\nmaterial: {reference_ucs: 40 MPa}\n" + protocol;
  };
  EXPECT_EQ(placed(sized("diameter: 2 m, height: 4 m, resolution: 0.5")).key(), "specimen.diameter");
  const CaseError res = placed(sized("diameter: 0.2 m, height: 0.4 m, resolution: 0.2"));
  EXPECT_EQ(res.key(), "specimen.resolution") << res.what();
  EXPECT_EQ(res.line(), 2);
}

// The FEM names its own struct's fields and a stage's check names the stage by index: both are mapped to
// the keys a case file writes.
TEST(coupling_CaseErrors, EngineMessagesAreMappedToCaseKeys) {
  Case c = parse_case(minimal_case("  - ramp: {axial_stress: 10 MPa}\n"), "x.yaml");
  const auto key = [&](const std::string &what) { return engine_rejection(c, what).key; };
  EXPECT_EQ(key("fem: fem config: mesh.refinements = 7 is out of range (allowed: [1, 6])"),
            "fem.mesh.refinements");
  EXPECT_EQ(key("fem: fem config: mesh.diameter = 0 is out of range (allowed: > 0 m)"), "specimen.diameter");
  EXPECT_EQ(key("fem: fem config: solver.max_timestep = 1 is out of range"), "fem.solver.max_timestep");
  EXPECT_EQ(key("fem: fem config: material.youngs_modulus = 1 is out of range"),
            "material.fem.youngs_modulus");
  EXPECT_EQ(key("fem: fem config: material.reference_ucs = 0 is out of range"), "material.reference_ucs");
  EXPECT_EQ(key("dem: protocol[1].rate = 0: must be > 0 Pa/s"), "protocol[1].ramp.rate");
  EXPECT_EQ(key("dem: material.dem.radius_ratio = 12: must be in [1, 10]"), "material.dem.radius_ratio");
  EXPECT_EQ(engine_rejection(c, "dem: material.dem.radius_ratio = 12: must be in [1, 10]").rest,
            "12: must be in [1, 10]");
  EXPECT_EQ(engine_rejection(c,
                             "fem: fem config: solver.min_timestep = 10 is out of range (allowed: (0, "
                             "solver.initial_timestep])")
                .rest,
            "10 is out of range (allowed: (0, fem.solver.initial_timestep])");
  // A rejection of a key the case gives is placed at its line.
  c = parse_case(minimal_case("fem: {mesh: {refinements: 2}}\n"), "x.yaml");
  try {
    throw_placed(c, "fem: fem config: mesh.refinements = 2 is out of range (allowed: [1, 1])");
  } catch (const CaseError &e) {
    EXPECT_EQ(e.line(), 6);
    EXPECT_EQ(e.key(), "fem.mesh.refinements");
    EXPECT_EQ(e.message(), "fem: 2 is out of range (allowed: [1, 1])");
  }
}

// A fixed DEM time step above what the material allows used to pass `check` and fail at run time after
// the folder was written; it is refused when the case is checked, with the bound.
TEST(coupling_CaseErrors, FixedTimestepAboveTheCriticalBoundIsRefusedAtCheck) {
  const Case c = parse_case(minimal_case("dem: {solver: {fixed_timestep: 1 s}}\n"), "x.yaml");
  try {
    validate_case(c, Engines::builtin());
    ADD_FAILURE() << "fixed_timestep: 1 s passes";
  } catch (const CaseError &e) {
    EXPECT_EQ(e.key(), "dem.solver.fixed_timestep");
    EXPECT_EQ(e.line(), 6);
    EXPECT_TRUE(contains(e.message(), "below the critical time step")) << e.what();
  }
  // A step under the bound is left to the engine, which checks it against the specimen's own estimate.
  EXPECT_NO_THROW(validate_case(
      parse_case(minimal_case("dem: {solver: {fixed_timestep: 1e-8 s}}\n"), "x.yaml"), Engines::builtin()));
}

// Values finite in SI but physically meaningless used to pass `check` and break the engines at run time
// (PETSc traces, a deal.II assertion): they are refused when the case is read, with the key and the range.
TEST(coupling_CaseErrors, PhysicallyMeaninglessValuesAreRefusedWithTheirRange) {
  for (const auto &[specimen, material, key, range] :
       std::vector<std::tuple<std::string, std::string, std::string, std::string>>{
           {"diameter: 1e-300 mm, height: 40 mm", "", "specimen.diameter", "in [0.001, 100] m"},
           {"diameter: 20 mm, height: 1e300 mm", "", "specimen.height", "in [0.001, 100] m"},
           {"diameter: 20 mm, height: 40 mm", ", fem: {youngs_modulus: 1e-300 GPa}",
            "material.fem.youngs_modulus", "in [1e6, 1e13] Pa"}}) {
    const CaseError e =
        case_error("name: x\nspecimen: {" + specimen + "}\nmaterial: {reference_ucs: 40 MPa" + material +
                   "}\nprotocol: [{hold: {duration: 1 h, axial_stress: 1 MPa}}]\n");
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_EQ(e.line(), key == "material.fem.youngs_modulus" ? 3 : 2) << e.what();
    EXPECT_TRUE(contains(e.message(), "must be " + range)) << e.what();
  }
}

TEST(coupling_CaseErrors, BadPackingNamesTheFileAndRow) {
  ScratchDir dir;
  write_text(dir / "cases/pack.csv", "x_m,y_m,z_m,radius_m\n0,0,0.01,0.002\n0,0,0.02,-0.002\n");
  const CaseError e = case_error(minimal_case("", "packing: pack.csv"), dir / "cases/x.yaml");
  EXPECT_EQ(e.key(), "specimen.packing");
  EXPECT_TRUE(contains(e.message(), (dir / "cases/pack.csv").string() + ":3: radius_m must be > 0"))
      << e.what();
}

TEST(coupling_CaseErrors, DuplicateKey) {
  const CaseError e = case_error(minimal_case("engine: dem\nengine: fem\n"));
  EXPECT_EQ(e.key(), "engine");
  EXPECT_TRUE(contains(e.message(), "duplicate"));
}

TEST(coupling_CaseErrors, BadChoice) {
  const CaseError e = case_error(minimal_case("engine: DEM\n"));
  EXPECT_TRUE(contains(e.message(), "did you mean 'dem'")) << e.what();
  EXPECT_TRUE(contains(e.message(), "one of: dem, fem, both"));
}

// ---- Packing named by the case ---------------------------------------------------------------------------

TEST(coupling_Case, PackingIsReadRelativeToTheCaseFile) {
  ScratchDir dir;
  write_text(dir / "cases/pack.csv", "x_m,y_m,z_m,radius_m\n0,0,0.01,0.002\n0.001,0,0.02,0.0025\n");
  const Case c = parse_case(minimal_case("", "packing: pack.csv"), dir / "cases/x.yaml");
  ASSERT_TRUE(c.dem.specimen.packing);
  ASSERT_EQ(c.dem.specimen.packing->radii.size(), 2u);
  EXPECT_DOUBLE_EQ(c.dem.specimen.packing->radii[1], 0.0025);
  EXPECT_DOUBLE_EQ(c.dem.specimen.packing->centers[1].x, 0.001);
  EXPECT_EQ(c.packing_file, dir / "cases/pack.csv");
}

// The YAML without "  # ..." comments (the resolved file notes where values came from).
std::string without_comments(const std::string &yaml) {
  std::istringstream in(yaml);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    const auto hash = line.find("  #");
    out += (hash == std::string::npos ? line : line.substr(0, hash)) + "\n";
  }
  return out;
}

// ---- The resolved case
// -------------------------------------------------------------------------------------

TEST(coupling_ResolvedCase, ReadsBackToTheSameConfiguration) {
  ScratchDir dir;
  const Case a = parse_case(
      "material: ../../../validation/materials/xu2024_sandstone_table2.yaml\n"
      "engine: both\n"
      "protocol:\n"
      "  - confine: {pressure: 5 MPa}\n"
      "  - ramp: {axial_stress: 0.7 UCS}\n"
      "  - hold: {until: failure, max_duration: 1 d}\n"
      "dem: {solver: {threads: 2}}\n",
      source_dir() / "tests/coupling/data/creep.yaml");
  const std::string text = resolved_yaml(a);
  EXPECT_TRUE(contains(text, "axial_stress: 33089000 Pa  # 0.7 UCS") || contains(text, "# 0.7 UCS")) << text;
  EXPECT_TRUE(contains(text, "diameter: 0.05 m"));
  EXPECT_TRUE(contains(text, "beta1: 8e-15 m/s"));
  write_text(dir / "case.yaml", text);
  const Case b = load_case(dir / "case.yaml");
  EXPECT_EQ(without_comments(resolved_yaml(b)), without_comments(text)) << "resolving is idempotent";
  EXPECT_EQ(b.engine, Engine::Both);
  EXPECT_EQ(b.dem.solver.threads, 2);
  EXPECT_EQ(b.material_name, "xu2024_sandstone_table2");
  ASSERT_EQ(b.dem.protocol.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(b.dem.protocol[i].kind, a.dem.protocol[i].kind);
    EXPECT_EQ(b.dem.protocol[i].target_axial_stress, a.dem.protocol[i].target_axial_stress);
    EXPECT_EQ(b.dem.protocol[i].confining_pressure, a.dem.protocol[i].confining_pressure);
    EXPECT_EQ(b.dem.protocol[i].duration, a.dem.protocol[i].duration);
    EXPECT_EQ(b.dem.protocol[i].until_failure, a.dem.protocol[i].until_failure);
    EXPECT_EQ(b.fem.protocol[i].stress_rate, a.fem.protocol[i].stress_rate);
  }
  EXPECT_EQ(b.dem.material.psc_beta1, a.dem.material.psc_beta1);
  EXPECT_EQ(b.fem.material.primary_viscosity, a.fem.material.primary_viscosity);
}

TEST(coupling_ResolvedCase, PackingPathIsAbsolute) {
  ScratchDir dir;
  write_text(dir / "cases/pack.csv", "x_m,y_m,z_m,radius_m\n0,0,0.01,0.002\n");
  const Case a = parse_case(minimal_case("", "packing: pack.csv"), dir / "cases/x.yaml");
  write_text(dir / "elsewhere/case.yaml", resolved_yaml(a));
  const Case b = load_case(dir / "elsewhere/case.yaml");
  ASSERT_TRUE(b.dem.specimen.packing);
  EXPECT_EQ(b.packing_file, a.packing_file);
}

TEST(coupling_CaseKeys, DocumentEveryKeyOnce) {
  std::ostringstream os;
  print_case_keys(os);
  const std::string doc = os.str();
  for (const char *key :
       {"`specimen.diameter`", "`dem.solver.servo_gain`", "`fem.mesh.refinements`", "`material.psc.beta1`",
        "`material.fem.stress_law`", "`confine.pressure`", "`ramp.axial_strain_rate`", "`ramp.axial_stress`",
        "`hold.until`", "`unload.rate`", "`output.snapshots`"}) {
    EXPECT_TRUE(contains(doc, key)) << key;
  }
  EXPECT_EQ(doc.find("`specimen.diameter`"), doc.rfind("`specimen.diameter`"));
  EXPECT_TRUE(contains(doc, "| 0.05 m |")) << "engine defaults are shown";
}

// Guards against drift: every field the engines' configuration structs declare (now or after an engine
// adds one) is reachable from a case key, or is listed here as filled by the coupling itself.
// Each number key's range is declared once, in its table line: the parser checks it and `case-keys`
// prints it. It must be the range the engines accept: a value just outside is refused when the case is
// read (naming the key and the range), a value just inside is read and passes the engines' validation
// (dem::validate, and fem::validate where the FEM is built). Keys whose engine bound depends on other keys
// are read just inside their range but not validated alone; `coupled` says what they depend on.
TEST(coupling_CaseKeys, DocumentedRangesAreTheRangesTheEnginesAccept) {
  const std::map<std::string, std::string> coupled = {
      {"specimen.diameter", "at least 6 largest ball radii, at most ~5 million balls"},
      {"specimen.height", "at least 6 largest ball radii"},
      {"specimen.resolution", "at most ~5 million balls"},
      {"material.dem.radius_min", "at most ~5 million balls"},
      {"material.dem.radius_ratio", "6 largest ball radii within the specimen's diameter"},
      {"fem.solver.initial_timestep", "within [min_timestep, max_timestep]"},
      {"fem.solver.max_timestep", "at least initial_timestep"},
  };
  const std::string base =
      "name: drift\n"
      "specimen: {diameter: 50 mm, height: 100 mm}\n"
      "material: {reference_ucs: 40 MPa}\n"
      "protocol:\n"
      "  - confine: {pressure: 1 MPa}\n"
      "  - ramp: {axial_strain_rate: 0.05 1/s}\n"
      "  - ramp: {axial_stress: 20 MPa}\n"
      "  - hold: {duration: 1 h}\n"
      "  - unload: {axial_stress: 0 MPa}\n"
      "  - hold: {until: failure, max_duration: 1 d}\n";
  const std::map<StageType, std::pair<std::size_t, const char *>> stage_at = {
      {StageType::Confine, {0, "confine"}}, {StageType::RampStrain, {1, "ramp"}},
      {StageType::RampStress, {2, "ramp"}}, {StageType::HoldDuration, {3, "hold"}},
      {StageType::Unload, {4, "unload"}},   {StageType::HoldUntilFailure, {5, "hold"}}};
  const Engines engines = Engines::builtin();
  ASSERT_TRUE(engines.dem_validate);
  const auto text_of = [](const NumberKey &k, double x) {
    const char *unit =
        si_unit(k.spec->dimension == Dimension::StressOrUcs ? Dimension::Stress : k.spec->dimension);
    return format_number(x) + (*unit ? std::string(" ") + unit : std::string());
  };
  const auto with = [&](const NumberKey &k, const std::string &value) {
    YAML::Node root = YAML::Load(base);
    if (k.stage) {
      const auto &at = stage_at.at(*k.stage);
      root["protocol"][at.first][at.second][k.spec->path] = value;
    } else {
      YAML::Node node = root;
      std::string rest = k.path;
      for (std::size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1))
        node.reset(node[rest.substr(0, dot)]);
      node[rest] = value;
    }
    return root;
  };
  int bounds = 0;
  for (const NumberKey &k : number_keys()) {
    const Range &r = k.spec->range;
    const bool integer = k.spec->kind == ValueKind::Integer;
    for (const bool lower : {true, false}) {
      const double b = lower ? r.lo : r.hi;
      if (!std::isfinite(b)) continue;
      const bool open = lower ? r.lo_open : r.hi_open;
      const double step = integer ? 1 : (b == 0 ? 1e-9 : std::abs(b) * 1e-9);
      const double sign = lower ? -1 : 1;
      const double outside = open ? b : b + sign * step, inside = open ? b - sign * step : b;
      const std::string where = k.path + (lower ? " (lower bound)" : " (upper bound)");
      ++bounds;
      try {
        parse_case_node(with(k, text_of(k, outside)), "drift.yaml");
        ADD_FAILURE() << where << ": " << text_of(k, outside) << " is read";
      } catch (const CaseError &e) {
        EXPECT_TRUE(e.key() == k.path || contains(e.key(), "." + k.path)) << where << ": " << e.what();
        EXPECT_TRUE(contains(e.message(), r.describe(k.spec->dimension))) << where << ": " << e.what();
      }
      Case c;
      try {
        c = parse_case_node(with(k, text_of(k, inside)), "drift.yaml");
      } catch (const CaseError &e) {
        ADD_FAILURE() << where << ": " << text_of(k, inside) << " is refused: " << e.what();
        continue;
      }
      if (coupled.count(k.path)) continue;
      try {
        engines.dem_validate(c.dem);
        if (engines.fem_validate) engines.fem_validate(c.fem);
      } catch (const EngineConfigError &e) {
        ADD_FAILURE() << where << ": " << text_of(k, inside)
                      << " is read, but the engine refuses it: " << e.what();
      }
    }
  }
  EXPECT_GT(bounds, 60);
}

TEST(coupling_CaseKeys, EveryEngineFieldHasAKey) {
  std::ostringstream os;
  print_case_keys(os);
  const std::string doc = os.str();
  // Fields whose key does not follow "<section>.<field>".
  const std::map<std::string, std::string> renamed = {
      {"dem::Material::density", "material.density"},
      {"dem::Material::reference_ucs", "material.reference_ucs"},
      {"dem::Material::psc_beta1", "material.psc.beta1"},
      {"dem::Material::psc_beta2", "material.psc.beta2"},
      {"dem::Material::psc_activation_stress", "material.psc.activation_stress"},
      {"dem::Specimen::resolution_scale", "specimen.resolution"},
      {"dem::Output::snapshot_count", "output.snapshots"},
      {"fem::Material::reference_ucs", "material.reference_ucs"},
      {"fem::Mesh::diameter", "specimen.diameter"},
      {"fem::Mesh::height", "specimen.height"},
      {"protocol::Stage::confining_pressure", "confine.pressure"},
      {"protocol::Stage::axial_strain_rate", "ramp.axial_strain_rate"},
      {"protocol::Stage::target_axial_stress", "ramp.axial_stress"},
      {"protocol::Stage::stress_rate", "ramp.rate"},
      {"protocol::Stage::duration", "hold.duration"},
      {"protocol::Stage::until_failure", "hold.until"},
      {"protocol::Stage::post_peak_fraction", "ramp.post_peak_fraction"},
      {"protocol::Stage::max_axial_strain", "ramp.max_axial_strain"},
      {"protocol::Stage::name", "ramp.name"},
  };
  // The lab specimen is a cylinder (a pillar case sets the section's shape).
  const std::set<std::string> set_by_coupling = {"protocol::Stage::kind", "fem::Mesh::shape",
                                                 "fem::Mesh::lateral_subdivisions"};
  struct Source {
    std::string ns, header, name, section;
  };
  const std::vector<Source> sources = {
      {"dem", "dem/config.h", "Material", "material.dem"}, {"dem", "dem/config.h", "Specimen", "specimen"},
      {"dem", "dem/config.h", "Genesis", "dem.genesis"},   {"dem", "dem/config.h", "Solver", "dem.solver"},
      {"dem", "dem/config.h", "Output", "output"},         {"protocol", "protocol/stage.h", "Stage", ""},
      {"fem", "fem/config.h", "Material", "material.fem"}, {"fem", "fem/config.h", "Mesh", "fem.mesh"},
      {"fem", "fem/config.h", "Solver", "fem.solver"},
  };
  int checked = 0;
  for (const Source &src : sources) {
    for (const std::string &f : testing::struct_fields(src.header, src.name)) {
      const std::string id = src.ns + "::" + src.name + "::" + f;
      if (set_by_coupling.count(id)) continue;
      std::string key;
      if (renamed.count(id)) {
        key = renamed.at(id);
      } else {
        key = src.section + "." + f;
      }
      EXPECT_NE(doc.find("`" + key + "`"), std::string::npos)
          << id << " has no case key (expected `" << key << "`)";
      ++checked;
    }
  }
  EXPECT_GT(checked, 70);
}

}  // namespace
}  // namespace rockcreep::coupling
