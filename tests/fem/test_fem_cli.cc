// The FEM through the `rockcreep` command line:
//  - MPI: the same case on 1 and on 2 ranks (mpirun -np 2) gives the same histories within solver
//    tolerance, and rank 0 alone writes the run folder;
//  - fields: the XDMF + HDF5 field output, read back with the HDF5 library (from 2 ranks: the same extremes
//    as from 1), holds the displacement,
//    strain, stress and damage of a homogeneous uniaxial creep test (checked against the histories and
//    the applied load).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "coupling/estimate.h"
#include "coupling/hdf5_table.h"
#include "test_util.h"  // tests/coupling: paths, scratch folders, commands

namespace fs = std::filesystem;
using rockcreep::coupling::Hdf5Table;
using rockcreep::coupling::testing::binary_dir;
using rockcreep::coupling::testing::quoted;
using rockcreep::coupling::testing::read_text;
using rockcreep::coupling::testing::run_command;
using rockcreep::coupling::testing::source_dir;
using Command = rockcreep::coupling::testing::CommandResult;
using Scratch = rockcreep::coupling::testing::ScratchDir;

namespace {

fs::path data_dir() { return source_dir() / "tests" / "fem" / "data"; }

// OpenMPI refuses root without the first two; --oversubscribe, no core binding and yielding when idle
// keep 2 ranks usable on a machine whose cores are busy with other work (busy-polling ranks pinned to
// loaded cores ran 10x slower).
const char *const kMpirun =
    "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe --bind-to none --mca "
    "mpi_yield_when_idle 1";

// `rockcreep run case --out out` on `ranks` MPI ranks (1: no mpirun, the ordinary command).
Command rockcreep_run(const fs::path &case_file, const fs::path &out, int ranks) {
  const std::string exe = quoted(binary_dir() / "rockcreep");
  const std::string prefix = ranks == 1 ? "" : std::string(kMpirun) + " -np " + std::to_string(ranks) + " ";
  return run_command(prefix + exe + " run " + quoted(case_file) + " --out " + quoted(out));
}

// A number from summary.json ("key": value).
double summary_number(const fs::path &run, const std::string &key) {
  const std::string text = read_text(run / "summary.json");
  const auto at = text.find("\"" + key + "\"");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + text.find(':', at) + 1, nullptr);
}

double rel(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

}  // namespace

