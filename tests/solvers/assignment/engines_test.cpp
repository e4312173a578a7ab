// Tests of the assignment engines (solvers/assignment): the shared oracle for both engines
// and their variants, brute force over all permutations, GLPK vs exact on random and tied
// instances, the fractional-repair path, the optimality certificates, bad input, threads.
#include <gtest/gtest.h>

#include "../../support/oracle_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "swarmform/assignment/cost_matrix.hpp"
#include "swarmform/assignment/engine.hpp"
#include "swarmform/assignment/glpk_lp.hpp"
#include "swarmform/assignment/jonker_volgenant.hpp"
#include "swarmform/assignment/random_series.hpp"
#include "swarmform/core/rng.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::assignment;

using OracleTable = oracle::Table;
OracleTable read_oracle_table() {
  return oracle::read_table(SWARMFORM_TEST_DATA_DIR "/oracles/assignment_instances.csv");
}

// One oracle instance, with the places computed straight from the README formula (y-up frame
// of the file: x = (j - (n_c - 1)/2) d, y = -d i), independent of FormationSpace.
struct OracleInstance {
  std::string id;
  int n = 0;
  std::vector<Vec2> robots;
  std::vector<Vec2> places;
  double opt_cost = 0.0;
};

std::vector<OracleInstance> load_oracle() {
  const OracleTable t = read_oracle_table();
  const std::size_t c_id = t.column("instance"), c_n = t.column("n"), c_nc = t.column("n_c"),
                    c_d = t.column("d"), c_px = t.column("px"), c_py = t.column("py"),
                    c_opt = t.column("opt_cost");
  std::vector<OracleInstance> out;
  for (const auto& row : t.rows) {
    if (out.empty() || out.back().id != row[c_id]) {
      OracleInstance inst;
      inst.id = row[c_id];
      inst.n = std::stoi(row[c_n]);
      inst.opt_cost = std::stod(row[c_opt]);
      const auto nc = std::stoi(row[c_nc]);
      const double d = std::stod(row[c_d]);
      for (int k = 0; k < inst.n; ++k) {
        const int i = k / nc, j = k % nc;
        inst.places.push_back({(j - 0.5 * (nc - 1)) * d, -d * i});
      }
      out.push_back(std::move(inst));
    }
    out.back().robots.push_back({std::stod(row[c_px]), std::stod(row[c_py])});
  }
  return out;
}

double relative_error(double got, double want) { return std::abs(got - want) / std::abs(want); }

// Every check the oracle README asks for, plus the engine's own certificate.
void expect_optimal(const CostMatrix& c, const Assignment& a, double want,
                    const std::string& what) {
  ASSERT_TRUE(is_perfect_matching(c.size(), a.column_of_row)) << what;
  const double recomputed = assignment_cost(c, a.column_of_row);
  EXPECT_EQ(recomputed, a.cost) << what << ": reported cost is not the recomputed sum";
  EXPECT_LE(relative_error(a.cost, want), 1e-9) << what << ": " << a.cost << " vs " << want;
  // Lagrangian bound from the duals: cost - bound certifies optimality up to rounding.
  EXPECT_LE(a.cost - a.stats.lower_bound, 1e-11 * std::max(1.0, std::abs(a.cost))) << what;
  EXPECT_EQ(a.stats.fractional_repairs, 0) << what;
}

TEST(AssignmentOracle, FortyInstancesLoaded) {
  const auto oracle = load_oracle();
  ASSERT_EQ(oracle.size(), 40u);
  std::size_t rows = 0;
  for (const auto& inst : oracle) {
    EXPECT_EQ(static_cast<int>(inst.robots.size()), inst.n) << inst.id;
    rows += inst.robots.size();
  }
  EXPECT_EQ(rows, 2361u);
}

TEST(AssignmentOracle, ExactEngineMatchesEveryInstance) {
  double worst = 0.0;
  for (const auto& inst : load_oracle()) {
    const CostMatrix c = squared_distance_costs(inst.robots, inst.places);
    const Assignment a = solve_jonker_volgenant(c);
    expect_optimal(c, a, inst.opt_cost, inst.id + " exact");
    worst = std::max(worst, relative_error(a.cost, inst.opt_cost));
  }
  RecordProperty("max_relative_error", std::to_string(worst));
}

TEST(AssignmentOracle, ExactEngineWithPaperStartMatchesEveryInstance) {
  ExactOptions o;
  o.start = ExactStart::JonkerVolgenant;
  for (const auto& inst : load_oracle()) {
    const CostMatrix c = squared_distance_costs(inst.robots, inst.places);
    expect_optimal(c, solve_jonker_volgenant(c, o), inst.opt_cost, inst.id + " exact/jv-start");
  }
}

