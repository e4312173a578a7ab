// Sweeps (issue 10): the --set forms and their errors, the grid of variants (values, names,
// descriptions, runs per point whatever the strata), square formations, swept values in the
// records (numeric order, round trip) and the sweep table against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "../support/scenario_errors.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/experiments/sweep.hpp"
#include "swarmform/reports/sweep_table.hpp"

using namespace swarmform::experiments;
using swarmform::reports::RunRecord;

namespace {

std::string sweep_error(const std::string& text) {
  try {
    parse_sweep_axis(text);
  } catch (const SweepError& e) {
    return e.what();
  }
  return "";
}

std::string variants_error(const Scenario& base, std::vector<std::string> sets,
                           SweepOptions o = {}) {
  try {
    std::vector<SweepAxis> axes;
    for (const auto& s : sets) axes.push_back(parse_sweep_axis(s));
    sweep_variants(base, axes, o);
  } catch (const SweepError& e) {
    return e.what();
  }
  return "";
}

std::vector<Scenario> variants(const Scenario& base, std::vector<std::string> sets,
                               SweepOptions o = {}) {
  std::vector<SweepAxis> axes;
  for (const auto& s : sets) axes.push_back(parse_sweep_axis(s));
  return sweep_variants(base, axes, o);
}

using swarmform::test::contains;

}  // namespace

TEST(Sweep, ArithmeticGeometricListAndSingleForms) {
  EXPECT_EQ(parse_sweep_axis("n=10:60:10").values, (std::vector<double>{10, 20, 30, 40, 50, 60}));
  EXPECT_EQ(parse_sweep_axis("n=10:65:10").values.back(), 60);  // HI off the grid: not added
  EXPECT_EQ(parse_sweep_axis("n=3:5").values, (std::vector<double>{3, 4, 5}));
  EXPECT_EQ(parse_sweep_axis("n=7").values, (std::vector<double>{7}));
  EXPECT_EQ(parse_sweep_axis("n=50,10,20").values, (std::vector<double>{50, 10, 20}));
  const auto g = parse_sweep_axis("n=100:10000:x10").values;
  ASSERT_EQ(g.size(), 3u);
  EXPECT_DOUBLE_EQ(g[1], 1000);
  EXPECT_DOUBLE_EQ(g[2], 10000);  // HI on the grid (to 1e-9) is included
  EXPECT_EQ(parse_sweep_axis("local.delay_full_s=1:2:0.5").key, "local.delay_full_s");
  // 0.1 steps: 11 values from 0 to 1 despite 0.1's binary rounding.
  EXPECT_EQ(parse_sweep_axis("x=0:1:0.1").values.size(), 11u);
}

TEST(Sweep, BadFormsNameTheArgument) {
  for (const char* bad : {"n=10:5:1", "n=10:60:0", "n=10:60:-5", "n=ten", "n=", "=5", "n", "n=1,,3",
                          "n=1,1", "n=10:60:x1", "n=10:60:x0.5", "n=0:60:x2", "n=1:2:3:4",
                          "n=10:inf", "n=nan", "n=5x", "n=1:1e9:1e-3"}) {
    const std::string e = sweep_error(bad);
    EXPECT_TRUE(contains(e, std::string("--set '") + bad + "'")) << bad << " -> " << e;
  }
  EXPECT_TRUE(contains(sweep_error("n=10:5"), "reversed"));
  EXPECT_TRUE(contains(sweep_error("n=10:60:0"), "STEP must be > 0"));
  EXPECT_TRUE(contains(sweep_error("n=ten"), "not a number"));
}

TEST(Sweep, GridOrderNamesDescriptionsAndValues) {
  const Scenario base = load_builtin("random-nc4");
  const auto v = variants(base, {"n=8:12:4", "formation.columns=2,3"}, {.runs = 2});
  ASSERT_EQ(v.size(), 4u);  // first --set slowest
  EXPECT_EQ(v[0].sweep,
            (std::vector<std::pair<std::string, double>>{{"n", 8}, {"formation.columns", 2}}));
  EXPECT_EQ(v[1].sweep[1].second, 3);
  EXPECT_EQ(v[2].sweep[0].second, 12);
  EXPECT_EQ(v[3].name, "random-nc4-n-12-columns-3");
  EXPECT_EQ(v[3].robots.count, 12);
  EXPECT_EQ(v[3].formation.columns, 3);
  EXPECT_EQ(v[3].description, "random-nc4, n = 12, formation.columns = 3 (sweep)");
  for (const Scenario& s : v) {
    EXPECT_EQ(s.runs, 2);
    EXPECT_EQ(s.report.table, ReportTable::None);  // no thesis table from a variant
    EXPECT_FALSE(s.in_reproduce);
    EXPECT_TRUE(s.robots.strata.empty());
    EXPECT_FALSE(contains(s.text, "10 to 80"));  // the stale description is gone
  }
}

