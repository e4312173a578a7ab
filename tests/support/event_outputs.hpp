#pragma once
// The run events' outputs (core/run_event.hpp) as the summaries the faults, motion and
// moving-formation tests check, through core's typed readers (moving_formation_summary(),
// fault_outputs()), so no test spells an event's key.
#include "swarmform/core/faults.hpp"
#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/simulation.hpp"

namespace swarmform::test_support {

/// The moving-formation event's outputs ("motion.*") as a MovingFormationSummary.
inline MovingFormationSummary summary_of(const SimulationResult& r) {
  return moving_formation_summary(r.events);
}

/// Without a fault event (no robot-changing fault) every formation place is reachable.
inline bool formation_reachable(const SimulationResult& r) {
  return fault_outputs(r.events).reachable;
}

}  // namespace swarmform::test_support
