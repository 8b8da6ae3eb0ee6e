// Engine-level physics: contact stiffness, bond loading against seed Eq. 1, pair-swap symmetry, energy
// conservation, servo control and the modulus of a simple-cubic lattice; the neighbour list.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "dem/creep.h"
#include "dem/engine.h"

using namespace rockcreep::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;

Solver no_damping() {
  Solver s;
  s.local_damping = 0.0;
  s.threads = 1;
  return s;
}

void no_walls(Engine &e) {
  e.walls().bottom.active = e.walls().top.active = e.walls().lateral.active = false;
}

// Two balls along x, touching, with "prescribed" velocities: masses are scaled by 1e20 so forces do not
// change the motion within round-off.
struct Pair {
  Engine e;
  double r;
  Pair(const Material &m, double radius, double gap = 0.0) : e(m, no_damping()), r(radius) {
    no_walls(e);
    e.add_ball({0, 0, 0}, r, 0);
    e.add_ball({2 * r + gap, 0, 0}, r, 1);
    e.set_density_scale(1e20);
    e.set_timestep(1e-7);
  }
};
}  // namespace

TEST(TwoBallContact, NormalStiffnessIsAEoverL) {
  Material m;
  Engine e(m, no_damping());
  no_walls(e);
  const double r1 = 2e-3, r2 = 2.5e-3, overlap = 1e-6;
  e.add_ball({0, 0, 0}, r1, 0);
  e.add_ball({r1 + r2 - overlap, 0, 0}, r2, 1);
  e.set_timestep(1e-7);
  e.compute_forces();
  const double kn = kPi * r1 * r1 * m.contact_modulus / (r1 + r2);
  EXPECT_NEAR(e.balls().force[1].x, kn * overlap, 1e-9 * kn * overlap);
  EXPECT_NEAR(e.balls().force[0].x, -kn * overlap, 1e-9 * kn * overlap);
}

TEST(TwoBallContact, ShearSpringThenSlipAtMuFn) {
  Material m;
  Pair p(m, 2e-3, -1e-6);  // overlap 1 um
  const double kn = kPi * p.r * p.r * m.contact_modulus / (2 * p.r), ks = kn / m.contact_kratio;
  const double u = 1e-3;  // m/s tangential (y) on ball 1
  p.e.balls().v[1] = {0, u, 0};
  p.e.step();
  const double fn = p.e.interactions().normal_force[0];
  // Normal force from the overlap at the new position (tangential motion does not change it to first order).
  EXPECT_NEAR(fn, kn * 1e-6, 1e-6 * kn * 1e-6);
  EXPECT_NEAR(p.e.interactions().shear_force[0].y, -ks * u * 1e-7, 1e-8 * ks * u * 1e-7);
  for (int s = 0; s < 10000; ++s) p.e.step();  // slip needs mu Fn/ks = 6.6e-7 m = 6600 steps
  const double fs = norm(p.e.interactions().shear_force[0]);
  EXPECT_NEAR(fs, m.friction * p.e.interactions().normal_force[0], 1e-9 * fs);
}

namespace {
// Runs a bonded pair with the given prescribed velocities for n steps and returns the bond state.
BondState drive_bond(Pair &p, Vec3 v0, Vec3 v1, Vec3 w0, Vec3 w1, int n,
                     std::vector<Crack> *cracks = nullptr) {
  p.e.install_bonds(1e-12);
  if (cracks) p.e.on_crack = [cracks](const Crack &c) { cracks->push_back(c); };
  p.e.balls().v[0] = v0, p.e.balls().v[1] = v1, p.e.balls().w[0] = w0, p.e.balls().w[1] = w1;
  for (int s = 0; s < n; ++s) p.e.step();
  return p.e.interactions().bond[0];
}
}  // namespace

