// Injected faults (core/faults.hpp, experiments/README.md "Fault injection"): the [faults]
// keys and their errors, the counts and the dropout draw against closed forms, and each fault
// on small constructed runs checked against invariants (who moves, who is sensed, who is
// counted, what "converged" means afterwards).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "../support/scenario_errors.hpp"
#include "../support/event_outputs.hpp"
#include "swarmform/assignment/optimal_policy.hpp"
#include "swarmform/core/convergence.hpp"
#include "swarmform/core/faults.hpp"
#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/physics.hpp"
#include "swarmform/core/reorganise.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/simulation.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/initial_configuration.hpp"
#include "swarmform/experiments/policies.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/local/local_policy.hpp"

#include "../support/counting_allocator.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

namespace {

using test_support::formation_reachable;
using test_support::summary_of;

// A small explicit case: 9 robots in a loose 3 x 3 block below a 3-column formation.
std::string scenario_text(const std::string& faults, const std::string& kind = "optimal") {
  return R"(name = "faults"
[formation]
columns = 3
[robots]
generator = "explicit"
positions = [[-3.0, 6.0], [-3.0, 8.0], [-3.0, 10.0], [0.0, 6.0], [0.0, 8.0], [0.0, 10.0],
             [3.0, 6.0], [3.0, 8.0], [3.0, 10.0]]
heading_rad = 0.0
[policy]
kind = ")" +
         kind + R"("
[simulation]
time_limit_s = 200.0
[faults]
)" + faults;
}

std::string error_of(const std::string& text) {
  return swarmform::test::scenario_error(text, "f.toml");
}

using swarmform::test::contains;

/// One run of `sc` (run 0) stepped by hand.
struct FaultRun {
  Scenario sc;
  FormationSpace space;
  GeneratedConfiguration config;
  std::unique_ptr<GoalPolicy> policy;
  std::unique_ptr<Simulation> sim;
  /// `retain_captures`: the local policy keeps every robot's capture (LocalPolicy::sensed).
  explicit FaultRun(const std::string& text, bool retain_captures = false)
      : sc(parse_scenario(text, "f.toml")),
        space(sc.formation),
        config(make_initial_configuration(sc, sc.robot_count(0, 7), 7)),
        policy(make_policy(sc.policy, sc, 7)) {
    if (retain_captures) dynamic_cast<local::LocalPolicy&>(*policy).retain_captures(true);
    sim = std::make_unique<Simulation>(space, sc.simulation, config.initial, *policy, 99);
  }
  std::vector<int> not_taking_part() const {
    std::vector<int> out;
    for (std::size_t r = 0; r < sim->state().size(); ++r)
      if (!sim->takes_part(static_cast<int>(r))) out.push_back(static_cast<int>(r));
    return out;
  }
  void step_until(double t) {
    while (sim->time() < t - 1e-9) sim->step();
  }
};

/// The robots taking part hold a valid end configuration for their count.
bool valid_for_participants(const Simulation& sim) {
  std::vector<int> gi, gj;
  for (std::size_t r = 0; r < sim.state().size(); ++r)
    if (sim.takes_part(static_cast<int>(r))) {
      gi.push_back(sim.state().goal_i[r]);
      gj.push_back(sim.state().goal_j[r]);
    }
  return is_valid_end_configuration(gi, gj, sim.formation().columns());
}

/// Which robots a fault hits is drawn from the run seed: runs `check` on a fresh simulation of
/// `text` (5 robots) with the first seed in [1, 200) for which robot `robot`, after one step,
/// takes part (`takes_part`) or not; false when no seed does.
bool with_seed_where(const std::string& text, int robot, bool takes_part,
                     const std::function<void(Simulation&, const GoalPolicy&)>& check) {
  const Scenario sc = parse_scenario(text, "f.toml");
  const FormationSpace space(sc.formation);
  const GeneratedConfiguration config = make_initial_configuration(sc, 5, 1);
  for (std::uint64_t seed = 1; seed < 200; ++seed) {
    auto policy = make_policy(sc.policy, sc, seed);
    Simulation sim(space, sc.simulation, config.initial, *policy, seed);
    sim.step();
    if (sim.takes_part(robot) != takes_part) continue;
    check(sim, *policy);
    return true;
  }
  return false;
}

/// A policy that records what every sensing instant saw (and drives nowhere).
class SensingProbe final : public GoalPolicy {
 public:
  double sensing_radius() const override { return 6.0; }
  void initialise(const PolicyContext& ctx, PolicyWriter& out) override {
    for (int r = 0; r < out.robots(); ++r)
      out.set_goal(r, ctx.formation().closest_place(ctx.state().position(r)));
  }
  void sense(int r, const PolicyContext& ctx) override {
    ctx.neighbours_within(r, 6.0, ids_);
    seen.push_back({r, ids_});
  }
  void update(int, const PolicyContext&, PolicyWriter&) override {}
  std::vector<std::pair<int, std::vector<int>>> seen;

 private:
  std::vector<int> ids_;
};

}  // namespace

// ---- keys and their errors ----------------------------------------------------------------

