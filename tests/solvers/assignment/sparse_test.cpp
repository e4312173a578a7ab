// Tests of the sparse exact engine (solvers/assignment/sparse.hpp, issue 40 item 2): the shared
// oracle, the dense exact engine as the independent truth on four start geometries up to
// n = 2,000 (uniform disc, crowded disc, far-away cluster, square formation), brute force with
// dummies (last-row-free), ties, the certificate, bad input and the memory estimates.
#include <gtest/gtest.h>

#include "../../support/oracle_table.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmform/assignment/baseline.hpp"
#include "swarmform/assignment/cost_matrix.hpp"
#include "swarmform/assignment/jonker_volgenant.hpp"
#include "swarmform/assignment/optimal_policy.hpp"
#include "swarmform/assignment/random_series.hpp"
#include "swarmform/assignment/sparse.hpp"
#include "swarmform/core/rng.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::assignment;

double relative_error(double got, double want) {
  return std::abs(got - want) / std::max(1e-300, std::abs(want));
}

// The checks every answer must pass: a permutation, the recomputed cost, the dual certificate.
void expect_valid(std::span<const Vec2> robots, std::span<const Vec2> places, const Assignment& a,
                  const std::string& what) {
  ASSERT_TRUE(is_perfect_matching(places.size(), a.column_of_row)) << what;
  double cost = 0.0;
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const Vec2 q = places[static_cast<std::size_t>(a.column_of_row[r])];
    const double dx = q.x - robots[r].x, dy = q.y - robots[r].y;
    cost += dx * dx + dy * dy;
  }
  EXPECT_EQ(cost, a.cost) << what;
  EXPECT_LE(a.stats.lower_bound, a.cost * (1.0 + 1e-12) + 1e-12) << what;
  EXPECT_LE(a.cost - a.stats.lower_bound, 1e-9 * std::max(1.0, a.cost)) << what;
  EXPECT_EQ(a.stats.engine, "sparse");
  EXPECT_GE(a.stats.pricing_rounds, 1) << what;
}

TEST(AssignmentSparse, MatchesEveryOracleInstance) {
  const oracle::Table t =
      oracle::read_table(SWARMFORM_TEST_DATA_DIR "/oracles/assignment_instances.csv");
  const std::size_t c_id = t.column("instance"), c_n = t.column("n"), c_nc = t.column("n_c"),
                    c_d = t.column("d"), c_px = t.column("px"), c_py = t.column("py"),
                    c_opt = t.column("opt_cost");
  std::size_t r = 0, instances = 0;
  double worst = 0.0;
  while (r < t.rows.size()) {
    const std::string id = t.rows[r][c_id];
    const int n = std::stoi(t.rows[r][c_n]), nc = std::stoi(t.rows[r][c_nc]);
    const double d = std::stod(t.rows[r][c_d]), want = std::stod(t.rows[r][c_opt]);
    std::vector<Vec2> robots, places;
    for (; r < t.rows.size() && t.rows[r][c_id] == id; ++r)
      robots.push_back({std::stod(t.rows[r][c_px]), std::stod(t.rows[r][c_py])});
    for (int k = 0; k < n; ++k) places.push_back({(k % nc - 0.5 * (nc - 1)) * d, -d * (k / nc)});
    const Assignment a = solve_sparse(robots, places, places.size());
    expect_valid(robots, places, a, id);
    EXPECT_LE(relative_error(a.cost, want), 1e-9) << id << ": " << a.cost << " vs " << want;
    worst = std::max(worst, relative_error(a.cost, want));
    ++instances;
  }
  EXPECT_EQ(instances, 40u);
  RecordProperty("max_relative_error", std::to_string(worst));
}

// Start geometries of the randomized cross-check.
enum class Geometry { UniformDisc, CrowdedDisc, FarCluster, SquareFormation };

struct Instance {
  std::vector<Vec2> robots, places;
};

