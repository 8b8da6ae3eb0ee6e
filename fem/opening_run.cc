// Opening, part 3: the time loop over the stages (adaptive steps, exact landing on stage ends and field
// times, cut-back on non-convergence, spalling and collapse), wall measurements, profiles and fields.
#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "fem/opening_problem.h"

namespace rockcreep::fem {

using namespace dealii;

// The log-polar grid: the inward radial displacement of each wall point; a mesh from a file: each
// monitored point's displacement along the excavation boundary's normal out of the rock.
template <int dim>
std::vector<double> OpeningProblem<dim>::wall_convergence() const {
  if (from_file_) {
    const auto u = point_displacements();
    std::vector<double> c(u.size(), 0.0);
    for (std::size_t k = 0; k < u.size(); ++k) {
      const auto &n = mesh_info_.points[k].normal;
      c[k] = u[k][0] * n[0] + u[k][1] * n[1] + u[k][2] * n[2];
    }
    return c;
  }
  std::vector<double> u(config_.wall_points.size(), 0.0);
  for (std::size_t k = 0; k < u.size(); ++k) {
    if (wall_dofs_[k][0] == numbers::invalid_dof_index) continue;
    const double angle = config_.wall_points[k].angle;
    u[k] = -(solution_(wall_dofs_[k][0]) * std::cos(angle) + solution_(wall_dofs_[k][1]) * std::sin(angle));
  }
  Utilities::MPI::sum(ArrayView<const double>(u), comm_, ArrayView<double>(u));
  return u;
}

template <int dim>
std::vector<std::array<double, 3>> OpeningProblem<dim>::point_displacements() const {
  std::vector<double> u(3 * wall_dofs_.size(), 0.0);
  for (std::size_t k = 0; k < wall_dofs_.size(); ++k)
    if (wall_dofs_[k][0] != numbers::invalid_dof_index)
      for (unsigned c = 0; c < 3; ++c) u[3 * k + c] = solution_(wall_dofs_[k][c]);
  Utilities::MPI::sum(ArrayView<const double>(u), comm_, ArrayView<double>(u));
  std::vector<std::array<double, 3>> out(wall_dofs_.size());
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = {u[3 * k], u[3 * k + 1], u[3 * k + 2]};
  return out;
}

// Quadrature points whose angle is within 0.3 of a cell's angular width from a wall point's radial line
// (the row of points nearest the line on each side of it), in polar axes and rock-mechanics signs.
template <int dim>
void OpeningProblem<dim>::emit_profile(int stage, double time) {
  const double width =
      2 * M_PI / (config_.mesh.circumferential_cells * std::pow(2.0, config_.mesh.refinements));
  constexpr unsigned kFields = 11;
  const double layer = config_.mesh.slice_thickness /
                       (std::max(1, config_.mesh.slice_cells) * std::pow(2.0, config_.mesh.refinements));
  std::vector<double> packed;
  FEValues<dim> fv(mapping_, fe_, quadrature_, update_quadrature_points);
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fv.reinit(cell);
    const auto history = history_.get_data(cell);
    for (unsigned q = 0; q < history.size(); ++q) {
      const Point<dim> &p = fv.quadrature_point(q);
      if (dim == 3 && p[dim - 1] > layer) continue;  // a slice: the layer of cells at z = 0
      const double theta = std::atan2(p[1], p[0]);
      for (std::size_t ray = 0; ray < config_.wall_points.size(); ++ray) {
        const double d = std::remainder(theta - config_.wall_points[ray].angle, 2 * M_PI);
        if (std::abs(d) > 0.3 * width) continue;
        const Stress &s = history[q]->stress;
        const double c = std::cos(theta), sn = std::sin(theta);
        const double rr = c * c * s[0][0] + 2 * c * sn * s[0][1] + sn * sn * s[1][1];
        const double tt = sn * sn * s[0][0] - 2 * c * sn * s[0][1] + c * c * s[1][1];
        const double rt = (c * c - sn * sn) * s[0][1] + c * sn * (s[1][1] - s[0][0]);
        const double rz = c * s[0][2] + sn * s[1][2], tz = -sn * s[0][2] + c * s[1][2];
        packed.insert(packed.end(),
                      {static_cast<double>(ray), std::hypot(p[0], p[1]), theta, -rr, -tt, -s[2][2], -rt, -rz,
                       -tz, history[q]->old_state.damage, history[q]->equivalent_stress});
      }
    }
  }
  const auto all = Utilities::MPI::gather(comm_, packed, 0);
  std::vector<ProfilePoint> points;
  for (const auto &part : all)
    for (std::size_t i = 0; i + kFields <= part.size(); i += kFields) {
      ProfilePoint pp;
      pp.ray = static_cast<int>(part[i]);
      pp.radius = part[i + 1], pp.angle = part[i + 2];
      pp.sigma_rr = part[i + 3], pp.sigma_tt = part[i + 4], pp.sigma_zz = part[i + 5];
      pp.sigma_rt = part[i + 6], pp.sigma_rz = part[i + 7], pp.sigma_tz = part[i + 8];
      pp.damage = part[i + 9], pp.equivalent_stress = part[i + 10];
      points.push_back(pp);
    }
  std::sort(points.begin(), points.end(), [](const ProfilePoint &x, const ProfilePoint &y) {
    return x.ray != y.ray ? x.ray < y.ray : x.radius != y.radius ? x.radius < y.radius : x.angle < y.angle;
  });
  observer_.on_profile(stage, time, points);
}

