// `rockcreep calibrate`: the calibration file, the optimiser on a small specimen, the material file.
#include <gtest/gtest.h>

#include <cmath>

#include "coupling/calibrate.h"
#include "coupling/case.h"
#include "test_util.h"

using namespace rockcreep::coupling;
using namespace rockcreep::coupling::testing;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180;

std::string small_calibration(const std::string &extra) {
  return "name: small_cal\n"
         "base_case: " +
         (data_dir() / "small_ucs.yaml").string() +
         "\n"
         "seeds: [7]\n" +
         extra;
}

CaseError calibration_error(const ScratchDir &dir, const std::string &text) {
  write_text(dir / "cal.yaml", text);
  try {
    load_calibration(dir / "cal.yaml");
  } catch (const CaseError &e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return CaseError("", 0, "", "");
}
}  // namespace

TEST(coupling_Calibration, FileIsReadWithDefaultsStartValuesAndTiedGroups) {
  ScratchDir dir;
  write_text(dir / "cal.yaml",
             small_calibration("free: [[dem.contact_modulus, dem.bond_modulus], dem.bond_friction_angle]\n"
                               "start: {dem.bond_friction_angle: 30 deg, dem.contact_kratio: 3}\n"
                               "targets: {triaxial: [{confining: 10 MPa, peak: 100 MPa}]}\n"
                               "creep: {levels: [0.8, 0.9], axial_rates: [1e-8 1/s, 1e-7 1/s]}\n"));
  const CalibrationSpec s = load_calibration(dir / "cal.yaml");
  EXPECT_EQ(s.name, "small_cal");
  ASSERT_EQ(s.free.size(), 2u);
  EXPECT_EQ(s.free[0].keys, (std::vector<std::string>{"dem.contact_modulus", "dem.bond_modulus"}));
  EXPECT_FALSE(s.free[0].additive);
  EXPECT_TRUE(s.free[1].additive);  // an angle moves in radians, not by factors
  EXPECT_DOUBLE_EQ(s.base.dem.material.bond_friction_angle, 30 * kDeg);
  EXPECT_DOUBLE_EQ(s.base.dem.material.contact_kratio, 3);
  EXPECT_DOUBLE_EQ(s.ucs, 47.27e6);  // the lab default
  // The friction-angle target from the UCS target and the lab peak: sigma1 = 47.27 + k 10 MPa through
  // (10, 100): k = 5.273, phi = asin((k - 1)/(k + 1)).
  const double k = (100 - 47.27) / 10.0;
  EXPECT_NEAR(s.friction_angle, std::asin((k - 1) / (k + 1)), 1e-9);
  EXPECT_EQ(s.confinements, (std::vector<double>{5e6, 10e6}));
  EXPECT_EQ(s.creep_seeds, (std::vector<std::uint64_t>{7}));
  EXPECT_EQ(s.creep_free, (std::vector<std::string>{"psc.beta1", "psc.beta2"}));
}

TEST(coupling_Calibration, BadFilesNameTheKey) {
  ScratchDir dir;
  const CaseError a = calibration_error(dir, small_calibration("free: [dem.bond_moduls]\n"));
  EXPECT_EQ(a.key(), "free[0]");
  EXPECT_NE(std::string(a.what()).find("did you mean 'dem.bond_modulus'"), std::string::npos) << a.what();
  EXPECT_EQ(calibration_error(dir, small_calibration("free: [fem.youngs_modulus]\n")).key(), "free[0]");
  EXPECT_EQ(calibration_error(dir, small_calibration("free: [[dem.bond_modulus, dem.bond_friction_angle]]\n"))
                .key(),
            "free[0]");
  EXPECT_EQ(calibration_error(dir, small_calibration("free: [dem.bond_modulus, dem.bond_modulus]\n")).key(),
            "free[1]");
  EXPECT_EQ(
      calibration_error(dir, small_calibration("free: [dem.bond_modulus]\ntargets: {poisson_ratio: 0.7}\n"))
          .key(),
      "targets.poisson_ratio");
  EXPECT_EQ(
      calibration_error(dir, small_calibration("free: [dem.bond_modulus]\nstart: {dem.bond_kratio: -1}\n"))
          .key(),
      "start.dem.bond_kratio");
  EXPECT_EQ(calibration_error(dir, "seeds: [1]\nfree: [dem.bond_modulus]\n").key(), "base_case");
  EXPECT_EQ(calibration_error(dir, small_calibration("")).key(), "free");  // nothing to calibrate
  EXPECT_EQ(calibration_error(dir, small_calibration("free: [psc.beta2]\ncreep: {levels: [0.8]}\n")).key(),
            "creep.axial_rates");
  EXPECT_EQ(calibration_error(dir, small_calibration("free: [dem.bond_modulus]\nseeds: [1, 1]\n")).key(),
            "seeds");
  const std::string creep = "creep: {levels: [0.8], axial_rates: [3e-8 1/s], ";
  EXPECT_EQ(calibration_error(dir, small_calibration(creep + "check_levels: [0.5, 1.2]}\n")).key(),
            "creep.check_levels");
  EXPECT_EQ(calibration_error(dir, small_calibration("creep: {check_levels: [0.5]}\n")).key(),
            "creep.check_levels");
}