TEST(BondedPair, PureTensionFollowsEq1AndBreaksAtSigmaC) {
  Material m;
  Pair p(m, 2e-3);
  const double u = 1e-2, dt = 1e-7;
  const double kbn = m.bond_modulus / (4e-3), area = kPi * 4e-6;
  std::vector<Crack> cracks;
  const BondState s = drive_bond(p, {}, {u, 0, 0}, {}, {}, 100, &cracks);
  const double expected = kbn * area * u * dt * 100;
  EXPECT_NEAR(s.normal_force, expected, 1e-10 * expected);
  EXPECT_NEAR(p.e.balls().force[1].x, -expected, 1e-10 * expected);  // tension pulls ball 1 back
  EXPECT_NEAR(p.e.balls().force[0].x, expected, 1e-10 * expected);
  EXPECT_TRUE(cracks.empty());
  // Continue to failure: sigma = kbn u dt n reaches 55 MPa at n = ceil(55e6/(kbn u dt)).
  const int n_break = static_cast<int>(std::ceil(m.bond_tensile_strength / (kbn * u * dt)));
  int n = 100;
  while (cracks.empty() && n < 10 * n_break) p.e.step(), ++n;
  ASSERT_EQ(cracks.size(), 1u);
  EXPECT_EQ(n, n_break);
  EXPECT_EQ(cracks[0].mode, CrackMode::Tensile);
  EXPECT_NEAR(cracks[0].position.x, p.e.balls().x[0].x + 0.5 * (p.e.balls().x[1].x - p.e.balls().x[0].x),
              1e-12);
  EXPECT_EQ(p.e.bond_count(), 0);
}

TEST(BondedPair, PureShearFollowsEq1AndBreaksInShear) {
  Material m;
  Pair p(m, 2e-3);
  const double u = 1e-3, dt = 1e-7;
  const double kbs = m.bond_modulus / (4e-3) / m.bond_kratio, area = kPi * 4e-6;
  const BondState s = drive_bond(p, {}, {0, u, 0}, {}, {}, 10);
  const double expected = kbs * area * u * dt * 10;  // |Fs| on ball 1, opposing its motion (-y)
  EXPECT_NEAR(-s.shear_force.y, expected, 1e-10 * expected);
  EXPECT_NEAR(p.e.balls().force[1].y, -expected, 1e-10 * expected);
  std::vector<Crack> cracks;
  p.e.on_crack = [&](const Crack &c) { cracks.push_back(c); };
  p.e.balls().v[1] = {0, 100 * u, 0};  // shear strength needs ~2.9e-5 m of slip: 2900 steps at 0.1 m/s
  for (int n = 0; n < 10000 && cracks.empty(); ++n) p.e.step();
  ASSERT_EQ(cracks.size(), 1u);
  EXPECT_EQ(cracks[0].mode, CrackMode::Shear);
}

TEST(BondedPair, PureTwistFollowsEq1) {
  Material m;
  Pair p(m, 2e-3);
  const double w = 0.5, dt = 1e-7;  // rad/s, opposite spins about the bond axis
  const double kbs = m.bond_modulus / (4e-3) / m.bond_kratio, polar = 0.5 * kPi * std::pow(2e-3, 4);
  const BondState s = drive_bond(p, {}, {}, {-w, 0, 0}, {w, 0, 0}, 50);
  const double expected = -kbs * polar * 2 * w * dt * 50;
  EXPECT_NEAR(s.twist_moment, expected, 1e-10 * std::fabs(expected));
  EXPECT_NEAR(p.e.balls().torque[1].x, expected, 1e-10 * std::fabs(expected));
  EXPECT_NEAR(p.e.balls().torque[0].x, -expected, 1e-10 * std::fabs(expected));
  EXPECT_NEAR(norm(s.shear_force), 0.0, 1e-20);
}

TEST(BondedPair, PureBendingFollowsEq1) {
  Material m;
  Pair p(m, 2e-3);
  const double w = 0.5, dt = 1e-7;  // opposite spins about z: no shear at the contact, pure bending
  const double kbn = m.bond_modulus / (4e-3), inertia = 0.25 * kPi * std::pow(2e-3, 4);
  const BondState s = drive_bond(p, {}, {}, {0, 0, -w}, {0, 0, w}, 50);
  const double expected = -kbn * inertia * 2 * w * dt * 50;
  EXPECT_NEAR(s.bend_moment.z, expected, 1e-10 * std::fabs(expected));
  EXPECT_NEAR(p.e.balls().torque[1].z, expected, 1e-10 * std::fabs(expected));
  EXPECT_LT(norm(s.shear_force), 1e-10 * std::fabs(s.bend_moment.z) / 2e-3);
}