// Fields for ParaView: displacement (x, y in-plane as a vector, z along the axis), and cell averages of the
// damage, the equivalent stress, the accumulated viscoplastic strain and the stress in polar axes
// (compression positive; a mesh from a file: in x, y, z). One .pvtu (with a .vtu per rank) per output
// time, and a .pvd series.
template <int dim>
void OpeningProblem<dim>::output_fields(const std::string &stem, double time) {
  const std::size_t n_cells = triangulation_.n_active_cells();
  Vector<float> damage(n_cells), seq(n_cells), gamma(n_cells), srr(n_cells), stt(n_cells), szz(n_cells),
      srt(n_cells);
  FEValues<dim> fv(mapping_, fe_, quadrature_, update_quadrature_points);
  for (const auto &cell : dof_handler_.active_cell_iterators()) {
    if (!cell->is_locally_owned()) continue;
    fv.reinit(cell);
    const auto history = history_.get_data(cell);
    const double n_q = static_cast<double>(history.size());
    const auto i = cell->active_cell_index();
    for (unsigned q = 0; q < history.size(); ++q) {
      const OpeningPointData &pt = *history[q];
      const Point<dim> &p = fv.quadrature_point(q);
      const double theta = std::atan2(p[1], p[0]), c = std::cos(theta), sn = std::sin(theta);
      const Stress &s = pt.stress;
      damage[i] += pt.old_state.damage / n_q;
      seq[i] += pt.equivalent_stress / n_q;
      gamma[i] += pt.old_state.accumulated_viscoplastic_strain / n_q;
      if (from_file_) {  // Cartesian: xx, yy, zz, xy
        srr[i] -= s[0][0] / n_q;
        stt[i] -= s[1][1] / n_q;
        szz[i] -= s[2][2] / n_q;
        srt[i] -= s[0][1] / n_q;
        continue;
      }
      srr[i] -= (c * c * s[0][0] + 2 * c * sn * s[0][1] + sn * sn * s[1][1]) / n_q;
      stt[i] -= (sn * sn * s[0][0] - 2 * c * sn * s[0][1] + c * c * s[1][1]) / n_q;
      szz[i] -= s[2][2] / n_q;
      srt[i] -= ((c * c - sn * sn) * s[0][1] + c * sn * (s[1][1] - s[0][0])) / n_q;
    }
  }
  DataOut<dim> data_out;
  data_out.attach_dof_handler(dof_handler_);
  std::vector<DataComponentInterpretation::DataComponentInterpretation> kind(
      dim, DataComponentInterpretation::component_is_part_of_vector);
  if (dim == 2) kind.push_back(DataComponentInterpretation::component_is_scalar);
  data_out.add_data_vector(
      solution_ghosted_,
      std::vector<std::string>{"displacement", "displacement", dim == 2 ? "displacement_z" : "displacement"},
      DataOut<dim>::type_dof_data, kind);
  data_out.add_data_vector(damage, "damage");
  data_out.add_data_vector(seq, "equivalent_stress");
  data_out.add_data_vector(gamma, "viscoplastic_strain");
  data_out.add_data_vector(srr, from_file_ ? "stress_xx" : "stress_rr");
  data_out.add_data_vector(stt, from_file_ ? "stress_yy" : "stress_tt");
  data_out.add_data_vector(szz, "stress_zz");
  data_out.add_data_vector(srt, from_file_ ? "stress_xy" : "stress_rt");
  data_out.build_patches(mapping_, config_.mesh.degree, DataOut<dim>::curved_inner_cells);
  const auto slash = stem.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "./" : stem.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? stem : stem.substr(slash + 1);
  const std::string pvtu = data_out.write_vtu_with_pvtu_record(dir, base, output_index_++, comm_, 4);
  pvd_records_.emplace_back(time, pvtu);
  if (Utilities::MPI::this_mpi_process(comm_) == 0) {
    const std::string pvd = stem + ".pvd";
    {
      std::ofstream out(pvd + ".tmp");
      DataOutBase::write_pvd_record(out, pvd_records_);
    }
    std::rename((pvd + ".tmp").c_str(), pvd.c_str());
  }
}

