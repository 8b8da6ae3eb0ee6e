// The engine's interaction kernel (dem/interaction_lanes.h: the laws on SIMD lanes) against contact_law.h's
// scalar laws, interaction by interaction: on many independent pairs with scattered gaps, bonds, strengths,
// velocities and spins, one step of the engine gives each pair the force, torques and contact and bond
// states that the scalar laws give from the same inputs, and breaks the same bonds in the same mode.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "dem/contact_law.h"
#include "dem/engine.h"

using namespace rockcreep::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;

struct Expected {
  Vec3 force, torque_i, torque_j, contact_shear;
  double contact_normal = 0;
  BondBreak broken = BondBreak::None;
  BondState bond;
  // Sizes of the terms summed (the tolerances scale with them: the bond's and the contact's normal forces
  // nearly cancel in many pairs).
  double force_scale = 0, torque_scale = 0;
};

// One interaction as the scalar laws evaluate it; x, v, w the kinematics the step used.
Expected scalar_interaction(const Material &mat, const BondParams &defaults, const Interactions &before,
                            std::size_t k, const Balls &balls, double dt) {
  Expected out;
  const auto i = before.i[k], j = before.j[k];
  const Vec3 dx = balls.x[j] - balls.x[i];
  const double ri = balls.radius[i], rj = balls.radius[j], rsum = ri + rj;
  const bool bonded = before.bonded[k];
  if (!bonded && norm2(dx) >= rsum * rsum) return out;
  const double d = norm(dx);
  const Vec3 n = (1.0 / d) * dx;
  ContactKinematics kin;
  kin.normal = n;
  kin.overlap = rsum - d;
  const double li = ri - 0.5 * kin.overlap, lj = rj - 0.5 * kin.overlap;
  const Vec3 &vi = balls.v[i], &vj = balls.v[j], &wi = balls.w[i], &wj = balls.w[j];
  const Vec3 vrel = (vj - lj * cross(wj, n)) - (vi + li * cross(wi, n));
  const double vn = dot(vrel, n);
  kin.dun = vn * dt;
  kin.dus = dt * (vrel - vn * n);
  const Vec3 wrel = wj - wi;
  kin.dtheta_twist = dot(wrel, n) * dt;
  kin.dtheta_bend = dt * (wrel - dot(wrel, n) * n);
  const double dphi = 0.5 * dot(wi + wj, n) * dt;
  Vec3 f{}, moment{};
  if (kin.overlap > 0.0) {
    LinearContactParams lp;
    lp.kn = kPi * std::min(ri, rj) * std::min(ri, rj) * mat.contact_modulus / rsum;
    lp.ks = lp.kn / mat.contact_kratio;
    lp.friction = mat.friction;
    LinearContactState ls{rotate_into_plane(before.shear_force[k], n, dphi)};
    const auto r = linear_contact_update(lp, ls, kin);
    out.contact_shear = ls.shear_force;
    out.contact_normal = r.normal_force;
    f = r.normal_force * n + ls.shear_force;
  }
  if (bonded) {
    BondState s = before.bond[k];
    s.shear_force = rotate_into_plane(s.shear_force, n, dphi);
    s.bend_moment = rotate_into_plane(s.bend_moment, n, dphi);
    BondParams bp = defaults;
    bp.kn_per_area = mat.bond_modulus / rsum;
    bp.ks_per_area = bp.kn_per_area / mat.bond_kratio;
    out.broken = bond_update(bp, s, kin);
    out.force_scale = std::fabs(s.normal_force) + norm(s.shear_force);
    out.torque_scale = std::fabs(s.twist_moment) + norm(s.bend_moment);
    if (out.broken == BondBreak::None) {
      out.bond = s;
      f += s.shear_force - s.normal_force * n;
      moment = s.twist_moment * n + s.bend_moment;
    }
  }
  out.force_scale += out.contact_normal + norm(out.contact_shear) + 1e-9;
  out.torque_scale += rsum * out.force_scale;
  out.force = f;
  out.torque_i = -li * cross(n, f) - moment;
  out.torque_j = -lj * cross(n, f) + moment;
  return out;
}

void expect_close(const Vec3 &a, const Vec3 &b, double scale, const char *what, std::size_t k) {
  const double tol = 1e-12 * scale + 1e-300;
  EXPECT_NEAR(a.x, b.x, tol) << what << " of interaction " << k;
  EXPECT_NEAR(a.y, b.y, tol) << what << " of interaction " << k;
  EXPECT_NEAR(a.z, b.z, tol) << what << " of interaction " << k;
}
}  // namespace