TEST(AssignmentOracle, GlpkEngineMatchesEveryInstance) {
  double worst = 0.0;
  for (const auto& inst : load_oracle()) {
    const CostMatrix c = squared_distance_costs(inst.robots, inst.places);
    const Assignment a = solve_glpk(c);
    expect_optimal(c, a, inst.opt_cost, inst.id + " glpk");
    EXPECT_GE(a.stats.lp_solves, 1);
    EXPECT_GE(a.stats.pricing_rounds, 1) << "the duals must have been priced at least once";
    worst = std::max(worst, relative_error(a.cost, inst.opt_cost));
  }
  RecordProperty("max_relative_error", std::to_string(worst));
}

TEST(AssignmentOracle, GlpkNearestStartAndDenseLpMatch) {
  GlpkOptions nearest;
  nearest.start = LpStart::Nearest;
  GlpkOptions dense;
  dense.formulation = LpFormulation::Dense;
  GlpkOptions dual = dense;
  dual.method = LpMethod::Dual;
  for (const auto& inst : load_oracle()) {
    const CostMatrix c = squared_distance_costs(inst.robots, inst.places);
    expect_optimal(c, solve_glpk(c, nearest), inst.opt_cost, inst.id + " glpk/nearest");
    if (inst.n > 60) continue;  // the dense LP is slow; its small instances suffice
    const Assignment a = solve_glpk(c, dense);
    expect_optimal(c, a, inst.opt_cost, inst.id + " glpk-dense");
    EXPECT_EQ(a.stats.lp_columns, static_cast<long>(inst.n) * inst.n);
    expect_optimal(c, solve_glpk(c, dual), inst.opt_cost, inst.id + " glpk-dense/dual");
  }
}

TEST(AssignmentOracle, EnginesByNameAgree) {
  for (const auto& inst : load_oracle()) {
    const CostMatrix c = squared_distance_costs(inst.robots, inst.places);
    const Assignment g = solve(c, parse_engine("glpk"));
    const Assignment e = solve(c, parse_engine("exact"));
    EXPECT_LE(relative_error(g.cost, e.cost), 1e-9) << inst.id;
    EXPECT_EQ(g.stats.engine, "glpk");
    EXPECT_EQ(e.stats.engine, "exact");
  }
}

// Random costs, brute force over all n! permutations.
double brute_force(const CostMatrix& c) {
  std::vector<int> perm(c.size());
  std::iota(perm.begin(), perm.end(), 0);
  double best = kForbidden;
  do {
    best = std::min(best, assignment_cost(c, perm));
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

CostMatrix random_geometric(int n, Rng& rng, double box = 10.0) {
  std::vector<Vec2> robots(static_cast<std::size_t>(n)), places(static_cast<std::size_t>(n));
  for (auto& p : robots) p = {rng.uniform(-box, box), rng.uniform(-box, box)};
  for (auto& p : places) p = {rng.uniform(-box, box), rng.uniform(-box, box)};
  return squared_distance_costs(robots, places);
}

TEST(AssignmentBruteForce, SmallRandomInstancesAllEngines) {
  Rng rng(20240601);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + static_cast<int>(rng.below(8));  // 1..8
    CostMatrix c = random_geometric(n, rng);
    if (trial % 3 == 1) {  // integer costs: many ties
      for (std::size_t r = 0; r < c.size(); ++r)
        for (double& x : c.row(r)) x = static_cast<double>(rng.below(4));
    }
    const double want = brute_force(c);
    const std::string what = "trial " + std::to_string(trial) + " n = " + std::to_string(n);
    ExactOptions jv;
    jv.start = ExactStart::JonkerVolgenant;
    GlpkOptions nearest;
    nearest.start = LpStart::Nearest;
    for (const Engine e : {Engine::Exact, Engine::Glpk, Engine::GlpkDense}) {
      const Assignment a = solve(c, e);
      ASSERT_TRUE(is_perfect_matching(c.size(), a.column_of_row)) << what;
      EXPECT_NEAR(a.cost, want, 1e-9 * std::max(1.0, want)) << what << " " << to_string(e);
    }
    EXPECT_NEAR(solve_jonker_volgenant(c, jv).cost, want, 1e-9 * std::max(1.0, want)) << what;
    EXPECT_NEAR(solve_glpk(c, nearest).cost, want, 1e-9 * std::max(1.0, want)) << what;
  }
}

TEST(AssignmentBruteForce, ForbiddenPairsAreNeverUsed) {
  Rng rng(77);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 2 + static_cast<int>(rng.below(6));
    CostMatrix c = random_geometric(n, rng);
    // Forbid about a third of the pairs but keep the identity allowed (feasible).
    for (int r = 0; r < n; ++r)
      for (int p = 0; p < n; ++p)
        if (r != p && rng.below(3) == 0)
          c(static_cast<std::size_t>(r), static_cast<std::size_t>(p)) = kForbidden;
    const double want = brute_force(c);
    for (const Engine e : {Engine::Exact, Engine::Glpk, Engine::GlpkDense}) {
      const Assignment a = solve(c, e);
      ASSERT_TRUE(is_perfect_matching(c.size(), a.column_of_row));
      EXPECT_TRUE(std::isfinite(a.cost)) << to_string(e);
      EXPECT_NEAR(a.cost, want, 1e-9 * std::max(1.0, want)) << to_string(e) << " trial " << trial;
    }
  }
}

