// The goal hold (issue 41, LocalParams::goal_hold_s) on a constructed jam: 13 robots of an
// n_c = 4 column placed where the frozen swarm of issue 41 stood (docs/notes/2026-12-25-
// fidelity.md: a crowded start whose run froze at t = 2.7 s; positions of its t = 3 s frame, to
// the millimetre, seven of them on their places). From there, under the engine profile, a group
// of robots falls into a goal cycle: each robot's p_des flips back before the engine's drive has
// turned far enough to drive (v = 0 while the heading error exceeds 0.79 rad), so nobody moves
// while the goals keep changing. The test fails without the hold: with goal_hold_s = 0 some of
// the 60 runs (headings and update phases drawn per run) are such deadlocks; with the default
// every run converges.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/scenario.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

namespace {

std::string jam_text(const std::string& local) {
  return R"(name = "goal-cycle-jam"
description = "13 robots where the frozen swarm of issue 41 stood"
[formation]
origin = [0.0, 0.0]
column_dir = [0.0, 1.0]
spacing_m = 1.4
columns = 4
[robots]
generator = "explicit"
min_separation_m = 0.6
positions = [[0.7, 1.4], [-1.899, 2.389], [-0.693, 1.37], [-0.697, -0.021], [0.7, 2.8], [2.1, 0],
             [-0.698, 2.754], [2.1, 1.4], [0.7, 0], [0.7, 4.2], [2.1, 2.8], [-2.129, 1.332],
             [-1.282, 0.238]]
[policy]
kind = "local"
pairing = "none"
[runs]
count = 60
[rules]
profile = "engine"
[simulation]
time_limit_s = 200.0
)" + local;
}

constexpr long kRuns = 60;

}  // namespace

TEST(GoalHold, AConstructedGoalCycleJamDeadlocksWithoutTheHoldAndConvergesWithIt) {
  const Scenario off = parse_scenario(jam_text("[local]\ngoal_hold_s = 0.0\n"), "jam.toml");
  const Scenario on = parse_scenario(jam_text(""), "jam.toml");
  ASSERT_EQ(off.local.goal_hold_s, 0.0);
  ASSERT_EQ(on.local.goal_hold_s, 0.5);  // the default
  int deadlocks_off = 0;
  for (long run = 0; run < kRuns; ++run) {
    // Goals that change in the last 10 s before the stop: the frozen swarm's goals flip while
    // nobody moves (the detector's deadlock is about positions, whatever the goals do).
    std::vector<int> last;
    int goal_changes_late = 0;
    const RunWatch watch = [&](const Simulation& sim, const GoalPolicy&) {
      std::vector<int> now;
      for (std::size_t r = 0; r < sim.state().size(); ++r) {
        now.push_back(sim.state().goal_i[r]);
        now.push_back(sim.state().goal_j[r]);
      }
      if (sim.time() > 110.0 && !last.empty() && now != last) ++goal_changes_late;
      last = std::move(now);
    };
    const SimulationOutput o =
        simulate_run(off, run, PolicyKind::Local, kDefaultCampaignSeed, {.watch = watch});
    if (o.result.outcome.label == RunLabel::Deadlock) {
      ++deadlocks_off;
      EXPECT_NEAR(o.result.end_time_s, 120.0, 0.5) << run;  // two 60 s windows, then the stop
      EXPECT_GT(goal_changes_late, 10) << run;                // a goal cycle, not a standstill
    } else {
      EXPECT_TRUE(o.result.outcome.converged()) << run;
    }
    const SimulationOutput h = simulate_run(on, run, PolicyKind::Local, kDefaultCampaignSeed);
    EXPECT_TRUE(h.result.outcome.converged())
        << "run " << run << ": " << to_string(h.result.outcome.label);
  }
  EXPECT_GE(deadlocks_off, 3) << "the constructed start no longer jams without the hold";
  std::printf("goal-cycle jam: %d of %ld runs deadlock without the hold\n", deadlocks_off, kRuns);
}

TEST(GoalHold, IsValidatedAndReadFromLocal) {
  EXPECT_EQ(parse_scenario(jam_text("[local]\ngoal_hold_s = 2.5\n"), "jam.toml").local.goal_hold_s,
            2.5);
  try {
    parse_scenario(jam_text("[local]\ngoal_hold_s = 11.0\n"), "jam.toml");
    FAIL() << "goal_hold_s = 11 accepted";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("local.goal_hold_s"), std::string::npos) << what;
    EXPECT_NE(what.find("jam.toml"), std::string::npos) << what;
  }
  local::LocalParams p;
  p.goal_hold_s = -0.1;
  EXPECT_THROW(p.validate(1.4), std::invalid_argument);
  p.goal_hold_s = 10.0;
  EXPECT_NO_THROW(p.validate(1.4));
}
