// Scenario parsing: every built-in parses; bad input names file, line, key and allowed range.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../support/scenario_errors.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/initial_configuration.hpp"
#include "swarmform/experiments/scenario.hpp"

using namespace swarmform::experiments;
using swarmform::RuleChoice;

namespace {

const std::string kMinimal = R"(name = "t"
[robots]
generator = "disc"
count = 12
)";

std::string error_of(const std::string& text) {
  return swarmform::test::scenario_error(text, "bad.toml");
}

using swarmform::test::contains;

}  // namespace

TEST(Scenario, BuiltinsParseAndMatchTheirFileNames) {
  ASSERT_GE(builtin_scenarios().size(), 7u);
  for (const BuiltinScenario& b : builtin_scenarios()) {
    const Scenario sc = load_builtin(b.name);
    EXPECT_EQ(sc.name, b.name);
    EXPECT_FALSE(sc.description.empty()) << b.name;
  }
  EXPECT_THROW(load_builtin("no-such"), ScenarioError);
}

TEST(Scenario, BuiltinGroupsRunTheirMembers) {
  // `swarmform run shape-arc` (issue 13's name) runs both arc series; a plain name one scenario.
  const std::vector<Scenario> arc = resolve_scenarios("shape-arc");
  ASSERT_EQ(arc.size(), 2u);
  EXPECT_EQ(arc[0].name, "shape-arc-nc4");
  EXPECT_EQ(arc[1].name, "shape-arc-nc10");
  int runs = 0;
  for (const Scenario& sc : arc) {
    EXPECT_EQ(sc.formation.shape, swarmform::FormationShape::Arc);
    runs += sc.runs;
  }
  EXPECT_GE(runs, 500);
  const std::vector<Scenario> wedge = resolve_scenarios("shape-wedge");
  ASSERT_EQ(wedge.size(), 2u);
  for (const Scenario& sc : wedge) EXPECT_EQ(sc.formation.shape, swarmform::FormationShape::Wedge);
  for (const BuiltinGroup& g : builtin_groups()) {
    EXPECT_EQ(find_builtin(g.name), nullptr) << g.name;  // a group never hides a scenario
    for (const std::string_view m : g.members) EXPECT_NE(find_builtin(m), nullptr) << m;
  }
  const std::vector<Scenario> path = resolve_scenarios("shape-path");
  ASSERT_EQ(path.size(), 3u);
  EXPECT_EQ(path[0].name, "shape-path-nc4");
  EXPECT_EQ(path[1].name, "shape-path-bend-nc4");
  EXPECT_EQ(path[2].name, "shape-path-nc10");
  runs = 0;
  for (const Scenario& sc : path) {
    EXPECT_EQ(sc.formation.shape, swarmform::FormationShape::Path);
    runs += sc.runs;
  }
  EXPECT_GE(runs, 500);
  // The two bends lie inside the rows in use: rounded, and rejected with sharp corners.
  for (const Scenario* sc : {&path[1], &path[2]}) {
    EXPECT_GT(sc->formation.path_corner_radius_m, 0.0) << sc->name;
    swarmform::FormationDef sharp = sc->formation;
    sharp.path_corner_radius_m = 0.0;
    EXPECT_LT(swarmform::FormationSpace(sharp).min_place_distance(sharp.rows),
              sharp.spacing_m * (1 - 1e-9))
        << sc->name;
  }
  const std::vector<Scenario> one = resolve_scenarios("level-1");
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].name, "level-1");
  EXPECT_THROW(resolve_scenarios("no-such"), ScenarioError);
}

TEST(Scenario, LocalCrowdKindSetsTheCrowdRuleOnly) {
  const Scenario plain = parse_scenario(kMinimal, "f.toml");
  EXPECT_EQ(plain.policy, PolicyKind::Local);
  EXPECT_FALSE(plain.local.crowd);
  const Scenario crowd = parse_scenario(kMinimal + "[policy]\nkind = \"local-crowd\"\n", "f.toml");
  EXPECT_EQ(crowd.policy, PolicyKind::Local);
  EXPECT_TRUE(crowd.local.crowd);
  EXPECT_FALSE(parse_scenario(kMinimal + "[policy]\nkind = \"local\"\n", "f.toml").local.crowd);
  const Scenario opt = parse_scenario(kMinimal + "[policy]\nkind = \"optimal\"\n", "f.toml");
  EXPECT_EQ(opt.policy, PolicyKind::Optimal);
  EXPECT_FALSE(opt.local.crowd);
}

TEST(Scenario, SeedNameDrawsAnotherScenariosRunSeeds) {
  const Scenario a = parse_scenario(kMinimal, "a.toml");
  const Scenario b = parse_scenario(R"(name = "u"
[robots]
generator = "disc"
count = 12
[runs]
seed_name = "t"
)",
                                    "b.toml");
  const Scenario c = parse_scenario(R"(name = "u"
[robots]
generator = "disc"
count = 12
)",
                                    "c.toml");
  EXPECT_EQ(b.seed_name, "t");
  for (long run = 0; run < 50; ++run) {
    EXPECT_EQ(run_seed(a, run, 77), run_seed(b, run, 77)) << run;
    EXPECT_NE(run_seed(a, run, 77), run_seed(c, run, 77)) << run;  // by name otherwise
  }
  const std::string e = error_of(kMinimal + "[runs]\nseed_name = \"\"\n");
  EXPECT_TRUE(contains(e, "bad.toml:6: key 'runs.seed_name'")) << e;
}