TEST(BondedPair, SwappingTheBallsChangesNothing) {
  // The same physical pair, stored once as (A, B) and once as (B, A), under a general motion with real
  // masses: forces, torques and trajectories of each physical ball agree to round-off.
  Material m;
  const double ra = 2.0e-3, rb = 2.4e-3;
  const Vec3 xa{0, 0, 0}, xb{ra + rb - 2e-7, 3e-5, -1e-5};
  const Vec3 va{0.01, -0.02, 0.005}, vb{-0.013, 0.007, 0.02}, wa{3, -1, 2}, wb{-2, 4, 1};
  auto build = [&](bool swap) {
    Engine e(m, no_damping());
    no_walls(e);
    if (!swap)
      e.add_ball(xa, ra, 0), e.add_ball(xb, rb, 1);
    else
      e.add_ball(xb, rb, 1), e.add_ball(xa, ra, 0);
    e.install_bonds(1e-9);
    const int a = swap ? 1 : 0, b = 1 - a;
    e.balls().v[a] = va, e.balls().v[b] = vb, e.balls().w[a] = wa, e.balls().w[b] = wb;
    e.set_timestep(0.2 * e.critical_timestep());
    return e;
  };
  Engine e1 = build(false), e2 = build(true);
  for (int s = 0; s < 500; ++s) e1.step(), e2.step();
  auto close = [](const Vec3 &p, const Vec3 &q, double scale) { return norm(p - q) <= 1e-9 * scale; };
  for (int ball = 0; ball < 2; ++ball) {
    const int o = 1 - ball;
    const double fscale = norm(e1.balls().force[ball]) + 1e-30,
                 tscale = norm(e1.balls().torque[ball]) + 1e-30;
    EXPECT_TRUE(close(e1.balls().force[ball], e2.balls().force[o], fscale)) << "force, ball " << ball;
    EXPECT_TRUE(close(e1.balls().torque[ball], e2.balls().torque[o], tscale)) << "torque, ball " << ball;
    EXPECT_TRUE(close(e1.balls().x[ball], e2.balls().x[o], 1e-3));
  }
  EXPECT_EQ(e1.bond_count(), 1);
  EXPECT_GT(norm(e1.balls().force[0]), 0.0);
}

namespace {
// A 3x3x3 cubic cluster of balls bonded (unbreakably) across a small gap, so the frictional part never
// engages, no damping, no walls, with random velocities and spins drawn from `seed`.
Engine bonded_cluster(std::uint64_t seed) {
  Material m;
  m.bond_tensile_strength = m.bond_shear_strength = 1e12;
  Engine e(m, no_damping());
  no_walls(e);
  const double r = 2e-3, gap = 2e-5;
  int id = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        e.add_ball({i * (2 * r + gap), j * (2 * r + gap), k * (2 * r + gap)}, r, id++);
  EXPECT_EQ(e.install_bonds(1.5 * gap), 54);
  std::uint64_t z = seed;
  auto rnd = [&]() {
    z = z * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(z >> 11) * 0x1.0p-53 - 0.5;
  };
  for (std::size_t b = 0; b < e.balls().size(); ++b) {
    e.balls().v[b] = {1e-3 * rnd(), 1e-3 * rnd(), 1e-3 * rnd()};
    e.balls().w[b] = {0.5 * rnd(), 0.5 * rnd(), 0.5 * rnd()};
  }
  return e;
}
}  // namespace

