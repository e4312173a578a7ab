// RowFillTimes (row_filling.hpp).
#include "swarmform/experiments/row_filling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace swarmform::experiments {

RowFillTimes::RowFillTimes(int columns, double epsilon_m)
    : columns_(columns),
      epsilon2_(epsilon_m * epsilon_m),
      in_place_since_(std::numeric_limits<double>::quiet_NaN()) {
  if (columns < 1) throw std::invalid_argument("RowFillTimes: columns must be >= 1");
  if (!(epsilon_m > 0.0) || !std::isfinite(epsilon_m))
    throw std::invalid_argument("RowFillTimes: epsilon_m must be > 0");
}

void RowFillTimes::observe(double t, const SwarmState& state,
                           const std::vector<std::uint8_t>* takes_part) {
  const std::size_t n = state.size();
  auto counts = [&](std::size_t r) { return takes_part == nullptr || (*takes_part)[r] != 0; };
  long robots = 0;
  for (std::size_t r = 0; r < n; ++r) robots += counts(r) ? 1 : 0;
  const long rows = (robots + columns_ - 1) / columns_;
  // A new n_r (robots joined or left) starts every row count afresh.
  if (rows != static_cast<long>(since_.size())) {
    since_.assign(static_cast<std::size_t>(rows), std::numeric_limits<double>::quiet_NaN());
    in_place_since_ = std::numeric_limits<double>::quiet_NaN();
  }
  filled_.assign(static_cast<std::size_t>(rows) * static_cast<std::size_t>(columns_), 0);
  bool all_within = true;
  for (std::size_t r = 0; r < n; ++r) {
    if (!counts(r)) continue;
    const double dx = state.goal_x[r] - state.x[r], dy = state.goal_y[r] - state.y[r];
    const bool within = dx * dx + dy * dy <= epsilon2_;
    const int i = state.goal_i[r], j = state.goal_j[r];
    const bool inside = i >= 0 && i < rows && j >= 0 && j < columns_;
    all_within = all_within && within && inside;
    if (!inside) continue;
    if (within)
      filled_[static_cast<std::size_t>(i) * static_cast<std::size_t>(columns_) +
              static_cast<std::size_t>(j)] = 1;
  }
  int full = 0;
  while (full < rows) {
    const auto begin =
        filled_.begin() + static_cast<std::ptrdiff_t>(full) * static_cast<std::ptrdiff_t>(columns_);
    if (!std::all_of(begin, begin + columns_, [](std::uint8_t f) { return f != 0; })) break;
    ++full;
  }
  full_rows_ = full;
  if (!(all_within && full >= rows - 1))
    in_place_since_ = std::numeric_limits<double>::quiet_NaN();
  else if (std::isnan(in_place_since_))
    in_place_since_ = t;
  for (int k = 1; k <= static_cast<int>(rows); ++k) {
    double& since = since_[static_cast<std::size_t>(k - 1)];
    if (k > full)
      since = std::numeric_limits<double>::quiet_NaN();
    else if (std::isnan(since))
      since = t;
  }
}

double RowFillTimes::full_since(int k) const {
  if (k < 1 || k > rows()) return std::numeric_limits<double>::quiet_NaN();
  return since_[static_cast<std::size_t>(k - 1)];
}

}  // namespace swarmform::experiments
