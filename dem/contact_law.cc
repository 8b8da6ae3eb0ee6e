#include "dem/contact_law.h"

#include <cmath>

namespace rockcreep::dem {

LinearContactResult linear_contact_update(const LinearContactParams &p, LinearContactState &s,
                                          const ContactKinematics &k) {
  LinearContactResult r;
  if (k.overlap <= 0.0) {  // surfaces apart: no force, the shear spring forgets
    s.shear_force = {};
    return r;
  }
  r.normal_force = p.kn * k.overlap;
  s.shear_force -= p.ks * k.dus;
  // Coulomb: |Fs| <= mu Fn. Sliding scales the shear force back onto the cone.
  const double limit = p.friction * r.normal_force;
  const double fs2 = norm2(s.shear_force);
  if (fs2 > limit * limit) {
    s.shear_force *= (fs2 > 0.0 ? limit / std::sqrt(fs2) : 0.0);
    r.sliding = true;
  }
  return r;
}

double linear_contact_energy(const LinearContactParams &p, double normal_force, const Vec3 &shear_force) {
  double e = 0.0;
  if (p.kn > 0.0) e += 0.5 * normal_force * normal_force / p.kn;
  if (p.ks > 0.0) e += 0.5 * norm2(shear_force) / p.ks;
  return e;
}

BondStress bond_stress(const BondState &s) {
  const BondSection c = bond_section(s.radius);
  BondStress st;
  st.sigma = s.normal_force / c.area + norm(s.bend_moment) * s.radius / c.inertia;
  st.tau = norm(s.shear_force) / c.area + std::fabs(s.twist_moment) * s.radius / c.polar;
  return st;
}

BondBreak bond_update(const BondParams &p, BondState &s, const ContactKinematics &k) {
  const BondSection c = bond_section(s.radius);
  s.normal_force += p.kn_per_area * c.area * k.dun;
  s.shear_force -= (p.ks_per_area * c.area) * k.dus;
  s.twist_moment -= p.ks_per_area * c.polar * k.dtheta_twist;
  s.bend_moment -= (p.kn_per_area * c.inertia) * k.dtheta_bend;
  const BondStress st = bond_stress(s);
  if (st.sigma >= p.tensile_strength) return BondBreak::Tensile;
  if (st.tau >= p.shear_strength) return BondBreak::Shear;
  return BondBreak::None;
}

double bond_energy(const BondParams &p, const BondState &s) {
  const BondSection c = bond_section(s.radius);
  const double kn = p.kn_per_area, ks = p.ks_per_area;
  return 0.5 * s.normal_force * s.normal_force / (kn * c.area) + 0.5 * norm2(s.shear_force) / (ks * c.area) +
         0.5 * s.twist_moment * s.twist_moment / (ks * c.polar) +
         0.5 * norm2(s.bend_moment) / (kn * c.inertia);
}

Vec3 rotate_into_plane(const Vec3 &v, const Vec3 &n, double dphi) {
  const double m2 = norm2(v);
  if (m2 == 0.0) return v;
  Vec3 p = v - dot(v, n) * n;
  const double p2 = norm2(p);
  if (p2 > 0.0) p *= std::sqrt(m2 / p2);
  if (dphi != 0.0) p += dphi * cross(n, p);  // small turn about n; magnitude restored below
  const double q2 = norm2(p);
  if (dphi != 0.0 && q2 > 0.0) p *= std::sqrt(m2 / q2);
  return p;
}

}  // namespace rockcreep::dem
