// rockcreep fit-fem:
//  - the fit recovers the law's parameters from curves the 0-D driver made with them (within 1%), and
//    predicts a held-out level;
//  - what one stress level cannot determine is reported as undetermined;
//  - the command end to end on small DEM run folders: a material file that loads, its record, a 3D check;
//    bad input is exit status 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "coupling/case.h"
#include "coupling/fit_fem.h"
#include "coupling/run_folder.h"
#include "fem/material_point.h"
#include "test_util.h"  // tests/coupling: paths, scratch folders, commands

namespace fs = std::filesystem;
namespace rc = rockcreep::coupling;
using rc::testing::quoted;
using rc::testing::read_text;
using rc::testing::rockcreep_exe;
using rc::testing::run_command;
using rc::testing::write_text;
using Scratch = rc::testing::ScratchDir;

namespace {

// A creep case at `level` of a 40 MPa UCS with the law below (exponential creep and damage).
rc::Case creep_case(double level) {
  const std::string yaml =
      "name: creep_" + std::to_string(static_cast<int>(100 * level)) +
      "\n"
      "engine: fem\n"
      "specimen: {diameter: 50 mm, height: 100 mm}\n"
      "material:\n"
      "  reference_ucs: 40 MPa\n"
      "  fem: {youngs_modulus: 12 GPa, poisson_ratio: 0.3, stress_law: exponential, creep_rate: 2e-9 1/s,\n"
      "        stress_sensitivity: 18, creep_threshold: 15 MPa, pressure_sensitivity: 0.6, dilatancy: 2.2,\n"
      "        primary_modulus: 150 GPa, primary_viscosity: 5e14 Pa s, damage_law: exponential,\n"
      "        damage_rate: 1e-7 1/s, damage_exponent: 20, damage_power: 1, critical_damage: 0.9}\n"
      "ucs: 40 MPa\n"
      "protocol:\n"
      "  - ramp: {axial_stress: " +
      std::to_string(level) +
      " UCS, rate: 1 MPa/s}\n"
      "  - hold: {until: failure, max_duration: 100 yr}\n";
  return rc::parse_case(yaml, "creep.yaml");
}

// The 0-D driver's history of the case, as a DEM curve whose damage measure is the law's damage.
rc::DemCurve driver_curve(const rc::Case &c) {
  struct Collect : rockcreep::fem::Observer {
    rockcreep::analysis::History h;
    void on_sample(const rockcreep::fem::HistorySample &s) override {
      h.time.push_back(s.time), h.stage.push_back(s.stage), h.axial_stress.push_back(s.axial_stress);
      h.confining_stress.push_back(s.confining_stress), h.axial_strain.push_back(s.axial_strain);
      h.lateral_strain.push_back(s.lateral_strain), h.volumetric_strain.push_back(s.volumetric_strain);
      h.damage.push_back(s.mean_damage);
    }
  } obs;
  const auto r = rockcreep::fem::run_material_point(c.fem, obs);
  EXPECT_EQ(r.status, rockcreep::fem::RunStatus::Failed);
  return rc::dem_curve(c.name, c, obs.h, 1, true, r.time_to_failure);
}

const rc::FittedParameter &parameter(const rc::FitFemResult &r, const std::string &key) {
  for (const auto &p : r.parameters)
    if (p.key == key) return p;
  throw std::out_of_range(key);
}

}  // namespace

