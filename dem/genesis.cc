#include "dem/genesis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace rockcreep::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

std::string fmt(const char *f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

// Mean stress on the vessel: platens and lateral wall (compression positive).
double mean_wall_stress(const Engine &e) {
  const Walls &w = e.walls();
  const double h = w.top.z - w.bottom.z;
  const double platen = 0.5 * (w.top.force + w.bottom.force) / e.platen_area;
  const double lateral = w.lateral.force / (2.0 * kPi * w.lateral.radius * h);
  return (platen + 2.0 * lateral) / 3.0;
}

// A stop request is polled this often (in mechanical steps) while genesis cycles.
constexpr std::int64_t kStopPollSteps = 25;

// Engine::cycle(n), polling `stop` every kStopPollSteps steps: the same steps, so the same specimen.
void cycle(Engine &engine, std::int64_t n, const GenesisStop &stop) {
  for (std::int64_t s = 0; s < n; ++s) {
    if (stop && s % kStopPollSteps == 0 && stop()) throw GenesisStopped();
    engine.step();
  }
}

// Engine::equilibrate on the polling cycle() above (the same chunks and checks).
bool equilibrate(Engine &engine, const GenesisStop &stop, double ratio, std::int64_t max_steps,
                 std::int64_t chunk = 500, std::int64_t first = 10) {
  std::int64_t done = 0;
  cycle(engine, first, stop);
  done += first;
  while (engine.unbalanced_ratio() > ratio) {
    if (done >= max_steps) return false;
    const std::int64_t n = std::min(chunk, max_steps - done);
    cycle(engine, n, stop);
    done += n;
  }
  return true;
}

// Surface gaps from ball i to the bottom platen, the top platen and the lateral wall.
std::array<double, 3> wall_gaps(const Balls &b, const Walls &w, std::size_t i) {
  const double r = b.radius[i], rho = std::hypot(b.x[i].x, b.x[i].y);
  return {b.x[i].z - w.bottom.z - r, w.top.z - b.x[i].z - r, w.lateral.radius - rho - r};
}

// What holds each ball in place for the floater test, walls included. FloaterCount::Contacts: touching
// neighbours and walls. FloaterCount::Bonds: neighbours within the bond gap `gap` (those get bonds) and
// walls within it; a contact that flickers open by a fraction of the gap still counts.
std::vector<int> holds_per_ball(const Engine &engine, FloaterCount count, double gap) {
  if (count == FloaterCount::Contacts) return engine.contacts_per_ball(true);
  const Balls &b = engine.balls();
  const Walls &w = engine.walls();
  std::vector<int> c(b.size(), 0);
  const Interactions &in = engine.interactions();
  for (std::size_t k = 0; k < in.size(); ++k) {
    const auto i = in.i[k], j = in.j[k];
    if (in.bonded[k] || norm(b.x[j] - b.x[i]) - b.radius[i] - b.radius[j] <= gap) ++c[i], ++c[j];
  }
  for (std::size_t i = 0; i < b.size(); ++i)
    for (double g : wall_gaps(b, w, i)) c[i] += g <= gap;
  return c;
}
}  // namespace

GenesisStopped::GenesisStopped() : std::runtime_error("genesis: stopped (a stop was requested)") {}

