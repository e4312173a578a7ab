// Formation space (Eq. 2.1): round trips, the geometry of Figure 2.1, clamping, validation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "swarmform/core/formation.hpp"
#include "swarmform/core/rng.hpp"

using namespace swarmform;

namespace {
FormationSpace make(Vec2 o, Vec2 b1, double d, int nc) {
  FormationDef def;
  def.origin = o;
  def.column_dir = b1;
  def.spacing_m = d;
  def.columns = nc;
  return FormationSpace(def);
}
}  // namespace

TEST(Formation, DefaultBasisMatchesFigure21) {
  // y down, b1 = (0, 1): f1 points down the columns, f2 = b1 rotated 270 deg points right.
  const FormationSpace fs = make({0, 0}, {0, 1}, 1.4, 6);
  EXPECT_DOUBLE_EQ(fs.f1().x, 0.0);
  EXPECT_DOUBLE_EQ(fs.f1().y, 1.4);
  EXPECT_DOUBLE_EQ(fs.f2().x, 1.4);
  EXPECT_DOUBLE_EQ(fs.f2().y, 0.0);
  // The origin is the centre of the first row: places (0, 2) and (0, 3) straddle it.
  EXPECT_NEAR(fs.to_world(Place{0, 2}).x, -0.7, 1e-15);
  EXPECT_NEAR(fs.to_world(Place{0, 3}).x, 0.7, 1e-15);
  // (2, 0) is the leftmost place of the third row (thesis text).
  const Vec2 w = fs.to_world(Place{2, 0});
  EXPECT_NEAR(w.x, -2.5 * 1.4, 1e-12);
  EXPECT_NEAR(w.y, 2.8, 1e-12);
  EXPECT_TRUE(is_above(Place{0, 5}, Place{1, 0}));
  EXPECT_TRUE(is_left_of(Place{3, 0}, Place{0, 1}));
  EXPECT_EQ(fs.middle_column(), 2);
}

TEST(Formation, RoundTripsForRotatedBases) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const FormationSpace fs = make({rng.uniform(-50, 50), rng.uniform(-50, 50)},
                                   {3.0 * std::cos(a), 3.0 * std::sin(a)},  // not unit: normalised
                                   rng.uniform(0.5, 3.0), 1 + static_cast<int>(rng.below(12)));
    EXPECT_NEAR(abs(fs.f1()), fs.spacing(), 1e-12);
    EXPECT_NEAR(dot(fs.f1(), fs.f2()), 0.0, 1e-12);
    EXPECT_NEAR(det(fs.f1(), fs.f2()), -fs.spacing() * fs.spacing(), 1e-9);  // 270 deg turn
    const double i = rng.uniform(-5, 30), j = rng.uniform(-5, 15);
    const Vec2 f = fs.to_formation(fs.to_world(i, j));
    EXPECT_NEAR(f.x, i, 1e-9);
    EXPECT_NEAR(f.y, j, 1e-9);
    // Integer places map to themselves.
    const Place p{static_cast<int>(rng.below(20)), static_cast<int>(rng.below(fs.columns()))};
    EXPECT_EQ(fs.closest_place(fs.to_world(p)), p);
  }
}

TEST(Formation, ClosestPlaceIsBruteForceNearestValidPlace) {
  Rng rng(11);
  const FormationSpace fs = make({1, -2}, {0.6, 0.8}, 1.4, 4);
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec2 p{rng.uniform(-15, 15), rng.uniform(-15, 15)};
    Place best{};
    double best_d = INFINITY;
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < fs.columns(); ++j) {
        const double d = abs_sq(fs.to_world(Place{i, j}) - p);
        if (d < best_d) best_d = d, best = {i, j};
      }
    EXPECT_NEAR(abs_sq(fs.to_world(fs.closest_place(p)) - p), best_d, 1e-9);
  }
}

TEST(Formation, ClampsOnBoundaries) {
  const FormationSpace fs = make({0, 0}, {0, 1}, 1.4, 10);
  EXPECT_EQ(fs.closest_place({-100, -100}), (Place{0, 0}));  // above and left
  EXPECT_EQ(fs.closest_place({100, -3}), (Place{0, 9}));     // above and right
  EXPECT_EQ(fs.closest_place({100, 14.1}), (Place{10, 9}));  // right of row 10
  EXPECT_TRUE(fs.is_valid(Place{0, 9}));
  EXPECT_FALSE(fs.is_valid(Place{0, 10}));
  EXPECT_FALSE(fs.is_valid(Place{-1, 0}));
  EXPECT_FALSE(fs.is_valid(Place{0, -1}));
}

TEST(Formation, SingleColumn) {
  const FormationSpace fs = make({2, 3}, {0, 1}, 2.0, 1);
  EXPECT_EQ(fs.middle_column(), 0);
  EXPECT_NEAR(fs.to_world(Place{0, 0}).x, 2.0, 1e-15);  // t = o when n_c = 1
  EXPECT_EQ(fs.closest_place({50, 7.1}), (Place{2, 0}));
  EXPECT_EQ(fs.index(Place{5, 0}), 5);
}

TEST(Formation, IndexRowMajor) {
  const FormationSpace fs = make({0, 0}, {0, 1}, 1.4, 10);
  for (long k = 0; k < 100; ++k) EXPECT_EQ(fs.index(fs.place_of_index(k)), k);
  EXPECT_EQ(fs.place_of_index(23), (Place{2, 3}));
}

TEST(Formation, ValidateNamesFieldAndRange) {
  FormationDef def;
  def.spacing_m = -1;
  try {
    def.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("spacing_m"), std::string::npos) << e.what();
  }
  def = {};
  def.columns = 0;
  EXPECT_THROW(def.validate(), std::invalid_argument);
  def = {};
  def.column_dir = {0, 0};
  EXPECT_THROW(def.validate(), std::invalid_argument);
  def = {};
  def.origin.x = NAN;
  EXPECT_THROW(def.validate(), std::invalid_argument);
  def = {};
  def.spacing_m = NAN;
  EXPECT_THROW(def.validate(), std::invalid_argument);
}