TEST(Scenario, CrowdBuiltinsAreTheirFaithfulTwinWithTheCrowdRule) {
  // `swarmform run level-5 level-5-crowd` compares the two policies run by run: the same
  // robots, starts and update phases; only LocalParams::crowd differs.
  const std::vector<Scenario> crowd = resolve_scenarios("crowd");
  ASSERT_EQ(crowd.size(), 3u);
  for (const Scenario& k : crowd) {
    const std::string twin = k.name.substr(0, k.name.size() - std::string("-crowd").size());
    ASSERT_EQ(k.name, twin + "-crowd");
    const Scenario f = load_builtin(twin);
    EXPECT_TRUE(k.local.crowd) << k.name;
    EXPECT_FALSE(f.local.crowd) << twin;
    EXPECT_EQ(k.policy, f.policy);
    EXPECT_EQ(k.pairing, f.pairing);
    EXPECT_EQ(k.baseline, f.baseline);
    EXPECT_EQ(k.runs, f.runs);
    EXPECT_EQ(k.formation.columns, f.formation.columns);
    EXPECT_FALSE(k.in_reproduce);
    for (long run = 0; run < k.runs; run += 7) {
      const std::uint64_t s = run_seed(k, run, 201706);
      ASSERT_EQ(s, run_seed(f, run, 201706)) << k.name << " run " << run;
      EXPECT_EQ(k.robot_count(run, s), f.robot_count(run, s)) << k.name << " run " << run;
    }
  }
}

TEST(Scenario, TestLevelsAndSeriesFollowTheThesis) {
  const int counts[] = {41, 50, 60, 20, 150};
  const double optimal[] = {8.08, 5.83, 5.68, 12.92, 15.02};
  for (int k = 0; k < 5; ++k) {
    const Scenario sc = load_builtin("level-" + std::to_string(k + 1));
    EXPECT_EQ(sc.robots.count, counts[k]);
    EXPECT_EQ(sc.formation.columns, 10);
    EXPECT_DOUBLE_EQ(sc.formation.spacing_m, 1.4);
    EXPECT_EQ(sc.runs, 30);
    EXPECT_EQ(sc.pairing, Pairing::Reference);
    EXPECT_DOUBLE_EQ(sc.report.thesis_level.optimal_s, optimal[k]);
    EXPECT_EQ(make_initial_configuration(sc, sc.robots.count, 1).initial.positions.size(),
              static_cast<std::size_t>(counts[k]));
  }
  const Scenario s10 = load_builtin("random-nc10"), s4 = load_builtin("random-nc4");
  EXPECT_EQ(s10.runs, 304);
  EXPECT_EQ(s4.runs, 191);
  EXPECT_EQ(s10.pairing, Pairing::Paired);
  for (long r = 0; r < s10.runs; ++r) {
    const int n = s10.robot_count(r, 1000 + r);
    EXPECT_GE(n, 10);
    EXPECT_LE(n, 200);
  }
  EXPECT_EQ(reproduce_scenarios().size(), 7u);
}

TEST(Scenario, UnknownKeyNamesFileLineKeyAndAllowedKeys) {
  const std::string e = error_of(kMinimal + "\n[formation]\nspacing_m = 1.4\nspacng = 2\n");
  EXPECT_TRUE(contains(e, "bad.toml:8:")) << e;
  EXPECT_TRUE(contains(e, "formation.spacng")) << e;
  EXPECT_TRUE(contains(e, "spacing_m")) << e;  // the allowed keys are listed
  const std::string top = error_of("colour = 1\n" + kMinimal);
  EXPECT_TRUE(contains(top, "bad.toml:1:")) << top;
  EXPECT_TRUE(contains(top, "'colour'")) << top;
}

TEST(Scenario, WrongTypeNamesTheExpectedType) {
  const std::string e = error_of(kMinimal + "[formation]\ncolumns = \"ten\"\n");
  EXPECT_TRUE(contains(e, "bad.toml:6:")) << e;
  EXPECT_TRUE(contains(e, "formation.columns")) << e;
  EXPECT_TRUE(contains(e, "must be an integer in [1, 1000], got a string")) << e;
  const std::string f = error_of(kMinimal + "[formation]\ncolumns = 2.5\n");
  EXPECT_TRUE(contains(f, "got a float")) << f;
}

TEST(Scenario, OutOfRangeNamesTheAllowedRange) {
  const std::string e = error_of(kMinimal + "[formation]\nspacing_m = -1.0\n");
  EXPECT_TRUE(contains(e, "bad.toml:6: key 'formation.spacing_m'")) << e;
  EXPECT_TRUE(contains(e, "allowed (0, 100]")) << e;
  const std::string v = error_of(kMinimal + "[local]\nvision_short_d = 1.6\n");
  EXPECT_TRUE(contains(v, "local.vision_short_d")) << v;
  EXPECT_TRUE(contains(v, "(1, 1.5)")) << v;
  const std::string c = error_of(kMinimal + "[policy]\nkind = \"greedy\"\n");
  EXPECT_TRUE(contains(c, "\"local\", \"local-crowd\", \"optimal\"")) << c;
}

