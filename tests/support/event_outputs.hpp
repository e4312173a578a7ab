#pragma once
// The run events' outputs (core/run_event.hpp) read back as the summaries the faults, motion
// and moving-formation tests check; shared so the key names are spelled in one test place.
#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/simulation.hpp"

namespace swarmform::test_support {

/// The moving-formation event's outputs ("motion.*") as a MovingFormationSummary.
inline MovingFormationSummary summary_of(const SimulationResult& r) {
  const RunEventOutputs& e = r.events;
  MovingFormationSummary s;
  s.start_s = e.value("motion.start_s");
  s.end_s = e.value("motion.end_s");
  s.settle_s = e.value("motion.settle_s");
  s.worst_settle_s = e.value("motion.worst_settle_s");
  s.settled_mean_m = e.value("motion.settled_mean_m");
  s.settled_max_m = e.value("motion.settled_max_m");
  s.moving_max_m = e.value("motion.moving_max_m");
  s.lost = e.value("motion.lost") != 0.0;
  return s;
}

/// Without a fault event (no robot-changing fault) every formation place is reachable.
inline bool formation_reachable(const SimulationResult& r) {
  return !r.events.has("faults.reachable") || r.events.value("faults.reachable") != 0.0;
}

}  // namespace swarmform::test_support