// Tolerance: Newton stops at a relative residual of 1e-8 and the Krylov solver at 1e-10, so a different
// partition changes each step's solution by about 1e-8 relative; the adaptive step sizes follow the same
// path as long as no step-size decision sits on a knife edge. Strains are compared at equal step numbers
// up to 90% of t_f (beyond it the runaway amplifies any difference), t_f itself within 1e-4.
TEST(fem_Cli, TwoAndThreeRanksMatchOneRank) {
  Scratch dir;
  const fs::path case_file = data_dir() / "mpi_creep_bonded.yaml";
  const Command one = rockcreep_run(case_file, dir.path() / "np1", 1);
  ASSERT_EQ(one.status, 0) << one.output;
  const Command two = rockcreep_run(case_file, dir.path() / "np2", 2);
  ASSERT_EQ(two.status, 0) << two.output;

  EXPECT_NE(read_text(dir.path() / "np2" / "run.log").find("fem: 2 MPI ranks"), std::string::npos);
  // Rank 0 alone wrote the folder: every file is complete (no .part or .tmp left by a second writer).
  for (const auto &e : fs::directory_iterator(dir.path() / "np2")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".part"), std::string::npos) << name;
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
  }

  const Hdf5Table a = rockcreep::coupling::read_hdf5_table(dir.path() / "np1" / "histories.h5", "fem");
  const Hdf5Table b = rockcreep::coupling::read_hdf5_table(dir.path() / "np2" / "histories.h5", "fem");
  const double tf1 = summary_number(dir.path() / "np1", "fem_time_to_failure_s");
  const double tf2 = summary_number(dir.path() / "np2", "fem_time_to_failure_s");
  ASSERT_GT(tf1, 0) << read_text(dir.path() / "np1" / "summary.json");
  EXPECT_LT(rel(tf2, tf1), 1e-4) << "t_f: 1 rank " << tf1 << " s, 2 ranks " << tf2 << " s";

  const auto &t = a.data.at("time");
  const double t_hold = 0.8 * 47.27e6 / 1e6;  // the ramp at 1 MPa/s
  ASSERT_GT(a.data.at("axial_strain").size(), 20u);
  ASSERT_EQ(a.data.at("time").size(), b.data.at("time").size()) << "the step sequences differ";
  const std::size_t n = std::min(a.data.at("time").size(), b.data.at("time").size());
  double worst = 0;
  std::size_t compared = 0;
  for (std::size_t i = 1; i < n && t[i] - t_hold < 0.9 * tf1; ++i) {
    EXPECT_LT(rel(b.data.at("time")[i], t[i]), 1e-6) << "step " << i;
    for (const char *column : {"axial_strain", "lateral_strain", "axial_stress", "max_damage"}) {
      const double x = a.data.at(column)[i], y = b.data.at(column)[i];
      if (std::abs(x) < 1e-12) continue;
      worst = std::max(worst, rel(y, x));
      EXPECT_LT(rel(y, x), 1e-6) << column << " at step " << i << ": " << x << " vs " << y;
    }
    ++compared;
  }
  EXPECT_GT(compared, 10u);
  // Three ranks: a middle part of the partition borders both others, so a rank sends its cells' entries
  // of rows owned elsewhere to, and receives them from, more than one rank (exchange_ghost_values in
  // fem/cylinder_assemble.cc). The same histories within the same tolerances.
  const Command three = rockcreep_run(case_file, dir.path() / "np3", 3);
  ASSERT_EQ(three.status, 0) << three.output;
  const Hdf5Table c = rockcreep::coupling::read_hdf5_table(dir.path() / "np3" / "histories.h5", "fem");
  EXPECT_LT(rel(summary_number(dir.path() / "np3", "fem_time_to_failure_s"), tf1), 1e-4);
  ASSERT_EQ(c.data.at("time").size(), t.size()) << "the step sequences differ";
  for (std::size_t i = 1; i < n && t[i] - t_hold < 0.9 * tf1; ++i)
    for (const char *column : {"time", "axial_strain", "lateral_strain", "max_damage"}) {
      const double x = a.data.at(column)[i], y = c.data.at(column)[i];
      if (std::abs(x) >= 1e-12) {
        EXPECT_LT(rel(y, x), 1e-6) << column << " at step " << i << " on 3 ranks";
      }
    }
  // The fields of 2 ranks (rank 0 gathers the patches) have the nodes and cells of 1 rank: a vertex on
  // the partition boundary is one node (it was one per rank: 174 nodes against 125). The nodes come in
  // another order (rank by rank), so only order-free statistics of the values compare.
  rockcreep::coupling::hdf5_quiet();
  for (const char *name : {"nodes", "cells", "damage", "displacement"}) {
    std::vector<hsize_t> dims[2];
    for (int k = 0; k < 2; ++k) {
      const auto file =
          rockcreep::coupling::open_h5_file(dir.path() / (k == 0 ? "np1" : "np2") / "fem_fields-0001.h5");
      rockcreep::coupling::read_dataset(file, name, dims[k]);
    }
    ASSERT_FALSE(dims[0].empty()) << name;
    EXPECT_EQ(dims[1], dims[0]) << name << ": " << dims[1][0] << " rows on 2 ranks, " << dims[0][0]
                                << " on 1";
  }
  for (const char *name : {"damage", "stress_xx", "strain_yy", "displacement"}) {
    double lo[2], hi[2];
    for (int k = 0; k < 2; ++k) {
      const auto file =
          rockcreep::coupling::open_h5_file(dir.path() / (k == 0 ? "np1" : "np2") / "fem_fields-0001.h5");
      std::vector<hsize_t> dims;
      const std::vector<double> v = rockcreep::coupling::read_dataset(file, name, dims);
      ASSERT_FALSE(v.empty()) << name;
      lo[k] = *std::min_element(v.begin(), v.end()), hi[k] = *std::max_element(v.begin(), v.end());
    }
    const double scale = std::max(std::abs(lo[0]), std::abs(hi[0]));
    EXPECT_LT(std::abs(lo[1] - lo[0]), 1e-6 * scale) << name;
    EXPECT_LT(std::abs(hi[1] - hi[0]), 1e-6 * scale) << name;
  }
  std::printf("1 vs 2 ranks: t_f %.9g vs %.9g s, %zu steps compared, largest relative difference %.3g\n", tf1,
              tf2, compared, worst);
}

