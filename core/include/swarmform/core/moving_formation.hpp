#pragma once
/// \file moving_formation.hpp
/// A moving formation: o(t) and b1(t) follow a schedule, and the formation error
/// (distance of the robots to their desired places) is sampled over the run. Scenario files set
/// it in a `[motion]` table, the study `swarmform study motion` measures it; in code it is the
/// "moving formation" (MovingFormationParams), so that "movement" keeps meaning the robot's
/// movement step (Eq. 2.10-2.13; movement_scenarios.hpp, `swarmform-dev step-bench`).
///
/// Design note.
///  - Schedule: the motion starts at `start_s`, or at the first convergence with
///    `start_at_convergence`. From then on o(t) runs along the polyline o(start), waypoints[0],
///    waypoints[1], ... at speeds_mps[k] on segment k (piecewise linear, stops at the last
///    waypoint), and b1(t) is b1(start) rotated by rotation_dps x (t - start) about o(t), up to
///    the motion's end start + duration(). d and n_c do not change.
///  - It is a run event (run_event.hpp, make_moving_formation_event()), made by the Simulation
///    from SimulationParams::motion. It recomputes the FormationSpace from the schedule at the start of every
///    physics step while the motion runs (one 2x2 inverse, no allocation) and moves every
///    robot's goal_x / goal_y with it; the policies' rules are untouched: the local method
///    reads f / clos from the current FormationSpace at each sensing instant, the optimal
///    policy keeps its assignment (its places move, it does not re-solve).
///  - Formation error at time t: over the robots, mean and max of |p_r - w(g_r, t)|, where g_r
///    is robot r's desired place (SwarmState goal_i / goal_j: the local method's current
///    p_des, the optimal policy's assigned place) and w(., t) the current world position of a
///    place. Sampled every sensing period from t = 0 into a series sized once.
///  - The run does not end while the motion is pending or running (as with a pending timed
///    fault); after the motion's end the convergence detector runs again, so the run's
///    convergence time minus the motion's end is the re-convergence time at rest.
///  - Speeds above v_max are rejected: the places would outrun the robots. The bound that
///    matters is V (the preferred speed) for the farthest place: |v| + |omega| R <= V, which
///    the scenario author checks (experiments/README.md "Moving formation").
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "swarmform/core/formation.hpp"
#include "swarmform/core/vec2.hpp"

namespace swarmform {

/// Motion schedule of the formation (off by default: the static formation is unchanged).
struct MovingFormationParams {
  bool start_at_convergence = false;  ///< start when the swarm first converges (else start_s)
  double start_s = 0.0;               ///< start time [s], [0, 1e7]
  std::vector<Vec2> waypoints;        ///< o's successive targets, world frame [m]
  std::vector<double> speeds_mps;     ///< speed of o on segment k [m/s], (0, v_max]; one/waypoint
  double rotation_dps = 0.0;          ///< rotation rate of b1 [deg/s], [-90, 90] (+: x to y)
  double duration_s = 0.0;  ///< motion length [s], [0, 1e7]; 0 = the path's time; >= path's time
  double settle_threshold_m = 0.2;  ///< mean error counted as settled [m], (0, 100]

