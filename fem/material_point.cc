// 0-D material-point driver with SUNDIALS ARKODE (see material_point.h).
#include "fem/material_point.h"

#include <arkode/arkode_arkstep.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "fem/law.h"
#include "fem/run.h"
#include "fem/stage_monitor.h"

namespace rockcreep::fem {

namespace {

// State vector layout: viscoplastic strain (6), primary strain (6), damage, accumulated multiplier,
// sigma1, sigma3 (Pa, compression positive).
constexpr int n_state = 16;
constexpr int i_vp = 0, i_k = 6, i_D = 12, i_gamma = 13, i_s1 = 14, i_s3 = 15;
constexpr unsigned comp[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

Strain unpack(const double *y) {
  Strain e;
  for (int c = 0; c < 6; ++c) e[comp[c][0]][comp[c][1]] = y[c];
  return e;
}
void pack(const Strain &e, double *y) {
  for (int c = 0; c < 6; ++c) y[c] = e[comp[c][0]][comp[c][1]];
}

struct Context {
  const ViscoplasticDamageLaw *law;
  StagePlan plan;
  double failure_rate;  // 1/s, runaway axial creep rate of a hold (solver.failure_strain_rate)
  bool hold;            // the stage is a hold (constant stress): the rate criterion applies
};

LawState state_of(const double *y) {
  LawState s;
  s.viscoplastic_strain = unpack(y + i_vp);
  s.primary_strain = unpack(y + i_k);
  s.damage = y[i_D];
  s.accumulated_viscoplastic_strain = y[i_gamma];
  return s;
}

Stress effective_stress(const double *y) {
  Stress s;
  const double D = std::min(y[i_D], 1 - 1e-12);
  s[0][0] = -y[i_s1] / (1 - D);
  s[1][1] = s[2][2] = -y[i_s3] / (1 - D);
  return s;
}

int rhs(sunrealtype, N_Vector yv, N_Vector ydotv, void *user) {
  const auto &ctx = *static_cast<Context *>(user);
  const double *y = N_VGetArrayPointer(yv);
  double *yd = N_VGetArrayPointer(ydotv);
  const LawState state = state_of(y);
  const LawRates r = ctx.law->rates(effective_stress(y), state);
  pack(r.viscoplastic_strain, yd + i_vp);
  pack(r.primary_strain, yd + i_k);
  yd[i_D] = r.damage;
  yd[i_gamma] = r.accumulated_viscoplastic_strain;
  if (ctx.plan.strain_control) {
    const Material &m = ctx.law->material();
    const double D = std::min(y[i_D], 1 - 1e-12);
    yd[i_s3] = 0;
    yd[i_s1] = (1 - D) * m.youngs_modulus *
                   (ctx.plan.axial_strain_rate + r.viscoplastic_strain[0][0] + r.primary_strain[0][0]) -
               (y[i_s1] - 2 * m.poisson_ratio * y[i_s3]) * r.damage / (1 - D);
  } else {
    yd[i_s1] = ctx.plan.sigma1_rate();
    yd[i_s3] = ctx.plan.sigma3_rate();
  }
  return std::isfinite(yd[i_D]) && std::isfinite(yd[i_s1]) ? 0 : 1;
}

// Roots: critical damage, and (in a hold) the axial creep rate reaching solver.failure_strain_rate
// (runaway), the specimen-level criterion of the 3D model. Under constant stress the axial strain rate is
// that of the viscoplastic and Kelvin strains plus the elastic strain growing with D (sigma~ = sigma/(1-D)).
int failure_root(sunrealtype, N_Vector yv, sunrealtype *g, void *user) {
  const auto &ctx = *static_cast<Context *>(user);
  const double *y = N_VGetArrayPointer(yv);
  g[0] = y[i_D] - ctx.law->material().critical_damage;
  g[1] = -1;
  if (ctx.hold) {
    const Stress sigma_eff = effective_stress(y);
    const LawRates r = ctx.law->rates(sigma_eff, state_of(y));
    const double elastic = ctx.law->elastic_strain(sigma_eff)[0][0] * r.damage / (1 - y[i_D]);
    const double shortening_rate = -(r.viscoplastic_strain[0][0] + r.primary_strain[0][0] + elastic);
    g[1] = shortening_rate - ctx.failure_rate;
  }
  return 0;
}

HistorySample sample_of(const ViscoplasticDamageLaw &law, const double *y, double t, int stage,
                        std::int64_t step) {
  const Strain eps = law.elastic_strain(effective_stress(y)) + unpack(y + i_vp) + unpack(y + i_k);
  HistorySample s;
  s.step = step;
  s.time = t;
  s.stage = stage;
  s.axial_stress = y[i_s1];
  s.confining_stress = y[i_s3];
  s.axial_strain = -eps[0][0];
  s.lateral_strain = -eps[1][1];
  s.volumetric_strain = s.axial_strain + 2 * s.lateral_strain;
  s.max_damage = s.mean_damage = y[i_D];
  return s;
}

void check(int flag, const char *what) {
  if (flag < 0)
    throw std::runtime_error(std::string("fem material point: ") + what + " failed, flag " +
                             std::to_string(flag));
}

}  // namespace

Result run_material_point(const Config &config, Observer &observer, const MaterialPointOptions &options) {
  validate(config);
  const auto wall_start = std::chrono::steady_clock::now();
  const ViscoplasticDamageLaw law(config.material);
  const Solver &sv = config.solver;
  Result result;
  result.dofs = n_state;

  SUNContext sun = nullptr;
  check(SUNContext_Create(nullptr, &sun), "SUNContext_Create");
  N_Vector y = N_VNew_Serial(n_state, sun), atol = N_VNew_Serial(n_state, sun);
  N_VConst(0, y);
  double *a = N_VGetArrayPointer(atol);
  for (int i = 0; i < n_state; ++i) a[i] = 1e-13;
  a[i_D] = 1e-11;
  a[i_s1] = a[i_s3] = 1e-3;  // Pa
  SUNMatrix A = SUNDenseMatrix(n_state, n_state, sun);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, sun);

