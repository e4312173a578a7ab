// `robots.heading_draw` (experiments/src/initial_configuration.cpp): explicit and regions starts
// draw their uniform headings once for the scenario (the same in every run and campaign seed)
// unless `heading_draw = "per-run"` draws them from each run's seed; the positions never move.
// Found while measuring Table 3.1 (docs/notes/2026-12-25-fidelity-2-side-entry.md): the levels'
// "drawn headings" were one draw shared by all 300 runs of ten seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/initial_configuration.hpp"
#include "swarmform/experiments/scenario.hpp"

namespace swarmform::experiments {
namespace {

// 400 robots on a 20 x 20 grid of 1 m (explicit), with the given extra [robots] lines.
std::string explicit_scenario(const std::string& extra) {
  std::string s = "name = \"grid\"\n[robots]\ngenerator = \"explicit\"\ncount = 400\n" + extra +
                  "positions = [";
  for (int k = 0; k < 400; ++k)
    s += (k ? ", [" : "[") + std::to_string(k % 20) + ".0, " + std::to_string(k / 20) + ".0]";
  return s + "]\n";
}

const std::string kRegions = R"(name = "regions"
[robots]
generator = "regions"
min_separation_m = 0.7
layout_seed = 9
heading_draw = "per-run"
[[robots.region]]
shape = "rect"
centre = [6.0, 2.0]
size = [8.0, 6.0]
count = 30
)";

InitialConfiguration start(const Scenario& sc, long run, std::uint64_t campaign_seed) {
  const std::uint64_t seed = run_seed(sc, run, campaign_seed);
  return make_initial_configuration(sc, sc.robot_count(run, seed), seed).initial;
}

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "h.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(HeadingDraw, FixedByDefaultTheSameInEveryRunAndSeed) {
  const Scenario sc = parse_scenario(explicit_scenario(""), "grid.toml");
  EXPECT_FALSE(sc.robots.headings_per_run);
  const InitialConfiguration a = start(sc, 0, 880001);
  EXPECT_EQ(a.headings, start(sc, 17, 880001).headings);
  EXPECT_EQ(a.headings, start(sc, 0, 884001).headings);
  // The explicit "fixed" spelling is the default.
  const Scenario fixed = parse_scenario(explicit_scenario("heading_draw = \"fixed\"\n"), "g.toml");
  EXPECT_EQ(start(fixed, 3, 5).headings, a.headings);
}

TEST(HeadingDraw, PerRunDiffersBetweenRunsAndSeedsKeepsPositionsAndIsUniform) {
  const Scenario fixed = parse_scenario(explicit_scenario(""), "grid.toml");
  const Scenario sc = parse_scenario(explicit_scenario("heading_draw = \"per-run\"\n"), "g.toml");
  EXPECT_TRUE(sc.robots.headings_per_run);
  const InitialConfiguration r0 = start(sc, 0, 880001);
  const InitialConfiguration r1 = start(sc, 1, 880001);
  const InitialConfiguration s1 = start(sc, 0, 880002);
  EXPECT_EQ(r0.positions, start(fixed, 0, 880001).positions);  // positions untouched
  EXPECT_EQ(r0.headings, start(sc, 0, 880001).headings);       // a pure function of the run seed
  ASSERT_EQ(r0.headings.size(), 400u);
  int same_run = 0, same_seed = 0;
  double c = 0.0, s = 0.0;
  for (std::size_t k = 0; k < 400; ++k) {
    same_run += r0.headings[k] == r1.headings[k] ? 1 : 0;
    same_seed += r0.headings[k] == s1.headings[k] ? 1 : 0;
    EXPECT_GE(r0.headings[k], -std::numbers::pi);
    EXPECT_LT(r0.headings[k], std::numbers::pi);
    c += std::cos(r0.headings[k]);
    s += std::sin(r0.headings[k]);
  }
  EXPECT_EQ(same_run, 0);
  EXPECT_EQ(same_seed, 0);
  // Uniform on the circle: the mean resultant of 400 draws has standard deviation 1/sqrt(800)
  // per component (0.035); 0.15 is more than four of them.
  EXPECT_LT(std::fabs(c / 400), 0.15);
  EXPECT_LT(std::fabs(s / 400), 0.15);
}

TEST(HeadingDraw, RegionsPerRunKeepsTheLayout) {
  const Scenario sc = parse_scenario(kRegions, "r.toml");
  const InitialConfiguration a = start(sc, 0, 1), b = start(sc, 1, 1);
  EXPECT_EQ(a.positions, b.positions);  // the layout is the scenario's (layout_seed)
  EXPECT_NE(a.headings, b.headings);
  std::string fixed_text = kRegions;
  fixed_text.replace(fixed_text.find("heading_draw = \"per-run\"\n"), 25, "");
  const Scenario fixed = parse_scenario(fixed_text, "r.toml");
  EXPECT_EQ(start(fixed, 0, 1).positions, a.positions);  // the same layout as without the key
  EXPECT_EQ(start(fixed, 0, 1).headings, start(fixed, 1, 1).headings);
}

TEST(HeadingDraw, RejectedWhereItMeansNothing) {
  const std::string bad_value = error_of(explicit_scenario("heading_draw = \"sometimes\"\n"));
  EXPECT_NE(bad_value.find("h.toml"), std::string::npos) << bad_value;
  EXPECT_NE(bad_value.find("heading_draw"), std::string::npos) << bad_value;
  EXPECT_NE(bad_value.find("\"per-run\""), std::string::npos) << bad_value;
  const std::string with_fixed_heading =
      error_of(explicit_scenario("heading_rad = 0.5\nheading_draw = \"per-run\"\n"));
  EXPECT_NE(with_fixed_heading.find("not allowed with heading_rad"), std::string::npos)
      << with_fixed_heading;
  const std::string disc = error_of(
      "name = \"d\"\n[robots]\ngenerator = \"disc\"\ncount = 10\nheading_draw = \"fixed\"\n");
  EXPECT_NE(disc.find("robots.heading_draw"), std::string::npos) << disc;
  EXPECT_NE(disc.find("only allowed with generator"), std::string::npos) << disc;
}

}  // namespace
}  // namespace swarmform::experiments
