#include "swarmform/core/formation.hpp"

#include <cmath>
#include <stdexcept>

#include "swarmform/core/det_math.hpp"
#include "validate.hpp"

namespace swarmform {

void FormationDef::validate() const {
  using detail::require_range;
  require_range("formation.origin.x", origin.x, -1e9, 1e9, false);
  require_range("formation.origin.y", origin.y, -1e9, 1e9, false);
  require_range("formation.column_dir.x", column_dir.x, -1e9, 1e9, false);
  require_range("formation.column_dir.y", column_dir.y, -1e9, 1e9, false);
  if (abs(column_dir) < 1e-12)
    throw std::invalid_argument("formation.column_dir (b1) must be a non-zero vector");
  detail::require_positive("formation.spacing_m (d)", spacing_m);
  if (columns < 1 || columns > 1000000)
    detail::reject("formation.columns (n_c)", "integers [1, 1000000]", columns);
}

FormationSpace::FormationSpace(const FormationDef& def) : def_(def) {
  def_.validate();
  const Vec2 b1 = normalize(def_.column_dir);
  const Vec2 b2{b1.y, -b1.x};  // b1 rotated by 270 degrees (thesis section 2.1)
  f1_ = def_.spacing_m * b1;
  f2_ = def_.spacing_m * b2;
  t_ = def_.origin - (0.5 * (def_.columns - 1)) * f2_;
  Eigen::Matrix2d t;
  t << f1_.x, f2_.x, f1_.y, f2_.y;  // columns f1, f2: p_w - t = T (i, j)^T
  t_inverse_ = t.inverse();
}

Vec2 FormationSpace::to_formation(Vec2 p_w) const {
  const Vec2 q = p_w - t_;
  return {t_inverse_(0, 0) * q.x + t_inverse_(0, 1) * q.y,
          t_inverse_(1, 0) * q.x + t_inverse_(1, 1) * q.y};
}

Place FormationSpace::closest_place(Vec2 p_w) const {
  const Vec2 f = to_formation(p_w);
  // Rounding then clamping each coordinate gives the nearest valid place because the basis
  // is orthogonal with equal lengths: the distance separates into row and column terms.
  double i = det_round(f.x);
  double j = det_round(f.y);
  if (!(i >= 0.0)) i = 0.0;  // also maps NaN to 0
  if (!(j >= 0.0)) j = 0.0;
  if (j > def_.columns - 1) j = def_.columns - 1;
  if (i > 1e9) i = 1e9;
  return {static_cast<int>(i), static_cast<int>(j)};
}

}  // namespace swarmform