TEST(Energy, UndampedBondedClusterConservesEnergy) {
  // The bonded cluster, no damping: total energy drifts by < 1e-6 relative.
  Engine e = bonded_cluster(12345);
  e.set_timestep(0.05 * e.critical_timestep());
  e.compute_forces();
  const double e0 = e.kinetic_energy() + e.strain_energy();
  // Velocity Verlet conserves a shadow energy: compare window means so the O(dt^2) wobble averages out.
  auto window = [&](int steps) {
    double sum = 0;
    for (int s = 0; s < steps; ++s) e.step(), sum += e.kinetic_energy() + e.strain_energy();
    return sum / steps;
  };
  const double first = window(2000);
  for (int s = 0; s < 20000; ++s) e.step();
  const double last = window(2000);
  EXPECT_LT(std::fabs(last - first) / e0, 1e-6) << "first " << first << " last " << last << " e0 " << e0;
  EXPECT_GT(e.strain_energy(), 0.0);
  EXPECT_EQ(e.bond_count(), 54);
}

TEST(Energy, EqualisedMassesAtTheRapidSchemesFractionStayStableAndFarLighterOnesDoNot) {
  // Engine::equalise_masses(f) at the solver's time step (safety x the critical estimate): the bonded
  // cluster of the energy test with random velocities, no damping. The "rapid" creep scheme's f keeps
  // Gershgorin's bound on the translational stiffness (f >= safety^2 / 2 = 0.32): the energy only wobbles
  // about its start (leapfrog near its limit). f = 0.02 puts the step far past the cluster's stability
  // limit: the energy grows without bound.
  const double rapid = creep_scheme("rapid").mass_fraction;
  ASSERT_GE(rapid, 0.5 * Solver{}.timestep_safety * Solver{}.timestep_safety);
  auto largest_energy_rise = [](double fraction) {
    Engine e = bonded_cluster(777);
    e.choose_timestep();
    const std::vector<double> mass = e.balls().mass;
    e.equalise_masses(fraction);
    for (std::size_t b = 0; b < e.balls().size(); ++b)
      EXPECT_LE(e.balls().mass[b], fraction * mass[b] * (1 + 1e-12));
    e.compute_forces();
    const double e0 = e.kinetic_energy() + e.strain_energy();
    double rise = 1.0;
    for (int s = 0; s < 20000 && rise < 1e6; ++s) {
      e.step();
      rise = std::max(rise, (e.kinetic_energy() + e.strain_energy()) / e0);
    }
    return rise;
  };
  const double stable = largest_energy_rise(rapid), unstable = largest_energy_rise(0.02);
  std::printf("largest energy over its start in 20,000 undamped steps: %.4g at f = %g, %.4g at f = 0.02\n",
              stable, rapid, unstable);
  EXPECT_LT(stable, 1.5);
  EXPECT_GT(unstable, 1e3);
  EXPECT_THROW(largest_energy_rise(0.0), std::invalid_argument);
}

namespace {
// A simple-cubic lattice nx x ny x nz of equal balls, bonded to its 6 neighbours, between platens.
Engine cubic_lattice(const Material &m, int nx, int ny, int nz, double r) {
  Solver s;
  s.threads = 1;
  s.local_damping = 0.7;
  Engine e(m, s);
  int id = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) e.add_ball({(2 * i + 1) * r, (2 * j + 1) * r, (2 * k + 1) * r}, r, id++);
  e.walls().lateral.active = false;
  e.walls().bottom.z = 0;
  e.walls().top.z = 2 * r * nz;
  e.platen_area = 4 * r * r * nx * ny;
  e.install_bonds(1e-12);
  e.set_timestep(0.5 * e.critical_timestep());
  return e;
}
}  // namespace

TEST(Lattice, SimpleCubicAxialModulusMatchesSprings) {
  Material m;
  const double r = 2e-3;
  const int nx = 3, ny = 3, nz = 6;
  Engine e = cubic_lattice(m, nx, ny, nz, r);
  // Move both platens in by a small displacement, then equilibrate.
  const double delta = 1e-7;
  e.walls().bottom.z += delta;
  e.walls().top.z -= delta;
  ASSERT_TRUE(e.equilibrate(1e-9, 400000, 1000));
  const double kn = kPi * r * r * m.contact_modulus / (2 * r);
  const double kbond = m.bond_modulus / (2 * r) * kPi * r * r;
  const double kwall = kPi * r * m.contact_modulus;
  const double kcol = 1.0 / ((nz - 1) / (kn + kbond) + 2.0 / kwall);
  const double height = 2 * r * nz;
  const double expected = kcol * height / (4 * r * r);  // E of the lattice with its platen springs
  const double stress = 0.5 * (e.walls().top.force + e.walls().bottom.force) / e.platen_area;
  const double strain = 2 * delta / height;
  EXPECT_NEAR(stress / strain, expected, 0.01 * expected);
}

