// The contact and bond laws evaluated alone (STYLE.md 6: a single()-style entry point).
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact_law.h"

using namespace rockcreep::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;

BondParams params() {
  BondParams p;
  p.kn_per_area = 9e9 / 4e-3;  // Ebar/(R1+R2), R = 2 mm
  p.ks_per_area = p.kn_per_area / 2.2;
  p.tensile_strength = 55e6;
  p.shear_strength = 30e6;
  return p;
}

BondState fresh(double radius) {
  BondState s;
  s.radius = s.radius0 = radius;
  return s;
}
}  // namespace

TEST(BondLaw, SectionProperties) {
  const auto c = bond_section(2e-3);
  EXPECT_DOUBLE_EQ(c.area, kPi * 4e-6);
  EXPECT_DOUBLE_EQ(c.inertia, 0.25 * kPi * 16e-12);
  EXPECT_DOUBLE_EQ(c.polar, 0.5 * kPi * 16e-12);
}

TEST(BondLaw, TensionIncrementAndBreakAtStrength) {
  const auto p = params();
  auto s = fresh(2e-3);
  const auto c = bond_section(2e-3);
  ContactKinematics k;
  k.normal = {1, 0, 0};
  k.dun = 1e-5;  // separating
  // sigma = kn A n dun / A = kn n dun = 22.5 MPa n: it reaches 55 MPa at the 3rd increment.
  EXPECT_EQ(bond_update(p, s, k), BondBreak::None);
  EXPECT_NEAR(s.normal_force, p.kn_per_area * c.area * 1e-5, 1e-12 * s.normal_force);
  EXPECT_EQ(bond_update(p, s, k), BondBreak::None);
  EXPECT_EQ(bond_update(p, s, k), BondBreak::Tensile);
  EXPECT_GE(bond_stress(s).sigma, p.tensile_strength);
}

TEST(BondLaw, CompressionNeverBreaksInTension) {
  const auto p = params();
  auto s = fresh(2e-3);
  ContactKinematics k;
  k.normal = {0, 0, 1};
  k.dun = -1e-6;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(bond_update(p, s, k), BondBreak::None);
  EXPECT_LT(s.normal_force, 0.0);
  EXPECT_LT(bond_stress(s).sigma, 0.0);
}

TEST(BondLaw, ShearTwistBendIncrementsFollowEq1) {
  const auto p = params();
  const double r = 2e-3;
  const auto c = bond_section(r);
  auto s = fresh(r);
  ContactKinematics k;
  k.normal = {0, 0, 1};
  k.dus = {3e-9, -1e-9, 0};
  k.dtheta_twist = 2e-7;
  k.dtheta_bend = {0, 5e-7, 0};
  ASSERT_EQ(bond_update(p, s, k), BondBreak::None);
  const double tol = 1e-12;
  EXPECT_NEAR(s.shear_force.x, -p.ks_per_area * c.area * 3e-9, tol * std::fabs(s.shear_force.x));
  EXPECT_NEAR(s.shear_force.y, p.ks_per_area * c.area * 1e-9, tol * std::fabs(s.shear_force.y));
  EXPECT_NEAR(s.twist_moment, -p.ks_per_area * c.polar * 2e-7, tol * std::fabs(s.twist_moment));
  EXPECT_NEAR(s.bend_moment.y, -p.kn_per_area * c.inertia * 5e-7, tol * std::fabs(s.bend_moment.y));
  // Eq. 2: sigma = Fn/A + |Mb| R/I, tau = |Fs|/A + |Mt| R/J.
  const auto st = bond_stress(s);
  EXPECT_NEAR(st.sigma, norm(s.bend_moment) * r / c.inertia, 1e-12 * st.sigma);
  EXPECT_NEAR(st.tau, norm(s.shear_force) / c.area + std::fabs(s.twist_moment) * r / c.polar, 1e-12 * st.tau);
}

TEST(BondLaw, BreaksInShearExactlyAtShearStrength) {
  const auto p = params();
  auto s = fresh(2e-3);
  ContactKinematics k;
  k.normal = {0, 0, 1};
  k.dus = {1e-7, 0, 0};
  // tau after n increments = ks n 1e-7; first n with tau >= 30 MPa:
  const double per = p.ks_per_area * 1e-7;
  const int expected = static_cast<int>(std::ceil(30e6 / per));
  int n = 0;
  BondBreak b = BondBreak::None;
  while (b == BondBreak::None && n < 10000) b = bond_update(p, s, k), ++n;
  EXPECT_EQ(b, BondBreak::Shear);
  EXPECT_EQ(n, expected);
}

TEST(BondLaw, BendingBreaksInTensionMode) {
  // Bending alone loads the periphery in tension: sigma = |Mb| R/I reaches sigma_c -> tensile crack.
  const auto p = params();
  auto s = fresh(2e-3);
  ContactKinematics k;
  k.normal = {0, 0, 1};
  k.dtheta_bend = {1e-5, 0, 0};
  BondBreak b = BondBreak::None;
  for (int n = 0; n < 100000 && b == BondBreak::None; ++n) b = bond_update(p, s, k);
  EXPECT_EQ(b, BondBreak::Tensile);
}

