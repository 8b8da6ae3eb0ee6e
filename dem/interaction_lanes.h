// The interaction kernel of Engine::interaction_forces on SIMD lanes: a block of up to kLanes consecutive
// interactions evaluated together (8 with AVX-512, 4 with AVX2, 2 with SSE2), with contact_law.h's linear
// contact and parallel bond written lane-wise and their branches as masks. A block is the unit of work
// whatever the thread count, and the lanes of a short last block repeat its first interaction without being
// stored, so every interaction is computed by the same operations on any number of threads (test_dem's
// Determinism tests); InteractionKernel.EveryLaneGivesWhatTheScalarLawsGive checks the lanes against the
// scalar laws. GCC fuses a * b + c into one rounding (FMA) wherever it sees fit (-ffp-contract=fast, its
// default even under -std=c++17), so a reshaped kernel can change results in the last bits though its
// expressions are the same: compare a run's positions bit for bit before and after such a change.
#pragma once

#include <experimental/simd>

#include "dem/vec3.h"

namespace rockcreep::dem::lanes {

namespace stdx = std::experimental;
using Real = stdx::native_simd<double>;
using Mask = Real::mask_type;
constexpr int kLanes = static_cast<int>(Real::size());

// The helpers are forced inline: a call that passes vectors by value costs more than the arithmetic.
#define ROCKCREEP_LANE_INLINE [[gnu::always_inline]] inline

// Lane-wise choice: a where m holds, b elsewhere.
ROCKCREEP_LANE_INLINE Real select(const Mask &m, const Real &a, const Real &b) {
  Real r = b;
  stdx::where(m, r) = a;
  return r;
}

struct V3 {
  Real x, y, z;
};
ROCKCREEP_LANE_INLINE V3 operator+(const V3 &a, const V3 &b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
ROCKCREEP_LANE_INLINE V3 operator-(const V3 &a, const V3 &b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
ROCKCREEP_LANE_INLINE V3 operator*(const Real &s, const V3 &a) { return {s * a.x, s * a.y, s * a.z}; }
ROCKCREEP_LANE_INLINE Real dot(const V3 &a, const V3 &b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
ROCKCREEP_LANE_INLINE V3 cross(const V3 &a, const V3 &b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
ROCKCREEP_LANE_INLINE Real norm2(const V3 &a) { return dot(a, a); }
ROCKCREEP_LANE_INLINE V3 select(const Mask &m, const V3 &a, const V3 &b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}
inline Vec3 lane(const V3 &v, int l) { return {v.x[l], v.y[l], v.z[l]}; }

// Lane l reads at(l); lanes from `count` on repeat lane 0.
template <class F>
ROCKCREEP_LANE_INLINE Real gather(int count, F at) {
  return Real([&](auto l) { return at(static_cast<int>(l) < count ? static_cast<int>(l) : 0); });
}
template <class F>
ROCKCREEP_LANE_INLINE V3 gather3(int count, F at) {
  return {gather(count, [&](int l) { return at(l).x; }), gather(count, [&](int l) { return at(l).y; }),
          gather(count, [&](int l) { return at(l).z; })};
}

// contact_law.h's rotate_into_plane lane-wise (a zero vector stays zero).
ROCKCREEP_LANE_INLINE V3 rotate_into_plane(const V3 &v, const V3 &n, const Real &dphi) {
  const Real m2 = norm2(v);
  const Real vn = dot(v, n);
  const V3 p = v - vn * n;
  const Real safe_m2 = select(m2 > 0.0, m2, Real(1.0));
  const Real scale = 1.0 + 0.5 * (vn * vn / safe_m2 - dphi * dphi);
  return scale * (p + dphi * cross(n, p));
}

#undef ROCKCREEP_LANE_INLINE

}  // namespace rockcreep::dem::lanes
