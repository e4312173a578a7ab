// Neighbour index backends against brute force, including coincident points and points
// exactly at the query radius.
#include <gtest/gtest.h>

#include <algorithm>

#include "swarmform/core/neighbours.hpp"
#include "swarmform/core/rng.hpp"

using namespace swarmform;

namespace {
std::vector<int> brute_k_nearest(const std::vector<double>& xs, const std::vector<double>& ys,
                                 Vec2 q, std::size_t k) {
  std::vector<int> ids(xs.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
  auto d2 = [&](int i) {
    const double dx = xs[static_cast<std::size_t>(i)] - q.x,
                 dy = ys[static_cast<std::size_t>(i)] - q.y;
    return dx * dx + dy * dy;
  };
  std::sort(ids.begin(), ids.end(),
            [&](int a, int b) { return d2(a) < d2(b) || (d2(a) == d2(b) && a < b); });
  ids.resize(std::min(k, ids.size()));
  return ids;
}

class NeighbourBackends : public ::testing::TestWithParam<NeighbourBackend> {};
}  // namespace

TEST_P(NeighbourBackends, RadiusQueriesMatchBruteForce) {
  Rng rng(1234);
  auto index = make_neighbour_index(GetParam());
  std::vector<int> got, want;
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 1 + static_cast<int>(rng.below(400));
    const double box = rng.uniform(1.0, 60.0);
    std::vector<double> xs(n), ys(n);
    for (int k = 0; k < n; ++k) {
      // Coarse lattice coordinates make coincident points and exact-radius distances common.
      if (rng.below(2)) {
        xs[k] = 0.5 * static_cast<double>(rng.below(static_cast<std::uint64_t>(box) + 1));
        ys[k] = 0.5 * static_cast<double>(rng.below(static_cast<std::uint64_t>(box) + 1));
      } else {
        xs[k] = rng.uniform(-box, box);
        ys[k] = rng.uniform(-box, box);
      }
    }
    const double r = rng.below(3) == 0 ? 1.5 : rng.uniform(0.1, 8.0);  // 1.5: lattice-exact
    index->build(xs, ys, r);
    for (int q = 0; q < 50; ++q) {
      const Vec2 c = q % 2 ? Vec2{xs[rng.below(n)], ys[rng.below(n)]}
                           : Vec2{rng.uniform(-box, box), rng.uniform(-box, box)};
      index->query_radius(c, r, got);
      brute_force_radius(xs, ys, c, r, want);
      ASSERT_EQ(got, want) << "trial " << trial << " n " << n << " r " << r;
      const std::size_t k = 1 + rng.below(12);
      index->query_k_nearest(c, k, got);
      ASSERT_EQ(got, brute_k_nearest(xs, ys, c, k));
    }
  }
}

TEST_P(NeighbourBackends, ExactRadiusIsInsideAndCoincidentPointsAreAllReturned) {
  auto index = make_neighbour_index(GetParam());
  const std::vector<double> xs{0.0, 3.0, 0.0, 0.0, -3.0, 3.0000000000000004};
  const std::vector<double> ys{0.0, 0.0, 4.0, 0.0, -4.0, 0.0};
  index->build(xs, ys, 5.0);
  std::vector<int> got;
  index->query_radius({0.0, 0.0}, 5.0, got);  // distances 0, 3, 4, 0, 5 (exact), 3+
  EXPECT_EQ(got, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  index->query_radius({0.0, 0.0}, 3.0, got);  // 3.0000000000000004 is outside
  EXPECT_EQ(got, (std::vector<int>{0, 1, 3}));
  index->query_radius({0.0, 0.0}, 0.0, got);  // coincident points only
  EXPECT_EQ(got, (std::vector<int>{0, 3}));
  index->query_k_nearest({0.0, 0.0}, 3, got);  // tie at 0 broken by id, then 3.0
  EXPECT_EQ(got, (std::vector<int>{0, 3, 1}));
}

TEST_P(NeighbourBackends, EmptyAndSinglePoint) {
  auto index = make_neighbour_index(GetParam());
  std::vector<int> got{42};
  index->build({}, {}, 1.0);
  index->query_radius({0, 0}, 10.0, got);
  EXPECT_TRUE(got.empty());
  index->query_k_nearest({0, 0}, 3, got);
  EXPECT_TRUE(got.empty());
  const std::vector<double> one{5.0};
  index->build(one, one, 1.0);
  index->query_k_nearest({0, 0}, 3, got);
  EXPECT_EQ(got, std::vector<int>{0});
}

INSTANTIATE_TEST_SUITE_P(Backends, NeighbourBackends,
                         ::testing::Values(NeighbourBackend::Grid, NeighbourBackend::CgalKdTree),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(Neighbours, ParseBackend) {
  EXPECT_EQ(parse_neighbour_backend("cgal"), NeighbourBackend::CgalKdTree);
  EXPECT_EQ(parse_neighbour_backend("grid"), NeighbourBackend::Grid);
  EXPECT_THROW(parse_neighbour_backend("octree"), std::invalid_argument);
}
