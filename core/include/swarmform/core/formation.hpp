#pragma once
/// \file formation.hpp
/// Formation space of the thesis (section 2.1, Eq. 2.1).
///
/// World frame (as in Figure 2.1 of the thesis): x to the right, y DOWN, angles measured from +x
/// towards +y. A formation is (o, b1, d, n_c): o is the centre of the first row, b1 the unit
/// vector down the columns, d the place spacing, n_c the number of columns. The row direction
/// b2 is b1 rotated by 270 degrees, b2 = (b1.y, -b1.x); with the default b1 = (0, 1) (down),
/// b2 = (1, 0): column j grows to the right, as in Figure 2.1. The basis is f1 = d b1 (next
/// row), f2 = d b2 (next column); t = o - (n_c - 1)/2 f2, and
///     p_w = i f1 + j f2 + t,       (i, j) = T^-1 (p_w - t)   with T = [f1 f2].
/// Valid places are integer (i, j) with i >= 0 and 0 <= j <= n_c - 1. Place (i1, j1) is above
/// (i2, j2) when i1 < i2 and left of it when j1 < j2.
///
/// Note on data given in a y-up frame (e.g. the shared assignment oracle, whose rows go
/// towards -y with column 0 at -x): in our y-down convention that is a mirror image; mirror
/// x (px -> -px) and use b1 = (0, -1) to compare.
#include <Eigen/Core>
#include <Eigen/LU>
#include <string>

#include "swarmform/core/vec2.hpp"

namespace swarmform {

/// Integer formation coordinates: row i (0 = first row), column j (0 = leftmost).
struct Place {
  int i = 0;
  int j = 0;
  friend constexpr bool operator==(Place, Place) = default;
};

/// The tuple (o, b1, d, n_c) of Eq. 2.1; an immutable definition shared by all robots.
struct FormationDef {
  Vec2 origin{0.0, 0.0};      ///< o: centre of the first row [m]
  Vec2 column_dir{0.0, 1.0};  ///< b1: unit vector down the columns (normalised on use) [-]
  double spacing_m = 1.4;     ///< d: distance between neighbouring places [m], > 0
  int columns = 10;           ///< n_c: number of columns, >= 1

  /// Throws std::invalid_argument naming the field and its allowed range when out of range
  /// (d <= 0 or not finite, n_c < 1, b1 zero or not finite, o not finite).
  void validate() const;
};

/// Change of basis between world and formation coordinates (Eq. 2.1). Cheap to copy.
class FormationSpace {
 public:
  /// Builds the basis from a validated definition (calls def.validate()).
  explicit FormationSpace(const FormationDef& def);

  const FormationDef& def() const { return def_; }
  int columns() const { return def_.columns; }
  double spacing() const { return def_.spacing_m; }
  Vec2 f1() const { return f1_; }     ///< next-row basis vector d b1 [m]
  Vec2 f2() const { return f2_; }     ///< next-column basis vector d b2 [m]
  Vec2 offset() const { return t_; }  ///< t = o - (n_c-1)/2 f2 [m]

  /// World position of (possibly fractional) formation coordinates (i, j) [m].
  Vec2 to_world(double i, double j) const { return t_ + i * f1_ + j * f2_; }
  /// World position of a place [m].
  Vec2 to_world(Place p) const { return to_world(p.i, p.j); }
  /// Continuous formation coordinates (i, j) of a world point, as Vec2{i, j}.
  Vec2 to_formation(Vec2 p_w) const;
  /// Closest valid place p_f^clos: (i, j) rounded to nearest, then clamped to i >= 0 and
  /// 0 <= j <= n_c - 1. Since T is d times a rotation, this is the Euclidean-nearest valid place.
  Place closest_place(Vec2 p_w) const;
  /// True when p is a valid formation place (i >= 0, 0 <= j < n_c).
  bool is_valid(Place p) const { return p.i >= 0 && p.j >= 0 && p.j < def_.columns; }
  /// Row-major index k = i n_c + j of a place (valid places only).
  long index(Place p) const { return static_cast<long>(p.i) * def_.columns + p.j; }
  /// Place of row-major index k >= 0.
  Place place_of_index(long k) const {
    return {static_cast<int>(k / def_.columns), static_cast<int>(k % def_.columns)};
  }
  /// Middle column floor((n_c - 1) / 2), the dominance split of Eq. 2.5.
  int middle_column() const { return (def_.columns - 1) / 2; }

 private:
  FormationDef def_;
  Vec2 f1_, f2_, t_;
  Eigen::Matrix2d t_inverse_;  // T^-1, columns f1 and f2 inverted
};

/// "p is above q" in formation terms: p.i < q.i.
constexpr bool is_above(Place p, Place q) { return p.i < q.i; }
/// "p is left of q" in formation terms: p.j < q.j.
constexpr bool is_left_of(Place p, Place q) { return p.j < q.j; }

}  // namespace swarmform