TEST(LinearContact, StiffnessAndCoulombLimit) {
  LinearContactParams p{1e7, 1e7 / 2.2, 0.3};
  LinearContactState s;
  ContactKinematics k;
  k.normal = {1, 0, 0};
  k.overlap = 1e-6;
  k.dus = {0, 1e-8, 0};
  auto r = linear_contact_update(p, s, k);
  EXPECT_DOUBLE_EQ(r.normal_force, 10.0);
  EXPECT_DOUBLE_EQ(s.shear_force.y, -p.ks * 1e-8);
  EXPECT_FALSE(r.sliding);
  for (int i = 0; i < 1000; ++i) r = linear_contact_update(p, s, k);
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(norm(s.shear_force), 0.3 * 10.0, 1e-12);
  // Separation releases everything.
  k.overlap = -1e-9;
  r = linear_contact_update(p, s, k);
  EXPECT_EQ(r.normal_force, 0.0);
  EXPECT_EQ(norm(s.shear_force), 0.0);
}

TEST(LinearContact, RotateIntoPlaneKeepsMagnitudeAndPlane) {
  // Per-step tilts and spins of 1e-4 rad: magnitude and plane kept to round-off (the magnitude factor is
  // second-order accurate, error O(angle^4)).
  const Vec3 v{0, 2, 0};
  const Vec3 n = Vec3{1e-4, 2e-4, 1.0} * (1.0 / std::sqrt(1.0 + 5e-8));
  const Vec3 r = rotate_into_plane(v, n, 1e-4);
  EXPECT_NEAR(norm(r), 2.0, 1e-14);
  EXPECT_NEAR(dot(r, n), 0.0, 1e-14);
  EXPECT_GT(-r.x, 0.0);  // turned about +n by +dphi: y goes towards -x
  // Large angles are not its use, but it stays close: 0.02 rad tilt and spin, magnitude within 1e-6.
  const Vec3 n2 = Vec3{0.01, 0.02, 1.0} * (1.0 / std::sqrt(1.0 + 0.0005));
  EXPECT_NEAR(norm(rotate_into_plane(v, n2, 0.01)), 2.0, 2e-6);
}

// Bond friction angle (PFC5 linearpbond): tau_c = c - sigma tan(phi), sigma = Fbn/A capped at sigma_c.
TEST(BondLaw, FrictionAngleRaisesShearStrengthUnderCompression) {
  auto p = params();
  p.friction_tan = std::tan(40.0 * kPi / 180.0);
  const double r = 2e-3;
  const auto c = bond_section(r);
  const double sigma_n = -20e6;  // compression across the bond
  const double tau_c = p.shear_strength - sigma_n * p.friction_tan;
  ASSERT_GT(tau_c, p.shear_strength);
  // Equal shear increments, starting from a compressive normal force.
  auto s = fresh(r);
  s.normal_force = sigma_n * c.area;
  ContactKinematics k;
  k.normal = {0, 0, 1};
  const double inc = 0.0051;                    // fraction of tau_c per increment (1/inc is not an integer)
  k.dus = {inc * tau_c / p.ks_per_area, 0, 0};  // |dFs|/A = ks dus
  int n = 0;
  while (bond_update(p, s, k) == BondBreak::None) ASSERT_LT(++n, 1000);
  // It broke at the first increment with |Fs|/A >= tau_c (increment n+1 counted from 1).
  EXPECT_EQ(n + 1, static_cast<int>(std::ceil(1.0 / inc)));
  EXPECT_GE(bond_stress(s).tau, tau_c * (1 - 1e-12));
  EXPECT_LT(bond_stress(s).tau - inc * tau_c, tau_c);
  // Without friction the same bond breaks at c.
  auto q = fresh(r);
  q.normal_force = sigma_n * c.area;
  p.friction_tan = 0;
  int m = 0;
  while (bond_update(p, q, k) == BondBreak::None) ASSERT_LT(++m, 1000);
  EXPECT_EQ(m + 1, static_cast<int>(std::ceil(p.shear_strength / (inc * tau_c))));
}

TEST(BondLaw, FrictionLowersShearStrengthInTensionCappedAtTheTensileStrength) {
  auto p = params();
  p.friction_tan = std::tan(30.0 * kPi / 180.0);
  BondStrength b{55e6, 30e6};
  EXPECT_DOUBLE_EQ(bond_shear_strength(b, p.friction_tan, 10e6), 30e6 - 10e6 * p.friction_tan);
  EXPECT_DOUBLE_EQ(bond_shear_strength(b, p.friction_tan, 80e6), 30e6 - 55e6 * p.friction_tan);  // capped
  EXPECT_DOUBLE_EQ(bond_shear_strength(b, 0.0, -40e6), 30e6);
}

TEST(BondLaw, ABondsOwnStrengthsOverrideTheParameters) {
  const auto p = params();
  auto s = fresh(2e-3);
  s.tensile_strength = 30e6;  // weaker than the parameters' 55 MPa
  ContactKinematics k;
  k.normal = {1, 0, 0};
  k.dun = 1e-5;  // +22.5 MPa per increment: 45 MPa after two, above this bond's 30 MPa
  EXPECT_EQ(bond_update(p, s, k), BondBreak::None);
  EXPECT_EQ(bond_update(p, s, k), BondBreak::Tensile);
  EXPECT_DOUBLE_EQ(bond_strength(p, fresh(2e-3)).tensile, 55e6);
  EXPECT_DOUBLE_EQ(bond_strength(p, s).tensile, 30e6);
}