TEST(Scenario, ContactResolutionKeysSetThePhysicsAndAreRangeChecked) {
  const Scenario dflt = parse_scenario(kMinimal, "t.toml");
  EXPECT_EQ(dflt.simulation.physics.overlap_tolerance_m, 1e-3);
  EXPECT_EQ(dflt.simulation.physics.max_iterations, 16);
  const Scenario old = parse_scenario(
      kMinimal + "[simulation]\noverlap_tolerance_m = 0.0001\noverlap_max_sweeps = 4\n", "t.toml");
  EXPECT_EQ(old.simulation.physics.overlap_tolerance_m, 1e-4);
  EXPECT_EQ(old.simulation.physics.max_iterations, 4);
  const std::string e = error_of(kMinimal + "[simulation]\noverlap_tolerance_m = 0.02\n");
  EXPECT_TRUE(contains(e, "bad.toml:6: key 'simulation.overlap_tolerance_m'")) << e;
  EXPECT_TRUE(contains(e, "(0, 0.01]")) << e;
  const std::string z = error_of(kMinimal + "[simulation]\noverlap_max_sweeps = 0\n");
  EXPECT_TRUE(contains(z, "simulation.overlap_max_sweeps")) << z;
  EXPECT_TRUE(contains(z, "[1, 1000]")) << z;
}

TEST(Scenario, StructuralErrors) {
  EXPECT_TRUE(contains(error_of("name = \"t\"\n"), "key 'robots': required key missing"));
  EXPECT_TRUE(
      contains(error_of("name = \"t\"\n[robots]\ngenerator = \"disc\"\npositions = [[0, 0]]\n"),
               "only allowed with generator = \"explicit\""));
  EXPECT_TRUE(contains(error_of("name = \"t\"\n[robots]\ngenerator = \"regions\"\ncount = 3\n"
                                "[[robots.region]]\ncount = 2\ncentre = [0, 0]\n"),
                       "must equal the sum of the region counts (2)"));
  const std::string syntax = error_of("name = \"t\"\n[robots\n");
  EXPECT_TRUE(contains(syntax, "bad.toml:2:")) << syntax;
  EXPECT_TRUE(contains(syntax, "TOML syntax error")) << syntax;
}