template <int dim>
StructureResult OpeningProblem<dim>::run() {
  const auto wall_start = std::chrono::steady_clock::now();
  const Solver &sv = config_.solver;
  make_grid();
  setup_system();
  StructureResult result;
  result.dofs = static_cast<std::int64_t>(dof_handler_.n_dofs());
  const std::string stem = observer_.field_output_stem();
  const double critical = law_.material().critical_damage;
  if (from_file_) {
    char line[300];
    std::snprintf(line, sizeof line, "fem: mesh %s (%dD%s): %u cells, %lld dofs",
                  config_.file_mesh.file.c_str(), dim, dim == 2 ? " section" : "",
                  triangulation_.n_global_active_cells(), static_cast<long long>(result.dofs));
    observer_.on_message(line);
    for (std::size_t k = 0; k < mesh_info_.points.size(); ++k) {
      const auto &p = mesh_info_.points[k];
      std::snprintf(line, sizeof line,
                    "fem: point %s at the vertex (%.6g, %.6g, %.6g), normal (%.4f, %.4f, %.4f)",
                    config_.file_mesh.points[k].name.c_str(), p.at[0], p.at[1], p.at[2], p.normal[0],
                    p.normal[1], p.normal[2]);
      observer_.on_message(line);
    }
  } else {
    char line[200];
    std::snprintf(line, sizeof line, "fem: opening a = %.4g m in a disc of R = %.4g m: %u cells, %lld dofs",
                  config_.mesh.radius, config_.mesh.outer_radius, triangulation_.n_global_active_cells(),
                  static_cast<long long>(result.dofs));
    observer_.on_message(line);
  }
  const LawUpdate rest = law_.update(LawState{}, law_.elastic_strain(in_situ_), 0);
  if (law_.creep_rate(rest.equivalent_stress) > 0 || law_.damage_drive(rest.equivalent_stress) > 0)
    observer_.on_message(
        "fem: the in-situ stress lies above the law's creep threshold: the far field creeps and damages "
        "as well, not only the rock the excavation disturbs");

  WallLoads loads;
  OpeningStats stats;
  std::int64_t step = 0;
  double t = 0;
  if (!solve_step(loads, 0, stats))
    throw std::runtime_error("fem: no equilibrium in the in-situ state (" + failure_reason_ + ")");
  accept_step(0);
  auto sample = [&](int stage) {
    StructureSample s;
    s.step = step, s.time = t, s.stage = stage;
    s.excavated = loads.excavated, s.support_pressure = loads.pressure;
    s.convergence = wall_convergence();
    if (from_file_) s.displacement = point_displacements();
    s.damaged_depth = stats.damaged_depth, s.yielded_depth = stats.yielded_depth;
    s.damaged_measure = stats.damaged_measure, s.yielded_measure = stats.yielded_measure;
    s.max_damage = stats.max_damage, s.max_wall_damage = stats.max_wall_damage;
    observer_.on_sample(s);
    result.final_sample = s;
  };
  sample(0);

  std::vector<double> field_times = config_.field_times;
  std::sort(field_times.begin(), field_times.end());
  std::size_t next_field = 0;
  auto last_progress = std::chrono::steady_clock::now();
  bool over = false;
  double dt = sv.initial_timestep;
  for (std::size_t si = 0; si < config_.protocol.size() && !over; ++si) {
    const StructureStage &stage = config_.protocol[si];
    const double t0 = t, end = t0 + stage.duration, p0 = loads.pressure;
    const bool ramp = stage.kind != StructureStageKind::Hold;
    observer_.on_message("fem: stage " + std::to_string(si) + " (" + stage.name + ", " +
                         to_string(stage.kind) + ")");
    dt = sv.initial_timestep;
    predictor_valid_ = false;
    while (t < end && !over) {
      double h = std::min({dt, sv.max_timestep, end - t});
      if (ramp) h = std::min(h, stage.duration / sv.min_steps_per_ramp);
      while (next_field < field_times.size() && field_times[next_field] <= t) ++next_field;
      if (next_field < field_times.size() && field_times[next_field] < t + h) h = field_times[next_field] - t;
      if (end - (t + h) < 1e-9 * stage.duration) h = end - t;  // land on the stage's end
      if (t + h > sv.max_time) h = sv.max_time - t;
      if (h <= 0) break;
      const double tau = std::min(1.0, (t + h - t0) / stage.duration);
      WallLoads next = loads;
      if (stage.kind == StructureStageKind::Excavate) {
        next.excavated = tau;
        next.pressure = stage.support_pressure;
      } else if (stage.kind == StructureStageKind::Support) {
        next.pressure = p0 + tau * (stage.support_pressure - p0);
      }
      const bool converged = solve_step(next, h, stats);
      const double ratio = std::max(stats.max_inelastic_increment / sv.max_inelastic_increment,
                                    stats.max_damage_increment / sv.max_damage_increment);
      if (!converged || (ratio > 2 && h > sv.min_timestep)) {
        dt = converged ? h * std::max(0.1, 0.9 / ratio) : h / 4;
        if (!converged)
          observer_.on_message("fem: step " + std::to_string(h) + " s not converged (" + failure_reason_ +
                               ")");
        if (dt < sv.min_timestep) {
          result.status = RunStatus::Failed;
          result.failure_time = t;
          observer_.on_message("fem: no equilibrium at t = " + std::to_string(t) +
                               " s even with the smallest step: the opening collapses");
          over = true;
        }
        continue;
      }
      accept_step(h);
      t += h;
      ++step;
      loads = next;
      sample(static_cast<int>(si));
      if (result.spalling_time < 0 && stats.max_wall_damage >= critical) {
        result.spalling_time = t;
        result.spalling_damaged_depth = stats.damaged_depth;
        result.spalling_damaged_measure = stats.damaged_measure;
        char line[200];
        if (from_file_)
          std::snprintf(line, sizeof line,
                        "fem: spalling onset at t = %.6g s: an excavation-boundary point at critical damage, "
                        "damaged %s %.4g m%d",
                        t, dim == 2 ? "area" : "volume", stats.damaged_measure, dim);
        else
          std::snprintf(
              line, sizeof line,
              "fem: spalling onset at t = %.6g s: a wall point at critical damage, damaged depth %.4g m", t,
              stats.damaged_depth);
        observer_.on_message(line);
        if (config_.stop_at_spalling) {
          result.status = RunStatus::Failed;
          over = true;
        }
      }
      if (!stem.empty() && next_field < field_times.size() && t >= field_times[next_field]) {
        output_fields(stem, t);
        ++next_field;
      }
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_progress).count() >= 5.0) {
        last_progress = now;
        char line[256];
        const std::string first =
            from_file_ ? (config_.file_mesh.points.empty() ? "-" : config_.file_mesh.points[0].name)
                       : (config_.wall_points.empty() ? "-" : config_.wall_points[0].name);
        std::snprintf(
            line, sizeof line,
            "fem: t = %.6g s (stage %zu), step %lld, dt %.3g s, wall convergence %.5g mm (%s), "
            "damaged %s %.4g %s, max damage %.4f",
            t, si, static_cast<long long>(step), h,
            result.final_sample.convergence.empty() ? 0.0 : 1e3 * result.final_sample.convergence[0],
            first.c_str(), from_file_ ? (dim == 2 ? "area" : "volume") : "depth",
            from_file_ ? stats.damaged_measure : stats.damaged_depth,
            from_file_ ? (dim == 2 ? "m2" : "m3") : "m", stats.max_damage);
        observer_.on_message(line);
      }
      if (Utilities::MPI::max(observer_.stop_requested() ? 1 : 0, comm_) == 1) {
        result.status = RunStatus::Stopped;
        over = true;
      } else if (t >= sv.max_time) {
        result.status = RunStatus::TimeLimit;
        over = true;
      }
      dt = h * std::min(2.0, 0.9 / std::max(ratio, 0.45));
    }
    if (!from_file_) emit_profile(static_cast<int>(si), t);
  }
  if (!stem.empty()) output_fields(stem, t);
  result.steps = step;
  result.newton_iterations = work_.newton_iterations;
  result.linear_iterations = work_.linear_iterations;
  result.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

template class OpeningProblem<2>;
template class OpeningProblem<3>;

}  // namespace rockcreep::fem
