// `rockcreep pair CASE --out DIR`: the DEM and the FEM on the same case (specimen, protocol, material)
// into DIR/dem and DIR/fem (ordinary run folders), then DIR/comparison.json and DIR/comparison.png:
// every hold stage of the two compared by analysis/compare.h (t_f ratio, minimum and secondary rate
// ratios, RMS of the log creep-strain difference over t/t_f, volumetric turning points, the FEM's mean
// damage against the DEM's broken-bond fraction), and a figure overlaying the two (axial, lateral and
// volumetric strain against time; damage against crack fraction) drawn by report/pair_figure.py.
// Times are each engine's: creep time for the DEM (its ramps take none), time for the FEM.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "analysis/compare.h"
#include "coupling/case.h"
#include "coupling/runner.h"

namespace rockcreep::coupling {

struct PairOptions {
  std::filesystem::path out;
  bool overwrite = false;
  std::function<void(const std::string &)> progress;
  const std::atomic<bool> *stop = nullptr;
  std::filesystem::path specimens;  // the DEM's specimen store (runner.h)
  bool figure = true;               // draw comparison.png (needs /usr/bin/python3 with matplotlib)
};

struct PairedHold {
  std::string name;
  analysis::HoldComparison comparison;
};

struct PairOutcome {
  int exit_status = 0;  // 0 both ran; 1 one stopped or failed at run time (its run.log says why)
  RunOutcome dem, fem;
  std::vector<PairedHold> holds;
};

// Bad input (either engine's, an existing DIR without overwrite) throws before anything is written.
PairOutcome run_pair(const Case &c, const Engines &engines, const PairOptions &opts);

std::string comparison_json(const Case &c, const PairOutcome &p);

}  // namespace rockcreep::coupling