namespace {

// Random sequential placement without overlap at radius `factor` x nominal.
void place_balls(Engine &engine, const Config &cfg, double factor,
                 const std::function<void(const std::string &)> &log) {
  const Material &m = cfg.material;
  const Specimen &sp = cfg.specimen;
  const double rmin = m.radius_min * sp.resolution_scale, rmax = rmin * m.radius_ratio;
  const double R = 0.5 * sp.diameter, H = sp.height;
  const double volume = kPi * R * R * H;
  // Mean ball volume for radii uniform in [rmin, rmax]: (4/3) pi E[r^3], E[r^3] = (rmax^4 - rmin^4)/(4 (rmax
  // - rmin)).
  const double er3 =
      rmax > rmin ? (std::pow(rmax, 4) - std::pow(rmin, 4)) / (4.0 * (rmax - rmin)) : rmin * rmin * rmin;
  const auto n = static_cast<std::int64_t>(
      std::llround((1.0 - cfg.genesis.target_porosity) * volume / (4.0 / 3.0 * kPi * er3)));
  Random rng(sp.seed);
  const double h = 2.0 * factor * rmax;
  const int nc = static_cast<int>(std::ceil(2.0 * R / h)) + 1;
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> grid;
  auto key = [&](int cx, int cy, int cz) { return (static_cast<std::int64_t>(cz) * nc + cy) * nc + cx; };
  auto cell = [&](double v, double lo) { return static_cast<int>(std::floor((v - lo) / h)); };
  std::vector<Vec3> pos;
  std::vector<double> rad;
  pos.reserve(n), rad.reserve(n);
  std::int64_t failures = 0;
  for (std::int64_t b = 0; b < n; ++b) {
    const double r_nominal = rmin + (rmax - rmin) * rng.uniform();
    const double r = factor * r_nominal;
    bool placed = false;
    for (int attempt = 0; attempt < 2000 && !placed; ++attempt) {
      // Uniform in the cylinder shrunk by r.
      const double rho = (R - r) * std::sqrt(rng.uniform()), phi = 2.0 * kPi * rng.uniform();
      const Vec3 x{rho * std::cos(phi), rho * std::sin(phi), r + (H - 2.0 * r) * rng.uniform()};
      const int cx = cell(x.x, -R), cy = cell(x.y, -R), cz = cell(x.z, 0.0);
      bool clear = true;
      for (int dz = -1; dz <= 1 && clear; ++dz)
        for (int dy = -1; dy <= 1 && clear; ++dy)
          for (int dx = -1; dx <= 1 && clear; ++dx) {
            auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
            if (it == grid.end()) continue;
            for (auto o : it->second) {
              const double s = r + rad[o];
              if (norm2(pos[o] - x) < s * s) {
                clear = false;
                break;
              }
            }
          }
      if (!clear) continue;
      grid[key(cx, cy, cz)].push_back(static_cast<std::int32_t>(pos.size()));
      pos.push_back(x);
      rad.push_back(r);
      engine.add_ball(x, r, static_cast<std::int32_t>(b));
      placed = true;
    }
    if (!placed) ++failures;
  }
  if (failures > 0)
    throw std::runtime_error("genesis: could not place " + std::to_string(failures) + " of " +
                             std::to_string(n) +
                             " balls without overlap (lower genesis.initial_radius_factor)");
  log(fmt("genesis: placed %.0f balls, radii %.3g..%.3g mm, at %.2f of full size", static_cast<double>(n),
          rmin * 1e3, rmax * 1e3, factor));
}

// A time step for the dense packing to come, for balls of radius target[b]: sqrt(m/k) with up to 12 ball
// contacts and two walls (masses scale with r^3, stiffnesses with r).
double genesis_timestep(const Engine &e, const std::vector<double> &target, double safety) {
  double dt = 1e300;
  const auto &b = e.balls();
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double r = target[i], scale = std::pow(r / b.radius[i], 3);
    const double mass = b.mass[i] * scale, inertia = 0.4 * mass * r * r;
    const auto lp = e.ball_contact_params(r, r);
    const auto wp = e.wall_contact_params(r, 0.0);
    const double kt = 12.0 * (lp.kn + lp.ks) + 2.0 * (wp.kn + wp.ks);
    const double kr = (12.0 * lp.ks + 2.0 * wp.ks) * r * r;
    dt = std::min({dt, std::sqrt(mass / kt), std::sqrt(inertia / kr)});
  }
  return safety * dt;
}

