// Tests of D-CAPT's pure trade functions (solvers/dcapt/trade.hpp, goal_set.hpp) against
// independent truth: the four squared distances themselves, brute force over all
// permutations, and the exact Jonker-Volgenant engine of solvers/assignment.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <vector>

#include "swarmform/assignment/baseline.hpp"
#include "swarmform/assignment/cost_matrix.hpp"
#include "swarmform/assignment/jonker_volgenant.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/dcapt/goal_set.hpp"
#include "swarmform/dcapt/trade.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::dcapt;

constexpr double kEverywhere = 1e9;  // a range that makes the communication graph complete

std::vector<Vec2> random_points(Rng& rng, std::size_t n, double half_width) {
  std::vector<Vec2> p(n);
  for (Vec2& v : p)
    v = {rng.uniform(-half_width, half_width), rng.uniform(-half_width, half_width)};
  return p;
}

std::vector<int> random_permutation(Rng& rng, std::size_t n) {
  std::vector<int> p(n);
  std::iota(p.begin(), p.end(), 0);
  for (std::size_t k = n; k > 1; --k) std::swap(p[k - 1], p[rng.below(k)]);
  return p;
}

// Minimum of Eq. 2.2 over all n! assignments (n <= 8).
double brute_force_optimum(const std::vector<Vec2>& x, const std::vector<Vec2>& g) {
  std::vector<int> p(x.size());
  std::iota(p.begin(), p.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double c = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k)
      c += abs_sq(x[k] - g[static_cast<std::size_t>(p[k])]);
    best = std::min(best, c);
  } while (std::next_permutation(p.begin(), p.end()));
  return best;
}

assignment::Assignment exact(const std::vector<Vec2>& x, const std::vector<Vec2>& g) {
  return assignment::solve_jonker_volgenant(assignment::squared_distance_costs(x, g));
}

bool is_permutation_of_goals(const std::vector<int>& held) {
  std::vector<int> s = held;
  std::sort(s.begin(), s.end());
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k] != static_cast<int>(k)) return false;
  return true;
}

TEST(DcaptTrade, GainIsTheChangeOfTheFourSquaredDistancesAndSymmetric) {
  Rng rng(38001);
  for (int t = 0; t < 2000; ++t) {
    const auto p = random_points(rng, 4, 30.0);
    const double before = abs_sq(p[0] - p[1]) + abs_sq(p[2] - p[3]);
    const double after = abs_sq(p[0] - p[3]) + abs_sq(p[2] - p[1]);
    const double gain = trade_gain(p[0], p[1], p[2], p[3]);
    EXPECT_NEAR(gain, before - after, 1e-11 * (before + after)) << t;
    // Either robot of the pair computes the same bits, so both ends agree on every trade.
    EXPECT_EQ(gain, trade_gain(p[2], p[3], p[0], p[1])) << t;
    EXPECT_EQ(should_trade(p[0], p[1], p[2], p[3]), should_trade(p[2], p[3], p[0], p[1])) << t;
    if (std::abs(before - after) > 1e-6 * (before + after)) {
      EXPECT_EQ(should_trade(p[0], p[1], p[2], p[3]), before > after) << t;
    }
  }
}

TEST(DcaptTrade, HandBuiltPairs) {
  // Head-on: each holds the other's position; trading saves everything.
  EXPECT_TRUE(should_trade({0, 0}, {4, 0}, {4, 0}, {0, 0}));
  EXPECT_DOUBLE_EQ(trade_gain({0, 0}, {4, 0}, {4, 0}, {0, 0}), 32.0);
  // Side by side towards goals side by side in the same order: no trade.
  EXPECT_FALSE(should_trade({0, 0}, {10, 0}, {0, 1}, {10, 1}));
  // The same goals crossed: trade.
  EXPECT_TRUE(should_trade({0, 0}, {10, 1}, {0, 1}, {10, 0}));
  // An exact tie (mirror-symmetric pair: the trade changes nothing): never trade, so a pair
  // cannot flip between two equal assignments.
  EXPECT_EQ(trade_gain({0, 0}, {1, 1}, {2, 0}, {1, -1}), 0.0);
  EXPECT_FALSE(should_trade({0, 0}, {1, 1}, {2, 0}, {1, -1}));
  // A gain at rounding level (1e-12 of the scale) is a tie too.
  EXPECT_FALSE(should_trade({0, 0}, {1, 1e-13}, {2, 0}, {1, -1}));
  // Robots on their goals never trade with each other.
  EXPECT_FALSE(should_trade({3, 4}, {3, 4}, {3, 5}, {3, 5}));
}