TEST(Faults, KeysParseWithDefaultsOff) {
  const Scenario none = parse_scenario(scenario_text(""), "f.toml");
  EXPECT_FALSE(none.simulation.faults.any());
  const Scenario sc = parse_scenario(
      scenario_text("remove_fraction = 0.25\nremove_at_s = 3\nstop_fraction = 0.1\nstop_at_s = "
                    "2.5\njoin_fraction = 0.2\njoin_at_s = 4\ndropout_probability = 0.3\n"
                    "stale_delay_s = 0.5\n"),
      "f.toml");
  const FaultParams& f = sc.simulation.faults;
  EXPECT_EQ(f.remove_fraction, 0.25);
  EXPECT_EQ(f.remove_at_s, 3.0);
  EXPECT_EQ(f.stop_fraction, 0.1);
  EXPECT_EQ(f.stop_at_s, 2.5);
  EXPECT_EQ(f.join_fraction, 0.2);
  EXPECT_EQ(f.join_at_s, 4.0);
  EXPECT_EQ(f.dropout_probability, 0.3);
  EXPECT_EQ(f.stale_delay_s, 0.5);
  EXPECT_FALSE(f.remove_at_convergence);
  EXPECT_TRUE(parse_scenario(scenario_text("remove_fraction = 0.2\nremove_at_convergence = true\n"),
                             "f.toml")
                  .simulation.faults.remove_at_convergence);
}

TEST(Faults, BadValuesNameFileLineKeyAndRange) {
  // The [faults] table starts on line 13 of scenario_text().
  std::string e = error_of(scenario_text("remove_fraction = 1.0\n"));
  EXPECT_TRUE(contains(e, "f.toml:14: key 'faults.remove_fraction'")) << e;
  EXPECT_TRUE(contains(e, "[0, 1)")) << e;
  e = error_of(scenario_text("dropout_probability = -0.1\n"));
  EXPECT_TRUE(contains(e, "f.toml:14: key 'faults.dropout_probability'")) << e;
  e = error_of(scenario_text("stale_delay_s = 61\n"));
  EXPECT_TRUE(contains(e, "key 'faults.stale_delay_s'") && contains(e, "[0, 60]")) << e;
  e = error_of(scenario_text("stop_at_s = 200\n"));  // = time_limit_s: never happens
  EXPECT_TRUE(contains(e, "key 'faults.stop_at_s'") && contains(e, "[0, 200)")) << e;
  e = error_of(scenario_text("remove_fraction = 0.5\nstop_fraction = 0.3\njoin_fraction = 0.2\n"));
  EXPECT_TRUE(contains(e, "f.toml:16: key 'faults.join_fraction'") && contains(e, "[0, 1)")) << e;
  e = error_of(scenario_text("remove_at_s = 3\nremove_at_convergence = true\n"));
  EXPECT_TRUE(contains(e, "f.toml:15: key 'faults.remove_at_convergence'")) << e;
  e = error_of(scenario_text("remove_at_convergence = 1\n"));
  EXPECT_TRUE(contains(e, "must be a boolean")) << e;
  e = error_of(scenario_text("drop = 0.1\n"));
  EXPECT_TRUE(contains(e, "f.toml:14: key 'faults.drop': unknown key")) << e;
  EXPECT_TRUE(contains(e, "dropout_probability")) << e;
}

TEST(Faults, CountsRoundAndKeepOneRobot) {
  FaultParams f;
  f.remove_fraction = 0.25;
  f.stop_fraction = 0.1;
  f.join_fraction = 0.3;
  const FaultCounts c = fault_counts(f, 20);  // 5, 2, 6
  EXPECT_EQ(c.removed, 5);
  EXPECT_EQ(c.stopped, 2);
  EXPECT_EQ(c.joining, 6);
  f = FaultParams{};
  f.remove_fraction = 0.9;  // 0.9 x 2 = 1.8 -> 2, clamped to n - 1 = 1
  EXPECT_EQ(fault_counts(f, 2).removed, 1);
  EXPECT_EQ(fault_counts(f, 1).removed, 0);
  f.remove_fraction = 0.5;
  f.stop_fraction = 0.45;  // 5 + 5 of 10 -> 5 + 4
  const FaultCounts d = fault_counts(f, 10);
  EXPECT_EQ(d.removed + d.stopped, 9);
}

TEST(Faults, DropoutDrawIsAPureFunctionWithTheRightRate) {
  // Frequency over 200,000 keys (deterministic) against p; and the same key gives the same
  // answer in any order.
  for (const double p : {0.1, 0.5, 0.9}) {
    long lost = 0;
    for (int r = 0; r < 20; ++r)
      for (int k = 0; k < 100; ++k)
        for (std::uint64_t t = 0; t < 100; ++t) lost += observation_lost(42, r, k, t, p) ? 1 : 0;
    const double rate = static_cast<double>(lost) / 200000.0;
    // Binomial sd <= 0.0012: 5 sd.
    EXPECT_NEAR(rate, p, 0.006) << p;
  }
  EXPECT_EQ(observation_lost(1, 3, 4, 5, 0.5), observation_lost(1, 3, 4, 5, 0.5));
  EXPECT_FALSE(observation_lost(1, 3, 4, 5, 0.0));
  int differ = 0;  // the tick and the pair are part of the key
  for (std::uint64_t t = 0; t < 64; ++t)
    differ += observation_lost(1, 3, 4, t, 0.5) != observation_lost(1, 4, 3, t, 0.5) ? 1 : 0;
  EXPECT_GT(differ, 10);
}

TEST(Faults, FixedDiscsAreNotPushed) {
  std::vector<double> xs{0.0, 0.5}, ys{0.0, 0.0}, radii{0.3, 0.3};
  const CandidatePair pair{0, 1};
  const std::vector<std::uint8_t> fixed{1, 0};
  resolve_overlaps(xs, ys, radii, std::span(&pair, 1), PhysicsParams{}, fixed);
  EXPECT_EQ(xs[0], 0.0);  // the static obstacle stays
  EXPECT_NEAR(xs[1], 0.6, 1e-4);
  EXPECT_EQ(ys[1], 0.0);
}

// ---- each fault on a small run ------------------------------------------------------------

