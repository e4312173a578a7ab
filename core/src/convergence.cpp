#include "swarmform/core/convergence.hpp"

#include <algorithm>
#include <cmath>

#include "swarmform/core/swarm_state.hpp"
#include "validate.hpp"

namespace swarmform {

void ConvergenceParams::validate() const {
  detail::require_positive("convergence.epsilon_m", epsilon_m);
  detail::require_range("convergence.hold_s", hold_s, 0.0, 1e6, false);
  detail::require_positive("convergence.stall_window_s", stall_window_s);
  detail::require_positive("convergence.progress_m", progress_m);
  if (oscillation_repeats < 2 || oscillation_repeats > 1000000)
    detail::reject("convergence.oscillation_repeats", "integers [2, 1000000]", oscillation_repeats);
}

std::string_view to_string(RunLabel label) {
  switch (label) {
    case RunLabel::Converged:
      return "converged";
    case RunLabel::Timeout:
      return "timeout";
    case RunLabel::Deadlock:
      return "deadlock";
    case RunLabel::Oscillation:
      return "oscillation";
    case RunLabel::Running:
      break;
  }
  return "running";
}

namespace {
/// Goal-set changes remembered for the oscillation test.
constexpr std::size_t kGoalLog = 256;

// Validity check with caller-owned scratch (no allocation once `used` has grown).
bool valid_end_configuration(const std::vector<int>& goal_i, const std::vector<int>& goal_j,
                             int columns, std::vector<std::uint8_t>& used) {
  const std::size_t n = goal_i.size();
  if (n == 0) return true;
  const auto nc = static_cast<std::size_t>(columns);
  const std::size_t rows = (n + nc - 1) / nc;  // n_r = ceil(n / n_c)
  used.assign(rows * nc, 0);
  for (std::size_t r = 0; r < n; ++r) {
    const int i = goal_i[r], j = goal_j[r];
    if (i < 0 || j < 0 || j >= columns || static_cast<std::size_t>(i) >= rows) return false;
    auto& u = used[static_cast<std::size_t>(i) * nc + static_cast<std::size_t>(j)];
    if (u) return false;  // a place claimed twice
    u = 1;
  }
  // Distinct places within rows 0..n_r-1: rows 0..n_r-2 must all be used (the last row then
  // holds exactly the remaining robots).
  for (std::size_t k = 0; k < (rows - 1) * nc; ++k)
    if (!used[k]) return false;
  return true;
}
}  // namespace

bool is_valid_end_configuration(const std::vector<int>& goal_i, const std::vector<int>& goal_j,
                                int columns) {
  std::vector<std::uint8_t> used;
  return valid_end_configuration(goal_i, goal_j, columns, used);
}

ConvergenceDetector::ConvergenceDetector(const ConvergenceParams& params, int columns,
                                         std::size_t robots)
    : params_(params), columns_(columns) {
  used_scratch_.reserve(robots + static_cast<std::size_t>(columns));
  recent_goal_hashes_.reserve(kGoalLog + 1);  // bounded log: never grows past this
  recent_goal_times_.reserve(kGoalLog + 1);
}

namespace {
std::uint64_t hash_goals(const SwarmState& s) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (std::size_t r = 0; r < s.size(); ++r) {
    h = (h ^ static_cast<std::uint32_t>(s.goal_i[r])) * 0x100000001B3ull;
    h = (h ^ static_cast<std::uint32_t>(s.goal_j[r])) * 0x100000001B3ull;
  }
  return h;
}
}  // namespace

void ConvergenceDetector::goals_changed(const SwarmState& state) {
  goals_valid_ = valid_end_configuration(state.goal_i, state.goal_j, columns_, used_scratch_);
  goals_changed_in_window_ = true;
  pending_hash_ = true;
  (void)state;
}

bool ConvergenceDetector::observe(const SwarmState& state, double t) {
  if (outcome_.label != RunLabel::Running) return true;
  // Everyone within epsilon of its desired place?
  bool all_reached = goals_valid_;
  double total_distance = 0.0;
  const double eps2 = params_.epsilon_m * params_.epsilon_m;
  for (std::size_t r = 0; r < state.size(); ++r) {
    const double dx = state.goal_x[r] - state.x[r], dy = state.goal_y[r] - state.y[r];
    const double d2 = dx * dx + dy * dy;
    if (d2 > eps2) all_reached = false;
    total_distance += std::sqrt(d2);
  }
  if (all_reached) {
    if (!holding_) {
      holding_ = true;
      hold_start_ = t;
    }
    if (t - hold_start_ >= params_.hold_s - 1e-9) {
      outcome_.label = RunLabel::Converged;
      outcome_.convergence_time_s = hold_start_;
      return true;
    }
  } else {
    holding_ = false;
  }
  // Oscillation: the same goal set recurring many times within the stall window.
  if (pending_hash_) {
    pending_hash_ = false;
    const std::uint64_t h = hash_goals(state);
    while (!recent_goal_times_.empty() && t - recent_goal_times_.front() > params_.stall_window_s) {
      recent_goal_times_.erase(recent_goal_times_.begin());
      recent_goal_hashes_.erase(recent_goal_hashes_.begin());
    }
    const auto repeats = std::count(recent_goal_hashes_.begin(), recent_goal_hashes_.end(), h);
    if (recent_goal_hashes_.size() >= kGoalLog) {  // bounded memory
      recent_goal_times_.erase(recent_goal_times_.begin());
      recent_goal_hashes_.erase(recent_goal_hashes_.begin());
    }
    recent_goal_hashes_.push_back(h);
    recent_goal_times_.push_back(t);
    if (repeats + 1 >= params_.oscillation_repeats && !holding_) {
      outcome_.label = RunLabel::Oscillation;
      return true;
    }
  }
  // Deadlock: no desired place changed and no progress towards the goals over a window.
  if (window_start_distance_ < 0.0) {
    window_start_ = t;
    window_start_distance_ = total_distance;
    goals_changed_in_window_ = false;
  } else if (t - window_start_ >= params_.stall_window_s) {
    if (!goals_changed_in_window_ && !holding_ &&
        window_start_distance_ - total_distance < params_.progress_m) {
      outcome_.label = RunLabel::Deadlock;
      return true;
    }
    window_start_ = t;
    window_start_distance_ = total_distance;
    goals_changed_in_window_ = false;
  }
  return false;
}

void ConvergenceDetector::finish_at_limit(double t) {
  (void)t;
  if (outcome_.label == RunLabel::Running) outcome_.label = RunLabel::Timeout;
}

}  // namespace swarmform