Instance make(Geometry g, int n, std::uint64_t seed) {
  Rng rng(seed);
  Instance inst;
  const int nc =
      g == Geometry::SquareFormation ? std::max(1, static_cast<int>(std::ceil(std::sqrt(n)))) : 10;
  const double d = 1.4;
  for (int k = 0; k < n; ++k) inst.places.push_back({(k % nc - 0.5 * (nc - 1)) * d, d * (k / nc)});
  const double side = d * std::ceil(static_cast<double>(n) / nc);
  double radius = 0.0;
  Vec2 centre{};
  switch (g) {
    case Geometry::UniformDisc:  // around the formation, about its size
      radius = std::max(5.0, 0.7 * std::sqrt(static_cast<double>(n)));
      centre = {0.0, 0.5 * side};
      break;
    case Geometry::CrowdedDisc:  // every robot within a few metres: many near-ties
      radius = 0.25 * std::sqrt(static_cast<double>(n)) + 0.5;
      centre = {3.0, 2.0};
      break;
    case Geometry::FarCluster:  // far from the formation: every robot prefers the same places
      radius = 0.5 * std::sqrt(static_cast<double>(n)) + 1.0;
      centre = {-400.0, 250.0};
      break;
    case Geometry::SquareFormation:  // uniform in a disc over a square formation
      radius = 0.6 * d * nc;
      centre = {0.0, 0.5 * side};
      break;
  }
  while (static_cast<int>(inst.robots.size()) < n) {
    const double x = rng.uniform01() * 2.0 - 1.0, y = rng.uniform01() * 2.0 - 1.0;
    if (x * x + y * y <= 1.0) inst.robots.push_back({centre.x + radius * x, centre.y + radius * y});
  }
  return inst;
}

TEST(AssignmentSparse, AgreesWithDenseExactOnFourGeometries) {
  const char* names[] = {"uniform-disc", "crowded-disc", "far-cluster", "square-formation"};
  for (const Geometry g : {Geometry::UniformDisc, Geometry::CrowdedDisc, Geometry::FarCluster,
                           Geometry::SquareFormation})
    for (const int n : {1, 2, 7, 60, 300, 2000})
      for (std::uint64_t seed = 1; seed <= (n <= 300 ? 3u : 1u); ++seed) {
        const Instance inst = make(g, n, 1000 * static_cast<std::uint64_t>(g) + seed);
        const std::string what = std::string(names[static_cast<int>(g)]) +
                                 " n=" + std::to_string(n) + " seed=" + std::to_string(seed);
        const Assignment dense = solve_jonker_volgenant(GeometricCosts(inst.robots, inst.places));
        const Assignment a = solve_sparse(inst.robots, inst.places, inst.places.size());
        expect_valid(inst.robots, inst.places, a, what);
        EXPECT_LE(relative_error(a.cost, dense.cost), 1e-9)
            << what << ": sparse " << a.cost << " dense " << dense.cost;
        if (n < 300) continue;
        // The coarse-solve path (candidates and start duals from every 16th robot), which the
        // defaults take from 4,000 robots on.
        SparseOptions coarse;
        coarse.coarse_from = 64;
        const Assignment b = solve_sparse(inst.robots, inst.places, inst.places.size(), coarse);
        expect_valid(inst.robots, inst.places, b, what + " coarse");
        EXPECT_EQ(b.stats.auction_bids, 0) << what << ": the coarse start skips the auction";
        EXPECT_LE(relative_error(b.cost, dense.cost), 1e-9)
            << what << " coarse: sparse " << b.cost << " dense " << dense.cost;
      }
}

TEST(AssignmentSparse, FewNeighboursStillExact) {
  // One neighbour per robot: the first graph is nearly the forced pairs (r, r), so the pricing
  // rounds must find almost every optimal pair.
  SparseOptions o;
  o.neighbours = 1;
  o.columns_per_robot = 1;
  const Instance inst = make(Geometry::UniformDisc, 400, 7);
  const Assignment dense = solve_jonker_volgenant(GeometricCosts(inst.robots, inst.places));
  const Assignment a = solve_sparse(inst.robots, inst.places, inst.places.size(), o);
  expect_valid(inst.robots, inst.places, a, "k=1");
  EXPECT_LE(relative_error(a.cost, dense.cost), 1e-9);
  EXPECT_GT(a.stats.pricing_rounds, 1);
}

