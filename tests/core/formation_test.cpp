// Formation space (Eq. 2.1): round trips, the geometry of Figure 2.1, clamping, validation.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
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

namespace {
// validate()'s message, "" when the definition is valid.
std::string validation_message(const FormationDef& def) {
  try {
    def.validate();
  } catch (const std::invalid_argument& e) {
    return std::string(e.what());
  }
  return std::string();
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

// ---- Formation shapes (issue 13) -------------------------------------------------------

namespace {
FormationDef shaped(FormationShape shape, int nc, int rows, double param, Vec2 b1 = {0, 1},
                    Vec2 o = {0, 0}, double d = 1.4) {
  FormationDef def;
  def.origin = o;
  def.column_dir = b1;
  def.spacing_m = d;
  def.columns = nc;
  def.shape = shape;
  def.rows = rows;
  if (shape == FormationShape::Arc) def.arc_radius_m = param;
  if (shape == FormationShape::Wedge) def.wedge_angle_deg = param;
  return def;
}

// Brute force: the world-nearest valid place among rows [0, rows), ties to the lower index.
double nearest_distance(const FormationSpace& fs, Vec2 p, int rows) {
  double best = INFINITY;
  for (long k = 0; k < static_cast<long>(rows) * fs.columns(); ++k)
    best = std::min(best, abs(fs.to_world(fs.place_of_index(k)) - p));
  return best;
}

std::vector<FormationDef> random_shapes(Rng& rng, int count) {
  std::vector<FormationDef> out;
  for (int t = 0; t < count; ++t) {
    const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
    const int nc = 1 + static_cast<int>(rng.below(12));
    const int rows = 1 + static_cast<int>(rng.below(25));
    const double d = rng.uniform(0.5, 3.0);
    const Vec2 b1{std::cos(a), std::sin(a)}, o{rng.uniform(-50, 50), rng.uniform(-50, 50)};
    if (t % 2 == 0) {
      // Radius large enough for `rows` rows: R_0 >= rows d / (2 pi) with margin, and >= d / 2.
      const double inner = std::max(0.5 * d, 1.2 * rows * d / (2 * std::numbers::pi));
      out.push_back(shaped(FormationShape::Arc, nc, rows,
                           inner + 0.5 * (nc - 1) * d + rng.uniform(0.0, 10.0), b1, o, d));
    } else {
      out.push_back(shaped(FormationShape::Wedge, nc, rows, rng.uniform(20.0, 180.0), b1, o, d));
    }
  }
  return out;
}
}  // namespace

TEST(FormationShapes, RoundTripOfEveryPlace) {
  Rng rng(13);
  for (const FormationDef& def : random_shapes(rng, 200)) {
    const FormationSpace fs(def);
    for (int i = 0; i < def.rows; ++i)
      for (int j = 0; j < def.columns; ++j) {
        const Vec2 f = fs.to_formation(fs.to_world(Place{i, j}));
        ASSERT_NEAR(f.x, i, 1e-9) << to_string(def.shape) << " nc " << def.columns;
        ASSERT_NEAR(f.y, j, 1e-9) << to_string(def.shape) << " nc " << def.columns;
        ASSERT_EQ(fs.closest_place(fs.to_world(Place{i, j})), (Place{i, j}));
      }
    // Fractional coordinates inside the built rows round-trip too (the inverse map).
    for (int k = 0; k < 20; ++k) {
      const double i = rng.uniform(0.0, def.rows - 1), j = rng.uniform(0.0, def.columns - 1);
      const Vec2 f = fs.to_formation(fs.to_world(i, j));
      EXPECT_NEAR(f.x, i, 1e-9);
      EXPECT_NEAR(f.y, j, 1e-9);
    }
  }
}

TEST(FormationShapes, ClosestPlaceIsTheBruteForceNearest) {
  Rng rng(17);
  for (const FormationDef& def : random_shapes(rng, 200)) {
    const FormationSpace fs(def);
    // Points around the places and far away (behind the first row, beside the last column,
    // at the arc centre's side).
    const Vec2 mid = fs.to_world(0.5 * (def.rows - 1), 0.5 * (def.columns - 1));
    const double reach = 3.0 * (def.rows + def.columns) * def.spacing_m;
    for (int k = 0; k < 200; ++k) {
      const Vec2 p = mid + Vec2{rng.uniform(-reach, reach), rng.uniform(-reach, reach)};
      const Place c = fs.closest_place(p);
      ASSERT_TRUE(fs.is_valid(c));
      ASSERT_LT(c.i, def.rows);
      ASSERT_NEAR(abs(fs.to_world(c) - p), nearest_distance(fs, p, def.rows), 1e-9)
          << to_string(def.shape) << " nc " << def.columns << " rows " << def.rows;
    }
  }
}

TEST(FormationShapes, ArcGeometry) {
  const FormationSpace fs(shaped(FormationShape::Arc, 4, 10, 20.0));
  const FormationSpace column(shaped(FormationShape::Column, 4, 10, 0.0));
  // Row 0 is the column's row 0; the centre is R to the left of o (b2 = +x): (-20, 0).
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(abs(fs.to_world(Place{0, j}) - column.to_world(Place{0, j})), 0.0, 1e-12);
    for (int i = 0; i < 10; ++i)  // column j is a circle of radius R + (j - 1.5) d
      EXPECT_NEAR(abs(fs.to_world(Place{i, j}) - Vec2{-20.0, 0.0}), 20.0 + (j - 1.5) * 1.4, 1e-12);
  }
  // Neighbouring places of the inner column are exactly d apart; that is the closest pair.
  EXPECT_NEAR(abs(fs.to_world(Place{1, 0}) - fs.to_world(Place{0, 0})), 1.4, 1e-12);
  EXPECT_NEAR(fs.min_place_distance(10), 1.4, 1e-12);
  // The columns bend towards +y (down b1), around the centre.
  EXPECT_GT(fs.to_world(Place{1, 0}).y, 0.0);
  EXPECT_LT(fs.to_world(Place{5, 0}).x, fs.to_world(Place{0, 0}).x);
}

TEST(FormationShapes, WedgeGeometryAndStraightWedgeIsTheColumn) {
  // 180 degrees: a straight V is the column shape.
  for (int nc : {1, 4, 5, 10}) {
    const FormationSpace w(shaped(FormationShape::Wedge, nc, 8, 180.0, {0.6, 0.8}, {3, -2}));
    const FormationSpace c(shaped(FormationShape::Column, nc, 8, 0.0, {0.6, 0.8}, {3, -2}));
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < nc; ++j)
        EXPECT_NEAR(abs(w.to_world(Place{i, j}) - c.to_world(Place{i, j})), 0.0, 1e-12);
  }
  // 90 degrees, odd n_c: apex at o, arms at 45 degrees trailing down b1, rows d / sin 45 apart.
  const FormationSpace fs(shaped(FormationShape::Wedge, 5, 6, 90.0));
  const double h = 1.4 / std::sin(std::numbers::pi / 4);
  EXPECT_NEAR(abs(fs.to_world(Place{0, 2})), 0.0, 1e-12);
  EXPECT_NEAR(abs(fs.to_world(Place{3, 2}) - Vec2{0, 3 * h}), 0.0, 1e-12);
  const Vec2 arm = fs.to_world(Place{0, 4});  // two places out on the right arm
  EXPECT_NEAR(arm.x, 2 * 1.4 * std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(arm.y, 2 * 1.4 * std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(fs.to_world(Place{0, 0}).x, -arm.x, 1e-12);
  // Even n_c: the middle pair is d apart on a flat segment.
  const FormationSpace even(shaped(FormationShape::Wedge, 4, 6, 90.0));
  EXPECT_NEAR(abs(even.to_world(Place{2, 2}) - even.to_world(Place{2, 1})), 1.4, 1e-12);
  EXPECT_GE(even.min_place_distance(6), 1.4 * (1 - 1e-12));
  EXPECT_GE(fs.min_place_distance(6), 1.4 * (1 - 1e-12));
}

TEST(FormationShapes, SpacingCheckFindsPlacesCloserThanD) {
  // Arc: an independent pair check (every pair, not only neighbours) agrees.
  Rng rng(23);
  for (const FormationDef& def : random_shapes(rng, 60)) {
    const FormationSpace fs(def);
    double brute = INFINITY;
    for (long a = 0; a < static_cast<long>(def.rows) * def.columns; ++a)
      for (long b = 0; b < static_cast<long>(def.rows) * def.columns; ++b)
        if (a != b)
          brute = std::min(
              brute, abs(fs.to_world(fs.place_of_index(a)) - fs.to_world(fs.place_of_index(b))));
    EXPECT_EQ(fs.min_place_distance(def.rows), brute);
  }
  // The two places beside a wedge's apex are 2 d sin(alpha / 2) apart: d at 60 degrees, less
  // below; two columns have no apex (only the flat middle pair), so any angle is spaced.
  const FormationSpace narrow(shaped(FormationShape::Wedge, 3, 3, 50.0));
  EXPECT_NEAR(narrow.min_place_distance(3), 2 * 1.4 * std::sin(25 * std::numbers::pi / 180), 1e-12);
  EXPECT_NEAR(FormationSpace(shaped(FormationShape::Wedge, 7, 5, 60.0)).min_place_distance(5), 1.4,
              1e-12);
  EXPECT_NEAR(FormationSpace(shaped(FormationShape::Wedge, 2, 5, 20.0)).min_place_distance(5), 1.4,
              1e-12);
}

TEST(FormationShapes, ValidateNamesTheFieldAndRange) {
  const auto message = validation_message;
  EXPECT_NE(message(shaped(FormationShape::Arc, 10, 3, 6.9)).find("formation.arc_radius_m"),
            std::string::npos);
  // R = 7, n_c = 10: R_0 = d / 2, dtheta = pi: the arc closes after 2 rows.
  const std::string closes = message(shaped(FormationShape::Arc, 10, 3, 7.0));
  EXPECT_NE(closes.find("closes after 2 rows"), std::string::npos) << closes;
  EXPECT_EQ(message(shaped(FormationShape::Arc, 10, 2, 7.0)), "");
  EXPECT_NE(message(shaped(FormationShape::Wedge, 4, 3, 0.5)).find("formation.wedge_angle_deg"),
            std::string::npos);
  EXPECT_NE(message(shaped(FormationShape::Wedge, 4, 0, 90.0)).find("formation.rows"),
            std::string::npos);
  EXPECT_EQ(message(shaped(FormationShape::Column, 4, 0, 0.0)), "");
  EXPECT_EQ(parse_formation_shape("wedge"), FormationShape::Wedge);
  EXPECT_THROW(parse_formation_shape("ring"), std::invalid_argument);
}

// ---- Path shape (issue 13) -------------------------------------------------------------

namespace {
// A path definition as the loader builds it: o = P_0, b1 = P_1 - P_0.
FormationDef path_def(const std::vector<Vec2>& points, int nc, int rows, double d = 1.4) {
  FormationDef def;
  def.shape = FormationShape::Path;
  def.path = points;
  def.origin = points[0];
  def.column_dir = points[1] - points[0];
  def.spacing_m = d;
  def.columns = nc;
  def.rows = rows;
  return def;
}

// A random polyline without self-intersection: 2 to 5 segments of 2 d to 12 d, each turning by
// at most 45 degrees the same way (total turn < 180 degrees).
std::vector<Vec2> random_path(Rng& rng, double d) {
  double heading = rng.uniform(-std::numbers::pi, std::numbers::pi);
  const double sign = rng.below(2) == 0 ? 1.0 : -1.0;
  std::vector<Vec2> p{{rng.uniform(-50, 50), rng.uniform(-50, 50)}};
  const int segments = 1 + static_cast<int>(rng.below(4));
  for (int k = 0; k < segments; ++k) {
    const double len = rng.uniform(2.0, 12.0) * d;
    p.push_back(p.back() + len * Vec2{std::cos(heading), std::sin(heading)});
    heading += sign * rng.uniform(0.0, std::numbers::pi / 4);
  }
  return p;
}
}  // namespace

TEST(FormationPath, StraightPathIsTheColumn) {
  // A straight path along b1 (split into collinear segments) reproduces the column's places,
  // as the 180-degree wedge does; the default b1 = +y case included.
  for (const Vec2 b1 : {Vec2{0.0, 1.0}, Vec2{0.6, 0.8}, Vec2{-0.28, -0.96}})
    for (int nc : {1, 4, 5, 10}) {
      const Vec2 o{3, -2};
      const FormationSpace p(path_def({o, o + 4.0 * b1, o + 9.5 * b1, o + 30.0 * b1}, nc, 12));
      const FormationSpace c(shaped(FormationShape::Column, nc, 12, 0.0, b1, o));
      for (int i = 0; i < 30; ++i)  // also beyond the last waypoint (the last segment extended)
        for (int j = 0; j < nc; ++j)
          EXPECT_NEAR(abs(p.to_world(Place{i, j}) - c.to_world(Place{i, j})), 0.0, 1e-12)
              << "nc " << nc << " place " << i << ", " << j;
      EXPECT_NEAR(p.min_place_distance(12), 1.4, 1e-12);
    }
}

TEST(FormationPath, RowsFollowThePolylineAndTheLastSegmentExtends) {
  // An L: 7 m (5 rows) down +y, then towards -x. Row i is centred at arc length 1.4 i.
  const FormationSpace fs(path_def({{0, 0}, {0, 7}, {-20, 7}}, 1, 30));
  EXPECT_NEAR(abs(fs.to_world(Place{5, 0}) - Vec2{0, 7}), 0.0, 1e-12);  // the corner
  EXPECT_NEAR(abs(fs.to_world(Place{6, 0}) - Vec2{-1.4, 7}), 0.0, 1e-12);
  EXPECT_NEAR(abs(fs.to_world(Place{20, 0}) - Vec2{-21.0, 7}), 0.0, 1e-9);  // beyond P_2
  // n_c = 3 on the first segment: b2 = (u.y, -u.x) = +x, column 0 on the left (-x) as the
  // column shape's.
  const FormationSpace three(path_def({{0, 0}, {0, 7}, {-20, 7}}, 3, 4));
  EXPECT_NEAR(abs(three.to_world(Place{1, 0}) - Vec2{-1.4, 1.4}), 0.0, 1e-12);
  EXPECT_NEAR(abs(three.to_world(Place{1, 2}) - Vec2{1.4, 1.4}), 0.0, 1e-12);
  // Rigid in (o, b1): moving o and turning b1 by 90 degrees moves every place the same way.
  FormationDef moved = path_def({{0, 0}, {0, 7}, {-20, 7}}, 1, 30);
  moved.origin = {10, 10};
  moved.column_dir = {-1, 0};  // +y turned by +90 degrees (towards -x)
  const FormationSpace m(moved);
  EXPECT_NEAR(abs(m.to_world(Place{6, 0}) - Vec2{10 - 7, 10 - 1.4}), 0.0, 1e-9);
}

TEST(FormationPath, RoundTripOfEveryPlace) {
  Rng rng(19);
  for (int t = 0; t < 200; ++t) {
    const double d = rng.uniform(0.5, 3.0);
    const std::vector<Vec2> pts = random_path(rng, d);
    // Bent paths with one column (its places lie on the polyline), straight ones with many.
    const bool straight = t % 2 == 0;
    const int nc = straight ? 1 + static_cast<int>(rng.below(12)) : 1;
    std::vector<Vec2> line = pts;
    if (straight)  // the same segment lengths, all along the first segment's direction
      for (std::size_t k = 2; k < line.size(); ++k)
        line[k] = line[k - 1] + abs(pts[k] - pts[k - 1]) * normalize(pts[1] - pts[0]);
    const int rows = 1 + static_cast<int>(rng.below(30));
    const FormationSpace fs(path_def(line, nc, rows, d));
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < nc; ++j) {
        const Vec2 f = fs.to_formation(fs.to_world(Place{i, j}));
        ASSERT_NEAR(f.x, i, 1e-9) << "t " << t;
        ASSERT_NEAR(f.y, j, 1e-9) << "t " << t;
        ASSERT_EQ(fs.closest_place(fs.to_world(Place{i, j})), (Place{i, j}));
      }
    for (int k = 0; k < 20; ++k) {
      const double i = rng.uniform(0.0, rows - 1), j = rng.uniform(0.0, nc - 1);
      const Vec2 f = fs.to_formation(fs.to_world(i, j));
      EXPECT_NEAR(f.x, i, 1e-9);
      EXPECT_NEAR(f.y, j, 1e-9);
    }
  }
}

TEST(FormationPath, ClosestPlaceIsTheBruteForceNearest) {
  Rng rng(23);
  for (int t = 0; t < 200; ++t) {
    const double d = rng.uniform(0.5, 3.0);
    const int nc = 1 + static_cast<int>(rng.below(12)), rows = 1 + static_cast<int>(rng.below(25));
    const FormationSpace fs(path_def(random_path(rng, d), nc, rows, d));
    const Vec2 mid = fs.to_world(0.5 * (rows - 1), 0.5 * (nc - 1));
    const double reach = 3.0 * (rows + nc) * d;
    for (int k = 0; k < 100; ++k) {
      const Vec2 p = mid + Vec2{rng.uniform(-reach, reach), rng.uniform(-reach, reach)};
      const Place c = fs.closest_place(p);
      ASSERT_TRUE(fs.is_valid(c));
      ASSERT_LT(c.i, rows);
      ASSERT_NEAR(abs(fs.to_world(c) - p), nearest_distance(fs, p, rows), 1e-12);
    }
  }
}

TEST(FormationPath, SpacingCheckSeesCorners) {
  // One column: rows i - 1 and i + 1 around a corner of turn theta are 2 d cos(theta / 2)
  // apart, >= d up to 120 degrees.
  auto turn = [](double deg, int nc) {
    const double a = deg * std::numbers::pi / 180.0;
    return FormationSpace(
        path_def({{0, 0}, {0, 7}, {7 * std::sin(a), 7 + 7 * std::cos(a)}}, nc, 12));
  };
  EXPECT_NEAR(turn(30.0, 1).min_place_distance(12), 1.4, 1e-12);
  EXPECT_NEAR(turn(150.0, 1).min_place_distance(12),
              2 * 1.4 * std::cos(75 * std::numbers::pi / 180), 1e-9);
  // Several columns: the segment's normal turns at the corner and the inner side closes up
  // (about d - (n_c - 1)/2 d sin theta): even a 10-degree corner inside the rows is rejected.
  EXPECT_LT(turn(10.0, 4).min_place_distance(12), 1.4 * (1 - 1e-9));
  // ... while a corner beyond the rows built does not matter.
  EXPECT_NEAR(turn(10.0, 4).min_place_distance(5), 1.4, 1e-12);
}

TEST(FormationPath, ValidateNamesTheField) {
  const auto message = validation_message;
  FormationDef one = path_def({{0, 0}, {0, 1}}, 4, 3);
  one.path.pop_back();
  EXPECT_NE(message(one).find("formation.path has 1 points"), std::string::npos) << message(one);
  const std::string zero = message(path_def({{0, 0}, {0, 5}, {0, 5}, {3, 5}}, 4, 3));
  EXPECT_NE(zero.find("formation.path: segment 1 from [0, 5] to [0, 5] has zero length"),
            std::string::npos)
      << zero;
  EXPECT_EQ(message(path_def({{0, 0}, {0, 5}}, 4, 3)), "");
  EXPECT_EQ(parse_formation_shape("path"), FormationShape::Path);
  EXPECT_STREQ(to_string(FormationShape::Path), "path");
}

// Rounded corners (formation.path_corner_radius_m): a 90-degree turn from +y to +x at (0, 20),
// rho = 10 m, n_c = 4, d = 1.4. Independently of the implementation: the corner's arc runs
// from A = (0, 10) to B = (10, 20) around c = (10, 10) (clockwise in x-y, so the columns with
// s > 0 are on the inside); rows on it are dphi = asin(d / (rho - 1.5 d)) apart.
TEST(FormationPathRounded, PlacesFollowTheLinesAndTheCornerArc) {
  const double d = 1.4, rho = 10.0, h = 1.5 * d, pi = std::numbers::pi;
  FormationDef def = path_def({{0, 0}, {0, 20}, {20, 20}}, 4, 30);
  def.path_corner_radius_m = rho;
  const FormationSpace fs(def);
  const double dphi = std::asin(d / (rho - h));
  const double row_a = 10.0 / d;                               // row coordinate of A
  const double row_b = row_a + (rho * pi / 2) / (rho * dphi);  // of B
  int on_arc = 0;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 4; ++j) {
      const double s = j - 1.5;
      const Vec2 p = fs.to_world(Place{i, j});
      if (i <= row_a) {  // first segment: the column's places
        EXPECT_NEAR(p.x, s * d, 1e-12);
        EXPECT_NEAR(p.y, i * d, 1e-12);
      } else if (i < row_b) {  // on the arc: radius rho - s d around c, angle (i - row_a) dphi
        ++on_arc;
        const Vec2 q = p - Vec2{10, 10};
        EXPECT_NEAR(abs(q), rho - s * d, 1e-9) << i << " " << j;
        const double angle = std::atan2(q.y, -q.x);  // 0 at A, pi / 2 at B
        EXPECT_NEAR(angle, (i - row_a) * dphi, 1e-9) << i << " " << j;
      } else {  // second segment, along +x from B, b2 = (0, -1)
        EXPECT_NEAR(p.x, 10.0 + (i - row_b) * d, 1e-9);
        EXPECT_NEAR(p.y, 20.0 - s * d, 1e-12);
      }
    }
  EXPECT_EQ(on_arc, 4 * (static_cast<int>(row_b) - static_cast<int>(row_a)));
  EXPECT_GE(on_arc, 4 * 7);
  // Neighbours on the arc: chords 2 r sin(dphi / 2) of the inner column (r = rho - h, d /
  // cos(dphi / 2)) and the outer one (r = rho + h); every two places at least d apart, also
  // across the line-arc junctions (sharp: far closer).
  EXPECT_NEAR(abs(fs.to_world(Place{10, 3}) - fs.to_world(Place{11, 3})), d / std::cos(dphi / 2),
              1e-12);
  EXPECT_NEAR(abs(fs.to_world(Place{10, 0}) - fs.to_world(Place{11, 0})),
              2 * (rho + h) * std::sin(dphi / 2), 1e-12);
  EXPECT_GE(fs.min_place_distance(30), d * (1 - 1e-12));
  EXPECT_LT(FormationSpace(path_def({{0, 0}, {0, 20}, {20, 20}}, 4, 30)).min_place_distance(30),
            0.5 * d);
}

