// What the history of one stage says about creep, as pure functions of its samples. The same code serves
// the DEM (creep time), the FEM (time) and lab curves, so that rates and times compare like with like.
//
// Times are from the stage's start and must not decrease; where several samples share one time (a DEM
// equilibration, which takes no creep time) the last of them counts. T is the stage's duration: t_f for a
// hold that failed, the time of its last sample otherwise.
//
// Creep rates (creep_rates):
//   - the rate at sample i is the least-squares slope of strain against time over the samples within
//     +- window_fraction x T of t_i, widened where needed to take in the samples either side of i (so on
//     sparse samples it is a central difference, on dense noisy ones a local fit);
//   - the minimum rate is the smallest of these with t_i in [0.1 T, 0.9 T] (the first 10% is primary
//     creep, the last 10% the run-away), and time_of_min_axial says where it is;
//   - the secondary (steady-stage) rate is the slope of one straight-line fit over [T/3, 2T/3]; with fewer
//     than two samples there, the slope between the strains interpolated linearly at T/3 and 2T/3.
//   Axial rates are of the axial strain (shortening positive); lateral rates are dilation rates,
//   -d(lateral strain)/dt, positive for a specimen that dilates (lateral strain is negative when it does).
//
// Growth vs t/t_f (growth_at_fractions): for f = 0, 1/n, ..., 1 the change of a quantity (cracks, damage)
// since the stage's first sample, as of its last sample at time <= f t_f; the point f = 1 takes the last
// sample whatever its time (a DEM collapse happens at t_f: creep time stands still while the specimen
// loses equilibrium).
//
// The volumetric turning point (volumetric_turning_point): the sample of largest volumetric strain
// (compaction positive), where the specimen turns from compaction to dilatancy.
#pragma once

#include <cstddef>
#include <vector>

namespace rockcreep::analysis {

struct CreepRates {
  double min_axial = 0, secondary_axial = 0;      // 1/s
  double min_lateral = 0, secondary_lateral = 0;  // 1/s, dilation positive
  double time_of_min_axial = -1;                  // s from the stage's start; -1 if there is no minimum
  int samples = 0;                                // distinct times used
};

CreepRates creep_rates(const std::vector<double> &t, const std::vector<double> &axial,
                       const std::vector<double> &lateral, double window_fraction = 0.05);

// T as above: t_f when the stage failed (t_f > 0), otherwise the last time.
CreepRates creep_rates(const std::vector<double> &t, const std::vector<double> &axial,
                       const std::vector<double> &lateral, double t_f, double window_fraction);

// The rate of y at every sample (the local fits above), for figures and the minimum-rate search.
std::vector<double> local_rates(const std::vector<double> &t, const std::vector<double> &y, double T,
                                double window_fraction = 0.05);

struct GrowthPoint {
  double fraction = 0;  // t / t_f
  double value = 0;     // change since the stage's first sample
};
std::vector<GrowthPoint> growth_at_fractions(const std::vector<double> &t, const std::vector<double> &y,
                                             double t_f, int n = 20);

struct TurningPoint {
  // found: the largest volumetric strain lies before the last sample and the strain falls from it by more
  // than `tolerance`; a stage that compacts to its end has none.
  bool found = false;
  double time = 0;               // s from the stage's start
  double volumetric_strain = 0;  // at the turning point
  double dilation_after = 0;     // fall of the volumetric strain from there to the stage's end
};
TurningPoint volumetric_turning_point(const std::vector<double> &t, const std::vector<double> &volumetric,
                                      double tolerance = 1e-6);

}  // namespace rockcreep::analysis