// Step 4, Delete: remove every floater; removing one can make another, so repeat (at most 10 passes), then
// equilibrate, which can loosen a ball from its neighbours: check again, up to 5 rounds.
void delete_floaters(Engine &engine, const Genesis &g, double bond_gap, GenesisReport &rep,
                     const std::function<std::int64_t()> &budget_left, const GenesisStop &stop) {
  for (int round = 0; round < 5; ++round) {
    int removed = 0;
    for (int pass = 0; pass < 10; ++pass) {
      engine.compute_forces();
      const auto c = holds_per_ball(engine, g.floater_count, bond_gap);
      std::vector<std::uint8_t> remove(c.size(), 0);
      int count = 0;
      for (std::size_t b = 0; b < c.size(); ++b)
        if (c[b] < g.min_contacts) remove[b] = 1, ++count;
      if (count == 0) break;
      engine.remove_balls(remove);
      removed += count;
    }
    rep.floaters_removed += removed;
    if (removed == 0) break;
    equilibrate(engine, stop, 5e-3, std::min<std::int64_t>(5000, std::max<std::int64_t>(budget_left(), 100)),
                200, 50);
  }
}

// Step 4, Grow (Potyondy & Cundall 2004): a floater's radius is raised in passes until min_contacts
// neighbours or walls hold it (holds_per_ball). In a pass each floater grows by at most kGrowthPerPass of its
// radius, and by no more than it needs to reach its (min_contacts - holds)-th nearest neighbour in the
// Verlet list, or wall, that does not hold it yet. Counting bonds, it stops half the bond gap short of that
// neighbour: it gets a bond there and pushes nothing. Counting contacts, it grows into the packing's mean
// contact overlap (so a new contact carries a force like the others rather than a spike). Then the packing
// equilibrates briefly (the grown ball settles in its cage and may lose a neighbour, to grow again in the
// next pass). A floater that still floats at
// floater_max_growth x its original radius is removed; removing it can make its neighbours floaters, which
// then grow in turn. All of it is serial, in ball order: the specimen stays a function of the seed alone.
void grow_floaters(Engine &engine, const Genesis &g, double bond_gap, GenesisReport &rep,
                   const std::function<std::int64_t()> &budget_left, const GenesisStop &stop) {
  constexpr double kGrowthPerPass = 0.02;
  constexpr int kMaxPasses = 200;
  const Balls &b = engine.balls();
  const Walls &w = engine.walls();
  // Radii before growth and whether a ball has grown, by stable id (ids index the placed packing).
  std::int32_t max_id = 0;
  for (auto id : b.id) max_id = std::max(max_id, id);
  std::vector<double> r0(static_cast<std::size_t>(max_id) + 1, 0.0);
  std::vector<std::uint8_t> grown(r0.size(), 0);
  for (std::size_t i = 0; i < b.size(); ++i) r0[b.id[i]] = b.radius[i];

  engine.compute_forces();
  double overlap = 0.0;
  int loaded = 0;
  {
    const Interactions &in = engine.interactions();
    for (std::size_t q = 0; q < in.size(); ++q) {
      const std::size_t k = engine.interaction_at(q);
      const double o = b.radius[in.i[k]] + b.radius[in.j[k]] - norm(b.x[in.j[k]] - b.x[in.i[k]]);
      if (o > 0.0) overlap += o, ++loaded;
    }
  }
  // A ball grown to touch exactly would not count the contact (contacts are overlaps): keep a floor.
  overlap = std::max(loaded > 0 ? overlap / loaded : 0.0, 1e-6 * engine.max_radius());
  // Gaps up to `held` already hold a ball; a floater grows to `reach` past the gap it closes.
  const bool by_bonds = g.floater_count == FloaterCount::Bonds && bond_gap > 0.0;
  const double held = by_bonds ? bond_gap : 0.0, reach = by_bonds ? -0.5 * bond_gap : overlap;

  int pass = 0;
  for (; pass < kMaxPasses && budget_left() > 0; ++pass) {
    if (pass > 0) engine.compute_forces();
    const std::vector<int> c = holds_per_ball(engine, g.floater_count, bond_gap);
    const std::size_t n = c.size();
    std::vector<std::uint8_t> floater(n, 0), remove(n, 0);
    int floaters = 0, removals = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (c[i] >= g.min_contacts) continue;
      floater[i] = 1, ++floaters;
      if (b.radius[i] >= g.floater_max_growth * r0[b.id[i]] * (1.0 - 1e-12)) remove[i] = 1, ++removals;
    }
    if (floaters == 0) break;
    // Gaps from each growing floater to the neighbours and vessel walls that do not hold it yet.
    std::vector<std::vector<double>> gaps(n);
    const Interactions &in = engine.interactions();
    for (std::size_t k = 0; k < in.size(); ++k) {
      const auto i = in.i[k], j = in.j[k];
      if (!(floater[i] && !remove[i]) && !(floater[j] && !remove[j])) continue;
      const double gap = norm(b.x[j] - b.x[i]) - b.radius[i] - b.radius[j];
      if (gap <= held) continue;
      if (floater[i] && !remove[i]) gaps[i].push_back(gap);
      if (floater[j] && !remove[j]) gaps[j].push_back(gap);
    }
    std::vector<std::pair<std::size_t, double>> growth;  // ball, new radius
    for (std::size_t i = 0; i < n; ++i) {
      if (!floater[i] || remove[i]) continue;
      const double r = b.radius[i];
      for (double gap : wall_gaps(b, w, i))
        if (gap > held) gaps[i].push_back(gap);
      std::sort(gaps[i].begin(), gaps[i].end());
      const std::size_t needed = static_cast<std::size_t>(g.min_contacts - c[i]);
      double target = r * (1.0 + kGrowthPerPass);
      if (gaps[i].size() >= needed) target = std::min(target, r + gaps[i][needed - 1] + reach);
      target = std::min(target, g.floater_max_growth * r0[b.id[i]]);
      growth.emplace_back(i, target);
    }
    for (const auto &[i, r] : growth) {
      engine.set_radius(i, r);
      grown[b.id[i]] = 1;
    }
    if (removals > 0) {
      engine.remove_balls(remove);
      rep.floaters_removed += removals;
    }
    equilibrate(engine, stop, 1e-3, std::min<std::int64_t>(1000, std::max<std::int64_t>(budget_left(), 100)),
                100, 50);
  }
  // Out of passes or steps: whatever still floats goes, as with Delete.
  if (pass == kMaxPasses || budget_left() <= 0) delete_floaters(engine, g, bond_gap, rep, budget_left, stop);
  // Summed in id order: the order the balls were added in, whatever order they are stored in.
  std::vector<double> ratio(r0.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i)
    if (grown[b.id[i]]) ratio[b.id[i]] = b.radius[i] / r0[b.id[i]], ++rep.floaters_grown;
  double growth_sum = 0.0;
  for (std::size_t id = 0; id < ratio.size(); ++id)
    if (ratio[id] > 0.0) growth_sum += ratio[id];
  rep.floater_growth = rep.floaters_grown > 0 ? growth_sum / rep.floaters_grown : 1.0;
}

}  // namespace

