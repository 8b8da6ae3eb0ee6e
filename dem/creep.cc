#include "dem/creep.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rockcreep::dem {

namespace {
const std::vector<CreepScheme> &registry() {
  // clang-format off
  static const std::vector<CreepScheme> schemes = {
      //  name         first  quiet growth area-cap ratio  check forced failure  path  masses runaway collapse: quiet chunk steps  servo  servo in collapse  t_f mid-step  mass fraction
      {"reference",    0.25,  4,    2.0,   0,       0,     500,  10},
      {"fast",         1.0,   1,    1.0,   0.2,     3e-4,  5,    10,    10000},
      {"rapid",        1.0,   1,    1.0,   0.5,     2e-3,  5,    10,    5000,    true, true,  0.04,             0.05,  500,  2500,  1.5,   3.0,               true,         0.4},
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
  p.friction_tan = std::tan(m.bond_friction_angle);
  return p;
}

CorrosionSurvey survey_corrosion(const Engine &engine, const PscParams &p, double area_cap, bool with_t_min,
                                 bool stress_path) {
  CorrosionSurvey s;
  s.t_min = s.t_cap = std::numeric_limits<double>::infinity();
  const auto &in = engine.interactions();
  for (std::size_t k = 0; k < in.size(); ++k) {
    if (!in.bonded[k]) continue;
    const BondState &b = in.bond[k];
    const double sigma = bond_stress(b).sigma;
    const double sigma_c = psc_strength(p, b).tensile;
    if (sigma < p.activation_stress || sigma >= sigma_c) continue;
    ++s.active;
    if (with_t_min) s.t_min = std::min(s.t_min, psc_time_to_failure(p, b));
    const double rate = psc_radius_rate(p, sigma, sigma_c);
    // R' = sqrt(R^2 - area_cap R0^2), or 0 when that is gone (the bond then breaks at its floor).
    const double r2 = b.radius * b.radius - area_cap * b.radius0 * b.radius0;
    const double loss = b.radius - (r2 > 0.0 ? std::sqrt(r2) : 0.0);
    s.t_cap = std::min(s.t_cap, stress_path ? psc_time_along_path(p, b, loss) : loss / rate);
  }
  return s;
}

int corrode_bonds(Engine &engine, const PscParams &p, double dt, bool stress_path) {
  auto &in = engine.interactions();
  std::vector<std::size_t> broken;
  for (std::size_t k = 0; k < in.size(); ++k) {
    if (!in.bonded[k]) continue;
    const PscOutcome o =
        stress_path ? psc_corrode_along_path(p, in.bond[k], dt) : psc_corrode(p, in.bond[k], dt);
    if (o == PscOutcome::Broken) broken.push_back(k);
  }
  for (auto k : broken) engine.break_bond(k, BondBreak::Tensile);
  engine.compute_forces();  // the scaled bond forces enter the balls' net forces
  return static_cast<int>(broken.size());
}

namespace {
// While `on`, the engine's cracks go to a buffer instead of its callback; release() gives the callback back
// and reports them, each at the given creep time. Left without release() (an exception on the way), the
// callback is given back and the held cracks are dropped: reporting from a destructor could throw.
class HeldCracks {
 public:
  HeldCracks(Engine &engine, bool on) : engine_(engine), on_(on) {
    if (!on_) return;
    report_ = std::move(engine_.on_crack);
    engine_.on_crack = [this](const Crack &c) { held_.push_back(c); };
  }
  HeldCracks(const HeldCracks &) = delete;
  HeldCracks &operator=(const HeldCracks &) = delete;
  void release(double creep_time) {
    if (!on_) return;
    on_ = false;
    engine_.on_crack = std::move(report_);
    if (!engine_.on_crack) return;
    for (Crack &c : held_) {
      c.creep_time = creep_time;
      engine_.on_crack(c);
    }
  }
  ~HeldCracks() {
    if (on_) engine_.on_crack = std::move(report_);
  }

 private:
  Engine &engine_;
  bool on_;
  std::function<void(const Crack &)> report_;
  std::vector<Crack> held_;
};
}  // namespace

CreepOutcome run_hold(Engine &engine, const PscParams &p, const CreepControl &c, const CreepHooks &hooks,
                      CreepLoopState *state) {
  // The loop state lives in `state` (checkpoints, resume): see CreepLoopState.
  CreepLoopState local;
  CreepLoopState &ls = state ? *state : local;
  if (!ls.started) {
    ls = CreepLoopState{};
    ls.started = true;
    ls.start_creep_time = engine.creep_time;
    ls.start_steps = engine.steps();
    ls.cracks_seen = engine.crack_count();
  }
  CreepOutcome out;
  out.creep_steps = ls.creep_steps;
  out.longest_equilibration = ls.longest_equilibration;
  const double t0 = ls.start_creep_time;
  const std::int64_t steps0 = ls.start_steps;
  double &dt = ls.dt;
  int &quiet = ls.quiet;
  bool &first = ls.first;
  std::int64_t &cracks_seen = ls.cracks_seen;
  auto log = [&](const std::string &m) {
    if (hooks.log) hooks.log(m);
  };
  const double speedup_before = engine.servo_speedup();
  engine.set_servo_speedup(c.scheme.servo_speedup);
  char buf[256];
  while (true) {
    ls.creep_steps = out.creep_steps, ls.longest_equilibration = out.longest_equilibration;
    if (hooks.at_step_boundary) hooks.at_step_boundary(ls);
    if (hooks.stop_requested && hooks.stop_requested()) {
      out.status = RunStatus::Stopped;
      break;
    }
    const std::int64_t before = engine.steps();
    const std::int64_t cracks_before = engine.crack_count();
    if (c.scheme.equalise_masses) engine.equalise_masses(c.scheme.mass_fraction);
    const std::int64_t limit = c.scheme.failure_steps > 0
                                   ? std::min<std::int64_t>(c.scheme.failure_steps, c.max_equilibrium_steps)
                                   : c.max_equilibrium_steps;
    const std::int64_t max_cracks =
        c.scheme.runaway_fraction > 0.0
            ? static_cast<std::int64_t>(c.scheme.runaway_fraction * engine.bond_count())
            : -1;
    bool eq;
    {
      // With the failure put at the step's middle, the cracks of an equilibration that fails are reported
      // at that creep time: they are held back until its outcome is known.
      HeldCracks held(engine, c.scheme.failure_at_step_middle);
      eq = engine.equilibrate(c.equilibrium_ratio, limit, c.scheme.check_interval, c.scheme.forced_steps,
                              max_cracks);
      if (!eq) {
        out.failing_step = ls.last_step;
        if (c.scheme.failure_at_step_middle) engine.creep_time -= 0.5 * ls.last_step;
      }
      held.release(engine.creep_time);
    }
    if (eq) out.longest_equilibration = std::max(out.longest_equilibration, engine.steps() - before);
    const std::int64_t lost_at = engine.steps(), cracks_at_loss = engine.crack_count() - cracks_before;
    if (!eq) {
      out.runaway = max_cracks >= 0 && cracks_at_loss > max_cracks && lost_at - before < limit;
      if (c.scheme.collapse_servo_speedup > 0.0) engine.set_servo_speedup(c.scheme.collapse_servo_speedup);
    }
    if (!eq && c.scheme.collapse_quiet_fraction > 0.0) {
      // The collapse goes on while it still cracks (CreepScheme::collapse_quiet_fraction).
      while (engine.steps() - lost_at + c.scheme.collapse_chunk <= c.scheme.collapse_steps) {
        const std::int64_t chunk_start = engine.crack_count();
        engine.cycle(c.scheme.collapse_chunk);
        const double added = static_cast<double>(engine.crack_count() - chunk_start);
        if (added <
            c.scheme.collapse_quiet_fraction * static_cast<double>(engine.crack_count() - cracks_before))
          break;
      }
    }
    if (hooks.after_equilibrium) hooks.after_equilibrium();
    out.elapsed = engine.creep_time - t0;
    if (!eq) {
      out.status = RunStatus::Failed;
      out.time_to_failure = out.elapsed;
      if (out.runaway)
        std::snprintf(buf, sizeof buf,
                      "failure: runaway cascade at creep time %.6g s: %lld bonds broke in %lld steps of "
                      "one equilibration (more than %lld) (collapse cycled %lld steps)",
                      out.elapsed, static_cast<long long>(cracks_at_loss),
                      static_cast<long long>(lost_at - before), static_cast<long long>(max_cracks),
                      static_cast<long long>(engine.steps() - before));
      else
        std::snprintf(
            buf, sizeof buf,
            "failure: equilibrium not regained in %lld steps at creep time %.6g s (collapse cycled %lld "
            "steps)",
            static_cast<long long>(limit), out.elapsed, static_cast<long long>(engine.steps() - before));
      std::string line = buf;
      if (c.scheme.failure_at_step_middle && out.failing_step > 0.0) {
        std::snprintf(buf, sizeof buf,
                      "; t_f is the middle of the creep step from %.6g to %.6g s after which equilibrium "
                      "was lost",
                      out.elapsed - 0.5 * out.failing_step, out.elapsed + 0.5 * out.failing_step);
        line += buf;
      }
      log(line);
      break;
    }
    if (out.elapsed >= c.duration) {
      out.status = c.until_failure ? RunStatus::TimeLimit : RunStatus::Completed;
      break;
    }
    const bool t_min_rule = c.fixed_step <= 0.0 && c.scheme.max_area_loss <= 0.0;
    const CorrosionSurvey sv =
        survey_corrosion(engine, p, c.scheme.max_area_loss, t_min_rule, c.scheme.stress_path);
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
    } else if (c.scheme.max_area_loss > 0.0) {
      dt = sv.t_cap;  // accuracy-capped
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
    ls.last_step = step;
    corrode_bonds(engine, p, step, c.scheme.stress_path);
    engine.creep_time += step;
    ++out.creep_steps;
  }
  if (c.scheme.equalise_masses) engine.reset_masses();
  engine.set_servo_speedup(speedup_before);
  out.mechanical_steps = engine.steps() - steps0;
  return out;
}

}  // namespace rockcreep::dem