TEST(Scenario, UnreadableFile) {
  try {
    load_scenario_file("/nonexistent/dir/x.toml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_TRUE(contains(e.what(), "/nonexistent/dir/x.toml: cannot read")) << e.what();
  }
}

TEST(Scenario, OverrideForSweeps) {
  const Scenario base = load_builtin("random-nc10");
  const Scenario v = parse_scenario(with_override(base.text, "x", "n", 30), "x");
  EXPECT_EQ(v.name, "random-nc10-n-30");
  EXPECT_EQ(v.robots.count, 30);
  EXPECT_TRUE(v.robots.strata.empty());
  const Scenario w =
      parse_scenario(with_override(base.text, "x", "simulation.time_limit_s", 60), "x");
  EXPECT_DOUBLE_EQ(w.simulation.time_limit_s, 60.0);
  EXPECT_THROW(with_override(base.text, "x", "simulation.no_such_key", 1), ScenarioError);
}

TEST(InitialConfiguration, DiscIsPureAndSeparated) {
  const Scenario sc = load_builtin("random-nc10");
  const auto a = make_initial_configuration(sc, 200, 42),
             b = make_initial_configuration(sc, 200, 42);
  ASSERT_EQ(a.initial.positions.size(), 200u);
  for (std::size_t k = 0; k < 200; ++k) {
    EXPECT_EQ(a.initial.positions[k], b.initial.positions[k]);
    EXPECT_EQ(a.initial.headings[k], b.initial.headings[k]);
  }
  for (std::size_t i = 0; i < 200; ++i)
    for (std::size_t j = i + 1; j < 200; ++j)
      ASSERT_GE(swarmform::abs(a.initial.positions[i] - a.initial.positions[j]),
                sc.robots.min_separation_m);
  EXPECT_GE(a.disc_radius_m, 5.0);
}

TEST(Scenario, RulesProfilesSetEveryChoiceAndKeysOverrideOne) {
  // Default (no [rules]): the engine profile, applied to the parameters the rules live in.
  const Scenario d = parse_scenario(kMinimal, "t.toml");
  EXPECT_EQ(d.rules.profile, kDefaultRulesProfile);
  EXPECT_EQ(d.local.contested, RuleChoice::Engine);
  EXPECT_EQ(d.simulation.drive.turn_in_place, RuleChoice::Engine);
  EXPECT_EQ(d.simulation.orca.infeasible, RuleChoice::Engine);
  EXPECT_EQ(d.simulation.convergence.end_test, RuleChoice::Engine);
  EXPECT_EQ(d.baseline, "centred");
  EXPECT_EQ(d.rules.describe(), "engine");
  // The text profile with one engine choice.
  const Scenario t =
      parse_scenario(kMinimal + "[rules]\nprofile = \"text\"\nend_test = \"engine\"\n", "t.toml");
  EXPECT_EQ(t.local.contested, RuleChoice::Text);
  EXPECT_EQ(t.simulation.drive.turn_in_place, RuleChoice::Text);
  EXPECT_EQ(t.simulation.orca.infeasible, RuleChoice::Text);
  EXPECT_EQ(t.simulation.convergence.end_test, RuleChoice::Engine);
  EXPECT_EQ(t.baseline, "row-major");
  EXPECT_EQ(t.rules.describe(), "text (end_test = engine)");
  // The velocity set follows the profile; ORCA's inputs and the update phase are in neither
  // profile (text unless given) and named in the description only when set.
  EXPECT_EQ(d.simulation.orca.velocity_set, RuleChoice::Engine);
  EXPECT_EQ(t.simulation.orca.velocity_set, RuleChoice::Text);
  EXPECT_EQ(d.simulation.orca.velocities, RuleChoice::Text);
  EXPECT_EQ(d.simulation.update_phase, RuleChoice::Text);
  const Scenario x =
      parse_scenario(kMinimal + "[rules]\nvelocity_set = \"text\"\norca_velocities = \"engine\"\n" +
                         "update_phase = \"engine\"\n",
                     "t.toml");
  EXPECT_EQ(x.simulation.orca.velocity_set, RuleChoice::Text);
  EXPECT_EQ(x.simulation.orca.velocities, RuleChoice::Engine);
  EXPECT_EQ(x.simulation.update_phase, RuleChoice::Engine);
  EXPECT_EQ(x.rules.describe(),
            "engine (velocity_set = text, orca_velocities = engine, update_phase = engine)");
  // The engine's link reset and movement strategy: in neither profile, passed to the local rules.
  EXPECT_EQ(d.local.link_reset, RuleChoice::Text);
  EXPECT_EQ(d.local.strategy_update, RuleChoice::Text);
  const Scenario l = parse_scenario(
      kMinimal + "[rules]\nlink_reset = \"engine\"\nstrategy_update = \"engine\"\n", "t.toml");
  EXPECT_EQ(l.local.link_reset, RuleChoice::Engine);
  EXPECT_EQ(l.local.strategy_update, RuleChoice::Engine);
  EXPECT_EQ(l.rules.describe(), "engine (link_reset = engine, strategy_update = engine)");
  EXPECT_THROW(parse_scenario(kMinimal + "[rules]\nlink_reset = \"both\"\n", "t.toml"),
               ScenarioError);
  // An explicit other baseline wins over the engine profile's centred one ...
  const Scenario b = parse_scenario(kMinimal + "[policy]\nbaseline = \"bottleneck\"\n", "t.toml");
  EXPECT_EQ(b.baseline, "bottleneck");
  // ... but not over an explicit optimal_last_row = "engine".
  const std::string e = error_of(kMinimal + "[rules]\noptimal_last_row = \"engine\"\n" +
                                 "[policy]\nbaseline = \"bottleneck\"\n");
  EXPECT_TRUE(contains(e, "bad.toml:8: key 'policy.baseline'")) << e;
}

TEST(Scenario, BadRuleValuesNameFileLineKeyAndChoices) {
  const std::string e = error_of(kMinimal + "[rules]\nprofile = \"thesis\"\n");
  EXPECT_TRUE(contains(e, "bad.toml:6: key 'rules.profile'")) << e;
  EXPECT_TRUE(contains(e, "\"text\", \"engine\"")) << e;
  const std::string k = error_of(kMinimal + "[rules]\nturn = \"engine\"\n");
  EXPECT_TRUE(contains(k, "bad.toml:6: key 'rules.turn'")) << k;
  EXPECT_TRUE(contains(k, "turn_in_place")) << k;
  const std::string b = error_of(kMinimal + "[rules]\nend_test = true\n");
  EXPECT_TRUE(contains(b, "key 'rules.end_test'")) << b;
}

TEST(Scenario, RulesOptionRewritesTheProfileOnly) {
  const std::string text = kMinimal + "[rules]\ncontested = \"engine\"\n";
  const Scenario s = parse_scenario(with_rules_profile(text, "t.toml", RuleChoice::Text), "t.toml");
  EXPECT_EQ(s.rules.profile, RuleChoice::Text);
  EXPECT_EQ(s.simulation.drive.turn_in_place, RuleChoice::Text);
  EXPECT_EQ(s.local.contested, RuleChoice::Engine);  // the file's single key still applies
  EXPECT_EQ(s.name, "t");
}

// Issue 9: counts from the input are checked before they are summed (the sums were int and
// overflowed), and the limits of 10^7 runs and 10^5 robots hold in total, not per entry.
TEST(Scenario, StrataRunsAndRegionCountsAreCheckedBeforeSumming) {
  std::string strata = "name = \"t\"\n[robots]\ngenerator = \"disc\"\n";
  for (int k = 0; k < 11; ++k) strata += "[[robots.strata]]\nmin = 4\nmax = 8\nruns = 1000000\n";
  const std::string e = error_of(strata);
  // The 11th stratum (line 3 + 10 x 4 + 1 + 3 = 47) takes the total past 10^7.
  EXPECT_TRUE(contains(e, "bad.toml:47: key 'robots.strata.runs'")) << e;
  EXPECT_TRUE(contains(e, "add up to 11000000, allowed [1, 10000000]")) << e;

  std::string regions = "name = \"t\"\n[robots]\ngenerator = \"regions\"\n";
  for (int k = 0; k < 3; ++k) regions += "[[robots.region]]\ncount = 40000\ncentre = [0, 0]\n";
  const std::string r = error_of(regions);
  EXPECT_TRUE(contains(r, "bad.toml:11: key 'robots.region.count'")) << r;
  EXPECT_TRUE(contains(r, "add up to 120000 robots, allowed [1, 100000]")) << r;
}

TEST(Scenario, ExplicitPositionsAreLimitedAndSeparated) {
  std::string many = "name = \"t\"\n[robots]\ngenerator = \"explicit\"\npositions = [\n";
  for (int k = 0; k < 100001; ++k)  // appended: GCC 12's -Wrestrict false positive on a + chain
    many.append("[").append(std::to_string(k)).append(", 0],\n");
  many += "]\n";
  const std::string e = error_of(many);
  EXPECT_TRUE(contains(e, "key 'robots.positions': 100001 positions, allowed [1, 100000]")) << e;

  const std::string same =
      "name = \"t\"\n[robots]\ngenerator = \"explicit\"\nmin_separation_m = 0.7\n"
      "positions = [[0, 0], [5, 0],\n  [5.5, 0.2]]\n";
  const std::string s = error_of(same);
  EXPECT_TRUE(contains(s, "bad.toml:6: key 'robots.positions': robots 1 (line 5) and 2 (line 6)"))
      << s;
  EXPECT_TRUE(contains(s, "closer than robots.min_separation_m = 0.7 m")) << s;
  EXPECT_EQ(error_of("name = \"t\"\n[robots]\ngenerator = \"explicit\"\n"
                     "positions = [[0, 0], [0.8, 0]]\n"),
            "");  // exactly the default separation (0.8 m) is allowed
}

TEST(Scenario, SpacingAndReachedAreCheckedAgainstTheOtherValuesAtParseTime) {
  const std::string d = error_of(kMinimal + "[formation]\nspacing_m = 0.3\n");
  EXPECT_TRUE(contains(d, "bad.toml:6: key 'formation.spacing_m'")) << d;
  EXPECT_TRUE(contains(d, "allowed [0.8, 100] m")) << d;  // 2 x 0.3 + 2 x 0.1
  const std::string smaller =
      error_of(kMinimal + "[formation]\nspacing_m = 0.5\n[simulation]\nrobot_radius_m = 0.2\n");
  EXPECT_TRUE(contains(smaller, "allowed [0.6, 100] m")) << smaller;  // from the other values
  const std::string r =
      error_of(kMinimal + "[formation]\nspacing_m = 0.8\n[local]\nreached_m = 0.5\n");
  EXPECT_TRUE(contains(r, "bad.toml:8: key 'local.reached_m'")) << r;
  EXPECT_TRUE(contains(r, "allowed (0, 0.4) m")) << r;
  EXPECT_FALSE(contains(r, "LocalParams")) << r;
  // reached_m left at its default (0.1) but the spacing makes it too large: the spacing line.
  const std::string def = error_of(kMinimal +
                                   "[formation]\nspacing_m = 0.15\n[simulation]\n"
                                   "robot_radius_m = 0.02\nconvergence_epsilon_m = 0.01\n");
  EXPECT_TRUE(contains(def, "bad.toml:6: key 'local.reached_m': value 0.1 (the default)")) << def;
  EXPECT_TRUE(contains(def, "allowed (0, 0.075) m")) << def;
}

TEST(Scenario, SpacingBelowFourRadiiIsValidButWarnsOfCaging) {
  // Gap between two robots on neighbouring places d - 2r; a robot (2r wide) passes only if
  // d >= 4r: 1.2 m for the default radius 0.3 m.
  const Scenario narrow = parse_scenario(kMinimal + "[formation]\nspacing_m = 1.0\n", "n.toml");
  ASSERT_EQ(narrow.warnings.size(), 1u);
  EXPECT_TRUE(contains(narrow.warnings[0],
                       "n.toml:6: key 'formation.spacing_m': value 1 is below "
                       "4 x simulation.robot_radius_m = 1.2 m"))
      << narrow.warnings[0];
  EXPECT_TRUE(
      parse_scenario(kMinimal + "[formation]\nspacing_m = 1.2\n", "n.toml").warnings.empty());
  EXPECT_TRUE(parse_scenario(kMinimal, "n.toml").warnings.empty());  // d = 1.4 m, the thesis's
  // The bound follows the radius: 1.0 m is wide enough for robots of radius 0.25 m.
  EXPECT_TRUE(parse_scenario(kMinimal + "[formation]\nspacing_m = 1.0\n[simulation]\n"
                                        "robot_radius_m = 0.25\n",
                             "n.toml")
                  .warnings.empty());
}

TEST(Scenario, NonAsciiBareKeyIsRejectedBeforeTomlxx) {
  const std::string e = error_of("name = \"t\"\n\xC3\xA9t\xC3\xA9 = 1\n");
  EXPECT_TRUE(contains(e, "bad.toml:2:1: non-ASCII character outside a string or comment")) << e;
  EXPECT_TRUE(contains(error_of("name = \"t\"\n[r\xC3\xB6\x62ots]\n"), "bad.toml:2:3: non-ASCII"));
  // Inside strings (all four forms) and comments non-ASCII stays legal.
  EXPECT_EQ(error_of(kMinimal + "# d\xC3\xA9j\xC3\xA0 vu\n"), "");
  EXPECT_EQ(error_of("name = \"t\"\ndescription = \"\xC3\xA9 \\\" \xC3\xA9\"\n[robots]\n"
                     "generator = \"disc\"\ncount = 2\n"),
            "");
  EXPECT_EQ(error_of("name = \"t\"\ndescription = '''\n\xC3\xA9\n'''\n[robots]\n"
                     "generator = \"disc\"\ncount = 2\n"),
            "");
  EXPECT_EQ(error_of("name = \"t\"\n\"cl\xC3\xA9\" = 1\n"),
            "bad.toml:2: key 'cl\xC3\xA9': unknown key (allowed in the top level: name, "
            "description, reproduce, formation, robots, policy, local, rules, simulation, faults, "
            "motion, reorganise, runs, report, calibration, sweep)");
}

TEST(Scenario, TableHeaderWithoutAKeyIsRejectedBeforeTomlxx) {
  // toml++ 3.3.0 asserts on these without NDEBUG (the Debug preset): rejected first, with the
  // file, line, column and toml++'s Release-build message.
  const std::string e = error_of("name = \"t\"\n[ =\n");
  EXPECT_EQ(e,
            "bad.toml:2:3: TOML syntax error: Error while parsing key: expected bare key starting "
            "character or string delimiter, saw '='");
  for (const char* text : {"[ .", "[.", "[[ ,]]", "[ #", "[\t}", "[ \n", "[ \r\n", "  [ =x]"})
    EXPECT_TRUE(contains(error_of(std::string("name = \"t\"\n") + text), "bad.toml:2:")) << text;
  // Arrays that start a line inside a value are not table headers.
  EXPECT_EQ(error_of("name = \"t\"\n[robots]\ngenerator = \"explicit\"\npositions = [\n"
                     "  [ +1.0, 0.0],\n  [ -1.0, 0.0],\n]\n"),
            "");
  // Valid headers still pass: quoted keys, spaces, arrays of tables.
  EXPECT_EQ(error_of("name = \"t\"\n[ robots ]\ngenerator = \"disc\"\ncount = 2\n"), "");
  EXPECT_EQ(error_of("name = \"t\"\n[ \"robots\" ]\ngenerator = \"disc\"\ncount = 2\n"), "");
}

TEST(Scenario, DirectoriesAndDevicesAreNotScenarioFiles) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  try {
    load_scenario_file(dir);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_TRUE(contains(e.what(), dir + ": is a directory, not a scenario file")) << e.what();
  }
  try {
    load_scenario_file("/dev/zero");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_TRUE(contains(e.what(), "/dev/zero: larger than 16 MiB")) << e.what();
  }
}