TEST(AssignmentCrossCheck, GlpkAndExactAgreeOnRandomSeries) {
  for (const int n : {10, 37, 50, 123, 200, 301}) {
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      const RandomSeriesInstance inst = random_series_instance(n, 9000 + seed);
      std::vector<Vec2> places;
      for (int k = 0; k < n; ++k) places.push_back({(k % 10 - 4.5) * 1.4, 1.4 * (k / 10)});
      const CostMatrix c = squared_distance_costs(inst.robots, places);
      const Assignment e = solve(c, Engine::Exact);
      const Assignment g = solve(c, Engine::Glpk);
      EXPECT_LE(relative_error(g.cost, e.cost), 1e-9) << "n = " << n << " seed " << seed;
      EXPECT_LE(e.cost - e.stats.lower_bound, 1e-11 * e.cost);
      EXPECT_LE(g.cost - g.stats.lower_bound, 1e-11 * g.cost);
    }
  }
}

TEST(AssignmentCrossCheck, TiesRobotsOnPlacesAndDuplicateDistances) {
  // A 4 x 10 grid of places; robots exactly on places, on midpoints (equidistant to two or four
  // places) and mirrored pairs: many optimal assignments, integral and fractional LP optima.
  std::vector<Vec2> places;
  for (int k = 0; k < 40; ++k) places.push_back({(k % 10 - 4.5) * 1.4, 1.4 * (k / 10)});
  Rng rng(5);
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<Vec2> robots;
    for (int k = 0; k < 40; ++k) {
      const Vec2 p = places[rng.below(40)];
      switch (rng.below(4)) {
        case 0:
          robots.push_back(p);
          break;  // on a place
        case 1:
          robots.push_back({p.x + 0.7, p.y});
          break;  // between two
        case 2:
          robots.push_back({p.x + 0.7, p.y + 0.7});
          break;  // between four
        default:
          robots.push_back({-p.x, p.y + 2.8 * (trial % 2)});
          break;  // mirror image
      }
    }
    const CostMatrix c = squared_distance_costs(robots, places);
    const Assignment e = solve(c, Engine::Exact);
    const Assignment g = solve(c, Engine::Glpk);
    const Assignment d = solve(c, Engine::GlpkDense);
    ExactOptions jv;
    jv.start = ExactStart::JonkerVolgenant;
    const Assignment j = solve_jonker_volgenant(c, jv);
    EXPECT_LE(std::abs(g.cost - e.cost), 1e-9 * e.cost) << "trial " << trial;
    EXPECT_LE(std::abs(d.cost - e.cost), 1e-9 * e.cost) << "trial " << trial;
    EXPECT_LE(std::abs(j.cost - e.cost), 1e-9 * e.cost) << "trial " << trial;
  }
  // All robots on places: the optimum is 0 and both engines find it.
  const CostMatrix zero = squared_distance_costs(places, places);
  EXPECT_EQ(solve(zero, Engine::Exact).cost, 0.0);
  EXPECT_EQ(solve(zero, Engine::Glpk).cost, 0.0);
  // All costs equal.
  const CostMatrix flat(25, 3.0);
  EXPECT_EQ(solve(flat, Engine::Exact).cost, 75.0);
  EXPECT_EQ(solve(flat, Engine::Glpk).cost, 75.0);
}

