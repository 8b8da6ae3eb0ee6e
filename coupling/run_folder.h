// The output folder of one run (DESIGN.md "Every run writes one output folder"):
//   case.yaml       the resolved case (every default filled in, SI with units)
//   histories.h5    one group per engine (/dem, /fem), one 1-D double dataset per column (+ `units`),
//                   a `columns` attribute giving the order
//   cracks.h5       /cracks: every DEM microcrack
//   snapshots.h5    balls, bonds and cracks at a few times; snapshots.xmf indexes them for ParaView
//   summary.json    headline numbers, units in the key names
//   run.log         every engine message, timestamped
// Every file is written under "<name>.part" and renamed when complete; streams are flushed periodically
// so a killed run loses little but never leaves a file that looks whole.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/stages.h"
#include "coupling/hdf5_table.h"
#include "dem/records.h"
#include "fem/records.h"

namespace rockcreep::coupling {

// Bad use of the command line or of an output folder (exit status 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws UsageError if `dir` exists and is not an empty folder (unless overwrite), or if it cannot be
// written into: an existing folder that this process cannot write (a read-only file system), or a new one
// whose nearest existing parent it cannot write. Creates nothing. Either way the run has not started:
// exit status 2, as for any bad --out.
void check_out_dir(const std::filesystem::path &dir, bool overwrite);

// Throws UsageError naming `option` and the path unless the file `path` can be created: its folder exists
// and this process can write into it, or the folder's nearest existing parent is one it can write into
// (the missing folders are created then). Creates nothing.
void check_out_file(const std::filesystem::path &path, const std::string &option);

// Creates the folder (UsageError if it cannot); remembers whether it was new so that discard() can remove
// exactly what it made.
class RunFolder {
 public:
  explicit RunFolder(std::filesystem::path dir);
  const std::filesystem::path &dir() const { return dir_; }
  std::filesystem::path file(const std::string &name) const { return dir_ / name; }
  // Removes these files (and their .part files) if they exist.
  void remove(const std::vector<std::string> &names);
  // remove(names), then the folder itself if this RunFolder created it.
  void discard(const std::vector<std::string> &names);

 private:
  std::filesystem::path dir_;
  bool created_ = false;
};

// run.log: one timestamped line per message ("2024-05-01T10:00:00.123Z +1.250s message"), flushed per
// line, renamed from run.log.part by commit(). `echo` (may be empty) also receives each message.
class RunLog {
 public:
  // `earlier` (e.g. the log of the run this one resumes) is written first, as it is.
  RunLog(std::filesystem::path path, std::function<void(const std::string &)> echo,
         const std::string &earlier = "");
  ~RunLog();
  void write(const std::string &message);
  void commit();

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::function<void(const std::string &)> echo_;
  double start_;
  bool committed_ = false;
};

// ---- History columns, declared once --------------------------------------------------------------

template <class Sample>
struct HistoryColumn {
  const char *name;
  const char *units;  // "1" for dimensionless
  double (*get)(const Sample &);
  ColumnType type = ColumnType::Double;  // counts and indices may be stored as integers
};
const std::vector<HistoryColumn<dem::HistorySample>> &dem_history_columns();
const std::vector<HistoryColumn<fem::HistorySample>> &fem_history_columns();
const std::vector<HistoryColumn<dem::Crack>> &crack_columns();

template <class Sample>
std::vector<Column> table_columns(const std::vector<HistoryColumn<Sample>> &cols) {
  std::vector<Column> out;
  for (const auto &c : cols) out.push_back({c.name, c.units, c.type});
  return out;
}
template <class Sample>
std::vector<double> table_row(const std::vector<HistoryColumn<Sample>> &cols, const Sample &s) {
  std::vector<double> row;
  row.reserve(cols.size());
  for (const auto &c : cols) row.push_back(c.get(s));
  return row;
}

// ---- summary.json --------------------------------------------------------------------------------

struct RunSummary {
  std::string case_name;
  std::string engine;
  std::string status;  // overall: completed, failed, stable, time_limit, stopped, error
  std::string error;   // set when status is "error"
  double wall_time = 0;
  std::optional<dem::Result> dem;
  double dem_time_to_failure = -1;  // s of creep time, -1 if the specimen did not fail in creep
  std::int64_t dem_samples = 0, dem_cracks = 0, dem_snapshots = 0;
  std::optional<fem::Result> fem;
  std::int64_t fem_samples = 0;
  // Per-stage summaries of each engine's history (analysis/stages.h): summary.json's `stages` (DEM) and
  // `fem_stages` lists, with the same keys.
  std::vector<analysis::StageSummary> dem_stages, fem_stages;
  // The specimen store, when the run used one: the stored file and whether the specimen came from it.
  std::string specimen_file;
  bool specimen_reused = false;
};
std::string summary_json(const RunSummary &s);

// A run folder's history table (histories.h5, group "dem" or "fem") as the analysis layer reads it. DEM:
// time = creep time, damage = broken-bond fraction (cracks / `bonds`); FEM: time, damage = mean damage.
// Throws UsageError naming the file and the column it lacks, Hdf5Error if it cannot be read.
analysis::History read_run_history(const std::filesystem::path &dir, const std::string &engine, int bonds);
const char *fem_status_name(fem::RunStatus s);  // protocol::to_string: "completed", "failed", ...

}  // namespace rockcreep::coupling
