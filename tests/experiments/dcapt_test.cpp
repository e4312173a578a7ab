// D-CAPT (solvers/dcapt) in the campaign: the scenario keys of `[policy] kind = "d-capt"` and
// their errors, the seven d-capt twins of the thesis scenarios (identical but for the policy),
// and runs through the engine: convergence, trading, determinism. The trade itself is tested
// in tests/solvers/dcapt/trade_test.cpp, the policy table in tests/solvers/dcapt/dcapt_policy_test.cpp;
// the measured 1,300-run comparison is in docs/notes/2026-12-25-d-capt.md.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/initial_configuration.hpp"
#include "swarmform/experiments/scenario.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

namespace {

const char* const kTwins[] = {"level-1", "level-2",     "level-3",   "level-4",
                              "level-5", "random-nc10", "random-nc4"};

std::string scenario_text(const std::string& policy_lines) {
  return "name = \"t\"\n"
         "[formation]\ncolumns = 4\nspacing_m = 1.4\n"
         "[robots]\ngenerator = \"disc\"\ncount = 12\n"
         "[policy]\n" +
         policy_lines + "\n[runs]\ncount = 2\n";
}

std::string parse_error(const std::string& policy_lines) {
  try {
    parse_scenario(scenario_text(policy_lines), "t.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

using Options = std::vector<std::pair<std::string, std::string>>;

TEST(DcaptScenario, KeysBecomeTheBuiltInTablesOptions) {
  // kind = "d-capt" is the built-in table of the policy interface, run like a plug-in (its
  // records' policy field "d-capt@1.0"); the [policy] keys are its options, the goal set
  // follows the baseline (centred under the default engine rules profile).
  const Scenario plain = parse_scenario(scenario_text("kind = \"d-capt\""), "t.toml");
  EXPECT_EQ(plain.policy, PolicyKind::Plugin);
  EXPECT_EQ(plain.plugin.path, "builtin:d-capt");
  EXPECT_EQ(plain.plugin.options, (Options{{"initial", "shuffled"}, {"last_row", "centred"}}));
  const Scenario set = parse_scenario(
      scenario_text("kind = \"d-capt\"\nrange_m = 5.5\nupdate_rate_hz = 2.5\ninitial = \"id\"\n"
                    "baseline = \"last-row-free\""),
      "t.toml");
  EXPECT_EQ(set.plugin.options, (Options{{"range_m", "5.5"},
                                         {"update_rate_hz", "2.5"},
                                         {"initial", "id"},
                                         {"last_row", "row-major"}}));
  EXPECT_EQ(parse_scenario(scenario_text("kind = \"local\""), "t.toml").policy, PolicyKind::Local);
}

TEST(DcaptScenario, BadValuesNameFileLineKeyAndRange) {
  struct Case {
    const char* lines;
    const char* expect;
  };
  const Case cases[] = {
      {"kind = \"d-capt\"\nrange_m = -1", "t.toml:10: key 'policy.range_m'"},
      {"kind = \"d-capt\"\nrange_m = 1000.5", "[0, 1000]"},
      {"kind = \"d-capt\"\nrange_m = \"far\"", "policy.range_m"},
      {"kind = \"d-capt\"\nupdate_rate_hz = 0", "(0, 10]"},
      {"kind = \"d-capt\"\nupdate_rate_hz = 20", "t.toml:10: key 'policy.update_rate_hz'"},
      {"kind = \"d-capt\"\ninitial = \"sorted\"", "\"shuffled\", \"id\""},
      {"kind = \"local\"\nrange_m = 3", "allowed only with kind = \"d-capt\""},
      {"kind = \"optimal\"\npairing = \"none\"\nupdate_rate_hz = 3", "policy.update_rate_hz"},
      {"kind = \"dcapt\"", "\"d-capt\""},
      {"kind = \"d-capt\"\nlibrary = \"x.so\"", "only with kind = \"plugin\""},
  };
  for (const Case& c : cases) {
    const std::string e = parse_error(c.lines);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.lines << "\n -> " << e;
  }
}

TEST(DcaptScenario, TwinsDifferOnlyInThePolicy) {
  for (const char* base : kTwins) {
    const Scenario a = load_builtin(base);
    const Scenario b = load_builtin(std::string(base) + "-d-capt");
    SCOPED_TRACE(base);
    EXPECT_EQ(a.policy, PolicyKind::Local);
    EXPECT_EQ(b.policy, PolicyKind::Plugin);
    EXPECT_EQ(b.plugin.path, "builtin:d-capt");
    EXPECT_FALSE(b.in_reproduce);
    EXPECT_EQ(b.seed_name, base);
    EXPECT_EQ(a.pairing, b.pairing);
    EXPECT_EQ(a.baseline, b.baseline);
    EXPECT_EQ(a.runs, b.runs);
    EXPECT_EQ(a.report.table, b.report.table);
    EXPECT_EQ(a.report.bins.size(), b.report.bins.size());
    EXPECT_EQ(a.simulation.time_limit_s, b.simulation.time_limit_s);
    EXPECT_EQ(a.formation.columns, b.formation.columns);
    EXPECT_EQ(a.formation.spacing_m, b.formation.spacing_m);
    // The same runs: seeds, robot counts and start positions, run by run.
    for (long run = 0; run < a.runs; run += std::max(1, a.runs / 7)) {
      const std::uint64_t sa = run_seed(a, run, kDefaultCampaignSeed);
      ASSERT_EQ(sa, run_seed(b, run, kDefaultCampaignSeed));
      const int n = a.robot_count(run, sa);
      ASSERT_EQ(n, b.robot_count(run, sa));
      const auto ca = make_initial_configuration(a, n, sa);
      const auto cb = make_initial_configuration(b, n, sa);
      ASSERT_EQ(ca.initial.positions.size(), cb.initial.positions.size());
      for (std::size_t k = 0; k < ca.initial.positions.size(); ++k)
        ASSERT_TRUE(ca.initial.positions[k] == cb.initial.positions[k]) << run << " " << k;
    }
  }
}

TEST(DcaptRuns, ConvergeTradeAndBeatTheirUntradedStart) {
  // Level 1 (41 robots), runs 0-2: D-CAPT converges; with h = 0 (no trade: the shuffled deal
  // kept) the same runs are far slower (26 s against 8 s over runs 0-9) or do not converge.
  const Scenario sc = load_builtin("level-1-d-capt");
  const Scenario none =
      parse_scenario(with_override(sc.text, sc.source, "policy.range_m", 0.0), sc.source);
  ASSERT_EQ(none.plugin.options.front(), (std::pair<std::string, std::string>{"range_m", "0"}));
  for (long run = 0; run < 3; ++run) {
    const SimulationOutput d = simulate_run(sc, run, PolicyKind::Plugin, kDefaultCampaignSeed);
    ASSERT_TRUE(d.result.outcome.converged()) << run << " " << to_string(d.result.outcome.label);
    EXPECT_GT(d.result.goal_changes, 0) << run;
    const SimulationOutput u = simulate_run(none, run, PolicyKind::Plugin, kDefaultCampaignSeed);
    EXPECT_EQ(u.result.goal_changes, 0) << run;
    if (u.result.outcome.converged()) {
      EXPECT_GT(u.result.outcome.convergence_time_s, 1.5 * d.result.outcome.convergence_time_s)
          << run;
    }
    // The cost metric: the held goals from the start positions, above the optimum's.
    const SimulationOutput o = simulate_run(sc, run, PolicyKind::Optimal, kDefaultCampaignSeed);
    EXPECT_GE(d.assignment_cost_m2, o.assignment_cost_m2 * (1 - 1e-12)) << run;
    EXPECT_LT(d.assignment_cost_m2, u.assignment_cost_m2) << run;
  }
}

TEST(DcaptRuns, SmallRandomRunsConvergeAndAreReproducible) {
  const Scenario sc = load_builtin("random-nc4-d-capt");
  for (long run = 0; run < 12; ++run) {
    const SimulationOutput a = simulate_run(sc, run, PolicyKind::Plugin, kDefaultCampaignSeed);
    ASSERT_TRUE(a.result.outcome.converged()) << run << " " << to_string(a.result.outcome.label);
    if (run % 4 != 0) continue;
    const SimulationOutput b = simulate_run(sc, run, PolicyKind::Plugin, kDefaultCampaignSeed);
    EXPECT_EQ(a.result.outcome.convergence_time_s, b.result.outcome.convergence_time_s);
    EXPECT_EQ(a.result.steps, b.result.steps);
    EXPECT_EQ(a.assignment_cost_m2, b.assignment_cost_m2);
    ASSERT_EQ(a.final_positions.size(), b.final_positions.size());
    for (std::size_t k = 0; k < a.final_positions.size(); ++k)
      EXPECT_TRUE(a.final_positions[k] == b.final_positions[k]);
    // Another campaign seed, another deal and phases: another run.
    const SimulationOutput c = simulate_run(sc, run, PolicyKind::Plugin, kDefaultCampaignSeed + 1);
    EXPECT_NE(a.assignment_cost_m2, c.assignment_cost_m2);
  }
}
