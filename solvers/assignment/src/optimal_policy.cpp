#include "swarmform/assignment/optimal_policy.hpp"

#include <vector>

namespace swarmform::assignment {

void OptimalPolicy::initialise(const PolicyContext& ctx, SwarmState& state) {
  const std::size_t n = state.size();
  std::vector<Vec2> robots(n);
  for (std::size_t r = 0; r < n; ++r) robots[r] = state.position(r);
  assignment_ = assign_formation(robots, ctx.formation(), baseline_, engine_);
  for (std::size_t r = 0; r < n; ++r) state.set_goal(r, assignment_.goals[r], ctx.formation());
}

}  // namespace swarmform::assignment
