#pragma once
/// \file simulation.hpp
/// The simulation loop shared by every goal policy (thesis section 2.4).
///
/// Time advances in fixed physics steps (default 120 Hz). Each step:
///   1. robots whose sensing/update instant has come (own 10 Hz schedule, seeded random
///      phase per robot) are handed to the goal policy in order of (instant, id): first
///      GoalPolicy::sense(), then GoalPolicy::update() for each of them;
///   2. movement for every robot: preferred velocity toward its goal (Eq. 2.10), ORCA against
///      its nearest neighbours (Eq. 2.12-2.13), non-holonomic controls (Eq. 2.11);
///   3. physics: exact unicycle-arc integration, then disc-overlap resolution;
///   4. convergence bookkeeping (ConvergenceDetector).
/// Neighbour lists are Verlet lists: built with the chosen spatial index for radius
/// max(ORCA distance, policy sensing radius) + skin on the sensing schedule, and rebuilt early
/// when any robot has moved more than skin/2 since the last build, so every query is exact.
/// A run is a pure function of (initial configuration, parameters, policy, seed).
///
/// Determinism contract: the same bits for any number of threads (set_threads()) and any split
/// of the robots into chunks. The threaded passes read the current columns and write only
/// their own robots' next-step entries; what is gathered across robots (Verlet and movement
/// lists, contact candidates) is concatenated in chunk order, i.e. robot order; the policy's
/// instants, the overlap resolution and the convergence test stay sequential
/// (core/README.md, "Determinism contract").
///
/// Run events (run_event.hpp) act at the start of a step: injected faults
/// (SimulationParams::faults, faults.hpp: robots removed, stopped, joining at a time or at the
/// convergence that triggers them), a moving formation (SimulationParams::motion,
/// moving_formation.hpp: the formation replaced at the start of every step while it moves) and
/// a reorganisation (SimulationParams::reorganise, reorganise.hpp: replaced once, at a time or
/// at the first convergence) are made from the parameters; a caller adds its own through the
/// constructor. Their outputs are SimulationResult::events. With no event the loop takes
/// exactly the event-free path (the same bits; tests/experiments/faults_test.cpp and the
/// science golden records check it). Lost observations (faults.dropout_probability) are not an
/// event: they filter what neighbours_within() returns at every sensing instant.
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "swarmform/core/convergence.hpp"
#include "swarmform/core/drive.hpp"
#include "swarmform/core/faults.hpp"
#include "swarmform/core/formation.hpp"
#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/neighbours.hpp"
#include "swarmform/core/orca.hpp"
#include "swarmform/core/physics.hpp"
#include "swarmform/core/reorganise.hpp"
#include "swarmform/core/run_event.hpp"
#include "swarmform/core/swarm_state.hpp"