TEST(Faults, DropoutLosesObservationsDeterministicallyAndOnlyThose) {
  const std::string text = scenario_text("");
  const Scenario sc = parse_scenario(text, "f.toml");
  const FormationSpace space(sc.formation);
  const GeneratedConfiguration config = make_initial_configuration(sc, 9, 1);
  auto sensed = [&](double p) {
    SimulationParams params = sc.simulation;
    params.faults.dropout_probability = p;
    SensingProbe probe;
    Simulation sim(space, params, config.initial, probe, 5);
    for (int s = 0; s < 240; ++s) sim.step();  // 2 s: 20 sensing instants per robot
    return probe.seen;
  };
  const auto all = sensed(0.0), half = sensed(0.5), again = sensed(0.5);
  ASSERT_EQ(all.size(), half.size());
  EXPECT_EQ(half, again);  // deterministic
  long total = 0, kept = 0;
  for (std::size_t k = 0; k < all.size(); ++k) {
    ASSERT_EQ(all[k].first, half[k].first);
    const std::set<int> full(all[k].second.begin(), all[k].second.end());
    for (const int id : half[k].second) EXPECT_TRUE(full.count(id));  // a subset, same order
    total += static_cast<long>(all[k].second.size());
    kept += static_cast<long>(half[k].second.size());
  }
  ASSERT_GT(total, 400);
  EXPECT_NEAR(static_cast<double>(kept) / total, 0.5, 0.1);
}

TEST(Faults, RemovedRobotsLeaveAndTheRestRefillTheFormation) {
  FaultRun run(scenario_text("remove_fraction = 0.34\nremove_at_s = 2.0\n"));  // 3 of 9
  run.step_until(2.0);
  EXPECT_TRUE(run.not_taking_part().empty());
  run.sim->step();  // the step at t = 2 applies the fault
  const std::vector<int> gone = run.not_taking_part();
  ASSERT_EQ(gone.size(), 3u);
  std::vector<Vec2> at;
  for (const int r : gone) at.push_back(run.sim->state().position(static_cast<std::size_t>(r)));
  std::vector<int> ids;
  const SimulationResult res = run.sim->run();
  for (std::size_t k = 0; k < gone.size(); ++k) {
    EXPECT_EQ(run.sim->state().position(static_cast<std::size_t>(gone[k])).x, at[k].x);
    EXPECT_EQ(run.sim->state().position(static_cast<std::size_t>(gone[k])).y, at[k].y);
  }
  for (int r = 0; r < 9; ++r) {  // nobody sees a removed robot
    if (!run.sim->takes_part(r)) continue;
    run.sim->neighbours_within(r, 3.0, ids);
    for (const int id : ids) EXPECT_TRUE(run.sim->takes_part(id));
  }
  ASSERT_TRUE(res.outcome.converged()) << to_string(res.outcome.label);
  EXPECT_EQ(fault_outputs(res.events).robots_taking_part, 6);
  EXPECT_NEAR(fault_outputs(res.events).time_s, 2.0, 1e-9);
  EXPECT_GT(res.outcome.convergence_time_s, fault_outputs(res.events).time_s);
  EXPECT_TRUE(valid_for_participants(*run.sim));  // 6 robots: two full rows of 3
  for (int r = 0; r < 9; ++r) {
    if (!run.sim->takes_part(r)) continue;
    EXPECT_LT(run.sim->state().goal_i[static_cast<std::size_t>(r)], 2);
  }
}

TEST(Faults, RemovalAtConvergenceThenReconvergence) {
  for (const char* kind : {"optimal", "local"}) {
    const std::string text =
        scenario_text("remove_fraction = 0.34\nremove_at_convergence = true\n", kind);
    FaultRun run(text);
    const SimulationResult res = run.sim->run();
    ASSERT_TRUE(std::isfinite(fault_outputs(res.events).first_convergence_s)) << kind;
    EXPECT_GE(fault_outputs(res.events).time_s, fault_outputs(res.events).first_convergence_s)
        << kind;
    ASSERT_TRUE(res.outcome.converged()) << kind << " " << to_string(res.outcome.label);
    EXPECT_GT(res.outcome.convergence_time_s, fault_outputs(res.events).time_s) << kind;
    EXPECT_EQ(fault_outputs(res.events).robots_taking_part, 6) << kind;
    EXPECT_TRUE(valid_for_participants(*run.sim)) << kind;
    // The fault-free run converges exactly when the faulty one first did (same run until then).
    FaultRun clean(scenario_text("", kind));
    const SimulationResult c = clean.sim->run();
    ASSERT_TRUE(c.outcome.converged());
    EXPECT_EQ(c.outcome.convergence_time_s, fault_outputs(res.events).first_convergence_s) << kind;
  }
}

TEST(Faults, StoppedRobotsStayPutAreUnseenButAvoided) {
  FaultRun run(scenario_text("stop_fraction = 0.23\nstop_at_s = 1.0\n", "local"));  // 2 of 9
  run.step_until(1.0);
  run.sim->step();
  const std::vector<int> stopped = run.not_taking_part();
  ASSERT_EQ(stopped.size(), 2u);
  std::vector<Vec2> at;
  for (const int r : stopped) at.push_back(run.sim->state().position(static_cast<std::size_t>(r)));
  std::vector<int> ids;
  double closest = INFINITY;
  while (run.sim->time() < 200.0 - 1e-9) {
    run.sim->step();
    for (std::size_t k = 0; k < stopped.size(); ++k) {
      const auto s = static_cast<std::size_t>(stopped[k]);
      ASSERT_EQ(run.sim->state().position(s).x, at[k].x);
      ASSERT_EQ(run.sim->state().position(s).y, at[k].y);
      for (std::size_t r = 0; r < 9; ++r)
        if (r != s) closest = std::min(closest, abs(run.sim->state().position(r) - at[k]));
    }
    if (run.sim->result().outcome.label != RunLabel::Running) break;
  }
  EXPECT_GE(closest, 0.6 - 1e-3);  // pushed robots take the whole correction: no overlap
  for (int r = 0; r < 9; ++r) {
    if (!run.sim->takes_part(r)) continue;
    run.sim->neighbours_within(r, 3.0, ids);
    for (const int id : ids) EXPECT_TRUE(run.sim->takes_part(id));
  }
  const SimulationResult res = run.sim->result();
  EXPECT_EQ(fault_outputs(res.events).robots_taking_part, 7);
  if (formation_reachable(res)) {
    ASSERT_TRUE(res.outcome.converged()) << to_string(res.outcome.label);
    EXPECT_TRUE(valid_for_participants(*run.sim));
  }
}

