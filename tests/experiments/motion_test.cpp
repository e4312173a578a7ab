// The [motion] table (experiments/README.md "Moving formation"): parsed into
// SimulationParams::motion, bad input names file, line, key and the allowed range, and the
// built-in `moving-formation` meets issue 13's target on its quick runs.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../support/scenario_errors.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/experiments/reporting.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/reports/statistics.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

namespace {
const std::string kBase = R"(name = "t"
[robots]
generator = "disc"
count = 12
[simulation]
time_limit_s = 200.0
)";

std::string error_of(const std::string& text) {
  return swarmform::test::scenario_error(text, "bad.toml");
}
using swarmform::test::contains;
}  // namespace

TEST(MotionScenario, KeysReachTheSimulationParameters) {
  const Scenario sc = parse_scenario(kBase + R"([motion]
start_s = 5.0
waypoints = [[4.0, 0.0], [4.0, 3.0]]
speed_mps = [0.3, 0.5]
rotation_dps = -5.0
duration_s = 30.0
settle_threshold_m = 0.25
)",
                                     "ok.toml");
  const MotionParams& m = sc.simulation.motion;
  EXPECT_TRUE(m.any());
  EXPECT_FALSE(m.start_at_convergence);
  EXPECT_EQ(m.start_s, 5.0);
  ASSERT_EQ(m.waypoints.size(), 2u);
  EXPECT_EQ(m.waypoints[1].y, 3.0);
  ASSERT_EQ(m.speeds_mps.size(), 2u);
  EXPECT_EQ(m.speeds_mps[1], 0.5);
  EXPECT_EQ(m.rotation_dps, -5.0);
  EXPECT_EQ(m.duration_s, 30.0);
  EXPECT_EQ(m.settle_threshold_m, 0.25);
  // One number for every segment.
  const Scenario one = parse_scenario(
      kBase + "[motion]\nwaypoints = [[1.0, 0.0], [2.0, 0.0]]\nspeed_mps = 0.4\n", "ok.toml");
  EXPECT_EQ(one.simulation.motion.speeds_mps, (std::vector<double>{0.4, 0.4}));
  // Without [motion] nothing moves.
  EXPECT_FALSE(parse_scenario(kBase, "ok.toml").simulation.motion.any());
}

TEST(MotionScenario, SpeedAboveVmaxNamesFileLineKeyAndRange) {
  const std::string e =
      error_of(kBase + "[motion]\nwaypoints = [[4.0, 0.0]]\nspeed_mps = 1.5\n");  // v_max 1.1
  EXPECT_TRUE(contains(e, "bad.toml:9: key 'motion.speed_mps'")) << e;
  EXPECT_TRUE(contains(e, "allowed (0, 1.1")) << e;
  const std::string a =
      error_of(kBase + "[motion]\nwaypoints = [[4.0, 0.0], [5.0, 0.0]]\nspeed_mps = [0.3, 2.0]\n");
  EXPECT_TRUE(contains(a, "bad.toml:9: key 'motion.speed_mps': speed 2 is out of range")) << a;
  // A lower v_max of the scenario is the bound.
  const std::string low = error_of(
      "name = \"t\"\n[robots]\ngenerator = \"disc\"\ncount = 12\n[simulation]\n"
      "max_speed_mps = 0.5\npreferred_speed_mps = 0.5\n[motion]\nwaypoints = [[4.0, 0.0]]\n"
      "speed_mps = 0.6\n");
  EXPECT_TRUE(contains(low, "bad.toml:10: key 'motion.speed_mps'")) << low;
}