TEST(FitFem, RecoversTheParametersOfDriverCurvesAndPredictsAHeldOutLevel) {
  const rc::Case c70 = creep_case(0.7), c90 = creep_case(0.9), c80 = creep_case(0.8);
  const std::vector<rc::DemCurve> fit = {driver_curve(c70), driver_curve(c90)};
  const std::vector<rc::DemCurve> held = {driver_curve(c80)};
  // Start the fit from a law off by factors 2-3 in the rates and 20-30% in the sensitivities.
  std::vector<rc::DemCurve> start = fit;
  for (auto *d : {&start[0], &start[1]}) {
    auto &m = d->c.fem.material;
    m.creep_rate *= 3, m.stress_sensitivity *= 0.8, m.damage_rate *= 0.5, m.damage_exponent *= 1.3;
  }
  rc::FitFemOptions o;
  o.parameters = {"fem.creep_rate", "fem.stress_sensitivity", "fem.damage_rate", "fem.damage_exponent"};
  o.confirm_3d = false;
  const rc::FitFemResult r = rc::fit_fem(start, held, o);
  const auto &truth = c70.fem.material;
  EXPECT_NEAR(r.youngs_modulus / truth.youngs_modulus, 1, 2e-3);  // the ramp's tangent (primary creep in it)
  EXPECT_NEAR(r.poisson_ratio / truth.poisson_ratio, 1, 1e-2);
  EXPECT_NEAR(parameter(r, "fem.creep_rate").value / truth.creep_rate, 1, 0.01);
  EXPECT_NEAR(parameter(r, "fem.stress_sensitivity").value / truth.stress_sensitivity, 1, 0.01);
  EXPECT_NEAR(parameter(r, "fem.damage_rate").value / truth.damage_rate, 1, 0.01);
  EXPECT_NEAR(parameter(r, "fem.damage_exponent").value / truth.damage_exponent, 1, 0.01);
  EXPECT_LT(r.residual_norm, 0.05 * r.start_norm);
  EXPECT_TRUE(parameter(r, "fem.creep_rate").determined);
  EXPECT_FALSE(parameter(r, "fem.dilatancy").fitted);
  EXPECT_EQ(r.singular_values.size(), 4u);
  ASSERT_EQ(r.curves.size(), 3u);
  EXPECT_FALSE(r.curves[2].fitted);
  EXPECT_NEAR(r.curves[2].fem_t_f / r.curves[2].dem_t_f, 1, 0.01);  // the held-out level
  EXPECT_NEAR(r.curves[2].fem_min_rate / r.curves[2].dem_min_rate, 1, 0.02);
}

TEST(FitFem, OneLevelCannotSeparateTheThresholdFromTheRateConstants) {
  // At one stress the exponential laws are A (exp(b x) - 1) and A_D (exp(m x) - 1) with
  // x = (s - threshold) / UCS: raising the threshold and both constants by exp(b dx), exp(m dx) leaves
  // both nearly unchanged (all but the -1).
  const rc::Case c80 = creep_case(0.8);
  const std::vector<rc::DemCurve> fit = {driver_curve(c80)};
  rc::FitFemOptions o;
  o.parameters = {"fem.creep_rate", "fem.creep_threshold", "fem.damage_rate"};
  o.confirm_3d = false;
  const rc::FitFemResult r = rc::fit_fem(fit, {}, o);
  EXPECT_FALSE(r.undetermined.empty());
  EXPECT_FALSE(parameter(r, "fem.creep_threshold").determined);
  ASSERT_EQ(r.correlation.size(), 3u);
  EXPECT_GT(std::abs(r.correlation[0][1]), 0.9);  // creep_rate with the threshold
  // Whatever the number of levels: with b and m given, the threshold only rescales A and A_D.
  const std::vector<rc::DemCurve> two = {driver_curve(creep_case(0.7)), driver_curve(c80)};
  const rc::FitFemResult r2 = rc::fit_fem(two, {}, o);
  EXPECT_FALSE(parameter(r2, "fem.creep_threshold").determined);
  ASSERT_FALSE(r2.undetermined.empty());
  EXPECT_NE(r2.undetermined.front().find("creep_threshold"), std::string::npos) << r2.undetermined.front();
}

