// What the DEM reports: history samples, microcracks, snapshots and the run's headline numbers.
// Rock-mechanics signs in everything here: compression and shortening positive, dilation negative.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/vec3.h"
#include "protocol/stage.h"

namespace rockcreep::dem {

enum class CrackMode : int { Tensile = 0, Shear = 1 };

// One broken parallel bond.
struct Crack {
  double time = 0;        // s, mechanical time
  double creep_time = 0;  // s, creep time (0 outside creep stages)
  Vec3 position;          // m, contact point
  Vec3 normal;            // unit contact normal (ball i -> ball j)
  CrackMode mode = CrackMode::Tensile;
  double bond_radius = 0;  // m, Rbar at failure
  int stage = 0;           // index into the protocol
  int ball_i = 0, ball_j = 0;
};

// One row of the history table.
struct HistorySample {
  std::int64_t step = 0;
  double time = 0;        // s, mechanical
  double creep_time = 0;  // s
  int stage = 0;
  double axial_stress = 0;       // Pa, mean platen force / initial section, compression positive
  double confining_stress = 0;   // Pa, lateral wall force / its area (0 unconfined)
  double axial_strain = 0;       // -, shortening positive, from platen displacement
  double lateral_strain = 0;     // -, from the confining wall or the mid-height surface balls
  double volumetric_strain = 0;  // axial + 2 lateral
  std::int64_t cracks_tensile = 0, cracks_shear = 0;
  double unbalanced_ratio = 0;  // unbalanced-force ratio (the configured form)
  double kinetic_energy = 0;    // J
  double strain_energy = 0;     // J, contacts + bonds
};

// A copy of the particle state for visualisation.
struct Snapshot {
  double time = 0;
  int stage = 0;
  std::vector<Vec3> centers, velocities;
  std::vector<double> radii;
  std::vector<std::array<int, 2>> bonds;  // intact bonds
  std::vector<double> bond_radii;
  std::vector<Crack> cracks;  // all cracks so far
};

using protocol::RunStatus;  // protocol/stage.h

// Cracks formed in a hold stage that failed, counted from the stage's start, at creep time t = f t_f.
struct CrackGrowthPoint {
  double fraction = 0;  // t / t_f
  std::int64_t tensile = 0, shear = 0;
};

struct Checkpoint;      // dem/checkpoint.h
struct BondedSpecimen;  // dem/checkpoint.h

struct Result {
  RunStatus status = RunStatus::Completed;
  // Specimen
  int balls = 0;
  int bonds_installed = 0;
  int floaters_grown = 0;        // floaters grown to contact in genesis (dem/genesis.h)
  int floaters_removed = 0;      // floaters removed in genesis
  double floater_growth = 1;     // mean final / original radius of the grown floaters
  double porosity = 0;           // whole specimen: 1 - ball volume / cylinder volume
  double porosity_interior = 0;  // interior cylinder, 2 Rmax in from the lateral surface and both ends
  double coordination = 0;       // 2 x ball-ball contacts (overlapping pairs) / balls, at bonding
  double bond_coordination = 0;  // 2 x bonds installed / balls
  double timestep = 0;           // s
  // Compression
  double peak_axial_stress = 0;  // Pa (UCS for an unconfined test)
  double axial_strain_at_peak = 0;
  double confining_stress = 0;  // Pa at the peak
  double youngs_modulus = 0;    // Pa, tangent at 50% of peak
  double poisson_ratio = 0;     // -, at 50% of peak
  // Creep (hold stages)
  double time_to_failure = -1;   // s of creep time in the hold stage that failed; -1 if none failed
  std::int64_t creep_steps = 0;  // creep (corrosion) steps over all hold stages
  std::int64_t creep_mechanical_steps = 0;  // mechanical steps spent in hold stages
  // Strain rates of the last hold stage (dem/creep_rates.h), 1/s; lateral of |lateral strain|
  double min_axial_strain_rate = 0, secondary_axial_strain_rate = 0;
  double min_lateral_strain_rate = 0, secondary_lateral_strain_rate = 0;
  // Crack growth of the hold that failed vs t/t_f = 0, 0.05, ..., 1 (dem/creep_rates.h); empty if none
  // failed. The point at 1 includes the collapse (the equilibration that did not converge).
  std::vector<CrackGrowthPoint> crack_growth;
  // Cracks of that hold (crack records of its stage) by when they formed: from the hold's start up to t_f,
  // i.e. before the equilibration that did not converge (corrosion breaks of the last creep step
  // included), and during that equilibration (the collapse). before + collapse = the hold's cracks, per mode.
  std::int64_t creep_cracks_before_collapse = 0;  // tensile + shear before the collapse
  std::int64_t creep_cracks_tensile_before_collapse = 0, creep_cracks_shear_before_collapse = 0;
  std::int64_t collapse_cracks_tensile = 0, collapse_cracks_shear = 0;
  // Cracks
  std::int64_t cracks_tensile = 0, cracks_shear = 0;
  // Cost
  std::int64_t steps = 0;
  double mechanical_time = 0;  // s
  double wall_time = 0;        // s
};

using protocol::to_string;  // RunStatus, StageKind
const char *to_string(CrackMode m);

// Callbacks through which a run reports. Default implementations ignore everything.
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_sample(const HistorySample &) {}
  virtual void on_crack(const Crack &) {}
  virtual void on_snapshot(const Snapshot &) {}
  virtual void on_message(const std::string &) {}  // log lines (progress, genesis report, density scaling)
  virtual bool stop_requested() { return false; }  // polled; true ends the run with RunStatus::Stopped
  // The run's state at a resumable point (dem/checkpoint.h says when); write_checkpoint() saves it and
  // dem::resume() continues from it.
  virtual void on_checkpoint(const Checkpoint &) {}
  // The specimen store (dem/checkpoint.h, BondedSpecimen). A fresh run asks find_specimen once, with its
  // specimen_fingerprint(), before genesis: a specimen put in `out` (true returned) replaces genesis,
  // bonding and the relaxation. A run that built its own specimen hands it to on_specimen.
  virtual bool find_specimen(std::uint64_t key, BondedSpecimen &out);
  virtual void on_specimen(const BondedSpecimen &) {}
};

}  // namespace rockcreep::dem