TEST(Faults, StoppedRobotOnAPlaceMakesTheFormationUnreachable) {
  // Robot 0 sits on place (0, 1) (the middle of the first row, at the origin) and stops at
  // t = 0: the 4 others need the whole first row, so no valid end configuration exists.
  const std::string text = R"(name = "block"
[formation]
columns = 3
[robots]
generator = "explicit"
positions = [[0.0, 0.0], [0.0, 6.0], [2.0, 6.0], [-2.0, 6.0], [0.0, 8.0]]
heading_rad = 0.0
[policy]
kind = "optimal"
[simulation]
time_limit_s = 60.0
[faults]
stop_fraction = 0.2
)";
  // Which robot stops is drawn from the seed: a seed that stops robot 0 (on place (0, 1)).
  EXPECT_TRUE(with_seed_where(text, 0, false, [](Simulation& sim, const GoalPolicy&) {
    const SimulationResult res = sim.run();
    EXPECT_FALSE(formation_reachable(res));  // 4 robots need row 0 full: (0, 1) is blocked
    EXPECT_FALSE(res.outcome.converged());
  }));
}

// The local method around stopped robots (LocalParams::avoid_stopped_robots; issue 9: "where
// the formation is still reachable, every run must re-converge"). The fault table's cell "stop
// at 10 s, 0.2" on the first stratum of random-nc4 (4 to 16 robots, 91 runs), campaign seed
// 201706: every reachable run re-converges to a valid end configuration. Runs 55, 73 and 87
// are the ones the method with unseen stopped robots left stuck (a robot pressing on a
// blocked place, a robot under a blocked place, a free place on the far side of one): with
// `avoid_stopped_robots = false` they are reachable and do not converge.
TEST(Faults, LocalMethodReconvergesAroundStoppedRobots) {
  const BuiltinScenario* b = find_builtin("random-nc4");
  ASSERT_NE(b, nullptr);
  const std::string limit =
      with_override(std::string(b->text), "builtin:random-nc4", "simulation.time_limit_s", 300.0);
  const std::string faults = "\n[faults]\nstop_fraction = 0.2\nstop_at_s = 10.0\n";
  Scenario avoid = parse_scenario(limit + faults, "builtin:random-nc4");
  Scenario unseen = parse_scenario(limit + faults + "[local]\navoid_stopped_robots = false\n",
                                   "builtin:random-nc4");
  avoid.name = unseen.name = "random-nc4";  // the campaign's run seeds (as fault-table)
  ASSERT_TRUE(avoid.local.avoid_stopped_robots);
  ASSERT_FALSE(unseen.local.avoid_stopped_robots);
  int reachable = 0;
  for (long run = 0; run < 91; ++run) {
    const SimulationOutput out = simulate_run(avoid, run, PolicyKind::Local, kDefaultCampaignSeed);
    ASSERT_LE(out.n, 16);
    if (!formation_reachable(out.result)) continue;
    ++reachable;
    EXPECT_TRUE(out.result.outcome.converged())
        << "run " << run << " (n = " << out.n << "): " << to_string(out.result.outcome.label);
  }
  EXPECT_GE(reachable, 10);
  for (long run : {55L, 73L, 87L}) {
    const SimulationOutput before =
        simulate_run(unseen, run, PolicyKind::Local, kDefaultCampaignSeed);
    ASSERT_TRUE(formation_reachable(before.result)) << run;
    EXPECT_FALSE(before.result.outcome.converged()) << run;
  }
}

// The fault table's cell "stop at 10 s, FRACTION" of random-nc10 (10 columns), with the
// campaign's run seeds (as fault-table).
namespace {
Scenario nc10_stopping(const std::string& fraction) {
  const BuiltinScenario* b = find_builtin("random-nc10");
  if (b == nullptr) throw std::logic_error("random-nc10 is not built in");
  Scenario sc = parse_scenario(
      with_override(std::string(b->text), "builtin:random-nc10", "simulation.time_limit_s", 300.0) +
          "\n[faults]\nstop_fraction = " + fraction + "\nstop_at_s = 10.0\n",
      "builtin:random-nc10");
  sc.name = "random-nc10";  // run_seed hashes the name
  return sc;
}
}  // namespace

// Stopped robots that cut a row (issue 9): random-nc10 (10 columns), "stop at 10 s, 0.2",
// campaign seed 201706. Run 43 (11 robots): a stopped robot on (0, 7) walls the robots on its
// right off from the row's free places, and another sits under (0, 6); run 30 (24 robots): a
// stopped robot off row 1's line, where a robot passing over it aimed at a place it could not
// see was held (it went and came back for ever). Both deadlocked or oscillated before the
// walls (Published::walled_left/right) and the moves towards the hole. Campaign seed 9972,
// run 38 (10 robots): stopped robots on (0, 7) and (0, 8), one robot left below them in row
// 1; it had to go two columns along its row to come under a place it could fill.
TEST(Faults, LocalMethodReconvergesWhereAStoppedRobotCutsARow) {
  const Scenario sc = nc10_stopping("0.2");
  struct Case {
    long run;
    std::uint64_t campaign;
  };
  for (const Case c :
       {Case{30, kDefaultCampaignSeed}, Case{43, kDefaultCampaignSeed}, Case{38, 9972}}) {
    const SimulationOutput out = simulate_run(sc, c.run, PolicyKind::Local, c.campaign);
    ASSERT_TRUE(formation_reachable(out.result)) << c.run;
    EXPECT_TRUE(out.result.outcome.converged())
        << "run " << c.run << " (n = " << out.n << "): " << to_string(out.result.outcome.label);
  }
}