TEST(FormationPathRounded, InverseRoundTripsAndStraightPathsStayColumns) {
  Rng rng(20261221);
  for (const int nc : {1, 4, 10}) {
    // Three corners turning both ways; rho = 2 n_c d keeps |s| d < rho.
    const double d = 1.4, rho = 2.0 * nc * d;
    FormationDef def = path_def({{0, 0}, {0, 40}, {40, 70}, {40, 130}, {0, 170}}, nc, 120);
    def.path_corner_radius_m = rho;
    const FormationSpace fs(def);
    for (int k = 0; k < 2000; ++k) {
      const double i = rng.uniform(0.0, 110.0), j = rng.uniform(0.0, nc - 1.0);
      const Vec2 f = fs.to_formation(fs.to_world(i, j));
      ASSERT_NEAR(f.x, i, 1e-9) << nc << " " << i << " " << j;
      ASSERT_NEAR(f.y, j, 1e-9) << nc << " " << i << " " << j;
    }
    EXPECT_GE(fs.min_place_distance(60), d * (1 - 1e-12)) << nc;
    // Moved rigidly with (o, b1), as a [motion] moves it: the places turn and shift with it.
    FormationDef moved = def;
    moved.origin = {5, -3};
    moved.column_dir = {std::sin(0.5), std::cos(0.5)};
    const FormationSpace ms(moved);
    for (int i = 0; i < 110; i += 7)
      for (int j = 0; j < nc; ++j) {
        const Vec2 a = fs.to_world(Place{i, j}), b = ms.to_world(Place{i, j});
        const Vec2 r{a.x * std::cos(0.5) + a.y * std::sin(0.5),
                     -a.x * std::sin(0.5) + a.y * std::cos(0.5)};
        EXPECT_NEAR(b.x, 5 + r.x, 1e-9);
        EXPECT_NEAR(b.y, -3 + r.y, 1e-9);
      }
  }
  // No turn (a straight path, also with a collinear waypoint): rho changes nothing.
  FormationDef straight = path_def({{0, 0}, {0, 7}, {0, 30}}, 4, 20);
  const FormationSpace sharp(straight);
  straight.path_corner_radius_m = 20.0;
  const FormationSpace round(straight);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(round.to_world(Place{i, j}).x, sharp.to_world(Place{i, j}).x, 1e-12);
      EXPECT_NEAR(round.to_world(Place{i, j}).y, sharp.to_world(Place{i, j}).y, 1e-12);
    }
}

