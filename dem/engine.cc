#include "dem/engine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dem/interaction_lanes.h"
#include "dem/random.h"
#include "dem/run.h"

namespace rockcreep::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

inline double sgn(double v) { return (v > 0.0) - (v < 0.0); }

// Inside a parallel region: this thread's number in the team and the team's size (0 and 1 without OpenMP).
inline int thread_number() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
inline int team_size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

// Cundall local damping of one component: F - alpha |F| sign(v).
inline double damped(double f, double v, double alpha) { return f - alpha * std::fabs(f) * sgn(v); }

int thread_count(int requested) {
#ifdef _OPENMP
  return requested > 0 ? requested : omp_get_max_threads();
#else
  (void)requested;
  return 1;
#endif
}
}  // namespace

Engine::Engine(const Material &material, const Solver &solver) : mat_(material), solver_(solver) {
  bond_.kn_per_area = 0;  // depends on R1+R2: set per bond (see bond_params / interaction_forces)
  bond_.tensile_strength = mat_.bond_tensile_strength;
  bond_.shear_strength = mat_.bond_shear_strength;
  bond_.friction_tan = std::tan(mat_.bond_friction_angle);
  skin_ = solver_.skin_factor * mat_.radius_min;
  density_scale_ = solver_.density_scale;
  set_threads(solver_.threads);
}

void Engine::set_threads(int n) {
  threads_ = thread_count(n);
  auto_threads_ = n <= 0;
}

void Engine::set_creep_parameters(const Material &m) {
  mat_.psc_beta1 = m.psc_beta1;
  mat_.psc_beta2 = m.psc_beta2;
  mat_.psc_activation_stress = m.psc_activation_stress;
  mat_.reference_ucs = m.reference_ucs;
}

int Engine::size_cap(std::size_t balls) const {
  const auto by_size = static_cast<int>(std::min<std::size_t>(balls / kBallsPerThread, 1 << 20));
  return std::max(1, std::min(threads_, by_size));
}

int Engine::threads_for(std::size_t balls) const {
  if (!auto_threads_) return threads_;
  const int cap = size_cap(balls);
  return governed_team_ > 0 ? std::min(governed_team_, cap) : cap;
}

// ---------------------------------------------------------------------------------------------------
// Parameters
// ---------------------------------------------------------------------------------------------------
BondParams Engine::bond_params() const { return bond_; }

LinearContactParams Engine::ball_contact_params(double ra, double rb) const {
  const double rmin = std::min(ra, rb);
  LinearContactParams p;
  p.kn = kPi * rmin * rmin * mat_.contact_modulus / (ra + rb);
  p.ks = p.kn / mat_.contact_kratio;
  p.friction = mat_.friction;
  return p;
}

LinearContactParams Engine::wall_contact_params(double r, double friction) const {
  LinearContactParams p;
  p.kn = kPi * r * mat_.contact_modulus;  // A E*/L with A = pi r^2, L = r
  p.ks = p.kn / mat_.contact_kratio;
  p.friction = friction;
  return p;
}

// ---------------------------------------------------------------------------------------------------
// Set-up
// ---------------------------------------------------------------------------------------------------
void Engine::add_ball(const Vec3 &x, double radius, std::int32_t id) {
  balls_.x.push_back(x);
  balls_.v.push_back({});
  balls_.w.push_back({});
  balls_.force.push_back({});
  balls_.torque.push_back({});
  balls_.radius.push_back(radius);
  balls_.mass.push_back(0);
  balls_.inertia.push_back(0);
  balls_.id.push_back(id);
  for (int w = 0; w < 3; ++w) {
    wall_shear_[w].push_back({});
    wall_normal_[w].push_back(0);
    wall_kn_[w].push_back(0);
  }
  set_radius(balls_.size() - 1, radius);
  if (!logical_.empty()) {  // last in the logical order too
    logical_.push_back(static_cast<std::int32_t>(balls_.size() - 1));
    stored_at_.push_back(static_cast<std::int32_t>(balls_.size() - 1));
  }
  need_rebuild_ = true;
}

void Engine::set_radius(std::size_t b, double radius) {
  radius_growth_ = std::max(radius_growth_, radius - balls_.radius[b]);
  if (radius_growth_ > 0.5 * skin_) need_rebuild_ = true;
  forces_valid_ = false;
  balls_.radius[b] = radius;
  const double m = density_scale_ * mat_.density * 4.0 / 3.0 * kPi * radius * radius * radius;
  balls_.mass[b] = m;
  balls_.inertia[b] = 0.4 * m * radius * radius;
}

void Engine::scale_radii(double factor) {
  for (std::size_t b = 0; b < balls_.size(); ++b) set_radius(b, balls_.radius[b] * factor);
}

void Engine::set_density_scale(double s) {
  const double f = s / density_scale_;
  density_scale_ = s;
  for (std::size_t b = 0; b < balls_.size(); ++b) {
    balls_.mass[b] *= f;
    balls_.inertia[b] *= f;
  }
}

void Engine::set_friction(double ball, double platen, double lateral_wall) {
  mat_.friction = ball;
  mat_.platen_friction = platen;
  mat_.lateral_wall_friction = lateral_wall;
}

double Engine::max_radius() const {
  double r = 0;
  for (double ri : balls_.radius) r = std::max(r, ri);
  return r;
}

void Engine::remove_balls(const std::vector<std::uint8_t> &remove) {
  const std::size_t n = balls_.size();
  std::vector<std::int32_t> new_index(n, -1);
  std::size_t m = 0;
  for (std::size_t b = 0; b < n; ++b)
    if (!remove[b]) new_index[b] = static_cast<std::int32_t>(m++);
  auto compact = [&](auto &vec) {
    std::size_t out = 0;
    for (std::size_t b = 0; b < n; ++b)
      if (!remove[b]) vec[out++] = vec[b];
    vec.resize(out);
  };
  compact(balls_.x), compact(balls_.v), compact(balls_.w), compact(balls_.force), compact(balls_.torque);
  compact(balls_.radius), compact(balls_.mass), compact(balls_.inertia), compact(balls_.id);
  for (int w = 0; w < 3; ++w) compact(wall_shear_[w]), compact(wall_normal_[w]), compact(wall_kn_[w]);
  if (!logical_.empty()) {  // the kept balls keep their logical order
    std::vector<std::int32_t> logical(m), stored_at(m);
    std::int32_t q = 0;
    for (std::size_t p = 0; p < n; ++p) {
      const std::size_t b = stored_at_[p];
      if (remove[b]) continue;
      logical[new_index[b]] = q, stored_at[q] = new_index[b], ++q;
    }
    logical_ = std::move(logical), stored_at_ = std::move(stored_at);
  }
  // Interactions of kept pairs survive with their state; indices are renumbered (order is preserved, so
  // the list stays sorted by (i, j)).
  Interactions kept;
  for (std::size_t k = 0; k < inter_.size(); ++k) {
    const auto a = new_index[inter_.i[k]], b = new_index[inter_.j[k]];
    if (a < 0 || b < 0) continue;
    kept.i.push_back(a), kept.j.push_back(b);
    kept.shear_force.push_back(inter_.shear_force[k]);
    kept.normal_force.push_back(inter_.normal_force[k]);
    kept.bonded.push_back(inter_.bonded[k]);
    kept.bond.push_back(inter_.bond[k]);
    kept.force.push_back(inter_.force[k]);
    kept.torque_i.push_back(inter_.torque_i[k]);
    kept.torque_j.push_back(inter_.torque_j[k]);
  }
  inter_ = std::move(kept);
  build_interaction_order();
  need_rebuild_ = true;
  forces_valid_ = false;
}