namespace swarmform {

/// Robot, movement and schedule parameters of one run (Table 2.1 defaults).
struct SimulationParams {
  double physics_rate_hz = 120.0;          ///< physics frames per second [1/s], [10, 10000]
  double update_period_s = 0.1;            ///< 1/f_update: period of the goal update [s], > 0
  double sensing_period_s = 0.1;           ///< 1/f_sensing: period of sensing [s], > 0
  double robot_radius_m = 0.3;             ///< r: half the 60 cm diameter [m], > 0
  double time_limit_s = 600.0;             ///< simulated time after which a run stops [s], > 0
  double orca_neighbour_distance_m = 3.0;  ///< ORCA considers neighbours within this [m], > 0
  int orca_max_neighbours = 10;            ///< ... and at most this many, nearest first, [1, 1000]
  double verlet_skin_m = 0.3;              ///< Verlet-list safety margin [m], > 0
  NeighbourBackend neighbour_backend = NeighbourBackend::Grid;  ///< spatial index
  /// The robots' schedule phases. Text: a seeded uniform phase per robot in [0, period) (the
  /// run-to-run noise). Engine (houskan/swarm `BeginPlay`: `SetTimer(0.1 s, first after
  /// 0.05 s)` for every robot of the map): one phase, half a period, for all; the robots then
  /// update at the same instants in id order, and the run seed changes nothing else.
  RuleChoice update_phase = RuleChoice::Text;
  /// What happens when a move would make two discs overlap. Text: every robot takes its full
  /// move, then overlapping pairs are pushed apart, half the overlap each (resolve_overlaps).
  /// Engine (houskan/swarm `URobotMovementComponent`: a swept move, then `SlideAlongSurface`):
  /// robots move one after the other in id order, each stops at its first contact and slides
  /// along it; the partner is not pushed (sweep_and_slide; the push stays as the safety net
  /// for overlaps that exist before a move).
  RuleChoice contact_response = RuleChoice::Text;
  OrcaParams orca;                ///< tau, v_max (time_step is set from physics_rate_hz)
  DriveParams drive;              ///< V, K, T, omega_max
  PhysicsParams physics;          ///< overlap resolution
  ConvergenceParams convergence;  ///< epsilon, hold time, failure labels
  FaultParams faults;             ///< injected faults (all off by default; faults.hpp)
  MovingFormationParams motion;   ///< moving formation, TOML [motion] (off; moving_formation.hpp)
  ReorganiseParams reorganise;    ///< change of n_c / d / shape in the run (off; reorganise.hpp)
  /// Throws std::invalid_argument naming the field and the allowed range.
  void validate() const;
};

class Simulation;
namespace step_detail {
struct Near;  // the step's sorting scratch entry (core/src/simulation_internal.hpp)
}

/// What a goal policy may read during sense() / update(). Valid only during the call.
class PolicyContext {
 public:
  PolicyContext(const Simulation& sim) : sim_(sim) {}
  /// Current simulated time [s].
  double time() const;
  /// The formation.
  const FormationSpace& formation() const;
  /// The swarm's current columns.
  const SwarmState& state() const;
  /// Ids of the robots other than r within `radius_m` of robot r (|d|^2 <= r^2), sorted by
  /// (distance, id). radius_m must not exceed the policy's sensing_radius(). Exact. Under
  /// injected faults only what the faults let r see: robots that take part (takes_part()),
  /// minus the observations lost to dropout at r's current sensing tick. Cost: at r's sensing
  /// instant the in-radius prefix of r's list, put in order by that instant's
  /// sort_sensing_list() (done by the instant's first call); at any other time a scan of r's Verlet list and, when the answer is
  /// out of order, a sort of it (insertion up to 16 entries, a branch-free rank pass beyond).
  void neighbours_within(int r, double radius_m, std::vector<int>& out) const;
  /// False for a robot that is removed, stopped or not yet joined (faults.hpp): it runs no
  /// policy instants and is not part of the formation. Always true without such faults.
  bool takes_part(int r) const;
  /// True for a robot stopped by a fault (faults.hpp): a static disc that takes no part but
  /// still occupies its position. Always false without stop faults.
  bool is_obstacle(int r) const;
  /// The run's parameters (faults included).
  const SimulationParams& params() const;

