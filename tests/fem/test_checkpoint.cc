// FEM checkpoints (fem/checkpoint.h) on one rank: a run stopped midway and resumed from its checkpoint
// reports the same history, bit for bit, as a run that never stopped; taking checkpoints does not change
// a run; a corrupt checkpoint or one of another configuration is refused. (Two ranks: test_fem_cli.)
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "fem/checkpoint.h"
#include "fem/run.h"
#include "fem_test_util.h"

using namespace rockcreep::fem;
using namespace rockcreep::fem::testing;

namespace {

// Records every sample; keeps the last checkpoint; asks to stop once it has `stop_after` samples.
struct Stopper : Recorder {
  bool checkpoints = true;
  std::size_t stop_after = std::numeric_limits<std::size_t>::max();
  std::string last_checkpoint;
  int checkpoint_count = 0;
  bool wants_checkpoints() override { return checkpoints; }
  void on_checkpoint(const std::string &c) override { last_checkpoint = c, ++checkpoint_count; }
  bool stop_requested() override { return samples.size() >= stop_after; }
};

// Creep at 80% of the seed-fitted law's UCS on the coarse mesh, trapezoidal: to failure with frictional
// ends (their slips in the checkpoint), or (`bonded`) for 20,000 s with bonded ends and a nonlocal drive of
// 10 mm (a non-uniform state, the nonlocal field in the checkpoint; the confined ends keep it stable).
Config creep_case(bool bonded) {
  Config c;
  c.material = seed_fit_material();
  c.mesh = coarse_mesh();
  c.solver.time_integration = TimeIntegration::Trapezoidal;
  c.solver.checkpoint_interval = 0;  // at every Krylov restart point
  if (bonded) {
    c.mesh.bonded_ends = true;
    c.material.nonlocal_length = 0.01;
  } else {
    c.mesh.platen_friction = 0.3;
  }
  c.protocol.push_back(load_stress(0.8 * 44.31e6, 0, 1e6));
  if (bonded)
    c.protocol.push_back(hold(2e4));
  else
    c.protocol.push_back(hold(std::numeric_limits<double>::infinity(), 0, true));
  return c;
}

bool same_bits(const HistorySample &a, const HistorySample &b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_history(const std::vector<HistorySample> &a, const std::vector<HistorySample> &b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    ASSERT_TRUE(same_bits(a[k], b[k]))
        << "sample " << k << ": t " << a[k].time << " vs " << b[k].time << ", axial strain "
        << a[k].axial_strain << " vs " << b[k].axial_strain;
}

}  // namespace

TEST(fem_Checkpoint, ResumedRunIsBitwiseTheUninterruptedOne) {
  for (const bool bonded : {false, true}) {
    SCOPED_TRACE(bonded ? "bonded ends, nonlocal drive" : "frictional ends");
    const Config c = creep_case(bonded);
    Stopper plain;
    plain.checkpoints = false;
    const Result whole = run(c, plain);
    ASSERT_EQ(whole.status, bonded ? RunStatus::Completed : RunStatus::Failed);
    ASSERT_GT(plain.samples.size(), 30u);
    // Checkpoints do not change the run.
    Stopper with;
    run(c, with);
    EXPECT_GE(with.checkpoint_count, 3);
    expect_same_history(plain.samples, with.samples);
    // Stopped in the hold, resumed from the checkpoint of the stop.
    Stopper first;
    first.stop_after = plain.samples.size() / 2;
    const Result stopped = run(c, first);
    ASSERT_EQ(stopped.status, RunStatus::Stopped);
    ASSERT_FALSE(first.last_checkpoint.empty());
    EXPECT_LT(first.samples.size(), first.stop_after + kKrylovRestartSteps + 1);
    Stopper second;
    const Result resumed = resume(c, second, first.last_checkpoint);
    expect_same_history(plain.samples, second.samples);
    EXPECT_EQ(resumed.status, whole.status);
    EXPECT_EQ(std::memcmp(&resumed.time_to_failure, &whole.time_to_failure, sizeof(double)), 0);
    EXPECT_EQ(resumed.steps, whole.steps);
    EXPECT_EQ(resumed.newton_iterations, whole.newton_iterations);
    EXPECT_EQ(
        std::memcmp(&resumed.secondary_axial_strain_rate, &whole.secondary_axial_strain_rate, sizeof(double)),
        0);
  }
}

TEST(fem_Checkpoint, ForeignOrCorruptCheckpointIsRefused) {
  const Config c = creep_case(false);
  Stopper first;
  first.stop_after = 20;
  run(c, first);
  ASSERT_FALSE(first.last_checkpoint.empty());
  Stopper quiet;
  // Another configuration.
  Config other = c;
  other.material.damage_rate *= 2;
  EXPECT_THROW(resume(other, quiet, first.last_checkpoint), CheckpointError);
  // A flipped byte in the body, a truncated file, not a checkpoint.
  std::string corrupt = first.last_checkpoint;
  corrupt[corrupt.size() / 2] ^= 0x40;
  EXPECT_THROW(checkpoint_header(corrupt), CheckpointError);
  EXPECT_THROW(resume(c, quiet, corrupt), CheckpointError);
  EXPECT_THROW(resume(c, quiet, first.last_checkpoint.substr(0, 100)), CheckpointError);
  EXPECT_THROW(resume(c, quiet, "RCKDEMCP and more"), CheckpointError);
  EXPECT_TRUE(quiet.samples.empty());
  // The genuine one still works, and the header says who wrote it.
  const CheckpointHeader h = checkpoint_header(first.last_checkpoint);
  EXPECT_EQ(h.ranks, 1u);
  EXPECT_EQ(h.config_fingerprint, config_fingerprint(c));
  EXPECT_EQ(checkpoint_header(with_case_hash(first.last_checkpoint, 42)).case_hash, 42u);
}
