// Start geometry pinned: the start positions (and headings) of every built-in scenario, of the
// benchmarks' formation-N and circle-N scenes, of the random series and of the local runner's
// disc, hashed bit for bit. The expected hashes were printed by the builders as they stood
// before start geometry moved to core/start_geometry.hpp (main at ebe7424), so a change of any
// start position of any existing scenario, test or benchmark scene fails here.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "swarmform/assignment/random_series.hpp"
#include "swarmform/core/formation.hpp"
#include "swarmform/core/hash.hpp"
#include "swarmform/core/movement_scenarios.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/initial_configuration.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/local/local_run.hpp"

namespace swarmform {
namespace {

std::uint64_t hash_of(const std::vector<Vec2>& p, std::uint64_t h = kFnv1aOffset) {
  h = fnv1a_step(h, p.size());
  for (const Vec2& v : p) {
    h = fnv1a_bytes(&v.x, sizeof v.x, h);
    h = fnv1a_bytes(&v.y, sizeof v.y, h);
  }
  return h;
}

std::uint64_t hash_of(const std::vector<double>& v, std::uint64_t h) {
  h = fnv1a_step(h, v.size());
  for (const double x : v) h = fnv1a_bytes(&x, sizeof x, h);
  return h;
}

std::string hex(std::uint64_t h) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%016llx", static_cast<unsigned long long>(h));
  return b;
}

/// The first three runs of a scenario at the default campaign seed: positions, headings, radius.
std::uint64_t scenario_hash(const experiments::Scenario& sc) {
  std::uint64_t h = kFnv1aOffset;
  for (long run = 0; run < 3; ++run) {
    const std::uint64_t seed = experiments::run_seed(sc, run, experiments::kDefaultCampaignSeed);
    const int n = sc.robot_count(run, seed);
    const auto g = experiments::make_initial_configuration(sc, n, seed);
    h = hash_of(g.initial.positions, h);
    h = hash_of(g.initial.headings, h);
    h = fnv1a_bytes(&g.disc_radius_m, sizeof g.disc_radius_m, h);
  }
  return h;
}

TEST(StartGeometryPinned, EveryBuiltinScenario) {
  std::uint64_t all = kFnv1aOffset;
  std::string listing;
  for (const auto& b : experiments::builtin_scenarios()) {
    const experiments::Scenario sc = experiments::parse_scenario(std::string(b.text), "builtin");
    const std::uint64_t h = scenario_hash(sc);
    listing += std::string(b.name) + " " + hex(h) + "\n";
    all = fnv1a_step(all, h);
  }
  EXPECT_EQ(hex(all), "0x2dfb737040accb41") << listing;
}

TEST(StartGeometryPinned, DiscOptionsOfTheScenarioGenerator) {
  // Radius-uniform sampling, a fixed heading, a given centre, no fit (grows by 10 % instead),
  // and the regions generator with a disc and a rectangle.
  const experiments::Scenario radial = experiments::parse_scenario(R"(name = "radial"
[robots]
generator = "disc"
count = 40
heading_rad = 0.25
radius_min_m = 1.0
radius_max_m = 2.0
centre = [3.0, -2.0]
fit_radius = false
uniform_area = false
)",
                                                                   "radial.toml");
  EXPECT_EQ(hex(scenario_hash(radial)), "0x72d413103f081bbe");
  const experiments::Scenario regions = experiments::parse_scenario(R"(name = "regions"
[robots]
generator = "regions"
min_separation_m = 0.7
layout_seed = 9
[[robots.region]]
shape = "disc"
centre = [0.0, 8.0]
radius_m = 3.0
count = 12
[[robots.region]]
shape = "rect"
centre = [6.0, 2.0]
size = [4.0, 2.0]
count = 9
)",
                                                                    "regions.toml");
  EXPECT_EQ(hex(scenario_hash(regions)), "0x762384774c388fc3");
}

TEST(StartGeometryPinned, BenchmarkScenes) {
  std::string got;
  for (const auto& [robots, seed] :
       std::vector<std::pair<int, std::uint64_t>>{{1, 1}, {60, 2}, {200, 1}, {600, 3}, {5000, 1}})
    got += hex(hash_of(formation_scenario(robots, seed).initial.positions)) + " ";
  for (const int robots : {1, 7, 400, 3000}) {
    const MovementScenario c = circle_scenario(robots);
    got += hex(hash_of(c.goals, hash_of(c.initial.positions))) + " ";
  }
  EXPECT_EQ(got,
            "0x9ad94d0e13458edb 0x3d972c6883395664 0xab29e90597cbd2c6 0x495eacb096c568f8 "
            "0xefb495a27c8f4c9f 0x559622f4973e34af 0x7a3c84e0bae859a9 0x5330b9c831366449 "
            "0x80533263540a64fd ");
}

TEST(StartGeometryPinned, RandomSeries) {
  std::string got;
  for (const auto& [n, seed] : std::vector<std::pair<int, std::uint64_t>>{
           {0, 1}, {10, 1}, {150, 4}, {1000, 11}, {3000, 7}}) {
    const assignment::RandomSeriesInstance inst = assignment::random_series_instance(n, seed);
    got += hex(fnv1a_bytes(&inst.radius_m, sizeof inst.radius_m, hash_of(inst.robots))) + " ";
  }
  EXPECT_EQ(got,
            "0xb7b766bff3e72908 0xa4581e1b20e0aaba 0x8bf2b39c940129f3 0xa6d10aee70e288b3 "
            "0xb72ba73d0aa784ed ");
}

TEST(StartGeometryPinned, LocalRunnerDisc) {
  std::string got;
  for (const auto& [n, seed] :
       std::vector<std::pair<int, std::uint64_t>>{{1, 1}, {10, 3}, {40, 5}, {200, 8}}) {
    local::LocalRunSpec spec;
    spec.robots = n;
    spec.seed = seed;
    spec.columns = n >= 40 ? 4 : 10;
    spec.radius_m = std::max(local::disc_radius_floor(n, spec.min_separation_m), 6.0);
    const FormationSpace fs(local::formation_of(spec));
    const InitialConfiguration init = local::disc_start(fs, spec);
    got += hex(hash_of(init.headings, hash_of(init.positions))) + " ";
  }
  for (const int n : {1, 100, 10000}) {
    const double r = local::disc_radius_floor(n, 0.65);
    got += hex(fnv1a_bytes(&r, sizeof r)) + " ";
  }
  EXPECT_EQ(got,
            "0x3019e2c6158c56be 0xb067a2f1046f3dcf 0x79b7d64e959a95a4 0x34e4ffa300043d4c "
            "0xa884403227e0e751 0x87b4488a7ddb1ec3 0x25ad1f991b7176b7 ");
}

}  // namespace
}  // namespace swarmform