TEST(Sweep, RunsPerPointWhateverTheStrata) {
  const Scenario base = load_builtin("random-nc10");  // strata 66 / 172 / 66 = 304 runs
  // n swept: the strata go; without --runs the scenario's count (304), as the help says.
  EXPECT_EQ(variants(base, {"n=20"})[0].runs, 304);
  EXPECT_EQ(variants(base, {"n=20"}, {.runs = 3})[0].runs, 3);
  // Another key swept: the strata stay, scaled to R by largest remainder.
  const Scenario five = variants(base, {"simulation.time_limit_s=100"}, {.runs = 5})[0];
  EXPECT_EQ(five.runs, 5);
  ASSERT_EQ(five.robots.strata.size(), 3u);  // 1.09, 2.83, 1.09 -> 1, 3, 1
  EXPECT_EQ(five.robots.strata[0].runs, 1);
  EXPECT_EQ(five.robots.strata[1].runs, 3);
  EXPECT_EQ(five.robots.strata[2].runs, 1);
  // R = 1 (the failing case): only the largest stratum keeps a run.
  const Scenario one = variants(base, {"local.delay_full_s=2,3"}, {.runs = 1})[1];
  EXPECT_EQ(one.runs, 1);
  ASSERT_EQ(one.robots.strata.size(), 1u);
  EXPECT_EQ(one.robots.strata[0].min_robots, 41);
  EXPECT_DOUBLE_EQ(one.local.delay_full_s, 3.0);
}

TEST(Sweep, BadGridsAndKeys) {
  const Scenario base = load_builtin("random-nc4");
  EXPECT_TRUE(contains(variants_error(base, {"robots.colour=1:3"}), "--set 'robots.colour=1:3'"));
  EXPECT_TRUE(contains(variants_error(base, {"n=0:2"}), "--set 'n=0:2'"));  // n = 0 out of range
  EXPECT_TRUE(contains(variants_error(base, {"n=4,8", "n=5"}), "already swept"));
  SweepOptions small;
  small.max_points = 5;
  EXPECT_TRUE(contains(variants_error(base, {"n=4:6", "formation.columns=1:2"}, small),
                       "6 points, more than --max-points 5"));
  EXPECT_EQ(variants_error(base, {"n=4:8", "formation.columns=1"}, small), "");
  // Rounding integral values: n = 1.5 -> 2, a geometric axis' duplicates dropped.
  const auto g = variants(base, {"n=1:4:x1.2"});
  std::vector<double> ns;
  for (const auto& s : g) ns.push_back(s.sweep[0].second);
  // 1, 1.2, 1.44, 1.73, 2.07, 2.49, 2.99, 3.58 -> 1, 1, 1, 2, 2, 2, 3, 4
  EXPECT_EQ(ns, (std::vector<double>{1, 2, 3, 4}));
}

TEST(Sweep, TypedValuesOfIntegralKeysMustBeWhole) {
  const Scenario base = load_builtin("random-nc4");
  // A typed 2.5 robots is a mistake, not "2": the argument and the value are named.
  for (const char* bad : {"n=2.5", "n=2,3.5", "formation.columns=2.5"}) {
    const std::string e = variants_error(base, {bad});
    EXPECT_TRUE(contains(e, std::string("--set '") + bad + "'")) << e;
    EXPECT_TRUE(contains(e, "whole numbers")) << e;
  }
  // Ranges are rounded (documented): 4, 4.5, 5, 5.5, 6 -> 4, 5 (4.5 to even), 6.
  std::vector<double> ns;
  for (const auto& v : variants(base, {"n=4:6:0.5"})) ns.push_back(v.sweep[0].second);
  EXPECT_EQ(ns, (std::vector<double>{4, 5, 6}));
}