TEST(Scenario, AReorganisedSpacingBelowTheRobotsIsRefused) {
  // formation.spacing_m must hold two robots on neighbouring places (d >= 2 r + 2 eps =
  // 0.8 m); the new d of a reorganisation must too. 0.5 m used to pass, and every run then
  // timed out after the change.
  auto text = [](const std::string& d) {
    return "name = \"t\"\n[formation]\ncolumns = 4\n[robots]\ngenerator = \"disc\"\n"
           "count = 20\n[reorganise]\nat_s = 5.0\nspacing_m = " +
           d + "\n";
  };
  EXPECT_NO_THROW(parse_scenario(text("0.8"), "ok.toml"));
  for (const char* d : {"0.5", "0.79"}) {
    const std::string e = error_of(text(d));
    EXPECT_TRUE(contains(e, "bad.toml:9: key 'reorganise.spacing_m': value " + std::string(d) +
                                " is below the robot diameter plus margin, allowed [0.8, 100] m"))
        << e;
  }
}

TEST(Scenario, ReorganisedShapesAreCheckedAndGetTheirRows) {
  // A [reorganise] of a non-column shape builds a new formation: it gets the same checks as
  // the file's (errors at the [reorganise] key) and, with fewer columns, more rows.
  auto text = [](const std::string& reorganise) {
    return "name = \"t\"\n[formation]\ncolumns = 4\nshape = \"arc\"\narc_radius_m = 20.0\n"
           "[robots]\ngenerator = \"disc\"\ncount = 40\n[reorganise]\nat_s = 5.0\n" +
           reorganise;
  };
  EXPECT_NO_THROW(parse_scenario(text("columns = 5\n"), "ok.toml"));
  // 6 columns put the outer column 1.99 m apart along the arc, beyond V_s = 1.96 m.
  const std::string e6 = error_of(text("columns = 6\n"));
  EXPECT_TRUE(contains(e6,
                       "bad.toml:11: key 'reorganise.columns': shape \"arc\" after the "
                       "reorganisation: neighbouring places"))
      << e6;
  // 30 columns of 1.4 m need R >= 21 m.
  const std::string e = error_of(text("columns = 30\n"));
  EXPECT_TRUE(contains(e, "bad.toml:11: key 'reorganise.columns'") &&
              contains(e, "after the reorganisation"))
      << e;
  // 4 columns of 11 m need R >= 22 m.
  const std::string e2 = error_of(text("spacing_m = 11.0\n"));
  EXPECT_TRUE(contains(e2, "key 'reorganise.spacing_m'")) << e2;
  swarmform::FormationDef before;
  before.shape = swarmform::FormationShape::Wedge;
  before.columns = 4;
  before.rows = 12;  // 40 robots
  const auto wedge = swarmform::FormationShape::Wedge;
  EXPECT_EQ(swarmform::reorganised_rows(before, wedge, 2, 40), 22);  // ceil(40 / 2) + 2
  EXPECT_EQ(swarmform::reorganised_rows(before, wedge, 8, 40), 12);  // never fewer than before
  swarmform::FormationDef column;
  // The column has no row bound; a column changing into an arc gets the rows it needs.
  EXPECT_EQ(swarmform::reorganised_rows(column, swarmform::FormationShape::Column, 2, 40), 0);
  EXPECT_EQ(swarmform::reorganised_rows(column, swarmform::FormationShape::Arc, 4, 40), 12);
}

