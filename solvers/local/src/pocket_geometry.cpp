// The pocket geometry: the way out for a robot that stands in a pocket of stopped robots
// (pocket_exit: a pair of discs; way_round: a grid search around R), used by the local
// policy's drive target (local_policy.cpp).
#include <algorithm>
#include <cmath>

#include "rules_detail.hpp"
#include "swarmform/local/rules.hpp"

namespace swarmform::local {
using namespace rules_detail;  // NOLINT(google-build-using-namespace): private helpers

namespace {

// The disc margin of way_round's free cells [m]: its ways keep this far off the clearance.
constexpr double kGridMargin_m = 0.05;

// No disc's centre is nearer the segment a-b than its clearance less `slack` [m].
bool segment_clear(Vec2 a, Vec2 b, std::span<const SilentDisc> silent, double slack) {
  return std::none_of(silent.begin(), silent.end(), [&](const SilentDisc& s) {
    return distance_to_segment(a, b, s.w) < s.clearance_m - slack;
  });
}

// No disc's centre is nearer q than its clearance plus `margin` [m].
bool point_clear(Vec2 q, std::span<const SilentDisc> silent, double margin) {
  return std::none_of(silent.begin(), silent.end(),
                      [&](const SilentDisc& s) { return abs(q - s.w) < s.clearance_m + margin; });
}

}  // namespace

void PocketGrid::reserve() {
  const auto cells = static_cast<std::size_t>(kSide) * kSide;
  parent.resize(cells);
  steps.resize(cells);
  queue.resize(cells);
  free.resize(cells);
}

std::optional<Vec2> way_round(Vec2 at, Vec2 goal, std::span<const SilentDisc> silent,
                              PocketGrid& grid) {
  if (segment_clear(at, goal, silent, 0.0)) return std::nullopt;
  grid.reserve();
  constexpr int side = PocketGrid::kSide;
  constexpr double h = PocketGrid::kCell_m;
  auto centre = [&](int c) {
    return Vec2{at.x + (c % side - PocketGrid::kHalf) * h,
                at.y + (c / side - PocketGrid::kHalf) * h};
  };
  const int start = PocketGrid::kHalf * side + PocketGrid::kHalf;
  for (int c = 0; c < side * side; ++c) {
    grid.free[static_cast<std::size_t>(c)] =
        c == start || point_clear(centre(c), silent, kGridMargin_m) ? 1 : 0;
    grid.parent[static_cast<std::size_t>(c)] = -1;
  }
  // Breadth-first from R; the best cell minimises steps x h + its straight distance to the
  // goal over the cells whose straight way to the goal is clear. Cells are popped by steps,
  // so the search ends once steps x h alone exceeds the best.
  int head = 0, tail = 0, best = -1;
  double best_cost = INFINITY;
  grid.queue[static_cast<std::size_t>(tail++)] = start;
  grid.parent[static_cast<std::size_t>(start)] = start;
  grid.steps[static_cast<std::size_t>(start)] = 0;
  while (head < tail) {
    const int c = grid.queue[static_cast<std::size_t>(head++)];
    const double way = grid.steps[static_cast<std::size_t>(c)] * h;
    if (way > best_cost) break;
    const Vec2 q = centre(c);
    if (c != start && segment_clear(q, goal, silent, 0.0)) {
      const double cost = way + abs(goal - q);
      if (cost < best_cost) {
        best_cost = cost;
        best = c;
      }
      continue;  // a way from here needs no detour further on
    }
    const int x = c % side, y = c / side;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || x + dx < 0 || x + dx >= side || y + dy < 0 || y + dy >= side)
          continue;
        const int n = c + dy * side + dx;
        if (!grid.free[static_cast<std::size_t>(n)] ||
            grid.parent[static_cast<std::size_t>(n)] >= 0)
          continue;
        // No corner cutting: a diagonal step needs both cells beside it free.
        if (dx != 0 && dy != 0 &&
            (!grid.free[static_cast<std::size_t>(c + dx)] ||
             !grid.free[static_cast<std::size_t>(c + dy * side)]))
          continue;
        grid.parent[static_cast<std::size_t>(n)] = c;
        grid.steps[static_cast<std::size_t>(n)] = grid.steps[static_cast<std::size_t>(c)] + 1;
        grid.queue[static_cast<std::size_t>(tail++)] = n;
      }
  }
  if (best < 0) return std::nullopt;
  // The farthest cell of the way that R sees straight: walk from the best cell back to R and
  // keep the first one (nearest the best) with a clear segment from R. R stands against discs
  // (at its clearance, within contact tolerance): slack of the margin.
  // None seen straight: the cell next to R.
  int waypoint = best;
  while (waypoint != start && grid.parent[static_cast<std::size_t>(waypoint)] != start &&
         !segment_clear(at, centre(waypoint), silent, kGridMargin_m))
    waypoint = grid.parent[static_cast<std::size_t>(waypoint)];
  return centre(waypoint);
}

std::optional<Vec2> pocket_exit(Vec2 at, Vec2 goal, std::span<const SilentDisc> silent,
                                PocketGrid* grid, bool* went_round) {
  if (went_round != nullptr) *went_round = false;
  if (grid != nullptr) {
    const std::optional<Vec2> pair = pocket_exit(at, goal, silent);
    // The pair's way out runs along the pair (ORCA slides R along it): only its end point
    // must be clear.
    if (!pair || point_clear(*pair, silent, 0.0)) return pair;
    const std::optional<Vec2> round = way_round(at, goal, silent, *grid);
    if (went_round != nullptr) *went_round = round.has_value();
    return round ? round : pair;
  }
  auto against = [&](const SilentDisc& s) { return abs(s.w - at) < kAgainstDisc * s.clearance_m; };
  auto in_way = [&](const SilentDisc& s) {
    return distance_to_segment(at, goal, s.w) < s.clearance_m;
  };
  for (std::size_t a = 0; a < silent.size(); ++a) {
    const SilentDisc& A = silent[a];
    if (!against(A)) continue;
    for (std::size_t b = a + 1; b < silent.size(); ++b) {
      const SilentDisc& B = silent[b];
      const double gap = abs(B.w - A.w);
      if (!against(B) || gap >= A.clearance_m + B.clearance_m || gap <= 0.0) continue;
      if (!in_way(A) && !in_way(B)) continue;
      const Vec2 along = (B.w - A.w) / gap;  // from A to B
      Vec2 out{-along.y, along.x};           // perpendicular, turned to R's side
      if (dot(at - A.w, out) < 0.0) out = -1.0 * out;
      const Vec2 past_a = A.w - 1.25 * A.clearance_m * along + A.clearance_m * out;
      const Vec2 past_b = B.w + 1.25 * B.clearance_m * along + B.clearance_m * out;
      const double via_a = abs(past_a - at) + abs(goal - past_a);
      const double via_b = abs(past_b - at) + abs(goal - past_b);
      return via_a <= via_b ? past_a : past_b;
    }
  }
  return std::nullopt;
}

}  // namespace swarmform::local