TEST(AssignmentSparse, TiedInstances) {
  // Robots exactly on the places (cost 0), and robots on midpoints between two places
  // (every robot has two equally good places).
  std::vector<Vec2> places;
  for (int k = 0; k < 100; ++k) places.push_back({1.4 * (k % 10), 1.4 * (k / 10)});
  std::vector<Vec2> on(places.rbegin(), places.rend()), mid;
  for (const Vec2 q : places) mid.push_back({q.x + 0.7, q.y});
  const Assignment a = solve_sparse(on, places, places.size());
  expect_valid(on, places, a, "on places");
  EXPECT_EQ(a.cost, 0.0);
  const Assignment b = solve_sparse(mid, places, places.size());
  expect_valid(mid, places, b, "midpoints");
  const Assignment dense = solve_jonker_volgenant(GeometricCosts(mid, places));
  EXPECT_LE(relative_error(b.cost, dense.cost), 1e-12);
}

TEST(AssignmentSparse, DummiesMatchLastRowFreeDense) {
  // assign_formation with last-row-free: the sparse engine's dummies against the dense JV on
  // the stored matrix (dummies as forbidden/zero entries), and centred / row-major too.
  for (const int n : {3, 25, 97, 451}) {
    const RandomSeriesInstance inst = random_series_instance(n, 40 + static_cast<unsigned>(n));
    const FormationSpace space(inst.formation);
    for (const Baseline b : {Baseline::RowMajor, Baseline::LastRowFree, Baseline::Centred}) {
      const FormationAssignment s = assign_formation(inst.robots, space, b, Engine::Sparse);
      const FormationAssignment e = assign_formation(inst.robots, space, b, Engine::Exact);
      const std::string what = std::string(to_string(b)) + " n=" + std::to_string(n);
      EXPECT_EQ(s.stats.engine, "sparse") << what;
      EXPECT_LE(relative_error(s.cost_m2, e.cost_m2), 1e-9) << what;
      EXPECT_NEAR(sum_of_squares(inst.robots, s.goals, space), s.cost_m2, 1e-9 * s.cost_m2) << what;
      std::vector<long> index;
      for (const Place p : s.goals) index.push_back(space.index(p));
      std::sort(index.begin(), index.end());
      EXPECT_EQ(std::adjacent_find(index.begin(), index.end()), index.end()) << what;
    }
  }
}

TEST(AssignmentSparse, BruteForceWithDummies) {
  // n robots, m places of which the last m - n... only [first, m) may stay empty.
  Rng rng(99);
  for (int trial = 0; trial < 60; ++trial) {
    const int m = 2 + trial % 6, n = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(m)));
    const int first = static_cast<int>(rng.below(static_cast<std::uint64_t>(n + 1)));
    std::vector<Vec2> robots, places;
    for (int k = 0; k < n; ++k) robots.push_back({rng.uniform01() * 4, rng.uniform01() * 4});
    for (int k = 0; k < m; ++k) places.push_back({rng.uniform01() * 4, rng.uniform01() * 4});
    std::vector<int> perm(static_cast<std::size_t>(m));
    std::iota(perm.begin(), perm.end(), 0);
    double best = kForbidden;
    do {  // perm[r] = place of row r; rows >= n are dummies
      bool ok = true;
      double cost = 0.0;
      for (int r = 0; r < m && ok; ++r) {
        const Vec2 q = places[static_cast<std::size_t>(perm[static_cast<std::size_t>(r)])];
        if (r < n) {
          const Vec2 p = robots[static_cast<std::size_t>(r)];
          cost += (q.x - p.x) * (q.x - p.x) + (q.y - p.y) * (q.y - p.y);
        } else {
          ok = perm[static_cast<std::size_t>(r)] >= first;
        }
      }
      if (ok) best = std::min(best, cost);
    } while (std::next_permutation(perm.begin(), perm.end()));
    const Assignment a = solve_sparse(robots, places, static_cast<std::size_t>(first));
    ASSERT_TRUE(is_perfect_matching(places.size(), a.column_of_row)) << trial;
    for (int r = n; r < m; ++r) EXPECT_GE(a.column_of_row[static_cast<std::size_t>(r)], first);
    EXPECT_LE(std::abs(a.cost - best), 1e-12 * std::max(1.0, best)) << trial;
  }
}