TEST(Scenario, FormationShapesAreParsedAndChecked) {
  auto with_formation = [](const std::string& formation, int count) {
    return "name = \"t\"\n[formation]\n" + formation +
           "[robots]\ngenerator = \"disc\"\ncount = " + std::to_string(count) + "\n";
  };
  const Scenario arc = parse_scenario(
      with_formation("columns = 4\nshape = \"arc\"\narc_radius_m = 20.0\n", 41), "ok.toml");
  EXPECT_EQ(arc.formation.shape, swarmform::FormationShape::Arc);
  EXPECT_DOUBLE_EQ(arc.formation.arc_radius_m, 20.0);
  EXPECT_EQ(arc.formation.rows, 11 + 2);  // ceil(41 / 4) rows + 2 of slack
  const Scenario wedge = parse_scenario(
      with_formation("columns = 10\nshape = \"wedge\"\nwedge_angle_deg = 120\n", 200), "ok.toml");
  EXPECT_DOUBLE_EQ(wedge.formation.wedge_angle_deg, 120.0);
  EXPECT_EQ(wedge.formation.rows, 22);
  // Path: o = P_0, b1 = P_1 - P_0; a corner beyond the rows built is allowed.
  const Scenario path = parse_scenario(
      with_formation("columns = 4\nshape = \"path\"\npath = [[1, 2], [1, 40], [30, 60]]\n", 80),
      "ok.toml");
  EXPECT_EQ(path.formation.shape, swarmform::FormationShape::Path);
  ASSERT_EQ(path.formation.path.size(), 3u);
  EXPECT_EQ(path.formation.origin, (swarmform::Vec2{1, 2}));
  EXPECT_EQ(path.formation.column_dir, (swarmform::Vec2{0, 38}));
  EXPECT_EQ(path.formation.rows, 22);
  // Rounded corners: the same path's corner inside the rows, rejected sharp (below), passes.
  const Scenario rounded = parse_scenario(
      with_formation("columns = 4\nshape = \"path\"\npath = [[0, 0], [0, 10], [26, 25]]\n"
                     "path_corner_radius_m = 15\n",
                     80),
      "ok.toml");
  EXPECT_DOUBLE_EQ(rounded.formation.path_corner_radius_m, 15.0);
  EXPECT_DOUBLE_EQ(path.formation.path_corner_radius_m, 0.0);  // sharp by default
  // Column scenarios are untouched: no rows.
  EXPECT_EQ(parse_scenario(kMinimal, "ok.toml").formation.rows, 0);

  struct Bad {
    std::string formation;
    int count;
    std::string message;
  };
  const Bad bad[] = {
      {"shape = \"ring\"\n", 12,
       "bad.toml:3: key 'formation.shape': value \"ring\" is not allowed, allowed: \"column\", "
       "\"arc\", \"wedge\""},
      {"shape = \"arc\"\n", 12, "key 'formation.arc_radius_m': required key missing"},
      {"shape = \"wedge\"\n", 12, "key 'formation.wedge_angle_deg': required key missing"},
      {"columns = 10\nshape = \"arc\"\narc_radius_m = 6.5\n", 12,
       "bad.toml:5: key 'formation.arc_radius_m': value 6.5 is out of range, allowed [7, "},
      {"columns = 10\nshape = \"arc\"\narc_radius_m = 9.0\n", 200,
       "bad.toml:5: key 'formation.arc_radius_m': formation.arc_radius_m = 9: the arc closes "
       "after 11 rows of 10 columns, but 22 rows are needed"},
      {"columns = 5\nshape = \"wedge\"\nwedge_angle_deg = 50.0\n", 20,
       "bad.toml:5: key 'formation.wedge_angle_deg': shape \"wedge\": two places of rows 0..5 (20 "
       "robots + 2 rows) are 1.18333 m apart, closer than spacing_m = 1.4 m"},
      {"columns = 10\nshape = \"arc\"\narc_radius_m = 20.0\n", 200,
       "bad.toml:5: key 'formation.arc_radius_m': shape \"arc\": neighbouring places ("},
      {"columns = 10\nshape = \"arc\"\narc_radius_m = 20.0\n", 200,  // outer column chord
       "9) are 2.68759 m apart, farther than V_s = local.vision_short_d d = 1.96 m"},
      {"columns = 4\nshape = \"wedge\"\nwedge_angle_deg = 80.0\n", 20,
       "bad.toml:5: key 'formation.wedge_angle_deg': shape \"wedge\": neighbouring places"},
      {"columns = 5\nshape = \"wedge\"\nwedge_angle_deg = 0.5\n", 20,
       "bad.toml:5: key 'formation.wedge_angle_deg': value 0.5 is out of range, allowed [1, 180]"},
      {"arc_radius_m = 20.0\n", 12,
       "bad.toml:3: key 'formation.arc_radius_m': only allowed with shape = \"arc\""},
      {"shape = \"arc\"\nwedge_angle_deg = 90.0\narc_radius_m = 20.0\n", 12,
       "bad.toml:4: key 'formation.wedge_angle_deg': only allowed with shape = \"wedge\""},
      {"shape = \"path\"\n", 12, "key 'formation.path': required key missing"},
      {"shape = \"path\"\npath = [[0, 0]]\n", 12,
       "bad.toml:4: key 'formation.path': has 1 points (allowed: 2 to 1000 waypoints"},
      {"shape = \"path\"\npath = [[0, 0], [0, 5],\n  [0, 5]]\n", 12,
       "bad.toml:5: key 'formation.path': segment 1 from [0, 5] to [0, 5] has zero length"},
      {"shape = \"path\"\npath = [[0, 0], [0, 5, 1]]\n", 12,
       "bad.toml:4: key 'formation.path': must be an array of two finite numbers [x, y], each in "
       "[-1e+06, 1e+06] m"},
      {"path = [[0, 0], [0, 5]]\n", 12,
       "bad.toml:3: key 'formation.path': only allowed with shape = \"path\""},
      {"origin = [1, 1]\nshape = \"path\"\npath = [[0, 0], [0, 5]]\n", 12,
       "bad.toml:3: key 'formation.origin': not allowed with shape = \"path\""},
      {"columns = 4\nshape = \"path\"\npath = [[0, 0], [0, 10], [26, 25]]\n", 80,
       "bad.toml:5: key 'formation.path': shape \"path\": two places of rows 0..21"},
      {"columns = 4\nshape = \"path\"\npath = [[0, 0], [0, 7], [2, 20]]\n", 40,
       "bad.toml:5: key 'formation.path': shape \"path\": two places of rows 0..11 (40 robots + 2 "
       "rows) are "},
      // Rounded path corners: 0 or [(n_c + 1) d / 2, 1e9]; only with a path; the tangent lengths
      // rho tan(|theta| / 2) must fit on the segments.
      {"columns = 4\nshape = \"path\"\npath = [[0, 0], [0, 10], [26, 25]]\n"
       "path_corner_radius_m = 2.0\n",
       40,
       "bad.toml:6: key 'formation.path_corner_radius_m': value 2 is out of range, allowed 0 "
       "(sharp corners) or [3.5, 1e9] m"},
      {"path_corner_radius_m = 15.0\n", 12,
       "bad.toml:3: key 'formation.path_corner_radius_m': only allowed with shape = \"path\""},
      {"columns = 4\nshape = \"path\"\npath = [[0, 0], [0, 10], [26, 25]]\n"
       "path_corner_radius_m = 40.0\n",
       40,
       "bad.toml:6: key 'formation.path_corner_radius_m': formation.path_corner_radius_m = 40: the "
       "rounded corners need 23.1026 m of segment 0"},
      {"columns = 4\nshape = \"path\"\npath = [[0, 0], [0, 10], [26, 25]]\n"
       "path_corner_radius_m = 8.0\n",  // the outer column's chord on the arc
       80,
       "bad.toml:6: key 'formation.path_corner_radius_m': shape \"path\": neighbouring places ("},
      {"columns = \"square\"\nshape = \"wedge\"\nwedge_angle_deg = 120\n", 12,
       "bad.toml:4: key 'formation.shape': columns = \"square\" needs shape \"column\""},
  };
  for (const Bad& b : bad) {
    const std::string e = error_of(with_formation(b.formation, b.count));
    EXPECT_TRUE(contains(e, b.message)) << e << "\n  expected: " << b.message;
  }
}