namespace {

// The vessel: platens at z = 0 and z = H, lateral wall of the specimen's radius; frictionless.
void set_vessel(Engine &engine, const Config &cfg) {
  const double R = 0.5 * cfg.specimen.diameter, H = cfg.specimen.height;
  Walls &w = engine.walls();
  w = Walls{};
  w.bottom.z = 0.0;
  w.top.z = H;
  w.lateral.radius = R;
  engine.platen_area = kPi * R * R;
  engine.set_friction(0.0, 0.0, 0.0);  // frictionless compaction gives a dense, isotropic packing
}

}  // namespace

CompactedPacking compact_packing(const Config &cfg, const std::function<void(const std::string &)> &log,
                                 const GenesisStop &stop) {
  const Genesis &g = cfg.genesis;
  // The compaction's own linear contact: the packing does not depend on the material's stiffnesses.
  Material m = cfg.material;
  m.contact_modulus = g.contact_modulus;
  m.contact_kratio = g.contact_kratio;
  Engine engine(m, cfg.solver);
  set_vessel(engine, cfg);
  const double f = g.initial_radius_factor;
  place_balls(engine, cfg, f, log);
  // The balls are stored in cell order while they are compacted (in a random order most neighbours are
  // cache misses); the packing is the same (Engine::reorder_for_locality).
  engine.reorder_for_locality();
  // Grow to full size over grow_steps, then settle. (Stopping the growth where the wall stress first
  // passes the target is fooled by impacts on the walls: the packing is not yet jammed then.)
  std::vector<double> target(engine.balls().size());
  for (std::size_t b = 0; b < target.size(); ++b) target[b] = engine.balls().radius[b] / f;
  engine.set_timestep(genesis_timestep(engine, target, cfg.solver.timestep_safety));
  const int grow_steps = 2000;
  const double per_step = std::pow(1.0 / f, 1.0 / grow_steps);
  double size = f;
  for (int s = 0; s < grow_steps; ++s) {
    engine.scale_radii(per_step);
    size *= per_step;
    if (stop && s % kStopPollSteps == 0 && stop()) throw GenesisStopped();
    engine.step();
  }
  equilibrate(engine, stop, 1e-2,
              std::max<std::int64_t>(0, std::min<std::int64_t>(20000, g.max_steps - engine.steps())), 500,
              100);
  log(fmt(
      "genesis: grown to %.4f of full size, mean wall stress %.3g MPa (compaction contact E* %.3g GPa) after "
      "%.0f steps",
      size, mean_wall_stress(engine) / 1e6, g.contact_modulus / 1e9, static_cast<double>(engine.steps())));
  engine.restore_order();
  CompactedPacking out;
  out.steps = engine.steps();
  out.radius_scale = size;
  const Balls &b = engine.balls();
  for (std::size_t i = 0; i < b.size(); ++i)
    out.packing.centers.push_back(b.x[i]), out.packing.radii.push_back(b.radius[i]);
  return out;
}

