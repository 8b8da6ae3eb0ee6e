// The DEM test driver: generate -> bond -> relax -> stages of the protocol -> report (STYLE.md 1).
#include "dem/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "analysis/line_fit.h"
#include "dem/checkpoint.h"
#include "dem/creep.h"
#include "dem/creep_rates.h"
#include "dem/engine.h"
#include "dem/genesis.h"
#include "protocol/monitor.h"
#include "protocol/runner.h"

namespace rockcreep::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

std::string format(const char *f, double a = 0, double b = 0, double c = 0, double d = 0, double e = 0,
                   double g = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, a, b, c, d, e, g);
  return buf;
}

void require(bool ok, const std::string &field, const std::string &allowed, double value) {
  if (ok) return;
  std::ostringstream s;
  s << field << " = " << value << ": must be " << allowed;
  throw ConfigError(s.str());
}

// Least-squares slope of y against x (analysis/line_fit.h); 0 with fewer than two points.
double slope(const std::vector<double> &x, const std::vector<double> &y) {
  return analysis::fit_line(x, y).slope;
}

class Simulation {
 public:
  Simulation(const Config &c, Observer &o) : cfg_(c), obs_(o), engine_(c.material, c.solver) {
    engine_.on_crack = [this](const Crack &cr) {
      cracks_.push_back(cr);
      (cr.mode == CrackMode::Tensile ? result_.cracks_tensile : result_.cracks_shear)++;
      obs_.on_crack(cr);
    };
  }

  // A fresh run, or (with `from`) the continuation of the run that took that checkpoint.
  Result run(const Checkpoint *from = nullptr) {
    start_ = last_checkpoint_ = std::chrono::steady_clock::now();
    std::size_t first_stage = 0;
    if (from) {
      first_stage = restore(*from);
    } else {
      start_specimen();
    }
    session_first_stage_ = first_stage;
    auto run_stage = [this](std::size_t s, const Stage &st, const protocol::StagePlan &plan) {
      return run_stage_(s, st, plan);
    };
    auto specimen = protocol::specimen_of([this] { return specimen_state(); }, run_stage);
    protocol::run_protocol(cfg_.protocol, specimen, first_stage);
    report();
    result_.steps = engine_.steps();
    result_.mechanical_time = engine_.time();
    result_.wall_time = wall_before_ + session_wall_time();
    // A stop that came when there was nothing left to do (e.g. in the equilibration that failed) is moot.
    if (interrupted_) result_.status = RunStatus::Stopped;
    log(format("done: %.0f steps, %.3g s mechanical time, %.1f s wall", static_cast<double>(result_.steps),
               result_.mechanical_time, result_.wall_time));
    return result_;
  }

  // The packing of steps 1-2 of genesis (dem/genesis.h): importing it gives this same specimen.
  Packing packing_only() {
    if (cfg_.specimen.packing) return *cfg_.specimen.packing;
    return compact_packing(cfg_, [this](const std::string &m) { log(m); }).packing;
  }

 private:
  // What the stage runner (protocol/runner.h) sees: the stresses the walls' servos are set to (the
  // measured axial stress when the platens move at a set velocity) and the axial strain.
  protocol::SpecimenState specimen_state() const {
    const Walls &w = engine_.walls();
    protocol::SpecimenState st;
    st.sigma1 = w.top_servo.enabled ? w.top_servo.target_stress : axial_stress();
    st.sigma3 = sigma3_;
    st.axial_strain = axial_strain();
    return st;
  }

  // Stage s as `plan` says: a checkpoint at its start (unless a hold resumes inside), the stage, a sample and
  // a snapshot at its end.
  protocol::StageEnd run_stage_(std::size_t s, const Stage &st, const protocol::StagePlan &plan) {
    stage_ = static_cast<int>(s);
    engine_.stage = stage_;
    const bool continued = hold_.started;  // a hold resumed from a checkpoint inside it
    if (!continued) checkpoint(false);     // every stage can restart from its start
    // The session's first stage, begun at its start, runs to its end whatever the wall-time limit: only a
    // hold checkpoints inside itself, so a stage stopped there would start again on resume, and a limit
    // shorter than the stage would never get past it.
    first_stage_grace_ = !continued && s == session_first_stage_;
    if (stopped_) {  // the stop came as the stage before ended: the run resumes here
      interrupted_ = true;
      return protocol::StageEnd::Stopped;
    }
    log(std::string("stage ") + std::to_string(s) + ": " + protocol::to_string(st.kind) +
        (st.name.empty() ? "" : " '" + st.name + "'") +
        (continued ? format(" (continued at creep time %.6g s)", engine_.creep_time - hold_.start_creep_time)
                   : ""));
    switch (st.kind) {
      case StageKind::Confine:
        confine(plan);
        break;
      case StageKind::LoadStrain:
        load_strain(plan);
        break;
      case StageKind::LoadStress:
      case StageKind::Unload:
        load_stress(plan);
        break;
      case StageKind::Hold:
        hold(plan);
        break;
    }
    // A hold cut short by a stop says so; any other stage may have been cut short if a stop came in it.
    const bool cut_short = st.kind == StageKind::Hold ? result_.status == RunStatus::Stopped : stopped_;
    sample();
    snapshot();
    if (cut_short) {
      interrupted_ = true;
      return protocol::StageEnd::Stopped;
    }
    if (result_.status == RunStatus::Failed) {
      log("macroscopic failure: the protocol ends here");
      return protocol::StageEnd::Failed;
    }
    if (first_stage_grace_) {
      first_stage_grace_ = false;
      // A limit passed in the stage stops the run at the next stage's start, checkpointed.
      if (s + 1 < cfg_.protocol.size()) poll_stop();
    }
    return protocol::StageEnd::NextStage;
  }

  void log(const std::string &m) {
    if (capture_log_) specimen_log_.push_back(m);
    obs_.on_message(m);
  }