// A frictionless uniaxial creep test is homogeneous: every cell of the field output must carry the applied
// stress, the history's strains and damage, and the end displacement u_x(x) = -eps_axial (x + H/2).
TEST(fem_Cli, FieldsAreWrittenAndReadable) {
  Scratch dir;
  std::string text = read_text(data_dir() / "mpi_creep_bonded.yaml");
  text.replace(text.find("bonded_ends: true"), 17, "bonded_ends: false");
  text.replace(text.find("{until: failure, max_duration: 10 d}"), 36, "{duration: 2000 s}");
  const fs::path case_file = dir.path() / "fields.yaml";
  std::ofstream(case_file) << text;
  const Command r = rockcreep_run(case_file, dir.path() / "run", 1);
  ASSERT_EQ(r.status, 0) << r.output;

  const fs::path run = dir.path() / "run";
  const std::string xdmf = read_text(run / "fem_fields.xdmf");
  for (const char *name : {"displacement", "damage", "stress_xx", "stress_yz", "strain_xx", "strain_yy",
                           "equivalent_stress", "viscoplastic_strain"})
    EXPECT_NE(xdmf.find(std::string("\"") + name + "\""), std::string::npos) << name;
  // One output at the end of each stage: the ramp and the hold.
  ASSERT_TRUE(fs::exists(run / "fem_fields-0001.h5"));
  EXPECT_NE(xdmf.find("fem_fields-0001.h5"), std::string::npos);

  const Hdf5Table h = rockcreep::coupling::read_hdf5_table(run / "histories.h5", "fem");
  const double sigma = h.data.at("axial_stress").back(), axial = h.data.at("axial_strain").back();
  const double lateral = h.data.at("lateral_strain").back(), damage = h.data.at("max_damage").back();
  ASSERT_GT(damage, 1e-6) << "the hold should have damaged the specimen";
  ASSERT_GT(axial, 0);

  rockcreep::coupling::hdf5_quiet();
  const auto file = rockcreep::coupling::open_h5_file(run / "fem_fields-0001.h5");
  std::vector<hsize_t> dims;
  const std::vector<double> nodes = rockcreep::coupling::read_dataset(file, "nodes", dims);
  ASSERT_EQ(dims.size(), 2u);
  ASSERT_EQ(dims[1], 3u);
  const std::size_t n_nodes = dims[0];
  auto field = [&](const char *name, std::size_t components) {
    std::vector<hsize_t> d;
    std::vector<double> v = rockcreep::coupling::read_dataset(file, name, d);
    EXPECT_EQ(d[0], n_nodes) << name;
    EXPECT_EQ(v.size(), n_nodes * components) << name;
    return v;
  };
  const auto u = field("displacement", 3);
  const auto sxx = field("stress_xx", 1), syy = field("stress_yy", 1), sxy = field("stress_xy", 1);
  const auto exx = field("strain_xx", 1), eyy = field("strain_yy", 1), d = field("damage", 1);
  const double H = 0.1;
  for (std::size_t i = 0; i < n_nodes; ++i) {
    EXPECT_LT(rel(sxx[i], sigma), 1e-3) << "node " << i;
    EXPECT_LT(std::abs(syy[i]) + std::abs(sxy[i]), 1e-3 * sigma) << "node " << i;
    EXPECT_LT(rel(exx[i], axial), 1e-3) << "node " << i;
    EXPECT_LT(rel(eyy[i], lateral), 1e-3) << "node " << i;
    EXPECT_LT(rel(d[i], damage), 1e-3) << "node " << i;
    const double x = nodes[3 * i];
    EXPECT_LT(std::abs(u[3 * i] + axial * (x + H / 2)), 1e-3 * axial * H) << "node " << i;
  }
}

// --max-wall-time stops a FEM run too (issue: the FEM ignored it): a hold that would take billions of
// steps stops after the limit, with exit status 1, status "stopped" and the folder written.
TEST(fem_Cli, MaxWallTimeStopsALongRun) {
  Scratch dir;
  std::string text = read_text(source_dir() / "tests" / "coupling" / "data" / "tiny_fem.yaml");
  text.replace(text.find("material: ../../../"), 19, "material: " + (source_dir() / "").string());
  text.replace(text.find("{duration: 1 h}"), 15, "{duration: 100 yr}");
  text.replace(text.find("initial_timestep: 10 s, max_timestep: 600 s"), 43,
               "initial_timestep: 1 s, max_timestep: 1 s");
  const fs::path case_file = dir.path() / "long.yaml";
  std::ofstream(case_file) << text;
  const auto t0 = std::chrono::steady_clock::now();
  // `timeout`: a rockcreep that ignores the limit fails here (exit 124) instead of running for days.
  const Command r =
      run_command("timeout 120 " + quoted(binary_dir() / "rockcreep") + " run " + quoted(case_file) +
                  " --out " + quoted(dir.path() / "run") + " --max-wall-time 3");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_LT(wall, 60) << "stopped near the limit, not at the end of 100 yr";
  const std::string summary = read_text(dir.path() / "run" / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"stopped\""), std::string::npos) << summary;
  EXPECT_NE(read_text(dir.path() / "run" / "run.log").find("wall-time limit"), std::string::npos);
}

