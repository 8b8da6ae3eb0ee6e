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
  const std::string free = "free: [dem.bond_modulus]\n";
  EXPECT_EQ(
      calibration_error(dir, small_calibration(free + "optimizer: {small_specimen: {diameter: 10 mm}}\n"))
          .key(),
      "optimizer.small_specimen");
  const CaseError big = calibration_error(
      dir, small_calibration(free + "optimizer: {small_specimen: {diameter: 30 mm, height: 40 mm}}\n"));
  EXPECT_EQ(big.key(), "optimizer.small_specimen");
  EXPECT_NE(std::string(big.what()).find("20 x 40 mm"), std::string::npos) << big.what();
  EXPECT_EQ(
      calibration_error(dir, small_calibration(free + "optimizer: {small_specimen: {diameter: -1 mm}}\n"))
          .key(),
      "optimizer.small_specimen.diameter");
  EXPECT_EQ(calibration_error(dir, small_calibration(free + "optimizer: {small_design: 4}\n")).key(),
            "optimizer.small_design");
  EXPECT_EQ(
      calibration_error(dir, small_calibration(free + "optimizer: {small_specimen: {diameter: 16 mm, height: "
                                                      "32 mm}, small_design: 30}\n"))
          .key(),
      "optimizer.small_design");
}

