#include "swarmform/assignment/cost_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace swarmform::assignment {

namespace {
/// The inputs of a squared-distance cost: as many places as robots, every position finite.
/// Throws std::invalid_argument naming `who` (the stored matrix and the computed costs share it).
void check_positions(const char* who, std::span<const Vec2> robots, std::span<const Vec2> places) {
  if (robots.size() != places.size())
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(robots.size()) +
                                " robots but " + std::to_string(places.size()) + " places");
  for (std::size_t r = 0; r < robots.size(); ++r)
    if (!std::isfinite(robots[r].x) || !std::isfinite(robots[r].y))
      throw std::invalid_argument("robot " + std::to_string(r) + " has a non-finite position");
  for (std::size_t p = 0; p < places.size(); ++p)
    if (!std::isfinite(places[p].x) || !std::isfinite(places[p].y))
      throw std::invalid_argument("place " + std::to_string(p) + " has a non-finite position");
}
}  // namespace

void CostMatrix::validate() const {
  std::vector<unsigned char> column_allowed(n_, 0);
  for (std::size_t r = 0; r < n_; ++r) {
    bool row_allowed = false;
    for (std::size_t p = 0; p < n_; ++p) {
      const double c = (*this)(r, p);
      if (c == kForbidden) continue;
      if (!std::isfinite(c) || c < 0.0) {
        std::ostringstream s;
        s.precision(17);
        s << "cost (" << r << ", " << p << ") = " << c
          << " is invalid: costs must be finite and >= 0, or kForbidden (+inf)";
        throw std::invalid_argument(s.str());
      }
      row_allowed = true;
      column_allowed[p] = 1;
    }
    if (!row_allowed)
      throw std::invalid_argument("cost row " + std::to_string(r) + " has no allowed column");
  }
  for (std::size_t p = 0; p < n_; ++p)
    if (!column_allowed[p])
      throw std::invalid_argument("cost column " + std::to_string(p) + " has no allowed row");
}

CostMatrix squared_distance_costs(std::span<const Vec2> robots, std::span<const Vec2> places) {
  check_positions("squared_distance_costs", robots, places);
  const std::size_t n = robots.size();
  CostMatrix c(n);
  for (std::size_t r = 0; r < n; ++r) {
    double* row = c.row(r).data();
    const Vec2 q = robots[r];
    for (std::size_t p = 0; p < n; ++p) {
      const double dx = places[p].x - q.x;
      const double dy = places[p].y - q.y;
      row[p] = dx * dx + dy * dy;  // -ffp-contract=off: no FMA, same bits everywhere
    }
  }
  return c;
}

double assignment_cost(const CostMatrix& costs, std::span<const int> column_of_row) {
  double sum = 0.0;
  for (std::size_t r = 0; r < column_of_row.size(); ++r)
    sum += costs(r, static_cast<std::size_t>(column_of_row[r]));
  return sum;
}

bool is_perfect_matching(std::size_t n, std::span<const int> column_of_row) {
  if (column_of_row.size() != n) return false;
  std::vector<unsigned char> used(n, 0);
  for (const int p : column_of_row) {
    if (p < 0 || static_cast<std::size_t>(p) >= n || used[static_cast<std::size_t>(p)])
      return false;
    used[static_cast<std::size_t>(p)] = 1;
  }
  return true;
}

double dual_lower_bound(const CostMatrix& costs, std::span<const double> v) {
  const std::size_t n = costs.size();
  double bound = 0.0;
  for (std::size_t p = 0; p < n; ++p) bound += v[p];
  for (std::size_t r = 0; r < n; ++r) {
    const double* row = costs.row(r).data();
    double best = kForbidden;
    for (std::size_t p = 0; p < n; ++p) {
      const double d = row[p] - v[p];
      if (d < best) best = d;
    }
    bound += best;
  }
  return bound;
}

GeometricCosts::GeometricCosts(std::span<const Vec2> robots, std::span<const Vec2> places)
    : robots_(robots.begin(), robots.end()), places_(places.begin(), places.end()) {
  check_positions("GeometricCosts", robots, places);
  row_.resize(robots_.size());
}

std::span<const double> GeometricCosts::row(std::size_t r) const {
  const std::size_t n = robots_.size();
  const Vec2 q = robots_[r];
  for (std::size_t p = 0; p < n; ++p) {
    const double dx = places_[p].x - q.x;
    const double dy = places_[p].y - q.y;
    row_[p] = dx * dx + dy * dy;  // the bits of squared_distance_costs
  }
  return row_;
}

double GeometricCosts::max_cost() const {
  double m = 0.0;
  const std::size_t n = robots_.size();
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t p = 0; p < n; ++p) m = std::max(m, (*this)(r, p));
  return m;
}

double assignment_cost(const GeometricCosts& costs, std::span<const int> column_of_row) {
  double sum = 0.0;
  for (std::size_t r = 0; r < column_of_row.size(); ++r)
    sum += costs(r, static_cast<std::size_t>(column_of_row[r]));
  return sum;
}

double dual_lower_bound(const GeometricCosts& costs, std::span<const double> v) {
  const std::size_t n = costs.size();
  double bound = 0.0;
  for (std::size_t p = 0; p < n; ++p) bound += v[p];
  for (std::size_t r = 0; r < n; ++r) {
    double best = kForbidden;
    for (std::size_t p = 0; p < n; ++p) best = std::min(best, costs(r, p) - v[p]);
    bound += best;
  }
  return bound;
}

}  // namespace swarmform::assignment
