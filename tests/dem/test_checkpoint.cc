// Checkpoints (dem/checkpoint.h): a creep run stopped and resumed from its checkpoint reaches the same
// time to failure, bit for bit, with the same cracks and history samples as a run that never stopped
// (stopped in the hold, killed after a periodic checkpoint, stopped in a ramp);
// the engine state continues bit-identically; malformed or foreign checkpoints are refused.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "dem/checkpoint.h"
#include "dem/genesis.h"
#include "dem/run.h"

using namespace rockcreep::dem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The small specimen of the Creep tests (20 x 40 mm, seed 7): ramp to 22 MPa (about 60% of its strength;
// near 45% the creep of some packings arrests), hold until failure with the fast scheme.
Config creep_config() {
  Config c;
  c.specimen.diameter = 0.02;
  c.specimen.height = 0.04;
  c.specimen.seed = 7;
  c.solver.threads = 1;
  c.solver.creep_scheme = "fast";
  c.solver.checkpoint_interval = 0;  // a checkpoint at every creep step
  c.output.snapshot_count = 1;       // snapshots after each stage: replayed on resume too
  Stage ramp;
  ramp.kind = StageKind::LoadStress;
  ramp.target_axial_stress = 22e6;
  Stage hold;
  hold.kind = StageKind::Hold;
  hold.duration = 1e12;
  hold.until_failure = true;
  c.protocol = {ramp, hold};
  return c;
}

struct Recorder : Observer {
  std::vector<HistorySample> samples;
  std::vector<Crack> cracks;
  std::vector<Snapshot> snapshots;
  int stop_after_hold_samples = -1;  // >= 0: ask for a stop once this many samples of the hold came
  int stop_after_samples = -1;       // >= 0: ask for a stop once this many samples came
  int hold_samples = 0;
  std::int64_t keep_at_creep_step = -1;  // the checkpoint taken in the hold at this creep step
  std::optional<Checkpoint> kept, last;
  int checkpoints = 0;

  void on_sample(const HistorySample &h) override {
    samples.push_back(h);
    hold_samples += h.stage == 1;
  }
  void on_crack(const Crack &c) override { cracks.push_back(c); }
  void on_snapshot(const Snapshot &s) override { snapshots.push_back(s); }
  bool stop_requested() override {
    return (stop_after_hold_samples >= 0 && hold_samples >= stop_after_hold_samples) ||
           (stop_after_samples >= 0 && static_cast<int>(samples.size()) >= stop_after_samples);
  }
  void on_checkpoint(const Checkpoint &c) override {
    ++checkpoints;
    last = c;
    if (c.simulation.in_hold && c.simulation.creep.creep_steps == keep_at_creep_step) kept = c;
  }
};

// Bitwise equality of two runs' records and headline results.
void expect_same_run(const Result &a, const Recorder &ra, const Result &b, const Recorder &rb) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.time_to_failure, b.time_to_failure);  // bitwise
  EXPECT_EQ(a.creep_steps, b.creep_steps);
  EXPECT_EQ(a.creep_mechanical_steps, b.creep_mechanical_steps);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.mechanical_time, b.mechanical_time);
  EXPECT_EQ(a.cracks_tensile, b.cracks_tensile);
  EXPECT_EQ(a.cracks_shear, b.cracks_shear);
  EXPECT_EQ(a.min_axial_strain_rate, b.min_axial_strain_rate);
  EXPECT_EQ(a.secondary_lateral_strain_rate, b.secondary_lateral_strain_rate);
  EXPECT_EQ(a.creep_cracks_before_collapse, b.creep_cracks_before_collapse);
  EXPECT_EQ(a.creep_cracks_tensile_before_collapse, b.creep_cracks_tensile_before_collapse);
  EXPECT_EQ(a.creep_cracks_shear_before_collapse, b.creep_cracks_shear_before_collapse);
  EXPECT_EQ(a.collapse_cracks_tensile, b.collapse_cracks_tensile);
  EXPECT_EQ(a.collapse_cracks_shear, b.collapse_cracks_shear);
  // Genesis numbers come from the checkpoint's copy of the result in the resumed run.
  EXPECT_EQ(a.balls, b.balls);
  EXPECT_EQ(a.floaters_grown, b.floaters_grown);
  EXPECT_EQ(a.floaters_removed, b.floaters_removed);
  EXPECT_EQ(a.floater_growth, b.floater_growth);
  EXPECT_EQ(a.porosity, b.porosity);
  EXPECT_EQ(a.porosity_interior, b.porosity_interior);
  EXPECT_EQ(a.coordination, b.coordination);
  EXPECT_EQ(a.bond_coordination, b.bond_coordination);
  ASSERT_EQ(a.crack_growth.size(), b.crack_growth.size());
  for (std::size_t i = 0; i < a.crack_growth.size(); ++i)
    EXPECT_EQ(a.crack_growth[i].tensile + a.crack_growth[i].shear,
              b.crack_growth[i].tensile + b.crack_growth[i].shear);
  ASSERT_EQ(ra.samples.size(), rb.samples.size());
  for (std::size_t i = 0; i < ra.samples.size(); ++i) {
    const HistorySample &x = ra.samples[i], &y = rb.samples[i];
    ASSERT_EQ(x.step, y.step) << i;
    ASSERT_EQ(x.creep_time, y.creep_time) << i;
    ASSERT_EQ(x.axial_strain, y.axial_strain) << i;
    ASSERT_EQ(x.lateral_strain, y.lateral_strain) << i;
    ASSERT_EQ(x.axial_stress, y.axial_stress) << i;
    ASSERT_EQ(x.unbalanced_ratio, y.unbalanced_ratio) << i;
    ASSERT_EQ(x.strain_energy, y.strain_energy) << i;
    ASSERT_EQ(x.cracks_tensile + x.cracks_shear, y.cracks_tensile + y.cracks_shear) << i;
  }
  ASSERT_EQ(ra.cracks.size(), rb.cracks.size());
  for (std::size_t i = 0; i < ra.cracks.size(); ++i) {
    ASSERT_EQ(ra.cracks[i].ball_i, rb.cracks[i].ball_i) << i;
    ASSERT_EQ(ra.cracks[i].ball_j, rb.cracks[i].ball_j) << i;
    ASSERT_EQ(ra.cracks[i].creep_time, rb.cracks[i].creep_time) << i;
    ASSERT_EQ(ra.cracks[i].bond_radius, rb.cracks[i].bond_radius) << i;
  }
  EXPECT_EQ(ra.snapshots.size(), rb.snapshots.size());
}

