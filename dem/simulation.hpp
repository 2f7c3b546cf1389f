#pragma once
// The DEM engine of the seed paper's confined shear cell: state, contact forces, walls, lid and
// velocity Verlet, behind one class. The run-loop driver (app/cmd_dem.cpp) builds it from the
// case, settles it, advances it in chunks and reads Frames from it.
//
//   Simulation sim(parse_scene_config(doc.block("dem")), doc.seed());
//   sim.settle();                              // gravity + load, bottom at rest, no sorting
//   while (sim.shear_displacement() < dx_end) sim.step(1000);
//   Frame f; sim.fill_frame(f, /*with_contacts=*/true);
//
// Choices the paper leaves open, made here:
// - The lid's mass equals the flowing mass, so under its load alone it falls exactly like a
//   grain (a = -g): it follows the bed down while settling instead of slamming into it, and the
//   same mass-proportional settling damping acts on it.
// - Settling damping is a = -c v for every body (mass-proportional force), so large and small
//   grains fall alike and a mixed fill is not pre-sorted.
// - Instability: an overlap above /dem/stability/overlap_abort (25 % of the smaller diameter by
//   default) or a non-finite position/velocity throws RunError naming the step, the particle ids
//   and suggesting a smaller dt_fraction. Smaller overlaps are only watched (OverlapWatch): the
//   largest per step, kept over an output interval and over the run, and the steps above
//   /dem/stability/overlap_warning. Why not abort on growth over consecutive steps: a slow
//   squeeze (the lid settling, a force chain loading up) grows an overlap monotonically over
//   thousands of steps and is not unstable; an unstable integration passes the abort level or
//   turns non-finite within a few collision times anyway.
#include "dem/contact_registry.hpp"
#include "dem/frame.hpp"
#include "dem/neighbour_list.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/particle_state.hpp"
#include "dem/scene_config.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace granseg {
class H5File;
}

namespace granseg::dem {

enum class Phase { settling, shearing };

// Forces on the boundaries at the last force evaluation (on the boundary, from the grains).
struct WallForces {
  Vec3 bottom;               // sum over bottom lattice spheres
  double top_z = 0.0;        // sum over lid spheres, z
  double side_low_y = 0.0;   // wall y = 0
  double side_high_y = 0.0;  // wall y = W
};

struct SettleReport {
  double time = 0.0;
  std::int64_t steps = 0;
  double max_speed = 0.0;
  bool converged = false;
  bool interrupted = false;  // stopped through `stop` before the bed came to rest (not sheared)
};

// The largest overlap (of the smaller diameter; a side wall counts a grain's diameter) over the
// steps since the watch was last reset, read from the force pass's own overlap watch: one
// comparison per step on one thread, no pass of its own.
struct OverlapWatch {
  double largest = 0.0;
  std::int64_t step = -1;             // where it was seen (-1: no step yet)
  std::int64_t id_i = -1, id_j = -1;  // particle ids; id_j = -1 for a side wall
  std::int64_t steps = 0;             // steps watched
  std::int64_t steps_above_warning = 0;
};

// The touching contacts at the current positions (grain-grain, grain-wall sphere, grain-side
// wall) with their overlap ratios: computed on demand at output steps, one serial list pass.
struct OverlapCensus {
  std::int64_t contacts = 0;
  double largest = 0.0;
  double mean = 0.0;  // over touching contacts (0 without any)
  std::int64_t above_1pct = 0, above_2pct = 0, above_5pct = 0;
};

// A grain for isolated scenes (collision and conservation tests).
struct Grain {
  Species species = Species::small;
  double radius = 0.5;
  Vec3 position, velocity, omega;
};

class Simulation {
 public:
  // Builds the scene: wall lattices, non-overlapping fill in the chosen start pattern, lid above.
  Simulation(SceneConfig config, std::uint64_t seed);

  // A scene of the given grains only: no wall lattices, no lid, x still periodic; side walls
  // and gravity as config.side_walls / config.gravity say. Starts in the shearing phase.
  static Simulation from_grains(SceneConfig config, const std::vector<Grain>& grains);

