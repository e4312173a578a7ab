// Tests of the assignment baselines (row-major, last-row-free, bottleneck) on formations, the
// oracle geometry through FormationSpace (mirror), and the random-series generator.
#include <gtest/gtest.h>

#include "../../support/oracle_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmform/assignment/baseline.hpp"
#include "swarmform/assignment/random_series.hpp"
#include "swarmform/core/convergence.hpp"
#include "swarmform/core/rng.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::assignment;

using OracleTable = oracle::Table;
OracleTable read_oracle_table() {
  return oracle::read_table(SWARMFORM_TEST_DATA_DIR "/oracles/assignment_instances.csv");
}

struct OracleInstance {
  std::string id;
  std::vector<Vec2> mirrored;  // px -> -px, for our y-down frame with b1 = (0, -1)
  FormationDef def;
  double opt_cost = 0.0;
};

std::vector<OracleInstance> load_oracle() {
  const OracleTable t = read_oracle_table();
  const std::size_t c_id = t.column("instance"), c_nc = t.column("n_c"), c_d = t.column("d"),
                    c_px = t.column("px"), c_py = t.column("py"), c_opt = t.column("opt_cost");
  std::vector<OracleInstance> out;
  for (const auto& row : t.rows) {
    if (out.empty() || out.back().id != row[c_id]) {
      OracleInstance inst;
      inst.id = row[c_id];
      inst.def.origin = {0.0, 0.0};
      inst.def.column_dir = {0.0, -1.0};
      inst.def.spacing_m = std::stod(row[c_d]);
      inst.def.columns = std::stoi(row[c_nc]);
      inst.opt_cost = std::stod(row[c_opt]);
      out.push_back(std::move(inst));
    }
    out.back().mirrored.push_back({-std::stod(row[c_px]), std::stod(row[c_py])});
  }
  return out;
}

bool valid_end(const std::vector<Place>& goals, int columns) {
  std::vector<int> gi, gj;
  for (const Place p : goals) {
    gi.push_back(p.i);
    gj.push_back(p.j);
  }
  return is_valid_end_configuration(gi, gj, columns);
}

double longest(std::span<const Vec2> robots, const std::vector<Place>& goals,
               const FormationSpace& space) {
  double m = 0.0;
  for (std::size_t r = 0; r < robots.size(); ++r)
    m = std::max(m, abs(space.to_world(goals[r]) - robots[r]));
  return m;
}

TEST(AssignmentBaselines, NamesRoundTripAndUnknownIsRejected) {
  for (const Baseline b :
       {Baseline::RowMajor, Baseline::LastRowFree, Baseline::Bottleneck, Baseline::Centred})
    EXPECT_EQ(parse_baseline(to_string(b)), b);
  EXPECT_EQ(to_string(Baseline::LastRowFree), "last-row-free");
  try {
    parse_baseline("greedy");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("row-major, last-row-free, bottleneck or centred"),
              std::string::npos);
  }
}

TEST(AssignmentBaselines, CentredLastRowUsesTheMiddleColumns) {
  // The engine's baseline: full rows, then the k last-row robots centred on the middle column
  // floor((n_c - 1) / 2): columns middle + [-(k-1)/2, k/2]. Checked against an enumeration of
  // that rule for every k of n_c = 10 and n_c = 4.
  for (int nc : {4, 10}) {
    const FormationSpace fs(FormationDef{{0, 0}, {0, 1}, 1.4, nc});
    for (int k = 1; k <= nc; ++k) {
      std::vector<Vec2> robots;
      for (int r = 0; r < nc + k; ++r) robots.push_back({0.1 * r, 20.0 + r});
      const AssignmentProblem prob = build_problem(robots, fs, Baseline::Centred);
      ASSERT_EQ(prob.places.size(), robots.size());
      std::vector<int> last;
      for (const Place& p : prob.places) {
        if (p.i == 1)
          last.push_back(p.j);
        else
          EXPECT_EQ(p.i, 0);
      }
      const int middle = (nc - 1) / 2;
      std::vector<int> want;
      for (int c = -(k - 1) / 2; c <= k / 2; ++c) want.push_back(middle + c);
      EXPECT_EQ(last, want) << "n_c " << nc << " k " << k;
      EXPECT_GE(want.front(), 0);
      EXPECT_LT(want.back(), nc);
    }
  }
}