TEST(FormationPathRounded, ValidateNamesTheField) {
  const auto message = validation_message;
  FormationDef def = path_def({{0, 0}, {0, 10}, {10, 20}}, 4, 12);
  def.path_corner_radius_m = 3.4;  // below (n_c + 1) d / 2 = 3.5
  EXPECT_NE(message(def).find("formation.path_corner_radius_m"), std::string::npos) << message(def);
  def.path_corner_radius_m = 25.0;  // tangent 25 tan(22.5 deg) = 10.36 m > 10 m
  EXPECT_NE(message(def).find("the rounded corners need 10.3553 m of segment 0"), std::string::npos)
      << message(def);
  def.path_corner_radius_m = 24.0;  // 9.94 m: fits
  EXPECT_EQ(message(def), "");
  FormationDef column;
  column.path_corner_radius_m = 5.0;
  EXPECT_NE(message(column).find("only allowed with shape path"), std::string::npos);
}

TEST(FormationShapes, LocateIsToFormationAndClosestPlaceBitForBit) {
  // locate() computes the column's coordinates once: its answer must be the two calls' bits,
  // for every shape, inside and far outside the formation, and for NaN input.
  Rng rng(29);
  std::vector<FormationDef> defs = random_shapes(rng, 40);
  for (int t = 0; t < 20; ++t) {
    const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
    defs.push_back(shaped(FormationShape::Column, 1 + static_cast<int>(rng.below(12)), 1, 0.0,
                          {std::cos(a), std::sin(a)}, {rng.uniform(-50, 50), rng.uniform(-50, 50)},
                          rng.uniform(0.5, 3.0)));
  }
  FormationDef path;
  path.columns = 4;
  path.shape = FormationShape::Path;
  path.rows = 12;
  path.path = {{0, 0}, {0, 8}, {8, 16}};
  defs.push_back(path);
  long checked = 0;
  for (const FormationDef& def : defs) {
    const FormationSpace fs(def);
    const Vec2 mid = fs.to_world(0.5 * (def.rows - 1), 0.5 * (def.columns - 1));
    const double reach = 3.0 * (def.rows + def.columns) * def.spacing_m;
    for (int k = 0; k < 300; ++k) {
      const Vec2 p = k == 0 ? Vec2{NAN, 1.0}
                            : mid + Vec2{rng.uniform(-reach, reach), rng.uniform(-reach, reach)};
      Vec2 f;
      Place clos;
      fs.locate(p, f, clos);
      const Vec2 want_f = fs.to_formation(p);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(f.x), std::bit_cast<std::uint64_t>(want_f.x));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(f.y), std::bit_cast<std::uint64_t>(want_f.y));
      ASSERT_EQ(clos, fs.closest_place(p)) << to_string(def.shape);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 61 * 300);
}