  // Settles under gravity and load with the bottom at rest; then switches to shearing, with
  // time and step reset to 0 (shear starts at t = 0). Throws RunError if unstable.
  // `stop`, when given, is polled between checks: a set flag ends settling early (interrupted).
  SettleReport settle(const std::atomic<bool>* stop = nullptr);
  // Switches to shearing without settling (tests of a prepared state).
  void start_shearing();

  // Advances n velocity-Verlet steps.
  void step(std::int64_t n);
  // Advances to the first step at or after time t / shear displacement dx = U t.
  void advance_to_time(double t);
  void advance_to_shear(double dx);
  // The run length of the config as an end time of the shearing phase.
  double run_end_time() const;

  const SceneConfig& config() const { return config_; }
  const ContactConstants& constants() const { return constants_; }
  const ContactModel& model() const { return model_; }
  const ParticleState& state() const { return state_; }
  const LidState& lid() const { return lid_; }
  const WallForces& wall_forces() const { return wall_forces_; }
  const NeighbourList& neighbours() const { return list_; }
  Phase phase() const { return phase_; }
  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  double dt() const { return constants_.dt; }
  double shear_displacement() const { return phase_ == Phase::shearing ? config_.walls.velocity * time_ : 0.0; }
  double bottom_velocity() const { return phase_ == Phase::shearing ? config_.walls.velocity : 0.0; }
  double max_overlap_ratio() const { return max_overlap_ratio_; }  // at the last evaluation
  // Over the steps since reset_interval_watch() (the run loop resets it at every scalar
  // record), and over the whole shearing phase (reset when shearing starts). Both are part of
  // the checkpoint, so a resumed run reports what the uninterrupted one does.
  const OverlapWatch& interval_watch() const { return interval_watch_; }
  const OverlapWatch& run_watch() const { return run_watch_; }
  void reset_interval_watch() { interval_watch_ = OverlapWatch{}; }
  OverlapCensus overlap_census() const;
  int threads() const { return threads_; }
  std::int64_t particle_steps() const { return particle_steps_; }  // spheres x steps, walls included
  CellGeometry geometry() const;

  // Copies the state into `frame` (x wrapped into [0, L)), grains and wall spheres, sorted by id.
  // With `with_contacts`, every touching pair with its force on i and branch vector i->j, and
  // every grain touching a flat side wall (j = side_wall_y0 / side_wall_yW, frame.hpp).
  void fill_frame(Frame& frame, bool with_contacts) const;

  // Full state to HDF5 (written through AtomicOutput, stamped with `resolved_case`). `extra`,
  // when given, writes the caller's own state into the same file before it is committed (the
  // run loop's, dem/checkpoint.hpp), so a checkpoint is never found without it.
  void save_checkpoint(const std::string& path, const nlohmann::json& resolved_case,
                       const std::function<void(H5File&)>& extra = {}) const;
  // A simulation continuing bit-identically from a checkpoint; `config` must describe the same
  // scene (particle counts are checked), its `threads` must match for bit-identity.
  static Simulation resume(const std::string& path, SceneConfig config);

