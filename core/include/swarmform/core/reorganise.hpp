#pragma once
/// \file reorganise.hpp
/// Reorganisation into a different formation during a run (issue 13): at a given time, or at
/// the first convergence, n_c and/or d change (o and b1 stay).
///
/// Design note. At the change the simulation replaces its FormationSpace, recomputes the
/// neighbour reach (the local method's V_l scales with d) and rebuilds the Verlet lists, tells
/// the policy (GoalPolicy::formation_changed: the local method starts every robot afresh from
/// where it stands, as at t = 0 -- its statuses C / FULL are about places of the old formation;
/// the optimal baseline re-solves its assignment for the new formation, the optimal
/// reassignment) and starts a new convergence detector for the new n_c. While the change is
/// pending the run cannot end (as with a pending timed fault, faults.hpp);
/// SimulationResult::reorganise_time_s is the change's time, from which the re-convergence
/// time is measured, and reorganise_at the robots' poses then (the start of the comparison
/// runs: a fresh start and the optimal policy from the same positions).
#include <algorithm>

#include "swarmform/core/formation.hpp"

namespace swarmform {

/// When and into what the formation changes (off by default).
struct ReorganiseParams {
  bool at_convergence = false;  ///< change at the first convergence (else at at_s)
  double at_s = 0.0;            ///< time of the change [s], [0, 1e7]
  int columns = 0;              ///< new n_c, [1, 1000]; 0 = unchanged
  double spacing_m = 0.0;       ///< new d [m], (0, 100]; 0 = unchanged

  /// True when a change is configured.
  bool any() const { return columns > 0 || spacing_m > 0.0; }
  /// Throws std::invalid_argument naming the field and the allowed range.
  void validate() const;
};

/// Rows a non-column shape is built for after a reorganisation into `columns` columns, for up
/// to `robots` robots: at least ceil(robots / columns) + 2 (the rule of the scenario reader,
/// experiments/scenario.cpp) and never fewer than before; the column shape has no row bound.
inline int reorganised_rows(const FormationDef& before, int columns, long robots) {
  if (before.shape == FormationShape::Column || columns < 1) return before.rows;
  const long need = (robots + columns - 1) / columns + 2;
  return static_cast<int>(std::max<long>(before.rows, need));
}

}  // namespace swarmform
