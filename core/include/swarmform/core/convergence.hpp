#pragma once
/// \file convergence.hpp
/// Convergence detection shared by every policy (thesis section 2.3.1: "the first n_r - 1 rows
/// completely filled and the last row possibly only partially").
///
/// End test (`ConvergenceParams::end_test`):
///  - Text (default): a run converges at the first time t_c from which, for `hold_s` seconds
///    without a break, (a) every robot is within epsilon of its desired place and (b) the
///    desired places form a valid end configuration: all distinct, valid, rows 0..n_r-2 full
///    and the rest in row n_r - 1, n_r = ceil(n / n_c). The reported time is t_c, the start of
///    the hold.
///  - Engine (houskan/swarm `AMasterController::Tick`): the first time at which every robot's
///    own status says it has arrived (GoalPolicy::settled(): the local method's C or FULL), no
///    hold. (a) and (b) are required as well, so a run never "converges" into an invalid
///    configuration.
///
/// A label other than `converged` needs proof (design note, core/README.md "Convergence"):
///  - timeout: the time limit was reached;
///  - deadlock (an early stop; the state, not the goals): for `stall_window_s` no robot moved more
///    than `still_m` from where it stood when the window began, whatever the goals, statuses
///    and headings do -- the swarm stands still for 20 times the method's longest delay
///    (d_F = 2.8 s). Goals that flip while nobody moves (robots turning in place towards a goal
///    that changes back before they can drive) are a frozen swarm, not progress;
///  - oscillation: never an early stop. A run that reaches the time limit while its set of
///    desired places recurred at least `oscillation_repeats` times within the last
///    `stall_window_s` is labelled oscillation instead of timeout (a note on a timed-out run):
///    robots that move back and forth (a frozen swarm is a deadlock first).
/// Earlier versions stopped at the eighth recurrence of a goal set; that stopped runs which
/// would have converged (7 of 9 such runs converged when left alone).
#include <cstdint>
#include <string_view>
#include <vector>

#include "swarmform/core/formation.hpp"
#include "swarmform/core/rule_choice.hpp"

namespace swarmform {

struct SwarmState;

/// Parameters of the detector.
struct ConvergenceParams {
  double epsilon_m = 0.1;        ///< robot-to-place distance counted as reached [m], > 0
  double hold_s = 2.0;           ///< end_test Text: the condition must hold this long [s], >= 0
  double stall_window_s = 60.0;  ///< deadlock / oscillation window [s], > 0
  /// deadlock: a robot that ends a window within this distance of where it began it has not
  /// moved [m], (0, 1]. 1 cm: well above rounding and the creep of a jammed robot under the
  /// least-violation ORCA (mm in a minute), well below a place spacing.
  double still_m = 0.01;
  int oscillation_repeats = 8;             ///< recurrences of one goal set counted as cycling, >= 2
  RuleChoice end_test = RuleChoice::Text;  ///< Text: epsilon + hold; Engine: statuses, no hold
  /// Throws std::invalid_argument naming the field and range.
  void validate() const;
};

/// How a run ended.
enum class RunLabel { Converged, Timeout, Deadlock, Oscillation, Running };
/// "converged", "timeout", "deadlock", "oscillation", "running".
std::string_view to_string(RunLabel label);

struct RunOutcome {
  RunLabel label = RunLabel::Running;
  double convergence_time_s = 0.0;  ///< t_c when converged, else 0 [s]
  bool converged() const { return label == RunLabel::Converged; }
};

/// True when `goals` (one place per robot) is a valid end configuration for n_c columns.
bool is_valid_end_configuration(const std::vector<int>& goal_i, const std::vector<int>& goal_j,
                                int columns);

/// Stateful detector fed once per physics step. Cost O(n) per observe(); no allocation after
/// construction.
class ConvergenceDetector {
 public:
  ConvergenceDetector(const ConvergenceParams& params, int columns, std::size_t robots);
  /// Tells the detector the desired places changed (recheck validity, log the goal set).
  void goals_changed(const SwarmState& state);
  /// Feeds the state after the step ending at time t; `settled` is GoalPolicy::settled()
  /// (used by end_test Engine only). Returns true once the run should stop.
  bool observe(const SwarmState& state, double t, bool settled = true);
  /// Counts only the robots with a non-zero entry in `*mask` (robots, kept alive by the caller;
  /// nullptr = every robot): the end configuration is then the one of their count (injected
  /// faults, faults.hpp). Allocates its scratch once here.
  void set_participants(const std::vector<std::uint8_t>* mask);
  /// Starts over after an injected fault: no hold, no deadlock window, no goal-set log, outcome
  /// Running. Keeps the participants mask. No allocation.
  void restart();
  /// Ends the run at the time limit: timeout, or oscillation when the goal set was cycling in
  /// the last stall window; unchanged if already decided.
  void finish_at_limit(double t);
  const RunOutcome& outcome() const { return outcome_; }

 private:
  void start_window(const SwarmState& state, double t);

  ConvergenceParams params_;
  int columns_;
  bool goals_valid_ = false;
  bool holding_ = false;
  double hold_start_ = 0.0;
  RunOutcome outcome_;
  // Deadlock: positions at the start of the current window.
  bool window_open_ = false;
  double window_start_ = 0.0;
  bool moved_in_window_ = false;
  std::vector<double> anchor_x_, anchor_y_;
  // Oscillation note: recent goal-set hashes and their times (bounded).
  bool pending_hash_ = false;
  bool cycling_ = false;  // the last logged goal set recurred oscillation_repeats times
  std::vector<std::uint8_t> used_scratch_;
  const std::vector<std::uint8_t>* participants_ = nullptr;  // nullptr: every robot
  std::vector<int> part_i_, part_j_;  // the participants' goals (scratch of goals_changed)
  std::vector<std::uint64_t> recent_goal_hashes_;
  std::vector<double> recent_goal_times_;
};

}  // namespace swarmform