TEST(InteractionKernel, EveryLaneGivesWhatTheScalarLawsGive) {
  // Weak bonds with scattered strengths (each its own) and a low friction, so that one step breaks bonds in
  // tension and in shear and slides contacts.
  Material mat;
  mat.bond_tensile_strength = 2e6, mat.bond_shear_strength = 3e6;
  mat.bond_tensile_strength_sd = 0.7e6, mat.bond_shear_strength_sd = 1e6;
  mat.friction = 0.02;
  Solver solver;
  solver.local_damping = 0.0;
  solver.threads = 1;
  Engine e(mat, solver);
  e.walls().bottom.active = e.walls().top.active = e.walls().lateral.active = false;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto unit = [&] {
    const double z = 2 * u(rng) - 1, a = 2 * kPi * u(rng), s = std::sqrt(1 - z * z);
    return Vec3{s * std::cos(a), s * std::sin(a), z};
  };
  // 403 pairs 20 mm apart (a last, short block of lanes): gaps from 6% overlap to 12% apart.
  const int pairs = 403;
  for (int p = 0; p < pairs; ++p) {
    const double r1 = 1.5e-3 + 1.5e-3 * u(rng), r2 = 1.5e-3 + 1.5e-3 * u(rng);
    const double gap = (-0.06 + 0.18 * u(rng)) * std::min(r1, r2);
    const Vec3 a{0.02 * p, 0, 0};
    e.add_ball(a, r1, 2 * p);
    e.add_ball(a + (r1 + r2 + gap) * unit(), r2, 2 * p + 1);
  }
  e.set_density_scale(1e20);  // the step's kicks leave the prescribed velocities as they are
  e.set_timestep(1e-7);
  e.install_bonds(0.04 * 1.5e-3, 11);
  // Velocities and spins over five decades, so that some bonds break in tension or shear, some contacts
  // slide and most do neither.
  for (std::size_t b = 0; b < e.balls().size(); ++b) {
    e.balls().v[b] = std::pow(10.0, -4 + 5 * u(rng)) * unit();
    e.balls().w[b] = std::pow(10.0, -2 + 5 * u(rng)) * unit();
  }
  // Stored springs as a run would have them: a few steps first, then a bond broken in every tenth pair so
  // that touching unbonded pairs are among them.
  for (int s = 0; s < 3; ++s) e.step();
  for (std::size_t k = 0; k < e.interactions().size(); k += 10) e.break_bond(k, BondBreak::Tensile);
  const Interactions before = e.interactions();
  ASSERT_GE(before.size(), static_cast<std::size_t>(pairs - 5));
  std::vector<Crack> cracks;
  e.on_crack = [&cracks](const Crack &c) { cracks.push_back(c); };
  e.step();
  const Interactions &after = e.interactions();
  ASSERT_EQ(after.size(), before.size());  // no neighbour rebuild in between

  int bonded = 0, touching_unbonded = 0, apart = 0, sliding = 0, broken_tensile = 0, broken_shear = 0;
  for (std::size_t k = 0; k < before.size(); ++k) {
    const Expected x = scalar_interaction(mat, e.bond_params(), before, k, e.balls(), e.timestep());
    const double fscale = x.force_scale, tscale = x.torque_scale;
    expect_close(after.force[k], x.force, fscale, "force", k);
    expect_close(after.torque_i[k], x.torque_i, tscale, "torque on i", k);
    expect_close(after.torque_j[k], x.torque_j, tscale, "torque on j", k);
    expect_close(after.shear_force[k], x.contact_shear, fscale, "contact shear force", k);
    EXPECT_NEAR(after.normal_force[k], x.contact_normal, 1e-12 * fscale) << k;
    EXPECT_EQ(after.bonded[k] != 0, before.bonded[k] && x.broken == BondBreak::None) << k;
    if (before.bonded[k] && x.broken == BondBreak::None) {
      const BondState &s = after.bond[k], &t = x.bond;
      const double bscale = std::fabs(t.normal_force) + norm(t.shear_force) + 1e-9;
      const double mscale = std::fabs(t.twist_moment) + norm(t.bend_moment) + 1e-15;
      EXPECT_NEAR(s.normal_force, t.normal_force, 1e-12 * bscale) << k;
      expect_close(s.shear_force, t.shear_force, bscale, "bond shear force", k);
      EXPECT_NEAR(s.twist_moment, t.twist_moment, 1e-12 * mscale) << k;
      expect_close(s.bend_moment, t.bend_moment, mscale, "bond bending moment", k);
      EXPECT_EQ(s.radius, t.radius) << k;
      EXPECT_EQ(s.tensile_strength, t.tensile_strength) << k;
    } else if (before.bonded[k]) {
      EXPECT_EQ(after.bond[k].radius, 0.0) << k;  // a broken bond is cleared
    }
    const Vec3 dx = e.balls().x[before.j[k]] - e.balls().x[before.i[k]];
    const double rsum = e.balls().radius[before.i[k]] + e.balls().radius[before.j[k]];
    bonded += before.bonded[k];
    touching_unbonded += !before.bonded[k] && norm2(dx) < rsum * rsum;
    apart += !before.bonded[k] && norm2(dx) >= rsum * rsum;
    sliding += x.contact_normal > 0 && norm(x.contact_shear) >= mat.friction * x.contact_normal * (1 - 1e-12);
    if (x.broken != BondBreak::None) {  // cracks come in interaction order
      const std::size_t c = static_cast<std::size_t>(broken_tensile + broken_shear);
      ASSERT_LT(c, cracks.size()) << k;
      EXPECT_EQ(cracks[c].ball_i, e.balls().id[before.i[k]]) << k;
      EXPECT_EQ(cracks[c].ball_j, e.balls().id[before.j[k]]) << k;
      EXPECT_EQ(cracks[c].mode, x.broken == BondBreak::Tensile ? CrackMode::Tensile : CrackMode::Shear) << k;
      EXPECT_EQ(cracks[c].bond_radius, before.bond[k].radius) << k;
    }
    broken_tensile += x.broken == BondBreak::Tensile;
    broken_shear += x.broken == BondBreak::Shear;
  }
  EXPECT_EQ(cracks.size(), static_cast<std::size_t>(broken_tensile + broken_shear));
  // The sample covers every branch of the laws.
  EXPECT_GT(bonded, 100);
  EXPECT_GT(touching_unbonded, 5);
  EXPECT_GT(apart, 5);
  EXPECT_GT(sliding, 3);
  EXPECT_GT(broken_tensile, 1);
  EXPECT_GT(broken_shear, 1);
  std::printf("bonded %d, touching unbonded %d, apart %d, sliding %d, broken in tension %d, in shear %d\n",
              bonded, touching_unbonded, apart, sliding, broken_tensile, broken_shear);
}
