// The [robots] table: the start-configuration generators (explicit, regions, disc) and the
// robot counts they give a run (scenario_reader.hpp; the positions themselves are drawn by
// initial_configuration.cpp through core/start_geometry.hpp).
#include "scenario_reader.hpp"

#include "swarmform/experiments/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include "toml.hpp"

#include "swarmform/assignment/baseline.hpp"
#include "swarmform/assignment/optimal_policy.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"

namespace swarmform::experiments {

FormationDef Scenario::formation_for(int n) const {
  FormationDef f = formation;
  if (square_columns) {
    int c = 1;
    while (static_cast<long long>(c) * c < n) ++c;  // exact ceil(sqrt(n)), no rounding
    f.columns = c;
  }
  return f;
}

int Scenario::robot_count(long run, std::uint64_t run_seed) const {
  if (robots.generator == GeneratorKind::Explicit) return static_cast<int>(robots.positions.size());
  if (robots.generator != GeneratorKind::Disc || robots.strata.empty()) return robots.count;
  long first = 0;
  for (const CountStratum& s : robots.strata) {
    if (run < first + s.runs) {
      Rng rng(derive_seed(run_seed, seed_stream::kRobotCount));  // own stream: the count draw
      return s.min_robots + static_cast<int>(rng.below(
                                static_cast<std::uint64_t>(s.max_robots - s.min_robots + 1)));
    }
    first += s.runs;
  }
  return robots.strata.back().max_robots;
}

std::vector<long> Scenario::quick_run_indices() const {
  std::vector<long> out;
  if (robots.generator == GeneratorKind::Disc && !robots.strata.empty()) {
    long first = 0;
    for (const CountStratum& s : robots.strata) {
      for (long k = 0; k < s.quick_runs; ++k) out.push_back(first + k);
      first += s.runs;
    }
    return out;
  }
  for (long k = 0; k < quick_runs; ++k) out.push_back(k);
  return out;
}

}  // namespace swarmform::experiments

