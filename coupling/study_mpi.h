// A study over MPI ranks (`mpirun -np K rockcreep study ...`): rank 0 runs the study as it does alone
// (order, UCS, folders, study.json, progress) and deals each case to a free rank 1..K-1, which runs it as
// a child `rockcreep run` on its own node and reports its messages and exit status back. Cases go out
// one at a time as ranks come free, so long and short cases balance themselves. A stop on rank 0
// (SIGINT/SIGTERM) reaches every running case as a stop request; SIGTERM on a rank stops its case too.
// The ranks share the study's output folder (a shared file system on a cluster).
#pragma once

#include <atomic>
#include <memory>

#include "coupling/study_run.h"

namespace rockcreep::coupling {

// Whether this process was started by an MPI launcher with more than one rank (OMPI_COMM_WORLD_SIZE,
// PMI_SIZE or PMIX_SIZE in the environment).
bool started_by_mpirun();
// This process's rank as the MPI launcher gives it in the environment (0 when there is none).
int mpirun_rank();

// MPI for a study: initialised by the constructor, finalised by the destructor (after rank 0 has told
// every other rank to end). Throws std::runtime_error when this rockcreep is built without MPI.
class StudyWorld {
 public:
  StudyWorld();
  ~StudyWorld();
  StudyWorld(const StudyWorld &) = delete;
  StudyWorld &operator=(const StudyWorld &) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  // Rank 0: a launcher that runs each case on a free rank 1..size-1 (at most size-1 at a time, so the
  // study's jobs are size-1). Callable from several threads.
  CaseLauncher dealer();
  // Ranks 1..size-1: run the cases rank 0 sends until it says the study is over. `stop` (this rank's
  // SIGTERM) stops the running case as rank 0's stop does.
  void serve(const std::atomic<bool> *stop);

 private:
  struct Shared;
  int rank_ = 0, size_ = 1;
  std::shared_ptr<Shared> shared_;
};

}  // namespace rockcreep::coupling