GenesisReport build_specimen(Engine &engine, const Config &cfg,
                             const std::function<void(const std::string &)> &log, bool install_bonds,
                             const GenesisStop &stop) {
  GenesisReport rep;
  const Material &m = cfg.material;
  const Genesis &g = cfg.genesis;
  const double R = 0.5 * cfg.specimen.diameter, H = cfg.specimen.height;
  const double bond_gap = g.bond_gap_tolerance * m.radius_min * cfg.specimen.resolution_scale;
  set_vessel(engine, cfg);

  // Steps 1-2 (or the user's packing), then the rest on the engine: a fresh specimen and one built from
  // its exported packing are the same specimen.
  std::int64_t compaction_steps = 0;
  Packing compacted;
  if (!cfg.specimen.packing) {
    CompactedPacking c = compact_packing(cfg, log, stop);
    compaction_steps = c.steps;
    rep.radius_scale = c.radius_scale;
    compacted = std::move(c.packing);
  }
  const Packing &packing = cfg.specimen.packing ? *cfg.specimen.packing : compacted;
  for (std::size_t b = 0; b < packing.centers.size(); ++b)
    engine.add_ball(packing.centers[b], packing.radii[b], static_cast<std::int32_t>(b));
  if (cfg.specimen.packing)
    log("genesis: imported packing of " + std::to_string(packing.centers.size()) + " balls");
  engine.set_timestep(genesis_timestep(engine, engine.balls().radius, cfg.solver.timestep_safety));
  engine.reorder_for_locality();  // until the floaters are done, as in compact_packing

  const std::int64_t start_steps = engine.steps() - compaction_steps;
  auto budget_left = [&]() { return g.max_steps - (engine.steps() - start_steps); };

  rep.balls_placed = static_cast<int>(engine.balls().size());

  // Isotropic stress by uniform radius scaling (the vessel keeps its size). Newton-like: the mean stress
  // changes with a radius scale (1 + c) by about K c, K = sum over loaded contacts of kn (Ri + Rj) d / (3 V).
  const double sigma0 = g.isotropic_stress;
  const double vessel = kPi * R * R * H;
  double p = mean_wall_stress(engine);
  int iterations = 0;
  for (; iterations < 200 && budget_left() > 0; ++iterations) {
    // Far from the target only the trend matters; near it the packing must be in equilibrium.
    const bool near = std::fabs(p - sigma0) < 2.0 * sigma0;
    const bool settled = equilibrate(engine, stop, near ? g.isotropic_ratio : 1e-2,
                                     std::min<std::int64_t>(4000, budget_left()), 200, 100);
    p = mean_wall_stress(engine);
    if (std::getenv("ROCKCREEP_DEBUG_GENESIS"))
      log(fmt("  iso %.0f: p %.5g MPa ratio %.3g steps %.0f", iterations, p / 1e6, engine.unbalanced_ratio(),
              static_cast<double>(engine.steps())));
    if (settled && std::fabs(p - sigma0) <= g.isotropic_tolerance * sigma0) break;
    const auto &in = engine.interactions();
    const auto &b = engine.balls();
    double k = 0.0;
    for (std::size_t s = 0; s < in.size(); ++s) {
      const std::size_t q = engine.interaction_at(s);
      if (in.normal_force[q] <= 0.0) continue;
      const double ri = b.radius[in.i[q]], rj = b.radius[in.j[q]];
      k += engine.ball_contact_params(ri, rj).kn * (ri + rj) * (ri + rj);
    }
    k /= 3.0 * vessel;
    // K overestimates the response (contacts open as the balls shrink), so the step is damped only on
    // the way up; shrinking is limited to 1% per update so the packing is never left loose.
    const double c = std::clamp(k > 0.0 ? (sigma0 - p) / k : 1e-3, -0.01, 1e-3);
    engine.scale_radii(1.0 + c);
    rep.radius_scale *= 1.0 + c;
  }
  rep.isotropic_stress = p;
  log(fmt("genesis: isotropic stress %.4g MPa (target %.4g) after %.0f radius updates, radius scale %.5f",
          p / 1e6, sigma0 / 1e6, iterations, rep.radius_scale));

  if (g.floaters == FloaterTreatment::Grow) {
    grow_floaters(engine, g, bond_gap, rep, budget_left, stop);
    log(fmt("genesis: %.0f floaters grown until %.0f neighbours hold them (mean radius x %.4f), %.0f removed",
            rep.floaters_grown, g.min_contacts, rep.floater_growth, rep.floaters_removed) +
        fmt(" (still floating at %.3g x their radius); mean wall stress %.4g MPa", g.floater_max_growth,
            mean_wall_stress(engine) / 1e6));
  } else {
    delete_floaters(engine, g, bond_gap, rep, budget_left, stop);
    log("genesis: removed " + std::to_string(rep.floaters_removed) + " floaters (< " +
        std::to_string(g.min_contacts) + " contacts)");
  }

  engine.restore_order();
  double vb = 0.0;
  for (double r : engine.balls().radius) vb += 4.0 / 3.0 * kPi * r * r * r;
  rep.porosity = 1.0 - vb / (kPi * R * R * H);
  const double rmax_nominal = m.radius_min * cfg.specimen.resolution_scale * m.radius_ratio;
  rep.porosity_interior = interior_porosity(engine.balls(), R, H, 2.0 * rmax_nominal);

  engine.sort_spatially();
  engine.compute_forces();
  const int contacts = engine.contact_count();
  rep.coordination = engine.balls().size() ? 2.0 * contacts / engine.balls().size() : 0.0;
  if (install_bonds) rep.bonds = engine.install_bonds(bond_gap, cfg.specimen.seed);
  rep.bond_coordination = engine.balls().size() ? 2.0 * rep.bonds / engine.balls().size() : 0.0;
  engine.set_friction(m.friction, m.platen_friction, m.lateral_wall_friction);
  rep.steps = engine.steps() - start_steps;
  log(fmt("genesis: %.0f balls, porosity %.4f (interior %.4f), coordination %.3f",
          static_cast<double>(engine.balls().size()), rep.porosity, rep.porosity_interior, rep.coordination) +
      fmt(", %.0f bonds (bond coordination %.3f)", rep.bonds, rep.bond_coordination));
  return rep;
}