TEST(AssignmentBaselines, MirroredFormationReproducesTheOracle) {
  // The command's geometry: the oracle's y-up frame is our mirror image (cmd_assign.cpp).
  for (const auto& inst : load_oracle()) {
    const FormationSpace space(inst.def);
    for (const Engine e : {Engine::Exact, Engine::Glpk}) {
      const FormationAssignment a = assign_formation(inst.mirrored, space, Baseline::RowMajor, e);
      EXPECT_LE(std::abs(a.cost_m2 - inst.opt_cost), 1e-9 * inst.opt_cost) << inst.id;
      EXPECT_EQ(sum_of_squares(inst.mirrored, a.goals, space), a.cost_m2) << inst.id;
      // Row-major: exactly the places 0..n-1.
      std::vector<long> idx;
      for (const Place p : a.goals) idx.push_back(space.index(p));
      std::sort(idx.begin(), idx.end());
      for (std::size_t k = 0; k < idx.size(); ++k)
        ASSERT_EQ(idx[k], static_cast<long>(k)) << inst.id;
    }
  }
}

TEST(AssignmentBaselines, WithoutTheMirrorPartialLastRowsDiffer) {
  // Guard for the mirror: the unmirrored robots give other optima on partial last rows (as the
  // oracle README's planted "mirrored column axis" mistake shows).
  int differ = 0;
  for (const auto& inst : load_oracle()) {
    std::vector<Vec2> raw = inst.mirrored;
    for (auto& p : raw) p.x = -p.x;
    const FormationAssignment a =
        assign_formation(raw, FormationSpace(inst.def), Baseline::RowMajor, Engine::Exact);
    if (std::abs(a.cost_m2 - inst.opt_cost) > 1e-9 * inst.opt_cost) ++differ;
  }
  EXPECT_EQ(differ, 27);
}

TEST(AssignmentBaselines, OrderingOnEveryOracleInstance) {
  for (const auto& inst : load_oracle()) {
    const FormationSpace space(inst.def);
    const std::size_t n = inst.mirrored.size();
    for (const Engine e : {Engine::Exact, Engine::Glpk}) {
      const auto rm = assign_formation(inst.mirrored, space, Baseline::RowMajor, e);
      const auto lf = assign_formation(inst.mirrored, space, Baseline::LastRowFree, e);
      const auto bn = assign_formation(inst.mirrored, space, Baseline::Bottleneck, e);
      const std::string what = inst.id + " " + std::string(to_string(e));
      // last-row-free never costs more; if the last row is full it is the same problem.
      EXPECT_LE(lf.cost_m2, rm.cost_m2 * (1 + 1e-12)) << what;
      if (n % 10 == 0) {
        EXPECT_LE(std::abs(lf.cost_m2 - rm.cost_m2), 1e-9 * rm.cost_m2) << what;
      }
      // bottleneck: the longest distance is never longer than the others'.
      EXPECT_LE(bn.longest_m, rm.longest_m * (1 + 1e-12)) << what;
      EXPECT_LE(bn.longest_m, lf.longest_m * (1 + 1e-12)) << what;
      EXPECT_GE(bn.cost_m2, lf.cost_m2 * (1 - 1e-12)) << what;  // lf is the least sum of squares
      for (const auto* a : {&rm, &lf, &bn}) {
        ASSERT_EQ(a->goals.size(), n);
        EXPECT_TRUE(valid_end(a->goals, inst.def.columns)) << what << " " << to_string(a->baseline);
        EXPECT_EQ(sum_of_squares(inst.mirrored, a->goals, space), a->cost_m2) << what;
        EXPECT_DOUBLE_EQ(longest(inst.mirrored, a->goals, space), a->longest_m) << what;
      }
    }
  }
}

// Brute force over every injective robot -> place map into rows 0..n_r-1 that is a valid
// end configuration: least sum of squares, and least (longest, sum) pair.
struct Brute {
  double min_sum = 1e300;
  double min_longest_sq = 1e300;
  double sum_at_min_longest = 1e300;
};

Brute brute_last_row_free(const std::vector<Vec2>& robots, const FormationSpace& space,
                          const std::vector<char>& blocked = {}) {
  const int n = static_cast<int>(robots.size());
  const int nc = space.columns();
  const int m = (n + nc - 1) / nc * nc;
  const int full = (m / nc - 1) * nc;  // places of the full rows
  Brute b;
  std::vector<int> chosen;
  std::vector<char> used(static_cast<std::size_t>(m), 0);
  auto rec = [&](auto&& self, int r, double sum, double lsq) -> void {
    if (r == n) {
      for (int k = 0; k < full; ++k)
        if (!used[static_cast<std::size_t>(k)]) return;
      b.min_sum = std::min(b.min_sum, sum);
      if (lsq < b.min_longest_sq || (lsq == b.min_longest_sq && sum < b.sum_at_min_longest)) {
        b.min_longest_sq = lsq;
        b.sum_at_min_longest = sum;
      }
      return;
    }
    for (int k = 0; k < m; ++k) {
      if (used[static_cast<std::size_t>(k)]) continue;
      if (!blocked.empty() && blocked[static_cast<std::size_t>(k)]) continue;
      used[static_cast<std::size_t>(k)] = 1;
      const Vec2 d = space.to_world(space.place_of_index(k)) - robots[static_cast<std::size_t>(r)];
      const double c = d.x * d.x + d.y * d.y;
      self(self, r + 1, sum + c, std::max(lsq, c));
      used[static_cast<std::size_t>(k)] = 0;
    }
  };
  rec(rec, 0, 0.0, 0.0);
  return b;
}

