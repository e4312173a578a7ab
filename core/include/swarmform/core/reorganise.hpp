#pragma once
/// \file reorganise.hpp
/// Reorganisation into a different formation during a run: at a given time, or at
/// the first convergence, n_c, d and/or the shape change (o and b1 stay, except that a new
/// path shape sets them from its points as formation.path does).
///
/// Design note. The reorganisation is a run event (run_event.hpp, make_reorganise_event()),
/// made by the Simulation from SimulationParams::reorganise. At the change it replaces the
/// FormationSpace (RunEventActions::replace_formation), recomputes the
/// neighbour reach (the local method's V_l scales with d) and rebuilds the Verlet lists, tells
/// the policy (GoalPolicy::formation_changed: the local method starts every robot afresh from
/// where it stands, as at t = 0 -- its statuses C / FULL are about places of the old formation;
/// the optimal baseline re-solves its assignment for the new formation, the optimal
/// reassignment) and starts a new convergence detector for the new n_c. While the change is
/// pending the run cannot end (as with a pending timed fault, faults.hpp). Its outputs
/// (RunEventOutputs), every run: the value "reorganise.time_s" (the change [s], from which the
/// re-convergence time is measured; NaN when it never came) and
/// "reorganise.first_convergence_s" (the convergence that triggered it; NaN when timed or never);
/// the series "reorganise.at_x", "reorganise.at_y" [m] and "reorganise.at_heading" [rad]: the
/// robots' poses at the change (the start of the comparison runs: a fresh start and the
/// optimal policy from the same positions; empty when it never came). reorganise_poses()
/// turns them back into a configuration.
///
/// Allocation. The change builds one new FormationSpace, once per run: with a path shape (old
/// or new) that copies the waypoint and segment tables, a few allocations at the change
/// instant; the physics steps before and after it allocate nothing.
#include <algorithm>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "swarmform/core/formation.hpp"
#include "swarmform/core/swarm_state.hpp"

namespace swarmform {

/// When and into what the formation changes (off by default).
struct ReorganiseParams {
  bool at_convergence = false;  ///< change at the first convergence (else at at_s)
  double at_s = 0.0;            ///< time of the change [s], [0, 1e7]
  int columns = 0;              ///< new n_c, [1, 1000]; 0 = unchanged
  double spacing_m = 0.0;       ///< new d [m], (0, 100]; 0 = unchanged
  /// New shape (formation.hpp); unset = unchanged. Its parameters below are those of
  /// FormationDef, with the same ranges; each is allowed only when the shape after the change
  /// (this one, else the formation's) is its own. "Unchanged" keeps the formation's value,
  /// which for a shape the formation did not have is FormationDef's default (the scenario
  /// reader requires the parameter when the shape changes into its shape).
  std::optional<FormationShape> shape;
  double arc_radius_m = 0.0;     ///< new R [m] (arc), [n_c d / 2, 1e9]; 0 = unchanged
  double wedge_angle_deg = 0.0;  ///< new alpha [deg] (wedge), [1, 180]; 0 = unchanged
  /// New waypoints [m] (path), 2 to 1000, none of zero length; empty = unchanged. As for
  /// formation.path, o becomes P_0 and b1 becomes P_1 - P_0, so the points are used as given.
  std::vector<Vec2> path{};

  /// True when a change is configured (of n_c, d, the shape or a shape parameter).
  bool any() const {
    return columns > 0 || spacing_m > 0.0 || shape.has_value() || arc_radius_m > 0.0 ||
           wedge_angle_deg > 0.0 || !path.empty();
  }
  /// Throws std::invalid_argument naming the field and the allowed range (the ranges that do
  /// not depend on the formation; reorganised_formation() checks the rest).
  void validate() const;
};

/// Rows a `shape` formation of `columns` columns is built for after a reorganisation, for up
/// to `robots` robots: at least ceil(robots / columns) + 2 (the rule of the scenario reader,
/// experiments/scenario.cpp) and never fewer than before; the column shape has no row bound
/// (keeps before.rows, unused).
inline int reorganised_rows(const FormationDef& before, FormationShape shape, int columns,
                            long robots) {
  if (shape == FormationShape::Column || columns < 1) return before.rows;
  const long need = (robots + columns - 1) / columns + 2;
  return static_cast<int>(std::max<long>(before.rows, need));
}

/// The formation `before` becomes under `g` for up to `robots` robots: what the reorganisation
/// event builds, and what the scenario reader checks. Throws
/// std::invalid_argument when a shape parameter of `g` does not belong to the shape after the
/// change; the result's ranges (e.g. an arc radius below n_c d / 2) are FormationDef::
/// validate()'s, which the FormationSpace built from it calls. Copies `before` (and its path,
/// if any): call it at the change, not per step.
FormationDef reorganised_formation(const FormationDef& before, const ReorganiseParams& g,
                                   long robots);

class RunEvent;
struct RunEventOutputs;
/// The run event of the reorganisation `g` (g.any() must be true; Simulation makes it from
/// SimulationParams::reorganise). Outputs: see the design note.
std::unique_ptr<RunEvent> make_reorganise_event(const ReorganiseParams& g);
/// The robots' poses at the change from a run's event outputs (empty when it never came).
InitialConfiguration reorganise_poses(const RunEventOutputs& events);

/// What the reorganisation event reported, typed: the "reorganise.*" values read back by the
/// code that writes them (reorganise_event.cpp), so that no reader spells a key.
struct ReorganiseOutputs {
  bool reported = false;  ///< false: the run had no reorganisation event
  /// The change [s]; NaN when it never came (or without the event).
  double time_s = std::numeric_limits<double>::quiet_NaN();
  /// The convergence that triggered it [s]; NaN when timed or never.
  double first_convergence_s = std::numeric_limits<double>::quiet_NaN();
};
/// The reorganisation event's values of a run's event outputs (defaults without one).
/// O(values x 2).
ReorganiseOutputs reorganise_outputs(const RunEventOutputs& events);

}  // namespace swarmform
