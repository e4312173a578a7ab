// Integration tests of the optimal baseline in the full simulation (thesis section 2.2): one
// assignment at t = 0, then the core's movement until the shared detector reports convergence.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmform/assignment/optimal_policy.hpp"
#include "swarmform/assignment/random_series.hpp"
#include "swarmform/core/convergence.hpp"
#include "swarmform/core/simulation.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::assignment;

struct OptimalRun {
  SimulationResult result;
  std::vector<Vec2> final_positions;
  std::vector<Place> final_goals;
  FormationAssignment assignment;
};

OptimalRun run_optimal(int n, std::uint64_t seed, Baseline baseline, Engine engine) {
  const RandomSeriesInstance inst = random_series_instance(n, seed);
  const FormationSpace space(inst.formation);
  SimulationParams params;  // Table 2.1 defaults
  InitialConfiguration initial;
  initial.positions = inst.robots;
  OptimalPolicy policy(baseline, engine);
  Simulation sim(space, params, initial, policy, seed);
  OptimalRun out;
  out.result = sim.run();
  for (std::size_t r = 0; r < sim.state().size(); ++r) {
    out.final_positions.push_back(sim.state().position(r));
    out.final_goals.push_back(sim.state().goal(r));
  }
  out.assignment = policy.assignment();
  EXPECT_EQ(policy.assignment_cost_m2(), out.assignment.cost_m2);
  EXPECT_GE(policy.solve_time_s(), 0.0);
  // The runner reads them through the policy interface (GoalPolicy::run_metrics()).
  const PolicyRunMetrics metrics = static_cast<const GoalPolicy&>(policy).run_metrics();
  EXPECT_EQ(metrics.assignment_cost_m2, out.assignment.cost_m2);
  EXPECT_EQ(metrics.solve_time_s, policy.solve_time_s());
  RobotAnnotation none;
  EXPECT_FALSE(static_cast<const GoalPolicy&>(policy).annotate(0, none));
  // The goals in the state are the assignment's, and nothing changed them after t = 0.
  EXPECT_EQ(out.final_goals.size(), out.assignment.goals.size());
  for (std::size_t r = 0; r < out.final_goals.size(); ++r)
    EXPECT_EQ(out.final_goals[r], out.assignment.goals[r]) << "robot " << r;
  EXPECT_EQ(out.result.goal_changes, 0);
  // Every robot within epsilon of its place at the end.
  for (std::size_t r = 0; r < out.final_positions.size(); ++r)
    EXPECT_LE(abs(out.final_positions[r] - space.to_world(out.final_goals[r])),
              params.convergence.epsilon_m)
        << "robot " << r;
  return out;
}

TEST(OptimalPolicy, FortyOneRobotsConvergeWithoutPenetration) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const OptimalRun run = run_optimal(41, seed, Baseline::RowMajor, Engine::Glpk);
    EXPECT_TRUE(run.result.outcome.converged())
        << to_string(run.result.outcome.label) << " seed " << seed;
    EXPECT_GT(run.result.outcome.convergence_time_s, 0.0);
    EXPECT_LE(run.result.deepest_penetration_m, 0.002) << "seed " << seed;
    EXPECT_LE(run.result.residual_penetration_m, 0.002) << "seed " << seed;
    EXPECT_GT(run.result.longest_path_m, 0.0);
    std::vector<int> gi, gj;
    for (const Place p : run.final_goals) {
      gi.push_back(p.i);
      gj.push_back(p.j);
    }
    EXPECT_TRUE(is_valid_end_configuration(gi, gj, 10));
  }
}

TEST(OptimalPolicy, EnginesGiveTheSameRunAndBaselinesConverge) {
  // Both engines are exact; on a generic instance the optimum is unique, so the runs coincide.
  const OptimalRun glpk = run_optimal(41, 7, Baseline::RowMajor, Engine::Glpk);
  const OptimalRun exact = run_optimal(41, 7, Baseline::RowMajor, Engine::Exact);
  EXPECT_EQ(glpk.final_goals, exact.final_goals);
  EXPECT_EQ(glpk.result.outcome.convergence_time_s, exact.result.outcome.convergence_time_s);
  for (const Baseline b : {Baseline::LastRowFree, Baseline::Bottleneck}) {
    const OptimalRun run = run_optimal(41, 7, b, Engine::Exact);
    EXPECT_TRUE(run.result.outcome.converged()) << to_string(b);
    EXPECT_LE(run.result.deepest_penetration_m, 0.002) << to_string(b);
  }
}

}  // namespace

namespace {
// Issue 40: from kSparseFromRobots robots the policy's exact engine is the sparse one (the same
// optimum as the dense engine); issue 36: GLPK's stored matrix is refused before allocation.
TEST(OptimalPolicy, LargeSwarmsSolveSparseAndGlpkIsRefused) {
  const RandomSeriesInstance inst = random_series_instance(static_cast<int>(kSparseFromRobots), 3);
  const FormationSpace space(inst.formation);
  SimulationParams params;
  InitialConfiguration initial;
  initial.positions = inst.robots;
  OptimalPolicy policy(Baseline::RowMajor, Engine::Exact);
  const Simulation sim(space, params, initial, policy, 3);
  EXPECT_EQ(policy.assignment().stats.engine, "sparse");
  const FormationAssignment dense =
      assign_formation(inst.robots, space, Baseline::RowMajor, Engine::Exact);
  EXPECT_EQ(dense.stats.engine, "exact");
  EXPECT_LE(std::abs(policy.assignment_cost_m2() - dense.cost_m2), 1e-9 * dense.cost_m2);

  const RandomSeriesInstance big = random_series_instance(20000, 4);
  initial.positions = big.robots;
  const FormationSpace big_space(big.formation);
  OptimalPolicy glpk(Baseline::RowMajor, Engine::Glpk);
  try {
    const Simulation refused(big_space, params, initial, glpk, 4);
    ADD_FAILURE() << "20,000 robots with GLPK were not refused";
  } catch (const std::length_error& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit of 2 GiB"), std::string::npos)
        << e.what();
  }
}
}  // namespace