TEST(AssignmentBaselines, BruteForceOnSmallFormations) {
  Rng rng(31337);
  for (int trial = 0; trial < 30; ++trial) {
    FormationDef def;
    def.columns = 2 + static_cast<int>(rng.below(3));  // 2..4 columns
    def.spacing_m = 1.4;
    const FormationSpace space(def);
    const int n = 1 + static_cast<int>(rng.below(6));  // 1..6 robots
    std::vector<Vec2> robots;
    for (int r = 0; r < n; ++r) {
      // Half the trials on a coarse lattice: exact ties in distances and in the bottleneck.
      robots.push_back(trial % 2 ? Vec2{0.7 * static_cast<double>(rng.below(8)) - 2.0,
                                        0.7 * static_cast<double>(rng.below(8)) - 1.0}
                                 : Vec2{rng.uniform(-5, 5), rng.uniform(-3, 6)});
    }
    const Brute want = brute_last_row_free(robots, space);
    for (const Engine e : {Engine::Exact, Engine::Glpk}) {
      const auto lf = assign_formation(robots, space, Baseline::LastRowFree, e);
      const auto bn = assign_formation(robots, space, Baseline::Bottleneck, e);
      const std::string what = "trial " + std::to_string(trial) + " " + std::string(to_string(e));
      EXPECT_NEAR(lf.cost_m2, want.min_sum, 1e-9 * std::max(1.0, want.min_sum)) << what;
      EXPECT_NEAR(bn.longest_m, std::sqrt(want.min_longest_sq), 1e-12) << what;
      EXPECT_NEAR(bn.cost_m2, want.sum_at_min_longest,
                  1e-9 * std::max(1.0, want.sum_at_min_longest))
          << what;
    }
  }
}

TEST(AssignmentBaselines, StoppedRobotsBlockLastRowPlacesAgainstBruteForce) {
  // Issue 9: obstacles (robots stopped by a fault) near last-row places. The re-solve must be
  // the cheapest last-row-free configuration that avoids every place closer than the clearance
  // to an obstacle (brute force over all assignments), for every baseline asked; with no
  // blocked place, or a blocked full-row place (no valid configuration avoids it), it is
  // assign_formation() itself.
  Rng rng(9009);
  const double clearance = 0.6;
  int blocked_cases = 0;
  for (int trial = 0; trial < 40; ++trial) {
    FormationDef def;
    def.columns = 2 + static_cast<int>(rng.below(3));
    const FormationSpace space(def);
    const int nc = def.columns;
    const int n = 2 + static_cast<int>(rng.below(5));  // 2..6 robots
    std::vector<Vec2> robots;
    for (int r = 0; r < n; ++r) robots.push_back({rng.uniform(-5, 5), rng.uniform(-3, 6)});
    const int rows = (n + nc - 1) / nc;
    const int m = rows * nc;
    const int free_needed = n - (rows - 1) * nc;
    // One obstacle 0.3 m from a random last-row place, if a configuration can avoid it.
    const int k_block =
        (rows - 1) * nc + static_cast<int>(rng.below(static_cast<std::uint64_t>(nc)));
    const bool avoidable = nc - 1 >= free_needed;
    const std::vector<Vec2> obstacles = {space.to_world(space.place_of_index(k_block)) +
                                         Vec2{0.3, 0.0}};
    std::vector<char> blocked(static_cast<std::size_t>(m), 0);
    blocked[static_cast<std::size_t>(k_block)] = 1;
    for (const Baseline b : {Baseline::RowMajor, Baseline::LastRowFree, Baseline::Centred}) {
      const auto got =
          assign_formation_avoiding(robots, space, obstacles, clearance, b, Engine::Exact);
      const std::string what = "trial " + std::to_string(trial) + " " + std::string(to_string(b));
      if (!avoidable) {
        EXPECT_EQ(got.goals, assign_formation(robots, space, b, Engine::Exact).goals) << what;
        continue;
      }
      ++blocked_cases;
      const Brute want = brute_last_row_free(robots, space, blocked);
      EXPECT_NEAR(got.cost_m2, want.min_sum, 1e-9 * std::max(1.0, want.min_sum)) << what;
      std::vector<int> gi, gj;
      for (const Place p : got.goals) {
        EXPECT_FALSE(space.index(p) == k_block) << what;
        gi.push_back(p.i);
        gj.push_back(p.j);
      }
      EXPECT_TRUE(is_valid_end_configuration(gi, gj, nc)) << what;
      EXPECT_EQ(got.baseline, Baseline::LastRowFree) << what;
    }
    // Far from every place: nothing is blocked, the baseline's own answer.
    const std::vector<Vec2> far = {{100.0, 100.0}};
    EXPECT_EQ(
        assign_formation_avoiding(robots, space, far, clearance, Baseline::RowMajor, Engine::Exact)
            .goals,
        assign_formation(robots, space, Baseline::RowMajor, Engine::Exact).goals);
    // A blocked full-row place: no valid configuration avoids it.
    if (rows >= 2) {
      const std::vector<Vec2> top = {space.to_world(Place{0, 0})};
      EXPECT_EQ(assign_formation_avoiding(robots, space, top, clearance, Baseline::RowMajor,
                                          Engine::Exact)
                    .goals,
                assign_formation(robots, space, Baseline::RowMajor, Engine::Exact).goals);
    }
  }
  EXPECT_GT(blocked_cases, 30);
}