// Checkpoint and --resume (fem/checkpoint.h) on `ranks` ranks: a run stopped by --max-wall-time midway
// and resumed ends with the same histories, bit for bit, as an uninterrupted run and the same
// summary numbers; the checkpoint goes when the run ends. A checkpoint of another case, of another rank
// count, or truncated, and a missing one, are bad input (exit 2) and leave the folder as it was.
void stop_and_resume(int ranks) {
  Scratch dir;
  const fs::path case_file = data_dir() / "resume_creep_bonded.yaml";
  const std::string exe = quoted(binary_dir() / "rockcreep");
  const std::string prefix = ranks == 1 ? "" : std::string(kMpirun) + " -np " + std::to_string(ranks) + " ";
  const fs::path whole = dir.path() / "whole", parts = dir.path() / "parts";
  const Command w = rockcreep_run(case_file, whole, ranks);
  ASSERT_EQ(w.status, 0) << w.output;
  EXPECT_FALSE(fs::exists(whole / "checkpoint.bin"));
  // The limit is half the uninterrupted run's own wall time (a fixed second outlasted the whole run on a
  // fast machine), halved again while a run still gets to its end.
  double limit = 0.5 * summary_number(whole, "wall_time_s");
  Command stop;
  for (int attempt = 0; attempt < 5; ++attempt, limit *= 0.5) {
    fs::remove_all(parts);
    char arg[32];
    std::snprintf(arg, sizeof arg, "%.3g", limit);
    stop = run_command(prefix + exe + " run " + quoted(case_file) + " --out " + quoted(parts) +
                       " --max-wall-time " + arg);
    if (stop.status != 0) break;
  }
  ASSERT_EQ(stop.status, 1) << stop.output;
  ASSERT_TRUE(fs::exists(parts / "checkpoint.bin")) << stop.output;
  const std::string checkpoint = read_text(parts / "checkpoint.bin");
  const Hdf5Table early = rockcreep::coupling::read_hdf5_table(parts / "histories.h5", "fem");
  const Hdf5Table all = rockcreep::coupling::read_hdf5_table(whole / "histories.h5", "fem");
  ASSERT_LT(early.data.at("time").size(), all.data.at("time").size()) << "the run was not stopped midway";

  // Bad input first: nothing changes in the folder.
  {
    std::string text = read_text(case_file);
    text.replace(text.find("damage_rate: 0.1 1/s"), 20, "damage_rate: 0.2 1/s");
    const fs::path other = dir.path() / "other.yaml";
    std::ofstream(other) << text;
    const Command r =
        run_command(prefix + exe + " run " + quoted(other) + " --out " + quoted(parts) + " --resume");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("another case"), std::string::npos) << r.output;
    const std::string other_ranks = ranks == 1 ? std::string(kMpirun) + " -np 2 " : "";
    const Command n = run_command(other_ranks + exe + " run " + quoted(case_file) + " --out " +
                                  quoted(parts) + " --resume");
    EXPECT_EQ(n.status, 2) << n.output;
    EXPECT_NE(n.output.find("MPI rank"), std::string::npos) << n.output;
    std::ofstream(parts / "checkpoint.bin", std::ios::binary) << checkpoint.substr(0, checkpoint.size() / 2);
    const Command t =
        run_command(prefix + exe + " run " + quoted(case_file) + " --out " + quoted(parts) + " --resume");
    EXPECT_EQ(t.status, 2) << t.output;
    EXPECT_NE(t.output.find("truncated"), std::string::npos) << t.output;
    std::ofstream(parts / "checkpoint.bin", std::ios::binary) << checkpoint;
    const Command m = run_command(prefix + exe + " run " + quoted(case_file) + " --out " +
                                  quoted(dir.path() / "none") + " --resume");
    EXPECT_EQ(m.status, 2) << m.output;
    EXPECT_NE(m.output.find("no checkpoint"), std::string::npos) << m.output;
    EXPECT_EQ(read_text(parts / "checkpoint.bin"), checkpoint);
  }

  const Command resume =
      run_command(prefix + exe + " run " + quoted(case_file) + " --out " + quoted(parts) + " --resume");
  ASSERT_EQ(resume.status, 0) << resume.output;
  EXPECT_FALSE(fs::exists(parts / "checkpoint.bin"));
  EXPECT_NE(read_text(parts / "run.log").find("resuming from"), std::string::npos);
  const Hdf5Table b = rockcreep::coupling::read_hdf5_table(parts / "histories.h5", "fem");
  ASSERT_EQ(b.columns, all.columns);
  for (const auto &column : all.columns) {
    const auto &x = all.data.at(column), &y = b.data.at(column);
    ASSERT_EQ(x.size(), y.size()) << column;
    for (std::size_t i = 0; i < x.size(); ++i)
      ASSERT_EQ(std::memcmp(&x[i], &y[i], sizeof(double)), 0)
          << column << " row " << i << ": " << x[i] << " vs " << y[i];
  }
  for (const char *key : {"fem_time_to_failure_s", "fem_steps", "fem_secondary_axial_strain_rate_per_s"}) {
    const double p = summary_number(whole, key), q = summary_number(parts, key);
    EXPECT_EQ(std::memcmp(&p, &q, sizeof p), 0) << key << ": " << p << " vs " << q;
  }
  std::printf("%d rank(s): stopped after %zu of %zu samples, resumed: every column bitwise equal\n", ranks,
              early.data.at("time").size(), all.data.at("time").size());
}

