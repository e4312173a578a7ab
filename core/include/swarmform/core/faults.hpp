#pragma once
/// \file faults.hpp
/// Injected faults of one run: robots removed, robots that stop and stay as static
/// obstacles, robots that join late, lost neighbour observations and late publications.
/// Scenario files set them in a `[faults]` table (experiments/README.md "Fault injection").
///
/// Design note (what each fault means for the loop, simulation.hpp):
///  - Robots are picked once per run from the run's seed: a seeded permutation of the ids, the
///    first k_remove removed, the next k_stop stopped, the next k_join joining late (disjoint
///    sets). k = floor(fraction x n + 1/2), clamped so that at least one robot is never faulty.
///    The paired optimal run has the same seed, so it loses the same robots at the same time.
///  - removed: leaves the world at `remove_at_s` (or the first time the swarm converges): no
///    longer sensed, no ORCA neighbour, no contact, no longer counted by the detector.
///  - stopped: at `stop_at_s` the robot halts for good and becomes a static obstacle: still an
///    ORCA neighbour (velocity 0) and a disc the physics cannot push (the other robot takes
///    the whole correction), but it no longer runs the goal policy and publishes nothing, so
///    the policies do not sense it; it is not part of the formation.
///  - join late: absent (like a removed robot) until `join_at_s`, then appears at its initial
///    position, or at the nearest free point of a spiral around it when an active robot is
///    within 2 r + 0.05 m of that position; from then on a normal robot.
///  - dropout: at robot r's sensing instant, each neighbour observation is lost with
///    probability p, decided by a counter-based hash of (run seed, r, neighbour id, r's sensing
///    tick) -- no generator state, so the outcome cannot depend on call order or threads. Only
///    the goal policy's sensing is affected; ORCA's obstacle sensing is not (a lost message
///    must not turn into a collision).
///  - stale publications: a neighbour's published state is seen as it was `stale_delay_s`
///    earlier (implemented by the local method, which is the only policy that reads
///    publications; solvers/local/README.md).
/// After a fault that changes the robots (remove, stop, join) the convergence detector starts
/// again on the robots that remain: "converged" means they fill the formation for their count,
/// and a run converges only after its last fault (a convergence before a pending timed fault
/// does not end the run). The output "faults.time_s" is the time of the last fault, from which
/// the re-convergence time is measured.
///
/// Remove, stop and join are one run event (run_event.hpp, make_fault_event()), made by the
/// Simulation from SimulationParams::faults when changes_robots(); it acts through the robots'
/// presence (Presence::Absent, Presence::Stopped). Dropout and stale publications are not
/// events: they filter what the policy senses at every instant.
#include <cstdint>
#include <limits>
#include <memory>

namespace swarmform {

/// Fault parameters of one run (all off by default: the fault-free run is unchanged).
struct FaultParams {
  double remove_fraction = 0.0;        ///< share of robots removed, [0, 1)
  double remove_at_s = 0.0;            ///< when they are removed [s], [0, 1e5]
  bool remove_at_convergence = false;  ///< remove at the first convergence instead of a time
  double stop_fraction = 0.0;          ///< share of robots that stop for good, [0, 1)
  double stop_at_s = 0.0;              ///< when they stop [s], [0, 1e5]
  double join_fraction = 0.0;          ///< share of robots absent until join_at_s, [0, 1)
  double join_at_s = 0.0;              ///< when they join [s], [0, 1e5]
  double dropout_probability = 0.0;    ///< P(one neighbour observation is lost), [0, 1)
  double stale_delay_s = 0.0;          ///< publications are seen this late [s], [0, 60]

  /// True when a fault changes which robots take part (remove, stop, join).
  bool changes_robots() const {
    return remove_fraction > 0.0 || stop_fraction > 0.0 || join_fraction > 0.0;
  }
  /// True when any fault is on.
  bool any() const { return changes_robots() || dropout_probability > 0.0 || stale_delay_s > 0.0; }
  /// Throws std::invalid_argument naming the field and the allowed range (also: the three
  /// fractions must sum to less than 1).
  void validate() const;
};

/// The robots a fault picks: counts from the fractions (see the design note).
struct FaultCounts {
  int removed = 0;
  int stopped = 0;
  int joining = 0;
};
/// Counts for n robots: k = floor(f n + 1/2), clamped so at least one robot is never faulty.
FaultCounts fault_counts(const FaultParams& f, int n);

class RunEvent;
/// The run event of the robot faults of `f` (f.changes_robots() must be true; Simulation makes
/// it from SimulationParams::faults). It draws its robots from the run's seed. Its outputs
/// (RunEventOutputs values), every run: "faults.time_s" (the last fault that changed the
/// robots [s]; NaN before one), "faults.first_convergence_s" (with remove_at_convergence: the
/// convergence that triggered the removal [s]; NaN otherwise or when it never came),
/// "faults.robots_taking_part" (robots in the formation at the end) and "faults.reachable" (0
/// when stopped robots block formation places so that no valid end configuration of the
/// robots taking part exists -- a place counts as blocked when a stopped robot's centre is
/// closer than 2 r to it -- and the run cannot converge; else 1).
std::unique_ptr<RunEvent> make_fault_event(const FaultParams& f);

struct RunEventOutputs;
/// What the fault event reported, typed: the "faults.*" values read back by the code that
/// writes them (fault_event.cpp), so that no reader spells a key.
struct FaultOutputs {
  /// false: the run had no fault event (no fault that changes the robots); the fields below
  /// keep their defaults, those of a fault-free run.
  bool reported = false;
  double time_s = std::numeric_limits<double>::quiet_NaN();  ///< the last fault [s]; NaN: none
  /// The convergence that triggered the removal [s]; NaN otherwise or when it never came.
  double first_convergence_s = std::numeric_limits<double>::quiet_NaN();
  int robots_taking_part = -1;  ///< robots in the formation at the end; -1 without the event
  bool reachable = true;        ///< false when stopped robots block formation places
};
/// The fault event's values of a run's event outputs (defaults without one). O(values x 4).
FaultOutputs fault_outputs(const RunEventOutputs& events);

/// True when the observation of neighbour `neighbour` by robot `robot` at its sensing tick
/// `tick` is lost (probability p). A pure function: a hash of its arguments.
bool observation_lost(std::uint64_t seed, int robot, int neighbour, std::uint64_t tick, double p);

}  // namespace swarmform