// A pocket between two stopped robots (issue 9, rules.hpp pocket_exit): random-nc10, "stop
// at 10 s, 0.05", campaign seed 201706, run 77 robots: a robot beside the formation drove
// into the gap between two stopped robots 1.07 m apart, its place on the far side, and ORCA
// held it there until the deadlock detector stopped the run. It now drives out round the
// pair first; the test also checks that it had to (a way out was taken).
TEST(Faults, LocalMethodDrivesOutOfAPocketBetweenStoppedRobots) {
  const Scenario sc = nc10_stopping("0.05");
  long exits = 0;
  const RunWatch count_exits = [&](const Simulation&, const GoalPolicy& policy) {
    if (const auto* local = dynamic_cast<const local::LocalPolicy*>(&policy))
      exits = local->decisions().pocket_exits;
  };
  const SimulationOutput out =
      simulate_run(sc, 73, PolicyKind::Local, kDefaultCampaignSeed, {.watch = count_exits});
  ASSERT_EQ(out.n, 77);
  ASSERT_TRUE(formation_reachable(out.result));
  EXPECT_TRUE(out.result.outcome.converged()) << to_string(out.result.outcome.label);
  EXPECT_GE(exits, 1);
}

// A pocket of more than two stopped robots: four stopped robots form a U (two side by side
// 1.0 m apart, two arms 1.04 m from them, every gap narrower than the 1.2 m a robot needs),
// the one robot still moving (robot 4) inside it, the formation's first row behind the U's
// bottom. The way out of the bottom pair's pocket beside either end lies inside an arm (the
// pair rule alone drove the robot into the arm and held it there); the robot must leave
// through the U's open side and go round an arm (rules.hpp way_round).
TEST(Faults, LocalMethodLeavesAUShapedPocketOfStoppedRobots) {
  const std::string text = R"(name = "u-pocket"
[formation]
columns = 3
[robots]
generator = "explicit"
positions = [[-0.5, -2.5], [0.5, -2.5], [-1.1, -3.35], [1.1, -3.35], [0.0, -3.0]]
min_separation_m = 0.65
heading_rad = 0.0
[policy]
kind = "local"
[simulation]
time_limit_s = 120.0
[faults]
stop_fraction = 0.8
)";
  // The seed draws which robot keeps moving: robot 4.
  EXPECT_TRUE(with_seed_where(text, 4, true, [](Simulation& sim, const GoalPolicy& policy) {
    const SimulationResult res = sim.run();
    ASSERT_TRUE(formation_reachable(res));
    EXPECT_TRUE(res.outcome.converged()) << to_string(res.outcome.label) << ", robot 4 at "
                                         << sim.state().x[4] << ", " << sim.state().y[4];
    EXPECT_TRUE(valid_for_participants(sim));
    EXPECT_GE(dynamic_cast<const local::LocalPolicy&>(policy).decisions().pocket_exits, 1);
  }));
}

// random-nc4 as the fault table runs it under dropout p, plus `local` ([local] keys) and `rules`
// ([rules] keys), with the campaign's run seeds (its name, as fault-table).
Scenario nc4_under_dropout(const std::string& p, const std::string& local = "",
                           const std::string& rules = "") {
  const BuiltinScenario* b = find_builtin("random-nc4");
  if (b == nullptr) throw std::logic_error("random-nc4 is not built in");
  Scenario sc = parse_scenario(
      with_override(std::string(b->text), "builtin:random-nc4", "simulation.time_limit_s", 300.0) +
          "\n[faults]\ndropout_probability = " + p + "\n" +
          (local.empty() ? "" : "[local]\n" + local) + (rules.empty() ? "" : "[rules]\n" + rules),
      "builtin:random-nc4");
  sc.name = "random-nc4";
  return sc;
}

// The local method under sensing dropout (LocalParams::keep_neighbours_in_range; issue 9).
// The fault table's cell "sensing dropout, 0.3" on the first stratum of random-nc4 (4 to 16
// robots, 91 runs), campaign seed 201706: every run converges with the default, while with the
// rule off (the thesis's method as first measured) runs time out among the first 20.
TEST(Faults, LocalMethodConvergesUnderDropout) {
  const Scenario keep = nc4_under_dropout("0.3");
  const Scenario forget = nc4_under_dropout("0.3", "keep_neighbours_in_range = false\n");
  ASSERT_TRUE(keep.local.keep_neighbours_in_range);
  for (long run = 0; run < 91; ++run) {
    const SimulationOutput out = simulate_run(keep, run, PolicyKind::Local, kDefaultCampaignSeed);
    EXPECT_TRUE(out.result.outcome.converged())
        << "run " << run << " (n = " << out.n << "): " << to_string(out.result.outcome.label);
  }
  int failed = 0;
  for (long run = 0; run < 20; ++run)
    failed += simulate_run(forget, run, PolicyKind::Local, kDefaultCampaignSeed)
                      .result.outcome.converged()
                  ? 0
                  : 1;
  EXPECT_GE(failed, 3);
}