TEST(MotionScenario, OtherBadInput) {
  EXPECT_TRUE(contains(error_of(kBase + "[motion]\nwaypoints = [[4.0, 0.0]]\n"),
                       "key 'motion.speed_mps': required key missing"));
  EXPECT_TRUE(contains(error_of(kBase + "[motion]\nrotation_dps = 5.0\n"),
                       "key 'motion.duration_s': required key missing"));
  EXPECT_TRUE(contains(error_of(kBase + "[motion]\nrotation_dps = 95.0\nduration_s = 5.0\n"),
                       "key 'motion.rotation_dps'"));
  EXPECT_TRUE(
      contains(error_of(kBase + "[motion]\nwaypoints = [[4.0, 0.0]]\nspeed_mps = [0.3, 0.3]\n"),
               "2 speeds for 1 waypoints"));
  EXPECT_TRUE(contains(
      error_of(kBase + "[motion]\nstart_s = 1.0\nstart_at_convergence = true\nrotation_dps = "
                       "1.0\nduration_s = 5.0\n"),
      "excludes motion.start_s"));
  EXPECT_TRUE(contains(error_of(kBase + "[motion]\nwaypoints = [[100.0, 0.0]]\nspeed_mps = 0.3\n"),
                       "past simulation.time_limit_s"));  // 333 s of motion in 200 s
  EXPECT_TRUE(contains(error_of(kBase + "[faults]\nremove_fraction = 0.2\n[motion]\nrotation_dps = "
                                        "1.0\nduration_s = 5.0\n"),
                       "excludes faults that change the robots"));
  EXPECT_TRUE(contains(error_of(kBase + "[motion]\nbogus = 1\n"), "unknown key"));
}

TEST(MotionScenario, BuiltinMeetsTheTargetOnItsQuickRuns) {
  // Issue 13: at 0.3 m/s and 5 deg/s the mean formation error settles below 0.2 m and no run
  // loses its formation. The quick runs (the first two) of both policies.
  const Scenario sc = load_builtin("moving-formation");
  ASSERT_EQ(sc.simulation.motion.speeds_mps.front(), 0.3);
  ASSERT_EQ(sc.simulation.motion.rotation_dps, 5.0);
  for (const long run : sc.quick_run_indices())
    for (const PolicyKind kind : {PolicyKind::Local, PolicyKind::Optimal}) {
      const SimulationOutput out = simulate_run(sc, run, kind, kDefaultCampaignSeed);
      const MotionSummary& m = out.result.motion;
      ASSERT_TRUE(std::isfinite(m.start_s)) << run << to_string(kind);  // converged, then moved
      EXPECT_FALSE(m.lost) << run << to_string(kind) << " max " << m.settled_max_m;
      EXPECT_LT(m.settled_mean_m, 0.2) << run << to_string(kind);
      EXPECT_TRUE(out.result.outcome.converged()) << run << to_string(kind);  // again, at rest
    }
}

TEST(ReorganiseScenario, KeysAndBadInput) {
  const Scenario sc = parse_scenario(
      kBase + "[reorganise]\nat_s = 10.0\ncolumns = 5\nspacing_m = 1.6\n", "ok.toml");
  const ReorganiseParams& g = sc.simulation.reorganise;
  EXPECT_TRUE(g.any());
  EXPECT_EQ(g.at_s, 10.0);
  EXPECT_EQ(g.columns, 5);
  EXPECT_EQ(g.spacing_m, 1.6);
  EXPECT_TRUE(contains(error_of(kBase + "[reorganise]\ncolumns = 0\n"),
                       "bad.toml:8: key 'reorganise.columns'"));
  EXPECT_TRUE(contains(error_of(kBase + "[reorganise]\nat_s = 5.0\n"),
                       "key 'reorganise.columns': required key missing"));
  EXPECT_TRUE(contains(error_of(kBase + "[reorganise]\nat_s = 500.0\ncolumns = 3\n"),
                       "key 'reorganise.at_s'"));  // past the time limit
  EXPECT_TRUE(contains(error_of(kBase + "[reorganise]\nat_convergence = true\nat_s = 1.0\n"
                                        "columns = 3\n"),
                       "excludes reorganise.at_s"));
  EXPECT_TRUE(contains(error_of(kBase + "[motion]\nrotation_dps = 1.0\nduration_s = 5.0\n"
                                        "[reorganise]\ncolumns = 3\n"),
                       "a reorganisation excludes [motion]"));
}

