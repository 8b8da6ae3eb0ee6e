// DEM snapshots for ParaView: snapshots.h5 holds one group per snapshot (balls, bonds, cracks);
// snapshots.xmf is an XDMF temporal collection over them. Each time step is a spatial collection of
//   balls  - Polyvertex over the ball centres, attributes radius (m) and velocity (m/s)
//   bonds  - Polyline pairs (2 nodes each) over the same centres, attribute bond_radius (m)
//   cracks - Polyvertex over crack positions, attributes normal, mode (0 tensile, 1 shear), time (s)
// Grids with no elements (no bonds left, no cracks yet) are left out of that time step.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "coupling/hdf5_table.h"
#include "dem/records.h"

namespace rockcreep::coupling {

class SnapshotWriter {
 public:
  // Writes into part_path(h5_path) until commit().
  explicit SnapshotWriter(std::filesystem::path h5_path);
  void write(const dem::Snapshot &s);
  std::size_t count() const { return entries_.size(); }
  // Closes and renames the HDF5 file, then writes `xmf_path` (atomically) referencing it.
  void commit(const std::filesystem::path &xmf_path);
  // Closes without renaming.
  void close() { file_.close(); }

  struct Entry {
    std::string group;
    double time;
    int stage;
    std::size_t balls, bonds, cracks;
  };
  // The XDMF document for `entries` stored in the HDF5 file named `h5_name` (relative to the .xmf).
  static std::string xdmf(const std::string &h5_name, const std::vector<Entry> &entries);

 private:
  Hdf5StreamFile file_;
  std::vector<Entry> entries_;
};

}  // namespace rockcreep::coupling
