// The bonded-particle engine: balls, interactions (contacts and parallel bonds), walls, time stepping.
//
// Pipeline of one mechanical step (STYLE.md 7), velocity Verlet in kick-drift-kick form:
//   1. half kick   v += dt/2 (F - alpha|F|sign v)/m,  w += dt/2 (T - alpha|T|sign w)/I   (Cundall damping)
//   2. drift       x += dt v;  walls move with their (servo) velocities
//   3. neighbours  rebuild the Verlet list when a ball has moved more than half the skin
//   4. forces      per interaction (parallel, in blocks of SIMD lanes: dem/interaction_lanes.h; each writes
//                  only its own slots), then per ball (parallel,
//                  each ball sums its own interactions in a fixed order) + ball-wall contacts
//   5. half kick   as 1, with the new forces
// Every reduction runs in a fixed order, so results are identical on any number of threads (tested).
// Spheres need no orientation: bonds integrate relative rotation increments w dt (seed Eq. 1).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "dem/config.h"
#include "dem/contact_law.h"
#include "dem/records.h"
#include "dem/thread_governor.h"
#include "dem/vec3.h"

namespace rockcreep::dem {

// Hot per-ball data, one array per quantity (struct of arrays). Index = ball slot in the engine.
struct Balls {
  std::vector<Vec3> x;           // m, centre, global frame (specimen axis z)
  std::vector<Vec3> v;           // m/s
  std::vector<Vec3> w;           // rad/s, angular velocity
  std::vector<Vec3> force;       // N, net contact + wall force of the last force evaluation (undamped)
  std::vector<Vec3> torque;      // N m
  std::vector<double> radius;    // m
  std::vector<double> mass;      // kg, including density scaling
  std::vector<double> inertia;   // kg m^2 (2/5 m r^2), including density scaling
  std::vector<std::int32_t> id;  // stable identity (index in the generated packing)
  std::size_t size() const { return x.size(); }
};

// Interactions between ball pairs i < j within the Verlet cutoff, sorted by (i, j). State persists across
// neighbour-list rebuilds; bonded pairs are kept whatever their distance.
struct Interactions {
  std::vector<std::int32_t> i, j;
  std::vector<Vec3> shear_force;         // N, linear contact shear force on j
  std::vector<double> normal_force;      // N, linear contact normal force (compression +), last step
  std::vector<std::uint8_t> bonded;      // 1 while a parallel bond is intact
  std::vector<BondState> bond;           // valid where bonded
  std::vector<Vec3> force;               // N, total force on j (linear + bond), last step
  std::vector<Vec3> torque_i, torque_j;  // N m, total torque on i and on j, last step
  std::size_t size() const { return i.size(); }
};

// A planar platen normal to z. Bottom pushes along +z, top along -z.
struct Platen {
  bool active = true;
  double z = 0;         // m, position of the face
  double velocity = 0;  // m/s along +z
  // Measured in the last force evaluation:
  double force = 0;      // N, compressive normal force the balls exert on it (>= 0)
  double stiffness = 0;  // N/m, summed normal stiffness of its contacts
  int contacts = 0;
};

// The lateral confining wall: a cylinder of radius `radius` about the z axis, balls inside.
struct LateralWall {
  bool active = true;
  double radius = 0;     // m
  double velocity = 0;   // m/s, dR/dt (positive = opening)
  double force = 0;      // N, total outward radial force of the balls on it (>= 0)
  double stiffness = 0;  // N/m
  int contacts = 0;
};

// Servo on a wall to a target stress (PFC's form): closing speed u = G (F_target - F), G = gain/(Kc dt),
// Kc the wall's summed contact stiffness, |u| <= max_velocity. "Closing" means moving towards the specimen
// (positive u pushes harder). With no contact the wall closes at max_velocity/10.
struct Servo {
  bool enabled = false;
  double target_stress = 0;  // Pa, compression positive
};

struct Walls {
  Platen bottom, top;
  LateralWall lateral;
  Servo bottom_servo, top_servo, lateral_servo;
};

class Engine {
 public:
  Engine(const Material &material, const Solver &solver);