TEST(Sweep, AKeyInCapitalsIsReportedAsUnknownNotAsABadName) {
  // Table 2.1 writes d_F; the scenario key is local.delay_full_s. The variant's name is built
  // from the key, so a capital letter used to fail as "key 'name': must use only [a-z0-9_.-]".
  const std::string e = variants_error(load_builtin("random-nc10"), {"local.d_F=1"});
  EXPECT_TRUE(contains(e, "--set 'local.d_F=1'")) << e;
  EXPECT_TRUE(contains(e, "unknown key")) << e;
  EXPECT_TRUE(contains(e, "delay_full_s")) << e;  // the allowed keys are listed
  EXPECT_FALSE(contains(e, "'name'")) << e;
}

TEST(Sweep, AMillionValueAxisMeetsTheGridLimit) {
  // The grid limit is checked after rounding and de-duplication, which used a quadratic
  // search: 10^6 values took minutes before the error.
  const std::string e = variants_error(load_builtin("random-nc4"), {"n=1:1000000:1"});
  EXPECT_TRUE(contains(e, "1000000 points, more than --max-points 1000")) << e;
}

TEST(Sweep, SquareFormationColumns) {
  const Scenario sc = load_builtin("scaling");
  ASSERT_TRUE(sc.square_columns);
  EXPECT_EQ(sc.formation_for(10000).columns, 100);
  EXPECT_EQ(sc.formation_for(10001).columns, 101);
  EXPECT_EQ(sc.formation_for(9999).columns, 100);
  EXPECT_EQ(sc.formation_for(1).columns, 1);
  EXPECT_EQ(sc.formation_for(2).columns, 2);
  // The built-in's default grid: 100, 316, 1000, 3162, 10000.
  std::vector<double> ns;
  for (const auto& v : variants(sc, sc.sweep_set)) ns.push_back(v.sweep[0].second);
  EXPECT_EQ(ns, (std::vector<double>{100, 316, 1000, 3162, 10000}));
  // A bad value names the key and the two allowed forms.
  try {
    parse_scenario(
        "name = \"t\"\n[formation]\ncolumns = \"round\"\n[robots]\ngenerator = "
        "\"disc\"\ncount = 4\n",
        "bad.toml");
    ADD_FAILURE();
  } catch (const ScenarioError& e) {
    EXPECT_TRUE(contains(e.what(), "bad.toml:3: key 'formation.columns'")) << e.what();
    EXPECT_TRUE(contains(e.what(),
                         "must be an integer in [1, 1000], got a string other than "
                         "\"square\""))
        << e.what();
  }
}

TEST(Sweep, SquareRunsRecordTheirColumns) {
  Scenario sc = variants(load_builtin("scaling"), {"n=10"}, {.runs = 1})[0];
  sc.pairing = Pairing::None;
  const RunRecord r = execute_task(sc, Task{0, 0, false, 0.0, 0}, 1, NAN);
  EXPECT_EQ(r.n, 10);
  EXPECT_EQ(r.columns, 4);  // ceil(sqrt(10))
  EXPECT_EQ(r.sweep, sc.sweep);
  EXPECT_GT(r.steps, 0);
}

TEST(Sweep, GridPointsArePairedRunByRun) {
  // Common random numbers: every point of a policy-parameter sweep draws run I's seed as the
  // base scenario does, so run I starts from the same robots at every point.
  const Scenario base = load_builtin("random-nc4");
  const auto v =
      variants(base, {"local.delay_unsure_s=0.3,1.2", "formation.columns=2,4"}, {.runs = 6});
  ASSERT_EQ(v.size(), 4u);
  const std::uint64_t campaign = 201706;
  for (const Scenario& s : v) {
    EXPECT_EQ(s.seed_name, "random-nc4") << s.name;
    for (long r = 0; r < 6; ++r) {
      EXPECT_EQ(run_seed(s, r, campaign), run_seed(v[0], r, campaign)) << s.name << " run " << r;
      EXPECT_EQ(s.robot_count(r, run_seed(s, r, campaign)),
                v[0].robot_count(r, run_seed(v[0], r, campaign)));
    }
  }
  // Distinct names still (records, resume and merge key on them).
  EXPECT_NE(v[0].name, v[1].name);
  // A base that names its own seed scenario keeps it (the *-crowd built-ins pair with the
  // faithful series).
  const Scenario crowd = load_builtin("random-nc10-crowd");
  ASSERT_FALSE(crowd.seed_name.empty());
  EXPECT_EQ(variants(crowd, {"local.delay_unsure_s=0.3"}, {.runs = 2})[0].seed_name,
            crowd.seed_name);
}