 private:
  const Simulation& sim_;
};

/// What a policy measured about its run, for the run's record (GoalPolicy::run_metrics()).
/// NaN marks a metric the policy does not measure.
struct PolicyRunMetrics {
  /// Cost of the policy's own assignment, the sum of squared robot-to-place distances (Eq.
  /// 2.2) [m^2], >= 0; NaN for a policy that assigns no places at once (the local method).
  double assignment_cost_m2 = std::numeric_limits<double>::quiet_NaN();
  /// Wall time of that assignment [s], >= 0. A measurement, not a result: not deterministic.
  double solve_time_s = std::numeric_limits<double>::quiet_NaN();
};

/// One robot's state as its policy annotates it for traces and the report's panels
/// (GoalPolicy::annotate()).
struct RobotAnnotation {
  /// The policy's status code of the robot, in [0, 255] (the local method: S, 0-7 as
  /// numbered in the thesis); policies define their own codes.
  int status = 0;
  /// The status as a short word without commas (a trace's `status` column, e.g. "C_LEFT").
  std::string_view status_name;
  /// Robot ids the robot is linked to, one per quartile (top, left, down, right; Figure
  /// 2.1); -1 for no link.
  std::array<int, 4> links{-1, -1, -1, -1};
};

/// The narrow writer through which a goal policy changes a run: robots' desired places and
/// world goals, nothing else (the in-process form of policy.hpp's swarmform_policy_writer).
/// Handed to every GoalPolicy hook that may write; valid during the call only. Reads of the
/// run go through PolicyContext.
class PolicyWriter {
 public:
  /// Writes into `state` through `formation` (the simulation makes it; tests may too).
  PolicyWriter(SwarmState& state, const FormationSpace& formation)
      : state_(state), formation_(formation) {}
  /// Robot r's desired place p (0 <= r < robots); its world goal becomes p's world position.
  /// O(1).
  void set_goal(int r, Place p) {
    const auto k = static_cast<std::size_t>(r);
    if (r != updating_ && state_.goal(k) != p) ++other_changes_;
    state_.set_goal(k, p, formation_);
  }
  /// Robot r drives to world point w [m] instead, keeping its desired place (until the next
  /// set_goal). O(1).
  void set_world_goal(int r, Vec2 w) {
    const auto k = static_cast<std::size_t>(r);
    state_.goal_x[k] = w.x;
    state_.goal_y[k] = w.y;
  }
  /// Robot r's desired place now. O(1).
  Place goal(int r) const { return state_.goal(static_cast<std::size_t>(r)); }
  /// Number of robots.
  int robots() const { return static_cast<int>(state_.size()); }
  /// The simulation: robot r's update() is being called (-1: a per-swarm hook).
  void set_updating(int r) { updating_ = r; }
  /// Desired-place changes written since construction to robots other than the updating one
  /// (a pairwise agreement, policy.hpp; in a per-swarm hook: to any robot). The simulation
  /// counts those of the update instants and end_of_updates() as goal changes.
  long other_goal_changes() const { return other_changes_; }

