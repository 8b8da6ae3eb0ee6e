#include "dem/genesis.h"

#include <algorithm>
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
}  // namespace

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

CompactedPacking compact_packing(const Config &cfg, const std::function<void(const std::string &)> &log) {
  const Genesis &g = cfg.genesis;
  // The compaction's own linear contact: the packing does not depend on the material's stiffnesses.
  Material m = cfg.material;
  m.contact_modulus = g.contact_modulus;
  m.contact_kratio = g.contact_kratio;
  Engine engine(m, cfg.solver);
  set_vessel(engine, cfg);
  const double f = g.initial_radius_factor;
  place_balls(engine, cfg, f, log);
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
    engine.step();
  }
  engine.equilibrate(
      1e-2, std::max<std::int64_t>(0, std::min<std::int64_t>(20000, g.max_steps - engine.steps())), 500, 100);
  log(fmt(
      "genesis: grown to %.4f of full size, mean wall stress %.3g MPa (compaction contact E* %.3g GPa) after "
      "%.0f steps",
      size, mean_wall_stress(engine) / 1e6, g.contact_modulus / 1e9, static_cast<double>(engine.steps())));
  CompactedPacking out;
  out.steps = engine.steps();
  out.radius_scale = size;
  const Balls &b = engine.balls();
  for (std::size_t i = 0; i < b.size(); ++i)
    out.packing.centers.push_back(b.x[i]), out.packing.radii.push_back(b.radius[i]);
  return out;
}

GenesisReport build_specimen(Engine &engine, const Config &cfg,
                             const std::function<void(const std::string &)> &log, bool install_bonds) {
  GenesisReport rep;
  const Material &m = cfg.material;
  const Genesis &g = cfg.genesis;
  const double R = 0.5 * cfg.specimen.diameter, H = cfg.specimen.height;
  set_vessel(engine, cfg);

  // Steps 1-2 (or the user's packing), then the rest on the engine: a fresh specimen and one built from
  // its exported packing are the same specimen.
  std::int64_t compaction_steps = 0;
  Packing compacted;
  if (!cfg.specimen.packing) {
    CompactedPacking c = compact_packing(cfg, log);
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
    const bool settled =
        engine.equilibrate(near ? 1e-3 : 1e-2, std::min<std::int64_t>(4000, budget_left()), 200, 100);
    p = mean_wall_stress(engine);
    if (std::getenv("ROCKCREEP_DEBUG_GENESIS"))
      log(fmt("  iso %.0f: p %.5g MPa ratio %.3g steps %.0f", iterations, p / 1e6, engine.unbalanced_ratio(),
              static_cast<double>(engine.steps())));
    if (settled && std::fabs(p - sigma0) <= g.isotropic_tolerance * sigma0) break;
    const auto &in = engine.interactions();
    const auto &b = engine.balls();
    double k = 0.0;
    for (std::size_t q = 0; q < in.size(); ++q) {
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

  // Floaters: fewer than min_contacts contacts (walls included). Removing one can make another.
  for (int pass = 0; pass < 10; ++pass) {
    engine.compute_forces();
    const auto c = engine.contacts_per_ball(true);
    std::vector<std::uint8_t> remove(c.size(), 0);
    int count = 0;
    for (std::size_t b = 0; b < c.size(); ++b)
      if (c[b] < g.min_contacts) remove[b] = 1, ++count;
    if (count == 0) break;
    engine.remove_balls(remove);
    rep.floaters_removed += count;
  }
  if (rep.floaters_removed > 0)
    engine.equilibrate(5e-3, std::min<std::int64_t>(5000, std::max<std::int64_t>(budget_left(), 100)), 200,
                       50);
  log("genesis: removed " + std::to_string(rep.floaters_removed) + " floaters (< " +
      std::to_string(g.min_contacts) + " contacts)");

  double vb = 0.0;
  for (double r : engine.balls().radius) vb += 4.0 / 3.0 * kPi * r * r * r;
  rep.porosity = 1.0 - vb / (kPi * R * R * H);

  engine.sort_spatially();
  engine.compute_forces();
  const int contacts = engine.contact_count();
  rep.coordination = engine.balls().size() ? 2.0 * contacts / engine.balls().size() : 0.0;
  if (install_bonds)
    rep.bonds = engine.install_bonds(g.bond_gap_tolerance * m.radius_min * cfg.specimen.resolution_scale,
                                     cfg.specimen.seed);
  engine.set_friction(m.friction, m.platen_friction, m.lateral_wall_friction);
  rep.steps = engine.steps() - start_steps;
  log(fmt("genesis: %.0f balls, porosity %.4f, coordination %.3f, %.0f bonds",
          static_cast<double>(engine.balls().size()), rep.porosity, rep.coordination, rep.bonds));
  return rep;
}

}  // namespace rockcreep::dem