TEST(AssignmentSparse, Deterministic) {
  const Instance inst = make(Geometry::CrowdedDisc, 500, 3);
  const Assignment a = solve_sparse(inst.robots, inst.places, inst.places.size());
  const Assignment b = solve_sparse(inst.robots, inst.places, inst.places.size());
  EXPECT_EQ(a.column_of_row, b.column_of_row);
  EXPECT_EQ(a.cost, b.cost);
}

TEST(AssignmentSparse, BadInput) {
  const std::vector<Vec2> two{{0, 0}, {1, 1}}, one{{0, 0}};
  EXPECT_THROW(solve_sparse(two, one, 1), std::invalid_argument);  // fewer places than robots
  const std::vector<Vec2> nan{{0, std::nan("")}};
  EXPECT_THROW(solve_sparse(nan, two, 0), std::invalid_argument);
  EXPECT_THROW(solve_sparse(one, two, 2), std::invalid_argument);  // dummy has no place
  SparseOptions o;
  o.neighbours = 0;
  EXPECT_THROW(solve_sparse(one, two, 0, o), std::invalid_argument);
  o = {};
  o.pricing_tolerance = 0.0;
  EXPECT_THROW(solve_sparse(one, two, 0, o), std::invalid_argument);
  EXPECT_TRUE(solve_sparse({}, {}, 0).column_of_row.empty());
}

TEST(AssignmentSparse, MemoryEstimates) {
  // Issue 36: the exact engine at n = 11,500 used 10 MB but was estimated at about 2 GiB.
  EXPECT_LT(estimated_assignment_bytes(11500, 10, Baseline::RowMajor, Engine::Exact),
            32.0 * 1024 * 1024);
  EXPECT_LT(estimated_assignment_bytes(100000, 317, Baseline::LastRowFree, Engine::Sparse),
            kAssignmentMemoryLimitBytes / 4);
  // Stored matrices stay refused where they cannot fit: GLPK at 20,000 took 3.7 GB.
  EXPECT_GT(estimated_assignment_bytes(20000, 10, Baseline::RowMajor, Engine::Glpk),
            kAssignmentMemoryLimitBytes);
  EXPECT_GT(estimated_assignment_bytes(20000, 10, Baseline::LastRowFree, Engine::Exact),
            kAssignmentMemoryLimitBytes);
  EXPECT_GT(estimated_assignment_bytes(20000, 10, Baseline::Bottleneck, Engine::Sparse),
            kAssignmentMemoryLimitBytes);
}

}  // namespace

namespace {
TEST(AssignmentSparse, OptimalPolicyUsesItForLargeExactOnly) {
  using swarmform::assignment::policy_engine;
  EXPECT_EQ(policy_engine(Engine::Exact, Baseline::RowMajor, kSparseFromRobots - 1), Engine::Exact);
  EXPECT_EQ(policy_engine(Engine::Exact, Baseline::RowMajor, kSparseFromRobots), Engine::Sparse);
  EXPECT_EQ(policy_engine(Engine::Exact, Baseline::LastRowFree, 50000), Engine::Sparse);
  EXPECT_EQ(policy_engine(Engine::Exact, Baseline::Bottleneck, 50000), Engine::Exact);
  EXPECT_EQ(policy_engine(Engine::Glpk, Baseline::RowMajor, 50000), Engine::Glpk);
}
}  // namespace
