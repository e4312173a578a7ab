#pragma once
/// \file run_event.hpp
/// Run events: something that happens to one run at a time or at a condition, acts on the
/// simulation at the start of a physics step and reports what it measured as (KEY, value)
/// outputs. Injected faults (faults.hpp), a moving formation (moving_formation.hpp) and a
/// reorganisation (reorganise.hpp) are run events; so is any event a caller writes.
///
/// Life of an event (all hooks run in the simulation's thread, in the order the events were
/// given; the built-in ones first, in the order faults, moving formation, reorganisation):
///  1. attach(): in the Simulation constructor, after the robots are placed and before the
///     first neighbour lists and the policy's initialise(): e.g. mark robots absent at t = 0.
///  2. start(): at the end of the constructor (t = 0, after initialise()).
///  3. before_step(): at the start of every physics step, before the policy's instants: a
///     timed event acts here when time() has reached its time (compare with a tolerance of
///     1e-9 dt, as the built-in ones do: time() is steps x dt).
///  4. after_step(): after the step's physics, before the convergence test (e.g. samples).
///  5. The end of the run. While any event's holds_end() is true the convergence detector is
///     not consulted, so the run cannot end (a pending timed event, a formation still moving).
///     When the detector decides and its verdict is "converged", every event whose
///     waits_for_convergence() is true gets at_convergence(t_c) and the run goes on (an event
///     "at convergence"); with no such event the run ends.
///  6. report(): when the result is read (Simulation::result()): the event appends its
///     outputs. Keys are "NAME.FIELD" (NAME = name(), e.g. "faults.time_s"), every key on
///     every call, NaN where undefined. The values reach the run's record as probe outputs
///     (reports::RunRecord::probes, experiments/campaign.hpp); series are for figures and
///     follow-up runs and stay out of the records.
/// An event changes the run only through RunEventActions, so with no event the loop takes
/// exactly the event-free path (the same bits). Determinism is the event's part of the
/// contract: it may draw from the run's seed (RunEventActions::seed() with its own stream), it
/// must not depend on threads or wall time.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "swarmform/core/vec2.hpp"

namespace swarmform {

class Simulation;
class FormationSpace;
struct FormationDef;
struct SimulationParams;
struct SwarmState;

/// What a run's events reported (SimulationResult::events).
struct RunEventOutputs {
  /// (KEY, value) in the order the events wrote them, NaN where undefined; these reach the
  /// record (RunRecord::probes).
  std::vector<std::pair<std::string, double>> values;
  /// (KEY, samples): per-run series (e.g. a moving formation's error over time), not recorded.
  std::vector<std::pair<std::string, std::vector<double>>> series;

  /// Appends (key, v).
  void add(std::string key, double v) { values.emplace_back(std::move(key), v); }
  /// Appends a series.
  void add_series(std::string key, std::vector<double> v) {
    series.emplace_back(std::move(key), std::move(v));
  }
  /// The first value of `key`; NaN when no event reported it. O(values).
  double value(std::string_view key) const;
  /// True when an event reported `key`. O(values).
  bool has(std::string_view key) const;
  /// The series `key`; empty when no event reported it. O(series).
  std::span<const double> series_of(std::string_view key) const;
};

/// Where a robot stands in the run (RunEventActions::set_presence()).
enum class Presence : std::uint8_t {
  Present,  ///< a normal robot: in the world, runs the policy, part of the formation
  /// Not in the world: not sensed, no ORCA neighbour, no contact, not counted by the detector;
  /// it stays (still) at its position.
  Absent,
  /// A static obstacle: an ORCA neighbour at velocity 0 and a disc the physics cannot push,
  /// but no policy instants, no publication, not part of the formation.
  Stopped,
};

/// What a run event may do to the simulation it acts on. Handed to the RunEvent hooks; valid
/// during the call only. Reads are O(1); the costs of the actions are given per action.
class RunEventActions {
 public:
  explicit RunEventActions(Simulation& sim) : sim_(sim) {}
  /// The simulation, read-only.
  const Simulation& simulation() const { return sim_; }
  /// Current simulated time [s] (steps() x dt()).
  double time() const;
  /// Physics steps taken so far.
  long steps() const;
  /// Physics step [s].
  double dt() const;
  /// The run's seed (the Simulation constructor's): derive an event's own stream from it.
  std::uint64_t seed() const;
  const SwarmState& state() const;          ///< the swarm's columns
  const FormationSpace& formation() const;  ///< the current formation
  const SimulationParams& params() const;   ///< the run's parameters