  // --- set-up ---
  void add_ball(const Vec3 &x, double radius, std::int32_t id);
  void set_radius(std::size_t b, double radius);  // also rescales mass and inertia
  void scale_radii(double factor);
  void remove_balls(const std::vector<std::uint8_t> &remove);  // drops interactions of removed balls
  void sort_spatially();  // reorders balls along cells for memory locality (once, before bonding)
  // Stores the balls, and the interaction list with them, in cell order for memory locality but keeps
  // the arithmetic of the order the balls have now, their logical order: each pair keeps its orientation
  // (i before j in that order), each ball's forces are summed over its pairs in their logical order, and
  // so are the sums over balls (wall reactions, unbalanced ratio, energies) and over interactions
  // (interaction_at), so every result is bit for bit what it would have been without. For long unbonded
  // cycling of a packing stored in random order (genesis). restore_order() stores the balls in their
  // logical order again; sort_spatially() does that first, install_bonds and checkpoints require it.
  void reorder_for_locality();
  void restore_order();
  bool reordered() const { return !logical_.empty(); }
  // The interaction at position q of the logical order (q itself unless reordered): a sum over the
  // interactions taken in this order is the same whatever the storage order.
  std::size_t interaction_at(std::size_t q) const { return inter_order_.empty() ? q : inter_order_[q]; }
  // Bonds every pair with surface gap <= gap (m), each with strengths drawn from the material's
  // distributions (Material::bond_tensile_strength and its sd, ...) with `strength_seed`. Returns the
  // number of bonds installed.
  int install_bonds(double gap, std::uint64_t strength_seed = 1);
  void set_timestep(double dt) { dt_ = dt; }
  double critical_timestep() const;  // estimate from masses and stiffnesses (no safety factor)
  double choose_timestep();          // safety x critical (or the fixed one); sets and returns it
  void set_density_scale(double s);
  // Quasi-static relaxation (creep holds): gives every ball `fraction` (in (0, 1]) times the mass and
  // rotational inertia at which its own stability limit (Gershgorin's, as critical_timestep()) equals the
  // present time step over the safety factor, where that is lighter than its true mass, so that every
  // ball relaxes at the rate of the stiffest one instead of at its own. Equilibrium states do not depend
  // on the masses; the dynamics in between are fictitious. With fraction f the step is safety / sqrt(f)
  // times each ball's own estimate sqrt(m / kt). The leapfrog step is stable while dt^2 times the largest
  // eigenvalue of M^-1 K stays below 4; Gershgorin's bound on the translational rows (a ball's own
  // stiffness plus its neighbours', 2 kt / m) keeps it for f >= safety^2 / 2 (0.32 at the default 0.8).
  // A contact's shear couples the balls' rotations to that: two balls that touch nothing else, sticking,
  // need f >= safety^2 / 2 x (1 + ks / (kn + ks)) (a bond's bending stiffness relaxes it); balls in a
  // packing have many neighbours and stay stable far below (tests/dem/test_engine.cc, README "Creep").
  // reset_masses() gives back the true masses (from the radii and the density scale).
  void equalise_masses(double fraction = 1.0);
  void reset_masses();
  // Multiplies Solver::servo_max_velocity, the cap on every servo wall's speed (1 unless set). The cap binds
  // only where a wall's force is far from its target, as in a specimen's collapse. run_hold sets it for
  // the hold of a scheme with CreepScheme::servo_speedup and gives back the previous value at its end; it
  // is not part of a checkpoint (a hold continued from one sets it again).
  void set_servo_speedup(double factor) { servo_speedup_ = factor; }
  double servo_speedup() const { return servo_speedup_; }
  void set_friction(double ball, double platen, double lateral_wall);
  // Takes from `m` the material's fields that the mechanics do not read (the PSC parameters and the
  // reference UCS): a stored specimen (dem/checkpoint.h) serves runs that differ only in them.
  void set_creep_parameters(const Material &m);
  // n > 0: every parallel loop runs on n threads. 0: automatic, up to all cores (OpenMP default) with at
  // most one thread per kBallsPerThread balls, since a small specimen's step is over before the threads
  // meet, and within that the team the step times show to be fastest on this machine now (a
  // ThreadGovernor: fewer threads where other work holds cores). Results are identical on any thread count.
  void set_threads(int n);
  int threads() const { return threads_; }
  int threads_for(std::size_t balls) const;  // the team of a parallel loop over a specimen of that size
  const ThreadGovernor &governor() const { return governor_; }
  static constexpr std::size_t kBallsPerThread = 250;

  // --- stepping ---
  void step();
  void cycle(std::int64_t n);
  // Evaluates forces at the current positions without advancing the incremental (shear, bond) springs;
  // also refreshes the wall measurements. step() advances them by the motion of the step.
  void compute_forces();
  // Cycles until unbalanced_ratio() <= ratio (checked every `chunk` steps after `first` steps).
  // Returns false if max_steps pass first, or (max_new_cracks >= 0) once more than max_new_cracks bonds
  // have broken since its start, checked where the ratio is.
  bool equilibrate(double ratio, std::int64_t max_steps, std::int64_t chunk = 500, std::int64_t first = 10,
                   std::int64_t max_new_cracks = -1);
  void apply_servos();  // sets wall velocities from the servo targets

  // --- measurements ---
  double unbalanced_ratio() const;  // max or mean form, as Solver::average_ratio says
  double kinetic_energy() const;
  double strain_energy() const;
  int contact_count() const;  // ball-ball pairs in contact or bonded
  std::vector<int> contacts_per_ball(bool include_walls) const;
  int bond_count() const;

  // --- access ---
  Balls &balls() { return balls_; }
  const Balls &balls() const { return balls_; }
  const Interactions &interactions() const { return inter_; }
  Interactions &interactions() { return inter_; }
  Walls &walls() { return walls_; }
  const Walls &walls() const { return walls_; }
  const Material &material() const { return mat_; }
  double timestep() const { return dt_; }
  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  double max_radius() const;

