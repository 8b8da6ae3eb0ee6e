// The `rockcreep` command line. Exit status: 0 success, 2 bad input (nothing written), 1 runtime failure
// or a run stopped by SIGINT/SIGTERM.
#pragma once

#include <atomic>
#include <ostream>
#include <string>
#include <vector>

#include "coupling/runner.h"
#include "coupling/study_run.h"

namespace rockcreep::coupling {

struct CliEnvironment {
  Engines engines = Engines::builtin();
  // `run` installs SIGINT/SIGTERM handlers that set stop_flag() (a second signal kills as usual).
  bool install_signal_handlers = true;
  // How `study` runs each case; empty: as a child process `rockcreep run` of this executable.
  CaseLauncher study_launcher;
};

// The flag the signal handlers set and the run observers poll.
std::atomic<bool> &stop_flag();

// args[0] is the program name. Messages go to err, results (check, case-keys, help) to out.
int run_cli(const std::vector<std::string> &args, std::ostream &out, std::ostream &err,
            const CliEnvironment &env = CliEnvironment());

}  // namespace rockcreep::coupling
