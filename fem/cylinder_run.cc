// Cylinder problem, part 5: the time loop over the protocol's stages (adaptive steps, exact landing on
// stage ends, cut-back on non-convergence, failure detection), and the run_cylinder entry.
#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>

#include <petscsys.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "fem/checkpoint.h"
#include "fem/cylinder.h"
#include "fem/cylinder_problem.h"
#include "fem/stage_monitor.h"

namespace rockcreep::fem {

using namespace dealii;

void CylinderProblem::emit_sample(std::int64_t step, double time, int stage, const Loads &loads,
                                  const Measurements &m) {
  HistorySample s;
  s.step = step;
  s.time = time;
  s.stage = stage;
  s.axial_stress = m.axial_stress;
  s.confining_stress = loads.sigma3;
  s.axial_strain = m.axial_strain;
  s.lateral_strain = m.lateral_strain;
  s.volumetric_strain = m.axial_strain + 2 * m.lateral_strain;
  s.max_damage = m.max_damage;
  s.mean_damage = m.mean_damage;
  s.damaged_fraction = m.damaged_fraction;
  s.yielded_fraction = m.yielded_fraction;
  s.damaged_depth = m.damaged_depth;
  s.yielded_depth = m.yielded_depth;
  s.max_surface_damage = m.max_surface_damage;
  samples_.push_back(s);
  observer_.on_sample(s);
}

namespace {
// The time at which a rate that was `rate0` at time t0 and is `rate1` (> threshold) at time t1 passed
// `threshold`: log-linear interpolation between them (linear when rate0 <= 0), at most `latest`; `latest`
// when there is no earlier rate (NaN).
double failure_crossing(double t0, double rate0, double t1, double rate1, double latest, double threshold) {
  if (!(rate0 < threshold) || !(t1 > t0)) return latest;
  const double w = rate0 > 0 ? std::log(threshold / rate0) / std::log(rate1 / rate0)
                             : (threshold - rate0) / (rate1 - rate0);
  return std::min(latest, t0 + w * (t1 - t0));
}
}  // namespace

Result CylinderProblem::run(const std::string *checkpoint) {
  const auto wall_start = std::chrono::steady_clock::now();
  const Solver &sv = config_.solver;
  make_grid();
  setup_system();
  setup_quadrature_point_history();

  const std::string stem = observer_.field_output_stem();
  const bool checkpoints = observer_.wants_checkpoints();
  LoopState L;
  AssemblyStats stats;
  if (checkpoint) {
    // Resume: every rank's state and the loop's; the samples so far are reported again.
    restore_checkpoint(*checkpoint, L);
    work_ = L.work;
    for (const auto &s : samples_) observer_.on_sample(s);
  } else {
    // Initial state: unloaded, everything zero.
    solve_step(L.loads, 0, stats);
    accept_step(0);
    L.m = measure(stats);
    emit_sample(0, 0, 0, L.loads, L.m);
    L.dt = sv.initial_timestep;
  }
  Result result = L.result;
  result.dofs = dof_handler_.n_dofs();
  Measurements &m = L.m;
  Loads &loads = L.loads;
  std::int64_t &step = L.step;
  double &t = L.t, &dt = L.dt;
  auto last_progress = std::chrono::steady_clock::now();
  auto last_checkpoint = last_progress;

  // One stage of the protocol: adaptive steps within the stage's duration (protocol/monitor.h ends it).
  // `resumed`: the stage is the checkpoint's, in progress: its start and outcomes so far come from L.
  auto run_stage = [&](std::size_t si, const Stage &stage, const StagePlan &plan, bool resumed) {
    if (!resumed) {
      L.stage = si, L.t0 = t, L.platen0 = m.platen_displacement;
      L.stage_start = SpecimenState{loads.sigma1, loads.sigma3, m.axial_strain};
      L.lateral0 = m.lateral_strain;
      L.outcomes.clear();
      L.result = result;
      // The mean axial rate of the stage's last accepted step and the middle of that step (for the time
      // at which a hold's creep rate passes solver.failure_strain_rate); NaN before the first step.
      L.last_rate = std::numeric_limits<double>::quiet_NaN(), L.last_middle = t;
      if (stage.kind == StageKind::Hold || plan.ramp) dt = sv.initial_timestep;
      predictor_increments_ = 0;
      observer_.on_message("fem: stage " + std::to_string(si) + " (" + stage.name + ")");
    }
    const double t0 = L.t0, platen0 = L.platen0;
    StageMonitor monitor(plan, sv, t0, L.stage_start.axial_strain, L.lateral0);
    StageEnd end = StageEnd::Continue;
    if (resumed) {
      // The monitor and the results as the uninterrupted run had them: the stage's outcomes replayed.
      result = L.result;
      for (const StepOutcome &o : L.outcomes) end = monitor.after_step(o, result);
    }

    while (end == StageEnd::Continue) {
      double h = monitor.step_within(t, std::min(dt, sv.max_timestep));
      if (h <= 0) break;  // the stage has run its course
      if (plan.ramp) h = std::min(h, plan.duration / sv.min_steps_per_ramp);
      bool at_time_limit = false;
      if (t + h >= sv.max_time) h = sv.max_time - t, at_time_limit = true;
      const double tau = t + h - t0;
      Loads next;
      next.sigma1 = plan.sigma1(tau);
      next.sigma3 = plan.sigma3(tau);
      next.strain_control = plan.strain_control;
      next.platen_displacement = platen0 - plan.axial_strain_rate * config_.mesh.height * tau;

      const bool converged = solve_step(next, h, stats);
      const double ratio = std::max(stats.max_inelastic_increment / sv.max_inelastic_increment,
                                    stats.max_damage_increment / sv.max_damage_increment);
      if (!converged || (ratio > 2 && h > sv.min_timestep)) {
        dt = converged ? h * std::max(0.1, 0.9 / ratio) : h / 4;
        if (!converged)
          observer_.on_message("fem: step " + std::to_string(h) + " s not converged (" + failure_reason_ +
                               ")");
        if (dt < sv.min_timestep) {
          // No equilibrium even with the smallest step: the specimen has failed (loss of stability).
          end = monitor.fail(t, result);
          observer_.on_message("fem: no equilibrium at t = " + std::to_string(t) + " s: failure");
        }
        continue;
      }

      accept_step(h);
      t += h;
      ++step;
      const double previous_axial_strain = m.axial_strain;
      m = measure(stats);
      loads = next;
      if (plan.strain_control) loads.sigma1 = m.axial_stress;
      emit_sample(step, t, static_cast<int>(si), loads, m);
      // Progress: a line every 5 s of wall time.
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_progress).count() >= 5.0) {
        last_progress = now;
        char line[256];
        std::snprintf(
            line, sizeof line,
            "fem: t = %.6g s (stage %zu, %.6g s into it), step %lld, dt %.3g s, axial strain %.5f%%, "
            "lateral %.5f%%, axial rate %.3g 1/s, mean damage %.4f, max %.4f",
            t, si, t - t0, static_cast<long long>(step), h, 100 * m.axial_strain, 100 * m.lateral_strain,
            (m.axial_strain - previous_axial_strain) / h, m.mean_damage, m.max_damage);
        observer_.on_message(line);
      }
      if (!stem.empty() && sv.field_output_every > 0 && step % sv.field_output_every == 0)
        output_results(stem, output_index_++, t);

      // A Krylov restart point: the AMG solver is created anew after it in every run (a resumed run starts
      // with a new one), so a checkpoint is taken only here, and a stop waits for one.
      const bool restart_point = step % kKrylovRestartSteps == 0 || krylov_.rebuild_pending();
      // Every rank must take the same decision: a stop request on any rank stops all.
      stop_latched_ = stop_latched_ || Utilities::MPI::max(observer_.stop_requested() ? 1 : 0, comm_) == 1;

      StepOutcome o;
      o.time = t, o.dt = h;
      o.axial_stress = m.axial_stress, o.axial_strain = m.axial_strain, o.lateral_strain = m.lateral_strain;
      // Failure is a specimen-level event (a single point at critical damage, e.g. at a bonded-end corner
      // where the stress is singular, would make t_f depend on the mesh): the mean damage reaching the
      // critical one, or in a hold the axial creep rate running away past solver.failure_strain_rate.
      const double axial_rate = (m.axial_strain - previous_axial_strain) / h;
      const bool runaway = stage.kind == StageKind::Hold && axial_rate > sv.failure_strain_rate;
      o.failed = m.mean_damage >= config_.material.critical_damage || runaway;
      // t_f of a runaway: when the rate passed the failure rate, between the middles of the last two steps
      // (a step's mean rate is its rate at the middle to second order), log-linearly (the rate grows about
      // exponentially there). Taking the step's end would add up to one step to t_f, a first-order error.
      const double crossing = runaway ? failure_crossing(L.last_middle, L.last_rate, t - h / 2, axial_rate, t,
                                                         sv.failure_strain_rate)
                                      : t;
      L.last_rate = axial_rate, L.last_middle = t - h / 2;
      o.inelastic_rate = stats.max_inelastic_increment / h;
      o.damage_growing = stats.max_damage_increment > 0;
      o.at_time_limit = at_time_limit;
      o.stop_requested = stop_latched_ && (restart_point || !checkpoints);
      end = monitor.after_step(o, result);
      if (end == StageEnd::Failed) {
        if (runaway) result.time_to_failure = crossing - t0;
        observer_.on_message("fem: critical damage or runaway creep at t = " + std::to_string(t) + " s");
      }
      dt = h * std::min(2.0, 0.9 / std::max(ratio, 0.45));
      if (restart_point) krylov_.reset();
      o.stop_requested = false;  // replayed on resume, the step goes on
      L.outcomes.push_back(o);
      if (checkpoints && restart_point && (end == StageEnd::Continue || end == StageEnd::Stopped)) {
        const bool due =
            Utilities::MPI::max(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() >=
                        sv.checkpoint_interval
                    ? 1
                    : 0,
                comm_) == 1;
        if (due || end == StageEnd::Stopped) {
          L.work = work_;
          const std::string bytes = save_checkpoint(L);
          if (Utilities::MPI::this_mpi_process(comm_) == 0) observer_.on_checkpoint(bytes);
          last_checkpoint = std::chrono::steady_clock::now();
        }
      }
    }
    monitor.finish(result);
    if (!stem.empty()) output_results(stem, output_index_++, t);
    return end == StageEnd::Continue ? StageEnd::NextStage : end;
  };
  // Ramps and holds start from the loads the boundaries apply (a strain-controlled stage leaves the
  // measured axial stress there).
  auto specimen = protocol::specimen_of(
      [&] {
        return SpecimenState{loads.sigma1, loads.sigma3, m.axial_strain};
      },
      [&](std::size_t si, const Stage &stage, const StagePlan &plan) {
        return run_stage(si, stage, plan, false);
      });
  if (checkpoint) {
    const std::size_t si = L.stage;
    const Stage &stage = config_.protocol.at(si);
    const StageEnd e = run_stage(si, stage, protocol::plan_stage(stage, L.stage_start), true);
    if (!protocol::ends_run(e)) protocol::run_protocol(config_.protocol, specimen, si + 1);
  } else {
    protocol::run_protocol(config_.protocol, specimen);
  }
  result.steps = step;
  result.newton_iterations = work_.newton_iterations;
  result.linear_iterations = work_.linear_iterations;
  result.assembly_time = work_.assembly_time;
  result.preconditioner_time = work_.preconditioner_time;
  result.krylov_time = work_.krylov_time;
  result.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

Result run_cylinder(const Config &config, Observer &observer, MPI_Comm communicator) {
  CylinderProblem problem(config, observer, communicator);
  return problem.run();
}

Result resume_cylinder(const Config &config, Observer &observer, MPI_Comm communicator,
                       const std::string &checkpoint) {
  CylinderProblem problem(config, observer, communicator);
  return problem.run(&checkpoint);
}

void ensure_mpi_and_petsc() {
  static std::unique_ptr<Utilities::MPI::MPI_InitFinalize> guard;
  int mpi_initialized = 0;
  MPI_Initialized(&mpi_initialized);
  if (!mpi_initialized) {
    static int argc = 1;
    static char name[] = "rockcreep";
    static char *args[] = {name, nullptr};
    static char **argv = args;
    guard = std::make_unique<Utilities::MPI::MPI_InitFinalize>(argc, argv, 1);
    return;
  }
  PetscBool petsc_initialized = PETSC_FALSE;
  PetscInitialized(&petsc_initialized);
  if (!petsc_initialized) PetscInitializeNoArguments();
}

}  // namespace rockcreep::fem
