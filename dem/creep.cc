#include "dem/creep.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace rockcreep::dem {

namespace {
const std::vector<CreepScheme> &registry() {
  // clang-format off
  static const std::vector<CreepScheme> schemes = {
      //  name         first  quiet growth check forced radius-cap warm-start failure-steps
      {"reference",    0.25,  4,    2.0,   500,  10},
      {"fast",         1.0,   1,    1.0,   25,   10,    0.2,       false,     10000},
      {"fast-warm",    1.0,   1,    1.0,   25,   10,    0.2,       true,      10000},
  };
  // clang-format on
  return schemes;
}
}  // namespace

const CreepScheme &creep_scheme(const std::string &name) {
  for (const auto &s : registry())
    if (s.name == name) return s;
  throw std::out_of_range("unknown creep scheme '" + name + "'");
}

std::vector<std::string> creep_scheme_names() {
  std::vector<std::string> n;
  for (const auto &s : registry()) n.push_back(s.name);
  return n;
}

PscParams psc_params(const Material &m) {
  PscParams p;
  p.beta1 = m.psc_beta1;
  p.beta2 = m.psc_beta2;
  p.activation_stress = m.psc_activation_stress;
  p.tensile_strength = m.bond_tensile_strength;
  p.shear_strength = m.bond_shear_strength;
  return p;
}

CorrosionSurvey survey_corrosion(const Engine &engine, const PscParams &p, double cap) {
  CorrosionSurvey s;
  s.t_min = s.t_floor = s.t_cap = std::numeric_limits<double>::infinity();
  const auto &in = engine.interactions();
  for (std::size_t k = 0; k < in.size(); ++k) {
    if (!in.bonded[k]) continue;
    const double sigma = bond_stress(in.bond[k]).sigma;
    s.max_stress_ratio = std::max(s.max_stress_ratio, sigma / p.tensile_strength);
    if (sigma < p.activation_stress || sigma >= p.tensile_strength) continue;
    ++s.active;
    const BondState &b = in.bond[k];
    s.t_min = std::min(s.t_min, psc_time_to_failure(p, b));
    const double rate = psc_radius_rate(p, sigma);
    s.t_floor = std::min(s.t_floor, (b.radius - p.min_radius_fraction * b.radius0) / rate);
    s.t_cap = std::min(s.t_cap, cap * b.radius / rate);
  }
  return s;
}

int corrode_bonds(Engine &engine, const PscParams &p, double dt) {
  auto &in = engine.interactions();
  std::vector<std::size_t> broken;
  for (std::size_t k = 0; k < in.size(); ++k) {
    if (!in.bonded[k]) continue;
    if (psc_corrode(p, in.bond[k], dt) == PscOutcome::Broken) broken.push_back(k);
  }
  for (auto k : broken) engine.break_bond(k, BondBreak::Tensile);
  engine.compute_forces();  // the scaled bond forces enter the balls' net forces
  return static_cast<int>(broken.size());
}

CreepOutcome run_hold(Engine &engine, const PscParams &p, const CreepControl &c, const CreepHooks &hooks) {
  CreepOutcome out;
  const double t0 = engine.creep_time;
  const std::int64_t steps0 = engine.steps();
  double dt = 0.0;
  int quiet = 0;
  bool first = true;
  std::int64_t cracks_seen = engine.crack_count();
  auto log = [&](const std::string &m) {
    if (hooks.log) hooks.log(m);
  };
  char buf[256];
  // Warm start: the equilibrium positions after the previous two creep steps, and that step's length.
  std::vector<Vec3> x_prev;
  double walls_prev[3] = {0, 0, 0}, dt_prev = 0.0;
  auto wall_state = [&](double *w) {
    w[0] = engine.walls().bottom.z, w[1] = engine.walls().top.z, w[2] = engine.walls().lateral.radius;
  };
  while (true) {
    if (hooks.stop_requested && hooks.stop_requested()) {
      out.status = RunStatus::Stopped;
      break;
    }
    const std::int64_t before = engine.steps();
    const std::int64_t limit = c.scheme.failure_steps > 0
                                   ? std::min<std::int64_t>(c.scheme.failure_steps, c.max_equilibrium_steps)
                                   : c.max_equilibrium_steps;
    const bool eq =
        engine.equilibrate(c.equilibrium_ratio, limit, c.scheme.check_interval, c.scheme.forced_steps);
    if (eq) out.longest_equilibration = std::max(out.longest_equilibration, engine.steps() - before);
    if (hooks.after_equilibrium) hooks.after_equilibrium();
    out.elapsed = engine.creep_time - t0;
    if (!eq) {
      out.status = RunStatus::Failed;
      out.time_to_failure = out.elapsed;
      std::snprintf(buf, sizeof buf, "failure: equilibrium not regained in %lld steps at creep time %.6g s",
                    static_cast<long long>(limit), out.elapsed);
      log(buf);
      break;
    }
    if (out.elapsed >= c.duration) {
      out.status = c.until_failure ? RunStatus::TimeLimit : RunStatus::Completed;
      break;
    }
    const CorrosionSurvey sv = survey_corrosion(engine, p, c.scheme.max_radius_loss);
    if (sv.active == 0) {
      out.status = RunStatus::Stable;
      std::snprintf(buf, sizeof buf, "stable: no bond above the activation stress at creep time %.6g s",
                    out.elapsed);
      log(buf);
      break;
    }
    const std::int64_t cracks_now = engine.crack_count();
    if (c.fixed_step > 0.0) {
      dt = c.fixed_step;
    } else if (c.scheme.max_radius_loss > 0.0) {
      // Accuracy-capped, landing on the next floor event (+ a hair, so that bond does break).
      dt = std::min(sv.t_cap, sv.t_floor * (1.0 + 1e-9));
    } else if (first || cracks_now > cracks_seen) {
      dt = c.scheme.first_fraction * sv.t_min;
      quiet = 0;
      first = false;
    } else if (++quiet >= c.scheme.quiet_steps_to_grow) {
      dt *= c.scheme.growth;
      quiet = 0;
    }
    cracks_seen = cracks_now;
    const double step = std::min(dt, c.duration - out.elapsed);
    std::vector<Vec3> x_now;
    double walls_now[3] = {0, 0, 0};
    if (c.scheme.warm_start) x_now = engine.balls().x, wall_state(walls_now);
    corrode_bonds(engine, p, step);
    if (c.scheme.warm_start && !x_prev.empty() && x_prev.size() == x_now.size() && dt_prev > 0.0) {
      // Move everything by the last step's equilibrium displacement, scaled to this step's length, in one
      // kinematic step (so the incremental springs see the motion), then let equilibration correct it.
      const double f = std::min(step / dt_prev, 4.0);
      std::vector<Vec3> dx(x_now.size());
      for (std::size_t b = 0; b < dx.size(); ++b) dx[b] = f * (x_now[b] - x_prev[b]);
      engine.displace(dx, f * (walls_now[0] - walls_prev[0]), f * (walls_now[1] - walls_prev[1]),
                      f * (walls_now[2] - walls_prev[2]));
    }
    if (c.scheme.warm_start) {
      x_prev = std::move(x_now);
      std::copy(walls_now, walls_now + 3, walls_prev);
      dt_prev = step;
    }
    engine.creep_time += step;
    ++out.creep_steps;
  }
  out.mechanical_steps = engine.steps() - steps0;
  return out;
}

}  // namespace rockcreep::dem
