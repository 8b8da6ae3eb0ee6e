// `rockcreep report RUNS --out REPORT`: the study report (figures after the seed's, the headline table
// beside its numbers, its findings checked, scatter over seeds) made by report/report.py with the
// system Python's matplotlib and h5py.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rockcreep::coupling {

// The report script: $ROCKCREEP_REPORT_SCRIPT if set, else report/report.py of the source tree this
// binary was built from.
std::filesystem::path report_script();

// The Python that runs it: $ROCKCREEP_PYTHON if set, else /usr/bin/python3 (Debian's, which sees the
// python3-matplotlib and python3-h5py packages).
std::string report_python();

// Runs the script on the run folders under `runs`, writing `out` (replaced whole when the script
// succeeds). Returns the script's exit status: 0 written, 2 bad input, 1 failure. Throws
// std::invalid_argument for a missing folder or script, or an existing `out` without `force`.
int make_report(const std::filesystem::path &runs, const std::filesystem::path &out, bool force);

// Runs a script of the report tool with report_python(): 0 success, 2 bad input, 1 failure.
int run_python(const std::filesystem::path &script, const std::vector<std::string> &args);

}  // namespace rockcreep::coupling