std::vector<std::size_t> Engine::cell_order() const {
  const std::size_t n = balls_.size();
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto &p : balls_.x) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const double h = 2.0 * max_radius();
  auto cell = [&](const Vec3 &p, int axis) {
    return static_cast<std::int64_t>(std::floor((p[axis] - lo[axis]) / h));
  };
  const std::int64_t nx = cell(hi, 0) + 1, ny = cell(hi, 1) + 1;
  std::vector<std::int64_t> key(n);
  for (std::size_t b = 0; b < n; ++b) {
    const auto &p = balls_.x[b];
    key[b] = (cell(p, 2) * ny + cell(p, 1)) * nx + cell(p, 0);
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return key[a] < key[b]; });
  return order;
}

void Engine::sort_spatially() {
  restore_order();
  const std::size_t n = balls_.size();
  if (n == 0) return;
  const std::vector<std::size_t> order = cell_order();
  for (std::size_t k = 0; k < inter_.size(); ++k)
    if (inter_.bonded[k]) throw std::logic_error("sort_spatially: call before install_bonds");
  inter_ = Interactions{};  // unbonded contact state is rebuilt on the next step
  x_at_build_.clear();
  permute_balls(order, {});
  need_rebuild_ = true;
  forces_valid_ = false;
}

void Engine::permute_balls(const std::vector<std::size_t> &order, std::vector<std::int32_t> logical) {
  const std::size_t n = balls_.size();
  auto permute = [&](auto &vec) {
    if (vec.size() != n) return;
    auto copy = vec;
    for (std::size_t b = 0; b < n; ++b) vec[b] = copy[order[b]];
  };
  permute(balls_.x), permute(balls_.v), permute(balls_.w), permute(balls_.force), permute(balls_.torque);
  permute(balls_.radius), permute(balls_.mass), permute(balls_.inertia), permute(balls_.id);
  for (int w = 0; w < 3; ++w) permute(wall_shear_[w]), permute(wall_normal_[w]), permute(wall_kn_[w]);
  permute(x_at_build_);
  std::vector<std::int32_t> new_index(n);
  for (std::size_t b = 0; b < n; ++b) new_index[order[b]] = static_cast<std::int32_t>(b);
  const std::size_t m = inter_.size();
  for (std::size_t k = 0; k < m; ++k)
    inter_.i[k] = new_index[inter_.i[k]], inter_.j[k] = new_index[inter_.j[k]];
  // Sorted by (i, j) again, as the neighbour search keeps the list.
  std::vector<std::size_t> by_pair(m);
  std::iota(by_pair.begin(), by_pair.end(), 0);
  std::sort(by_pair.begin(), by_pair.end(), [&](std::size_t a, std::size_t b) {
    return inter_.i[a] != inter_.i[b] ? inter_.i[a] < inter_.i[b] : inter_.j[a] < inter_.j[b];
  });
  auto permute_pairs = [&](auto &vec) {
    auto copy = vec;
    for (std::size_t k = 0; k < m; ++k) vec[k] = copy[by_pair[k]];
  };
  permute_pairs(inter_.i), permute_pairs(inter_.j), permute_pairs(inter_.shear_force);
  permute_pairs(inter_.normal_force), permute_pairs(inter_.bonded), permute_pairs(inter_.bond);
  permute_pairs(inter_.force), permute_pairs(inter_.torque_i), permute_pairs(inter_.torque_j);
  logical_ = std::move(logical);
  stored_at_.assign(logical_.size(), 0);
  for (std::size_t b = 0; b < logical_.size(); ++b) stored_at_[logical_[b]] = static_cast<std::int32_t>(b);
  build_ball_index();
}

void Engine::reorder_for_locality() {
  const std::size_t n = balls_.size();
  if (n == 0) return;
  if (!external_forces.empty())
    throw std::logic_error("reorder_for_locality: external forces name balls by their stored index");
  for (auto bonded : inter_.bonded)
    if (bonded) throw std::logic_error("reorder_for_locality: for unbonded balls (cracks follow the list)");
  const std::vector<std::size_t> order = cell_order();
  std::vector<std::int32_t> logical(n);
  for (std::size_t b = 0; b < n; ++b) logical[b] = static_cast<std::int32_t>(logical_position(order[b]));
  permute_balls(order, std::move(logical));
}

void Engine::restore_order() {
  if (logical_.empty()) return;
  std::vector<std::size_t> order(stored_at_.begin(), stored_at_.end());
  permute_balls(order, {});
}

int Engine::install_bonds(double gap, std::uint64_t strength_seed) {
  if (!logical_.empty()) throw std::logic_error("install_bonds: restore_order() first");
  if (need_rebuild_) rebuild_neighbours();
  // Strengths are drawn in interaction order from their own stream, so the same specimen and seed give
  // the same bonds whatever else draws random numbers.
  Random rng(strength_seed ^ 0xB0A7D5C7E1F20311ULL);
  const double trunc = mat_.bond_strength_truncation;
  int installed = 0;
  for (std::size_t k = 0; k < inter_.size(); ++k) {
    if (inter_.bonded[k]) continue;
    const auto i = inter_.i[k], j = inter_.j[k];
    const double d = norm(balls_.x[j] - balls_.x[i]);
    if (d - balls_.radius[i] - balls_.radius[j] > gap) continue;
    BondState s;
    s.radius = s.radius0 = mat_.bond_radius_multiplier * std::min(balls_.radius[i], balls_.radius[j]);
    s.tensile_strength =
        rng.truncated_normal(mat_.bond_tensile_strength, mat_.bond_tensile_strength_sd, trunc);
    s.cohesion = rng.truncated_normal(mat_.bond_shear_strength, mat_.bond_shear_strength_sd, trunc);
    inter_.bonded[k] = 1;
    inter_.bond[k] = s;
    ++installed;
  }
  return installed;
}