 private:
  SwarmState& state_;
  const FormationSpace& formation_;
  int updating_ = -1;
  long other_changes_ = 0;
};

/// A goal policy decides every robot's desired place; solvers/ implement it. The simulation
/// calls the hooks below; the runner and the trace writer read a policy only through
/// run_metrics() and annotate(), never by casting it to its class. Hooks read the run through
/// PolicyContext and write only through PolicyWriter (never the SwarmState itself).
///
/// This is the engine's in-process form of the published interface (policy.hpp): the
/// built-in policies (solvers/local LocalPolicy, solvers/assignment OptimalPolicy) implement
/// it directly, with the same hooks in the same order; a policy table of policy.hpp (a
/// plug-in, or a built-in written against that header) becomes a GoalPolicy through the
/// adapter TablePolicy (policy_adapter.hpp), which turns its pushed status, links and
/// metrics into annotate() and run_metrics().
class GoalPolicy {
 public:
  virtual ~GoalPolicy() = default;
  /// Largest radius the policy will query in neighbours_within() [m] (0 = none).
  virtual double sensing_radius() const = 0;
  /// Called once at t = 0, after placement: set every robot's first desired place with
  /// out.set_goal().
  virtual void initialise(const PolicyContext& ctx, PolicyWriter& out) = 0;
  /// Robot r's sensing instant (f_sensing schedule).
  virtual void sense(int r, const PolicyContext& ctx) {
    (void)r;
    (void)ctx;
  }
  /// Robot r's goal-update instant (f_update schedule); may call out.set_goal(r, ...).
  virtual void update(int r, const PolicyContext& ctx, PolicyWriter& out) = 0;
  /// Called at the end of every physics step in which at least one robot updated; may call
  /// out.set_goal() for any robot.
  virtual void end_of_updates(const PolicyContext& ctx, PolicyWriter& out) {
    (void)ctx;
    (void)out;
  }
  /// Concurrent instants (optional; speed at scale, the same bits). Asked at a threaded step
  /// (Simulation::set_threads) with at least kConcurrentMinInstants due instants, before any of
  /// them runs: true runs this step's instants through concurrent_instant() on the step's
  /// threads, false (the default) one by one through sense() and update(). The instants are
  /// dealt into `lanes` >= 2 lanes; the calls of one lane never overlap, so a policy gives each
  /// lane its own scratch. True is a promise, the concurrency contract:
  ///  - sense(r) reads, besides r's own state, only the state (publications, goals) of robots
  ///    within sensing_radius() of r, and writes only r's capture;
  ///  - update(r) reads only r's own state and capture, and writes only r's state and, through
  ///    its writer, r's goal.
  /// The simulation then runs every instant after each earlier instant it depends on under the
  /// contract and before each later one that depends on it, so each instant sees exactly what
  /// it sees one by one: the same bits for any number of threads (core/README.md, "Determinism
  /// contract"). A writer that changes another robot's goal breaks the contract
  /// (std::logic_error).
  virtual bool begin_concurrent_instants(int lanes, const PolicyContext& ctx) {
    (void)lanes;
    (void)ctx;
    return false;
  }
  /// Robot r's due instants of this step, in lane `lane` (0 <= lane < lanes): its sensing
  /// instant if `sense`, then its update instant if `update`, with no other robot's instant
  /// between them in the one-by-one order. Called only between begin_concurrent_instants()
  /// returning true and end_concurrent_instants(); the default throws std::logic_error.
  virtual void concurrent_instant(int r, bool sense, bool update, const PolicyContext& ctx,
                                  PolicyWriter& out, int lane);
  /// After the step's concurrent instants, before end_of_updates(): fold what the lanes kept
  /// (counts, lists) into the policy's own state.
  virtual void end_concurrent_instants(const PolicyContext& ctx) { (void)ctx; }
  /// Called after an injected fault changed which robots take part (PolicyContext::
  /// takes_part()): robots removed or stopped, or robots that joined late (now at their
  /// entry position). Not called in fault-free runs. May call out.set_goal().
  virtual void robots_changed(const PolicyContext& ctx, PolicyWriter& out) {
    (void)ctx;
    (void)out;
  }
  /// Called after a reorganisation replaced the formation (reorganise.hpp; PolicyContext::
  /// formation() is the new one). Not called otherwise. Default: every robot keeps its place
  /// (i, j), its goal position moves to the new formation's.
  virtual void formation_changed(const PolicyContext& ctx, PolicyWriter& out);
  /// True when every robot's own state says it has arrived (the thesis engine's end test,
  /// ConvergenceParams::end_test = Engine). Policies without such a state return true. O(1).
  virtual bool settled() const { return true; }
  /// What the policy measured about the run so far (read by the runner once the run ended).
  /// Default: nothing measured (all NaN). O(1).
  virtual PolicyRunMetrics run_metrics() const { return {}; }
  /// Fills `out` with robot r's current state (0 <= r < robots) and returns true; returns
  /// false and leaves `out` alone when the policy keeps no per-robot state (the default).
  /// Called between physics steps (trace samples, report snapshots), never during one. O(1).
  virtual bool annotate(int r, RobotAnnotation& out) const {
    (void)r;
    (void)out;
    return false;
  }
};

/// A policy that never changes the desired places given to it (tests the loop).
class FixedGoalPolicy final : public GoalPolicy {
 public:
  explicit FixedGoalPolicy(std::vector<Place> goals) : goals_(std::move(goals)) {}
  double sensing_radius() const override { return 0.0; }
  void initialise(const PolicyContext& ctx, PolicyWriter& out) override;
  void update(int, const PolicyContext&, PolicyWriter&) override {}