TEST(Scenario, OptimalPolicyAssignmentIsBoundedLikeAssign) {
  // Issue 36: the optimal policy with GLPK at 20,000 robots took 3.7 GB, then bad_alloc; now
  // the scenario is refused at parse time with the estimate and the limit.
  const std::string big = R"(name = "t"
[robots]
generator = "disc"
count = 20000
[policy]
kind = "optimal"
engine = "glpk"
)";
  const std::string e = error_of(big);
  EXPECT_TRUE(contains(e, "bad.toml:7: key 'policy.engine'")) << e;
  EXPECT_TRUE(contains(e, "20000 robots needs about")) << e;
  EXPECT_TRUE(contains(e, "more than the limit of 2.0 GiB")) << e;
  std::string bottleneck = big;
  bottleneck.replace(bottleneck.find("engine = \"glpk\""), 15, "baseline = \"bottleneck\"");
  EXPECT_TRUE(contains(error_of(bottleneck), "key 'policy.baseline'")) << error_of(bottleneck);
  // The exact engine (sparse from 5,000 robots) needs O(n): 20,000 and 100,000 robots parse.
  std::string exact = big;
  exact.replace(exact.find("engine = \"glpk\""), 15, "engine = \"exact\"");
  EXPECT_EQ(error_of(exact), "");
}
