// OrcaWaits (experiments/orca_waits.hpp): a hand-worked jam of two robots, under the engine's
// wait and under RVO2's least-violation velocity, and the two counts' agreement on a crowd.
#include <gtest/gtest.h>

#include <cmath>

#include "swarmform/core/movement_scenarios.hpp"
#include "swarmform/core/simulation.hpp"
#include "swarmform/experiments/orca_waits.hpp"

using namespace swarmform;
using experiments::OrcaWaits;

namespace {
// Two robots of radius 0.3 m whose centres are 0.55 m apart (5 cm overlap), at rest, facing
// away from each other, each with a goal 5 m further out. Hand-worked ORCA for robot 0 at
// t = 0 (RVO2's overlap case, dt = 1/120 s): relative position (0.55, 0), relative velocity 0,
// w = -(0.55, 0) / dt = (-66, 0), u = (0.6 / dt - 66) (-1, 0) = (-6, 0); half of it gives the
// half-plane v_x <= -3 m/s, which misses the 1.1 m/s disc (and the nonagon inside it): the set
// is empty, for robot 1 by symmetry too. The engine waits in step 1 (zero controls); the
// physics of step 1 pushes the pair apart by the overlap, after which v_pref = 1 m/s outwards
// is allowed and neither waits again.
struct Jam {
  InitialConfiguration initial{{{0.0, 0.0}, {0.55, 0.0}}, {M_PI, 0.0}};
  std::vector<Vec2> goals{{-5.0, 0.0}, {5.55, 0.0}};
};

OrcaWaits run_jam(RuleChoice infeasible, long steps, double& dt) {
  Jam jam;
  WorldGoalPolicy policy(jam.goals);
  SimulationParams p;
  p.orca.infeasible = infeasible;
  p.orca.velocity_set = RuleChoice::Engine;
  Simulation sim(FormationSpace(FormationDef{}), p, jam.initial, policy, 1);
  OrcaWaits waits;
  waits.observe(sim);  // t = 0
  for (long s = 0; s < steps; ++s) {
    sim.step();
    waits.observe(sim);
  }
  dt = sim.dt();
  return waits;
}
}  // namespace

TEST(OrcaWaits, TwoOverlappingRobotsWaitOneStepUnderTheEngineRule) {
  double dt = 0;
  const OrcaWaits w = run_jam(RuleChoice::Engine, 120, dt);
  const OrcaWaits::Totals t = w.totals(1.0, dt);
  EXPECT_DOUBLE_EQ(t.empty_set_robot_s, 2 * dt);  // both, at t = 0 only
  EXPECT_DOUBLE_EQ(t.wait_robot_s, 2 * dt);       // both, in step 1 only
  EXPECT_EQ(t.waited_robots, 2);
  EXPECT_DOUBLE_EQ(t.longest_wait_s, dt);
  EXPECT_DOUBLE_EQ(t.last_wait_s, dt);
  EXPECT_EQ(t.mismatch_robot_steps, 0.0);
  EXPECT_EQ(t.wait_last_quarter_robot_s, 0.0);
  // Cut before step 1: the wait of step 1 and the empty set acting on it are not counted.
  const OrcaWaits::Totals none = w.totals(0.0, dt);
  EXPECT_EQ(none.wait_robot_s, 0.0);
  EXPECT_EQ(none.empty_set_robot_s, 0.0);
  EXPECT_EQ(none.waited_robots, 0);
}

TEST(OrcaWaits, LeastViolationRobotsCreepInsteadOfWaiting) {
  double dt = 0;
  const OrcaWaits::Totals t = run_jam(RuleChoice::Text, 120, dt).totals(1.0, dt);
  EXPECT_EQ(t.wait_robot_s, 0.0);  // they move at once, apart
  EXPECT_EQ(t.waited_robots, 0);
  EXPECT_GE(t.empty_set_robot_s, 2 * dt);  // the jam of t = 0 is found all the same
  // Nobody waits, so every empty set is a disagreement between the two counts.
  EXPECT_DOUBLE_EQ(t.mismatch_robot_steps, std::round(t.empty_set_robot_s / dt));
}

TEST(OrcaWaits, WaitsAreTheEmptySetsOfTheStepBeforeInACrowd) {
  // 200 robots crossing into a formation under the engine's wait: many jams, and the wait
  // read off the drive in step k is exactly the empty set recomputed after step k - 1.
  const MovementScenario sc = formation_scenario(200, 4);
  WorldGoalPolicy policy(sc.goals);
  SimulationParams p;
  p.orca.infeasible = RuleChoice::Engine;
  p.orca.velocity_set = RuleChoice::Engine;
  Simulation sim(FormationSpace(FormationDef{}), p, sc.initial, policy, 4);
  OrcaWaits waits;
  waits.observe(sim);
  for (int s = 0; s < 1200; ++s) {
    sim.step();
    waits.observe(sim);
  }
  const OrcaWaits::Totals t = waits.totals(sim.time(), sim.dt());
  EXPECT_GT(t.wait_robot_s, 0.0);
  EXPECT_EQ(t.mismatch_robot_steps, 0.0);
}
