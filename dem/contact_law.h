// Linear frictional contact (PFC's linear model, 3D) and the parallel bond (PFC's linear parallel-bond
// model; seed Eqs. 1-2; Potyondy & Cundall 2004). Each law is a pure function of a plain struct: it knows
// nothing of neighbour lists, walls or threads (STYLE.md 6-7), so a test can evaluate one contact alone.
//
// Frame and signs. A contact joins ball i ("first") and ball j ("second"); n is the unit normal from the
// centre of i to the centre of j. Every stored force or moment is the one acting ON BALL j; ball i gets
// the opposite. Relative motion is that of j with respect to i at the contact point. Scalars:
//   linear normal force Fn >= 0 is compression (pushes j along +n);
//   bond normal force  Fbn > 0 is TENSION (pulls j along -n), as PFC states the bond stress.
// Swapping i and j flips n, every stored vector and the relative motion together, so the forces on the two
// physical balls do not change (tested).
#pragma once

#include <algorithm>
#include <cmath>

#include "dem/vec3.h"

namespace rockcreep::dem {

// Relative kinematics of one contact over one time step dt.
struct ContactKinematics {
  Vec3 normal;              // unit, i -> j
  double overlap = 0;       // m, R_i + R_j - d (> 0 when the surfaces overlap), or R - distance for walls
  double dun = 0;           // m, normal relative displacement increment, > 0 separating
  Vec3 dus;                 // m, shear relative displacement increment (in the contact plane)
  double dtheta_twist = 0;  // rad, relative rotation increment about n
  Vec3 dtheta_bend;         // rad, relative rotation increment in the contact plane
};

// --- Linear frictional contact -----------------------------------------------------------------------
// kn = A E*/L, ks = kn/kappa*; A = pi min(R1,R2)^2, L = R1 + R2 (ball-wall: A = pi R^2, L = R).
// Fn = kn * overlap (compression only); Fs += -ks dus, then |Fs| <= mu Fn (Coulomb slip).
struct LinearContactParams {
  double kn = 0;        // N/m
  double ks = 0;        // N/m
  double friction = 0;  // mu
};

struct LinearContactState {
  Vec3 shear_force;  // N, on j, in the contact plane
};

struct LinearContactResult {
  double normal_force = 0;  // N, >= 0 compression
  bool sliding = false;
};

// --- Parallel bond ---------------------------------------------------------------------------------
// Rbar = lambda min(R1,R2), A = pi Rbar^2, I = pi Rbar^4/4, J = pi Rbar^4/2,
// kbar_n = Ebar*/(R1+R2) (stiffness per unit area), kbar_s = kbar_n/kappabar*.
// Increments (seed Eq. 1, signs for the force on j with Fbn tension-positive):
//   dFbn = kbar_n A dun        dFbs = -kbar_s A dus
//   dMbt = -kbar_s J dtheta_t  dMbb = -kbar_n I dtheta_b
// Peripheral stresses (seed Eq. 2, moment-contribution factor 1):
//   sigma = Fbn/A + |Mbb| Rbar/I   (tension positive)      tau = |Fbs|/A + |Mbt| Rbar/J
// sigma >= sigma_c breaks the bond in tension; otherwise tau >= tau_c breaks it in shear, where
//   tau_c = c - sigma_n tan(phi),   sigma_n = min(Fbn/A, sigma_c)   (PFC5 linearpbond; tension positive),
// c the cohesion and phi the bond friction angle (phi = 0: tau_c = c, the PFC4 form of seed Table 2).
// Each bond may carry its own sigma_c and c (strength scatter); zero there means the BondParams' value.
struct BondParams {
  double kn_per_area = 0;       // Pa/m
  double ks_per_area = 0;       // Pa/m
  double tensile_strength = 0;  // Pa, sigma_c of a bond that carries none of its own
  double shear_strength = 0;    // Pa, cohesion c of a bond that carries none of its own
  double friction_tan = 0;      // tan(phi), phi the bond friction angle
};

struct BondState {
  double radius = 0;            // m, current Rbar (PSC shrinks it)
  double radius0 = 0;           // m, Rbar at installation
  double normal_force = 0;      // N, tension positive
  Vec3 shear_force;             // N, on j, in the contact plane
  double twist_moment = 0;      // N m, about n, on j
  Vec3 bend_moment;             // N m, on j, in the contact plane
  double tensile_strength = 0;  // Pa, this bond's sigma_c (0: BondParams::tensile_strength)
  double cohesion = 0;          // Pa, this bond's c (0: BondParams::shear_strength)
  // PSC's record of this bond's last corrosion (dem/psc.h, psc_stress_path): its stress and radius when
  // that creep step began; 0 when it did not corrode in the last creep step.
  double creep_sigma = 0;   // Pa
  double creep_radius = 0;  // m
};

enum class BondBreak { None = 0, Tensile = 1, Shear = 2 };

struct BondSection {
  double area, inertia, polar;  // A, I, J
};
inline BondSection bond_section(double radius) {
  const double pi = 3.14159265358979323846;
  const double r2 = radius * radius;
  return {pi * r2, 0.25 * pi * r2 * r2, 0.5 * pi * r2 * r2};
}

struct BondStress {
  double sigma = 0;  // Pa, max tensile stress on the periphery (tension positive)
  double tau = 0;    // Pa, max shear stress on the periphery
};

// The strengths one bond has: its own where it carries them, the parameters' otherwise.
struct BondStrength {
  double tensile = 0;   // Pa, sigma_c
  double cohesion = 0;  // Pa, c
};
inline BondStrength bond_strength(const BondState &s, double tensile_default, double cohesion_default) {
  return {s.tensile_strength > 0.0 ? s.tensile_strength : tensile_default,
          s.cohesion > 0.0 ? s.cohesion : cohesion_default};
}
inline BondStrength bond_strength(const BondParams &p, const BondState &s) {
  return bond_strength(s, p.tensile_strength, p.shear_strength);
}

// Shear strength tau_c = c - min(normal_stress, sigma_c) tan(phi) of a bond whose normal force over its
// area is normal_stress (tension positive).
inline double bond_shear_strength(const BondStrength &b, double friction_tan, double normal_stress) {
  return b.cohesion - std::min(normal_stress, b.tensile) * friction_tan;
}

// --- Definitions (inline: they sit in the innermost loop) ---

// Advances the shear spring and returns the normal force; the state's shear force is already rotated into
// the current contact plane (see rotate_into_plane). A separated contact (overlap <= 0) carries nothing.
inline LinearContactResult linear_contact_update(const LinearContactParams &p, LinearContactState &s,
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

inline double linear_contact_energy(const LinearContactParams &p, double normal_force,
                                    const Vec3 &shear_force) {
  double e = 0.0;
  if (p.kn > 0.0) e += 0.5 * normal_force * normal_force / p.kn;
  if (p.ks > 0.0) e += 0.5 * norm2(shear_force) / p.ks;
  return e;
}

inline BondStress bond_stress(const BondState &s) {
  const BondSection c = bond_section(s.radius);
  BondStress st;
  st.sigma = s.normal_force / c.area + norm(s.bend_moment) * s.radius / c.inertia;
  st.tau = norm(s.shear_force) / c.area + std::fabs(s.twist_moment) * s.radius / c.polar;
  return st;
}

// Adds the increments of one step and checks the strength. Returns which criterion the new state meets
// (the state is left as computed; the caller removes a broken bond).
inline BondBreak bond_update(const BondParams &p, BondState &s, const ContactKinematics &k) {
  const BondSection c = bond_section(s.radius);
  s.normal_force += p.kn_per_area * c.area * k.dun;
  s.shear_force -= (p.ks_per_area * c.area) * k.dus;
  s.twist_moment -= p.ks_per_area * c.polar * k.dtheta_twist;
  s.bend_moment -= (p.kn_per_area * c.inertia) * k.dtheta_bend;
  // Strength checks of Eq. 2 without square roots: sigma >= sigma_c <=> |Mb| R/I >= sigma_c - Fn/A, and
  // tau >= tau_c <=> |Fs|/A >= tau_c - |Mt| R/J; both sides squared where the right one is positive.
  const BondStrength b = bond_strength(p, s);
  const double normal_stress = s.normal_force / c.area;
  const double rem_t = b.tensile - normal_stress;
  const double mb = s.radius / c.inertia;
  if (rem_t <= 0.0 || norm2(s.bend_moment) * mb * mb >= rem_t * rem_t) return BondBreak::Tensile;
  const double rem_s =
      bond_shear_strength(b, p.friction_tan, normal_stress) - std::fabs(s.twist_moment) * s.radius / c.polar;
  if (rem_s <= 0.0 || norm2(s.shear_force) >= rem_s * rem_s * c.area * c.area) return BondBreak::Shear;
  return BondBreak::None;
}

inline double bond_energy(const BondParams &p, const BondState &s) {
  const BondSection c = bond_section(s.radius);
  const double kn = p.kn_per_area, ks = p.ks_per_area;
  return 0.5 * s.normal_force * s.normal_force / (kn * c.area) + 0.5 * norm2(s.shear_force) / (ks * c.area) +
         0.5 * s.twist_moment * s.twist_moment / (ks * c.polar) +
         0.5 * norm2(s.bend_moment) / (kn * c.inertia);
}

// Carries a vector stored in the contact plane along with the plane: removes the component along the new
// normal n, restores the old magnitude, then turns it by the pair's mean spin about n (angle dphi).
inline Vec3 rotate_into_plane(const Vec3 &v, const Vec3 &n, double dphi) {
  // Projection p = v - (v.n) n, turn q = p + dphi n x p (|q|^2 = |p|^2 (1 + dphi^2) since n x p is
  // orthogonal to p with the same length), then the magnitude restored: q |v|/|q|. Per step (v.n)/|v| and
  // dphi are O(1e-4) or less, so the factor |v|/|q| = (1 - (v.n)^2/|v|^2)^(-1/2) (1 + dphi^2)^(-1/2) is
  // taken to second order, 1 + (v.n)^2/(2|v|^2) - dphi^2/2, with an error O(1e-16): no square root.
  const double m2 = norm2(v);
  if (m2 == 0.0) return v;
  const double vn = dot(v, n);
  const Vec3 p = v - vn * n;
  const double scale = 1.0 + 0.5 * (vn * vn / m2 - dphi * dphi);
  return scale * (p + dphi * cross(n, p));
}

}  // namespace rockcreep::dem
