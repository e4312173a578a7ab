// Integration tests of the local method in the full simulation: small swarms converge to a
// valid end configuration from several seeded random-disc starts (thesis section 3), runs
// are deterministic, and the published state is double-buffered.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "swarmform/core/convergence.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/local/local_policy.hpp"
#include "swarmform/local/local_run.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::local;

LocalRunSpec spec_for(int robots, int columns, std::uint64_t seed) {
  LocalRunSpec s;
  s.robots = robots;
  s.columns = columns;
  s.seed = seed;
  Rng rng(derive_seed(seed, 77));
  const double lo = disc_radius_floor(robots, s.min_separation_m);
  s.radius_m = rng.uniform(lo, 20.0);
  s.time_limit_s = 300.0;
  return s;
}

class LocalConverges : public ::testing::TestWithParam<std::tuple<int, int>> {};

TEST_P(LocalConverges, FromSeededDiscStarts) {
  const auto [robots, columns] = GetParam();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const LocalRunSpec spec = spec_for(robots, columns, seed);
    const LocalRunReport rep = run_local(spec);
    EXPECT_TRUE(rep.result.outcome.converged())
        << to_string(rep.result.outcome.label) << " for " << spec.describe();
    EXPECT_GT(rep.result.outcome.convergence_time_s, 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(LocalSwarms, LocalConverges,
                         ::testing::Combine(::testing::Values(4, 10, 23, 41),
                                            ::testing::Values(4, 10)),
                         [](const auto& info) {
                           return "n" + std::to_string(std::get<0>(info.param)) + "_nc" +
                                  std::to_string(std::get<1>(info.param));
                         });

TEST(LocalDeterminism, SameSeedSameStateHash) {
  const LocalRunSpec spec = spec_for(23, 10, 42);
  const LocalRunReport a = run_local(spec);
  const LocalRunReport b = run_local(spec);
  EXPECT_EQ(a.state_hash, b.state_hash);
  EXPECT_EQ(a.result.steps, b.result.steps);
  EXPECT_EQ(a.result.outcome.convergence_time_s, b.result.outcome.convergence_time_s);
  LocalRunSpec other = spec;
  other.seed = 43;
  EXPECT_NE(run_local(other).state_hash, a.state_hash);
}

TEST(LocalPolicyWiring, EndConfigurationAndPublishedStateAgree) {
  const LocalRunSpec spec = spec_for(10, 4, 5);
  const FormationSpace fs(formation_of(spec));
  SimulationParams sim;
  sim.time_limit_s = spec.time_limit_s;
  LocalPolicy policy(spec.local, spec.spacing_m);
  EXPECT_DOUBLE_EQ(policy.sensing_radius(), 1.9 * 1.4);
  Simulation s(fs, sim, disc_start(fs, spec), policy, derive_seed(spec.seed, 0x5157));
  const SimulationResult res = s.run();
  ASSERT_TRUE(res.outcome.converged());
  EXPECT_TRUE(is_valid_end_configuration(s.state().goal_i, s.state().goal_j, spec.columns));
  for (int r = 0; r < spec.robots; ++r) {
    // After end_of_updates the front buffer holds what the robot itself decided.
    EXPECT_TRUE(policy.published(r).has_desired);
    EXPECT_EQ(policy.published(r).desired, s.state().goal(static_cast<std::size_t>(r)));
    EXPECT_EQ(policy.vars(r).desired, s.state().goal(static_cast<std::size_t>(r)));
    // The policy interface (GoalPolicy::annotate) shows the same published state.
    RobotAnnotation a;
    ASSERT_TRUE(static_cast<const GoalPolicy&>(policy).annotate(r, a));
    EXPECT_EQ(a.status, static_cast<int>(policy.published(r).status));
    EXPECT_EQ(a.status_name, to_string(policy.published(r).status));
    EXPECT_EQ(a.links, policy.published(r).links);
  }
  // The local method assigns no places at once: no assignment metrics.
  EXPECT_TRUE(std::isnan(policy.run_metrics().assignment_cost_m2));
  EXPECT_TRUE(std::isnan(policy.run_metrics().solve_time_s));
}

TEST(LocalPolicyWiring, SharedCapturesAndSkippedOutsideCapturesChangeNoBit) {
  // The default layout shares one capture buffer and does not capture for robots outside the
  // formation (their update only heads for p_clos); retain_captures(true) captures every
  // robot into its own buffer. Both must run the same bits: same steps, same decisions, same
  // final state hash, from starts where many robots are long outside the formation.
  for (std::uint64_t seed : {3u, 11u, 29u}) {
    const LocalRunSpec spec = spec_for(60, 4, seed);
    const FormationSpace fs(formation_of(spec));
    SimulationParams sim;
    sim.time_limit_s = spec.time_limit_s;
    LocalPolicy lean(spec.local, spec.spacing_m);
    LocalPolicy full(spec.local, spec.spacing_m);
    full.retain_captures(true);
    Simulation a(fs, sim, disc_start(fs, spec), lean, derive_seed(spec.seed, 0x5157));
    Simulation b(fs, sim, disc_start(fs, spec), full, derive_seed(spec.seed, 0x5157));
    // Part way: the retained captures of robots still outside are real captures.
    for (int k = 0; k < 240; ++k) {
      a.step();
      b.step();
    }
    std::size_t outside_with_neighbours = 0;
    for (int r = 0; r < spec.robots; ++r)
      if (!full.vars(r).has_desired && !full.sensed(r).empty()) ++outside_with_neighbours;
    EXPECT_GT(outside_with_neighbours, 0u) << spec.describe();
    EXPECT_EQ(a.state_hash(), b.state_hash()) << spec.describe();
    const SimulationResult ra = a.run();
    const SimulationResult rb = b.run();
    ASSERT_TRUE(ra.outcome.converged()) << spec.describe();
    EXPECT_EQ(ra.steps, rb.steps);
    EXPECT_EQ(a.state_hash(), b.state_hash()) << spec.describe();
    EXPECT_GT(lean.decisions().outside, 0);
    EXPECT_EQ(lean.decisions().outside, full.decisions().outside);
    EXPECT_EQ(lean.decisions().keep, full.decisions().keep);
    EXPECT_EQ(lean.decisions().improve_vertical, full.decisions().improve_vertical);
    EXPECT_EQ(lean.decisions().improve_horizontal, full.decisions().improve_horizontal);
  }
}

TEST(LocalPolicyWiring, AfterUpdatePublishesImmediately) {
  const FormationSpace fs(FormationDef{{0, 0}, {0, 1}, 1.4, 4});
  InitialConfiguration init;
  init.positions = {fs.to_world(Place{0, 1}), fs.to_world(Place{0, 2})};
  LocalPolicy policy(LocalParams{}, 1.4);
  Simulation s(fs, SimulationParams{}, init, policy, 9);
  const PolicyContext ctx(s);
  policy.sense(0, ctx);
  {
    PolicyWriter out(s.mutable_state(), s.formation());
    policy.update(0, ctx, out);
  }
  EXPECT_NE(policy.vars(0).links[static_cast<int>(Quartile::Right)], kNoRobot);
  EXPECT_EQ(policy.published(0).links, policy.vars(0).links);  // visible to later instants
  // Robot 1 sensing now captures robot 0's new links: Algorithm 1 sees R_o = robot 1.
  policy.sense(1, ctx);
  {
    PolicyWriter out(s.mutable_state(), s.formation());
    policy.update(1, ctx, out);
  }
  EXPECT_EQ(policy.vars(1).links[static_cast<int>(Quartile::Left)], 0);
}

TEST(LocalPolicyWiring, EndOfStepPublicationsBecomeVisibleOnlyAtEndOfStep) {
  // Two robots side by side in row 0; update robot 0 by hand: its new state stays invisible
  // until end_of_updates().
  const FormationSpace fs(FormationDef{{0, 0}, {0, 1}, 1.4, 4});
  InitialConfiguration init;
  init.positions = {fs.to_world(Place{0, 1}), fs.to_world(Place{0, 2})};
  LocalPolicy policy(LocalParams{}, 1.4, Visibility::EndOfStep);
  SimulationParams sim;
  Simulation s(fs, sim, init, policy, 9);
  const PolicyContext ctx(s);
  const Published before = policy.published(0);
  policy.sense(0, ctx);
  {
    PolicyWriter out(s.mutable_state(), s.formation());
    policy.update(0, ctx, out);
  }
  EXPECT_EQ(policy.published(0).links, before.links);  // still the old publication
  EXPECT_NE(policy.vars(0).links[static_cast<int>(Quartile::Right)], kNoRobot);
  {
    PolicyWriter out(s.mutable_state(), s.formation());
    policy.end_of_updates(ctx, out);
  }
  EXPECT_EQ(policy.published(0).links, policy.vars(0).links);
}

// Regression: runs of the first 1000-run sweep that ended "oscillation" with end-of-step
// visibility. Two robots side by side in the middle column dominate each other (Eq. 2.5);
// when due in the same physics step each saw the other's previous p_des and they swapped
// (1,1) <-> (2,1) in lockstep forever. With the thesis engine's visibility they converge.
struct Replay {
  std::uint64_t seed;
  int robots;
  int columns;
  double radius_m;
};
class LocalRegression : public ::testing::TestWithParam<Replay> {};

TEST_P(LocalRegression, MiddleColumnLockstepConverges) {
  LocalRunSpec spec;
  spec.seed = GetParam().seed;
  spec.robots = GetParam().robots;
  spec.columns = GetParam().columns;
  spec.radius_m = GetParam().radius_m;
  const LocalRunReport rep = run_local(spec);
  EXPECT_TRUE(rep.result.outcome.converged())
      << to_string(rep.result.outcome.label) << " for " << spec.describe();
}

INSTANTIATE_TEST_SUITE_P(
    LocalSweep2024, LocalRegression,
    ::testing::Values(Replay{7179055508695899834ull, 31, 4, 19.094528792040851},
                      Replay{5672831066804109696ull, 77, 4, 19.529941109136139},
                      Replay{9813851543386147555ull, 51, 4, 11.479929449439506},
                      Replay{10035706376419086035ull, 53, 4, 13.076312137519542},
                      Replay{52921639107545287ull, 26, 4, 9.725176814194409}));

TEST(LocalRegressionEndOfStep, LockstepOscillationIsReproducible) {
  // The failure itself, kept replayable: same spec with end-of-step visibility, the literal
  // (mutual) middle-column dominance and no goal hold swaps goals in lockstep for ever while
  // nobody drives (the pair turns in place towards goals that flip back every 0.1 s). Since
  // issue 41 that is named by its state: a deadlock, stopped at the end of the first 60 s
  // window in which no robot moved 1 cm (120 s), not an oscillation at the 300 s limit ...
  LocalRunSpec spec;
  spec.seed = 52921639107545287ull;
  spec.robots = 26;
  spec.columns = 4;
  spec.radius_m = 9.725176814194409;
  spec.visibility = Visibility::EndOfStep;
  spec.local.middle_column_tiebreak = false;
  spec.local.goal_hold_s = 0.0;
  const LocalRunReport literal = run_local(spec);
  EXPECT_EQ(literal.result.outcome.label, RunLabel::Deadlock) << spec.describe();
  EXPECT_NEAR(literal.result.end_time_s, 120.0, 0.1);  // an early stop
  // ... the goal hold (LocalParams::goal_hold_s, issue 41) resolves it: the standing pair keeps
  // its goals long enough to turn and drive (converged at 16.0 s) ...
  spec.local.goal_hold_s = LocalParams{}.goal_hold_s;
  EXPECT_TRUE(run_local(spec).result.outcome.converged()) << spec.describe();
  // ... and so does the middle-column tie-break (interpretation 14) without the hold.
  spec.local.goal_hold_s = 0.0;
  spec.local.middle_column_tiebreak = true;
  EXPECT_TRUE(run_local(spec).result.outcome.converged()) << spec.describe();
}

TEST(LocalPolicyWiring, RejectsMismatchedSpacing) {
  const FormationSpace fs(FormationDef{{0, 0}, {0, 1}, 2.0, 4});
  InitialConfiguration init;
  init.positions = {{0, 0}};
  LocalPolicy policy(LocalParams{}, 1.4);
  EXPECT_THROW(Simulation(fs, SimulationParams{}, init, policy, 1), std::invalid_argument);
}

}  // namespace