TEST(Lattice, EqualisedMassesReachTheSameEquilibriumInFewerSteps) {
  // Engine::equalise_masses (creep holds): every ball gets the mass and inertia at which its own stability
  // bound is the time step over the safety factor, where that is lighter than its true mass. The lattice
  // of the modulus test, squeezed: the equilibrium (platen stress) must not depend on the masses, the
  // relaxation must take fewer steps, and reset_masses must give back the true masses bit for bit.
  Material m;
  const double r = 2e-3;
  const int nx = 3, ny = 3, nz = 6;
  const double delta = 1e-7;
  auto squeezed = [&] {
    Engine e = cubic_lattice(m, nx, ny, nz, r);
    e.walls().bottom.z += delta;
    e.walls().top.z -= delta;
    return e;
  };
  auto settle = [](Engine &e, std::int64_t &steps) {
    const std::int64_t s0 = e.steps();
    const bool ok = e.equilibrate(1e-9, 400000, 10);
    steps = e.steps() - s0;
    return ok;
  };
  Engine plain = squeezed();
  std::int64_t plain_steps = 0;
  ASSERT_TRUE(settle(plain, plain_steps));

  Engine fast = squeezed();
  const std::vector<double> mass = fast.balls().mass, inertia = fast.balls().inertia;
  fast.equalise_masses();
  const double tc = fast.timestep() / Solver{}.timestep_safety;
  EXPECT_NEAR(fast.critical_timestep(), tc, 1e-12 * tc) << "every ball at the same stability margin";
  int lighter = 0;
  for (std::size_t b = 0; b < mass.size(); ++b) {
    EXPECT_LE(fast.balls().mass[b], mass[b]);
    EXPECT_LE(fast.balls().inertia[b], inertia[b]);
    lighter += fast.balls().mass[b] < 0.9 * mass[b];
  }
  EXPECT_GT(lighter, 0);
  std::int64_t fast_steps = 0;
  ASSERT_TRUE(settle(fast, fast_steps));
  auto stress = [&](const Engine &e) {
    return 0.5 * (e.walls().top.force + e.walls().bottom.force) / e.platen_area;
  };
  EXPECT_NEAR(stress(fast), stress(plain), 1e-6 * stress(plain)) << "the same equilibrium";
  EXPECT_LT(fast_steps, plain_steps);
  // A fraction of those masses ("rapid" creep holds): the same equilibrium, in fewer steps still.
  const double f = creep_scheme("rapid").mass_fraction;
  ASSERT_LT(f, 1.0);
  Engine light = squeezed();
  light.equalise_masses(f);
  for (std::size_t b = 0; b < mass.size(); ++b)
    EXPECT_NEAR(light.balls().mass[b], f * fast.balls().mass[b], 1e-15 * fast.balls().mass[b]);
  std::int64_t light_steps = 0;
  ASSERT_TRUE(settle(light, light_steps));
  EXPECT_NEAR(stress(light), stress(plain), 1e-6 * stress(plain)) << "the same equilibrium";
  EXPECT_LT(light_steps, fast_steps);
  std::printf(
      "relaxation to 1e-9: %lld steps with the true masses, %lld with equalised ones, %lld with %g of "
      "those\n",
      static_cast<long long>(plain_steps), static_cast<long long>(fast_steps),
      static_cast<long long>(light_steps), f);
  fast.reset_masses();
  for (std::size_t b = 0; b < mass.size(); ++b) {
    EXPECT_EQ(fast.balls().mass[b], mass[b]);
    EXPECT_EQ(fast.balls().inertia[b], inertia[b]);
  }
}

