#include "swarmform/assignment/random_series.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "swarmform/core/rng.hpp"

namespace swarmform::assignment {

RandomSeriesInstance random_series_instance(int n, std::uint64_t seed) {
  if (n < 0)
    throw std::invalid_argument("random_series_instance: n = " + std::to_string(n) + " < 0");
  constexpr double kMinDistance = 0.6;
  RandomSeriesInstance inst;
  inst.formation.origin = {0.0, 0.0};
  inst.formation.column_dir = {0.0, 1.0};
  inst.formation.spacing_m = 1.4;
  inst.formation.columns = 10;
  inst.centre = {0.0, inst.formation.spacing_m};  // middle of row 1 (b1 = +y)
  Rng rng(seed);
  double radius = rng.uniform(5.0, 20.0);
  const double crowded = kMinDistance * std::sqrt(static_cast<double>(n));
  if (radius < crowded) radius = crowded;

  // Uniform grid of cell kMinDistance: a conflicting point lies in the 3 x 3 cells around.
  // The map is only looked up (never iterated), so its order cannot leak into the result.
  std::unordered_map<long long, std::vector<int>> grid;
  auto cell_key = [](long long cx, long long cy) { return cx * 1000003LL + cy; };
  auto cell_of = [](double v) { return static_cast<long long>(std::floor(v / kMinDistance)); };
  inst.robots.reserve(static_cast<std::size_t>(n));
  long rejections = 0;
  while (static_cast<int>(inst.robots.size()) < n) {
    const double dx = rng.uniform(-radius, radius);
    const double dy = rng.uniform(-radius, radius);
    if (dx * dx + dy * dy > radius * radius) continue;  // outside the disc: not a rejection
    const Vec2 q{inst.centre.x + dx, inst.centre.y + dy};
    const long long cx = cell_of(q.x), cy = cell_of(q.y);
    bool ok = true;
    for (long long a = cx - 1; a <= cx + 1 && ok; ++a)
      for (long long b = cy - 1; b <= cy + 1 && ok; ++b) {
        const auto it = grid.find(cell_key(a, b));
        if (it == grid.end()) continue;
        for (const int k : it->second)
          if (abs_sq(inst.robots[static_cast<std::size_t>(k)] - q) < kMinDistance * kMinDistance) {
            ok = false;
            break;
          }
      }
    if (!ok) {
      if (++rejections % 20000 == 0) radius *= 1.05;
      continue;
    }
    rejections = 0;
    grid[cell_key(cx, cy)].push_back(static_cast<int>(inst.robots.size()));
    inst.robots.push_back(q);
  }
  inst.radius_m = radius;
  return inst;
}

}  // namespace swarmform::assignment