// `fit` chooses the targets the residuals hold; `triaxial_peaks` makes each lab peak a target and adds its
// confinement to the runs; a friction angle with no triaxial runs, a fitted target the file does not give
// and an unknown target are refused.
TEST(coupling_Calibration, FitChoosesTheTargets) {
  ScratchDir dir;
  write_text(dir / "cal.yaml",
             small_calibration("free: [dem.bond_tensile_strength]\nfit: [ucs]\nconfinements: []\n"));
  CalibrationSpec s = load_calibration(dir / "cal.yaml");
  EXPECT_TRUE(s.fit_ucs);
  EXPECT_FALSE(s.fit_youngs_modulus || s.fit_poisson_ratio || s.fit_friction_angle || s.fit_triaxial_peaks);
  EXPECT_TRUE(s.confinements.empty());
  write_text(dir / "cal.yaml",
             small_calibration("free: [dem.bond_tensile_strength]\nfit: [triaxial_peaks]\nconfinements: []\n"
                               "targets: {triaxial: [{confining: 10 MPa, peak: 126 MPa}, "
                               "{confining: 12 MPa, peak: 131 MPa}]}\n"
                               "tolerances: {triaxial_peak: 0.04}\n"));
  s = load_calibration(dir / "cal.yaml");
  EXPECT_TRUE(s.fit_triaxial_peaks);
  EXPECT_FALSE(s.fit_ucs);
  EXPECT_EQ(s.confinements, (std::vector<double>{10e6, 12e6}));
  EXPECT_DOUBLE_EQ(s.tol_triaxial_peak, 0.04);
  const auto key = [&](const std::string &extra) {
    return calibration_error(dir, small_calibration("free: [dem.bond_tensile_strength]\n" + extra)).key();
  };
  EXPECT_EQ(key("fit: [ucs, friction]\n"), "fit[1]");
  EXPECT_EQ(key("fit: [ucs, ucs]\n"), "fit[1]");
  EXPECT_EQ(key("fit: []\n"), "fit");
  EXPECT_EQ(key("confinements: []\n"), "confinements");  // the friction angle is fitted by default
  EXPECT_EQ(key("fit: [triaxial_peaks]\n"), "fit");
  EXPECT_EQ(key("fit: [tensile_crack_share]\n"), "fit");
  EXPECT_EQ(key("fit: [triaxial_peaks]\ntargets: {triaxial: [{confining: 0 MPa, peak: 50 MPa}]}\n"),
            "targets.triaxial");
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
  EXPECT_EQ(r.evaluations, 2);    // the start and one forward difference
  std::vector<double> e, misfit;  // E and |r| of each evaluation, from the log
  for (const auto &l : lines)
    if (l.find("calibrate:   UCS") != std::string::npos) {
      e.push_back(std::stod(l.substr(l.find(", E ") + 4)) * 1e9);
      misfit.push_back(std::stod(l.substr(l.find("|r| ") + 4)));
    }
  ASSERT_EQ(e.size(), 2u);
  EXPECT_LT(e[0], 8e9);   // Table 2's moduli give a softer specimen than the target ...
  EXPECT_GT(e[1], e[0]);  // ... and 10% stiffer ones a stiffer one: the step went the right way
  // The result is the evaluation with the smaller misfit over every target (the default UCS, nu and
  // friction angle targets count beside E's).
  const double best = misfit[1] < misfit[0] ? e[1] : e[0];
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

// Phase 0 on smaller specimens (here 16 x 32 mm, against the base case's 20 x 40 mm): the start and one
// forward difference on every seed there, then phase 1 on the base case's specimen from phase 0's best
// point, with phase 0's Jacobian (no forward differences on the base case's specimen).
TEST(coupling_Calibration, SmallSpecimenPhaseZeroHandsItsBestPointAndJacobianOn) {
  ScratchDir dir;
  write_text(dir / "cal.yaml", "name: small_cal\nbase_case: " + (data_dir() / "small_ucs.yaml").string() +
                                   "\nseeds: [7, 8]\nfree: [[dem.contact_modulus, dem.bond_modulus]]\n"
                                   "targets: {youngs_modulus: 8 GPa}\nconfinements: [5 MPa]\n"
                                   "optimizer: {small_specimen: {diameter: 16 mm, height: 32 mm}, "
                                   "small_max_evaluations: 2, coarse_max_evaluations: 1, max_evaluations: 1, "
                                   "jobs: 2}\n");
  const CalibrationSpec spec = load_calibration(dir / "cal.yaml");
  EXPECT_DOUBLE_EQ(spec.small_diameter, 0.016);
  EXPECT_DOUBLE_EQ(spec.small_height, 0.032);
  CalibrateOptions opts;
  opts.out = dir / "material.yaml";
  std::vector<std::string> lines;
  opts.log = [&](const std::string &m) { lines.push_back(m); };
  const CalibrationResult r = calibrate(spec, opts);
  EXPECT_EQ(r.small_evaluations, 2);
  EXPECT_EQ(r.coarse_evaluations, 1);
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_EQ(r.jacobian_evaluations, 0);  // the Jacobian came from phase 0
  std::vector<std::string> small, coarse;
  std::vector<double> small_e, small_misfit, coarse_e;
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    const std::string &l = lines[i], &next = lines[i + 1];
    const auto e_of_next = [&]() { return std::stod(next.substr(next.find(", E ") + 4)) * 1e9; };
    if (l.find("calibrate: small evaluation") != std::string::npos)
      small.push_back(l), small_e.push_back(e_of_next()),
          small_misfit.push_back(std::stod(next.substr(next.find("|r| ") + 4)));
    if (l.find("calibrate: coarse evaluation") != std::string::npos)
      coarse.push_back(l), coarse_e.push_back(e_of_next());
  }
  ASSERT_EQ(small.size(), 2u);
  ASSERT_EQ(coarse.size(), 1u);
  EXPECT_GT(small_e[1], small_e[0]);  // 10% stiffer moduli: a stiffer small specimen
  // Phase 1 starts at phase 0's best point, the smaller misfit over every target (same moduli to the
  // log's digits) ...
  const auto params = [](const std::string &l) { return l.substr(l.find("contact_modulus"), 40); };
  const std::size_t best = small_misfit[1] < small_misfit[0] ? 1 : 0;
  EXPECT_EQ(params(coarse[0]), params(small[best])) << coarse[0] << " / " << small[best];
  // ... on the other specimens: its E is not phase 0's at the same point.
  EXPECT_NE(coarse_e[0], small_e[best]);
  ASSERT_TRUE(r.small_strength.has_value());
  EXPECT_NEAR(r.small_strength->youngs_modulus, small_e[best], 0.005 * small_e[best]);
  const std::string text = read_text(dir / "material.yaml");
  EXPECT_NE(text.find("small_specimens:"), std::string::npos);
  EXPECT_NE(text.find("specimen: 16 x 32 mm"), std::string::npos);
}