TEST(Servo, PlatensHoldTheirTarget) {
  // The lattice again, with both platens on servo: the measured stresses settle within 1% of the target.
  Material m;
  const double r = 2e-3;
  Engine e = cubic_lattice(m, 3, 3, 6, r);
  Walls &w = e.walls();
  w.bottom_servo = {true, 2e6};
  w.top_servo = {true, 2e6};
  for (int s = 0; s < 20000; ++s) e.step();
  const double sb = w.bottom.force / e.platen_area, st = w.top.force / e.platen_area;
  EXPECT_NEAR(sb, 2e6, 0.01 * 2e6);
  EXPECT_NEAR(st, 2e6, 0.01 * 2e6);
}

TEST(Servo, SpeedupRaisesOnlyTheCapOnTheWallSpeed) {
  // Engine::set_servo_speedup multiplies Solver::servo_max_velocity. Near the target the servo is not
  // capped: the same motion bit for bit with and without the speedup. Far from it the wall closes at the
  // cap times the speedup.
  Material m;
  const double r = 2e-3, cap = Solver{}.servo_max_velocity;
  Engine plain = cubic_lattice(m, 3, 3, 6, r);
  plain.walls().bottom_servo = {true, 2e6};
  plain.walls().top_servo = {true, 2e6};
  plain.cycle(20000);
  Engine faster = plain;
  faster.set_servo_speedup(3.0);
  EXPECT_EQ(faster.servo_speedup(), 3.0);
  plain.cycle(500);
  faster.cycle(500);
  EXPECT_EQ(faster.walls().top.z, plain.walls().top.z);
  EXPECT_EQ(faster.walls().bottom.z, plain.walls().bottom.z);
  EXPECT_EQ(faster.walls().top.force, plain.walls().top.force);
  ASSERT_LT(std::fabs(plain.walls().top.velocity), cap);
  for (Engine *e : {&plain, &faster}) {
    e->walls().bottom_servo.target_stress = e->walls().top_servo.target_stress = 1e9;  // far above
    e->step();
  }
  EXPECT_DOUBLE_EQ(plain.walls().bottom.velocity, cap);
  EXPECT_DOUBLE_EQ(plain.walls().top.velocity, -cap);
  EXPECT_DOUBLE_EQ(faster.walls().bottom.velocity, 3 * cap);
  EXPECT_DOUBLE_EQ(faster.walls().top.velocity, -3 * cap);
}

namespace {
// Strengths of the bonds of a 14^3 simple-cubic lattice (7,644 bonds) installed with `seed`.
std::vector<std::pair<double, double>> lattice_strengths(const Material &m, std::uint64_t seed) {
  Solver s;
  s.threads = 1;
  Engine e(m, s);
  const double r = 1e-3;
  const int n = 14;
  int id = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) e.add_ball({(2 * i + 1) * r, (2 * j + 1) * r, (2 * k + 1) * r}, r, id++);
  e.walls().lateral.active = e.walls().bottom.active = e.walls().top.active = false;
  e.install_bonds(1e-12, seed);
  std::vector<std::pair<double, double>> out;
  const auto &in = e.interactions();
  for (std::size_t q = 0; q < in.size(); ++q)
    if (in.bonded[q]) out.emplace_back(in.bond[q].tensile_strength, in.bond[q].cohesion);
  return out;
}
}  // namespace

