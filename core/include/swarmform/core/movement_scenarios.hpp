#pragma once
/// \file movement_scenarios.hpp
/// The two reference movement scenarios of shared/bench/reference-scenarios.md, shared by the
/// benchmarks and the tests (and usable from the CLI), plus a policy that drives each robot to
/// a fixed world point. The start positions come from core/start_geometry.hpp (formation-N:
/// disc_start() with DiscSampling::PolarTurn and DiscRadiusRule::FormationBench; circle-N:
/// circle_start()), the one home of start geometry.
///  - formation-N: N robots uniform in a disc of radius max(5, 0.9 sqrt(N)) m centred at
///    (0, -1.4), minimum centre distance 0.65 m (rejection sampling, own RNG); robot k heads
///    for x = (k mod 10 - 4.5) 1.4, y = -floor(k / 10) 1.4 (arbitrary assignment, many crossings).
///  - circle-N: robot i at angle 2 pi i / N on a circle of radius max(10, N / (2 pi)) m,
///    heading for the antipode.
#include <cstdint>
#include <string_view>
#include <vector>

#include "swarmform/core/simulation.hpp"
#include "swarmform/core/start_geometry.hpp"

namespace swarmform {

/// Start positions and per-robot world goals of a movement scenario.
struct MovementScenario {
  InitialConfiguration initial;
  std::vector<Vec2> goals;  ///< (robots) [m]
  long steps = 0;           ///< run length of the reference protocol [physics steps]
};

/// formation-N with the given seed (positions drawn with swarmform::Rng).
MovementScenario formation_scenario(int robots, std::uint64_t seed);
/// circle-N (deterministic).
MovementScenario circle_scenario(int robots);
/// "formation" or "circle"; throws std::invalid_argument otherwise.
MovementScenario movement_scenario(std::string_view name, int robots, std::uint64_t seed);

/// Drives every robot to a fixed world point; the desired place is reported as (0, 0), so the
/// convergence detector never fires (benchmarks run a fixed number of steps).
class WorldGoalPolicy final : public GoalPolicy {
 public:
  explicit WorldGoalPolicy(std::vector<Vec2> goals) : goals_(std::move(goals)) {}
  double sensing_radius() const override { return 0.0; }
  void initialise(const PolicyContext& ctx, PolicyWriter& out) override;
  void update(int, const PolicyContext&, PolicyWriter&) override {}

 private:
  std::vector<Vec2> goals_;
};

}  // namespace swarmform
