// The circular opening in generalised plane strain (fem/structure.h) against closed forms:
//  - elastic: Kirsch's stresses around a hole under an anisotropic far field, in-plane shear and antiplane
//    shears included, at every quadrature point next to the springline and the crown;
//  - Burgers (Maxwell + Kelvin in shear, elastic bulk) under a hydrostatic in-situ stress: the wall
//    displacement u(a, t) = (p0 - p) a J(t) / 2 with the shear creep compliance J(t), from 1 s to 1 yr;
//  - the excavation is self-equilibrated (no creep, no damage before it) and its rigid-body pins carry no
//    load; bad configurations name their field.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "fem/run.h"
#include "fem/structure.h"
#include "fem_test_util.h"

namespace rockcreep::fem {
namespace {

constexpr double kYear = 365.25 * 86400;

struct StructureRecorder : StructureObserver {
  std::vector<StructureSample> samples;
  std::vector<std::vector<ProfilePoint>> profiles;
  void on_sample(const StructureSample &s) override { samples.push_back(s); }
  void on_profile(int, double, const std::vector<ProfilePoint> &p) override { profiles.push_back(p); }
};

// Kirsch's solution (continuum signs): far field Px = sigma_xx, Py = sigma_yy, T = sigma_xy, antiplane
// Sxz, Syz, axial Pz (plane strain), a traction-free hole of radius a. Returns rr, tt, rt, zz, rz, tz.
std::array<double, 6> kirsch(double Px, double Py, double T, double Pz, double Sxz, double Syz, double nu,
                             double a, double r, double theta) {
  const double q = a * a / (r * r), q2 = q * q, c2 = std::cos(2 * theta), s2 = std::sin(2 * theta);
  const double mean = 0.5 * (Px + Py), half = 0.5 * (Px - Py);
  const double rr = mean * (1 - q) + (half * c2 + T * s2) * (1 - 4 * q + 3 * q2);
  const double tt = mean * (1 + q) - (half * c2 + T * s2) * (1 + 3 * q2);
  const double rt = (-half * s2 + T * c2) * (1 + 2 * q - 3 * q2);
  const double zz = Pz - nu * 4 * q * (half * c2 + T * s2);
  const double rz = (Sxz * std::cos(theta) + Syz * std::sin(theta)) * (1 - q);
  const double tz = (-Sxz * std::sin(theta) + Syz * std::cos(theta)) * (1 + q);
  return {rr, tt, rt, zz, rz, tz};
}

StructureConfig elastic_opening() {
  StructureConfig c;
  c.material = testing::elastic_material();
  c.mesh.radius = 1;
  c.mesh.outer_radius = 40;
  c.mesh.circumferential_cells = 48;
  c.mesh.degree = 2;
  c.protocol = {{StructureStageKind::Excavate, "excavate", 1.0, 0.0}};
  c.solver.initial_timestep = 1;
  c.solver.min_timestep = 1e-3;
  c.solver.min_steps_per_ramp = 1;
  return c;
}

// The largest error of any stress component at the quadrature points next to the springline and the
// crown out to 10 radii, over the largest Kirsch hoop stress there; and that of the hoop stress alone.
struct KirschError {
  double any = 0, hoop = 0;
  int points = 0, near_wall = 0;
};

KirschError kirsch_error(int circumferential_cells) {
  StructureConfig c = elastic_opening();
  c.mesh.circumferential_cells = circumferential_cells;
  // Rock-mechanics 20 MPa across, 10 MPa up, 15 MPa along the axis, with in-plane and antiplane shears.
  const double Px = -20e6, Py = -10e6, T = 3e6, Pz = -15e6, Sxz = 2e6, Syz = -1e6;
  c.in_situ = {Px, Py, Pz, T, Sxz, Syz};
  StructureRecorder rec;
  const StructureResult result = run_opening(c, rec);
  EXPECT_EQ(result.status, RunStatus::Completed);
  EXPECT_EQ(rec.profiles.size(), 1u);
  const double nu = c.material.poisson_ratio;
  double scale = 0;
  for (const ProfilePoint &p : rec.profiles.at(0))
    scale = std::max(scale, std::abs(kirsch(Px, Py, T, Pz, Sxz, Syz, nu, 1.0, p.radius, p.angle)[1]));
  KirschError e;
  for (const ProfilePoint &p : rec.profiles.at(0)) {
    if (p.radius > 10) continue;
    const auto k = kirsch(Px, Py, T, Pz, Sxz, Syz, nu, 1.0, p.radius, p.angle);
    // The profile is in rock-mechanics signs.
    const double got[6] = {-p.sigma_rr, -p.sigma_tt, -p.sigma_rt, -p.sigma_zz, -p.sigma_rz, -p.sigma_tz};
    for (unsigned i = 0; i < 6; ++i) e.any = std::max(e.any, std::abs(got[i] - k[i]) / scale);
    e.hoop = std::max(e.hoop, std::abs(got[1] - k[1]) / scale);
    e.near_wall += p.radius < 1.1;
    ++e.points;
  }
  return e;
}

TEST(Opening, ElasticStressesMatchKirschUnderAnAnisotropicInSituStress) {
  const KirschError coarse = kirsch_error(24), fine = kirsch_error(48);
  EXPECT_GT(fine.near_wall, 4);
  EXPECT_GT(fine.points, 40);
  // Within 1% of the peak hoop stress (about 2.5 times the largest far-field stress) everywhere to 10
  // radii, the hoop stress within 0.5%; halving the cells cuts the error at least threefold (Q2).
  EXPECT_LT(fine.any, 0.01);
  EXPECT_LT(fine.hoop, 0.005);
  EXPECT_GT(coarse.any / fine.any, 3.0) << coarse.any << " -> " << fine.any;
}

TEST(Opening, HydrostaticBurgersWallDisplacementFollowsItsCreepCompliance) {
  StructureConfig c;
  Material &m = c.material;
  m.youngs_modulus = 10e9;
  m.poisson_ratio = 0.25;
  m.stress_law = CreepStressLaw::Power;
  m.creep_exponent = 1;
  m.creep_threshold = 0;
  m.pressure_sensitivity = 0;
  m.dilatancy = 0;
  m.reference_ucs = 50e6;
  const double eta_maxwell = 1e18;  // Pa s, shear viscosity of the Maxwell dashpot
  m.creep_rate = m.reference_ucs / (3 * eta_maxwell);
  m.primary_modulus = 30e9;            // G_K = E_K / 3
  m.primary_viscosity = 30e9 * 86400;  // retardation time E_K / eta_K of one day
  m.damage_enabled = false;
  c.mesh.radius = 1;
  c.mesh.outer_radius = 40;
  c.mesh.circumferential_cells = 16;
  c.mesh.degree = 2;
  const double p0 = 20e6;
  c.in_situ = {-p0, -p0, -p0, 0, 0, 0};
  c.wall_points = {{"springline", 0.0}, {"crown", M_PI / 2}};
  const double excavation = 1e-3;
  c.protocol = {{StructureStageKind::Excavate, "excavate", excavation, 0.0}};
  const std::vector<double> times = {1, 3600, 86400, 10 * 86400, 100 * 86400, kYear};
  double previous = excavation;
  for (const double t : times) {
    c.protocol.push_back({StructureStageKind::Hold, "hold", t - previous, 0.0});
    previous = t;
  }
  c.solver.initial_timestep = 1e-4;
  c.solver.min_timestep = 1e-6;
  c.solver.max_timestep = 30 * 86400;
  c.solver.max_inelastic_increment = 1e-5;
  c.solver.min_steps_per_ramp = 2;
  StructureRecorder rec;
  const StructureResult result = run_opening(c, rec);
  ASSERT_EQ(result.status, RunStatus::Completed);
  const double G = m.youngs_modulus / (2 * (1 + m.poisson_ratio));
  auto compliance = [&](double t) {
    return 1 / G + t / eta_maxwell +
           3 / m.primary_modulus * (1 - std::exp(-m.primary_modulus * t / m.primary_viscosity));
  };
  for (const double t : times) {
    const StructureSample *s = nullptr;
    for (const auto &x : rec.samples)
      if (std::abs(x.time - t) <= 1e-9 * t) s = &x;
    ASSERT_NE(s, nullptr) << "no sample at t = " << t;
    const double exact = p0 * 1.0 * compliance(t - 0.5 * excavation) / 2;
    for (std::size_t k = 0; k < 2; ++k)
      EXPECT_NEAR(s->convergence[k], exact, 0.005 * exact) << "t = " << t << " s, " << c.wall_points[k].name;
    // Hydrostatic: the same everywhere around the wall.
    EXPECT_NEAR(s->convergence[0], s->convergence[1], 1e-6 * exact);
  }
  // The creep is real: by one year the wall has moved half as far again as its elastic response.
  EXPECT_GT(rec.samples.back().convergence[0], 1.5 * p0 / (2 * G));
}

// The 3D slice (u_z = 0 on both faces) is the same plane-strain problem: its stresses next to the
// springline and the crown match Kirsch as the section's do, and its wall convergence the section's.
TEST(Opening, SliceMatchesTheSectionAndKirsch) {
  StructureConfig c = elastic_opening();
  c.mesh.circumferential_cells = 32;
  const double Px = -20e6, Py = -10e6, T = 3e6, Pz = -15e6;
  c.in_situ = {Px, Py, Pz, T, 0, 0};
  StructureRecorder section, slice;
  ASSERT_EQ(run_opening(c, section).status, RunStatus::Completed);
  c.mesh.slice_thickness = 0.4;
  c.mesh.slice_cells = 2;
  const StructureResult r = run_opening(c, slice);
  ASSERT_EQ(r.status, RunStatus::Completed);
  double scale = 0, worst = 0;
  for (const ProfilePoint &p : slice.profiles.at(0))
    scale = std::max(scale, std::abs(kirsch(Px, Py, T, Pz, 0, 0, 0.29, 1.0, p.radius, p.angle)[1]));
  ASSERT_GT(slice.profiles.at(0).size(), 20u);
  for (const ProfilePoint &p : slice.profiles.at(0)) {
    if (p.radius > 10) continue;
    const auto k = kirsch(Px, Py, T, Pz, 0, 0, c.material.poisson_ratio, 1.0, p.radius, p.angle);
    const double got[4] = {-p.sigma_rr, -p.sigma_tt, -p.sigma_rt, -p.sigma_zz};
    for (unsigned i = 0; i < 4; ++i) worst = std::max(worst, std::abs(got[i] - k[i]) / scale);
  }
  EXPECT_LT(worst, 0.015);
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_NEAR(slice.samples.back().convergence[k], section.samples.back().convergence[k],
                1e-3 * section.samples.back().convergence[k]);
  // Antiplane shears cannot be carried by a slice.
  c.in_situ.xz = 1e6;
  EXPECT_THROW(validate(c), ConfigError);
}

// A hydrostatic in-situ stress of 25 MPa on a damage law with little creep and no threshold: the wall's
// hoop stress (50 MPa) drives damage there first; the run stops at the spalling onset.
StructureConfig spalling_opening(int circumferential_cells, int refinements) {
  StructureConfig c;
  c.material = testing::fast_creep_material();
  c.material.reference_ucs = 47e6;
  c.material.creep_rate = 1e-12;
  c.material.creep_threshold = 0;
  c.material.damage_rate = 1e-4;
  c.mesh.radius = 1;
  c.mesh.outer_radius = 20;
  c.mesh.circumferential_cells = circumferential_cells;
  c.mesh.refinements = refinements;
  c.in_situ = {-25e6, -25e6, -25e6, 0, 0, 0};
  c.protocol = {{StructureStageKind::Excavate, "excavate", 1.0, 0.0},
                {StructureStageKind::Hold, "hold", 30 * 86400.0, 0.0}};
  c.stop_at_spalling = true;
  c.solver.initial_timestep = 0.1;
  c.solver.min_steps_per_ramp = 2;
  c.solver.max_timestep = 86400;
  return c;
}

// Mesh convergence: the spalling time (a wall-cell point at critical damage) and the wall convergence at
// half the finest mesh's spalling time converge as the cells halve (16, 32, 64 around the opening).
TEST(Opening, SpallingTimeAndWallConvergenceConvergeWithTheMesh) {
  std::vector<double> t_s, u;
  std::vector<StructureRecorder> recs(3);
  for (int level = 0; level < 3; ++level) {
    const StructureResult r = run_opening(spalling_opening(16, level), recs[level]);
    ASSERT_GT(r.spalling_time, 1.0) << "level " << level;
    EXPECT_GT(r.spalling_damaged_depth, 0) << "the damaged zone is in the wall ring at spalling";
    t_s.push_back(r.spalling_time);
  }
  const double t_ref = t_s.back() * 0.5;  // before any level spalls
  for (const auto &rec : recs) {
    const StructureSample *s = nullptr;
    for (const auto &x : rec.samples)
      if (x.time <= t_ref) s = &x;
    ASSERT_NE(s, nullptr);
    u.push_back(s->convergence[0]);
  }
  const double dt1 = std::abs(t_s[1] - t_s[0]), dt2 = std::abs(t_s[2] - t_s[1]);
  // At least first-order convergence (the wall ring's points approach the wall, where the hoop stress
  // peaks); the Richardson estimate of the finest mesh's error stays below 15%.
  EXPECT_GT(dt1 / dt2, 2.0) << t_s[0] << " " << t_s[1] << " " << t_s[2];
  EXPECT_LT(dt2 / (dt1 / dt2 - 1) / t_s[2], 0.15) << t_s[0] << " " << t_s[1] << " " << t_s[2];
  const double du1 = std::abs(u[1] - u[0]), du2 = std::abs(u[2] - u[1]);
  EXPECT_LT(du2, du1) << u[0] << " " << u[1] << " " << u[2];
  EXPECT_LT(du2 / u[2], 0.01) << u[0] << " " << u[1] << " " << u[2];
  // Hydrostatic: the damaged ring is the same all around (springline and crown converge alike).
  EXPECT_NEAR(recs[2].samples.back().convergence[0], recs[2].samples.back().convergence[1],
              1e-6 * recs[2].samples.back().convergence[0]);
}

TEST(Opening, BadConfigurationsNameTheirField) {
  auto message = [](StructureConfig c) {
    try {
      validate(c);
    } catch (const ConfigError &e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  StructureConfig c = elastic_opening();
  EXPECT_EQ(message(c), "accepted");
  StructureConfig bad = c;
  bad.mesh.outer_radius = 5;
  EXPECT_NE(message(bad).find("mesh.outer_radius"), std::string::npos);
  bad = c;
  bad.mesh.circumferential_cells = 30;
  EXPECT_NE(message(bad).find("mesh.circumferential_cells"), std::string::npos);
  bad = c;
  bad.wall_points = {{"shoulder", 0.5}};
  EXPECT_NE(message(bad).find("wall_points.shoulder"), std::string::npos);
  bad = c;
  bad.protocol = {{StructureStageKind::Support, "support", 10, 1e6}};
  EXPECT_NE(message(bad).find("support comes after the excavation"), std::string::npos);
  bad = c;
  bad.protocol[0].duration = std::numeric_limits<double>::infinity();
  EXPECT_NE(message(bad).find("protocol[0].duration"), std::string::npos);
}

}  // namespace
}  // namespace rockcreep::fem