TEST(Faults, LateJoinersAreAbsentThenJoin) {
  FaultRun run(scenario_text("join_fraction = 0.34\njoin_at_s = 5.0\n", "local"));  // 3 of 9
  const std::vector<int> late = run.not_taking_part();
  ASSERT_EQ(late.size(), 3u);
  std::vector<Vec2> at;
  for (const int r : late) at.push_back(run.sim->state().position(static_cast<std::size_t>(r)));
  std::vector<int> ids;
  while (run.sim->time() < 5.0 - 1e-9) {
    run.sim->step();
    for (std::size_t k = 0; k < late.size(); ++k)
      ASSERT_EQ(run.sim->state().position(static_cast<std::size_t>(late[k])).x, at[k].x);
    for (int r = 0; r < 9; ++r) {
      run.sim->neighbours_within(r, 3.0, ids);
      for (const int id : ids) ASSERT_TRUE(run.sim->takes_part(id));
    }
  }
  EXPECT_EQ(run.not_taking_part().size(), 3u);
  const SimulationResult res = run.sim->run();
  EXPECT_TRUE(run.not_taking_part().empty());
  ASSERT_TRUE(res.outcome.converged()) << to_string(res.outcome.label);
  EXPECT_NEAR(fault_outputs(res.events).time_s, 5.0, 1e-9);
  EXPECT_GE(res.outcome.convergence_time_s, 5.0);  // no verdict before the last fault
  EXPECT_EQ(fault_outputs(res.events).robots_taking_part, 9);
  EXPECT_TRUE(valid_for_participants(*run.sim));
}

TEST(Faults, StalePublicationsAreTheOnesOfDSecondsAgo) {
  const double d = 0.5;
  const std::string text = scenario_text("stale_delay_s = 0.5\n", "local");
  FaultRun run(text);
  const auto& local = dynamic_cast<const local::LocalPolicy&>(*run.policy);
  // History of robot 4's published state after every step, by the time of its instants.
  std::vector<std::pair<double, local::Published>> history{{0.0, local.published(4)}};
  auto same = [](const local::Published& a, const local::Published& b) {
    return a.has_desired == b.has_desired && a.desired == b.desired && a.status == b.status &&
           a.links == b.links && a.b_left == b.b_left && a.b_right == b.b_right &&
           a.b_top == b.b_top;
  };
  long compared = 0, differed = 0;
  for (int s = 0; s < 1200; ++s) {
    const double start = run.sim->time();  // the policy instants of this step happen now
    run.sim->step();
    const double t = run.sim->time();
    history.push_back({start, local.published(4)});
    // Truth: the state published at the last step ending at or before t - d.
    const local::Published* truth = &history.front().second;
    for (const auto& [when, pub] : history)
      if (when <= t - d + 1e-9) truth = &pub;
    EXPECT_TRUE(same(local.published_as_seen(4, t), *truth)) << t;
    ++compared;
    differed += same(*truth, local.published(4)) ? 0 : 1;
  }
  EXPECT_GT(differed, 0);  // the delay was visible at some point
  EXPECT_GT(compared, 1000);
}

TEST(Faults, ZeroFaultsKeepTheFaultFreeBits) {
  // Explicit zero keys and no [faults] table give the same run bit for bit.
  for (const char* kind : {"local", "optimal"}) {
    const Scenario a = parse_scenario(scenario_text("", kind), "f.toml");
    const Scenario b = parse_scenario(
        scenario_text("remove_fraction = 0\nstop_fraction = 0\ndropout_probability = 0\n"
                      "stale_delay_s = 0\n",
                      kind),
        "f.toml");
    const SimulationOutput x = simulate_run(a, 0, a.policy, 3);
    const SimulationOutput y = simulate_run(b, 0, b.policy, 3);
    EXPECT_EQ(x.result.steps, y.result.steps);
    EXPECT_EQ(x.result.outcome.convergence_time_s, y.result.outcome.convergence_time_s);
    EXPECT_TRUE(std::isnan(fault_outputs(x.result.events).time_s));
    ASSERT_EQ(x.final_positions.size(), y.final_positions.size());
    for (std::size_t r = 0; r < x.final_positions.size(); ++r) {
      EXPECT_EQ(x.final_positions[r].x, y.final_positions[r].x);
      EXPECT_EQ(x.final_positions[r].y, y.final_positions[r].y);
    }
  }
}

TEST(Faults, StepsAfterTheFaultsAllocateNothing) {
#ifdef SWARMFORM_SANITIZE_BUILD
  GTEST_SKIP() << "allocation counting is off under the sanitizers";
#endif
  // Robots around the formation, so the spatial index's bounding box only shrinks (a growing
  // box re-sizes the grid's cell table, with or without faults).
  std::string text = scenario_text(
      "remove_fraction = 0.12\nremove_at_s = 0.5\nstop_fraction = 0.12\n"
      "stop_at_s = 0.5\njoin_fraction = 0.12\njoin_at_s = 0.5\n"
      "dropout_probability = 0.3\nstale_delay_s = 0.4\n",
      "local");
  const std::string block = "[-3.0, 6.0], [-3.0, 8.0], [-3.0, 10.0]";
  text.replace(text.find(block), block.size(), "[-3.0, -4.0], [-3.0, 2.0], [-3.0, 10.0]");
  FaultRun run(text);
  run.step_until(1.0);  // past every fault and one full stale ring
  counting_allocator::allocations = 0;
  counting_allocator::armed = true;
  for (int s = 0; s < 600; ++s) run.sim->step();
  counting_allocator::armed = false;
  EXPECT_EQ(counting_allocator::allocations.load(), 0);
  EXPECT_EQ(run.sim->result().outcome.label, RunLabel::Running);  // all 600 steps were taken
  EXPECT_EQ(run.sim->result().steps, 720);
}

