#include "swarmform/core/movement_scenarios.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "swarmform/core/rng.hpp"
#include "swarmform/core/start_geometry.hpp"

namespace swarmform {

MovementScenario formation_scenario(int robots, std::uint64_t seed) {
  if (robots < 1) throw std::invalid_argument("formation scenario: robots must be >= 1");
  MovementScenario s;
  DiscStartOptions o;
  o.centre = {0.0, -1.4};
  o.min_separation_m = 0.65;
  o.radius_m = disc_radius(DiscRadiusRule::FormationBench, robots, o.min_separation_m);
  o.sampling = DiscSampling::PolarTurn;
  o.growth = DiscGrowth::Fixed;  // the radius rule leaves room (packing ~0.13): never hit
  o.attempts = 100000000;
  Rng rng(seed);
  s.initial.positions = disc_start(rng, robots, o).positions;
  for (int k = 0; k < robots; ++k) s.goals.push_back({(k % 10 - 4.5) * 1.4, -(k / 10) * 1.4});
  s.steps = robots <= 200 ? 3600 : robots <= 1000 ? 1600 : 240;
  return s;
}

MovementScenario circle_scenario(int robots) {
  if (robots < 1) throw std::invalid_argument("circle scenario: robots must be >= 1");
  MovementScenario s;
  const double radius = std::max(10.0, robots * 1.0 / (2.0 * std::numbers::pi));
  s.initial.positions = circle_start(robots, radius);
  for (const Vec2& p : s.initial.positions) s.goals.push_back(-p);
  s.steps = robots <= 1000 ? 3600 : 800;
  return s;
}

MovementScenario movement_scenario(std::string_view name, int robots, std::uint64_t seed) {
  if (name == "formation") return formation_scenario(robots, seed);
  if (name == "circle") return circle_scenario(robots);
  throw std::invalid_argument("movement scenario '" + std::string(name) +
                              "' is unknown: allowed formation, circle");
}

void WorldGoalPolicy::initialise(const PolicyContext& ctx, PolicyWriter& out) {
  if (goals_.size() != static_cast<std::size_t>(out.robots()))
    throw std::invalid_argument("WorldGoalPolicy: goal count differs from robot count");
  // Place (0, 0) as before, then the world goal itself (set_goal's world position replaced).
  for (std::size_t r = 0; r < goals_.size(); ++r) {
    const int k = static_cast<int>(r);
    out.set_goal(k, Place{0, 0});
    out.set_world_goal(k, goals_[r]);
  }
  (void)ctx;
}

}  // namespace swarmform