TEST(BondStrength, DrawnFromTruncatedNormalsWithTheMaterialsMeanAndSpread) {
  Material m;
  m.bond_tensile_strength = 55e6, m.bond_tensile_strength_sd = 11e6;
  m.bond_shear_strength = 30e6, m.bond_shear_strength_sd = 3e6;
  m.bond_strength_truncation = 2;
  const auto b = lattice_strengths(m, 7);
  ASSERT_EQ(b.size(), 3u * 14 * 14 * 13);
  double st = 0, sc = 0, st2 = 0, sc2 = 0;
  for (const auto &[t, c] : b) {
    ASSERT_GE(t, 55e6 - 2 * 11e6);
    ASSERT_LE(t, 55e6 + 2 * 11e6);
    ASSERT_GE(c, 30e6 - 2 * 3e6);
    ASSERT_LE(c, 30e6 + 2 * 3e6);
    st += t, sc += c, st2 += t * t, sc2 += c * c;
  }
  const double n = static_cast<double>(b.size());
  const double mt = st / n, mc = sc / n;
  const double sdt = std::sqrt(st2 / n - mt * mt), sdc = std::sqrt(sc2 / n - mc * mc);
  // A normal truncated at +-2 sd keeps its mean; its sd is 0.8796 of the untruncated one.
  const double shrink = 0.8796;
  EXPECT_NEAR(mt, 55e6, 4 * shrink * 11e6 / std::sqrt(n));
  EXPECT_NEAR(mc, 30e6, 4 * shrink * 3e6 / std::sqrt(n));
  EXPECT_NEAR(sdt, shrink * 11e6, 0.04 * shrink * 11e6);
  EXPECT_NEAR(sdc, shrink * 3e6, 0.04 * shrink * 3e6);
  // Seeded: the same seed gives the same bonds, another seed others.
  EXPECT_EQ(lattice_strengths(m, 7), b);
  EXPECT_NE(lattice_strengths(m, 8), b);
}

TEST(BondStrength, NoSpreadGivesEveryBondTheMean) {
  Material m;
  for (const auto &[t, c] : lattice_strengths(m, 1)) {
    ASSERT_EQ(t, m.bond_tensile_strength);
    ASSERT_EQ(c, m.bond_shear_strength);
  }
}

TEST(Threads, AutomaticCountGivesSmallSpecimensFewerThreadsAndAnExplicitCountIsKept) {
  Solver s;
  s.threads = 0;
  Engine automatic(Material{}, s);
  const int cores = automatic.threads();
  ASSERT_GE(cores, 1);
  const std::size_t per = Engine::kBallsPerThread;
  EXPECT_EQ(automatic.threads_for(0), 1);
  EXPECT_EQ(automatic.threads_for(per - 1), 1);
  EXPECT_EQ(automatic.threads_for(2 * per), std::min(2, cores));
  EXPECT_EQ(automatic.threads_for(1000 * per), cores);
  s.threads = 2;
  Engine two(Material{}, s);
#ifdef _OPENMP
  EXPECT_EQ(two.threads_for(1), 2);
  EXPECT_EQ(two.threads_for(1000 * per), 2);
#else
  EXPECT_EQ(two.threads_for(1), 1);
#endif
  two.set_threads(0);
  EXPECT_EQ(two.threads_for(1), 1);
}

// The neighbour search lists every pair of balls closer than their radii plus the skin, once, under the
// ball added first, and the list is sorted by (i, j): on one and on two threads, with the balls stored in
// the order they were added and in cell order. Some balls are crowded into a corner so that cells hold
// many balls, and most radii are near the largest, so that the cells (2 rmax + skin) are barely larger
// than the pairs' reach and pairs across a cell's edges and corners are many (no step is taken: overlaps
// do not matter).
TEST(Neighbours, ListHoldsEveryPairWithinTheSkinOnceSortedByPair) {
  const Material m;
  const Solver s = no_damping();
  const double rmin = m.radius_min, skin = s.skin_factor * rmin;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vec3> x;
  std::vector<double> radius;
  const int n = 3000;
  for (int b = 0; b < n; ++b) {
    const double extent = b < 300 ? 6.0 * rmin : 40.0 * rmin;
    x.push_back({extent * unit(rng), extent * unit(rng), 2.0 * extent * unit(rng)});
    radius.push_back(rmin * (b % 10 == 0 ? 1.0 + 1.5 * unit(rng) : 2.4 + 0.1 * unit(rng)));
  }
  std::vector<std::array<int, 2>> expected;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const double cut = radius[a] + radius[b] + skin;
      if (norm2(x[b] - x[a]) < cut * cut) expected.push_back({a, b});
    }
  ASSERT_GT(expected.size(), 1000u);
  for (int threads : {1, 2})
    for (bool cell_order : {false, true}) {
      Engine e(m, s);
      no_walls(e);
      e.set_threads(threads);
      for (int b = 0; b < n; ++b) e.add_ball(x[b], radius[b], b);
      if (cell_order) e.reorder_for_locality();
      e.compute_forces();
      const auto &in = e.interactions();
      const auto &id = e.balls().id;
      std::vector<std::array<int, 2>> listed;
      for (std::size_t k = 0; k < in.size(); ++k) {
        ASSERT_LT(id[in.i[k]], id[in.j[k]]) << "pair " << k;
        if (k > 0) {
          ASSERT_TRUE(in.i[k - 1] < in.i[k] || (in.i[k - 1] == in.i[k] && in.j[k - 1] < in.j[k])) << k;
        }
        listed.push_back({id[in.i[k]], id[in.j[k]]});
      }
      std::sort(listed.begin(), listed.end());
      EXPECT_EQ(listed, expected) << threads << " thread(s), cell order " << cell_order;
    }
}