TEST(ReorganiseScenario, BuiltinReconvergesAndItsComparisonRunsStartWhereItChanged) {
  const Scenario sc = load_builtin("reorganise");
  const long run = 0;
  for (const PolicyKind kind : {PolicyKind::Local, PolicyKind::Optimal}) {
    const SimulationOutput out = simulate_run(sc, run, kind, kDefaultCampaignSeed);
    const SimulationResult& res = out.result;
    ASSERT_TRUE(std::isfinite(res.reorganise_time_s)) << to_string(kind);
    // The change comes when the detector decides: at t_c (engine end test), or after the hold.
    const double hold =
        sc.rules.end_test == RuleChoice::Text ? sc.simulation.convergence.hold_s : 0.0;
    EXPECT_NEAR(res.reorganise_time_s - res.first_convergence_s, hold, 1.0 / 120.0 + 1e-9);
    ASSERT_TRUE(res.outcome.converged()) << to_string(kind);
    EXPECT_GT(res.outcome.convergence_time_s, res.reorganise_time_s);
    ASSERT_EQ(res.reorganise_at.positions.size(), static_cast<std::size_t>(out.n));
    // The final positions fill the new formation: 24 robots, 6 columns -> 4 full rows.
    FormationDef def = sc.formation_for(out.n);
    def.columns = 6;
    def.spacing_m = 1.6;
    const FormationSpace fs(def);
    for (const Vec2 p : out.final_positions) {
      const Place q = fs.closest_place(p);
      EXPECT_LT(q.i, 4);
      EXPECT_LE(abs(p - fs.to_world(q)), sc.simulation.convergence.epsilon_m + 1e-9);
    }
  }
}

TEST(FormationChangeRecord, CampaignRecordsCarryTheChangeAndRoundTrip) {
  // `swarmform run moving-formation` / `run reorganise`: every record carries the change's
  // measurements; they equal the simulation's and survive runs.jsonl bit for bit.
  for (const char* name : {"moving-formation", "reorganise"}) {
    const Scenario sc = load_builtin(name);
    const reports::RunRecord r =
        execute_task(sc, Task{0, 0, false, 0.0, 0}, kDefaultCampaignSeed, reports::kUndefined);
    ASSERT_TRUE(r.change.has_value()) << name;
    const reports::FormationChange& c = *r.change;
    const SimulationOutput local = simulate_run(sc, 0, PolicyKind::Local, kDefaultCampaignSeed);
    const SimulationOutput opt = simulate_run(sc, 0, PolicyKind::Optimal, kDefaultCampaignSeed);
    const bool motion = std::string(name) == "moving-formation";
    EXPECT_EQ(c.kind, motion ? "motion" : "reorganise");
    const double end = motion ? local.result.motion.end_s : local.result.reorganise_time_s;
    EXPECT_EQ(c.end_s, end) << name;
    EXPECT_EQ(c.reconvergence_s, local.result.outcome.convergence_time_s - end) << name;
    const double opt_end = motion ? opt.result.motion.end_s : opt.result.reorganise_time_s;
    EXPECT_EQ(c.optimal_reconvergence_s, opt.result.outcome.convergence_time_s - opt_end);
    if (motion) {
      EXPECT_EQ(c.settled_max_m, local.result.motion.settled_max_m);
      EXPECT_FALSE(c.lost);
    } else {
      EXPECT_TRUE(std::isnan(c.settle_s));
    }
    const reports::RunRecord back = parse_json_line(to_json_line(r));
    EXPECT_TRUE(reports::same_result(r, back)) << to_json_line(r);
    reports::FormationChange moved = c;  // same_result looks at the change too
    moved.reconvergence_s = c.reconvergence_s + 1e-9;
    reports::RunRecord other = r;
    other.change = moved;
    EXPECT_FALSE(reports::same_result(r, other));
    // The table the campaign prints: one row per policy that has records.
    const std::string md = formation_change_markdown(std::span(&sc, 1), std::span(&r, 1));
    EXPECT_NE(md.find(std::string("| ") + name + " | " + (motion ? "motion" : "reorganise") +
                      " | local | 1 | 1 |"),
              std::string::npos)
        << md;
  }
  // Records of other scenarios have no change (the golden records stay as they are).
  const Scenario plain = load_builtin("example-explicit");
  const reports::RunRecord r =
      execute_task(plain, Task{0, 0, false, 0.0, 0}, kDefaultCampaignSeed, reports::kUndefined);
  EXPECT_FALSE(r.change.has_value());
  EXPECT_EQ(to_json_line(r).find("change"), std::string::npos);
  EXPECT_EQ(formation_change_markdown(std::span(&plain, 1), std::span(&r, 1)), "");
}