  double session_wall_time() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // Sets stopped_ when the observer asks for a stop or (if `wall_limit`) the wall-time limit has passed.
  void poll_stop(bool wall_limit = true) {
    if (stopped_) return;
    if (obs_.stop_requested()) {
      stopped_ = true;
      log("stop requested");
    } else if (wall_limit && cfg_.solver.max_wall_time > 0 &&
               session_wall_time() >= cfg_.solver.max_wall_time) {
      if (!first_stage_grace_) {
        stopped_ = true;
        log(format("wall-time limit of %.6g s reached: stopping", cfg_.solver.max_wall_time));
      } else if (!grace_logged_) {
        grace_logged_ = true;
        log(
            format("wall-time limit of %.6g s reached in stage %.0f, the first of this session: it can "
                   "resume only from its start, so it runs to its end first",
                   cfg_.solver.max_wall_time, static_cast<double>(stage_)));
      }
    }
  }

  // --- checkpoints (dem/checkpoint.h): at the start of stage_, or inside the hold stage_ at a creep-step
  //     boundary (hold_ is then the creep loop's state) ---
  void checkpoint(bool in_hold) {
    Checkpoint ck;
    ck.config_fingerprint = config_fingerprint(cfg_);
    SimulationState &s = ck.simulation;
    s.next_stage = stage_;
    s.in_hold = in_hold;
    if (in_hold) s.creep = hold_;
    s.hold_first_sample = hold_first_sample_;
    s.result = result_;
    s.cracks = cracks_;
    s.samples = samples_;
    s.snapshots = snapshots_;
    s.sigma3 = sigma3_, s.h0 = h0_, s.r0 = r0_, s.lateral_r0 = lateral_r0_, s.area0 = area0_;
    s.gauge.assign(gauge_.begin(), gauge_.end());
    s.gauge_rho0 = gauge_rho0_;
    s.wall_time = wall_before_ + session_wall_time();
    ck.engine = save_engine(engine_);
    obs_.on_checkpoint(ck);
    last_checkpoint_ = std::chrono::steady_clock::now();
  }

