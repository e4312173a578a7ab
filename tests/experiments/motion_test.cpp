// The [motion] table (experiments/README.md "Moving formation"): parsed into
// SimulationParams::motion, bad input names file, line, key and the allowed range, and the
// built-in `moving-formation` meets issue 13's target on its quick runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "../support/scenario_errors.hpp"
#include "../support/scratch_dir.hpp"
#include "../support/event_outputs.hpp"
#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/reorganise.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/campaign_outputs.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/reports/statistics.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

namespace {

using test_support::formation_reachable;
using test_support::summary_of;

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
  const MovingFormationParams& m = sc.simulation.motion;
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
  // Zero-length moves: a waypoint repeated, or the first one at o.
  const std::string twice =
      error_of(kBase + "[motion]\nwaypoints = [[4.0, 0.0], [4.0, 0.0]]\nspeed_mps = 0.3\n");
  EXPECT_TRUE(contains(twice,
                       "bad.toml:8: key 'motion.waypoints': waypoint 1 [4, 0] equals the "
                       "waypoint before it"))
      << twice;
  EXPECT_TRUE(contains(error_of(kBase + "[motion]\nwaypoints = [[0.0, 0.0]]\nspeed_mps = 0.3\n"),
                       "waypoint 0 [0, 0] equals o (formation.origin)"));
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
      const MovingFormationSummary& m = summary_of(out.result);
      ASSERT_TRUE(std::isfinite(m.start_s)) << run << to_string(kind);  // converged, then moved
      EXPECT_FALSE(m.lost) << run << to_string(kind) << " max " << m.settled_max_m;
      EXPECT_LT(m.settled_mean_m, 0.2) << run << to_string(kind);
      EXPECT_TRUE(out.result.outcome.converged()) << run << to_string(kind);  // again, at rest
    }
}