// A rebuild of the list changes nothing but the list: a bonded pair pulled apart beyond the skin stays
// listed with its bond, and the pairs it keeps keep their state, bit for bit (an engine whose list is
// rebuilt at a step against one whose list is not).
TEST(Neighbours, RebuildKeepsBondedPairsAndTheStateOfThePairsItKeeps) {
  Material m;
  m.bond_tensile_strength = m.bond_shear_strength = 1e30;
  const double r = m.radius_min;
  auto make = [&] {
    Engine e(m, no_damping());
    no_walls(e);
    e.add_ball({0, 0, 0}, r, 0);
    e.add_ball({2 * r, 0, 0}, r, 1);
    EXPECT_EQ(e.install_bonds(1e-9, 1), 1);
    e.add_ball({0, 10 * r, 0}, r, 2);  // touching ball 3, sheared by its motion: not bonded
    e.add_ball({2 * r - 1e-3 * r, 10 * r, 0}, r, 3);
    e.set_density_scale(1e20);
    e.set_timestep(1e-7);
    e.balls().v[3] = {0, 0.01, 0.002};
    e.balls().v[1] = {1e-3, 0, 0};
    e.cycle(20);
    return e;
  };
  Engine a = make(), b = make();
  ASSERT_EQ(a.interactions().size(), 2u);
  ASSERT_GT(norm(a.interactions().shear_force[1]), 0.0);
  a.add_ball({0, 0, 100 * r}, r, 4);  // far from the others: only makes `a` rebuild its list
  a.set_density_scale(1e20);
  a.step(), b.step();
  const auto &ia = a.interactions(), &ib = b.interactions();
  ASSERT_EQ(ia.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(ia.i[k], ib.i[k]);
    EXPECT_EQ(ia.j[k], ib.j[k]);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(ia.shear_force[k][c], ib.shear_force[k][c]) << k;
      EXPECT_EQ(ia.force[k][c], ib.force[k][c]) << k;
      EXPECT_EQ(ia.bond[k].shear_force[c], ib.bond[k].shear_force[c]) << k;
    }
    EXPECT_EQ(ia.normal_force[k], ib.normal_force[k]) << k;
    EXPECT_EQ(ia.bond[k].normal_force, ib.bond[k].normal_force) << k;
  }
  EXPECT_GT(ia.bond[0].normal_force, 0.0);  // the bond was stretched

  // Ball 1 moved 5 radii away (25 skins; the bond's force is incremental, so this does not stretch it):
  // the next step rebuilds the list, keeps the bond and drops nothing else.
  const BondState before = a.interactions().bond[0];
  a.balls().x[1].x += 5 * r;
  a.step();
  ASSERT_EQ(a.interactions().size(), 2u);
  EXPECT_EQ(a.interactions().i[0], 0);
  EXPECT_EQ(a.interactions().j[0], 1);
  EXPECT_EQ(a.interactions().bonded[0], 1);
  EXPECT_EQ(a.interactions().bond[0].radius, before.radius);
  EXPECT_EQ(a.interactions().bond[0].tensile_strength, before.tensile_strength);
  EXPECT_GT(a.interactions().bond[0].normal_force, 0.0);
}