// Phase 0's design: the start and two Latin-hypercube points (moduli within a factor e of the start),
// then the optimiser from the best of the three, whose first evaluation is not run again.
TEST(coupling_Calibration, SmallSpecimenPhaseZeroDesignSpreadsPointsAboutTheStartAndGoesOnFromTheBest) {
  ScratchDir dir;
  write_text(dir / "cal.yaml",
             "name: small_cal\nbase_case: " + (data_dir() / "small_ucs.yaml").string() +
                 "\nseeds: [7]\nfree: [[dem.contact_modulus, dem.bond_modulus]]\n"
                 "targets: {youngs_modulus: 8 GPa}\nconfinements: [5 MPa]\n"
                 "optimizer: {small_specimen: {diameter: 16 mm, height: 32 mm}, "
                 "small_design: 2, small_max_evaluations: 4, max_evaluations: 1, jobs: 2}\n");
  const CalibrationSpec spec = load_calibration(dir / "cal.yaml");
  EXPECT_EQ(spec.small_design, 2);
  CalibrateOptions opts;
  opts.out = dir / "material.yaml";
  std::vector<std::string> lines;
  opts.log = [&](const std::string &m) { lines.push_back(m); };
  const CalibrationResult r = calibrate(spec, opts);
  EXPECT_EQ(r.small_evaluations, 4);  // the start, 2 design points, then one more of the optimiser
  std::vector<double> moduli;
  for (const auto &l : lines)
    if (l.find("calibrate: small evaluation") != std::string::npos)
      moduli.push_back(std::stod(l.substr(l.find("contact_modulus ") + 16)));
  ASSERT_EQ(moduli.size(), 4u);
  const double start = spec.base.dem.material.contact_modulus / 1e9;
  for (std::size_t i = 1; i < 3; ++i) {
    EXPECT_NE(moduli[i], start);
    EXPECT_GE(moduli[i], start / std::exp(1.0) * 0.999);
    EXPECT_LE(moduli[i], start * std::exp(1.0) * 1.001);
  }
  // The two design points fall in different halves of the factor-e band (one stratum each).
  const auto u = [&](double m) { return (std::log(m / start) + 1) / 2; };  // place in the band, [0, 1]
  EXPECT_NE(u(moduli[1]) < 0.5, u(moduli[2]) < 0.5) << moduli[1] << " " << moduli[2];
  EXPECT_TRUE(std::find_if(lines.begin(), lines.end(), [](const std::string &l) {
                return l.find("phase 0 design: the start and 2 points") != std::string::npos;
              }) != lines.end());
  // Three points for one parameter: the Jacobian is the design's linear fit, not forward differences.
  EXPECT_TRUE(std::find_if(lines.begin(), lines.end(), [](const std::string &l) {
                return l.find("Jacobian from a linear fit over the design") != std::string::npos;
              }) != lines.end());
  EXPECT_TRUE(std::none_of(lines.begin(), lines.end(), [](const std::string &l) {
    return l.find("Jacobian by forward differences") != std::string::npos;
  }));
}

// The share's residual: +-1 exactly at target +- tolerance, 0 at the target, monotone, steeper than a
// linear measure where the share saturates (0.9 -> 0.99), and variance-stabilised: one binomial standard
// deviation of the share (400 cracks) moves it by about the same amount at every share.
TEST(coupling_Calibration, TensileShareResidualIsOneAtTheToleranceAndItsScatterTheSameAtEveryShare) {
  const auto r = [](double s) { return tensile_share_residual(s, 0.7, 0.1); };
  EXPECT_NEAR(r(0.8), 1.0, 1e-12);
  EXPECT_NEAR(r(0.6), -1.0, 1e-12);
  EXPECT_NEAR(r(0.7), 0.0, 1e-12);
  EXPECT_GT(r(0.99) - r(0.9), 2 * (0.99 - 0.9) / 0.1);
  EXPECT_GT(r(0.1) - r(0.01), 2 * (0.1 - 0.01) / 0.1);
  EXPECT_TRUE(std::isfinite(r(0.0)) && std::isfinite(r(1.0)));
  for (double s = 0.0; s < 0.995; s += 0.01) EXPECT_LT(r(s), r(s + 0.01)) << s;
  std::vector<double> moves;
  for (double p : {0.05, 0.3, 0.7, 0.95}) moves.push_back(r(p + std::sqrt(p * (1 - p) / 400)) - r(p));
  for (double m : moves) EXPECT_NEAR(m, moves[2], 0.2 * moves[2]) << m;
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