// ---------------------------------------------------------------------------------------------------
// Neighbour search: cell list, Verlet list with skin
// ---------------------------------------------------------------------------------------------------
void Engine::rebuild_neighbours() {
  const std::size_t n = balls_.size();
  const double rmax = max_radius();
  radius_growth_ = 0.0;
  x_at_build_ = balls_.x;
  need_rebuild_ = false;
  if (n == 0) {
    inter_ = Interactions{};
    build_ball_index();
    return;
  }
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto &p : balls_.x) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const double h = 2.0 * rmax + skin_;
  const int nx = std::max(1, static_cast<int>((hi.x - lo.x) / h) + 1);
  const int ny = std::max(1, static_cast<int>((hi.y - lo.y) / h) + 1);
  const int nz = std::max(1, static_cast<int>((hi.z - lo.z) / h) + 1);
  const std::size_t ncell = static_cast<std::size_t>(nx) * ny * nz;
  auto cell_of = [&](const Vec3 &p, int &cx, int &cy, int &cz) {
    cx = std::min(nx - 1, static_cast<int>((p.x - lo.x) / h));
    cy = std::min(ny - 1, static_cast<int>((p.y - lo.y) / h));
    cz = std::min(nz - 1, static_cast<int>((p.z - lo.z) / h));
  };
  // Counting sort of balls into cells.
  std::vector<std::int32_t> cell_start(ncell + 1, 0), cell_balls(n);
  std::vector<std::int32_t> ball_cell(n);
  for (std::size_t b = 0; b < n; ++b) {
    int cx, cy, cz;
    cell_of(balls_.x[b], cx, cy, cz);
    ball_cell[b] = static_cast<std::int32_t>((static_cast<std::size_t>(cz) * ny + cy) * nx + cx);
    ++cell_start[ball_cell[b] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) cell_start[c + 1] += cell_start[c];
  {
    std::vector<std::int32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t b = 0; b < n; ++b) cell_balls[fill[ball_cell[b]]++] = static_cast<std::int32_t>(b);
  }
  // Candidate pairs: a pair closer than its radii plus the skin lies in one cell or in two adjacent ones
  // (h >= 2 rmax + skin), so each cell is searched against itself and the 13 cells after it, and each pair
  // of balls is tested once. A pair is listed under its ball that comes first in the logical order (i:
  // the lower index unless reordered); each ball's list is sorted by j, so the list is sorted by (i, j).
  static constexpr int kForward[13][3] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0}, {-1, -1, 1},
                                          {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1}, {1, 0, 1},
                                          {-1, 1, 1}, {0, 1, 1},  {1, 1, 1}};
  [[maybe_unused]] const int team = threads_for(balls_.size());
  std::vector<std::vector<std::array<std::int32_t, 2>>> found(static_cast<std::size_t>(team));
#pragma omp parallel num_threads(team)
  {
    const int t = thread_number(), nt = team_size();
    // The thread's pairs, moved into found[t] at the end: found[t]'s own end pointer would share a cache
    // line with the other threads' (every push_back would then move it between the cores).
    std::vector<std::array<std::int32_t, 2>> out;
    auto test = [&](std::int32_t a, std::int32_t b) {
      const double cut = balls_.radius[a] + balls_.radius[b] + skin_;
      if (!(norm2(balls_.x[b] - balls_.x[a]) < cut * cut)) return;
      if (logical_position(a) < logical_position(b))
        out.push_back({a, b});
      else
        out.push_back({b, a});
    };
    for (std::size_t c = ncell * t / nt; c < ncell * (t + 1) / nt; ++c) {
      const auto c_first = cell_start[c], c_last = cell_start[c + 1];
      if (c_first == c_last) continue;
      for (auto e = c_first; e < c_last; ++e)
        for (auto f = e + 1; f < c_last; ++f) test(cell_balls[e], cell_balls[f]);
      const int cx = static_cast<int>(c % nx), cy = static_cast<int>(c / nx % ny),
                cz = static_cast<int>(c / nx / ny);
      for (const auto &d : kForward) {
        const int x = cx + d[0], y = cy + d[1], z = cz + d[2];
        if (x < 0 || x >= nx || y < 0 || y >= ny || z >= nz) continue;
        const std::size_t o = (static_cast<std::size_t>(z) * ny + y) * nx + x;
        for (auto e = c_first; e < c_last; ++e)
          for (auto f = cell_start[o]; f < cell_start[o + 1]; ++f) test(cell_balls[e], cell_balls[f]);
      }
    }
    found[static_cast<std::size_t>(t)] = std::move(out);
  }
  std::vector<std::int32_t> cand_offset(n + 1, 0);
  for (const auto &pairs : found)
    for (const auto &p : pairs) ++cand_offset[p[0] + 1];
  for (std::size_t i = 0; i < n; ++i) cand_offset[i + 1] += cand_offset[i];
  std::vector<std::int32_t> cand(cand_offset[n]);
  {
    std::vector<std::int32_t> fill(cand_offset.begin(), cand_offset.end() - 1);
    for (const auto &pairs : found)
      for (const auto &p : pairs) cand[fill[p[0]]++] = p[1];
  }
#pragma omp parallel for schedule(static) num_threads(team)
  for (std::size_t i = 0; i < n; ++i)
    std::sort(cand.begin() + cand_offset[i], cand.begin() + cand_offset[i + 1]);
  // Merge with the old list (both sorted by (i, j)): matching pairs keep their state, bonded pairs that
  // are no longer candidates are kept anyway, other old pairs are dropped. `from` is each new pair's
  // index in the old list (-1: a new pair).
  std::vector<std::int32_t> next_i, next_j, from;
  const std::size_t reserve = cand.size() + 16;
  next_i.reserve(reserve), next_j.reserve(reserve), from.reserve(reserve);
  auto push = [&](std::size_t a, std::int32_t b, std::int64_t old) {
    next_i.push_back(static_cast<std::int32_t>(a)), next_j.push_back(b);
    from.push_back(static_cast<std::int32_t>(old));
  };
  std::size_t k = 0;
  const std::size_t nold = inter_.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (auto e = cand_offset[i]; e < cand_offset[i + 1]; ++e) {
      const auto j = cand[e];
      // Old pairs that sort before (i, j): keep only the bonded ones.
      while (k < nold && (static_cast<std::size_t>(inter_.i[k]) < i ||
                          (static_cast<std::size_t>(inter_.i[k]) == i && inter_.j[k] < j))) {
        if (inter_.bonded[k]) push(inter_.i[k], inter_.j[k], k);
        ++k;
      }
      const bool kept = k < nold && static_cast<std::size_t>(inter_.i[k]) == i && inter_.j[k] == j;
      push(i, j, kept ? static_cast<std::int64_t>(k++) : -1);
    }
  }
  for (; k < nold; ++k)
    if (inter_.bonded[k]) push(inter_.i[k], inter_.j[k], k);
  Interactions next;
  next.i = std::move(next_i), next.j = std::move(next_j);
  auto carry = [&](auto &to, const auto &old) {
    to.resize(from.size());
    for (std::size_t t = 0; t < from.size(); ++t)
      if (from[t] >= 0) to[t] = old[static_cast<std::size_t>(from[t])];
  };
  carry(next.shear_force, inter_.shear_force), carry(next.normal_force, inter_.normal_force);
  carry(next.bonded, inter_.bonded), carry(next.bond, inter_.bond), carry(next.force, inter_.force);
  carry(next.torque_i, inter_.torque_i), carry(next.torque_j, inter_.torque_j);
  inter_ = std::move(next);
  build_ball_index();
}