TEST(DcaptTrade, PassTakesPartnersInTheOrderGiven) {
  // Robot 0 at the origin holds the far goal (20, 0); robots 1 and 2, mirror images of each
  // other, each hold a goal beside the origin. Either trade alone helps, and after one the
  // other no longer does: the pass trades with the first partner listed.
  const std::vector<Vec2> x = {{0, 0}, {10, 1}, {10, -1}};
  const std::vector<Vec2> goals = {{20, 0}, {0, 1}, {0, -1}};
  std::vector<int> held = {0, 1, 2};
  const std::vector<int> order_a = {1, 2};
  EXPECT_EQ(trade_pass(0, order_a, x, goals, held), 1);
  EXPECT_EQ(held, (std::vector<int>{1, 0, 2}));
  held = {0, 1, 2};
  const std::vector<int> order_b = {2, 1};
  EXPECT_EQ(trade_pass(0, order_b, x, goals, held), 1);
  EXPECT_EQ(held, (std::vector<int>{2, 1, 0}));
}

TEST(DcaptTrade, TieOfDistancesIsBrokenByIdAndRunsAreReproducible) {
  // The same three robots: 1 and 2 are exactly as far from robot 0, so the swarm-level
  // process lists them by id and robot 0 trades with robot 1; nothing else improves.
  const std::vector<Vec2> x = {{0, 0}, {10, 1}, {10, -1}};
  const std::vector<Vec2> goals = {{20, 0}, {0, 1}, {0, -1}};
  ASSERT_EQ(abs_sq(x[1] - x[0]), abs_sq(x[2] - x[0]));
  std::vector<int> held = {0, 1, 2};
  const TradeRounds a = trade_until_stable(x, goals, held, 20.0, 10);
  EXPECT_EQ(held, (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(a.trades, 1);
  EXPECT_EQ(a.rounds, 2);
  EXPECT_TRUE(a.stable);
  // Random instances: two runs, the same bits.
  Rng rng(38007);
  for (int t = 0; t < 20; ++t) {
    const std::size_t n = 30;
    const auto xs = random_points(rng, n, 10.0);
    const auto gs = random_points(rng, n, 10.0);
    const auto start = random_permutation(rng, n);
    std::vector<int> h1 = start, h2 = start;
    const TradeRounds r1 = trade_until_stable(xs, gs, h1, 4.0, 1000);
    const TradeRounds r2 = trade_until_stable(xs, gs, h2, 4.0, 1000);
    EXPECT_EQ(h1, h2);
    EXPECT_EQ(r1.trades, r2.trades);
  }
  // A round limit that stops the process is reported.
  std::vector<int> h = {0, 1, 2};
  EXPECT_FALSE(trade_until_stable(x, goals, h, 20.0, 1).stable);
}

TEST(DcaptTrade, TwoRobotsStableIsOptimal) {
  Rng rng(38002);
  for (int t = 0; t < 5000; ++t) {
    const auto x = random_points(rng, 2, 10.0);
    const auto g = random_points(rng, 2, 10.0);
    std::vector<int> held = {static_cast<int>(t % 2), static_cast<int>(1 - t % 2)};
    const TradeRounds out = trade_until_stable(x, g, held, kEverywhere, 5);
    ASSERT_TRUE(out.stable);
    EXPECT_LE(out.trades, 1);
    const double opt = brute_force_optimum(x, g);
    EXPECT_LE(assignment_cost(x, g, held), opt * (1 + 1e-9) + 1e-12) << t;
  }
}

TEST(DcaptTrade, OnALineStableIsOptimal) {
  // Robots and goals on one line (any direction): a pairwise-stable assignment is sorted, and
  // sorted is optimal, so the fixed point equals the brute-force optimum.
  Rng rng(38003);
  for (int t = 0; t < 400; ++t) {
    const std::size_t n = 2 + static_cast<std::size_t>(t % 7);
    const double a = rng.uniform(0.0, 6.283185307179586);
    const Vec2 dir = {std::cos(a), std::sin(a)};
    std::vector<Vec2> x(n), g(n);
    for (auto& v : x) v = rng.uniform(-20.0, 20.0) * dir;
    for (auto& v : g) v = rng.uniform(-20.0, 20.0) * dir;
    std::vector<int> held = random_permutation(rng, n);
    const TradeRounds out = trade_until_stable(x, g, held, kEverywhere, 1000);
    ASSERT_TRUE(out.stable);
    ASSERT_TRUE(is_permutation_of_goals(held));
    const double opt = brute_force_optimum(x, g);
    EXPECT_NEAR(assignment_cost(x, g, held), opt, 1e-9 * (1 + opt)) << t << " n=" << n;
  }
}

TEST(DcaptTrade, PairwiseStableNeedNotBeOptimalInThePlane) {
  // Three robots 120 degrees apart on the unit circle, each holding the goal 70 degrees ahead
  // of it: every single trade makes things worse, yet the rotation by -50 degrees (each robot
  // to the goal of its neighbour) is cheaper. D-CAPT can stop here; its complete-graph fixed
  // point is a local (2-opt) optimum, not the assignment of Eq. 2.2.
  const double pi = 3.141592653589793;
  std::vector<Vec2> x, g;
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * pi * k / 3;
    x.push_back({std::cos(a), std::sin(a)});
    g.push_back({std::cos(a + 70 * pi / 180), std::sin(a + 70 * pi / 180)});
  }
  std::vector<int> held = {0, 1, 2};
  const double before = assignment_cost(x, g, held);
  const TradeRounds out = trade_until_stable(x, g, held, kEverywhere, 10);
  EXPECT_TRUE(out.stable);
  EXPECT_EQ(out.trades, 0);
  EXPECT_TRUE(pairwise_stable(x, g, held, kEverywhere));
  EXPECT_EQ(assignment_cost(x, g, held), before);
  const double opt = exact(x, g).cost;
  EXPECT_NEAR(opt, brute_force_optimum(x, g), 1e-12);
  EXPECT_GT(before, opt + 1.0);  // 6 (1 - cos 70) = 3.95 against 6 (1 - cos 50) = 2.14
}

TEST(DcaptTrade, TheOptimumIsAFixedPoint) {
  // The exact engine's assignment of random starts to formation places: no pair can improve
  // it, so D-CAPT started from it never trades (at any range).
  Rng rng(38004);
  for (int t = 0; t < 60; ++t) {
    const std::size_t n = 3 + static_cast<std::size_t>(rng.below(58));
    const int nc = t % 2 ? 4 : 10;
    const FormationSpace space(FormationDef{{0, 0}, {0, 1}, 1.4, nc});
    std::vector<Vec2> g;
    for (const Place& p : goal_places(n, nc, LastRow::RowMajor)) g.push_back(space.to_world(p));
    const auto x = random_points(rng, n, 15.0);
    const auto opt = exact(x, g);
    std::vector<int> held = opt.column_of_row;
    for (const double range : {2.66, 8.0, kEverywhere}) {
      EXPECT_TRUE(pairwise_stable(x, g, held, range)) << t;
      std::vector<int> h = held;
      const TradeRounds out = trade_until_stable(x, g, h, range, 10);
      EXPECT_EQ(out.trades, 0) << t;
      EXPECT_EQ(h, held);
    }
  }
}

TEST(DcaptTrade, AfterConvergenceNoPairInRangeCanLowerTheCost) {
  // The swarm-level property, on random start positions, formation goals and a random initial
  // assignment: the process ends (no max_rounds cut), the assignment stays a permutation, the
  // cost never rises and never falls below the exact optimum, and no pair within the range
  // could still lower its summed squared distance (judged from the squared distances).
  Rng rng(38005);
  for (int t = 0; t < 120; ++t) {
    const std::size_t n = 2 + static_cast<std::size_t>(rng.below(79));
    const int nc = t % 3 == 0 ? 4 : 10;
    const FormationSpace space(FormationDef{{0, 0}, {0, 1}, 1.4, nc});
    std::vector<Vec2> g;
    for (const Place& p : goal_places(n, nc, t % 2 ? LastRow::Centred : LastRow::RowMajor))
      g.push_back(space.to_world(p));
    const auto x = random_points(rng, n, rng.uniform(3.0, 20.0));
    const double range = std::array<double, 4>{1.0, 2.66, 6.0, kEverywhere}[t % 4];
    std::vector<int> held = random_permutation(rng, n);
    const double start = assignment_cost(x, g, held);
    const TradeRounds out = trade_until_stable(x, g, held, range, 100000);
    ASSERT_TRUE(out.stable) << t;
    ASSERT_TRUE(is_permutation_of_goals(held)) << t;
    EXPECT_TRUE(pairwise_stable(x, g, held, range)) << t;
    const double end = assignment_cost(x, g, held);
    EXPECT_LE(end, start) << t;
    if (out.trades > 0) {
      EXPECT_LT(end, start) << t;
    }
    EXPECT_GE(end, exact(x, g).cost * (1 - 1e-12)) << t;
  }
}

TEST(DcaptTrade, CompleteGraphOnSmallInstancesAgainstBruteForce) {
  // On a complete communication graph the fixed point is a 2-opt local optimum: never below
  // the brute-force optimum, and equal to it on most small formation instances but not all
  // (PairwiseStableNeedNotBeOptimalInThePlane). The counts are what docs/notes/2026-12-25-d-capt.md
  // quotes; the assertions are the properties.
  Rng rng(38006);
  int equal = 0, total = 0;
  double worst = 1.0;
  for (int t = 0; t < 600; ++t) {
    const std::size_t n = 2 + static_cast<std::size_t>(t % 7);
    const int nc = t % 2 ? 3 : 4;
    const FormationSpace space(FormationDef{{0, 0}, {0, 1}, 1.4, nc});
    std::vector<Vec2> g;
    for (const Place& p : goal_places(n, nc, LastRow::RowMajor)) g.push_back(space.to_world(p));
    const auto x = random_points(rng, n, 8.0);
    std::vector<int> held = random_permutation(rng, n);
    const TradeRounds out = trade_until_stable(x, g, held, kEverywhere, 100000);
    ASSERT_TRUE(out.stable);
    const double opt = brute_force_optimum(x, g);
    EXPECT_NEAR(opt, exact(x, g).cost, 1e-9 * (1 + opt));
    const double got = assignment_cost(x, g, held);
    ASSERT_GE(got, opt * (1 - 1e-12)) << t;
    ++total;
    if (got <= opt * (1 + 1e-9) + 1e-12) ++equal;
    worst = std::max(worst, got / opt);
    if (n == 2) {
      EXPECT_NEAR(got, opt, 1e-9 * (1 + opt)) << t;
    }
  }
  RecordProperty("equal_to_optimum", equal);
  RecordProperty("instances", total);
  std::printf("complete graph, n = 2..8: %d of %d fixed points optimal, worst ratio %.4f\n", equal,
              total, worst);
  EXPECT_GT(equal, 0);
}

TEST(DcaptGoalSet, RowMajorAndCentredMatchTheBaselinePlaceSets) {
  for (const int nc : {1, 3, 4, 10}) {
    const FormationSpace space(FormationDef{{0, 0}, {0, 1}, 1.4, nc});
    for (std::size_t n = 0; n <= 45; ++n) {
      const std::vector<Vec2> robots(n, Vec2{0, 0});
      const auto rm =
          assignment::build_problem(robots, space, assignment::Baseline::RowMajor, false);
      const auto ce =
          assignment::build_problem(robots, space, assignment::Baseline::Centred, false);
      EXPECT_EQ(goal_places(n, nc, LastRow::RowMajor), rm.places) << nc << " " << n;
      EXPECT_EQ(goal_places(n, nc, LastRow::Centred), ce.places) << nc << " " << n;
    }
  }
}

}  // namespace