TEST(Sweep, RecordsOrderNumericallyAndRoundTrip) {
  RunRecord a, b;
  a.scenario = "s-n-1000";
  a.sweep = {{"n", 1000}, {"local.delay_full_s", 2.5}};
  b.scenario = "s-n-400";
  b.sweep = {{"n", 400}, {"local.delay_full_s", 2.5}};
  a.policy = b.policy = "local";
  a.n = b.n = 5;
  a.columns = b.columns = 2;
  const auto c = canonical({a, b});
  EXPECT_EQ(c[0].scenario, "s-n-400");  // by value, not by name
  a.steps = 1234;
  a.paired_steps = 99;
  a.paired_wall_time_s = 0.125;
  a.peak_memory_mb = 17.5;
  const RunRecord back = parse_json_line(to_json_line(a));
  EXPECT_EQ(back.sweep, a.sweep);  // in --set order
  EXPECT_EQ(back.steps, 1234);
  EXPECT_EQ(back.paired_steps, 99);
  EXPECT_EQ(back.paired_wall_time_s, 0.125);
  EXPECT_EQ(back.peak_memory_mb, 17.5);
  const std::vector<std::string> keys = sweep_keys_of(c);
  EXPECT_EQ(keys, (std::vector<std::string>{"n", "local.delay_full_s"}));
  EXPECT_TRUE(contains(csv_header(keys), ",sweep.n,sweep.local.delay_full_s"));
  EXPECT_TRUE(to_csv_line(a, keys).ends_with(",1000,2.5"));
  // A record without the new fields (older files, the golden records) still reads.
  RunRecord plain;
  plain.n = plain.columns = 1;
  const std::string old = to_json_line(plain);
  EXPECT_EQ(parse_json_line(old).steps, -1);
}

TEST(Sweep, TableAgainstHandComputedValues) {
  std::vector<RunRecord> recs;
  auto add = [&](double n, long run, double tl, double to, double wl, double wo, long steps) {
    RunRecord r;
    r.scenario = "s-n-" + std::to_string(static_cast<int>(n));
    r.policy = "local";
    r.run = run;
    r.n = static_cast<int>(n);
    r.converged = true;
    r.convergence_time_s = tl;
    r.optimal_time_s = to;
    r.ratio = tl / to;
    r.wall_time_s = wl;
    r.paired_wall_time_s = wo;
    r.steps = steps;
    r.paired_steps = steps / 2;
    r.peak_memory_mb = 10.0 + run;
    r.sweep = {{"n", n}};
    recs.push_back(r);
  };
  add(20, 0, 10, 5, 1.0, 0.5, 100);
  add(20, 1, 14, 7, 3.0, 1.5, 300);
  add(5, 0, 4, 4, 0.5, 0.25, 50);
  const auto t = swarmform::reports::summarise_sweep(recs);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].values[0], 5);  // ordered by value
  const auto& r = t.rows[1];
  EXPECT_EQ(r.runs, 2);
  EXPECT_EQ(r.converged_local, 2);
  EXPECT_EQ(r.converged_optimal, 2);
  EXPECT_DOUBLE_EQ(r.local_mean_s, 12.0);
  // t interval: 12 +- t(0.975, 1) * sd / sqrt(2), sd = 2 sqrt(2): 12 +- 12.706 * 2.
  EXPECT_NEAR(r.local_ci.high, 12.0 + 12.7062047 * 2.0, 1e-5);
  EXPECT_DOUBLE_EQ(r.optimal_mean_s, 6.0);
  EXPECT_DOUBLE_EQ(r.ratio_median, 2.0);
  EXPECT_DOUBLE_EQ(r.local_wall_s, 2.0);  // local only, not local + optimal
  EXPECT_DOUBLE_EQ(r.optimal_wall_s, 1.0);
  EXPECT_DOUBLE_EQ(r.local_robot_steps_per_s, 20.0 * 400 / 4.0);
  EXPECT_DOUBLE_EQ(r.optimal_robot_steps_per_s, 20.0 * 200 / 2.0);
  EXPECT_DOUBLE_EQ(r.peak_memory_mb, 11.0);
  const std::string csv = swarmform::reports::sweep_csv(t);
  EXPECT_TRUE(csv.starts_with("n,runs,n_min,n_max,converged_local")) << csv;
  EXPECT_TRUE(contains(swarmform::reports::sweep_markdown(t), "Sweep over n = 5, 20"));
}