void Engine::build_ball_index() {
  const std::size_t n = balls_.size();
  ball_offset_.assign(n + 1, 0);
  for (std::size_t k = 0; k < inter_.size(); ++k)
    ++ball_offset_[inter_.i[k] + 1], ++ball_offset_[inter_.j[k] + 1];
  for (std::size_t b = 0; b < n; ++b) ball_offset_[b + 1] += ball_offset_[b];
  ball_entries_.resize(ball_offset_[n]);
  build_interaction_order();
  std::vector<std::int32_t> fill(ball_offset_.begin(), ball_offset_.end() - 1);
  // In the logical order of the interactions, so each ball's entries are in that order: a fixed
  // summation order.
  for (std::size_t q = 0; q < inter_.size(); ++q) {
    const std::size_t k = interaction_at(q);
    ball_entries_[fill[inter_.i[k]]++] = static_cast<std::int32_t>(2 * k);
    ball_entries_[fill[inter_.j[k]]++] = static_cast<std::int32_t>(2 * k + 1);
  }
  // The threads' shares of the interaction blocks, by the blocks' cost as the interactions stand: a block
  // with a pair that touches or is bonded runs the laws on all its lanes, the others only their tests.
  const std::size_t m = inter_.size(), blocks = (m + lanes::kLanes - 1) / lanes::kLanes;
  block_cost_.assign(blocks + 1, 0.0);
  for (std::size_t blk = 0; blk < blocks; ++blk) {
    bool active = false;
    for (std::size_t k = blk * lanes::kLanes; k < std::min(m, (blk + 1) * lanes::kLanes) && !active; ++k) {
      const auto i = inter_.i[k], j = inter_.j[k];
      const double rsum = balls_.radius[i] + balls_.radius[j];
      active = inter_.bonded[k] || norm2(balls_.x[j] - balls_.x[i]) < rsum * rsum;
    }
    block_cost_[blk + 1] = block_cost_[blk] + (active ? 1.0 : kInactiveBlockCost);
  }
}

void Engine::build_interaction_order() {
  inter_order_.clear();
  if (logical_.empty()) return;
  // The list is sorted by (i, j) and i comes first in the logical order: each ball's pairs as i are one
  // run of the list; taken in the logical order of i, each run sorted by the logical position of j.
  const std::size_t n = balls_.size(), m = inter_.size();
  std::vector<std::int32_t> run(n + 1, 0);
  for (std::size_t k = 0; k < m; ++k) ++run[inter_.i[k] + 1];
  for (std::size_t b = 0; b < n; ++b) run[b + 1] += run[b];
  inter_order_.reserve(m);
  for (std::size_t p = 0; p < n; ++p) {
    const std::size_t i = stored_at_[p];
    const auto first = inter_order_.size();
    for (auto k = run[i]; k < run[i + 1]; ++k) inter_order_.push_back(k);
    std::sort(inter_order_.begin() + static_cast<std::ptrdiff_t>(first), inter_order_.end(),
              [&](std::int32_t a, std::int32_t b) { return logical_[inter_.j[a]] < logical_[inter_.j[b]]; });
  }
}

// Blocks [first, last) of interaction_forces for thread `t` of `team`: equal shares of block_cost_.
std::pair<std::size_t, std::size_t> Engine::block_share(int t, int team, std::size_t blocks) const {
  if (block_cost_.size() != blocks + 1)  // interactions changed since the last index: equal counts
    return {blocks * t / team, blocks * (t + 1) / team};
  auto cut = [&](int q) -> std::size_t {
    if (q <= 0) return 0;
    if (q >= team) return blocks;
    const double target = block_cost_.back() * q / team;
    return static_cast<std::size_t>(std::lower_bound(block_cost_.begin(), block_cost_.end(), target) -
                                    block_cost_.begin());
  };
  return {cut(t), cut(t + 1)};
}