  bool checkpoint_due() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint_).count() >=
           cfg_.solver.checkpoint_interval;
  }

  // Restores the state of a checkpoint, reports the run so far again and returns the stage to continue with.
  std::size_t restore(const Checkpoint &ck) {
    if (ck.config_fingerprint != config_fingerprint(cfg_))
      throw CheckpointError("the checkpoint was written by a run of another configuration");
    const SimulationState &s = ck.simulation;
    const bool stage_ok = s.next_stage >= 0 && static_cast<std::size_t>(s.next_stage) <= cfg_.protocol.size();
    if (!stage_ok || (s.in_hold && (static_cast<std::size_t>(s.next_stage) == cfg_.protocol.size() ||
                                    cfg_.protocol[s.next_stage].kind != StageKind::Hold)))
      throw CheckpointError("corrupt: the checkpoint's stage does not fit the protocol");
    restore_engine(engine_, ck.engine);
    stage_ = s.next_stage;
    hold_ = s.in_hold ? s.creep : CreepLoopState{};
    hold_first_sample_ = static_cast<std::size_t>(s.hold_first_sample);
    result_ = s.result;
    cracks_ = s.cracks;
    samples_ = s.samples;
    snapshots_ = s.snapshots;
    sigma3_ = s.sigma3, h0_ = s.h0, r0_ = s.r0, lateral_r0_ = s.lateral_r0, area0_ = s.area0;
    gauge_.assign(s.gauge.begin(), s.gauge.end());
    gauge_rho0_ = s.gauge_rho0;
    for (std::size_t g : gauge_)
      if (g >= engine_.balls().size()) throw CheckpointError("corrupt: a gauge ball is out of range");
    if (hold_first_sample_ > samples_.size() || gauge_.size() != gauge_rho0_.size())
      throw CheckpointError("corrupt: the checkpoint's records do not fit together");
    wall_before_ = s.wall_time;
    // The observer sees the whole run: what was reported before the checkpoint, then the rest.
    for (const HistorySample &h : samples_) obs_.on_sample(h);
    for (const Crack &c : cracks_) obs_.on_crack(c);
    for (const Snapshot &sn : snapshots_) obs_.on_snapshot(sn);
    log(format("resumed from a checkpoint at stage %.0f, step %.0f, creep time %.6g s", s.next_stage,
               static_cast<double>(engine_.steps()), engine_.creep_time) +
        format(" (%.0f samples and %.0f cracks reported again)", static_cast<double>(samples_.size()),
               static_cast<double>(cracks_.size())));
    return static_cast<std::size_t>(s.next_stage);
  }

  // --- the bonded specimen: genesis, bonding and the relaxation, or the stored specimen of the same key
  //     (Observer::find_specimen); then the measurement references and the first sample ---
  void start_specimen() {
    const std::uint64_t key = specimen_fingerprint(cfg_);
    BondedSpecimen stored;
    if (obs_.find_specimen(key, stored)) {
      if (stored.key != key) throw CheckpointError("the specimen store gave a specimen of another key");
      restore_engine(engine_, stored.engine);
      engine_.set_creep_parameters(cfg_.material);
      result_ = stored.result;
      cracks_ = stored.cracks;
      for (const Crack &c : cracks_) obs_.on_crack(c);
      log("the bonded specimen comes from the specimen store (genesis, bonding and relaxation not repeated); "
          "its genesis logged:");
      for (const std::string &m : stored.log) log("  " + m);
    } else {
      capture_log_ = true;
      specimen_log_.clear();
      generate();
      relax();
      capture_log_ = false;
      BondedSpecimen built;
      built.key = key;
      built.result = result_;
      built.cracks = cracks_;
      built.log = std::move(specimen_log_);
      built.engine = save_engine(engine_);
      obs_.on_specimen(built);
    }
    set_reference();
    sample();
    snapshot();
  }

  // --- generate: vessel, packing, isotropic stress, floaters, bonds ---
  void generate() {
    if (cfg_.solver.density_scale != 1.0)
      log(format("density scaling: every mass and inertia x %.4g (quasi-static runs only)",
                 cfg_.solver.density_scale));
    const GenesisReport g = build_specimen(
        engine_, cfg_, [this](const std::string &m) { log(m); }, true,
        [this] { return obs_.stop_requested(); });
    result_.balls = static_cast<int>(engine_.balls().size());
    // A specimen needs bonded balls: a packing too sparse for any (every ball a floater, removed) is
    // refused here rather than run as a specimen of nothing.
    if (g.bonds == 0)
      throw std::runtime_error(
          format("genesis: the specimen has %.0f balls and no bonds (%.0f floaters removed): "
                 "the packing is too sparse to be a specimen",
                 result_.balls, g.floaters_removed));
    result_.bonds_installed = g.bonds;
    result_.floaters_grown = g.floaters_grown;
    result_.floaters_removed = g.floaters_removed;
    result_.floater_growth = g.floater_growth;
    result_.porosity = g.porosity;
    result_.porosity_interior = g.porosity_interior;
    result_.coordination = g.coordination;
    result_.bond_coordination = g.bond_coordination;
    const double dt = engine_.choose_timestep();
    result_.timestep = dt;
    log(format("time step %.4g s (critical estimate %.4g s x safety %.2f)", dt, engine_.critical_timestep(),
               cfg_.solver.timestep_safety));
  }

  // --- relax the locked-in stress: platens held by servo at the genesis stress, lateral wall kept only if
  //     the first stage confines ---
  void relax() {
    Walls &w = engine_.walls();
    const bool confined_first = confines_first(cfg_);
    if (!confined_first) w.lateral.active = false;
    w.bottom_servo = {true, cfg_.genesis.isotropic_stress};
    w.top_servo = {true, cfg_.genesis.isotropic_stress};
    w.lateral_servo = {confined_first, cfg_.genesis.isotropic_stress};
    const bool eq = engine_.equilibrate(cfg_.solver.equilibrium_ratio, 50000);
    log(format("relaxed after bonding: unbalanced ratio %.3g at step %.0f", engine_.unbalanced_ratio(),
               static_cast<double>(engine_.steps())) +
        (eq ? "" : " (equilibrium not reached in 50000 steps)"));
  }

  void set_reference() {
    const Walls &w = engine_.walls();
    h0_ = w.top.z - w.bottom.z;
    r0_ = 0.5 * cfg_.specimen.diameter;
    lateral_r0_ = w.lateral.radius;
    area0_ = kPi * r0_ * r0_;
    // Circumferential gauge: surface balls of the middle third of the specimen.
    const auto &b = engine_.balls();
    gauge_.clear();
    gauge_rho0_.clear();
    const double rmax = engine_.max_radius();
    for (std::size_t i = 0; i < b.size(); ++i) {
      const double rho = std::hypot(b.x[i].x, b.x[i].y);
      const double zrel = (b.x[i].z - w.bottom.z) / h0_;
      if (zrel > 1.0 / 3.0 && zrel < 2.0 / 3.0 && rho + b.radius[i] > r0_ - rmax) {
        gauge_.push_back(i);
        gauge_rho0_.push_back(rho);
      }
    }
  }

  // --- measurements (rock-mechanics signs) ---
  double axial_stress() const {
    const Walls &w = engine_.walls();
    return 0.5 * (w.top.force + w.bottom.force) / area0_;
  }
  double confining_stress() const {
    const Walls &w = engine_.walls();
    if (!w.lateral.active) return 0.0;
    return w.lateral.force / (2.0 * kPi * w.lateral.radius * (w.top.z - w.bottom.z));
  }
  double axial_strain() const {
    const Walls &w = engine_.walls();
    return (h0_ - (w.top.z - w.bottom.z)) / h0_;
  }
  double lateral_strain() const {
    const Walls &w = engine_.walls();
    if (w.lateral.active) return -(w.lateral.radius - lateral_r0_) / lateral_r0_;
    if (gauge_.empty()) return 0.0;
    const auto &b = engine_.balls();
    double s = 0;
    for (std::size_t g = 0; g < gauge_.size(); ++g)
      s += std::hypot(b.x[gauge_[g]].x, b.x[gauge_[g]].y) - gauge_rho0_[g];
    return -(s / gauge_.size()) / r0_;
  }

  HistorySample sample() {
    HistorySample h;
    h.step = engine_.steps();
    h.time = engine_.time();
    h.creep_time = engine_.creep_time;
    h.stage = stage_;
    h.axial_stress = axial_stress();
    h.confining_stress = confining_stress();
    h.axial_strain = axial_strain();
    h.lateral_strain = lateral_strain();
    h.volumetric_strain = h.axial_strain + 2.0 * h.lateral_strain;
    h.cracks_tensile = result_.cracks_tensile;
    h.cracks_shear = result_.cracks_shear;
    h.unbalanced_ratio = engine_.unbalanced_ratio();
    h.kinetic_energy = engine_.kinetic_energy();
    h.strain_energy = engine_.strain_energy();
    obs_.on_sample(h);
    samples_.push_back(h);
    poll_stop();
    return h;
  }

  void snapshot() {
    if (cfg_.output.snapshot_count <= 0) return;
    Snapshot s;
    s.time = engine_.time();
    s.stage = stage_;
    const auto &b = engine_.balls();
    s.centers = b.x;
    s.velocities = b.v;
    s.radii = b.radius;
    const auto &in = engine_.interactions();
    for (std::size_t k = 0; k < in.size(); ++k)
      if (in.bonded[k]) s.bonds.push_back({in.i[k], in.j[k]}), s.bond_radii.push_back(in.bond[k].radius);
    s.cracks = cracks_;
    obs_.on_snapshot(s);
    snapshots_.push_back(std::move(s));
  }

  // --- stages ---
  void confine(const protocol::StagePlan &plan) {
    Walls &w = engine_.walls();
    sigma3_ = plan.sigma3_end;
    if (sigma3_ <= 0.0) {
      w.lateral.active = false;
      w.lateral_servo.enabled = false;
      w.lateral.velocity = 0;
      return;
    }
    if (!w.lateral.active)
      throw ConfigError("protocol: confinement after an unconfined stage is not supported");
    w.bottom_servo = {true, sigma3_};
    w.top_servo = {true, sigma3_};
    w.lateral_servo = {true, sigma3_};
    // Servo until every wall is within 1% of the target and the specimen is in equilibrium.
    for (int chunk = 0; chunk < 400 && !stopped_; ++chunk) {
      engine_.cycle(500);
      const bool ok = std::fabs(axial_stress() - sigma3_) < 0.01 * sigma3_ &&
                      std::fabs(confining_stress() - sigma3_) < 0.01 * sigma3_ &&
                      engine_.unbalanced_ratio() < 10 * cfg_.solver.equilibrium_ratio;
      if (chunk % 10 == 0) sample();
      if (ok) break;
    }
    log(format("confined: axial %.4g MPa, lateral %.4g MPa (target %.4g MPa)", axial_stress() / 1e6,
               confining_stress() / 1e6, sigma3_ / 1e6));
  }

  void load_strain(const protocol::StagePlan &plan) {
    Walls &w = engine_.walls();
    w.bottom_servo.enabled = w.top_servo.enabled = false;
    const double h = w.top.z - w.bottom.z;
    const double v = 0.5 * plan.axial_strain_rate * h;  // each platen
    w.bottom.velocity = v;
    w.top.velocity = -v;
    w.lateral_servo = {w.lateral.active, sigma3_};
    std::vector<double> eps_a, eps_l, sig;
    double peak = -1e300, eps_peak = 0;
    // The stage ends by the protocol's rules (the post-peak drop, the strain limit), on the samples.
    protocol::StageMonitor monitor(plan, engine_.time(), axial_strain());
    const int interval = std::max(1, cfg_.solver.sample_interval);
    std::int64_t n = 0;
    auto wall_clock = std::chrono::steady_clock::now();
    double last_time = engine_.time();
    while (!stopped_) {
      engine_.step();
      ++n;
      if (n % interval != 0) continue;
      const HistorySample hs = sample();
      const double s = hs.axial_stress - hs.confining_stress;  // deviatoric
      eps_a.push_back(hs.axial_strain), eps_l.push_back(hs.lateral_strain), sig.push_back(s);
      if (hs.axial_stress > peak)
        peak = hs.axial_stress, eps_peak = hs.axial_strain, peak_sample_ = sig.size() - 1;
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - wall_clock).count() > 5.0) {
        wall_clock = now;
        log(format("loading: axial strain %.4f%%, stress %.3f MPa (peak %.3f), cracks %.0f/%.0f, step %.0f",
                   100 * hs.axial_strain, hs.axial_stress / 1e6, peak / 1e6,
                   static_cast<double>(hs.cracks_tensile), static_cast<double>(hs.cracks_shear),
                   static_cast<double>(hs.step)));
      }
      protocol::StepOutcome o;
      o.time = engine_.time(), o.dt = o.time - last_time;
      o.axial_stress = hs.axial_stress, o.axial_strain = hs.axial_strain,
      o.lateral_strain = hs.lateral_strain;
      last_time = o.time;
      // Mechanical time is not the stage's clock: the strain limit ends it, not the duration.
      if (monitor.after_step(o) != protocol::StageEnd::Continue &&
          (monitor.past_peak() || hs.axial_strain >= plan.axial_strain_limit))
        break;
    }
    w.bottom.velocity = w.top.velocity = 0;
    if (peak > result_.peak_axial_stress) {
      result_.peak_axial_stress = peak;
      result_.axial_strain_at_peak = eps_peak;
      result_.confining_stress = sigma3_;
      // E and nu at 50% of the peak deviatoric stress: least squares over the pre-peak samples with
      // deviatoric stress in [40%, 60%] of its peak (ISRM-style tangent values).
      const double dpeak = peak - sigma3_;
      std::vector<double> xa, ya, yl;
      for (std::size_t i = 0; i <= peak_sample_ && i < sig.size(); ++i)
        if (sig[i] >= 0.4 * dpeak && sig[i] <= 0.6 * dpeak)
          xa.push_back(eps_a[i]), ya.push_back(sig[i]), yl.push_back(eps_l[i]);
      result_.youngs_modulus = slope(xa, ya);
      result_.poisson_ratio = -slope(xa, yl);
      log(format("peak axial stress %.4g MPa at axial strain %.4f%%; E = %.4g GPa, nu = %.3f (%.0f samples)",
                 peak / 1e6, 100 * eps_peak, result_.youngs_modulus / 1e9, result_.poisson_ratio,
                 static_cast<double>(xa.size())));
    }
  }

  void load_stress(const protocol::StagePlan &plan) {
    if (!ramp_axial_stress(plan.sigma1_end)) result_.time_to_failure = 0.0;
  }

  // Quasi-static stress ramp: the platen servo target moves linearly to `to` over the mechanical time that a
  // platen strain rate of Solver::ramp_strain_rate would need on a specimen of modulus E*, then holds; the
  // specimen then equilibrates. (A stage's stress rate is lab time; mechanical time in the DEM only has to
  // be quasi-static: 0.5/s moves the UCS by < 0.1% against 0.25/s.) False, with the run failed, when the
  // specimen cannot carry `to`.
  bool ramp_axial_stress(double to) {
    Walls &w = engine_.walls();
    const double from = axial_stress();
    const double ramp_time =
        std::fabs(to - from) / (cfg_.material.contact_modulus * cfg_.solver.ramp_strain_rate);
    const auto ramp_steps =
        std::max<std::int64_t>(1000, static_cast<std::int64_t>(ramp_time / engine_.timestep()));
    w.lateral_servo = {w.lateral.active, sigma3_};
    w.bottom.velocity = w.top.velocity = 0;
    const int interval = std::max(1, cfg_.solver.sample_interval);
    for (std::int64_t s = 1; s <= ramp_steps && !stopped_; ++s) {
      const double target = from + (to - from) * static_cast<double>(s) / ramp_steps;
      w.bottom_servo = {true, target};
      w.top_servo = {true, target};
      engine_.step();
      if (s % interval == 0) sample();
    }
    const bool eq =
        engine_.equilibrate(cfg_.solver.equilibrium_ratio, cfg_.solver.creep_max_equilibrium_steps);
    log(format("axial stress %.4g MPa (target %.4g MPa)", axial_stress() / 1e6, to / 1e6));
    if (!eq) {
      // The specimen cannot carry the target: it failed while the load was being applied.
      result_.status = RunStatus::Failed;
      log(format("failure: no equilibrium at %.4g MPa within %.0f steps (the target exceeds the strength)",
                 to / 1e6, static_cast<double>(cfg_.solver.creep_max_equilibrium_steps)));
    }
    return eq;
  }

  // --- hold: PSC creep at constant boundary stresses (dem/creep.h) ---
  void hold(const protocol::StagePlan &plan) {
    Walls &w = engine_.walls();
    // The hold's stress: the current one, or a target the servo platens ramp to first (quasi-static; a
    // step would be an impact in an explicit DEM). A hold resumed inside keeps its servos.
    if (!hold_.started) {
      const double current = w.top_servo.enabled ? w.top_servo.target_stress : axial_stress();
      if (std::fabs(plan.sigma1_start - current) > 1e-9 * std::max(std::fabs(current), 1e6)) {
        log(format("hold: ramping the axial stress from %.4g MPa to %.4g MPa first", current / 1e6,
                   plan.sigma1_start / 1e6));
        if (!ramp_axial_stress(plan.sigma1_start)) {
          result_.time_to_failure = 0.0;
          return;
        }
      }
      w.bottom_servo = {true, plan.sigma1_start};
      w.top_servo = {true, plan.sigma1_start};
      w.bottom.velocity = w.top.velocity = 0;
    }
    w.lateral_servo = {w.lateral.active, sigma3_};
    CreepControl control;
    control.scheme = creep_scheme(cfg_.solver.creep_scheme);
    control.equilibrium_ratio = control.scheme.equilibrium_ratio > 0 ? control.scheme.equilibrium_ratio
                                                                     : cfg_.solver.equilibrium_ratio;
    control.max_equilibrium_steps = cfg_.solver.creep_max_equilibrium_steps;
    control.duration = plan.duration;
    control.until_failure = plan.until_failure;
    control.fixed_step = cfg_.solver.creep_fixed_step;
    log(format("hold at axial stress %.4g MPa (confining %.4g MPa), creep scheme '",
               w.top_servo.target_stress / 1e6, sigma3_ / 1e6) +
        control.scheme.name + "'");
    auto wall_clock = std::chrono::steady_clock::now();
    if (!hold_.started) hold_first_sample_ = samples_.size();
    first_stage_grace_ = false;  // the creep loop checkpoints inside, and waits for one creep step itself
    CreepHooks hooks;
    hooks.log = [this](const std::string &m) { log(m); };
    // Checkpoints at creep-step boundaries: every checkpoint_interval s of wall time, and at a stop. The
    // wall-time limit waits for one creep step of this session, so that every session gets on.
    const std::int64_t session_first_step = hold_.creep_steps;
    hooks.at_step_boundary = [this, session_first_step](const CreepLoopState &ls) {
      // The next equilibration starts here: should it fail, the cracks from here on are the collapse's.
      hold_equilibration_first_crack_ = cracks_.size();
      poll_stop(ls.creep_steps > session_first_step);
      if (stopped_ || checkpoint_due()) checkpoint(true);
    };
    hooks.stop_requested = [this]() { return stopped_; };
    HistorySample last_progress;  // the sample of the last progress line (for the current rate)
    bool progress_started = false;
    hooks.after_equilibrium = [&]() {
      const HistorySample h = sample();
      if (!progress_started) last_progress = h, progress_started = true;
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - wall_clock).count() < 5.0) return;
      wall_clock = now;
      // Current axial strain rate: over the creep time since the last progress line.
      const double dt = h.creep_time - last_progress.creep_time;
      const double rate = dt > 0 ? (h.axial_strain - last_progress.axial_strain) / dt : 0.0;
      last_progress = h;
      log(
          format("creep: t = %.6g s, axial strain %.5f%%, lateral %.5f%%, axial rate %.3g 1/s, cracks %.0f, "
                 "step %.0f",
                 h.creep_time, 100 * h.axial_strain, 100 * h.lateral_strain, rate,
                 static_cast<double>(h.cracks_tensile + h.cracks_shear), static_cast<double>(h.step)));
    };
    const CreepOutcome out = run_hold(engine_, psc_params(cfg_.material), control, hooks, &hold_);
    hold_ = CreepLoopState{};  // the next hold starts afresh
    const CreepRates rates = creep_rates(
        std::vector<HistorySample>(samples_.begin() + hold_first_sample_, samples_.end()), stage_);
    result_.min_axial_strain_rate = rates.min_axial;
    result_.secondary_axial_strain_rate = rates.secondary_axial;
    result_.min_lateral_strain_rate = rates.min_lateral;
    result_.secondary_lateral_strain_rate = rates.secondary_lateral;
    log(format(
        "creep rates: axial min %.4g 1/s, secondary %.4g 1/s; lateral min %.4g 1/s, secondary %.4g 1/s",
        rates.min_axial, rates.secondary_axial, rates.min_lateral, rates.secondary_lateral));
    result_.creep_steps += out.creep_steps;
    result_.creep_mechanical_steps += out.mechanical_steps;
    if (out.status == RunStatus::Failed) {
      result_.time_to_failure = out.elapsed;
      result_.crack_growth =
          crack_growth(std::vector<HistorySample>(samples_.begin() + hold_first_sample_, samples_.end()),
                       stage_, out.elapsed, 20);
      count_collapse_cracks();
    }
    result_.status = out.status;  // the run's status is that of its last hold
    log(std::string("hold done (") + to_string(out.status) +
        format(
            "): creep time %.6g s, %.0f creep steps, %.0f mechanical steps, longest equilibration %.0f steps",
            out.elapsed, static_cast<double>(out.creep_steps), static_cast<double>(out.mechanical_steps),
            static_cast<double>(out.longest_equilibration)));
  }

  // Cracks of the hold stage_ that failed, by mode, before and during the collapse (Result says which).
  void count_collapse_cracks() {
    Result &r = result_;
    r.creep_cracks_tensile_before_collapse = r.creep_cracks_shear_before_collapse = 0;
    r.collapse_cracks_tensile = r.collapse_cracks_shear = 0;
    for (std::size_t k = 0; k < cracks_.size(); ++k) {
      if (cracks_[k].stage != stage_) continue;
      const bool tensile = cracks_[k].mode == CrackMode::Tensile;
      if (k < hold_equilibration_first_crack_)
        ++(tensile ? r.creep_cracks_tensile_before_collapse : r.creep_cracks_shear_before_collapse);
      else
        ++(tensile ? r.collapse_cracks_tensile : r.collapse_cracks_shear);
    }
    r.creep_cracks_before_collapse =
        r.creep_cracks_tensile_before_collapse + r.creep_cracks_shear_before_collapse;
    log(format(
        "cracks of the hold: %.0f tensile and %.0f shear up to t_f = %.6g s, then %.0f tensile and %.0f "
        "shear in the collapse",
        static_cast<double>(r.creep_cracks_tensile_before_collapse),
        static_cast<double>(r.creep_cracks_shear_before_collapse), r.time_to_failure,
        static_cast<double>(r.collapse_cracks_tensile), static_cast<double>(r.collapse_cracks_shear)));
  }

  void report() {
    log(format("cracks: %.0f tensile, %.0f shear", static_cast<double>(result_.cracks_tensile),
               static_cast<double>(result_.cracks_shear)));
  }

  const Config &cfg_;
  Observer &obs_;
  Engine engine_;
  Result result_;
  std::vector<Crack> cracks_;
  bool capture_log_ = false;               // genesis and relaxation: log lines go to the specimen too
  std::vector<std::string> specimen_log_;  // what they logged
  std::vector<HistorySample> samples_;     // every sample reported (a hold's strain rates use its own)
  std::vector<Snapshot> snapshots_;        // every snapshot reported (checkpoints carry them)
  CreepLoopState hold_;                    // the creep loop of the hold in progress (run_hold runs on it)
  std::size_t hold_first_sample_ = 0;      // index in samples_ of the hold's first sample
  std::size_t hold_equilibration_first_crack_ =
      0;  // index in cracks_ where the hold's last equilibration began
  std::chrono::steady_clock::time_point start_, last_checkpoint_;
  double wall_before_ = 0;  // s of wall time of the sessions before the checkpoint this run resumed from
  int stage_ = 0;
  bool stopped_ = false;                 // a stop was asked for (or the wall-time limit passed)
  std::size_t session_first_stage_ = 0;  // the stage this session began with
  bool first_stage_grace_ = false;       // in that stage, begun at its start: the wall-time limit waits
  bool grace_logged_ = false;
  bool interrupted_ = false;  // ... and the run ended before its protocol did
  double sigma3_ = 0;
  double h0_ = 0, r0_ = 0, lateral_r0_ = 0, area0_ = 0;
  std::vector<std::size_t> gauge_;
  std::vector<double> gauge_rho0_;
  std::size_t peak_sample_ = 0;
};

}  // namespace

