// The local method's concurrent instants (LocalPolicy::begin_concurrent_instants): a threaded
// run of 3,000 robots gives the state of the sequential run (the truth: every record so far
// was made one instant at a time) after every physics step, the same decision counts and the
// same settled state, under both schedules (the text's random phases, the engine's tied ones),
// both visibilities, and with the remembering that dropout switches on; with stopped robots the
// policy declines and the run stays sequential.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cstdint>
#include <vector>

#include "swarmform/local/local_policy.hpp"
#include "swarmform/local/local_run.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::local;

struct Outcome {
  std::vector<std::uint64_t> hashes;
  DecisionCounts decisions;
  bool settled = false;
  long goal_changes = 0;
  long concurrent_steps = 0;
};

Outcome run(const SimulationParams& p, Visibility visibility, int threads, long steps) {
  LocalRunSpec spec;
  spec.robots = 3000;
  spec.columns = 50;
  spec.radius_m = disc_radius_floor(spec.robots, spec.min_separation_m);
  spec.seed = 23;
  const FormationSpace fs(formation_of(spec));
  const InitialConfiguration start = disc_start(fs, spec);
  LocalPolicy policy(spec.local, spec.spacing_m, visibility);
  Simulation sim(fs, p, start, policy, spec.seed);
  sim.set_threads(threads, 0, 1);
  Outcome o;
  for (long s = 0; s < steps; ++s) {
    sim.step();
    o.hashes.push_back(sim.state_hash());
  }
  o.decisions = policy.decisions();
  o.settled = policy.settled();
  o.goal_changes = sim.result().goal_changes;
  o.concurrent_steps = sim.concurrent_instant_steps();
  return o;
}

void expect_same(const Outcome& a, const Outcome& b, const char* what) {
  ASSERT_EQ(a.hashes.size(), b.hashes.size());
  for (std::size_t s = 0; s < a.hashes.size(); ++s)
    ASSERT_EQ(a.hashes[s], b.hashes[s]) << what << ": the state differs after step " << s + 1;
  EXPECT_EQ(a.decisions.improve_vertical, b.decisions.improve_vertical) << what;
  EXPECT_EQ(a.decisions.improve_horizontal, b.decisions.improve_horizontal) << what;
  EXPECT_EQ(a.decisions.keep, b.decisions.keep) << what;
  EXPECT_EQ(a.decisions.closest, b.decisions.closest) << what;
  EXPECT_EQ(a.decisions.backup, b.decisions.backup) << what;
  EXPECT_EQ(a.decisions.outside, b.decisions.outside) << what;
  EXPECT_EQ(a.settled, b.settled) << what;
  EXPECT_EQ(a.goal_changes, b.goal_changes) << what;
}

void check(const SimulationParams& p, Visibility visibility, const char* what) {
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 5);
  const long steps = 360;  // 3 s: robots join, publish, improve, and meet each other's updates
  const Outcome one = run(p, visibility, 1, steps);
  EXPECT_EQ(one.concurrent_steps, 0);
  EXPECT_GT(one.decisions.improve_vertical + one.decisions.improve_horizontal, 0) << what;
  EXPECT_GT(one.goal_changes, 0) << what;
  for (int threads : {2, 5}) {
    const Outcome many = run(p, visibility, threads, steps);
    EXPECT_GT(many.concurrent_steps, 0) << what << ": the instants never ran concurrently";
    expect_same(one, many, what);
  }
}

}  // namespace

TEST(LocalConcurrentInstants, RandomPhasesSameStateAtEveryStep) {
  check(SimulationParams{}, Visibility::AfterUpdate, "random phases, after update");
}

TEST(LocalConcurrentInstants, TiedPhasesSameStateAtEveryStep) {
  SimulationParams p;
  p.update_phase = RuleChoice::Engine;
  check(p, Visibility::AfterUpdate, "tied phases, after update");
}

TEST(LocalConcurrentInstants, EndOfStepVisibilitySameStateAtEveryStep) {
  check(SimulationParams{}, Visibility::EndOfStep, "random phases, end of step");
}

TEST(LocalConcurrentInstants, RememberingUnderDropoutSameStateAtEveryStep) {
  SimulationParams p;
  p.faults.dropout_probability = 0.2;  // keep_neighbours_in_range: every capture remembers
  check(p, Visibility::AfterUpdate, "dropout 0.2, remembering");
}

TEST(LocalConcurrentInstants, StoppedRobotsKeepTheInstantsSequential) {
  SimulationParams p;
  p.faults.stop_fraction = 0.05;
  p.faults.stop_at_s = 0.0;
  const Outcome one = run(p, Visibility::AfterUpdate, 1, 120);
  const Outcome two = run(p, Visibility::AfterUpdate, 2, 120);
  EXPECT_EQ(two.concurrent_steps, 0);
  expect_same(one, two, "stopped robots");
}