 private:
  Simulation(SceneConfig config, std::uint64_t seed, bool build_scene);
  // Forces and torques at the current positions; with `kick`, also the second half-kick of the
  // grains (fused into the reduction, saving a pass over the particles). Runs its own team.
  void compute_forces(bool kick = false);
  // The passes of a force evaluation (contact_forces.cpp), for use inside one parallel region:
  // pair_pass and reduce_pass by every thread t (a barrier between), then finish_forces by one.
  void prepare_thread_buffers();
  void pair_pass(int t);
  // With `next_first_half`, also the next step's first half-kick and drift of the grains
  // (what first_half_grains does), while their data is in cache.
  void reduce_pass(int t, bool kick, bool next_first_half);
  void finish_forces();
  void sum_lid_force();
  template <bool friction>
  void pair_pass_with(int t);
  template <bool friction>
  void reduce_pass_with(int t, bool kick, bool next_first_half);
  // The grains thread t reduces and integrates (list_.reduce_begin): the owners of its share of
  // the pair list (list_.thread_begin) shifted into the band the previous share reaches, where
  // a reduction costs more (NeighbourList::finish_partition).
  std::pair<std::size_t, std::size_t> reduce_share(int t) const;
  // Velocity Verlet around the force passes: first half-kick and drift of thread t's grains,
  // of the bottom wall (thread 0) and of the lid (the last thread); after the forces the lid's
  // second half-kick (integrate_second_half) and the clocks (finish_step).
  void first_half_grains(int t);
  void first_half_bottom();
  void first_half_top();
  // Velocity Verlet's first half for one grain: half-kick with the last force and torque, then
  // the drift. Returns the squared distance from `ref` (its position at the last list build),
  // 0 without one. Shared by first_half_grains and the fold into reduce_pass.
  static double half_kick_and_drift(Vec3& x, Vec3& v, Vec3& w, Vec3 f, Vec3 tq, double half_inv_m, double half_inv_i,
                                    double dt, const Vec3* ref) {
    v += half_inv_m * f;
    x += dt * v;
    w += half_inv_i * tq;
    return ref ? norm2(x - *ref) : 0.0;
  }
  void integrate_second_half();
  void finish_step();
  void watch_overlap(OverlapWatch& watch) const;
  void rebuild_list();
  double largest_drift2() const;     // since the last list build, over grains and walls
  bool unstable_in_threads() const;  // from the per-thread watch, before finish_forces
  void check_stability() const;
  double lid_net_force() const;

  SceneConfig config_;
  ContactConstants constants_;
  ContactModel model_;
  ParticleState state_;
  LidState lid_;
  NeighbourList list_;
  WallForces wall_forces_;
  std::vector<Vec3> side_shear_;  // tangential history of each grain with the side walls [2 n]
  std::vector<std::vector<Vec3>> thread_force_, thread_torque_;
  std::vector<PairKernel> thread_kernel_;
  // Side-wall contacts of a chunk of grains, as a block for the vectorised law.
  static constexpr std::size_t side_wall_chunk = 128;
  struct SideWallScratch {
    ContactBlock block;
    std::vector<std::int32_t> grain;
    std::vector<int> side;  // 0: wall y = 0, 1: wall y = W
  };
  std::vector<SideWallScratch> thread_walls_;
  // The side-wall contacts of grains [begin, end) into `walls` (grains beyond the flowing ones
  // have none); a grain off both walls forgets its wall springs. Returns the contacts gathered.
  std::size_t gather_side_wall_contacts(std::size_t begin, std::size_t end, SideWallScratch& walls);
  // What one thread found in its share of reduce_pass, merged by finish_forces. One cache line a
  // thread, so the threads' writes at the end of the pass do not share a line.
  struct alignas(64) ThreadTally {
    double worst = 0.0;  // largest overlap ratio, between grains worst_i and worst_j
    std::int64_t worst_i = -1, worst_j = -1;
    double side_low = 0.0, side_high = 0.0;  // y forces on the side walls
    std::int64_t non_finite = -1;            // first grain with a non-finite state, or -1
    double drift2 = 0.0;                     // largest squared drift since the list was built
  };
  std::vector<ThreadTally> thread_tally_;
  std::vector<double> pair_worst_;
  std::vector<std::int64_t> pair_worst_i_, pair_worst_j_;
  std::mt19937_64 rng_;
  Phase phase_ = Phase::settling;
  double time_ = 0.0;
  std::int64_t step_ = 0;
  std::int64_t particle_steps_ = 0;
  std::int64_t rebuilds_since_sort_ = 0;
  int threads_ = 1;
  double max_overlap_ratio_ = 0.0;
  OverlapWatch interval_watch_, run_watch_;
  std::int64_t worst_i_ = -1, worst_j_ = -1;
  std::int64_t non_finite_ = -1;  // lowest grain index with a non-finite state at the last force pass
  // squared displacement of each wall since the last list build (written by different threads)
  double bottom_drift2_ = 0.0, top_drift2_ = 0.0;
  bool nonfinite_ = false;
  std::int64_t nonfinite_id_ = -1;
};

}  // namespace granseg::dem