// ---------------------------------------------------------------------------------------------------
// Forces
// ---------------------------------------------------------------------------------------------------
// GCC 12 warns of the undefined source vector that its own _mm512_sqrt_pd passes (a false positive).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
void Engine::interaction_forces(double dt) {
  using lanes::kLanes;
  using lanes::Mask;
  using lanes::Real;
  using lanes::select;
  using lanes::V3;
  namespace stdx = lanes::stdx;
  const std::size_t m = inter_.size();
  const double ebar = mat_.bond_modulus, kbar_ratio = mat_.bond_kratio;
  const double estar = mat_.contact_modulus, kratio = mat_.contact_kratio, mu = mat_.friction;
  const double tensile_default = bond_.tensile_strength, cohesion_default = bond_.shear_strength;
  const double friction_tan = bond_.friction_tan;
  const Vec3 *x = balls_.x.data(), *v = balls_.v.data(), *w = balls_.w.data();
  const double *rad = balls_.radius.data();
  const std::int32_t *ii = inter_.i.data(), *jj = inter_.j.data();
  std::uint8_t *bonded_flag = inter_.bonded.data();
  Vec3 *contact_shear = inter_.shear_force.data(), *force = inter_.force.data();
  Vec3 *torque_i = inter_.torque_i.data(), *torque_j = inter_.torque_j.data();
  double *contact_normal = inter_.normal_force.data();
  BondState *bond = inter_.bond.data();
  const std::size_t blocks = (m + kLanes - 1) / kLanes;
  std::vector<std::vector<PendingBreak>> &local = local_breaks_;
  local.resize(threads_);
  for (auto &l : local) l.clear();
  [[maybe_unused]] const int team = threads_for(balls_.size());
#pragma omp parallel num_threads(team)
  {
    const int t = thread_number(), nt = team_size();
    auto &mine = local[t];
    const auto [first_block, last_block] = block_share(t, nt, blocks);
    for (std::size_t blk = first_block; blk < last_block; ++blk) {
      const std::size_t k0 = blk * kLanes;
      const int nl = static_cast<int>(std::min<std::size_t>(kLanes, m - k0));
      auto at = [&](int l) { return k0 + static_cast<std::size_t>(l); };
      auto g = [&](auto f) { return lanes::gather(nl, f); };
      auto g3 = [&](auto f) { return lanes::gather3(nl, f); };
      const V3 xi = g3([&](int l) { return x[ii[at(l)]]; }), xj = g3([&](int l) { return x[jj[at(l)]]; });
      const Real ri = g([&](int l) { return rad[ii[at(l)]]; }), rj = g([&](int l) { return rad[jj[at(l)]]; });
      const Real is_bonded = g([&](int l) { return static_cast<double>(bonded_flag[at(l)]); });
      const Mask bonded = is_bonded > 0.0;
      const V3 dx = xj - xi;
      const Real rsum = ri + rj, d2 = lanes::norm2(dx);
      const Mask active = bonded || d2 < rsum * rsum;
      if (stdx::none_of(active)) {  // no pair of the block touches or is bonded
        for (int l = 0; l < nl; ++l) {
          const std::size_t k = at(l);
          contact_shear[k] = {}, contact_normal[k] = 0, force[k] = {}, torque_i[k] = {}, torque_j[k] = {};
        }
        continue;
      }
      const V3 vi = g3([&](int l) { return v[ii[at(l)]]; }), vj = g3([&](int l) { return v[jj[at(l)]]; });
      const V3 wi = g3([&](int l) { return w[ii[at(l)]]; }), wj = g3([&](int l) { return w[jj[at(l)]]; });
      const Real d = stdx::sqrt(d2);
      const V3 n = (1.0 / d) * dx;
      const Real overlap = rsum - d;
      const Real li = ri - 0.5 * overlap, lj = rj - 0.5 * overlap;  // centre -> contact point
      const V3 vrel = (vj - lj * lanes::cross(wj, n)) - (vi + li * lanes::cross(wi, n));
      const Real vn = lanes::dot(vrel, n);
      const Real dun = vn * dt;
      const V3 dus = dt * (vrel - vn * n);
      const V3 wrel = wj - wi;
      const Real wt = lanes::dot(wrel, n);
      const Real dtheta_twist = wt * dt;
      const V3 dtheta_bend = dt * (wrel - wt * n);
      const Real dphi = 0.5 * lanes::dot(wi + wj, n) * dt;

      // Linear component (acts in parallel with the bond where the surfaces overlap): contact_law.h's
      // linear_contact_update.
      const Mask touching = active && overlap > 0.0;
      const Real zero(0.0);
      const Real rmin = stdx::min(ri, rj);
      const Real kn = kPi * rmin * rmin * estar / rsum;
      const Real ks = kn / kratio;
      V3 fs = lanes::rotate_into_plane(g3([&](int l) { return contact_shear[at(l)]; }), n, dphi);
      fs = fs - ks * dus;
      const Real fn = select(touching, kn * overlap, zero);
      const Real limit = mu * fn, fs2 = lanes::norm2(fs);
      const Mask sliding = fs2 > limit * limit;
      const Real safe_fs2 = select(sliding, fs2, Real(1.0));
      fs = lanes::select(sliding, (limit / stdx::sqrt(safe_fs2)) * fs, fs);
      fs = lanes::select(touching, fs, V3{zero, zero, zero});
      V3 f = fn * n + fs;

      // Parallel bond: contact_law.h's bond_update.
      V3 bond_force{zero, zero, zero}, moment{zero, zero, zero};
      Mask broken_tensile(false), broken_shear(false);
      Real bfn = zero, bmt = zero;
      V3 bfs{zero, zero, zero}, bmb{zero, zero, zero};
      if (stdx::any_of(bonded)) {
        const Real rbar = select(bonded, g([&](int l) { return bond[at(l)].radius; }), Real(1.0));
        const Real own_tensile = g([&](int l) { return bond[at(l)].tensile_strength; });
        const Real own_cohesion = g([&](int l) { return bond[at(l)].cohesion; });
        bfn = g([&](int l) { return bond[at(l)].normal_force; });
        bmt = g([&](int l) { return bond[at(l)].twist_moment; });
        bfs = lanes::rotate_into_plane(g3([&](int l) { return bond[at(l)].shear_force; }), n, dphi);
        bmb = lanes::rotate_into_plane(g3([&](int l) { return bond[at(l)].bend_moment; }), n, dphi);
        const Real kn_per_area = ebar / rsum, ks_per_area = kn_per_area / kbar_ratio;
        const Real r2 = rbar * rbar;
        const Real area = kPi * r2, inertia = 0.25 * kPi * r2 * r2, polar = 0.5 * kPi * r2 * r2;
        bfn = bfn + kn_per_area * area * dun;
        bfs = bfs - (ks_per_area * area) * dus;
        bmt = bmt - ks_per_area * polar * dtheta_twist;
        bmb = bmb - (kn_per_area * inertia) * dtheta_bend;
        const Real tensile = select(own_tensile > 0.0, own_tensile, Real(tensile_default));
        const Real cohesion = select(own_cohesion > 0.0, own_cohesion, Real(cohesion_default));
        const Real normal_stress = bfn / area;
        const Real rem_t = tensile - normal_stress;
        const Real mb = rbar / inertia;
        broken_tensile = bonded && (rem_t <= 0.0 || lanes::norm2(bmb) * mb * mb >= rem_t * rem_t);
        const Real rem_s =
            cohesion - stdx::min(normal_stress, tensile) * friction_tan - stdx::abs(bmt) * rbar / polar;
        broken_shear =
            bonded && !broken_tensile && (rem_s <= 0.0 || lanes::norm2(bfs) >= rem_s * rem_s * area * area);
        const Mask holds = bonded && !broken_tensile && !broken_shear;
        bond_force = lanes::select(holds, bfs - bfn * n, bond_force);
        moment = lanes::select(holds, bmt * n + bmb, moment);
      }
      f = f + bond_force;
      const V3 nxf = lanes::cross(n, f);
      const V3 ti = (-li) * nxf - moment, tj = (-lj) * nxf + moment;

      for (int l = 0; l < nl; ++l) {
        const std::size_t k = at(l);
        if (!active[l]) {
          contact_shear[k] = {}, contact_normal[k] = 0, force[k] = {}, torque_i[k] = {}, torque_j[k] = {};
          continue;
        }
        contact_shear[k] = lanes::lane(fs, l);
        contact_normal[k] = fn[l];
        force[k] = lanes::lane(f, l);
        torque_i[k] = lanes::lane(ti, l);
        torque_j[k] = lanes::lane(tj, l);
        if (!bonded[l]) continue;
        BondState &s = bond[k];
        s.normal_force = bfn[l];
        s.shear_force = lanes::lane(bfs, l);
        s.twist_moment = bmt[l];
        s.bend_moment = lanes::lane(bmb, l);
        if (broken_tensile[l] || broken_shear[l]) {
          mine.push_back(
              {static_cast<std::int32_t>(k), broken_tensile[l] ? BondBreak::Tensile : BondBreak::Shear, s});
          bonded_flag[k] = 0;
          s = BondState{};
        }
      }
    }
  }
  breaks_.clear();
  for (auto &l : local) breaks_.insert(breaks_.end(), l.begin(), l.end());
  std::sort(breaks_.begin(), breaks_.end(), [](const auto &a, const auto &b) { return a.k < b.k; });
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace {
// Half kick of ball b: v += h (F - alpha|F|sign v)/m, w += h (T - alpha|T|sign w)/I (Cundall damping).
void kick_ball(Balls &balls, std::size_t b, double h, double alpha) {
  Vec3 &v = balls.v[b], &w = balls.w[b];
  const Vec3 &f = balls.force[b], &t = balls.torque[b];
  const double im = h / balls.mass[b], ii = h / balls.inertia[b];
  v.x += im * damped(f.x, v.x, alpha);
  v.y += im * damped(f.y, v.y, alpha);
  v.z += im * damped(f.z, v.z, alpha);
  w.x += ii * damped(t.x, w.x, alpha);
  w.y += ii * damped(t.y, w.y, alpha);
  w.z += ii * damped(t.z, w.z, alpha);
}
}  // namespace

void Engine::ball_forces(double dt, bool kick) {
  const std::size_t n = balls_.size();
  const double h = 0.5 * dt_, alpha = solver_.local_damping;
  const double estar = mat_.contact_modulus, kratio = mat_.contact_kratio;
  const Walls &W = walls_;
  // Balls in a fixed number of blocks: the wall reactions are summed per block, then over the blocks,
  // in an order that does not depend on the thread count. Reordered, the blocks are of the logical order:
  // the reactions are summed in a pass of their own over the stored per-ball wall state, which reads a
  // ball's wall state only where wall_touch_ says that a wall touches it.
  constexpr std::size_t kBlocks = 64;
  std::array<std::array<double, 9>, kBlocks> block{};
  const bool sum_here = logical_.empty();
  if (!sum_here) wall_touch_.resize(n);
  [[maybe_unused]] const int team = threads_for(balls_.size());
#pragma omp parallel for schedule(static) num_threads(team)
  for (std::size_t blk = 0; blk < kBlocks; ++blk) {
    auto &acc = block[blk];
    for (std::size_t b = blk * n / kBlocks; b < (blk + 1) * n / kBlocks; ++b) {
      Vec3 f{}, t{};
      for (auto e = ball_offset_[b]; e < ball_offset_[b + 1]; ++e) {
        const auto entry = ball_entries_[e];
        const auto k = entry >> 1;
        if (entry & 1) {
          f += inter_.force[k];
          t += inter_.torque_j[k];
        } else {
          f -= inter_.force[k];
          t += inter_.torque_i[k];
        }
      }
      // Ball-wall contacts: the wall plays "i", the ball "j"; n points from the wall into the specimen.
      const Vec3 xb = balls_.x[b], vb = balls_.v[b], wb = balls_.w[b];
      const double r = balls_.radius[b];
      unsigned touch = 0;
      auto wall_contact = [&](int which, const Vec3 &n, double overlap, const Vec3 &v_wall, double friction) {
        if (overlap <= 0.0) {  // also for an inactive wall (overlap -1): nothing stale is left
          wall_shear_[which][b] = {};
          wall_normal_[which][b] = 0;
          wall_kn_[which][b] = 0;
          return;
        }
        LinearContactParams p;
        p.kn = kPi * r * estar;
        p.ks = p.kn / kratio;
        p.friction = friction;
        const double l = r - 0.5 * overlap;
        const Vec3 vrel = (vb - l * cross(wb, n)) - v_wall;
        const double vn = dot(vrel, n);
        ContactKinematics kin;
        kin.normal = n;
        kin.overlap = overlap;
        kin.dun = vn * dt;
        kin.dus = dt * (vrel - vn * n);
        LinearContactState s{rotate_into_plane(wall_shear_[which][b], n, dot(wb, n) * dt)};
        const auto res = linear_contact_update(p, s, kin);
        wall_shear_[which][b] = s.shear_force;
        wall_normal_[which][b] = res.normal_force;
        wall_kn_[which][b] = p.kn;
        if (p.kn > 0.0) touch |= 1u << which;
        if (sum_here) {
          acc[3 * which] += res.normal_force;
          acc[3 * which + 1] += p.kn;
          acc[3 * which + 2] += 1.0;
        }
        const Vec3 fw = res.normal_force * n + s.shear_force;
        f += fw;
        t += -l * cross(n, fw);
      };
      wall_contact(0, {0, 0, 1}, W.bottom.active ? r - (xb.z - W.bottom.z) : -1.0, {0, 0, W.bottom.velocity},
                   mat_.platen_friction);
      wall_contact(1, {0, 0, -1}, W.top.active ? r - (W.top.z - xb.z) : -1.0, {0, 0, W.top.velocity},
                   mat_.platen_friction);
      {
        const double rho = std::sqrt(xb.x * xb.x + xb.y * xb.y);
        const double overlap = W.lateral.active ? rho + r - W.lateral.radius : -1.0;
        if (overlap > 0.0 && rho > 0.0) {
          const Vec3 n{-xb.x / rho, -xb.y / rho, 0.0};
          wall_contact(2, n, overlap, -W.lateral.velocity * n, mat_.lateral_wall_friction);
        } else {
          wall_contact(2, {1, 0, 0}, -1.0, {}, 0.0);
        }
      }
      if (!sum_here) wall_touch_[b] = static_cast<std::uint8_t>(touch);
      balls_.force[b] = f;
      balls_.torque[b] = t;
      if (kick) kick_ball(balls_, b, h, alpha);
    }
  }
  if (!sum_here) {
    // The same additions as above: a contact's normal force and stiffness, where its stiffness is > 0.
#pragma omp parallel for schedule(static) num_threads(team)
    for (std::size_t blk = 0; blk < kBlocks; ++blk) {
      auto &acc = block[blk];
      for (std::size_t p = blk * n / kBlocks; p < (blk + 1) * n / kBlocks; ++p) {
        const std::size_t b = stored_at_[p];
        const unsigned touch = wall_touch_[b];
        if (touch == 0) continue;
        for (int which = 0; which < 3; ++which) {
          if (!(touch >> which & 1u)) continue;
          acc[3 * which] += wall_normal_[which][b];
          acc[3 * which + 1] += wall_kn_[which][b];
          acc[3 * which + 2] += 1.0;
        }
      }
    }
  }
  for (const auto &[b, f] : external_forces) balls_.force[b] += f;
  std::array<double, 9> total{};
  for (const auto &acc : block)
    for (int q = 0; q < 9; ++q) total[q] += acc[q];
  auto store = [&](int which, double &force, double &stiffness, int &contacts) {
    force = total[3 * which], stiffness = total[3 * which + 1],
    contacts = static_cast<int>(total[3 * which + 2]);
  };
  store(0, walls_.bottom.force, walls_.bottom.stiffness, walls_.bottom.contacts);
  store(1, walls_.top.force, walls_.top.stiffness, walls_.top.contacts);
  store(2, walls_.lateral.force, walls_.lateral.stiffness, walls_.lateral.contacts);
}

void Engine::compute_forces() { evaluate_forces(0.0, false); }

void Engine::evaluate_forces(double dt, bool kick) {
  if (need_rebuild_) rebuild_neighbours();
  forces_valid_ = true;
  interaction_forces(dt);
  // External forces are added after the gather, so with them the half kick is a pass of its own.
  const bool fused = kick && external_forces.empty();
  ball_forces(dt, fused);
  if (kick && !fused) half_kick();
  for (const auto &b : breaks_) record_crack(b.k, b.mode, b.state);
}

void Engine::record_crack(std::size_t k, BondBreak mode, const BondState &state) {
  ++cracks_;
  if (!on_crack) return;
  const auto i = inter_.i[k], j = inter_.j[k];
  const Vec3 dx = balls_.x[j] - balls_.x[i];
  const double d = norm(dx);
  const Vec3 n = (1.0 / d) * dx;
  const double ri = balls_.radius[i], rj = balls_.radius[j];
  Crack c;
  c.time = time_;
  c.creep_time = creep_time;
  c.normal = n;
  c.position = balls_.x[i] + (ri + 0.5 * (d - ri - rj)) * n;
  c.mode = mode == BondBreak::Tensile ? CrackMode::Tensile : CrackMode::Shear;
  c.bond_radius = state.radius;
  c.stage = stage;
  c.ball_i = balls_.id[i];
  c.ball_j = balls_.id[j];
  on_crack(c);
}

void Engine::break_bond(std::size_t k, BondBreak mode) {
  if (!inter_.bonded[k]) return;
  const BondState state = inter_.bond[k];
  inter_.bonded[k] = 0;
  inter_.bond[k] = BondState{};
  forces_valid_ = false;
  record_crack(k, mode, state);
}

// ---------------------------------------------------------------------------------------------------
// Time integration
// ---------------------------------------------------------------------------------------------------

void Engine::half_kick() {
  const std::size_t n = balls_.size();
  const double h = 0.5 * dt_, a = solver_.local_damping;
  [[maybe_unused]] const int team = threads_for(balls_.size());
#pragma omp parallel for schedule(static) num_threads(team)
  for (std::size_t b = 0; b < n; ++b) kick_ball(balls_, b, h, a);
}

void Engine::kick_and_drift() {
  const std::size_t n = balls_.size();
  const double dt = dt_, h = 0.5 * dt_, a = solver_.local_damping;
  double max_d2 = 0.0;
  const bool have_ref = x_at_build_.size() == n;
  [[maybe_unused]] const int team = threads_for(balls_.size());
#pragma omp parallel for schedule(static) reduction(max : max_d2) num_threads(team)
  for (std::size_t b = 0; b < n; ++b) {
    kick_ball(balls_, b, h, a);
    balls_.x[b] += dt * balls_.v[b];
    if (have_ref) max_d2 = std::max(max_d2, norm2(balls_.x[b] - x_at_build_[b]));
  }
  walls_.bottom.z += dt * walls_.bottom.velocity;
  walls_.top.z += dt * walls_.top.velocity;
  walls_.lateral.radius += dt * walls_.lateral.velocity;
  // Two balls approaching each other each by the largest displacement, both grown by the largest growth.
  if (!have_ref || 2.0 * (std::sqrt(max_d2) + radius_growth_) > skin_) need_rebuild_ = true;
}

void Engine::apply_servos() {
  const double cap = solver_.servo_max_velocity * servo_speedup_, gain = solver_.servo_gain, dt = dt_;
  // Closing speed u >= 0 moves the wall into the specimen.
  auto closing_speed = [&](double target_force, double force, double stiffness) {
    double u;
    if (stiffness > 0.0) {
      u = gain / (stiffness * dt) * (target_force - force);
    } else {
      u = target_force > 0.0 ? 0.1 * cap : -0.1 * cap;
    }
    return std::clamp(u, -cap, cap);
  };
  const double area = platen_area;
  if (walls_.bottom_servo.enabled)
    walls_.bottom.velocity =
        closing_speed(walls_.bottom_servo.target_stress * area, walls_.bottom.force, walls_.bottom.stiffness);
  if (walls_.top_servo.enabled)
    walls_.top.velocity =
        -closing_speed(walls_.top_servo.target_stress * area, walls_.top.force, walls_.top.stiffness);
  if (walls_.lateral_servo.enabled) {
    const double h = walls_.top.z - walls_.bottom.z;
    const double lat_area = 2.0 * kPi * walls_.lateral.radius * h;
    walls_.lateral.velocity = -closing_speed(walls_.lateral_servo.target_stress * lat_area,
                                             walls_.lateral.force, walls_.lateral.stiffness);
  }
}

void Engine::step() {
  if (dt_ <= 0.0) throw std::logic_error("Engine::step: time step not set");
  const bool govern = auto_threads_ && threads_ > 1;
  std::chrono::steady_clock::time_point start;
  if (govern) {
    governed_team_ = governor_.team(size_cap(balls_.size()));
    start = std::chrono::steady_clock::now();
  }
  if (!forces_valid_) compute_forces();
  apply_servos();
  kick_and_drift();  // steps 1 and 2 in one pass
  time_ += dt_;
  ++steps_;
  // Incremental laws advance by the motion of this step; the closing half kick is done ball by ball as
  // the forces are gathered.
  evaluate_forces(dt_, true);
  if (govern)
    governor_.record(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

void Engine::cycle(std::int64_t n) {
  for (std::int64_t s = 0; s < n; ++s) step();
}

bool Engine::equilibrate(double ratio, std::int64_t max_steps, std::int64_t chunk, std::int64_t first,
                         std::int64_t max_new_cracks) {
  const std::int64_t cracks0 = crack_count();
  std::int64_t done = 0;
  cycle(first);
  done += first;
  while (unbalanced_ratio() > ratio) {
    if (done >= max_steps) return false;
    if (max_new_cracks >= 0 && crack_count() - cracks0 > max_new_cracks) return false;
    const std::int64_t n = std::min(chunk, max_steps - done);
    cycle(n);
    done += n;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------------
// Measurements
// ---------------------------------------------------------------------------------------------------
double Engine::unbalanced_ratio() const {
  const std::size_t n = balls_.size(), m = inter_.size();
  if (n == 0) return 0.0;
  if (!solver_.average_ratio) {
    double fu = 0.0, fc = 0.0;
    for (std::size_t b = 0; b < n; ++b) fu = std::max(fu, norm2(balls_.force[b]));
    for (std::size_t k = 0; k < m; ++k) fc = std::max(fc, norm2(inter_.force[k]));
    for (int w = 0; w < 3; ++w)
      for (std::size_t b = 0; b < n; ++b) fc = std::max(fc, wall_normal_[w][b] * wall_normal_[w][b]);
    if (fc > 0.0) return std::sqrt(fu / fc);
    return fu > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;  // loads but nothing carries them
  }
  double su = 0.0, sc = 0.0;
  std::size_t nc = 0;
  for (std::size_t p = 0; p < n; ++p) su += norm(balls_.force[stored_at(p)]);
  for (std::size_t q = 0; q < m; ++q) {
    const double f = norm(inter_.force[interaction_at(q)]);
    if (f > 0.0) sc += f, ++nc;
  }
  if (nc == 0) return su > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  return (su / n) / (sc / nc);
}

double Engine::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t p = 0; p < balls_.size(); ++p) {
    const std::size_t b = stored_at(p);
    e += 0.5 * balls_.mass[b] * norm2(balls_.v[b]) + 0.5 * balls_.inertia[b] * norm2(balls_.w[b]);
  }
  return e;
}

double Engine::strain_energy() const {
  double e = 0.0;
  for (std::size_t q = 0; q < inter_.size(); ++q) {
    const std::size_t k = interaction_at(q);
    const auto i = inter_.i[k], j = inter_.j[k];
    const double ri = balls_.radius[i], rj = balls_.radius[j];
    if (inter_.normal_force[k] > 0.0 || norm2(inter_.shear_force[k]) > 0.0)
      e += linear_contact_energy(ball_contact_params(ri, rj), inter_.normal_force[k], inter_.shear_force[k]);
    if (inter_.bonded[k]) {
      BondParams bp = bond_;
      bp.kn_per_area = mat_.bond_modulus / (ri + rj);
      bp.ks_per_area = bp.kn_per_area / mat_.bond_kratio;
      e += bond_energy(bp, inter_.bond[k]);
    }
  }
  for (int w = 0; w < 3; ++w)
    for (std::size_t p = 0; p < balls_.size(); ++p) {
      const std::size_t b = stored_at(p);
      const double kn = wall_kn_[w][b];
      if (kn <= 0.0) continue;
      const double fn = wall_normal_[w][b];
      e += 0.5 * fn * fn / kn + 0.5 * norm2(wall_shear_[w][b]) / (kn / mat_.contact_kratio);
    }
  return e;
}

int Engine::contact_count() const {
  int c = 0;
  for (std::size_t k = 0; k < inter_.size(); ++k) c += (inter_.bonded[k] || inter_.normal_force[k] > 0.0);
  return c;
}

std::vector<int> Engine::contacts_per_ball(bool include_walls) const {
  std::vector<int> c(balls_.size(), 0);
  for (std::size_t k = 0; k < inter_.size(); ++k) {
    const auto i = inter_.i[k], j = inter_.j[k];
    const double d = norm(balls_.x[j] - balls_.x[i]);
    if (inter_.bonded[k] || d < balls_.radius[i] + balls_.radius[j]) ++c[i], ++c[j];
  }
  if (include_walls)
    for (int w = 0; w < 3; ++w)
      for (std::size_t b = 0; b < balls_.size(); ++b) c[b] += wall_kn_[w][b] > 0.0;
  return c;
}

int Engine::bond_count() const {
  int c = 0;
  for (auto b : inter_.bonded) c += b;
  return c;
}

void Engine::ball_stiffness(std::vector<double> &kt, std::vector<double> &kr) const {
  // Per ball: translational stiffness kt = sum (kn + ks), rotational kr = sum (ks l^2 + bond moments),
  // over every interaction that is touching or bonded and every wall the ball touches.
  const std::size_t n = balls_.size();
  kt.assign(n, 0.0);
  kr.assign(n, 0.0);
  for (std::size_t k = 0; k < inter_.size(); ++k) {
    const auto i = inter_.i[k], j = inter_.j[k];
    const double ri = balls_.radius[i], rj = balls_.radius[j];
    const double d = norm(balls_.x[j] - balls_.x[i]);
    const bool touching = d < ri + rj + skin_;
    if (!touching && !inter_.bonded[k]) continue;
    const auto lp = ball_contact_params(ri, rj);
    double kn = lp.kn, ks = lp.ks, krot_i = ks * ri * ri, krot_j = ks * rj * rj;
    if (inter_.bonded[k]) {
      const auto sec = bond_section(inter_.bond[k].radius);
      const double kbn = mat_.bond_modulus / (ri + rj), kbs = kbn / mat_.bond_kratio;
      kn += kbn * sec.area;
      ks += kbs * sec.area;
      const double extra = kbs * sec.polar + kbn * sec.inertia;
      krot_i += kbs * sec.area * ri * ri + extra;
      krot_j += kbs * sec.area * rj * rj + extra;
    }
    kt[i] += kn + ks, kt[j] += kn + ks;
    kr[i] += krot_i, kr[j] += krot_j;
  }
  for (std::size_t b = 0; b < n; ++b) {
    const double r = balls_.radius[b];
    const auto wp = wall_contact_params(r, 0.0);
    // A ball may touch a platen and the lateral wall at the same time: count two walls for all balls.
    kt[b] += 2.0 * (wp.kn + wp.ks);
    kr[b] += 2.0 * wp.ks * r * r;
  }
}

double Engine::critical_timestep() const {
  // dt_b = min(sqrt(m/kt), sqrt(I/kr)) per ball (ball_stiffness); Gershgorin's bound makes sqrt(m/kt) safe
  // with the safety factor.
  std::vector<double> kt, kr;
  ball_stiffness(kt, kr);
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < balls_.size(); ++b) {
    dt = std::min(dt, std::sqrt(balls_.mass[b] / kt[b]));
    dt = std::min(dt, std::sqrt(balls_.inertia[b] / kr[b]));
  }
  return dt;
}

void Engine::equalise_masses(double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw std::invalid_argument("Engine::equalise_masses: fraction must be in (0, 1]");
  reset_masses();
  if (dt_ <= 0.0) return;
  std::vector<double> kt, kr;
  ball_stiffness(kt, kr);
  const double tc = dt_ / solver_.timestep_safety, tc2 = tc * tc * fraction;
  for (std::size_t b = 0; b < balls_.size(); ++b) {
    balls_.mass[b] = std::min(balls_.mass[b], kt[b] * tc2);
    balls_.inertia[b] = std::min(balls_.inertia[b], kr[b] * tc2);
  }
}

void Engine::reset_masses() {
  for (std::size_t b = 0; b < balls_.size(); ++b) {
    const double r = balls_.radius[b];
    const double m = density_scale_ * mat_.density * 4.0 / 3.0 * kPi * r * r * r;
    balls_.mass[b] = m;
    balls_.inertia[b] = 0.4 * m * r * r;
  }
}

double Engine::choose_timestep() {
  if (need_rebuild_) rebuild_neighbours();
  const double crit = critical_timestep();
  if (solver_.fixed_timestep > 0.0) {
    if (solver_.fixed_timestep > crit) {
      // Bad input, found only once the specimen exists (dem::validate refuses what is above its bound).
      char what[256];
      std::snprintf(
          what, sizeof what,
          "dem.solver.fixed_timestep = %g: must be at most the specimen's critical time step estimate, "
          "%g s (0: automatic)",
          solver_.fixed_timestep, crit);
      throw ConfigError(what);
    }
    dt_ = solver_.fixed_timestep;
  } else {
    dt_ = solver_.timestep_safety * crit;
  }
  return dt_;
}

}  // namespace rockcreep::dem