 private:
  std::vector<Place> goals_;
};

/// One sample of the optional trajectory recorder.
struct TrajectoryFrame {
  double time_s = 0.0;
  std::vector<Vec2> positions;   ///< (robots) [m]
  std::vector<double> headings;  ///< (robots) [rad]
  std::vector<Place> goals;      ///< (robots)
};

/// Per-run outcome.
struct SimulationResult {
  RunOutcome outcome;                       ///< converged / label and convergence time
  double end_time_s = 0.0;                  ///< simulated time when the run stopped [s]
  long steps = 0;                           ///< physics steps taken
  long contacts = 0;                        ///< new contacts (pairs starting to touch) over the run
  double deepest_penetration_m = 0.0;       ///< largest overlap seen before resolution [m]
  double residual_penetration_m = 0.0;      ///< largest overlap left after resolution [m]
  double longest_path_m = 0.0;              ///< longest distance travelled by one robot [m]
  long goal_changes = 0;                    ///< number of desired-place changes after t = 0
  std::vector<TrajectoryFrame> trajectory;  ///< samples if recording was on
  /// What the run's events reported (run_event.hpp): faults.hpp, moving_formation.hpp and
  /// reorganise.hpp list the keys of the built-in events; empty without events.
  RunEventOutputs events;
};

/// Fewest robots for which Simulation::set_threads() splits the step across threads. Below it
/// a step is too short for the two to five fork-joins per step to pay (measured in
/// docs/notes/2026-12-25-threaded-step.md).
inline constexpr std::size_t kParallelMinRobots = 2000;
/// Chunks per thread of a threaded step (Simulation::set_threads). More chunks than threads so
/// that a thread that starts a pass late (a TBB worker waking from sleep) leaves its share to
/// the others a chunk at a time instead of the whole pass waiting for it or running on one
/// thread; the chunks are consecutive id ranges, so their number changes no bit.
inline constexpr int kChunksPerThread = 4;

/// Fewest due instants in a threaded step for which the simulation offers its policy to run
/// them concurrently (GoalPolicy::begin_concurrent_instants). Fewer run one by one: the
/// dependency pass and the fork-joins would cost more than they save.
inline constexpr std::size_t kConcurrentMinInstants = 256;

/// Fewest robots for which the movement step reads neighbours from a packed copy of the
/// columns x, y, vx, vy (one cache line per neighbour instead of four) rather than from the
/// columns: below it the columns fit the L2 cache and the copy would be pure cost. Changes no
/// bit (docs/notes/2026-12-25-scale.md has the measurements).
inline constexpr std::size_t kPackedMinRobots = 16384;

/// One run: owns its SwarmState and scratch; the definitions are shared read-only.
class Simulation {
 public:
  /// Places the robots, validates parameters, draws per-robot schedule phases from `seed`.
  /// The run's events are those the parameters configure (faults, moving formation,
  /// reorganisation, in this order) followed by `events` (the caller's own, run_event.hpp), all
  /// attached here.
  Simulation(const FormationSpace& formation, const SimulationParams& params,
             const InitialConfiguration& initial, GoalPolicy& policy, std::uint64_t seed,
             std::vector<std::unique_ptr<RunEvent>> events = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Uses up to `threads` threads inside step() from now on (1, the default: all in the
  /// calling thread), when the run has at least `min_robots` robots (below that the
  /// fork-join of a parallel pass costs more than it saves; see kParallelMinRobots). The
  /// robots are split into min(threads x chunks_per_thread, robots) chunks of consecutive ids;
  /// neighbour lists, preferred velocities, ORCA, the drive and the integration run chunk by
  /// chunk in a TBB arena of `threads` threads, and so do the policy's instants when the policy
  /// takes them concurrently (GoalPolicy::begin_concurrent_instants); the overlap resolution
  /// (Gauss-Seidel in pair order) and the convergence test stay sequential. Changes no bit of
  /// any result (the determinism contract in this file's header). threads in [1, 1024],
  /// chunks_per_thread in [1, 64]; throws std::invalid_argument otherwise. Call between steps;
  /// O(robots) the first time.
  void set_threads(int threads, std::size_t min_robots = kParallelMinRobots,
                   int chunks_per_thread = kChunksPerThread);
  /// Chunks the step is split into (1 = sequential), as set_threads() chose.
  std::size_t step_chunks() const;
  /// Steps so far whose policy instants ran concurrently (GoalPolicy::begin_concurrent_instants)
  /// (tests, diagnostics).
  long concurrent_instant_steps() const;
  /// The movement step reads neighbours from a packed copy of the columns when the swarm has
  /// at least `min_robots` robots (default kPackedMinRobots; 0 = always, SIZE_MAX = never).
  /// Changes no result, only the memory layout the step reads; call between steps.
  void set_packed_min_robots(std::size_t min_robots);
  /// Records a frame every `period_s` (and the first and last) into the result.
  void record_trajectory(double period_s);
  /// Records a frame exactly at these times (e.g. the optimal convergence time).
  void record_at(std::vector<double> times_s);
  /// Calls `observer` now, then after every `every_steps`-th physics step (counted from step
  /// 0, so samples fall at exact multiples of every_steps x dt), and once more at the end of
  /// run() when the last step was not a sample. The observer gets the simulation read-only,
  /// so observing cannot change a run (the trajectory trace, experiments/trace.hpp, relies on
  /// it). every_steps >= 1; throws std::invalid_argument otherwise. One observer per run.
  void observe(long every_steps, std::function<void(const Simulation&)> observer);
  /// Advances one physics step.
  void step();
  /// Runs until converged or stopped by the detector, or until time_limit_s. `progress`, when
  /// set, is called once per simulated second with the simulated time [s] (long single runs
  /// report progress through it; it cannot change the run).
  SimulationResult run(const std::function<void(double)>& progress = {});
  /// Result so far (outcome is final only after run()).
  SimulationResult result() const;

  double time() const { return static_cast<double>(step_count_) * dt_; }
  double dt() const { return dt_; }
  const SwarmState& state() const { return state_; }
  SwarmState& mutable_state() { return state_; }
  const FormationSpace& formation() const { return formation_; }
  const SimulationParams& params() const { return params_; }
  /// See PolicyContext::neighbours_within.
  void neighbours_within(int r, double radius_m, std::vector<int>& out) const;
  /// See PolicyContext::takes_part.
  bool takes_part(int r) const;
  /// See PolicyContext::is_obstacle.
  bool is_obstacle(int r) const;
  /// Robot r's movement list: the robots the next movement step scans for r's ORCA neighbours
  /// and contact pairs, a subset of its Verlet candidates (build_movement_lists() in
  /// neighbour_lists.cpp says which may be left out and why). For tests and diagnostics.
  std::span<const int> movement_candidates(int r) const;
  /// Heap bytes reserved by the run's scratch (for the no-allocation check).
  std::size_t scratch_capacity_bytes() const;
  /// A 64-bit hash of every column of the state (bitwise), for determinism tests.
  std::uint64_t state_hash() const;

 private:
  struct Impl;
  void size_chunk_scratch();
  void rebuild_neighbour_lists();
  void build_movement_lists();
  /// Contact candidates are pairs closer than r_i + r_j + this before a move [m].
  double contact_margin_m() const;
  // Sorts r's Verlet segment for its sensing instant with `scratch` (room for the longest
  // segment); returns how many of its robots lie within the sensing radius (the prefix).
  std::size_t sort_sensing_list(std::size_t r, step_detail::Near* scratch) const;
  void run_policy_instants();
  // This step's due instants (Impl::events) through the policy's concurrent_instant(); false
  // (nothing run) when the policy declines. Counts the goal changes into `changed`.
  bool run_concurrent_instants(bool& changed);
  void move_robots();
  void capture_frame();
  void end_of_step_convergence(double t);
  friend class RunEventActions;  // the events' actions (run_event.hpp)

  FormationSpace formation_;
  SimulationParams params_;
  GoalPolicy& policy_;
  SwarmState state_;
  double dt_;
  long step_count_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swarmform
