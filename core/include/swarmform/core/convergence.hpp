#pragma once
/// \file convergence.hpp
/// Convergence detection shared by every policy (thesis section 2.3.1: "the first n_r - 1 rows
/// completely filled and the last row possibly only partially").
///
/// A run converges at the first time t_c from which, for `hold_s` seconds without a break,
/// (a) every robot is within epsilon of its desired place and (b) the desired places form a
/// valid end configuration: all distinct, valid, rows 0..n_r-2 full and the rest in row
/// n_r - 1, n_r = ceil(n / n_c). The reported convergence time is t_c (the start of the hold).
/// Failures are labelled: timeout (time limit reached), deadlock (no desired place changed and
/// the total distance to the goals fell by less than `progress_m` for `stall_window_s`), and
/// oscillation (the same set of desired places recurred `oscillation_repeats` times within the
/// stall window while not converging).
#include <cstdint>
#include <string_view>
#include <vector>

#include "swarmform/core/formation.hpp"

namespace swarmform {

struct SwarmState;

/// Parameters of the detector.
struct ConvergenceParams {
  double epsilon_m = 0.1;        ///< robot-to-place distance counted as reached [m], > 0
  double hold_s = 2.0;           ///< the condition must hold this long [s], >= 0
  double stall_window_s = 60.0;  ///< no-progress window for deadlock [s], > 0
  double progress_m = 0.05;      ///< progress below this in the window is a stall [m], > 0
  int oscillation_repeats = 8;   ///< recurrences of one goal set counted as cycling, >= 2
  /// Throws std::invalid_argument naming the field and range.
  void validate() const;
};

/// How a run ended.
enum class RunLabel { Converged, Timeout, Deadlock, Oscillation, Running };
/// "converged", "timeout", "deadlock", "oscillation", "running".
std::string_view to_string(RunLabel label);

struct RunOutcome {
  RunLabel label = RunLabel::Running;
  double convergence_time_s = 0.0;  ///< t_c when converged, else NaN-free 0 [s]
  bool converged() const { return label == RunLabel::Converged; }
};

/// True when `goals` (one place per robot) is a valid end configuration for n_c columns.
bool is_valid_end_configuration(const std::vector<int>& goal_i, const std::vector<int>& goal_j,
                                int columns);

/// Stateful detector fed once per physics step.
class ConvergenceDetector {
 public:
  ConvergenceDetector(const ConvergenceParams& params, int columns, std::size_t robots);
  /// Tells the detector the desired places changed (recheck validity, log the goal set).
  void goals_changed(const SwarmState& state);
  /// Feeds the state after the step ending at time t. Returns true once the run should stop.
  bool observe(const SwarmState& state, double t);
  /// Ends the run at the time limit: label timeout unless already decided.
  void finish_at_limit(double t);
  const RunOutcome& outcome() const { return outcome_; }

 private:
  ConvergenceParams params_;
  int columns_;
  bool goals_valid_ = false;
  bool holding_ = false;
  double hold_start_ = 0.0;
  RunOutcome outcome_;
  // Stall / oscillation bookkeeping.
  double window_start_ = 0.0;
  double window_start_distance_ = -1.0;
  bool goals_changed_in_window_ = false;
  bool pending_hash_ = false;
  std::vector<std::uint8_t> used_scratch_;
  std::vector<std::uint64_t> recent_goal_hashes_;
  std::vector<double> recent_goal_times_;
};

}  // namespace swarmform