// ---- Ball volume in a cylindrical region -------------------------------------------------------------

namespace {

// Area common to two discs of radii a and b whose centres are d apart.
double disc_overlap_area(double a, double b, double d) {
  if (a <= 0.0 || b <= 0.0 || d >= a + b) return 0.0;
  if (d <= std::fabs(a - b)) return kPi * std::min(a, b) * std::min(a, b);
  const double ca = std::clamp((d * d + a * a - b * b) / (2.0 * d * a), -1.0, 1.0);
  const double cb = std::clamp((d * d + b * b - a * a) / (2.0 * d * b), -1.0, 1.0);
  const double k = (-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b);
  return a * a * std::acos(ca) + b * b * std::acos(cb) - 0.5 * std::sqrt(std::max(k, 0.0));
}

// Nodes and weights of n-point Gauss-Legendre quadrature on [-1, 1] (Newton on the Legendre polynomial).
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) : x(n), w(n) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = 0.0;
        for (int j = 1; j <= n; ++j) {
          const double p2 = p1;
          p1 = p0;
          p0 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p2) / j;
        }
        dp = n * (z * p0 - p1) / (z * z - 1.0);
        const double dz = p0 / dp;
        z -= dz;
        if (std::fabs(dz) < 1e-15) break;
      }
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

}  // namespace