  /// Turns on per-robot presence (every robot Present) and makes the detector count only the
  /// robots taking part. Call it in attach() before set_presence(). O(robots), allocates.
  void enable_presence();
  /// Robot r's presence (Present unless enable_presence() was called and changed it).
  Presence presence(int r) const;
  /// Gives robot r presence p (needs enable_presence()) and stops it (speed, turn rate and
  /// velocity 0). Call robots_changed() after the last change of the instant. O(1).
  void set_presence(int r, Presence p);
  /// Puts robot r at `at` [m] (e.g. where a late robot enters); call robots_changed() after
  /// the last change of the instant. O(1).
  void place(int r, Vec2 at);
  /// After set_presence()/place(): rebuilds the neighbour lists, tells the policy
  /// (GoalPolicy::robots_changed) and restarts the convergence detector on the robots that
  /// take part. O(robots x neighbours).
  void robots_changed();
  /// Moves the formation to `def` (same n_c, d and shape; another o and b1) and every robot's
  /// world goal with its place; no allocation when the shape has no path table. O(robots).
  void move_formation(const FormationDef& def);
  /// Replaces the formation by `def` (any n_c, d, shape): tells the policy
  /// (GoalPolicy::formation_changed), recomputes the neighbour reach from the policy's sensing
  /// radius, rebuilds the neighbour lists and starts a new detector for the new n_c. Allocates
  /// (once per change). Throws std::invalid_argument when `def` is invalid.
  void replace_formation(const FormationDef& def);
  /// Restarts the convergence detector (no hold, no window) from the current goals, e.g. when
  /// a moving formation comes to rest. O(robots).
  void restart_convergence();

 private:
  Simulation& sim_;
};

/// A run event (see the file's header for when each hook runs). Default hooks do nothing.
class RunEvent {
 public:
  virtual ~RunEvent() = default;
  /// Short name, the prefix of the output keys ("faults", "motion", "reorganise"); letters,
  /// digits, '_' and '-'.
  virtual std::string_view name() const = 0;
  /// In the constructor, before the first neighbour lists and the policy's initialise().
  virtual void attach(RunEventActions& sim) { (void)sim; }
  /// At the end of the constructor (t = 0).
  virtual void start(RunEventActions& sim) { (void)sim; }
  /// At the start of every physics step, before the policy's instants.
  virtual void before_step(RunEventActions& sim) = 0;
  /// After every physics step (steps() already counts it), before the convergence test.
  virtual void after_step(RunEventActions& sim) { (void)sim; }
  /// True while the run must not end (the detector is not consulted): e.g. the event's time
  /// has not come yet, or what it started is still going on. O(1).
  virtual bool holds_end() const { return false; }
  /// True while the event waits for the first convergence (an event "at convergence"). O(1).
  virtual bool waits_for_convergence() const { return false; }
  /// The detector found the run converged at t_c [s] and this event waits for it: act now
  /// (the run goes on).
  virtual void at_convergence(RunEventActions& sim, double t_c) {
    (void)sim;
    (void)t_c;
  }
  /// Appends the event's outputs ("NAME.FIELD" keys, the same keys on every call).
  virtual void report(const Simulation& sim, RunEventOutputs& out) const = 0;
};

}  // namespace swarmform