// ---- progress of long single runs (simulate_run's stderr lines hang on this hook) ------------

TEST(RunProgress, HookSeesEverySimulatedSecondAndChangesNothing) {
  const Scenario sc = parse_scenario(scenario_text("", "local"), "f.toml");
  FaultRun a(scenario_text("", "local")), b(scenario_text("", "local"));
  std::vector<double> times;
  const SimulationResult with = a.sim->run([&](double t) { times.push_back(t); });
  const SimulationResult without = b.sim->run();
  EXPECT_EQ(with.steps, without.steps);
  EXPECT_EQ(a.sim->state_hash(), b.sim->state_hash());
  ASSERT_EQ(times.size(), static_cast<std::size_t>(std::floor(with.end_time_s + 1e-9)));
  for (std::size_t k = 0; k < times.size(); ++k) EXPECT_NEAR(times[k], k + 1.0, 1e-9);
  (void)sc;
}

TEST(Faults, ObservationMemoryKeyAndItsRange) {
  EXPECT_EQ(parse_scenario(scenario_text("") + "[local]\nobservation_memory_s = 1.5\n", "f.toml")
                .local.observation_memory_s,
            1.5);
  EXPECT_EQ(parse_scenario(scenario_text(""), "f.toml").local.observation_memory_s, 0.0);
  const std::string e = error_of(scenario_text("") + "[local]\nobservation_memory_s = 11\n");
  EXPECT_TRUE(contains(e, "f.toml:15: key 'local.observation_memory_s'") && contains(e, "[0, 10]"))
      << e;
  EXPECT_EQ(parse_scenario(scenario_text(""), "f.toml").local.lost_sight_probability, 1e-3);
  const std::string f = error_of(scenario_text("") + "[local]\nlost_sight_probability = 0.7\n");
  EXPECT_TRUE(contains(f, "f.toml:15: key 'local.lost_sight_probability'") &&
              contains(f, "[0, 0.5]"))
      << f;
}

TEST(Faults, ObservationMemoryRestoresWhatDropoutHid) {
  // 3 s of the 3 x 3 block, dropout 0.5: without memory (nor keeping neighbours in range) some
  // capture of the centre robot misses a neighbour it captured before; with a 10 s memory (longer than the run) every capture
  // holds every neighbour captured so far, in (distance, id) order.
  for (const bool memory : {false, true}) {
    std::string text = scenario_text("dropout_probability = 0.5\n", "local");
    text += memory ? "[local]\nobservation_memory_s = 10.0\n"
                   : "[local]\nkeep_neighbours_in_range = false\n";
    FaultRun run(text, /*retain_captures=*/true);
    const auto& local = dynamic_cast<const local::LocalPolicy&>(*run.policy);
    std::set<int> ever;
    bool missed = false;
    for (int s = 0; s < 360; ++s) {
      run.sim->step();
      const auto& now = local.sensed(4);
      std::set<int> ids;
      for (std::size_t k = 0; k < now.size(); ++k) {
        ids.insert(now[k].id);
        if (k == 0) continue;
        EXPECT_TRUE(now[k - 1].distance_m < now[k].distance_m ||
                    (now[k - 1].distance_m == now[k].distance_m && now[k - 1].id < now[k].id));
      }
      for (const int id : ever) missed = missed || !ids.count(id);
      ever.insert(ids.begin(), ids.end());
    }
    ASSERT_GE(ever.size(), 2u);
    EXPECT_EQ(missed, !memory);
  }
}

TEST(Faults, NeighboursThatCannotHaveLeftAreKeptUnderDropout) {
  // keep_neighbours_in_range (the default) under dropout 0.5, 10 s of the 3 x 3 block: every
  // neighbour in a capture of any robot is truly inside V_l (kept only while it cannot have
  // left; the capture up to a sensing period old), and far fewer neighbours truly inside V_l - 0.5 m that were captured before go
  // missing than with the rule off. Without dropout the rule keeps nothing: the captures are
  // the true neighbourhoods.
  const double vl = local::LocalParams{}.vision_large_m(1.4);
  // A capture is up to one sensing period old: two robots part by at most 2 v_max in it.
  const double since_capture = 2.0 * OrcaParams{}.max_speed_mps * 0.1 + 1e-9;
  auto misses = [&](const std::string& faults, bool keep, bool check_truth) {
    std::string text = scenario_text(faults, "local");
    // The sound rule alone: lost_sight_probability keeps neighbours that may have gone.
    text += keep ? "[local]\nlost_sight_probability = 0\n"
                 : "[local]\nkeep_neighbours_in_range = false\n";
    FaultRun run(text, /*retain_captures=*/true);
    const auto& local = dynamic_cast<const local::LocalPolicy&>(*run.policy);
    std::vector<std::set<int>> ever(9);
    long missed = 0;
    for (int s = 0; s < 1200; ++s) {
      run.sim->step();
      const SwarmState& st = run.sim->state();
      for (std::size_t r = 0; r < 9; ++r) {
        std::set<int> ids;
        for (const auto& nb : local.sensed(static_cast<int>(r))) {
          ids.insert(nb.id);
          if (check_truth) {
            EXPECT_LE(abs(st.position(static_cast<std::size_t>(nb.id)) - st.position(r)),
                      vl + since_capture)
                << "robot " << r << " keeps " << nb.id << " at step " << s;
          }
        }
        for (std::size_t k = 0; k < 9; ++k)
          if (k != r && ever[r].count(static_cast<int>(k)) &&
              abs(st.position(k) - st.position(r)) < vl - 0.5 && !ids.count(static_cast<int>(k)))
            ++missed;
        ever[r].insert(ids.begin(), ids.end());
      }
    }
    return missed;
  };
  const long with_rule = misses("dropout_probability = 0.5\n", true, true);
  const long without = misses("dropout_probability = 0.5\n", false, false);
  EXPECT_GT(without, 1000);
  EXPECT_LT(with_rule * 20, without) << with_rule << " vs " << without;
  EXPECT_EQ(misses("", true, true), 0);
}