  // Breaks intact bond k now (PSC, or a user's choice) and records the crack. The frictional contact stays.
  void break_bond(std::size_t k, BondBreak mode);
  std::int64_t crack_count() const { return cracks_; }  // bonds broken so far (any cause)

  // Constant external forces (N) on chosen balls, added in every force evaluation (e.g. a pulled pair).
  std::vector<std::pair<std::int32_t, Vec3>> external_forces;

  // Called once per broken bond, in interaction order, after the force evaluation that broke it.
  std::function<void(const Crack &)> on_crack;
  double creep_time = 0;   // stamped on crack records
  double platen_area = 0;  // m^2, section the platen servos convert stress to force with
  int stage = 0;           // stamped on crack records

  // Single-bond helpers for tests and PSC: parameters of the bond between balls a and b.
  BondParams bond_params() const;
  LinearContactParams ball_contact_params(double ra, double rb) const;
  LinearContactParams wall_contact_params(double r, double friction) const;

 private:
  // dem/checkpoint.cc saves and restores every member below that a trajectory depends on (bit-identical
  // continuation); a new member of that kind must be added there too (test_dem's Checkpoint tests).
  friend struct EngineStateCodec;
  void rebuild_neighbours();
  void build_ball_index();
  void record_crack(std::size_t k, BondBreak mode, const BondState &state);
  // Increments use relative velocity x increment_dt; kick: then the closing half kick of a step.
  void evaluate_forces(double increment_dt, bool kick);
  void interaction_forces(double increment_dt);
  void ball_forces(double increment_dt, bool kick);  // kick: each ball's half kick once its force is summed
  void half_kick();
  void kick_and_drift();
  int size_cap(std::size_t balls) const;  // automatic threads: the most a specimen of that size gets
  // Per ball: translational and rotational stiffness of everything touching or bonded to it, walls
  // counted twice (critical_timestep's bound).
  void ball_stiffness(std::vector<double> &kt, std::vector<double> &kr) const;

  Material mat_;
  Solver solver_;
  BondParams bond_;
  Balls balls_;
  Interactions inter_;
  Walls walls_;
  double dt_ = 0;
  double time_ = 0;
  std::int64_t steps_ = 0;
  double density_scale_ = 1.0;
  double servo_speedup_ = 1.0;  // not checkpointed: run_hold sets it (set_servo_speedup)
  double skin_ = 0;
  bool need_rebuild_ = true;
  std::vector<Vec3> x_at_build_;
  // reorder_for_locality: logical_[b] is the logical position of stored ball b, stored_at_[p] the ball
  // stored at logical position p; both empty when the two orders are the same.
  std::vector<std::int32_t> logical_, stored_at_;
  std::vector<std::int32_t> inter_order_;  // interaction_at; empty unless reordered
  void build_interaction_order();
  std::size_t logical_position(std::size_t b) const { return logical_.empty() ? b : logical_[b]; }
  std::size_t stored_at(std::size_t p) const { return stored_at_.empty() ? p : stored_at_[p]; }
  // Stores old ball order[b] at b (every per-ball array, the interactions' ball indices, the build
  // positions) and takes `logical` (empty: storage order) as the new logical order.
  void permute_balls(const std::vector<std::size_t> &order, std::vector<std::int32_t> logical);
  // The balls' stored indices in the order of the cells (2 Rmax wide, x fastest, then y, z) they lie in.
  std::vector<std::size_t> cell_order() const;
  double radius_growth_ = 0;  // largest radius increase since the last neighbour build
  bool forces_valid_ = false;
  // Per-ball incident interactions: offsets (size n+1) and entries 2k+side (side 1: ball is j).
  std::vector<std::int32_t> ball_offset_, ball_entries_;
  // Prefix sums of the estimated cost of interaction_forces' blocks (size blocks + 1; build_ball_index),
  // a block with no pair touching or bonded costing kInactiveBlockCost of one with such a pair.
  std::vector<double> block_cost_;
  static constexpr double kInactiveBlockCost = 0.2;
  std::pair<std::size_t, std::size_t> block_share(int t, int team, std::size_t blocks) const;
  // Per-ball ball-wall state: shear force on the ball from bottom, top, lateral wall.
  std::array<std::vector<Vec3>, 3> wall_shear_;
  std::array<std::vector<double>, 3> wall_normal_, wall_kn_;
  // Scratch of ball_forces while reordered: bit w set where wall w touches the ball (wall_kn_[w] > 0).
  std::vector<std::uint8_t> wall_touch_;
  struct PendingBreak {
    std::int32_t k;
    BondBreak mode;
    BondState state;
  };
  std::vector<PendingBreak> breaks_;
  std::vector<std::vector<PendingBreak>> local_breaks_;  // per thread, reused
  int threads_ = 1;
  bool auto_threads_ = false;
  // Automatic threads: the governor's team for the step being run (0 before the first step).
  ThreadGovernor governor_;
  int governed_team_ = 0;
  std::int64_t cracks_ = 0;
};

}  // namespace rockcreep::dem