TEST(fem_Cli, StoppedRunResumesBitwiseOnOneRank) { stop_and_resume(1); }
TEST(fem_Cli, StoppedRunResumesBitwiseOnTwoRanks) { stop_and_resume(2); }

// A structure case (coupling/estimate.h) through the command line: check, then the shipped tunnel
// example on 1 and 2 ranks. Both write the same folder (rank 0 alone), with the same convergence at the
// report times within solver tolerance; a bad key is exit 2 naming it, with no folder.
TEST(fem_Cli, StructureEstimateRunsOnOneAndTwoRanks) {
  Scratch dir;
  const fs::path example = source_dir() / "validation" / "cases" / "estimate_tunnel_750m.yaml";
  const std::string exe = quoted(binary_dir() / "rockcreep");
  const Command check = run_command(exe + " check " + quoted(example));
  ASSERT_EQ(check.status, 0) << check.output;
  EXPECT_NE(check.output.find("xx 16, yy 19, zz 7"), std::string::npos) << check.output;
  std::array<fs::path, 2> out = {dir.path() / "np1", dir.path() / "np2"};
  for (int ranks = 1; ranks <= 2; ++ranks) {
    const Command r = rockcreep_run(example, out[ranks - 1], ranks);
    ASSERT_EQ(r.status, 0) << r.output;
  }
  for (const auto &o : out) {
    for (const char *f : {"case.yaml", "run.log", "history.csv", "profiles.csv", "summary.json",
                          "estimate.png", "fields/opening.pvd"})
      EXPECT_TRUE(fs::exists(o / f)) << o / f;
    EXPECT_FALSE(fs::exists(o / "history.csv.part"));
  }
  const std::string one = read_text(out[0] / "summary.json"), two = read_text(out[1] / "summary.json");
  // The four report times, each with both wall points.
  for (const char *t : {"\"1 d\"", "\"30 d\"", "\"1 yr\"", "\"10 yr\""})
    EXPECT_NE(one.find(t), std::string::npos) << t;
  auto numbers_after = [](const std::string &text, const std::string &key) {
    std::vector<double> v;
    for (auto at = text.find(key); at != std::string::npos; at = text.find(key, at + 1))
      v.push_back(std::strtod(text.c_str() + text.find(':', at) + 1, nullptr));
    return v;
  };
  const auto s1 = numbers_after(one, "\"springline\""), s2 = numbers_after(two, "\"springline\"");
  ASSERT_EQ(s1.size(), s2.size());
  ASSERT_GE(s1.size(), 4u);
  for (std::size_t k = 0; k < s1.size(); ++k) {
    EXPECT_GT(s1[k], 1.0) << "the unsupported 6 m tunnel converges by millimetres";
    EXPECT_LT(rel(s2[k], s1[k]), 1e-6) << k;
  }
  EXPECT_NEAR(summary_number(out[0], "hoop_stress_over_ucs"), 41.0 / 47.27, 0.01);
  EXPECT_NE(read_text(out[1] / "run.log").find("fem: 2 MPI ranks"), std::string::npos);

  // A misspelt key: exit 2, file:line: key, nothing written.
  const fs::path bad = dir.path() / "bad.yaml";
  std::string text = read_text(example);
  text.replace(text.find("radius: 3 m"), 11, "radious: 3 m");
  text.replace(text.find("../materials"), 12, (source_dir() / "validation" / "materials").string());
  std::ofstream(bad) << text;
  const Command r = run_command(exe + " run " + quoted(bad) + " --out " + quoted(dir.path() / "bad"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("structure.radious"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "bad"));
}

// A pillar estimate through the command line: check, run on 1 and 2 ranks (the rigid platen ties end 2's
// axial dofs to one master dof, across ranks), the run folder and its numbers; bad cases refused with
// the key named and nothing written.
TEST(fem_Cli, PillarEstimateRunsOnOneAndTwoRanks) {
  Scratch dir;
  const std::string exe = quoted(binary_dir() / "rockcreep");
  const fs::path materials = source_dir() / "validation" / "materials";
  const std::string body =
      "structure:\n  type: pillar\n  shape: square\n  width: 8 m\n  height: 4 m\n"
      "  platen_friction: 0.5\n  extraction_ratio: 0.65\n"
      "  mesh: {refinements: 0, axial_cells: 2}\n"
      "in_situ: {sigma_v: 10 MPa}\nmaterial: " +
      (materials / "xu2024_sandstone_fem_fit.yaml").string() +
      "\nprotocol:\n  - excavate: {duration: 30 d}\n  - hold: {duration: 1 yr}\n"
      "output: {fields_at: [100 d], report_times: [30 d, 1 yr]}\n";
  const fs::path file = dir.path() / "pillar.yaml";
  std::ofstream(file) << "name: pillar_test\n" << body;
  const Command check = run_command(exe + " check " + quoted(file));
  ASSERT_EQ(check.status, 0) << check.output;
  EXPECT_NE(check.output.find("pillar stress 28.5714 MPa"), std::string::npos) << check.output;

  std::array<fs::path, 2> out = {dir.path() / "np1", dir.path() / "np2"};
  for (int ranks = 1; ranks <= 2; ++ranks) {
    const Command r = rockcreep_run(file, out[ranks - 1], ranks);
    ASSERT_EQ(r.status, 0) << r.output;
  }
  for (const auto &o : out) {
    for (const char *f : {"case.yaml", "run.log", "history.csv", "summary.json", "estimate.png"})
      EXPECT_TRUE(fs::exists(o / f)) << o / f;
    EXPECT_FALSE(fs::exists(o / "history.csv.part"));
    EXPECT_FALSE(fs::is_empty(o / "fields"));
  }
  const std::string one = read_text(out[0] / "summary.json"), two = read_text(out[1] / "summary.json");
  auto numbers_after = [](const std::string &text, const std::string &key) {
    std::vector<double> v;
    for (auto at = text.find(key); at != std::string::npos; at = text.find(key, at + 1))
      v.push_back(std::strtod(text.c_str() + text.find(':', at) + 1, nullptr));
    return v;
  };
  EXPECT_NEAR(summary_number(out[0], "pillar_stress_MPa"), 10 / 0.35, 1e-9);
  const auto s1 = numbers_after(one, "\"shortening_mm\""), s2 = numbers_after(two, "\"shortening_mm\"");
  ASSERT_EQ(s1.size(), s2.size());
  ASSERT_GE(s1.size(), 3u);  // two report times, the stages, the final state
  // The elastic shortening alone is sigma H / E = 28.6 MPa x 4 m / 12.3 GPa = 9.3 mm; friction stiffens,
  // creep adds.
  EXPECT_GT(s1[0], 0.8 * 28.57e6 * 4 / 12.26e9 * 1e3);
  EXPECT_GE(s1[1], s1[0]) << "a pillar under constant load does not lengthen";
  for (std::size_t k = 0; k < s1.size(); ++k) EXPECT_LT(rel(s2[k], s1[k]), 1e-5) << k;
  EXPECT_NE(read_text(out[1] / "run.log").find("fem: 2 MPI ranks"), std::string::npos);

  // Bad cases: exit 2, the key named, nothing written.
  auto refused = [&](const std::string &text, const std::string &key) {
    const fs::path bad = dir.path() / "bad.yaml";
    std::ofstream(bad) << text;
    const Command r = run_command(exe + " run " + quoted(bad) + " --out " + quoted(dir.path() / "bad"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir.path() / "bad"));
  };
  std::string text = body;
  refused(text.replace(text.find("width: 8 m"), 10, "width: -8 m"), "structure.width");
  text = body;
  refused(text.replace(text.find("hold: {duration: 1 yr}"), 22, "support: {pressure: 1 MPa}"), "support");
  text = body;
  refused(text.replace(text.find("extraction_ratio"), 16, "pillar_stress: 20 MPa\n  extraction_ratio"),
          "structure.pillar_stress");
  text = body;
  refused(text.replace(text.find("platen_friction"), 15, "platen_frction"), "structure.platen_frction");
}

// A structure meshed in gmsh (structure: {type: mesh}): the shipped half horseshoe tunnel is checked
// (each point's vertex and normal out of the rock), a short run of it writes the mesh type's files, and
// its roof, floor and wall close in, the roof more than the wall under the larger vertical stress; on 2
// ranks the same.
TEST(fem_Cli, MeshEstimateChecksAndRuns) {
  Scratch dir;
  const fs::path example = source_dir() / "validation" / "cases" / "estimate_horseshoe_mesh.yaml";
  const std::string exe = quoted(binary_dir() / "rockcreep");
  const Command check = run_command(exe + " check " + quoted(example));
  ASSERT_EQ(check.status, 0) << check.output;
  EXPECT_NE(check.output.find("point crown: vertex (0, 3), normal out of the rock (0, -1)"),
            std::string::npos)
      << check.output;
  EXPECT_NE(check.output.find("point invert: vertex (0, -3), normal out of the rock (0, 1)"),
            std::string::npos)
      << check.output;
  // A short version: degree 1, the excavation and a month of creep.
  std::string text = read_text(example);
  text.replace(text.find("degree: 2"), 9, "degree: 1");
  text.replace(text.find("  - support"), std::string::npos,
               "output: {fields_at: [30 d], report_times: [1 d, 30 d]}\n");
  text.replace(text.find("file: ../meshes") + 6, 9, (source_dir() / "validation" / "meshes").string());
  text.replace(text.find("../materials"), 12, (source_dir() / "validation" / "materials").string());
  const fs::path short_case = dir.path() / "short.yaml";
  std::ofstream(short_case) << text;
  const Command r = rockcreep_run(short_case, dir.path() / "run", 1);
  ASSERT_EQ(r.status, 0) << r.output;
  const Command r2 = rockcreep_run(short_case, dir.path() / "np2", 2);
  ASSERT_EQ(r2.status, 0) << r2.output;
  for (const char *f :
       {"case.yaml", "run.log", "history.csv", "summary.json", "estimate.png", "fields/structure.pvd"})
    EXPECT_TRUE(fs::exists(dir.path() / "run" / f)) << f;
  EXPECT_FALSE(fs::exists(dir.path() / "run" / "profiles.csv"));
  const std::string history = read_text(dir.path() / "run" / "history.csv");
  for (const char *c :
       {"convergence_crown_mm", "ux_wall_mm", "uy_invert_mm", "damaged_area_m2", "yielded_area_m2"})
    EXPECT_NE(history.find(c), std::string::npos) << c;
  const std::string summary = read_text(dir.path() / "run" / "summary.json");
  // The final sample's convergence of a point, mm.
  auto after = [&](const std::string &key) {
    const auto final_at = summary.find("\"convergence_mm\"", summary.find("\"final\""));
    const auto at = summary.find("\"" + key + "\"", final_at);
    return at == std::string::npos ? std::nan("")
                                   : std::strtod(summary.c_str() + summary.find(':', at) + 1, nullptr);
  };

  EXPECT_GT(after("crown"), 1.0) << "mm: the roof comes down";
  EXPECT_GT(after("invert"), 1.0) << "mm: the floor heaves";
  EXPECT_GT(after("wall"), 1.0) << "mm: the side wall converges too";
  EXPECT_GT(after("crown"), after("wall")) << "sigma_v (19 MPa) above sigma_H (16 MPa)";
  EXPECT_NE(summary.find("\"rigid_body_modes\": \"fixed and roller boundaries, u_z held at one vertex\""),
            std::string::npos);
  // Two ranks: the same convergence (the points, the pin and the constraints found across the partition).
  const std::string two = read_text(dir.path() / "np2" / "summary.json");
  for (const char *p : {"crown", "wall", "invert"}) {
    const auto at1 = summary.find("\"" + std::string(p) + "\"", summary.find("\"final\""));
    const auto at2 = two.find("\"" + std::string(p) + "\"", two.find("\"final\""));
    ASSERT_NE(at2, std::string::npos) << two;
    const double u1 = std::strtod(summary.c_str() + summary.find(':', at1) + 1, nullptr);
    const double u2 = std::strtod(two.c_str() + two.find(':', at2) + 1, nullptr);
    EXPECT_LT(rel(u2, u1), 1e-6) << p << ": " << u1 << " " << u2;
  }
  EXPECT_TRUE(fs::exists(dir.path() / "np2" / "fields" / "structure.pvd"));
}

// Bad mesh input: file:line: key: what, exit 2, nothing written.
TEST(fem_Cli, MeshEstimateBadInputNamesKeyAndLine) {
  Scratch dir;
  const fs::path cases = source_dir() / "validation" / "cases";
  const std::string good = read_text(cases / "estimate_horseshoe_mesh.yaml");
  auto error = [&](const std::string &from, const std::string &to) {
    std::string text = good;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    try {
      rockcreep::coupling::parse_estimate(text, cases / "bad_mesh.yaml");
    } catch (const std::exception &e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  auto line_of = [&](const std::string &what) {
    const auto at = good.find(what);
    return std::to_string(1 + std::count(good.begin(), good.begin() + static_cast<long>(at), '\n'));
  };
  EXPECT_EQ(error("crown", "crown"), "accepted");
  const std::string l_mesh = ":" + line_of("mesh: {file") + ": ",
                    l_bound = ":" + line_of("boundaries:") + ": ";
  std::string m = error("file: ../meshes/horseshoe_half.msh, ", "");
  EXPECT_NE(m.find("structure.mesh.file: required for type mesh"), std::string::npos) << m;
  m = error("horseshoe_half.msh", "no_such.msh");
  EXPECT_NE(m.find(l_mesh + "structure.mesh.file: '"), std::string::npos) << m;
  EXPECT_NE(m.find("no such file"), std::string::npos) << m;
  m = error("horseshoe_half.msh", "horseshoe_half.geo");
  EXPECT_NE(m.find(l_mesh + "structure.mesh.file: "), std::string::npos) << m;
  EXPECT_NE(m.find("not a gmsh mesh"), std::string::npos) << m;
  m = error("roller: [3, 4]", "roler: [3, 4]");
  EXPECT_NE(m.find(l_bound + "structure.boundaries.roler: unknown key 'roler' (did you mean 'roller'?)"),
            std::string::npos)
      << m;
  m = error("roller: [3, 4]", "roller: [3, -4]");
  EXPECT_NE(m.find("structure.boundaries.roller[1]"), std::string::npos) << m;
  m = error("roller: [3, 4]", "roller: [3]");
  EXPECT_NE(m.find(l_bound + "structure.boundaries: the mesh has boundary faces with id 4"),
            std::string::npos)
      << m;
  m = error("roller: [3, 4]", "roller: [3, 4, 7]");
  EXPECT_NE(
      m.find("structure.boundaries.roller: boundary id 7 is not on the mesh (its faces carry: 1, 2, 3, 4)"),
      std::string::npos)
      << m;
  m = error("far_field: [2], roller: [3, 4]", "far_field: [2, 4], roller: [3]");
  EXPECT_NE(m.find("structure.boundaries: the fixed and roller boundaries leave a rigid-body mode free"),
            std::string::npos)
      << m;
  m = error("{name: wall, at: [3, -1.5]}", "{name: wall, at: [3, -1.2]}");
  EXPECT_NE(m.find(":" + line_of("{name: wall") +
                   ": structure.points[1].at: (3, -1.2) is 0.075 m from the nearest vertex of the excavation "
                   "boundary (3, -1.125)"),
            std::string::npos)
      << m;
  m = error("{name: wall, at: [3, -1.5]}", "{name: crown, at: [3, -1.5]}");
  EXPECT_NE(m.find("a second point named 'crown'"), std::string::npos) << m;
  m = error("type: mesh", "type: mesh\n  radius: 3 m");
  EXPECT_NE(m.find("structure.radius: a key of type opening"), std::string::npos) << m;
  m = error("type: mesh", "type: opening");
  EXPECT_NE(m.find("structure.boundaries: a key of type mesh"), std::string::npos) << m;
  // Through the command line: exit 2, no folder.
  std::string text = good;
  text.replace(text.find("roller: [3, 4]"), 14, "roller: [3]");
  text.replace(text.find("file: ../meshes") + 6, 9, (source_dir() / "validation" / "meshes").string());
  text.replace(text.find("../materials"), 12, (source_dir() / "validation" / "materials").string());
  const fs::path bad = dir.path() / "bad.yaml";
  std::ofstream(bad) << text;
  const Command r = run_command(quoted(binary_dir() / "rockcreep") + " run " + quoted(bad) + " --out " +
                                quoted(dir.path() / "bad"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("structure.boundaries: the mesh has boundary faces with id 4"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir.path() / "bad"));
}

// The FEM is a module loaded on first use (fem/module.h): a DEM run never needs it, an FEM case without
// it is exit 1 naming the path tried, with nothing written, and a file that is no module is refused.
TEST(fem_Cli, TheFemModuleIsLoadedOnlyByWhatRunsTheFem) {
  Scratch dir;
  const std::string exe = quoted(binary_dir() / "rockcreep");
  const fs::path data = source_dir() / "tests" / "coupling" / "data";
  const std::string missing = "ROCKCREEP_FEM_MODULE=" + quoted(dir.path() / "nowhere" / "fem.so") + " ";
  const Command dem = run_command(missing + exe + " run " + quoted(data / "small_ucs.yaml") + " --out " +
                                  quoted(dir.path() / "dem"));
  EXPECT_EQ(dem.status, 0) << dem.output;
  EXPECT_TRUE(fs::exists(dir.path() / "dem" / "summary.json"));
  const Command fem = run_command(missing + exe + " run " + quoted(data / "tiny_fem.yaml") + " --out " +
                                  quoted(dir.path() / "fem"));
  EXPECT_EQ(fem.status, 1) << fem.output;
  EXPECT_NE(fem.output.find((dir.path() / "nowhere" / "fem.so").string() + ": not found"), std::string::npos)
      << fem.output;
  EXPECT_FALSE(fs::exists(dir.path() / "fem"));
  const fs::path bogus = dir.path() / "bogus.so";
  std::ofstream(bogus) << "not a shared object\n";
  const Command check = run_command("ROCKCREEP_FEM_MODULE=" + quoted(bogus) + " " + exe + " check " +
                                    quoted(data / "tiny_fem.yaml"));
  EXPECT_EQ(check.status, 1) << check.output;
  EXPECT_NE(check.output.find("bogus.so"), std::string::npos) << check.output;
  const Command real = run_command(exe + " check " + quoted(data / "tiny_fem.yaml"));
  EXPECT_EQ(real.status, 0) << real.output;
}