// The whole pipeline on a small specimen: the moduli move towards the E target, the material file holds
// the values evaluated and the record, and the confirmation with fresh genesis builds the same specimens
// as the evaluations did (same E as the evaluation of the best point).
TEST(coupling_Calibration, SmallSpecimenPipelineWritesTheEvaluatedMaterial) {
  ScratchDir dir;
  write_text(dir / "cal.yaml", small_calibration("free: [[dem.contact_modulus, dem.bond_modulus]]\n"
                                                 "targets: {youngs_modulus: 8 GPa}\n"
                                                 "confinements: [5 MPa]\n"
                                                 "optimizer: {max_evaluations: 2, jobs: 2}\n"));
  const CalibrationSpec spec = load_calibration(dir / "cal.yaml");
  CalibrateOptions opts;
  opts.out = dir / "material.yaml";
  std::vector<std::string> lines;
  opts.log = [&](const std::string &m) { lines.push_back(m); };
  const CalibrationResult r = calibrate(spec, opts);
  EXPECT_EQ(r.evaluations, 2);  // the start and one forward difference
  std::vector<double> e;        // E of each evaluation, from the log
  for (const auto &l : lines)
    if (l.find("calibrate:   UCS") != std::string::npos)
      e.push_back(std::stod(l.substr(l.find(", E ") + 4)) * 1e9);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_LT(e[0], 8e9);   // Table 2's moduli give a softer specimen than the target ...
  EXPECT_GT(e[1], e[0]);  // ... and 10% stiffer ones a stiffer one: the step went the right way
  const double best = std::fabs(e[1] - 8e9) < std::fabs(e[0] - 8e9) ? e[1] : e[0];
  EXPECT_NEAR(r.strength.youngs_modulus, best, 0.005 * best);  // log lines carry 3-4 digits
  EXPECT_DOUBLE_EQ(r.values.at("dem.contact_modulus"), r.values.at("dem.bond_modulus"));
  // The material file reads back as a material with the calibrated moduli and the record.
  const std::string text = read_text(dir / "material.yaml");
  EXPECT_NE(text.find("calibration:"), std::string::npos);
  EXPECT_NE(text.find("strength_targets_met: false"), std::string::npos);
  write_text(dir / "case.yaml",
             "specimen: {diameter: 20 mm, height: 40 mm}\nmaterial: material.yaml\n"
             "protocol: [{ramp: {axial_strain_rate: 0.5 1/s}}]\n");
  const Case c = load_case(dir / "case.yaml");
  EXPECT_DOUBLE_EQ(c.dem.material.contact_modulus, r.values.at("dem.contact_modulus"));
  EXPECT_EQ(c.material_name, "small_cal");
}

// Two seeds: phase 1 fits the first seed alone (the start and one forward difference here), phase 2
// evaluates every seed from phase 1's best point, with phase 1's Jacobian.
TEST(coupling_Calibration, SmallSpecimenTwoPhasesStartOnTheFirstSeed) {
  ScratchDir dir;
  write_text(dir / "cal.yaml", "name: small_cal\nbase_case: " + (data_dir() / "small_ucs.yaml").string() +
                                   "\nseeds: [7, 8]\nfree: [[dem.contact_modulus, dem.bond_modulus]]\n"
                                   "targets: {youngs_modulus: 8 GPa}\nconfinements: [5 MPa]\n"
                                   "optimizer: {max_evaluations: 1, coarse_max_evaluations: 2, jobs: 2}\n");
  const CalibrationSpec spec = load_calibration(dir / "cal.yaml");
  EXPECT_EQ(spec.coarse_seeds, 1);
  CalibrateOptions opts;
  opts.out = dir / "material.yaml";
  std::vector<std::string> lines;
  opts.log = [&](const std::string &m) { lines.push_back(m); };
  const CalibrationResult r = calibrate(spec, opts);
  EXPECT_EQ(r.coarse_evaluations, 2);
  EXPECT_EQ(r.evaluations, 1);
  std::vector<std::string> coarse, fine;  // parameter lines of each phase
  bool carried = false;
  for (const auto &l : lines) {
    if (l.find("calibrate: coarse evaluation") != std::string::npos)
      coarse.push_back(l.substr(l.find("): ") + 3));
    if (l.find("calibrate: evaluation") != std::string::npos) fine.push_back(l.substr(l.find(": ", 12) + 2));
    carried = carried || l.find("Jacobian carried over") != std::string::npos;
  }
  ASSERT_EQ(coarse.size(), 2u);
  ASSERT_EQ(fine.size(), 1u);
  EXPECT_NE(coarse[0], coarse[1]);  // the forward difference moved the moduli
  // Phase 2 starts where phase 1's best evaluation was (same moduli, to the log's digits).
  const auto params = [](const std::string &l) { return l.substr(0, l.find(" [")); };
  EXPECT_TRUE(params(fine[0]) == params(coarse[0]) || params(fine[0]) == params(coarse[1])) << fine[0];
  EXPECT_TRUE(carried);
  EXPECT_NE(read_text(dir / "material.yaml").find("coarse_evaluations: 2"), std::string::npos);
}

TEST(coupling_Calibration, CommandLineRefusesBadInputWithExitTwoAndWritesNothing) {
  ScratchDir dir;
  write_text(dir / "cal.yaml", small_calibration("free: [dem.bond_modulus]\n"));
  write_text(dir / "exists.yaml", "name: x\n");
  const auto exe = quoted(rockcreep_exe());
  auto r =
      run_command(exe + " calibrate " + quoted(dir / "cal.yaml") + " --out " + quoted(dir / "exists.yaml"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  r = run_command(exe + " calibrate " + quoted(dir / "cal.yaml"));
  EXPECT_EQ(r.status, 2) << r.output;
  write_text(dir / "bad.yaml", small_calibration("free: [dem.bond_modulus]\nconfinements: [-5 MPa]\n"));
  r = run_command(exe + " calibrate " + quoted(dir / "bad.yaml") + " --out " + quoted(dir / "m.yaml"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("confinements"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "m.yaml"));
  r = run_command(exe + " calibrate --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("usage: rockcreep calibrate"), std::string::npos);
}