TEST(AssignmentGlpk, InteriorPointOptimumIsRepairedToAVertex) {
  // Two robots equidistant from two places: every doubly stochastic matrix is optimal, and the
  // interior-point method returns the centre x = 1/2, which must be repaired and counted.
  const std::vector<Vec2> robots{{0.0, 1.0}, {0.0, -1.0}};
  const std::vector<Vec2> places{{-1.0, 0.0}, {1.0, 0.0}};
  const CostMatrix c = squared_distance_costs(robots, places);
  GlpkOptions o;
  o.formulation = LpFormulation::Dense;
  o.method = LpMethod::Interior;
  const Assignment a = solve_glpk(c, o);
  ASSERT_TRUE(is_perfect_matching(2, a.column_of_row));
  EXPECT_EQ(a.cost, 4.0);
  EXPECT_EQ(a.stats.fractional_repairs, 1);
  // A larger tied instance through the interior point: still optimal after repair.
  std::vector<Vec2> r2, p2;
  for (int k = 0; k < 12; ++k) {
    p2.push_back({1.4 * (k % 4), 1.4 * (k / 4)});
    r2.push_back({1.4 * (k % 4) + 0.7, 1.4 * (k / 4)});
  }
  const CostMatrix c2 = squared_distance_costs(r2, p2);
  const Assignment b = solve_glpk(c2, o);
  ASSERT_TRUE(is_perfect_matching(12, b.column_of_row));
  EXPECT_NEAR(b.cost, solve(c2, Engine::Exact).cost, 1e-9);
}

TEST(AssignmentGlpk, OptionsAreValidated) {
  GlpkOptions o;
  o.method = LpMethod::Interior;  // column generation needs a simplex basis
  EXPECT_THROW(o.validate(), std::invalid_argument);
  GlpkOptions k;
  k.initial_neighbours = 0;
  EXPECT_THROW(k.validate(), std::invalid_argument);
  GlpkOptions t;
  t.pricing_tolerance = 0.0;
  EXPECT_THROW(t.validate(), std::invalid_argument);
  ExactOptions e;
  e.auction_epsilon_factor = 1.0;
  EXPECT_THROW(e.validate(), std::invalid_argument);
}

TEST(AssignmentInput, InvalidCostsAreRejectedByBothEngines) {
  CostMatrix nan_cost(3, 1.0);
  nan_cost(1, 2) = std::nan("");
  CostMatrix negative(3, 1.0);
  negative(0, 0) = -1.0;
  CostMatrix minus_inf(3, 1.0);
  minus_inf(2, 1) = -kForbidden;
  CostMatrix dead_row(3, 1.0);
  for (double& x : dead_row.row(1)) x = kForbidden;
  CostMatrix dead_column(3, 1.0);
  for (std::size_t r = 0; r < 3; ++r) dead_column(r, 2) = kForbidden;
  CostMatrix infeasible(3, kForbidden);  // rows 0 and 1 both can only take column 0
  infeasible(0, 0) = infeasible(1, 0) = 1.0;
  infeasible(2, 0) = infeasible(2, 1) = infeasible(2, 2) = 1.0;
  for (const CostMatrix* c :
       {&nan_cost, &negative, &minus_inf, &dead_row, &dead_column, &infeasible}) {
    EXPECT_THROW(solve(*c, Engine::Exact), std::invalid_argument);
    EXPECT_THROW(solve(*c, Engine::Glpk), std::invalid_argument);
    ExactOptions jv;
    jv.start = ExactStart::JonkerVolgenant;
    EXPECT_THROW(solve_jonker_volgenant(*c, jv), std::invalid_argument);
  }
  const std::vector<Vec2> two{{0, 0}, {1, 1}}, one{{0, 0}}, bad{{0, 0}, {std::nan(""), 1.0}};
  EXPECT_THROW(squared_distance_costs(two, one), std::invalid_argument);
  EXPECT_THROW(squared_distance_costs(bad, two), std::invalid_argument);
  EXPECT_THROW(squared_distance_costs(two, bad), std::invalid_argument);
  EXPECT_THROW(parse_engine("simplex"), std::invalid_argument);
  EXPECT_EQ(parse_engine("glpk-dense"), Engine::GlpkDense);
  EXPECT_EQ(to_string(Engine::Exact), "exact");
}

TEST(AssignmentInput, EmptyAndSingleton) {
  const CostMatrix empty;
  EXPECT_TRUE(solve(empty, Engine::Exact).column_of_row.empty());
  EXPECT_TRUE(solve(empty, Engine::Glpk).column_of_row.empty());
  const CostMatrix one(1, 2.5);
  EXPECT_EQ(solve(one, Engine::Exact).cost, 2.5);
  EXPECT_EQ(solve(one, Engine::Glpk).cost, 2.5);
}