TEST(AssignmentBaselines, EmptyAndBadInput) {
  const FormationSpace space{FormationDef{}};
  EXPECT_TRUE(assign_formation({}, space, Baseline::RowMajor, Engine::Exact).goals.empty());
  const std::vector<Vec2> bad{{0.0, 0.0}, {INFINITY, 1.0}};
  EXPECT_THROW(assign_formation(bad, space, Baseline::RowMajor, Engine::Exact),
               std::invalid_argument);
  EXPECT_THROW(assign_formation(bad, space, Baseline::Bottleneck, Engine::Glpk),
               std::invalid_argument);
  const std::vector<Vec2> nan_robot{{std::nan(""), 0.0}};
  EXPECT_THROW(assign_formation(nan_robot, space, Baseline::LastRowFree, Engine::Glpk),
               std::invalid_argument);
}

TEST(AssignmentBaselines, ProblemShapeAndDummies) {
  const FormationSpace space{FormationDef{}};  // 10 columns
  std::vector<Vec2> robots;
  for (int r = 0; r < 23; ++r) robots.push_back({0.1 * r, 0.2 * r});
  const AssignmentProblem rm = build_problem(robots, space, Baseline::RowMajor);
  const AssignmentProblem lf = build_problem(robots, space, Baseline::LastRowFree);
  EXPECT_EQ(rm.costs.size(), 23u);
  EXPECT_EQ(lf.costs.size(), 30u);
  EXPECT_EQ(lf.robot_count(), 23u);
  for (std::size_t r = 23; r < 30; ++r)
    for (std::size_t k = 0; k < 30; ++k) EXPECT_EQ(lf.costs(r, k), k >= 20 ? 0.0 : kForbidden);
}

TEST(RandomSeries, GeometryAndDeterminism) {
  for (const int n : {10, 200, 2000}) {
    const RandomSeriesInstance a = random_series_instance(n, 42), b = random_series_instance(n, 42);
    ASSERT_EQ(a.robots.size(), static_cast<std::size_t>(n));
    EXPECT_GE(a.radius_m, 5.0);
    EXPECT_LE(a.radius_m, std::max(20.0, 0.6 * std::sqrt(n)) * 1.05);
    EXPECT_EQ(a.centre.x, 0.0);
    EXPECT_EQ(a.centre.y, 1.4);  // middle of row 1 in the y-down frame
    EXPECT_EQ(a.formation.columns, 10);
    EXPECT_EQ(a.formation.spacing_m, 1.4);
    for (std::size_t k = 0; k < a.robots.size(); ++k) {
      EXPECT_EQ(a.robots[k], b.robots[k]);
      EXPECT_LE(abs(a.robots[k] - a.centre), a.radius_m + 1e-12);
    }
    if (n <= 200) {
      for (std::size_t p = 0; p < a.robots.size(); ++p)
        for (std::size_t q = p + 1; q < a.robots.size(); ++q)
          ASSERT_GE(abs_sq(a.robots[p] - a.robots[q]), 0.36);
    }
  }
  EXPECT_NE(random_series_instance(50, 1).robots[0], random_series_instance(50, 2).robots[0]);
}

}  // namespace
