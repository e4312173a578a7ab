#include "swarmform/assignment/optimal_policy.hpp"

#include <vector>

namespace swarmform::assignment {

void OptimalPolicy::initialise(const PolicyContext& ctx, SwarmState& state) { solve(ctx, state); }

void OptimalPolicy::robots_changed(const PolicyContext& ctx, SwarmState& state) {
  solve(ctx, state);
}

void OptimalPolicy::formation_changed(const PolicyContext& ctx, SwarmState& state) {
  solve(ctx, state);
}

void OptimalPolicy::solve(const PolicyContext& ctx, SwarmState& state) {
  const std::size_t n = state.size();
  std::vector<Vec2> robots;
  std::vector<std::size_t> ids;  // robots taking part, in id order (all of them without faults)
  robots.reserve(n);
  ids.reserve(n);
  for (std::size_t r = 0; r < n; ++r)
    if (ctx.takes_part(static_cast<int>(r))) {
      robots.push_back(state.position(r));
      ids.push_back(r);
    }
  if (robots.empty()) return;
  assignment_ = assign_formation(robots, ctx.formation(), baseline_, engine_);
  for (std::size_t k = 0; k < ids.size(); ++k)
    state.set_goal(ids[k], assignment_.goals[k], ctx.formation());
}

}  // namespace swarmform::assignment
