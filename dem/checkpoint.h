// Checkpoints of long DEM runs: everything a run needs to continue bit-identically — the same cracks,
// history samples and time to failure as if it had never stopped.
//
// What a checkpoint holds:
//   - the engine (EngineStateCodec in checkpoint.cc): balls, interactions with their bond states and the
//     incremental spring state (contact shear forces, bond forces and moments), ball-wall contact state,
//     walls and servos, time step, mechanical time, step count, creep time, crack count, and what the
//     Verlet-list rebuild depends on (positions at the last build, radius growth since, the rebuild flag);
//   - the protocol driver (dem/run.cc): the stage to run next and, inside a hold, the creep loop's state
//     (CreepLoopState, dem/creep.h); the results so far; every crack, history sample and snapshot reported
//     so far (a resumed run reports them again first, so its output files hold the whole run); the
//     measurement references (initial height and radius, the circumferential gauge balls); wall time.
// When the driver takes one (Observer::on_checkpoint):
//   - at the start of every stage;
//   - at creep-step boundaries of a hold, at least every Solver::checkpoint_interval s of wall time;
//   - when the run stops (Observer::stop_requested, or Solver::max_wall_time) inside a hold, at the next
//     creep-step boundary (the wall-time limit lets each session take one creep step first, so that
//     every session gets on).
// Confinement, ramps and unloading are not checkpointed inside: a run stopped in one of them restarts that
// stage from its start (the same results, some work repeated). Genesis does not look for stops: a stop
// during it takes effect after the relaxation, with the checkpoint at the start of the first stage. A stop
// that comes when nothing is left to do (in the equilibration that fails) is moot: the run ends as usual.
//
// File format, version 4 (native byte order, checked by a byte-order mark):
//   offset  0  8 bytes  magic "RCKDEMCP"
//           8  u32      format version (4)
//          12  u32      byte-order mark 0x01020304
//          16  u64      config fingerprint (config_fingerprint of the run's configuration)
//          24  u64      case hash (the caller's id of its case; coupling/: a hash of the resolved case)
//          32  u64      body size B
//          40  B bytes  body: the driver's state (SimulationState), then the engine's state
//      40 + B  u64      checksum: FNV-1a (64 bit) of every byte before it
// A file that is short, has another magic, version or byte order, or fails its checksum is refused with a
// CheckpointError that says which. Files are written atomically (<path>.part, then rename).
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/config.h"
#include "dem/creep.h"
#include "dem/engine.h"
#include "dem/records.h"

namespace rockcreep::dem {

// A checkpoint that cannot be read or does not belong to this run.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// 2: bond friction and strengths, genesis keys, crack split; 3: the bonds' record of their last corrosion;
// 4: the creep loop's last step (CreepLoopState::last_step)
constexpr std::uint32_t kCheckpointVersion = 4;

// The protocol driver's state at a resumable point (dem/run.cc's Simulation).
struct SimulationState {
  int next_stage = 0;    // protocol index the run continues with
  bool in_hold = false;  // next_stage is a hold in progress: continue its creep loop from `creep`
  CreepLoopState creep;
  std::uint64_t hold_first_sample = 0;  // index into `samples` of the hold's first sample (its strain rates)
  Result result;                        // results so far
  std::vector<Crack> cracks;            // every crack so far
  std::vector<HistorySample> samples;   // every history sample reported so far
  std::vector<Snapshot> snapshots;      // every snapshot reported so far
  // Measurement references
  double sigma3 = 0;                 // Pa, confining pressure of the protocol so far
  double h0 = 0, r0 = 0;             // m, specimen height and radius at the reference
  double lateral_r0 = 0, area0 = 0;  // m, m^2
  std::vector<std::uint64_t> gauge;  // ball slots of the circumferential gauge
  std::vector<double> gauge_rho0;    // m, their initial distance from the axis
  double wall_time = 0;              // s of wall time spent up to this checkpoint (every session)
};

struct Checkpoint {
  std::uint64_t config_fingerprint = 0;  // config_fingerprint() of the run's configuration
  std::uint64_t case_hash = 0;           // the caller's id of its case (0: none); dem/ only carries it
  SimulationState simulation;
  std::string engine;  // the engine's state, as save_engine() encodes it
};

// FNV-1a, 64 bit.
std::uint64_t fnv1a64(const void *data, std::size_t size, std::uint64_t h = 0xcbf29ce484222325ull);

// A hash of every configuration field that can change a result: all of Config except
// Solver::threads, Solver::checkpoint_interval and Solver::max_wall_time (results are identical on any
// thread count; the other two only say when to checkpoint and stop).
std::uint64_t config_fingerprint(const Config &config);

// ---- The bonded specimen (the specimen store) ----------------------------------------------------------
// A run's state when genesis, bonding and the relaxation after bonding are done, before the protocol's first
// stage: the same for every run whose configuration has the same specimen_fingerprint(), so a study builds
// each specimen once and its other cases start from the stored one (bitwise the same run as a fresh one).
struct BondedSpecimen {
  std::uint64_t key = 0;         // specimen_fingerprint() of the configuration that built it
  Result result;                 // genesis counts (balls, bonds, porosity, floaters ...) and the time step
  std::vector<Crack> cracks;     // bonds broken in the relaxation
  std::vector<std::string> log;  // what genesis and the relaxation logged
  std::string engine;            // the engine's state, as save_engine() encodes it
};

// A hash of what the bonded specimen depends on: the material less its PSC parameters and reference UCS,
// the specimen, genesis, the solver less the creep, ramp and run-control keys, and whether the protocol's
// first stage confines (the relaxation keeps the lateral wall then). Not the protocol otherwise, nor output.
std::uint64_t specimen_fingerprint(const Config &config);

// The same framing as a checkpoint (magic "RCKDEMSP", version, byte-order mark, key, body, FNV-1a
// checksum); decode_specimen() throws CheckpointError on a malformed or foreign file.
std::string encode_specimen(const BondedSpecimen &specimen);
BondedSpecimen decode_specimen(const std::string &bytes);

// The engine's state (see the top of this file). restore_engine() needs an engine constructed from the
// same material and solver settings (its thread count may differ); throws CheckpointError on a malformed
// state.
std::string save_engine(const Engine &engine);
void restore_engine(Engine &engine, const std::string &state);

// The file format above. decode_checkpoint() throws CheckpointError.
std::string encode_checkpoint(const Checkpoint &checkpoint);
Checkpoint decode_checkpoint(const std::string &bytes);

// Writes atomically (to <path>.part, flushed to disk, then renamed); throws std::runtime_error on an I/O
// failure. read_checkpoint() throws CheckpointError naming the file if it is missing, unreadable or
// malformed.
void write_checkpoint(const std::filesystem::path &path, const Checkpoint &checkpoint);
Checkpoint read_checkpoint(const std::filesystem::path &path);

}  // namespace rockcreep::dem