  double t = 0;
  std::int64_t step = 0;
  observer.on_sample(sample_of(law, N_VGetArrayPointer(y), t, 0, step));
  // One stage: ARKODE from the stage's start to its end (protocol/monitor.h ends it earlier).
  auto run_stage = [&](std::size_t si, const Stage &stage, const StagePlan &plan) {
    double *yp = N_VGetArrayPointer(y);
    const double strain_now = sample_of(law, yp, t, 0, 0).axial_strain;
    Context ctx{&law, plan, sv.failure_strain_rate, stage.kind == StageKind::Hold};
    yp[i_s1] = ctx.plan.sigma1_start;  // a hold or a change of confinement applies its load at once
    yp[i_s3] = ctx.plan.sigma3_start;
    const double t0 = t;
    const double t_end = std::min(t0 + ctx.plan.duration, sv.max_time);
    StageMonitor monitor(ctx.plan, sv, t0, strain_now, sample_of(law, yp, t, 0, 0).lateral_strain);
    if (!(t_end > t) || monitor.step_within(t, t_end - t) <= 0) return StageEnd::NextStage;
    double max_step = options.max_step > 0 ? options.max_step : sv.max_timestep;
    if (ctx.plan.ramp) max_step = std::min(max_step, ctx.plan.duration / sv.min_steps_per_ramp);

    void *mem = ARKStepCreate(nullptr, rhs, t, y, sun);
    if (!mem) throw std::runtime_error("fem material point: ARKStepCreate failed");
    check(ARKStepSVtolerances(mem, options.relative_tolerance, atol), "ARKStepSVtolerances");
    check(ARKStepSetUserData(mem, &ctx), "ARKStepSetUserData");
    check(ARKStepSetLinearSolver(mem, LS, A), "ARKStepSetLinearSolver");
    check(ARKStepSetMaxNumSteps(mem, 1000000), "ARKStepSetMaxNumSteps");
    check(ARKStepSetMaxStep(mem, max_step), "ARKStepSetMaxStep");
    check(ARKStepSetInitStep(mem, std::min(sv.initial_timestep, (t_end - t) / 10)), "ARKStepSetInitStep");
    check(ARKStepSetStopTime(mem, t_end), "ARKStepSetStopTime");
    check(ARKStepRootInit(mem, 2, failure_root), "ARKStepRootInit");
    // Near a run-away the step can shrink below the time's resolution; the loop below reads ARKODE's
    // failure as the specimen's, so its warnings (t + h = t) and messages are not the user's concern.
    check(ARKStepSetMaxHnilWarns(mem, -1), "ARKStepSetMaxHnilWarns");
    check(ARKStepSetErrHandlerFn(
              mem, [](int, const char *, const char *, char *, void *) {}, nullptr),
          "ARKStepSetErrHandlerFn");

    StageEnd end = StageEnd::Continue;
    while (end == StageEnd::Continue) {
      sunrealtype tr = t;
      const int flag = ARKStepEvolve(mem, t_end, y, &tr, ARK_ONE_STEP);
      if (flag < 0) {
        // The integrator cannot follow the acceleration any further: report as failure.
        end = monitor.fail(t, result);
        break;
      }
      const double h = tr - t;
      t = tr;
      ++step;
      yp = N_VGetArrayPointer(y);
      const HistorySample s = sample_of(law, yp, t, static_cast<int>(si), step);
      observer.on_sample(s);
      const LawRates r = law.rates(effective_stress(yp), state_of(yp));
      StepOutcome o;
      o.time = t, o.dt = h;
      o.axial_stress = s.axial_stress, o.axial_strain = s.axial_strain, o.lateral_strain = s.lateral_strain;
      o.failed = flag == ARK_ROOT_RETURN;
      o.inelastic_rate = r.accumulated_viscoplastic_strain;
      o.damage_growing = r.damage > 0;
      o.stop_requested = observer.stop_requested();
      o.at_time_limit = t >= t_end && t_end >= sv.max_time && t0 + ctx.plan.duration > sv.max_time;
      end = monitor.after_step(o, result);
      if (end == StageEnd::Continue && t >= t_end) end = StageEnd::NextStage;
    }
    monitor.finish(result);
    ARKStepFree(&mem);
    return end;
  };
  auto specimen = protocol::specimen_of(
      [&] {
        const double *yp = N_VGetArrayPointer(y);
        return SpecimenState{yp[i_s1], yp[i_s3], sample_of(law, yp, t, 0, 0).axial_strain};
      },
      run_stage);
  protocol::run_protocol(config.protocol, specimen);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  N_VDestroy(atol);
  SUNContext_Free(&sun);
  result.steps = step;
  result.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace rockcreep::fem
