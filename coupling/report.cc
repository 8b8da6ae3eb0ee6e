#include "coupling/report.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "coupling/version.h"

#ifndef ROCKCREEP_REPORT_SCRIPT
#define ROCKCREEP_REPORT_SCRIPT "report/report.py"
#endif

namespace rockcreep::coupling {

std::filesystem::path report_script() {
  if (const char *s = std::getenv("ROCKCREEP_REPORT_SCRIPT"); s && *s) return s;
  return ROCKCREEP_REPORT_SCRIPT;
}

std::string report_python() {
  if (const char *s = std::getenv("ROCKCREEP_PYTHON"); s && *s) return s;
  return "/usr/bin/python3";
}

int make_report(const std::filesystem::path &runs, const std::filesystem::path &out, bool force) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(runs)) throw std::invalid_argument("report: " + runs.string() + ": no such folder");
  if (fs::exists(out) && !force)
    throw std::invalid_argument("report: " + out.string() + " exists (use --force to replace it)");
  const auto parent = fs::absolute(out).parent_path();
  if (!fs::is_directory(parent))
    throw std::invalid_argument("report: the folder of --out, " + parent.string() + ", does not exist");
  const fs::path script = report_script();
  if (!fs::exists(script))
    throw std::invalid_argument(
        "report: the report script " + script.string() +
        " is missing (set ROCKCREEP_REPORT_SCRIPT to report/report.py of the sources)");
  return run_python(script, {runs.string(), "--out", out.string(), "--version",
                             std::string(version()) + " (" + build_id() + ")"});
}

int run_python(const std::filesystem::path &script, const std::vector<std::string> &script_args) {
  const std::string python = report_python();
  std::vector<std::string> args = {python, script.string()};
  args.insert(args.end(), script_args.begin(), script_args.end());
  std::vector<char *> argv;
  for (auto &a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("report: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    execv(python.c_str(), argv.data());
    const std::string m =
        "rockcreep: error: report: cannot run " + python + ": " + std::strerror(errno) + "\n";
    (void)!write(2, m.data(), m.size());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(std::string("report: waitpid: ") + std::strerror(errno));
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    if (code == 127) throw std::runtime_error("report: " + python + " could not be run");
    return code == 0 ? 0 : code == 2 ? 2 : 1;
  }
  return 1;
}

}  // namespace rockcreep::coupling