double sphere_volume_in_cylinder(const Vec3 &c, double r, double radius, double z0, double z1) {
  const double lo = std::max(c.z - r, z0), hi = std::min(c.z + r, z1);
  if (!(hi > lo) || r <= 0.0 || radius <= 0.0) return 0.0;
  const double d = std::hypot(c.x, c.y);
  // The slice at height z is a disc of radius a(z) = sqrt(r^2 - (z - c.z)^2) at distance d from the axis.
  // Its overlap with the cylinder's section changes form where a(z) = |radius - d| or radius + d: cut there,
  // and integrate each smooth piece (split in four) with 16-point Gauss-Legendre.
  std::vector<double> cuts{lo, hi};
  for (double a : {std::fabs(radius - d), radius + d}) {
    if (a >= r) continue;
    const double h = std::sqrt(r * r - a * a);
    for (double z : {c.z - h, c.z + h})
      if (z > lo && z < hi) cuts.push_back(z);
  }
  std::sort(cuts.begin(), cuts.end());
  static const GaussLegendre gl(16);
  constexpr int kSplit = 4;
  double v = 0.0;
  for (std::size_t p = 0; p + 1 < cuts.size(); ++p) {
    const double step = (cuts[p + 1] - cuts[p]) / kSplit;
    for (int s = 0; s < kSplit; ++s) {
      const double mid = cuts[p] + (s + 0.5) * step, half = 0.5 * step;
      for (std::size_t q = 0; q < gl.x.size(); ++q) {
        const double z = mid + half * gl.x[q], dz = z - c.z;
        v += half * gl.w[q] * disc_overlap_area(std::sqrt(std::max(r * r - dz * dz, 0.0)), radius, d);
      }
    }
  }
  return v;
}

double interior_porosity(const Balls &balls, double R, double H, double shell) {
  const double radius = R - shell, z0 = shell, z1 = H - shell;
  if (radius <= 0.0 || z1 <= z0) return 0.0;
  double v = 0.0;
  for (std::size_t b = 0; b < balls.size(); ++b)
    v += sphere_volume_in_cylinder(balls.x[b], balls.radius[b], radius, z0, z1);
  return 1.0 - v / (kPi * radius * radius * (z1 - z0));
}

}  // namespace rockcreep::dem