namespace swarmform::experiments::scenario_detail {

void read_robots(const Reader& r, Scenario& sc) {
  RobotsSpec& rb = sc.robots;
  const auto gen = r.string("generator", {"explicit", "disc", "regions"});
  if (!gen) r.fail_missing("generator", "\"explicit\", \"disc\" or \"regions\"");
  rb.generator = *gen == "explicit" ? GeneratorKind::Explicit
                 : *gen == "disc"   ? GeneratorKind::Disc
                                    : GeneratorKind::Regions;
  auto only = [&](const std::string& key, GeneratorKind kind, const char* name) {
    if (r.has(key) && rb.generator != kind)
      r.fail(*r.node(key), key, std::string("only allowed with generator = \"") + name + "\"");
  };
  only("positions", GeneratorKind::Explicit, "explicit");
  only("region", GeneratorKind::Regions, "regions");
  only("layout_seed", GeneratorKind::Regions, "regions");
  for (const char* k :
       {"radius_min_m", "radius_max_m", "centre", "strata", "fit_radius", "uniform_area"})
    only(k, GeneratorKind::Disc, "disc");

  const double radius = sc.simulation.robot_radius_m;
  rb.min_separation_m =
      r.number_or("min_separation_m", std::max(rb.min_separation_m, 2 * radius), 2 * radius, 100);
  rb.heading_rad = r.number("heading_rad", -10, 10);
  // Explicit and regions starts draw their headings once unless asked to draw them per run;
  // the disc generator draws everything per run, so the key means nothing there.
  if (const auto draw = r.string("heading_draw", {"fixed", "per-run"})) {
    if (rb.generator == GeneratorKind::Disc)
      r.fail(*r.node("heading_draw"), "heading_draw",
             "only allowed with generator = \"explicit\" or \"regions\" (disc starts draw "
             "their headings per run)");
    if (rb.heading_rad)
      r.fail(*r.node("heading_draw"), "heading_draw",
             "not allowed with heading_rad (every robot has that heading)");
    rb.headings_per_run = *draw == "per-run";
  }
  if (auto c = r.integer("count", 1, 100000)) rb.count = static_cast<int>(*c);
  rb.fit_radius = r.boolean("fit_radius").value_or(rb.fit_radius);
  rb.uniform_area = r.boolean("uniform_area").value_or(rb.uniform_area);

  if (rb.generator == GeneratorKind::Explicit) {
    const toml::array* a = r.array("positions");
    if (!a || a->empty()) r.fail_missing("positions", "array of [x, y] positions, at least one");
    if (a->size() > kMaxRobots)
      r.fail(*a, "positions",
             std::to_string(a->size()) + " positions, allowed [1, " + std::to_string(kMaxRobots) +
                 "] (the robot count limit)");
    std::vector<unsigned> lines;
    for (const toml::node& e : *a) {
      rb.positions.push_back(r.vec2_of(e, "positions", 1e6));
      lines.push_back(e.source().begin.line);
    }
    check_separation(r, rb.positions, lines, rb.min_separation_m);
    if (rb.count != 0 && rb.count != static_cast<int>(rb.positions.size()))
      r.fail(*r.node("count"), "count",
             "must equal the number of positions (" + std::to_string(rb.positions.size()) + ")");
    rb.count = static_cast<int>(rb.positions.size());
  } else if (rb.generator == GeneratorKind::Regions) {
    rb.layout_seed = static_cast<std::uint64_t>(r.integer("layout_seed", 0, INT64_MAX).value_or(1));
    long long total = 0;  // checked against the limit at every region: never overflows
    for (const toml::table* t : r.tables("region")) {
      Reader rr(*t, r.full("region"), r.file(), {"shape", "count", "centre", "size", "radius_m"});
      Region g;
      g.disc = rr.string("shape", {"rect", "disc"}).value_or("rect") == "disc";
      const auto c = rr.integer("count", 1, kMaxRobots);
      if (!c) rr.fail_missing("count", "integer in [1, 100000]");
      g.count = static_cast<int>(*c);
      const auto centre = rr.vec2("centre");
      if (!centre) rr.fail_missing("centre", "[x, y] in m");
      g.centre = *centre;
      if (g.disc) {
        if (rr.has("size")) rr.fail(*rr.node("size"), "size", "only allowed with shape = \"rect\"");
        g.radius_m = rr.number_or("radius_m", 1.0, 0, 1000, true);
      } else {
        if (rr.has("radius_m"))
          rr.fail(*rr.node("radius_m"), "radius_m", "only allowed with shape = \"disc\"");
        g.size = rr.vec2("size", 1000).value_or(Vec2{1.0, 1.0});
        if (g.size.x <= 0 || g.size.y <= 0)
          rr.fail(*rr.node("size"), "size", "width and height must be > 0 m");
      }
      total += g.count;
      if (total > static_cast<long long>(kMaxRobots))
        rr.fail(*rr.node("count"), "count",
                "the region counts add up to " + std::to_string(total) + " robots, allowed [1, " +
                    std::to_string(kMaxRobots) + "] in all");
      rb.regions.push_back(g);
    }
    if (rb.regions.empty()) r.fail_missing("region", "at least one [[robots.region]]");
    if (rb.count != 0 && rb.count != total)
      r.fail(*r.node("count"), "count",
             "must equal the sum of the region counts (" + std::to_string(total) + ")");
    rb.count = static_cast<int>(total);
  } else {
    rb.radius_min_m = r.number_or("radius_min_m", rb.radius_min_m, 0, 1e4, true);
    rb.radius_max_m = r.number_or("radius_max_m", rb.radius_max_m, 0, 1e4, true);
    if (rb.radius_max_m < rb.radius_min_m)
      r.fail(*r.node(r.has("radius_max_m") ? "radius_max_m" : "radius_min_m"), "radius_max_m",
             "must be >= radius_min_m");
    rb.disc_centre = r.vec2("centre");
    long long runs_total = 0;  // checked against the limit at every stratum: never overflows
    for (const toml::table* t : r.tables("strata")) {
      Reader rr(*t, r.full("strata"), r.file(), {"min", "max", "runs", "quick"});
      CountStratum s;
      const auto mn = rr.integer("min", 1, 100000), mx = rr.integer("max", 1, 100000);
      if (!mn) rr.fail_missing("min", "integer in [1, 100000]");
      if (!mx) rr.fail_missing("max", "integer in [min, 100000]");
      if (*mx < *mn)
        rr.fail(*rr.node("max"), "max", "must be >= min (" + std::to_string(*mn) + ")");
      s.min_robots = static_cast<int>(*mn);
      s.max_robots = static_cast<int>(*mx);
      s.runs = static_cast<int>(rr.integer("runs", 1, 1000000).value_or(1));
      s.quick_runs = static_cast<int>(rr.integer("quick", 0, s.runs).value_or(std::min(1, s.runs)));
      runs_total += s.runs;
      if (runs_total > kMaxRuns)
        rr.fail_at(rr.has("runs") ? rr.node("runs")->source().begin.line : rr.line(), "runs",
                   "the strata runs add up to " + std::to_string(runs_total) + ", allowed [1, " +
                       std::to_string(kMaxRuns) + "] runs in all");
      rb.strata.push_back(s);
    }
    if (rb.strata.empty() && rb.count == 0)
      r.fail_missing("count", "integer in [1, 100000], or [[robots.strata]]");
    if (!rb.strata.empty() && r.has("count"))
      r.fail(*r.node("count"), "count",
             "not allowed together with [[robots.strata]] (the strata draw the count)");
  }
}

}  // namespace swarmform::experiments::scenario_detail