TEST(MotionScenario, RunWritesRun0sFormationErrorFigureForBothPolicies) {
  // `swarmform run moving-formation` draws run 0's error against time: the figure's points are
  // the re-simulated run's samples from the motion's start, one series per policy and measure.
  const Scenario sc = load_builtin("moving-formation");
  const reports::RunRecord r =
      execute_task(sc, Task{0, 0, false, 0.0, 0}, kDefaultCampaignSeed, reports::kUndefined);
  const std::filesystem::path dir = swarmform::testing::scratch_dir("motion-error-figure");
  std::filesystem::create_directories(dir);
  ReportOptions opt;
  opt.out = dir;
  opt.campaign_seed = kDefaultCampaignSeed;
  opt.jobs = 2;
  const std::vector<Scenario> scenarios{sc};
  const std::vector<reports::RunRecord> records{r};
  write_reports(scenarios, records, opt);
  std::ifstream f(dir / "fig-motion-error-moving-formation.svg");
  ASSERT_TRUE(f.good());
  const std::string svg((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  for (const char* legend :
       {"local: mean error", "local: max error", "optimal: mean error", "optimal: max error"})
    EXPECT_NE(svg.find(legend), std::string::npos) << legend;
  // Every 5th sample from the motion's start to the end of the run.
  const SimulationOutput local = simulate_run(sc, 0, PolicyKind::Local, kDefaultCampaignSeed);
  std::size_t expected = 0;
  const std::vector<FormationErrorSample> series = formation_error_series(local.result.events);
  for (std::size_t q = 0; q < series.size(); q += 5)
    expected += series[q].time_s >= summary_of(local.result).start_s;
  const std::string one = R"(fill="#1f77b4")";  // the local mean series' colour
  std::size_t drawn = 0;
  for (std::size_t at = svg.find(one); at != std::string::npos; at = svg.find(one, at + 1)) ++drawn;
  EXPECT_GE(drawn, expected);  // its points (+ the legend mark)
  EXPECT_LE(drawn, expected + 2);
  EXPECT_GT(expected, 100u);
  std::filesystem::remove_all(dir);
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

TEST(ReorganiseScenario, ShapeKeysReachTheParameters) {
  // kBase: the default column formation, 10 columns of d = 1.4 m; [reorganise] opens at line 7.
  const Scenario arc = parse_scenario(
      kBase + "[reorganise]\nat_convergence = true\nshape = \"arc\"\narc_radius_m = 40.0\n",
      "ok.toml");
  const ReorganiseParams& g = arc.simulation.reorganise;
  EXPECT_TRUE(g.any());  // the shape alone is a change
  EXPECT_EQ(g.columns, 0);
  ASSERT_TRUE(g.shape.has_value());
  EXPECT_EQ(*g.shape, FormationShape::Arc);
  EXPECT_EQ(g.arc_radius_m, 40.0);
  const Scenario wedge = parse_scenario(
      kBase + "[reorganise]\nat_s = 5.0\ncolumns = 4\nshape = \"wedge\"\nwedge_angle_deg = 120\n",
      "ok.toml");
  EXPECT_EQ(*wedge.simulation.reorganise.shape, FormationShape::Wedge);
  EXPECT_EQ(wedge.simulation.reorganise.wedge_angle_deg, 120.0);
  const Scenario path = parse_scenario(
      kBase + "[reorganise]\nat_s = 5.0\nshape = \"path\"\npath = [[1.0, 0.0], [1.0, 30.0]]\n",
      "ok.toml");
  EXPECT_EQ(path.simulation.reorganise.path, (std::vector<Vec2>{{1.0, 0.0}, {1.0, 30.0}}));
  // An arc keeps its shape and takes a new radius alone.
  const Scenario radius = parse_scenario(
      "name = \"t\"\n[formation]\ncolumns = 4\nshape = \"arc\"\narc_radius_m = 20.0\n"
      "[robots]\ngenerator = \"disc\"\ncount = 12\n[reorganise]\nat_s = 5.0\n"
      "arc_radius_m = 25.0\n",
      "ok.toml");
  EXPECT_FALSE(radius.simulation.reorganise.shape.has_value());
  EXPECT_EQ(radius.simulation.reorganise.arc_radius_m, 25.0);
}

TEST(ReorganiseScenario, BadShapeInputNamesFileLineKeyAndRange) {
  const std::string head = kBase + "[reorganise]\nat_s = 5.0\n";  // the next key is line 9
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {"shape = \"circle\"\n",
       "bad.toml:9: key 'reorganise.shape': value \"circle\" is not allowed, allowed: "
       "\"column\", \"arc\", \"wedge\", \"path\""},
      {"shape = \"arc\"\n", "key 'reorganise.arc_radius_m': required key missing"},
      // 10 columns of 1.4 m need R >= 7 m; 4 columns of the change need 2.8 m.
      {"shape = \"arc\"\narc_radius_m = 6.0\n",
       "bad.toml:10: key 'reorganise.arc_radius_m': value 6 is out of range, allowed [7, "
       "1000000000]"},
      {"columns = 4\nshape = \"arc\"\narc_radius_m = 2.0\n",
       "bad.toml:11: key 'reorganise.arc_radius_m': value 2 is out of range, allowed [2.8, "},
      // R = 7 m: the inner column's radius is 0.7 m, the arc closes after 2 rows of the 4.
      {"shape = \"arc\"\narc_radius_m = 7.0\n",
       "bad.toml:10: key 'reorganise.arc_radius_m': formation.arc_radius_m = 7: the arc closes"},
      // R = 10 m: the outer column's neighbours 6.2 m apart, beyond V_s.
      {"shape = \"arc\"\narc_radius_m = 10.0\n",
       "bad.toml:10: key 'reorganise.arc_radius_m': shape \"arc\" after the reorganisation: "
       "neighbouring places"},
      {"shape = \"wedge\"\nwedge_angle_deg = 200.0\n",
       "bad.toml:10: key 'reorganise.wedge_angle_deg': value 200 is out of range, allowed [1, "
       "180]"},
      // 3 columns at 40 deg: the places next to the apex are 2 d sin 20 deg = 0.96 m apart.
      {"columns = 3\nshape = \"wedge\"\nwedge_angle_deg = 40.0\n",
       "bad.toml:11: key 'reorganise.wedge_angle_deg': shape \"wedge\" after the "
       "reorganisation: two places of rows 0..5"},
      {"shape = \"path\"\npath = [[0.0, 0.0]]\n",
       "bad.toml:10: key 'reorganise.path': has 1 points (allowed: 2 to 1000 waypoints"},
      {"shape = \"path\"\npath = [[0.0, 0.0], [0.0, 5.0],\n[0.0, 5.0]]\n",
       "bad.toml:11: key 'reorganise.path': segment 1 from [0, 5] to [0, 5] has zero length"},
      {"arc_radius_m = 15.0\n",
       "bad.toml:9: key 'reorganise.arc_radius_m': only allowed with shape = \"arc\" (the shape "
       "after the reorganisation is \"column\")"},
      {"shape = \"wedge\"\nwedge_angle_deg = 120.0\npath = [[0.0, 0.0], [0.0, 5.0]]\n",
       "bad.toml:11: key 'reorganise.path': only allowed with shape = \"path\""},
      {"shape = \"column\"\nwedge_angle_deg = 120.0\n",
       "bad.toml:10: key 'reorganise.wedge_angle_deg': only allowed with shape = \"wedge\""},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(head + c.text);
    EXPECT_TRUE(contains(e, c.expected)) << c.text << "\n -> " << e;
  }
  // 90 deg puts the rows d / sin 45 deg = 1.98 m apart, beyond V_s = 1.96 m.
  EXPECT_TRUE(contains(
      error_of(head + "columns = 3\nshape = \"wedge\"\nwedge_angle_deg = 90.0\n"),
      "bad.toml:11: key 'reorganise.wedge_angle_deg': shape \"wedge\" after the reorganisation: "
      "neighbouring places"));
  // formation.columns = "square" stays a column.
  EXPECT_TRUE(contains(error_of("name = \"t\"\n[formation]\ncolumns = \"square\"\n[robots]\n"
                                "generator = \"disc\"\ncount = 12\n[reorganise]\nat_s = 5.0\n"
                                "shape = \"arc\"\narc_radius_m = 30.0\n"),
                       "bad.toml:9: key 'reorganise.shape': columns = \"square\" needs shape"));
}

TEST(ReorganiseScenario, ShapeChangeReconvergesOnTheNewShapesPlaces) {
  // 12 robots in 4 columns of 1.4 m converge, then the formation becomes an arc of 15 m, or a
  // wedge of 120 deg; both policies must end on distinct places of the new shape (computed
  // here from its definition, not read back from the simulation).
  struct Case {
    const char* keys;  // the [reorganise] shape keys
    FormationShape shape;
    double radius_m, angle_deg;
  };
  const Case cases[] = {
      {"shape = \"arc\"\narc_radius_m = 15.0\n", FormationShape::Arc, 15.0, 0.0},
      {"shape = \"wedge\"\nwedge_angle_deg = 120.0\n", FormationShape::Wedge, 0.0, 120.0}};
  FormationDef column;  // o = (0, 0), b1 = (0, 1), d = 1.4 as the file's formation
  column.columns = 4;
  const FormationSpace old_space(column);
  for (const Case& c : cases) {
    const Scenario sc = parse_scenario(std::string(R"(name = "t"
[formation]
columns = 4
[robots]
generator = "disc"
count = 12
radius_min_m = 4.0
radius_max_m = 8.0
min_separation_m = 0.8
[simulation]
time_limit_s = 200.0
[reorganise]
at_convergence = true
)") + c.keys,
                                       "ok.toml");
    FormationDef def = column;
    def.shape = c.shape;
    if (c.radius_m > 0.0) def.arc_radius_m = c.radius_m;
    if (c.angle_deg > 0.0) def.wedge_angle_deg = c.angle_deg;
    def.rows = 5;  // ceil(12 / 4) + 2
    const FormationSpace fs(def);
    const double eps = sc.simulation.convergence.epsilon_m;
    for (const PolicyKind kind : {PolicyKind::Local, PolicyKind::Optimal}) {
      const std::string what = std::string(to_string(c.shape)) + " " + to_string(kind);
      const SimulationOutput out = simulate_run(sc, 0, kind, kDefaultCampaignSeed);
      const SimulationResult& res = out.result;
      ASSERT_TRUE(std::isfinite(reorganise_outputs(res.events).time_s)) << what;
      ASSERT_TRUE(res.outcome.converged()) << what;
      EXPECT_GT(res.outcome.convergence_time_s, reorganise_outputs(res.events).time_s) << what;
      ASSERT_EQ(out.final_positions.size(), 12u);
      std::vector<long> taken;
      int off_the_column = 0;
      for (const Vec2 p : out.final_positions) {
        long nearest = -1;
        double best = INFINITY;
        for (long k = 0; k < 5L * 4; ++k) {
          const double e = abs(p - fs.to_world(fs.place_of_index(k)));
          if (e < best) {
            best = e;
            nearest = k;
          }
        }
        EXPECT_LE(best, eps + 1e-9) << what << " at " << p.x << ", " << p.y;
        EXPECT_EQ(std::count(taken.begin(), taken.end(), nearest), 0) << what;
        taken.push_back(nearest);
        const Place q = old_space.closest_place(p);
        if (abs(p - old_space.to_world(q)) > eps) ++off_the_column;
      }
      // The new shape's places differ from the column's: the robots did move to it.
      EXPECT_GT(off_the_column, 0) << what;
    }
  }
}

TEST(ReorganiseScenario, BuiltinReconvergesAndItsComparisonRunsStartWhereItChanged) {
  const Scenario sc = load_builtin("reorganise");
  const long run = 0;
  for (const PolicyKind kind : {PolicyKind::Local, PolicyKind::Optimal}) {
    const SimulationOutput out = simulate_run(sc, run, kind, kDefaultCampaignSeed);
    const SimulationResult& res = out.result;
    ASSERT_TRUE(std::isfinite(reorganise_outputs(res.events).time_s)) << to_string(kind);
    // The change comes when the detector decides: at t_c (engine end test), or after the hold.
    const double hold =
        sc.rules.end_test == RuleChoice::Text ? sc.simulation.convergence.hold_s : 0.0;
    EXPECT_NEAR(
        reorganise_outputs(res.events).time_s - reorganise_outputs(res.events).first_convergence_s,
        hold, 1.0 / 120.0 + 1e-9);
    ASSERT_TRUE(res.outcome.converged()) << to_string(kind);
    EXPECT_GT(res.outcome.convergence_time_s, reorganise_outputs(res.events).time_s);
    ASSERT_EQ(reorganise_poses(res.events).positions.size(), static_cast<std::size_t>(out.n));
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
    const double end =
        motion ? summary_of(local.result).end_s : reorganise_outputs(local.result.events).time_s;
    EXPECT_EQ(c.end_s, end) << name;
    EXPECT_EQ(c.reconvergence_s, local.result.outcome.convergence_time_s - end) << name;
    const double opt_end =
        motion ? summary_of(opt.result).end_s : reorganise_outputs(opt.result.events).time_s;
    EXPECT_EQ(c.optimal_reconvergence_s, opt.result.outcome.convergence_time_s - opt_end);
    if (motion) {
      EXPECT_EQ(c.settled_max_m, summary_of(local.result).settled_max_m);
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