  /// True when the formation moves at all.
  bool any() const { return !waypoints.empty() || rotation_dps != 0.0; }
  /// Time the path takes from `from` (o at the start) [s].
  double path_time_s(Vec2 from) const;
  /// Length of the motion [s]: max(duration_s, path_time_s(from)).
  double duration(Vec2 from) const;
  /// Throws std::invalid_argument naming the field and the allowed range (v_max: OrcaParams).
  void validate(double v_max) const;
};

/// The formation `tau` seconds after the motion started from `start` (tau clamped to
/// [0, duration]). Pure; deterministic (det_sincos).
FormationDef formation_at(const FormationDef& start, const MovingFormationParams& m, double tau);
/// What formation_at changes: o and b1 at tau (the rest of `start` stays). The simulation sets
/// these two in a definition it keeps, so the moving formation's steps copy no path.
struct FormationPose {
  Vec2 origin;
  Vec2 column_dir;
};
FormationPose formation_pose_at(const FormationDef& start, const MovingFormationParams& m,
                                double tau);

/// Times after the start at which the motion changes [s]: 0, each interior waypoint's arrival,
/// and the end of the motion (ascending, distinct).
std::vector<double> motion_change_times(const FormationDef& start, const MovingFormationParams& m);

/// One sample of the formation error.
struct FormationErrorSample {
  double time_s = 0.0;  ///< [s]
  double mean_m = 0.0;  ///< mean over robots of |p_r - place of r| [m]
  double max_m = 0.0;   ///< largest such distance [m]
};

/// What a moving formation measured (all NaN / empty when the motion never started).
struct MovingFormationSummary {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double start_s = kNaN;  ///< when the motion started [s]
  double end_s = kNaN;    ///< when it ended [s]
  /// Time from the start until the mean error stays below the threshold up to the end [s];
  /// NaN when it never does (or is not below it at the end).
  double settle_s = kNaN;
  /// Longest settling time over the changes (start, each corner, end), each measured up to the
  /// next change (the last one up to the end of the series) [s]; NaN if one never settles.
  double worst_settle_s = kNaN;
  double settled_mean_m = kNaN;  ///< mean of the mean error from start + settle_s to end [m]
  double settled_max_m = kNaN;   ///< largest error from start + settle_s to end [m]
  double moving_max_m = kNaN;    ///< largest error from start to end [m]
  /// True unless the motion settled and no robot was ever farther than d/2 from its place
  /// after settling (farther, it is nearer another place: the column pattern is broken).
  bool lost = true;
};

/// Former name of MovingFormationParams (the TOML section is still `[motion]`).
using MotionParams = MovingFormationParams;

class RunEvent;
/// The run event of a moving formation `m` (m.any() must be true; Simulation makes it from
/// SimulationParams::motion). Its outputs (RunEventOutputs), every run:
///  - values "motion.first_convergence_s" (the convergence that started it; NaN when timed or
///    never), "motion.start_s", "motion.end_s", "motion.settle_s", "motion.worst_settle_s",
///    "motion.settled_mean_m", "motion.settled_max_m", "motion.moving_max_m" (the summary
///    below, NaN when the motion never started) and "motion.lost" (1 or 0; 1 when it never
///    started);
///  - series "motion.error_time_s", "motion.error_mean_m", "motion.error_max_m": the formation
///    error every sensing period from t = 0 (time ascending; bounded by the time limit).
std::unique_ptr<RunEvent> make_moving_formation_event(const MovingFormationParams& m);

struct RunEventOutputs;
/// The formation error series of a run's event outputs (the "motion.error_*" series; empty
/// without a moving formation).
std::vector<FormationErrorSample> formation_error_series(const RunEventOutputs& events);

/// What the moving-formation event reported, typed: the "motion.*" values read back by the
/// code that writes them (moving_formation_event.cpp), so that no reader spells a key.
struct MovingFormationOutputs {
  bool reported = false;  ///< false: the run had no moving-formation event (all below default)
  /// The convergence that started the motion [s]; NaN when timed or never.
  double first_convergence_s = MovingFormationSummary::kNaN;
  MovingFormationSummary summary;  ///< the summary the event computed (NaN / lost if none)
};
/// The moving-formation event's values of a run's event outputs (defaults without one).
/// O(values x 9).
MovingFormationOutputs moving_formation_outputs(const RunEventOutputs& events);
/// moving_formation_outputs(events).summary: what the records' `change` object and the
/// moving-formation table show.
MovingFormationSummary moving_formation_summary(const RunEventOutputs& events);

/// Summary of an error series (ascending times) for a motion from `start_s` to `end_s`, with
/// change times `changes` relative to start_s, settled threshold `threshold_m` and spacing d.
MovingFormationSummary summarise_motion(const std::vector<FormationErrorSample>& series,
                                        double start_s, double end_s,
                                        const std::vector<double>& changes, double threshold_m,
                                        double spacing_m);

}  // namespace swarmform