void validate(const Config &c) {
  const Material &m = c.material;
  require(m.density > 0, "material.density", "> 0 kg/m^3", m.density);
  require(m.radius_min > 0, "material.dem.radius_min", "> 0 m", m.radius_min);
  require(m.radius_ratio >= 1 && m.radius_ratio <= 10, "material.dem.radius_ratio", "in [1, 10]",
          m.radius_ratio);
  require(m.contact_modulus > 0, "material.dem.contact_modulus", "> 0 Pa", m.contact_modulus);
  require(m.contact_kratio > 0, "material.dem.contact_kratio", "> 0", m.contact_kratio);
  require(m.friction >= 0, "material.dem.friction", ">= 0", m.friction);
  require(m.platen_friction >= 0, "material.dem.platen_friction", ">= 0", m.platen_friction);
  require(m.lateral_wall_friction >= 0, "material.dem.lateral_wall_friction", ">= 0",
          m.lateral_wall_friction);
  require(m.bond_modulus > 0, "material.dem.bond_modulus", "> 0 Pa", m.bond_modulus);
  require(m.bond_kratio > 0, "material.dem.bond_kratio", "> 0", m.bond_kratio);
  require(m.bond_radius_multiplier > 0 && m.bond_radius_multiplier <= 1,
          "material.dem.bond_radius_multiplier", "in (0, 1]", m.bond_radius_multiplier);
  require(m.bond_tensile_strength > 0, "material.dem.bond_tensile_strength", "> 0 Pa",
          m.bond_tensile_strength);
  require(m.bond_shear_strength > 0, "material.dem.bond_shear_strength", "> 0 Pa", m.bond_shear_strength);
  require(m.bond_strength_truncation > 0 && m.bond_strength_truncation <= 10,
          "material.dem.bond_strength_truncation", "in (0, 10] standard deviations",
          m.bond_strength_truncation);
  require(m.bond_tensile_strength_sd >= 0 &&
              m.bond_tensile_strength_sd * m.bond_strength_truncation < m.bond_tensile_strength,
          "material.dem.bond_tensile_strength_sd",
          ">= 0 Pa and below bond_tensile_strength / bond_strength_truncation (every drawn strength > 0)",
          m.bond_tensile_strength_sd);
  require(m.bond_shear_strength_sd >= 0 &&
              m.bond_shear_strength_sd * m.bond_strength_truncation < m.bond_shear_strength,
          "material.dem.bond_shear_strength_sd",
          ">= 0 Pa and below bond_shear_strength / bond_strength_truncation (every drawn strength > 0)",
          m.bond_shear_strength_sd);
  require(m.bond_friction_angle >= 0 && m.bond_friction_angle < 0.5 * kPi, "material.dem.bond_friction_angle",
          "in [0, 90) degrees", m.bond_friction_angle);
  require(m.psc_beta1 >= 0, "material.psc.beta1", ">= 0 m/s", m.psc_beta1);
  require(m.psc_beta2 >= 0, "material.psc.beta2", ">= 0", m.psc_beta2);
  require(m.psc_activation_stress >= 0, "material.psc.activation_stress", ">= 0 Pa", m.psc_activation_stress);
  const Specimen &s = c.specimen;
  require(s.diameter > 0, "specimen.diameter", "> 0 m", s.diameter);
  require(s.height > 0, "specimen.height", "> 0 m", s.height);
  require(s.resolution_scale > 0 && s.resolution_scale <= 1, "specimen.resolution", "in (0, 1]",
          s.resolution_scale);
  const double rmax = m.radius_min * m.radius_ratio * s.resolution_scale;
  std::ostringstream largest;
  largest << "at least 6 x the largest ball radius, 6 x " << rmax << " m = " << 6 * rmax
          << " m (material.dem.radius_min x radius_ratio x specimen.resolution); lower specimen.resolution "
             "or material.dem.radius_min";
  require(s.diameter >= 6 * rmax, "specimen.diameter", largest.str(), s.diameter);
  require(s.height >= 6 * rmax, "specimen.height", largest.str(), s.height);
  const double expected = (1 - c.genesis.target_porosity) * kPi * 0.25 * s.diameter * s.diameter * s.height /
                          (4.0 / 3.0 * kPi * std::pow(m.radius_min * s.resolution_scale, 3));
  if (!(expected < 5e6)) {
    // Name what makes the specimen too large: its size at full resolution, else the resolution.
    std::ostringstream what;
    what << "a specimen of at most ~5 million balls; " << s.diameter << " x " << s.height
         << " m at resolution " << s.resolution_scale << " needs ~" << expected
         << " (balls of material.dem.radius_min x specimen.resolution = " << m.radius_min * s.resolution_scale
         << " m)";
    // The resolution is to blame when the specimen would fit at resolution 1.
    if (s.resolution_scale < 1 && expected * std::pow(s.resolution_scale, 3) < 5e6)
      require(false, "specimen.resolution", what.str(), s.resolution_scale);
    if (s.diameter >= 0.5 * s.height) require(false, "specimen.diameter", what.str(), s.diameter);
    require(false, "specimen.height", what.str(), s.height);
  }
  if (s.packing) {
    const Packing &p = *s.packing;
    require(p.centers.size() == p.radii.size() && !p.centers.empty(), "specimen.packing",
            "a non-empty list of balls", static_cast<double>(p.centers.size()));
    for (std::size_t b = 0; b < p.radii.size(); ++b) {
      const Vec3 &x = p.centers[b];
      require(p.radii[b] > 0 && std::isfinite(p.radii[b]),
              "specimen.packing ball " + std::to_string(b) + " radius", "> 0 m", p.radii[b]);
      require(std::isfinite(x.x + x.y + x.z) && std::hypot(x.x, x.y) < 0.5 * s.diameter && x.z > 0 &&
                  x.z < s.height,
              "specimen.packing ball " + std::to_string(b) + " centre", "inside the specimen cylinder", x.z);
      require(p.radii[b] < 0.5 * std::min(s.diameter, s.height),
              "specimen.packing ball " + std::to_string(b) + " radius",
              "less than half the specimen's diameter and height", p.radii[b]);
    }
    // The balls fit the vessel: their volume below its volume (a porosity above 0), and no ball sits
    // deep inside another (coincident balls have no normal direction). Touching and the overlaps a
    // compacted packing has are fine; more than half the smaller radius is not. Cell hashing: each ball
    // is compared with the balls of its own and the 26 neighbouring cells (cell = the largest diameter).
    double volume = 0, rmax_p = 0;
    for (double r : p.radii) volume += 4.0 / 3.0 * kPi * r * r * r, rmax_p = std::max(rmax_p, r);
    const double vessel = kPi * 0.25 * s.diameter * s.diameter * s.height;
    require(volume < vessel, "specimen.packing ball volume",
            "less than the specimen's volume, " + std::to_string(vessel) + " m^3 (a porosity above 0)",
            volume);
    const double cell = 2.0 * rmax_p;
    const auto key = [&](const Vec3 &x, int dx, int dy, int dz) {
      const auto c = [&](double v, int d) { return static_cast<std::int64_t>(std::floor(v / cell)) + d; };
      return (c(x.x, dx) * 73856093) ^ (c(x.y, dy) * 19349663) ^ (c(x.z, dz) * 83492791);
    };
    std::unordered_multimap<std::int64_t, std::size_t> grid;
    grid.reserve(p.centers.size());
    for (std::size_t b = 0; b < p.centers.size(); ++b) {
      const Vec3 &x = p.centers[b];
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto range = grid.equal_range(key(x, dx, dy, dz));
            for (auto it = range.first; it != range.second; ++it) {
              const std::size_t a = it->second;
              const double overlap = p.radii[a] + p.radii[b] - norm(p.centers[a] - x);
              require(overlap <= 0.5 * std::min(p.radii[a], p.radii[b]),
                      "specimen.packing overlap of balls " + std::to_string(a) + " and " + std::to_string(b),
                      "at most half the smaller radius, " +
                          std::to_string(0.5 * std::min(p.radii[a], p.radii[b])) +
                          " m (coincident or nested balls are not a packing)",
                      overlap);
            }
          }
      grid.emplace(key(x, 0, 0, 0), b);
    }
  }
  const Genesis &g = c.genesis;
  require(g.target_porosity > 0.2 && g.target_porosity < 0.8, "dem.genesis.target_porosity",
          "in (0.2, 0.8): a random packing of spheres cannot be denser", g.target_porosity);
  require(g.initial_radius_factor > 0.1 && g.initial_radius_factor <= 1, "dem.genesis.initial_radius_factor",
          "in (0.1, 1]", g.initial_radius_factor);
  require(g.isotropic_stress > 0, "dem.genesis.isotropic_stress", "> 0 Pa", g.isotropic_stress);
  require(g.isotropic_tolerance > 0 && g.isotropic_tolerance < 1, "dem.genesis.isotropic_tolerance",
          "in (0, 1)", g.isotropic_tolerance);
  require(g.isotropic_ratio >= 1e-6 && g.isotropic_ratio <= 0.1, "dem.genesis.isotropic_ratio",
          "in [1e-6, 0.1]", g.isotropic_ratio);
  require(g.bond_gap_tolerance >= 0 && g.bond_gap_tolerance <= 1, "dem.genesis.bond_gap_tolerance",
          "in [0, 1]", g.bond_gap_tolerance);
  require(g.min_contacts >= 0 && g.min_contacts <= 12, "dem.genesis.min_contacts", "in [0, 12]",
          g.min_contacts);
  require(g.floaters == FloaterTreatment::Grow || g.floaters == FloaterTreatment::Delete,
          "dem.genesis.floaters", "grow (0) or delete (1)", static_cast<double>(g.floaters));
  require(g.floater_count == FloaterCount::Bonds || g.floater_count == FloaterCount::Contacts,
          "dem.genesis.floater_count", "bonds (0) or contacts (1)", static_cast<double>(g.floater_count));
  require(g.floater_max_growth >= 1 && g.floater_max_growth <= 3, "dem.genesis.floater_max_growth",
          "in [1, 3]", g.floater_max_growth);
  require(g.max_steps > 0, "dem.genesis.max_steps", "> 0", g.max_steps);
  require(g.contact_modulus > 0 && std::isfinite(g.contact_modulus), "dem.genesis.contact_modulus", "> 0 Pa",
          g.contact_modulus);
  require(g.contact_kratio > 0 && std::isfinite(g.contact_kratio), "dem.genesis.contact_kratio", "> 0",
          g.contact_kratio);
  const Solver &v = c.solver;
  require(v.timestep_safety > 0 && v.timestep_safety <= 1, "dem.solver.timestep_safety", "in (0, 1]",
          v.timestep_safety);
  require(v.fixed_timestep >= 0, "dem.solver.fixed_timestep", ">= 0 s (0: automatic)", v.fixed_timestep);
  require(v.local_damping >= 0 && v.local_damping < 1, "dem.solver.local_damping", "in [0, 1)",
          v.local_damping);
  require(v.density_scale >= 1, "dem.solver.density_scale", ">= 1", v.density_scale);
  require(v.skin_factor > 0 && v.skin_factor <= 2, "dem.solver.skin_factor", "in (0, 2]", v.skin_factor);
  require(v.threads >= 0, "dem.solver.threads", ">= 0 (0: automatic)", v.threads);
  require(v.sample_interval >= 1, "dem.solver.sample_interval", ">= 1 step", v.sample_interval);
  require(v.equilibrium_ratio > 0 && v.equilibrium_ratio < 1, "dem.solver.equilibrium_ratio", "in (0, 1)",
          v.equilibrium_ratio);
  require(v.servo_gain > 0 && v.servo_gain <= 1, "dem.solver.servo_gain", "in (0, 1]", v.servo_gain);
  require(v.servo_max_velocity > 0, "dem.solver.servo_max_velocity", "> 0 m/s", v.servo_max_velocity);
  require(v.creep_max_equilibrium_steps >= 100, "dem.solver.creep_max_equilibrium_steps", ">= 100",
          v.creep_max_equilibrium_steps);
  require(v.ramp_strain_rate > 0 && v.ramp_strain_rate <= 10, "dem.solver.ramp_strain_rate",
          "in (0, 10] 1/s of mechanical time", v.ramp_strain_rate);
  require(v.checkpoint_interval >= 0, "dem.solver.checkpoint_interval", ">= 0 s (0: every creep step)",
          v.checkpoint_interval);
  require(v.max_wall_time >= 0, "dem.solver.max_wall_time", ">= 0 s (0: no limit)", v.max_wall_time);
  if (v.fixed_timestep > 0) {
    // Engine::choose_timestep refuses a fixed step above the critical one. A ball's critical step is at
    // most that against the two walls it may touch, sqrt(m / (2 (kn + ks))) with the wall's kn = pi r E*,
    // which is r sqrt(2 rho / (3 E* (1 + 1/kappa*))) with rho the scaled density; the smallest ball is
    // no larger than the largest radius, so a step above this bound at that radius can never be taken.
    double r_big = rmax;
    if (s.packing && !s.packing->radii.empty())
      r_big = *std::max_element(s.packing->radii.begin(), s.packing->radii.end());
    const double bound = r_big * std::sqrt(2 * v.density_scale * m.density /
                                           (3 * m.contact_modulus * (1 + 1 / m.contact_kratio)));
    require(v.fixed_timestep <= bound, "dem.solver.fixed_timestep",
            "below the critical time step, which for this material and specimen is at most " +
                format("%g", bound) + " s (0: automatic)",
            v.fixed_timestep);
  }
  {
    const auto names = creep_scheme_names();
    if (std::find(names.begin(), names.end(), v.creep_scheme) == names.end()) {
      std::string allowed;
      for (const auto &n : names) allowed += (allowed.empty() ? "" : " | ") + n;
      throw ConfigError("dem.solver.creep_scheme = '" + v.creep_scheme + "': must be one of " + allowed);
    }
  }
  for (std::size_t k = 0; k < c.protocol.size(); ++k) {
    const Stage &st = c.protocol[k];
    const std::string at = "protocol[" + std::to_string(k) + "]";
    try {
      protocol::check_stage(st, k);
    } catch (const protocol::ProtocolError &e) {
      throw ConfigError(e.what());
    }
    if (st.kind == StageKind::LoadStrain)
      require(st.axial_strain_rate <= 10, at + ".axial_strain_rate", "in (0, 10] 1/s of mechanical time",
              st.axial_strain_rate);
    if (st.kind == StageKind::Confine && k > 0 && st.confining_pressure > 0 &&
        c.protocol.front().kind != StageKind::Confine)
      throw ConfigError(
          at + ".pressure: confinement must be the first stage (the lateral wall is removed otherwise)");
  }
}

bool Observer::find_specimen(std::uint64_t, BondedSpecimen &) { return false; }

Packing generate_packing(const Config &config, Observer &observer) {
  validate(config);
  Simulation sim(config, observer);
  return sim.packing_only();
}

Result run(const Config &config, Observer &observer) {
  validate(config);
  Simulation sim(config, observer);
  return sim.run();
}

Result resume(const Config &config, Observer &observer, const Checkpoint &checkpoint) {
  validate(config);
  Simulation sim(config, observer);
  return sim.run(&checkpoint);
}

}  // namespace rockcreep::dem
