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

// Advances the shear spring and returns the normal force; the state's shear force is already rotated into
// the current contact plane (see rotate_into_plane). A separated contact (overlap <= 0) carries nothing.
LinearContactResult linear_contact_update(const LinearContactParams &p, LinearContactState &s,
                                          const ContactKinematics &k);

double linear_contact_energy(const LinearContactParams &p, double normal_force, const Vec3 &shear_force);

// --- Parallel bond ---------------------------------------------------------------------------------
// Rbar = lambda min(R1,R2), A = pi Rbar^2, I = pi Rbar^4/4, J = pi Rbar^4/2,
// kbar_n = Ebar*/(R1+R2) (stiffness per unit area), kbar_s = kbar_n/kappabar*.
// Increments (seed Eq. 1, signs for the force on j with Fbn tension-positive):
//   dFbn = kbar_n A dun        dFbs = -kbar_s A dus
//   dMbt = -kbar_s J dtheta_t  dMbb = -kbar_n I dtheta_b
// Peripheral stresses (seed Eq. 2, moment-contribution factor 1):
//   sigma = Fbn/A + |Mbb| Rbar/I   (tension positive)      tau = |Fbs|/A + |Mbt| Rbar/J
// sigma >= sigma_c breaks the bond in tension; otherwise tau >= tau_c breaks it in shear.
struct BondParams {
  double kn_per_area = 0;       // Pa/m
  double ks_per_area = 0;       // Pa/m
  double tensile_strength = 0;  // Pa
  double shear_strength = 0;    // Pa
};

struct BondState {
  double radius = 0;        // m, current Rbar (PSC shrinks it)
  double radius0 = 0;       // m, Rbar at installation
  double normal_force = 0;  // N, tension positive
  Vec3 shear_force;         // N, on j, in the contact plane
  double twist_moment = 0;  // N m, about n, on j
  Vec3 bend_moment;         // N m, on j, in the contact plane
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

BondStress bond_stress(const BondState &s);

// Adds the increments of one step and checks the strength. Returns which criterion the new state meets
// (the state is left as computed; the caller removes a broken bond).
BondBreak bond_update(const BondParams &p, BondState &s, const ContactKinematics &k);

double bond_energy(const BondParams &p, const BondState &s);

// Carries a vector stored in the contact plane along with the plane: removes the component along the new
// normal n, restores the old magnitude, then turns it by the pair's mean spin about n (angle dphi).
Vec3 rotate_into_plane(const Vec3 &v, const Vec3 &n, double dphi);

}  // namespace rockcreep::dem
