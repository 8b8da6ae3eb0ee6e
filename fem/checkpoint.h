// Checkpoints of FEM cylinder runs: everything a run needs to continue bit-identically on the same number
// of MPI ranks — the same history samples, time to failure and fields as if it had never stopped.
//
// What a checkpoint holds (fem/cylinder_checkpoint.cc writes and reads it):
//   - per rank: the accepted displacement and the two increments of the predictor (owned entries), every
//     quadrature point's accepted state (LawState, with the rates the trapezoidal step starts from), its
//     stress and equivalent stress, flow-rate guess and nonlocal drive offset, the frictional end points'
//     slips, and the nonlocal drive's last smoothed field (the start of its next CG solve);
//   - once (rank 0's): the time loop — time, step, next step size, the stage in progress with the state it
//     started from and every step outcome of it so far (replayed into a new stage monitor on resume), the
//     measurements and loads of the last step, the results and work counters so far, every history sample
//     reported so far (a resumed run reports them again first), and the field outputs written so far.
// When the engine takes one (Observer::wants_checkpoints): at a Krylov restart point (the AMG solver is
// created anew there in every run, so that a resumed run, which starts with a new one, continues exactly
// as an uninterrupted run does) at least every Solver::checkpoint_interval s of wall time, and when the run
// stops (a stop request takes effect at the next restart point, at most kKrylovRestartSteps steps on).
//
// File format, version 1 (native byte order, checked by a byte-order mark):
//   offset  0  8 bytes  magic "RCKFEMCP"
//           8  u32      format version (1)
//          12  u32      byte-order mark 0x01020304
//          16  u64      config fingerprint (config_fingerprint of the run's configuration)
//          24  u64      case hash (the caller's id of its case; coupling/: a hash of the resolved case)
//          32  u64      MPI ranks of the run that wrote it
//          40  u64      body size B
//          48  B bytes  body: u64 size + the time loop's state, then per rank u64 size + its state
//      48 + B  u64      checksum: FNV-1a (64 bit) of every byte before it
// A file that is short, has another magic, version or byte order, or fails its checksum is refused with a
// CheckpointError that says which; so is one of another configuration or rank count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "fem/config.h"

namespace rockcreep::fem {

// A checkpoint that cannot be read or does not belong to this run.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

constexpr std::uint32_t kCheckpointVersion = 1;
// The AMG solver is created anew after every this many steps (and when its iterations have grown):
// a checkpoint is taken at such a step, so a stop takes effect within this many steps.
constexpr int kKrylovRestartSteps = 8;

struct CheckpointHeader {
  std::uint64_t config_fingerprint = 0;
  std::uint64_t case_hash = 0;
  std::uint64_t ranks = 0;
};

// A hash of every configuration field that can change a result: all of Config except
// Solver::checkpoint_interval.
std::uint64_t config_fingerprint(const Config &config);

// Checks the frame of an encoded checkpoint (magic, version, byte order, size, checksum) and returns its
// header; throws CheckpointError saying what is wrong.
CheckpointHeader checkpoint_header(const std::string &bytes);
// The checkpoint with `case_hash` in its header (and its checksum redone).
std::string with_case_hash(std::string bytes, std::uint64_t case_hash);

// Writes atomically (<path>.part, flushed to disk, then renamed); throws std::runtime_error on an I/O
// failure. read_checkpoint_file() throws CheckpointError naming the file if it is missing, unreadable or
// malformed (checkpoint_header()).
void write_checkpoint_file(const std::filesystem::path &path, const std::string &bytes);
std::string read_checkpoint_file(const std::filesystem::path &path);

}  // namespace rockcreep::fem
