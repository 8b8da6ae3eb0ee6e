// Creep of the 3D cylinder with frictionless ends (homogeneous stress) against the 0-D ARKODE driver of
// the same law: strain history and time to failure within 1%.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fem/material_point.h"
#include "fem/run.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

namespace {

Config creep_to_failure() {
  Config c;
  c.material.stress_law = CreepStressLaw::Power;
  c.material.creep_rate = 5e-6;
  c.material.damage_rate = 1e-2;
  c.mesh.refinements = 1;
  c.mesh.axial_subdivisions = 1;
  c.solver.initial_timestep = 10;
  c.solver.max_timestep = 1000;
  c.solver.max_inelastic_increment = 5e-5;
  c.solver.max_damage_increment = 0.001;
  c.protocol.push_back(load_stress(0.8 * c.material.reference_ucs, 0, 1e6));
  c.protocol.push_back(hold(std::numeric_limits<double>::infinity(), 0, true));
  return c;
}

// Linear interpolation of a history column at time t.
double interpolate(const std::vector<HistorySample> &h, double t, double HistorySample::*field) {
  auto it =
      std::lower_bound(h.begin(), h.end(), t, [](const HistorySample &s, double x) { return s.time < x; });
  if (it == h.begin()) return (*it).*field;
  if (it == h.end()) return h.back().*field;
  const auto &b = *it, &a = *(it - 1);
  const double w = (t - a.time) / (b.time - a.time);
  return (1 - w) * (a.*field) + w * (b.*field);
}

}  // namespace

TEST(fem_CylinderCreep, FrictionlessMatchesMaterialPoint) {
  const Config c = creep_to_failure();
  Recorder fem_history, mp_history;
  MaterialPointOptions options;
  options.max_step = 20;
  const Result mp = run_material_point(c, mp_history, options);
  const Result fem = run(c, fem_history);
  ASSERT_EQ(mp.status, RunStatus::Failed);
  ASSERT_EQ(fem.status, RunStatus::Failed);
  EXPECT_LT(rel(fem.time_to_failure, mp.time_to_failure), 0.01)
      << "FEM t_f " << fem.time_to_failure << " s, material point " << mp.time_to_failure << " s";
  const double t_hold = 0.8 * c.material.reference_ucs / 1e6;
  int compared = 0;
  for (const auto &s : fem_history.samples) {
    // Up to 90% of t_f: beyond it the strain runs away and a 1% shift in time is a large shift in strain.
    if (s.time == 0) continue;
    if (s.time - t_hold > 0.9 * mp.time_to_failure) break;
    const double axial = interpolate(mp_history.samples, s.time, &HistorySample::axial_strain);
    const double lateral = interpolate(mp_history.samples, s.time, &HistorySample::lateral_strain);
    EXPECT_LT(rel(s.axial_strain, axial), 0.01) << "t = " << s.time;
    EXPECT_LT(rel(s.lateral_strain, lateral), 0.01) << "t = " << s.time;
    ++compared;
  }
  EXPECT_GT(compared, 20);
  RecordProperty("fem_steps", static_cast<int>(fem.steps));
  std::printf("t_f: FEM %.6g s, material point %.6g s; FEM %lld steps, %.2f s wall\n", fem.time_to_failure,
              mp.time_to_failure, static_cast<long long>(fem.steps), fem.wall_time);
}
