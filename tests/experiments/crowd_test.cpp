// The local-crowd policy (issue 13) end to end: on the thesis's crowded test level it must do
// what it was built for, beat the faithful method by a wide margin, and converge. The per-rule
// behaviour is tested in tests/solvers/local/rules_test.cpp (LocalBackup, LocalCrowdSlide); the
// measured 5,250-run comparison is in experiments/README.md "local-crowd".
#include <gtest/gtest.h>

#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/scenario.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

TEST(LocalCrowd, BeatsTheFaithfulMethodOnLevel5) {
  // Level 5 (150 robots, the thesis's crowd): faithful 32.4 s on average over 30 runs, the
  // crowd policy 24-25 s (SD about 1.5 s each), both from the same starts and update phases
  // (level-5-crowd draws level-5's seeds). Runs 0-2 must show at least 3 s of the 8 s gain.
  const Scenario faithful = load_builtin("level-5");
  const Scenario crowd = load_builtin("level-5-crowd");
  ASSERT_FALSE(faithful.local.crowd);
  ASSERT_TRUE(crowd.local.crowd);
  double faithful_s = 0.0;
  double crowd_s = 0.0;
  for (long run = 0; run < 3; ++run) {
    const SimulationOutput f = simulate_run(faithful, run, PolicyKind::Local, kDefaultCampaignSeed);
    const SimulationOutput c = simulate_run(crowd, run, PolicyKind::Local, kDefaultCampaignSeed);
    ASSERT_TRUE(f.result.outcome.converged()) << run;
    ASSERT_TRUE(c.result.outcome.converged()) << run;
    faithful_s += f.result.outcome.convergence_time_s / 3.0;
    crowd_s += c.result.outcome.convergence_time_s / 3.0;
  }
  EXPECT_LT(crowd_s, faithful_s - 3.0) << "faithful " << faithful_s << " s, crowd " << crowd_s;
}

TEST(LocalCrowd, TheHeadOnLockOfSeed29003Converges) {
  // `swarmform run random-nc4-crowd --seed 29003 --run 5` (13 robots, n_c = 4): before the
  // crossing claims (rules.hpp, crossing_claim) two touching robots stood still from t = 10 s to
  // the time limit, one wanting the border place on the far side of the other, which kept the
  // place the first one stood on. Converges in under 10 s now.
  const Scenario crowd = load_builtin("random-nc4-crowd");
  const SimulationOutput c = simulate_run(crowd, 5, PolicyKind::Local, 29003);
  ASSERT_TRUE(c.result.outcome.converged()) << to_string(c.result.outcome.label);
  EXPECT_LT(c.result.outcome.convergence_time_s, 12.0);
}
