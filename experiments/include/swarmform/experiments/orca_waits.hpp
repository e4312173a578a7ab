#pragma once
/// \file orca_waits.hpp
/// How long a run's robots stand in an empty ORCA set: the measurement behind `swarmform-dev
/// orca-waits` (docs/notes/2026-12-25-fidelity-2-table-3-2-trace.md), a diagnostic that only
/// reads the run.
///
/// Two counts, found in two independent ways:
/// - **waits**: robot-steps in which a robot taking part drove with zero controls (speed and
///   turn rate both exactly 0 after the step). The drive gives (0, 0) exactly when its input
///   v_cf is (0, 0) (drive.hpp, controls_for_heading_error), which under `[rules]
///   infeasible_orca = "engine"` is the engine's wait on an empty ORCA set; otherwise only a
///   robot standing exactly on its goal (v_pref = 0) can have it.
/// - **empty sets**: robot-steps whose ORCA constraints have no common point inside the
///   allowed velocity set, recomputed from the state the movement step reads (positions,
///   driven velocities, headings): the k nearest robots within the ORCA distance by
///   (distance, id), found over a grid of its own (not the core's lists), and core's orca_velocity() asked with
///   infeasible = engine (zero means "no feasible velocity or the optimum is 0") and, when it
///   answers zero, with infeasible = text (a non-zero least-violation velocity tells the two
///   apart). The feasible set does not depend on v_pref, so the goal updates of the next step
///   do not change the answer.
/// Under the engine's wait the empty set of the state after step k is the wait of step k+1;
/// `mismatch_robot_steps` counts where the two disagree (0 expected for infeasible_orca =
/// engine; for "text" it equals the empty sets, since nobody waits).
///
/// Not defined (NaN) for `orca_velocities = "engine"` (ORCA is then fed the previous step's
/// ORCA outputs, which the state does not hold): the empty-set count and the mismatch.
#include <cstdint>
#include <vector>

#include "swarmform/core/orca.hpp"
#include "swarmform/core/simulation.hpp"
#include "swarmform/experiments/campaign.hpp"

namespace swarmform::experiments {

/// The waits and empty ORCA sets of one run, fed once per physics step (and at t = 0).
class OrcaWaits {
 public:
  /// Observes `sim` at its current time: at t = 0 (no step taken yet) only the empty sets are
  /// counted. Cost O(n) per call for n robots of roughly even density (a grid of cells as wide as the
  /// ORCA distance) plus one or two ORCA solves per robot; allocates only on the first call and when the neighbour count grows.
  void observe(const Simulation& sim);

  /// What the observations up to time `end_s` [s] amount to (end_s: the run's t_c, or its end
  /// when it did not converge). A wait of step k counts when k dt <= end_s, the empty set of
  /// the state at k dt (which acts on step k+1) when (k + 1) dt <= end_s.
  struct Totals {
    double wait_robot_s = 0.0;       ///< robot-seconds of zero-control steps [s]
    double empty_set_robot_s = 0.0;  ///< robot-seconds of empty ORCA sets [s] (NaN: see file)
    double wait_last_quarter_robot_s = 0.0;  ///< waits in the steps after 0.75 end_s [s]
    long waited_robots = 0;                  ///< robots with at least one wait
    double longest_wait_s = 0.0;             ///< longest run of consecutive waits of one robot [s]
    double last_wait_s = 0.0;                ///< time of the last waiting step [s]; 0: none
    double mismatch_robot_steps = 0.0;       ///< see the file comment (NaN: see file)
  };
  /// The totals; `dt` the physics step [s].
  Totals totals(double end_s, double dt) const;

 private:
  /// A run of consecutive waiting steps first .. last of one robot.
  struct WaitRun {
    long first = 0, last = 0;
  };
  bool defined_ = true;                       // false for orca_velocities = engine
  long steps_seen_ = -1;                      // step count of the last observation
  std::vector<long> wait_per_step_;           // [k]: waits in step k ([0] = 0)
  std::vector<long> empty_per_step_;          // [k]: empty sets of the state after step k
  std::vector<long> mismatch_per_step_;       // [k]: wait in step k != empty set after step k - 1
  std::vector<std::uint8_t> empty_prev_;      // (robots) empty set at the previous observation
  std::vector<std::vector<WaitRun>> runs_;    // (robots) its runs of waits, in time order
  std::vector<std::pair<double, int>> cand_;  // scratch: (squared distance, id)
  std::vector<OrcaNeighbour> near_;           // scratch: the ORCA neighbours
  OrcaScratch scratch_;
  double cell_size_ = 3.0;                 // the grid's cell width [m] (the ORCA distance)
  long grid_w_ = 1, grid_h_ = 1;           // cells across, down
  std::vector<std::uint32_t> cell_start_;  // (cells + 1) first entry of each cell in cell_ids_
  std::vector<std::uint32_t> cell_fill_;   // (cells) scratch of the counting sort
  std::vector<std::uint32_t> cell_ids_;    // robot ids by cell
};

/// Probe keys, in the order the probe writes them.
inline constexpr const char* kOrcaWaitKeys[] = {"orca_waits.wait_robot_s",
                                                "orca_waits.empty_set_robot_s",
                                                "orca_waits.wait_last_quarter_robot_s",
                                                "orca_waits.waited_robots",
                                                "orca_waits.longest_wait_s",
                                                "orca_waits.last_wait_s",
                                                "orca_waits.mismatch_robot_steps"};

/// A ProbeFactory (campaign.hpp) that observes every simulation with OrcaWaits and writes
/// kOrcaWaitKeys into the record's probes. Costs OrcaWaits::observe() per step.
ProbeFactory orca_waits_probe();

}  // namespace swarmform::experiments