// ---- LocalParams::lost_sight_probability: keeping neighbours while they are likely there ------

TEST(Faults, RobotsMeasureTheirObservationLossRate) {
  // The 3 x 3 block to convergence: every robot's measured loss rate is the dropout probability
  // (each robot has 300 to 800 samples: within 0.08 is over 2.5 standard deviations), and
  // exactly 0 without dropout.
  for (const double p : {0.0, 0.2, 0.5, 0.8}) {
    FaultRun run(scenario_text("dropout_probability = " + std::to_string(p) + "\n", "local"));
    for (int s = 0; s < 1200; ++s) run.sim->step();  // stops early once converged
    const auto& local = dynamic_cast<const local::LocalPolicy&>(*run.policy);
    for (int r = 0; r < 9; ++r) {
      if (p == 0.0)
        EXPECT_EQ(local.measured_loss_rate(r), 0.0);
      else
        EXPECT_NEAR(local.measured_loss_rate(r), p, 0.08) << "robot " << r << ", p = " << p;
    }
  }
}

TEST(Faults, ANeighbourOutOfSightIsKeptWhileLikelyThereThenDropped) {
  // Dropout 0.8; 2 of the 9 robots removed at 6 s (no robot observes them after). Each robot
  // keeps a removed one, as last observed, while its measured loss rate q gives q^k above
  // 10^-3, k the instants since it was last observed: the last capture holding a removed robot
  // is at most 6 s + k_max periods (k_max from the rates, by logarithms here), later than
  // the sound rule alone can keep it.
  const double tolerance = 1e-3;
  auto last_ghost = [&](bool likely) {
    std::string text = scenario_text(
        "dropout_probability = 0.8\nremove_fraction = 0.25\nremove_at_s = 6.0\n", "local");
    if (!likely) text += "[local]\nlost_sight_probability = 0\n";
    FaultRun run(text, /*retain_captures=*/true);
    const auto& local = dynamic_cast<const local::LocalPolicy&>(*run.policy);
    run.step_until(6.0 + 1e-6);
    const std::vector<int> removed = run.not_taking_part();
    EXPECT_EQ(removed.size(), 2u);
    double last = -1.0;
    long k_max = 0;
    for (int s = 0; s < 14 * 120; ++s) {  // to 20 s, or to convergence after the removal
      run.sim->step();
      for (int r = 0; r < 9; ++r) {
        if (!run.sim->takes_part(r)) continue;
        const double q = local.measured_loss_rate(r);
        if (q > 0.0)
          k_max = std::max(k_max, std::lround(std::ceil(std::log(tolerance) / std::log(q))) - 1);
        for (const auto& nb : local.sensed(r))
          if (std::count(removed.begin(), removed.end(), nb.id)) last = run.sim->time();
      }
    }
    return std::pair{last - 6.0, k_max};
  };
  const auto [kept_for, k_max] = last_ghost(true);
  EXPECT_GT(k_max, 20);  // q near 0.8: about 30 instants
  EXPECT_LE(kept_for, 0.1 * static_cast<double>(k_max) + 0.1 + 1e-9) << k_max;
  // The sound rule keeps a robot observed d_o away for at most (V_l - d_o) / v_max, d_o >= 2 r.
  const double sound_bound = (local::LocalParams{}.vision_large_m(1.4) - 0.6) / 1.0 + 0.1;
  EXPECT_GT(kept_for, sound_bound) << kept_for;
  const auto [sound_only, unused] = last_ghost(false);
  (void)unused;
  EXPECT_GT(sound_only, 0.0);
  EXPECT_LE(sound_only, sound_bound + 1e-9);
}

TEST(Faults, LocalMethodConvergesUnderHeavyDropout) {
  // The fault table's cell "sensing dropout, 0.8" (random-nc4, campaign seed 201706): runs
  // 95, 103, 119 and 127 (20 to 23 robots) timed out at 300 s with the sound rule alone (as
  // 53 other runs of the 120), and converge with lost_sight_probability's default. Each is one
  // trajectory: since the 1 mm contact tolerance (core/README.md) run 127 converges with the
  // sound rule too, so the test asks that most of them fail without the default. The runs were
  // found with ORCA's disc: the pair is compared there (`velocity_set = "text"`); under the
  // engine profile's nonagon (docs/notes/2026-12-25-fidelity-2-velocity-set.md) the default
  // must converge too, while only 2 of the 4 trajectories fail with the sound rule alone.
  const std::string disc = "velocity_set = \"text\"\n";
  const Scenario likely = nc4_under_dropout("0.8", "", disc);
  const Scenario sound = nc4_under_dropout("0.8", "lost_sight_probability = 0\n", disc);
  const Scenario nonagon = nc4_under_dropout("0.8");
  int sound_failed = 0;
  for (const long run : {95L, 103L, 119L, 127L}) {
    for (const Scenario* sc : {&likely, &nonagon}) {
      const SimulationOutput a = simulate_run(*sc, run, PolicyKind::Local, kDefaultCampaignSeed);
      EXPECT_TRUE(a.result.outcome.converged())
          << "run " << run << " (n = " << a.n << "): " << to_string(a.result.outcome.label);
    }
    const SimulationOutput b2 = simulate_run(sound, run, PolicyKind::Local, kDefaultCampaignSeed);
    sound_failed += b2.result.outcome.converged() ? 0 : 1;
  }
  EXPECT_GE(sound_failed, 3);
}
