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
  // Robots stopped by a fault are static discs: a place closer than two radii to one cannot be
  // held, so a central planner told of the stop assigns around it (issue 9: without this the
  // re-solve sent robots to blocked last-row places and the run timed out).
  std::vector<Vec2> obstacles;
  for (std::size_t r = 0; r < n; ++r)
    if (ctx.is_obstacle(static_cast<int>(r))) obstacles.push_back(state.position(r));
  assignment_ = obstacles.empty() ? assign_formation(robots, ctx.formation(), baseline_, engine_)
                                  : assign_formation_avoiding(robots, ctx.formation(), obstacles,
                                                              2.0 * ctx.params().robot_radius_m,
                                                              baseline_, engine_);
  for (std::size_t k = 0; k < ids.size(); ++k)
    state.set_goal(ids[k], assignment_.goals[k], ctx.formation());
}

}  // namespace swarmform::assignment