std::filesystem::path scratch(const std::string &name) {
  const auto dir = std::filesystem::temp_directory_path() / ("rockcreep_test_checkpoint_" + name);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST(Checkpoint, StoppedCreepRunResumesToTheSameTimeToFailureBitwise) {
  const Config cfg = creep_config();
  // The run that never stops; it keeps the checkpoint of creep step 25 as a killed run would leave it.
  Recorder whole;
  whole.keep_at_creep_step = 25;
  auto t0 = std::chrono::steady_clock::now();
  const Result a = run(cfg, whole);
  std::printf("uninterrupted: %.1f s\n", seconds_since(t0));
  ASSERT_EQ(a.status, RunStatus::Failed);
  ASSERT_GT(a.creep_steps, 40);  // (the step count depends on the build's floating point: FMA or not)
  ASSERT_TRUE(whole.kept);
  // A run asked to stop after half the hold's samples: it stops at the next creep-step boundary with a
  // checkpoint, which goes through a file.
  const int half = static_cast<int>(a.creep_steps / 2);
  Recorder first;
  first.stop_after_hold_samples = half;
  t0 = std::chrono::steady_clock::now();
  const Result b = run(cfg, first);
  std::printf("stopped: %.1f s\n", seconds_since(t0));
  EXPECT_EQ(b.status, RunStatus::Stopped);
  ASSERT_TRUE(first.last && first.last->simulation.in_hold);
  EXPECT_EQ(first.last->simulation.creep.creep_steps, half);  // the step under way ends first
  const auto file = scratch("stop") / "checkpoint.bin";
  write_checkpoint(file, *first.last);
  EXPECT_FALSE(std::filesystem::exists(file.string() + ".part"));
  const Checkpoint from_file = read_checkpoint(file);
  std::printf("checkpoint of %d balls: %zu bytes\n", a.balls,
              static_cast<std::size_t>(std::filesystem::file_size(file)));
  std::filesystem::remove_all(file.parent_path());
  // Resumed: the whole run's records again, then the rest, exactly as the run that never stopped.
  Recorder second;
  t0 = std::chrono::steady_clock::now();
  const Result c = resume(cfg, second, from_file);
  std::printf("resumed: %.1f s\n", seconds_since(t0));
  expect_same_run(a, whole, c, second);
  // From the periodic checkpoint of step 25, with other run-control settings (they do not enter results).
  Config two = cfg;
  two.solver.checkpoint_interval = 1000;
  two.solver.max_wall_time = 1000;
  Recorder third;
  t0 = std::chrono::steady_clock::now();
  const Result d = resume(two, third, *whole.kept);
  std::printf("resumed from step 25: %.1f s\n", seconds_since(t0));
  expect_same_run(a, whole, d, third);
  // A stop that comes with the hold's last sample (after the equilibration that failed) is moot: the run
  // has finished, as the one that never stopped did.
  Recorder late;
  late.stop_after_hold_samples = whole.hold_samples - 1;  // the last one is the stage-end sample
  const Result e = run(cfg, late);
  EXPECT_EQ(e.status, RunStatus::Failed);
  EXPECT_EQ(e.time_to_failure, a.time_to_failure);
}

TEST(Checkpoint, RapidSchemeResumesBitwiseOnEqualisedMassesAndTheBondsCorrosionRecords) {
  // The rapid scheme's state between creep steps is more than the fast one's: each bond's record of its
  // last corrosion (BondState::creep_sigma, creep_radius) and the equalised masses. A run resumed from a
  // checkpoint taken in its hold ends as the one that never stopped, and a later stage gets the true
  // masses back.
  Config cfg = creep_config();
  cfg.solver.creep_scheme = "rapid";
  Recorder whole;
  whole.keep_at_creep_step = 4;
  const Result a = run(cfg, whole);
  ASSERT_EQ(a.status, RunStatus::Failed);
  ASSERT_GT(a.creep_steps, 6);
  ASSERT_TRUE(whole.kept);
  // rapid puts the failure at the middle of its last creep step (CreepScheme::failure_at_step_middle): the
  // failing equilibration and the collapse run at that creep time, where the hold's last sample and their
  // cracks are; nothing comes later.
  ASSERT_FALSE(whole.samples.empty());
  EXPECT_EQ(whole.samples.back().creep_time, a.time_to_failure);
  int at_failure = 0;
  for (const Crack &cr : whole.cracks) {
    EXPECT_LE(cr.creep_time, a.time_to_failure);
    at_failure += cr.creep_time == a.time_to_failure;
  }
  EXPECT_GE(at_failure, a.collapse_cracks_tensile + a.collapse_cracks_shear);
  EXPECT_GT(at_failure, 0);
  Recorder second;
  const Result b = resume(cfg, second, *whole.kept);
  expect_same_run(a, whole, b, second);
  Engine e(cfg.material, cfg.solver);
  restore_engine(e, whole.kept->engine);
  int recorded = 0;
  for (std::size_t k = 0; k < e.interactions().size(); ++k)
    recorded += e.interactions().bonded[k] && e.interactions().bond[k].creep_sigma > 0.0;
  EXPECT_GT(recorded, 0) << "bonds that corroded in the last creep step carry its record";
}

TEST(Checkpoint, RunStoppedInARampRestartsTheRampToTheSameResult) {
  const Config cfg = creep_config();
  Recorder whole;
  const Result a = run(cfg, whole);
  // Stopped a few samples into the ramp: the checkpoint is the one of the ramp's start.
  Recorder first;
  first.stop_after_samples = 4;
  EXPECT_EQ(run(cfg, first).status, RunStatus::Stopped);
  ASSERT_TRUE(first.last);
  EXPECT_FALSE(first.last->simulation.in_hold);
  EXPECT_EQ(first.last->simulation.next_stage, 0);
  Recorder second;
  const Result c = resume(cfg, second, decode_checkpoint(encode_checkpoint(*first.last)));
  expect_same_run(a, whole, c, second);
}

// A wall-time limit shorter than a ramp used to stop every session inside it, and each resume restarted
// the stage from its start checkpoint: no session got on. The first stage of a session now runs to its
// end, so every session gets one stage further, and the sessions together are the run that never stopped.
TEST(Checkpoint, WallTimeLimitShorterThanARampStillGetsOnEverySession) {
  Config cfg = creep_config();
  Stage strain;
  strain.kind = StageKind::LoadStrain;
  strain.axial_strain_rate = 0.05;
  strain.max_axial_strain = 5e-4;
  Stage up;
  up.kind = StageKind::LoadStress;
  up.target_axial_stress = 8e6;
  Stage down;
  down.kind = StageKind::Unload;
  down.target_axial_stress = 4e6;
  cfg.protocol = {strain, up, down};
  cfg.output.snapshot_count = 0;
  Recorder whole;
  const Result a = run(cfg, whole);
  ASSERT_EQ(a.status, RunStatus::Completed);
  Config limited = cfg;
  limited.solver.max_wall_time = 1e-9;  // passed at every poll
  Recorder session;
  Result r = run(limited, session);
  int sessions = 1, stage = -1;
  while (r.status == RunStatus::Stopped && sessions < 10) {
    ASSERT_TRUE(session.last);
    EXPECT_GT(session.last->simulation.next_stage, stage) << "session " << sessions << " got nowhere";
    stage = session.last->simulation.next_stage;
    const Checkpoint from = decode_checkpoint(encode_checkpoint(*session.last));
    session = Recorder();
    r = resume(limited, session, from);
    ++sessions;
  }
  EXPECT_EQ(r.status, RunStatus::Completed);
  // Genesis, then one stage per session.
  EXPECT_EQ(sessions, 1 + static_cast<int>(cfg.protocol.size()));
  expect_same_run(a, whole, r, session);
}

TEST(Checkpoint, EngineStateContinuesBitIdentically) {
  Config cfg = creep_config();
  Engine a(cfg.material, cfg.solver);
  build_specimen(a, cfg, [](const std::string &) {});
  a.choose_timestep();
  a.walls().lateral.active = false;
  a.walls().bottom.velocity = 0.1;  // crush it: contacts slide, bonds break, the Verlet list is rebuilt
  a.walls().top.velocity = -0.1;
  a.cycle(6000);
  ASSERT_GT(a.crack_count(), 0);
  Engine b(cfg.material, cfg.solver);
  restore_engine(b, save_engine(a));
  EXPECT_EQ(save_engine(a), save_engine(b));
  a.cycle(2000), b.cycle(2000);
  EXPECT_GT(a.crack_count(), 0);
  EXPECT_EQ(a.crack_count(), b.crack_count());
  EXPECT_EQ(save_engine(a), save_engine(b)) << "every byte of the state, after 2000 more steps";
}

TEST(Checkpoint, MalformedAndForeignCheckpointsAreRefused) {
  const Config cfg = creep_config();
  Checkpoint ck;
  ck.config_fingerprint = config_fingerprint(cfg);
  {
    Engine e(cfg.material, cfg.solver);
    build_specimen(e, cfg, [](const std::string &) {});
    ck.engine = save_engine(e);
  }
  ck.simulation.samples.resize(3);
  const std::string good = encode_checkpoint(ck);
  EXPECT_NO_THROW(decode_checkpoint(good));
  auto refused = [](const std::string &bytes, const std::string &what) {
    try {
      decode_checkpoint(bytes);
      ADD_FAILURE() << "accepted; expected: " << what;
    } catch (const CheckpointError &e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused(good.substr(0, good.size() / 2), "truncated");
  refused(good.substr(0, 20), "truncated");
  refused("", "truncated");
  std::string bad = good;
  bad[good.size() / 2] ^= 0x10;
  refused(bad, "checksum");
  bad = good;
  bad[0] = 'X';
  refused(bad, "magic");
  bad = good;
  bad[8] = 7;
  refused(bad, "version");
  // A file that is not there, or not whole, names itself.
  const auto dir = scratch("bad");
  try {
    read_checkpoint(dir / "none.bin");
    ADD_FAILURE();
  } catch (const CheckpointError &e) {
    EXPECT_NE(std::string(e.what()).find("none.bin"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "short.bin", std::ios::binary) << good.substr(0, 100);
  EXPECT_THROW(read_checkpoint(dir / "short.bin"), CheckpointError);
  std::filesystem::remove_all(dir);
  // Another configuration: refused before anything runs.
  Config other = cfg;
  other.specimen.seed = 8;
  Recorder r;
  EXPECT_THROW(resume(other, r, ck), CheckpointError);
  EXPECT_TRUE(r.samples.empty());
}

TEST(Checkpoint, FingerprintSeesResultsNotRunControl) {
  const Config base = creep_config();
  const std::uint64_t f = config_fingerprint(base);
  Config c = base;
  c.solver.threads = 4, c.solver.checkpoint_interval = 600, c.solver.max_wall_time = 3600;
  EXPECT_EQ(config_fingerprint(c), f);
  c = base, c.specimen.seed = 8;
  EXPECT_NE(config_fingerprint(c), f);
  c = base, c.material.psc_beta2 = 18.6;
  EXPECT_NE(config_fingerprint(c), f);
  c = base, c.solver.creep_scheme = "reference";
  EXPECT_NE(config_fingerprint(c), f);
  c = base, c.genesis.floaters = FloaterTreatment::Delete;
  EXPECT_NE(config_fingerprint(c), f);
  c = base, c.genesis.floater_max_growth = 1.2;
  EXPECT_NE(config_fingerprint(c), f);
  c = base, c.protocol[0].target_axial_stress = 17e6;
  EXPECT_NE(config_fingerprint(c), f);
  c = base, c.protocol.pop_back();
  EXPECT_NE(config_fingerprint(c), f);
}

// ---- The bonded specimen (specimen store) ------------------------------------------------------------

namespace {
// A Recorder that keeps the specimen its run built, or hands out a stored one (through its encoding).
struct StoreRecorder : Recorder {
  std::optional<BondedSpecimen> built;
  std::optional<std::string> offer;  // encode_specimen() bytes
  int asked = 0;
  bool find_specimen(std::uint64_t key, BondedSpecimen &out) override {
    ++asked;
    if (!offer) return false;
    out = decode_specimen(*offer);
    return out.key == key;
  }
  void on_specimen(const BondedSpecimen &s) override { built = s; }
};
}  // namespace

TEST(SpecimenStore, StoredSpecimenGivesBitwiseTheSameCreepRunAsAFreshOne) {
  Config cfg = creep_config();
  cfg.solver.checkpoint_interval = 1e9;
  StoreRecorder fresh;
  const Result a = run(cfg, fresh);
  ASSERT_EQ(a.status, RunStatus::Failed);
  ASSERT_TRUE(fresh.built);
  EXPECT_EQ(fresh.asked, 1);
  EXPECT_EQ(fresh.built->key, specimen_fingerprint(cfg));
  EXPECT_EQ(fresh.built->result.balls, a.balls);
  EXPECT_FALSE(fresh.built->log.empty());
  // Another stress level and other PSC parameters: the same specimen; the run from the stored one matches
  // that configuration's own fresh run bit for bit.
  Config other = cfg;
  other.protocol[0].target_axial_stress = 24e6;
  other.material.psc_beta2 = 16;
  other.material.psc_beta1 = 2 * cfg.material.psc_beta1;
  ASSERT_EQ(specimen_fingerprint(other), specimen_fingerprint(cfg));
  StoreRecorder own, reused;
  const Result b = run(other, own);
  reused.offer = encode_specimen(*fresh.built);
  const Result c = run(other, reused);
  EXPECT_FALSE(reused.built);  // nothing built, so nothing handed back
  ASSERT_EQ(b.status, RunStatus::Failed);
  EXPECT_NE(b.time_to_failure, a.time_to_failure);  // the PSC parameters did reach the run
  EXPECT_EQ(reused.asked, 1);
  expect_same_run(b, own, c, reused);  // step counts included: the counter came with the state
}

TEST(SpecimenStore, KeySeesWhatBuildsTheSpecimenAndNotTheProtocolOrCreepLaw) {
  const Config base = creep_config();
  const std::uint64_t k = specimen_fingerprint(base);
  Config c = base;
  c.protocol[0].target_axial_stress = 30e6, c.protocol[1].duration = 5;
  c.material.psc_beta1 = 1e-12, c.material.psc_beta2 = 10, c.material.psc_activation_stress = 1e6;
  c.material.reference_ucs = 80e6;
  c.solver.creep_scheme = "reference", c.solver.creep_fixed_step = 3, c.solver.ramp_strain_rate = 0.1;
  c.solver.creep_max_equilibrium_steps = 7, c.solver.threads = 2, c.output.snapshot_count = 0;
  EXPECT_EQ(specimen_fingerprint(c), k);
  c = base, c.specimen.seed = 8;
  EXPECT_NE(specimen_fingerprint(c), k);
  c = base, c.material.radius_min = 1.9e-3;
  EXPECT_NE(specimen_fingerprint(c), k);
  c = base, c.material.bond_tensile_strength *= 1.1;
  EXPECT_NE(specimen_fingerprint(c), k);
  c = base, c.genesis.isotropic_stress = 1e6;
  EXPECT_NE(specimen_fingerprint(c), k);
  c = base, c.solver.local_damping = 0.6;
  EXPECT_NE(specimen_fingerprint(c), k);
  // A protocol that starts by confining relaxes with the lateral wall: another specimen.
  Stage confine;
  confine.kind = StageKind::Confine;
  confine.confining_pressure = 5e6;
  c = base, c.protocol.insert(c.protocol.begin(), confine);
  const std::uint64_t confined = specimen_fingerprint(c);
  EXPECT_NE(confined, k);
  c.protocol[0].confining_pressure = 10e6;
  EXPECT_EQ(specimen_fingerprint(c), confined);
}

TEST(SpecimenStore, MalformedSpecimensAreRefused) {
  Config cfg = creep_config();
  cfg.protocol.resize(1);
  cfg.protocol[0].target_axial_stress = 5e6;
  StoreRecorder r;
  run(cfg, r);
  ASSERT_TRUE(r.built);
  const std::string bytes = encode_specimen(*r.built);
  EXPECT_EQ(decode_specimen(bytes).engine, r.built->engine);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 1;
  EXPECT_THROW(decode_specimen(flipped), CheckpointError);
  EXPECT_THROW(decode_specimen(bytes.substr(0, bytes.size() - 3)), CheckpointError);
  // A checkpoint is not a specimen, nor the other way round.
  EXPECT_THROW(decode_specimen(encode_checkpoint(Checkpoint{})), CheckpointError);
  EXPECT_THROW(decode_checkpoint(bytes), CheckpointError);
}
