#include <gtest/gtest.h>

#include "fem/run.h"

using namespace rockcreep::fem;

namespace {
Config good() {
  Config c;
  Stage s;
  s.kind = StageKind::LoadStress;
  s.target_axial_stress = 30e6;
  c.protocol.push_back(s);
  return c;
}

void expect_error_naming(const Config &c, const std::string &key) {
  try {
    validate(c);
    FAIL() << "no ConfigError for " << key;
  } catch (const ConfigError &e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(fem_Validate, DefaultsWithOneStagePass) { EXPECT_NO_THROW(validate(good())); }

TEST(fem_Validate, BadFieldsAreNamed) {
  auto c = good();
  c.material.poisson_ratio = 0.5;
  expect_error_naming(c, "material.poisson_ratio");
  c = good();
  c.mesh.degree = 3;
  expect_error_naming(c, "mesh.degree");
  c = good();
  c.solver.max_timestep = 0.1;
  expect_error_naming(c, "solver.max_timestep");
  c = good();
  c.protocol[0].stress_rate = -1;
  expect_error_naming(c, "protocol[0].rate");
  c = good();
  c.protocol.clear();
  expect_error_naming(c, "protocol");
  c = good();
  c.material.critical_damage = 1;
  expect_error_naming(c, "material.critical_damage");
  c = good();
  c.material.nonlocal_length = -1e-3;
  expect_error_naming(c, "material.nonlocal_length");
}