TEST(FitFemCli, FitsSmallDemRunsWritesALoadableMaterialAndRejectsBadInput) {
  const Scratch dir;
  const fs::path material =
      rc::testing::source_dir() / "validation" / "materials" / "xu2024_sandstone_table2.yaml";
  std::string base = read_text(rc::testing::data_dir() / "small_creep.yaml");
  base.replace(base.find("../../../validation/materials/xu2024_sandstone_table2.yaml"),
               std::string("../../../validation/materials/xu2024_sandstone_table2.yaml").size(),
               material.string());
  const std::string exe = quoted(rockcreep_exe());
  std::vector<fs::path> runs;
  for (const char *stress : {"22 MPa", "26 MPa", "24 MPa"}) {
    std::string text = base;
    text.replace(text.find("axial_stress: 22 MPa") + 14, 6, stress);
    const fs::path file = dir / ("creep_" + std::string(stress).substr(0, 2) + ".yaml");
    write_text(file, text);
    runs.push_back(dir / ("run_" + std::string(stress).substr(0, 2)));
    const auto run = run_command(exe + " run " + quoted(file) + " --out " + quoted(runs.back()));
    ASSERT_EQ(run.status, 0) << run.output;
  }
  const fs::path out = dir / "fitted.yaml";
  const auto fit = run_command(exe + " fit-fem " + quoted(runs[0]) + " " + quoted(runs[1]) + " --predict " +
                               quoted(runs[2]) + " --out " + quoted(out) +
                               " --damage-law exponential --max-evaluations 30");
  ASSERT_EQ(fit.status, 0) << fit.output;
  EXPECT_NE(fit.output.find("fit-fem: iteration"), std::string::npos);  // every iteration is logged
  EXPECT_NE(fit.output.find("3D check"), std::string::npos);
  const std::string text = read_text(out);
  for (const char *key :
       {"fem_fit:", "predicted:", "check_3d:", "singular_values:", "damage_law: exponential",
        "standard_error:", "material: 22 MPa"})  // the threshold before the start estimate lowered it
    EXPECT_NE(text.find(key), std::string::npos) << key;
  // The material file is a material: a case can use it.
  const fs::path use = dir / "use.yaml";
  write_text(use,
             "name: use\nengine: fem\nspecimen: {diameter: 50 mm, height: 100 mm}\nmaterial: fitted.yaml\n"
             "protocol:\n  - ramp: {axial_stress: 20 MPa}\n  - hold: {duration: 1 h}\n");
  const auto check = run_command(exe + " check " + quoted(use));
  EXPECT_EQ(check.status, 0) << check.output;
  // Bad input: exit status 2 and nothing written.
  const fs::path none = dir / "none.yaml";
  EXPECT_EQ(run_command(exe + " fit-fem " + quoted(dir / "missing") + " --out " + quoted(none)).status, 2);
  const auto key =
      run_command(exe + " fit-fem " + quoted(runs[0]) + " --fit creep_speed --out " + quoted(none));
  EXPECT_EQ(key.status, 2);
  EXPECT_NE(key.output.find("creep_speed"), std::string::npos) << key.output;
  EXPECT_EQ(run_command(exe + " fit-fem " + quoted(runs[0]) + " --predict --out " + quoted(none)).status, 2);
  EXPECT_EQ(run_command(exe + " fit-fem " + quoted(runs[0]) + " --out " + quoted(out)).status, 2);  // exists
  EXPECT_FALSE(fs::exists(none));
}

TEST(PairCli, RunsBothEnginesOnOneCaseAndComparesTheirHolds) {
  const Scratch dir;
  const fs::path material =
      rc::testing::source_dir() / "validation" / "materials" / "xu2024_sandstone_table2.yaml";
  std::string text = read_text(rc::testing::data_dir() / "small_creep.yaml");
  text.replace(text.find("../../../validation/materials/xu2024_sandstone_table2.yaml"),
               std::string("../../../validation/materials/xu2024_sandstone_table2.yaml").size(),
               material.string());
  const fs::path file = dir / "small_creep.yaml";
  write_text(file, text);
  const std::string exe = quoted(rockcreep_exe());
  const fs::path out = dir / "pair";
  const auto r = run_command(exe + " pair " + quoted(file) + " --out " + quoted(out));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char *f : {"dem/summary.json", "dem/histories.h5", "fem/summary.json", "fem/histories.h5",
                        "comparison.json", "comparison.png"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
  // Both run folders carry the per-stage list with the same keys.
  const std::string dem = read_text(out / "dem" / "summary.json"),
                    fem = read_text(out / "fem" / "summary.json");
  EXPECT_NE(dem.find("\"stages\""), std::string::npos);
  EXPECT_NE(fem.find("\"fem_stages\""), std::string::npos);
  for (const char *key :
       {"\"min_axial_strain_rate_per_s\"", "\"volumetric_turning_point\"", "\"damage_growth\""}) {
    EXPECT_NE(dem.find(key), std::string::npos) << key;
    EXPECT_NE(fem.find(key), std::string::npos) << key;
  }
  // The DEM fails; the FEM law of this material has its creep threshold above the hold's equivalent
  // stress (0.8 x 22 MPa < 22 MPa), so its hold is stable: no t_f, no t_f ratio.
  const std::string cmp = read_text(out / "comparison.json");
  EXPECT_NE(cmp.find("\"holds\""), std::string::npos);
  EXPECT_NE(cmp.find("\"fem_time_to_failure_s\": null"), std::string::npos) << cmp;
  EXPECT_NE(cmp.find("\"time_to_failure_ratio\": null"), std::string::npos) << cmp;
  EXPECT_EQ(cmp.find("\"dem_time_to_failure_s\": null"), std::string::npos) << cmp;
  EXPECT_NE(cmp.find("\"dem_broken_bond_fraction\""), std::string::npos);
  // An existing folder is refused (exit 2) unless --force.
  EXPECT_EQ(run_command(exe + " pair " + quoted(file) + " --out " + quoted(out)).status, 2);
}