TEST(AssignmentDeterminism, SameMatrixSameAssignment) {
  const RandomSeriesInstance inst = random_series_instance(150, 4);
  std::vector<Vec2> places;
  for (int k = 0; k < 150; ++k) places.push_back({(k % 10 - 4.5) * 1.4, 1.4 * (k / 10)});
  const CostMatrix c = squared_distance_costs(inst.robots, places);
  for (const Engine e : {Engine::Exact, Engine::Glpk}) {
    const Assignment a = solve(c, e), b = solve(c, e);
    EXPECT_EQ(a.column_of_row, b.column_of_row) << to_string(e);
    EXPECT_EQ(a.cost, b.cost) << to_string(e);
  }
}

// GLPK keeps its environment per thread in this build; solves on many threads at once must
// give exactly the serial results (and print nothing).
TEST(AssignmentGlpk, ConcurrentSolvesMatchSerial) {
  EXPECT_TRUE(glpk_thread_local()) << "GLPK without TLS: solves are serialised by a mutex";
  constexpr int kThreads = 4, kPerThread = 6;
  std::vector<CostMatrix> problems;
  for (int k = 0; k < kThreads * kPerThread; ++k) {
    const int n = 20 + 7 * k;
    const RandomSeriesInstance inst =
        random_series_instance(n, 300 + static_cast<std::uint64_t>(k));
    std::vector<Vec2> places;
    for (int q = 0; q < n; ++q) places.push_back({(q % 10 - 4.5) * 1.4, 1.4 * (q / 10)});
    problems.push_back(squared_distance_costs(inst.robots, places));
  }
  std::vector<Assignment> serial;
  for (const auto& c : problems) serial.push_back(solve_glpk(c));
  std::vector<Assignment> parallel(problems.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int k = t; k < kThreads * kPerThread; k += kThreads)
        parallel[static_cast<std::size_t>(k)] = solve_glpk(problems[static_cast<std::size_t>(k)]);
    });
  for (auto& th : threads) th.join();
  for (std::size_t k = 0; k < problems.size(); ++k) {
    EXPECT_EQ(parallel[k].column_of_row, serial[k].column_of_row) << k;
    EXPECT_EQ(parallel[k].cost, serial[k].cost) << k;
  }
}

}  // namespace

// Issue 10: the exact engine on computed costs (GeometricCosts, memory O(n)) is the same
// algorithm on the same bits: identical matching, cost, duals' bound and counters as on the
// stored matrix, and GLPK (independent LP) finds the same optimal cost.
TEST(AssignmentGeometricCosts, SameResultAsTheStoredMatrixAndGlpk) {
  for (const int n : {1, 7, 60, 400}) {
    const RandomSeriesInstance inst = random_series_instance(n, 11);
    const FormationSpace space(inst.formation);
    std::vector<Vec2> places;
    for (int k = 0; k < n; ++k) places.push_back(space.to_world(space.place_of_index(k)));
    const CostMatrix dense = squared_distance_costs(inst.robots, places);
    const GeometricCosts geo(inst.robots, places);
    for (int r = 0; r < n; ++r) {
      const auto row = geo.row(static_cast<std::size_t>(r));
      for (int p = 0; p < n; ++p)
        ASSERT_EQ(row[static_cast<std::size_t>(p)],
                  dense(static_cast<std::size_t>(r), static_cast<std::size_t>(p)));
    }
    const Assignment a = solve_jonker_volgenant(dense);
    const Assignment b = solve_jonker_volgenant(geo);
    EXPECT_EQ(a.column_of_row, b.column_of_row) << n;
    EXPECT_EQ(a.cost, b.cost) << n;
    EXPECT_EQ(a.stats.lower_bound, b.stats.lower_bound) << n;
    EXPECT_EQ(a.stats.augmentations, b.stats.augmentations) << n;
    EXPECT_EQ(a.stats.auction_bids, b.stats.auction_bids) << n;
    EXPECT_TRUE(is_perfect_matching(static_cast<std::size_t>(n), b.column_of_row));
    EXPECT_LE(b.cost - b.stats.lower_bound, 1e-9 * (1.0 + b.cost)) << n;  // certificate
    if (n <= 60) {
      EXPECT_NEAR(solve_glpk(dense).cost, b.cost, 1e-9 * (1.0 + b.cost)) << n;
    }
  }
  const std::vector<Vec2> one{Vec2{0, 0}}, two{Vec2{0, 0}, Vec2{1, 0}}, bad{Vec2{NAN, 0}};
  EXPECT_THROW(GeometricCosts(one, two), std::invalid_argument);
  EXPECT_THROW(GeometricCosts(bad, one), std::invalid_argument);
}
