#include "swarmform/core/formation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "swarmform/core/det_math.hpp"
#include "validate.hpp"

namespace swarmform {

FormationShape parse_formation_shape(const std::string& name) {
  if (name == "column") return FormationShape::Column;
  if (name == "arc") return FormationShape::Arc;
  if (name == "wedge") return FormationShape::Wedge;
  if (name == "path") return FormationShape::Path;
  throw std::invalid_argument("unknown formation shape '" + name +
                              "' (allowed column, arc, wedge, path)");
}

const char* to_string(FormationShape shape) {
  switch (shape) {
    case FormationShape::Column:
      return "column";
    case FormationShape::Arc:
      return "arc";
    case FormationShape::Wedge:
      return "wedge";
    case FormationShape::Path:
      return "path";
  }
  return "?";
}

namespace {
// asin(min(x, 1)) for x >= 0, as atan2(x, sqrt(1 - x^2)) through det_atan2.
double det_asin(double x) {
  x = std::min(1.0, x);
  return det_atan2(x, std::sqrt(std::max(0.0, 1.0 - x * x)));
}

// Angle between neighbouring rows of the arc: the chord of the inner column is exactly d.
// asin(x) = atan2(x, sqrt(1 - x^2)) through det_atan2: the same bits on every CPU (core
// README, "Deterministic atan2 / sincos"), as every transcendental of the shapes.
double arc_dtheta(const FormationDef& f) {
  const double inner = f.arc_radius_m - 0.5 * (f.columns - 1) * f.spacing_m;
  return 2.0 * det_asin(f.spacing_m / (2.0 * inner));
}

// Rounded path corners: the turn theta_k in (-pi, pi] at waypoint P_k and its tangent length
// rho tan(|theta_k| / 2); zero at the ends (k = 0 and m), which are no corners.
struct Corner {
  double theta = 0.0;
  double tangent_m = 0.0;
};
Corner path_corner(const FormationDef& f, std::size_t k) {
  if (k == 0 || k + 1 >= f.path.size()) return {};
  const Vec2 a = normalize(f.path[k] - f.path[k - 1]), b = normalize(f.path[k + 1] - f.path[k]);
  const double theta = det_atan2(det(a, b), dot(a, b));
  const SinCos half = det_sincos(0.5 * std::fabs(theta));
  return {theta, f.path_corner_radius_m * half.sin / half.cos};
}

// Angle between neighbouring rows on a rounded corner, dphi = asin(d / r) with r the inner
// column's radius: its chord is d / cos(dphi / 2) >= d, and a place on a straight piece b of a
// row before the arc and the next place on the arc are >= d apart as well. Their distance
// along the straight piece alone is (1 - b) d + r sin(b dphi) >= (1 - b) d + b r sin(dphi) = d
// (sin is concave on [0, pi]). The arc shape's 2 asin(d / (2 r)) makes the inner chord exactly
// d, but such a pair then comes up to 6e-5 d closer than d (measured: 1.39992 m for d = 1.4 m).
double corner_dphi(const FormationDef& f) {
  const double inner = f.path_corner_radius_m - 0.5 * (f.columns - 1) * f.spacing_m;
  return det_asin(f.spacing_m / inner);
}
}  // namespace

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
  if (path_corner_radius_m != 0.0 && shape != FormationShape::Path)
    throw std::invalid_argument("formation.path_corner_radius_m: only allowed with shape path");
  if (shape == FormationShape::Column) return;
  if (rows < 1 || rows > 1000000) detail::reject("formation.rows", "integers [1, 1000000]", rows);
  if (shape == FormationShape::Arc) {
    // The inner column (radius R - (n_c - 1) d / 2) needs a chord of d: radius >= d / 2.
    require_range("formation.arc_radius_m", arc_radius_m, 0.5 * columns * spacing_m, 1e9, false);
    const double dtheta = arc_dtheta(*this);
    const double max_rows = std::floor(2.0 * std::numbers::pi / dtheta);
    if (rows > max_rows) {
      std::ostringstream m;
      m.precision(17);
      m << "formation.arc_radius_m = " << arc_radius_m << ": the arc closes after " << max_rows
        << " rows of " << columns << " columns, but " << rows
        << " rows are needed (allowed: rows <= floor(2 pi / dtheta), "
           "dtheta = 2 asin(d / (2 (R - (n_c - 1) d / 2))))";
      throw std::invalid_argument(m.str());
    }
  }
  if (shape == FormationShape::Wedge)
    require_range("formation.wedge_angle_deg", wedge_angle_deg, 1.0, 180.0, false);
  if (shape == FormationShape::Path) {
    if (path.size() < 2 || path.size() > 1000) {
      std::ostringstream m;
      m << "formation.path has " << path.size()
        << " points (allowed: 2 to 1000 waypoints [x, y], one segment or more)";
      throw std::invalid_argument(m.str());
    }
    for (std::size_t k = 0; k < path.size(); ++k) {
      require_range("formation.path.x", path[k].x, -1e9, 1e9, false);
      require_range("formation.path.y", path[k].y, -1e9, 1e9, false);
      if (k > 0 && !(abs(path[k] - path[k - 1]) > 1e-9)) {
        std::ostringstream m;
        m.precision(10);
        m << "formation.path: segment " << k - 1 << " from [" << path[k - 1].x << ", "
          << path[k - 1].y << "] to [" << path[k].x << ", " << path[k].y
          << "] has zero length (allowed: consecutive points > 1e-9 m apart)";
        throw std::invalid_argument(m.str());
      }
    }
    if (path_corner_radius_m != 0.0) {
      require_range("formation.path_corner_radius_m", path_corner_radius_m,
                    0.5 * (columns + 1) * spacing_m, 1e9, false);
      Corner before = path_corner(*this, 0);
      for (std::size_t k = 0; k + 1 < path.size(); ++k) {
        const Corner after = path_corner(*this, k + 1);
        const double need = before.tangent_m + after.tangent_m;
        before = after;
        const double len = abs(path[k + 1] - path[k]);
        if (!(need <= len * (1.0 + 1e-12))) {
          std::ostringstream m;
          m.precision(6);
          m << "formation.path_corner_radius_m = " << path_corner_radius_m
            << ": the rounded corners need " << need << " m of segment " << k
            << " (rho tan(|theta| / 2) at each end"
            << "), which is " << len
            << " m long (allowed: the tangent lengths of a segment's corners fit on it)";
          throw std::invalid_argument(m.str());
        }
      }
    }
  }
}

FormationSpace::FormationSpace(const FormationDef& def) { assign(def); }

void FormationSpace::assign(const FormationDef& def) {
  def_ = def;  // the path's storage is reused when it is large enough
  def_.validate();
  seg_dir_.clear();
  seg_start_.clear();
  pieces_.clear();
  piece_row0_.clear();
  const Vec2 b1 = normalize(def_.column_dir);
  const Vec2 b2{b1.y, -b1.x};  // b1 rotated by 270 degrees (thesis section 2.1)
  f1_ = def_.spacing_m * b1;
  f2_ = def_.spacing_m * b2;
  t_ = def_.origin - (0.5 * (def_.columns - 1)) * f2_;
  Eigen::Matrix2d t;
  t << f1_.x, f2_.x, f1_.y, f2_.y;  // columns f1, f2: p_w - t = T (i, j)^T
  t_inverse_ = t.inverse();
  b1_ = b1;
  b2_ = b2;
  if (def_.shape == FormationShape::Arc) {
    centre_ = def_.origin - def_.arc_radius_m * b2;
    inner_radius_ = def_.arc_radius_m - 0.5 * (def_.columns - 1) * def_.spacing_m;
    dtheta_ = arc_dtheta(def_);
    const double used = (def_.rows - 1) * dtheta_;
    cut_ = -0.5 * (2.0 * std::numbers::pi - used);  // middle of the unused angle
  } else if (def_.shape == FormationShape::Wedge) {
    const double a = 0.5 * def_.wedge_angle_deg * std::numbers::pi / 180.0;
    const SinCos sc = det_sincos(a);
    sin_a_ = sc.sin;
    cos_a_ = sc.cos;
    row_step_ = def_.spacing_m / sin_a_;
    flat_ = def_.columns % 2 == 0 ? 0.5 : 0.0;
  } else if (def_.shape == FormationShape::Path) {
    // The polyline is rigid in (o, b1): move it so P_0 is o and its first segment runs along
    // b1 (a [motion] carries it this way). The loader sets o = P_0, b1 = P_1 - P_0: then the
    // points are used as given, bit for bit.
    const Vec2 p0 = def_.path[0];
    const Vec2 u0 = normalize(def_.path[1] - p0);
    if (!(p0 == def_.origin && u0 == b1)) {
      const double c = dot(u0, b1), sn = u0.x * b1.y - u0.y * b1.x;
      for (Vec2& p : def_.path) {
        const Vec2 q = p - p0;
        p = def_.origin + Vec2{c * q.x - sn * q.y, sn * q.x + c * q.y};
      }
      def_.path[0] = def_.origin;
    }
    double start = 0.0;
    for (std::size_t k = 0; k + 1 < def_.path.size(); ++k) {
      const Vec2 seg = def_.path[k + 1] - def_.path[k];
      seg_dir_.push_back(normalize(seg));
      seg_start_.push_back(start);
      start += abs(seg);
    }
    if (def_.path_corner_radius_m > 0.0) {
      // The centre line as pieces: segment k without the tangent lengths of its corners, then
      // the arc of corner k + 1 (none where the path goes straight on).
      const double rho = def_.path_corner_radius_m, d = def_.spacing_m;
      const double arc_rate = rho * corner_dphi(def_);
      const std::size_t m = seg_dir_.size();
      double row = 0.0;
      Corner before = path_corner(def_, 0);
      for (std::size_t k = 0; k < m; ++k) {
        const Corner after = path_corner(def_, k + 1);
        const Corner corners[2] = {before, after};  // at P_k and at P_k+1
        before = after;
        const Vec2 u = seg_dir_[k];
        PathPiece line;
        line.start = def_.path[k] + corners[0].tangent_m * u;
        line.dir = u;
        line.length =
            abs(def_.path[k + 1] - def_.path[k]) - corners[0].tangent_m - corners[1].tangent_m;
        line.row0 = row;
        line.rate = d;
        pieces_.push_back(line);
        row += line.length / d;
        if (k + 1 == m || corners[1].theta == 0.0) continue;
        PathPiece arc;
        arc.start = def_.path[k + 1] - corners[1].tangent_m * u;
        arc.dir = u;
        arc.turn = corners[1].theta > 0.0 ? 1.0 : -1.0;
        arc.centre = arc.start + (arc.turn * rho) * Vec2{-u.y, u.x};
        arc.length = rho * std::fabs(corners[1].theta);
        arc.row0 = row;
        arc.rate = arc_rate;
        pieces_.push_back(arc);
        row += arc.length / arc_rate;
      }
      for (const PathPiece& pc : pieces_) piece_row0_.push_back(pc.row0);
    }
  }
}

Vec2 FormationSpace::rounded_world(double i, double s) const {
  // The last piece starting strictly before row i (piece 0 for i <= 0; the first and the last
  // piece, both straight, extend beyond the ends).
  const auto it = std::lower_bound(piece_row0_.begin() + 1, piece_row0_.end(), i);
  const PathPiece& pc = pieces_[static_cast<std::size_t>(it - piece_row0_.begin()) - 1];
  const double along = (i - pc.row0) * pc.rate;
  Vec2 u = pc.dir, c = pc.start + along * pc.dir;
  if (pc.turn != 0.0) {
    const double rho = def_.path_corner_radius_m;
    const SinCos r = det_sincos(pc.turn * along / rho);
    u = {pc.dir.x * r.cos - pc.dir.y * r.sin, pc.dir.x * r.sin + pc.dir.y * r.cos};
    c = pc.centre - (pc.turn * rho) * Vec2{-u.y, u.x};
  }
  return c + (s * def_.spacing_m) * Vec2{u.y, -u.x};
}

Vec2 FormationSpace::rounded_formation(Vec2 p_w) const {
  // The nearest point of the centre line: of each line piece (the first extended backwards, the
  // last forwards) and of each arc where p's angle lies within it (else an end of the arc,
  // which the neighbouring line has); ties to the earlier piece.
  const double rho = def_.path_corner_radius_m, d = def_.spacing_m;
  double best_sq = INFINITY, row = 0.0, lateral = 0.0;
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    const PathPiece& pc = pieces_[k];
    if (pc.turn == 0.0) {
      const Vec2 q = p_w - pc.start;
      double t = dot(q, pc.dir);
      if (k > 0 && t < 0.0) t = 0.0;
      if (k + 1 < pieces_.size() && t > pc.length) t = pc.length;
      const Vec2 r = q - t * pc.dir;
      const double sq = dot(r, r);
      if (sq < best_sq) {
        best_sq = sq;
        row = pc.row0 + t / pc.rate;
        lateral = dot(q, Vec2{pc.dir.y, -pc.dir.x});
      }
      continue;
    }
    const Vec2 v = p_w - pc.centre;
    const double radius = abs(v);
    if (!(radius > 0.0)) continue;
    const Vec2 a0 = pc.start - pc.centre;  // radial direction at the start, length rho
    const double psi = det_atan2(pc.turn * det(a0, v), dot(a0, v));
    if (psi < 0.0 || psi * rho > pc.length) continue;
    const double sq = (radius - rho) * (radius - rho);
    if (sq < best_sq) {
      best_sq = sq;
      row = pc.row0 + psi * rho / pc.rate;
      lateral = pc.turn * (radius - rho);
    }
  }
  return {row, lateral / d + 0.5 * (def_.columns - 1)};
}

std::size_t FormationSpace::path_segment(double sigma) const {
  // The last segment whose start lies strictly before sigma (segment 0 for sigma <= 0): at a
  // waypoint the earlier segment holds it. O(log m).
  const auto it = std::lower_bound(seg_start_.begin() + 1, seg_start_.end(), sigma);
  return static_cast<std::size_t>(it - seg_start_.begin()) - 1;
}

Vec2 FormationSpace::wedge_profile(double s) const {
  // Even n_c: the two middle places (s = -+0.5) are d apart on a flat middle segment, the arms
  // start there; odd n_c: the apex is the middle place.
  const double d = def_.spacing_m;
  const double lift = flat_ * d * cos_a_ / sin_a_;
  const double u = std::fabs(s);
  if (u <= flat_) return {s * d, lift};
  const double sign = s < 0.0 ? -1.0 : 1.0;
  return {sign * (flat_ * d + (u - flat_) * d * sin_a_), lift + (u - flat_) * d * cos_a_};
}

Vec2 FormationSpace::shaped_world(double i, double j) const {
  const double s = j - 0.5 * (def_.columns - 1);
  if (def_.shape == FormationShape::Arc) {
    const double radius = inner_radius_ + j * def_.spacing_m;
    const double phi = i * dtheta_;
    const SinCos sc = det_sincos(phi);
    return centre_ + radius * (sc.cos * b2_ + sc.sin * b1_);
  }
  if (def_.shape == FormationShape::Path) {
    if (!pieces_.empty()) return rounded_world(i, s);
    const double sigma = i * def_.spacing_m;
    const std::size_t k = path_segment(sigma);
    const Vec2 u = seg_dir_[k];
    const Vec2 b2{u.y, -u.x};  // as the column's b2 from b1 = u
    return def_.path[k] + (sigma - seg_start_[k]) * u + (s * def_.spacing_m) * b2;
  }
  const Vec2 q = wedge_profile(s);
  return def_.origin + q.x * b2_ + (q.y + i * row_step_) * b1_;
}

Vec2 FormationSpace::to_formation(Vec2 p_w) const {
  if (def_.shape == FormationShape::Arc) {
    const Vec2 q = p_w - centre_;
    double phi = det_atan2(dot(q, b1_), dot(q, b2_));
    if (phi < cut_) phi += 2.0 * std::numbers::pi;
    return {phi / dtheta_, (abs(q) - inner_radius_) / def_.spacing_m};
  }
  if (def_.shape == FormationShape::Wedge) {
    const Vec2 q = p_w - def_.origin;
    const double x = dot(q, b2_), y = dot(q, b1_), d = def_.spacing_m;
    const double ax = std::fabs(x);
    const double u = ax <= flat_ * d ? ax / d : flat_ + (ax - flat_ * d) / (d * sin_a_);
    const double s = x < 0.0 ? -u : u;
    return {(y - wedge_profile(s).y) / row_step_, s + 0.5 * (def_.columns - 1)};
  }
  if (def_.shape == FormationShape::Path) {
    if (!pieces_.empty()) return rounded_formation(p_w);
    // Nearest point of the polyline (segment 0 extended backwards, the last one forwards).
    const std::size_t m = seg_dir_.size();
    double best_sq = INFINITY, sigma = 0.0, lateral = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const Vec2 q = p_w - def_.path[k];
      const double len = (k + 1 < m ? seg_start_[k + 1] : INFINITY) - seg_start_[k];
      double t = dot(q, seg_dir_[k]);
      if (k > 0 && t < 0.0) t = 0.0;
      if (t > len) t = len;
      const Vec2 r = q - t * seg_dir_[k];
      const double sq = dot(r, r);
      if (sq < best_sq) {
        best_sq = sq;
        sigma = seg_start_[k] + t;
        lateral = dot(q, Vec2{seg_dir_[k].y, -seg_dir_[k].x});
      }
    }
    return {sigma / def_.spacing_m, lateral / def_.spacing_m + 0.5 * (def_.columns - 1)};
  }
  return column_formation(p_w);
}

Place FormationSpace::closest_place(Vec2 p_w) const {
  if (!is_column()) {
    const double last_row = def_.rows - 1;
    auto clamp_row = [last_row](double i) {
      i = std::round(i);
      if (!(i >= 0.0)) i = 0.0;  // also maps NaN to 0
      return i > last_row ? last_row : i;
    };
    if (def_.shape == FormationShape::Arc) {
      // |p - c|^2 = r^2 + R_j^2 - 2 r R_j cos(dphi): every column's best row has the smallest
      // |dphi| (the branch cut lies in the middle of the unused angle, so the clamped rounding
      // is it), and with that row the best radius is the R_j nearest to r cos(dphi).
      const Vec2 f = to_formation(p_w);
      const double i = clamp_row(f.x);
      const Vec2 q = p_w - centre_;
      const double phi = det_atan2(dot(q, b1_), dot(q, b2_)) - i * dtheta_;
      double j = std::round((abs(q) * det_sincos(phi).cos - inner_radius_) / def_.spacing_m);
      if (!(j >= 0.0)) j = 0.0;
      if (j > def_.columns - 1) j = def_.columns - 1;
      return {static_cast<int>(i), static_cast<int>(j)};
    }
    if (def_.shape == FormationShape::Path) {
      Place best{0, 0};
      double best_sq = INFINITY;
      const long count = static_cast<long>(def_.rows) * def_.columns;
      for (long k = 0; k < count; ++k) {
        const Vec2 r = to_world(place_of_index(k)) - p_w;
        const double sq = dot(r, r);
        if (sq < best_sq) {
          best_sq = sq;
          best = place_of_index(k);
        }
      }
      return best;
    }
    // Wedge: column j's places are o + x_j b2 + (y_j + i h) b1, equally spaced along b1.
    const Vec2 q = p_w - def_.origin;
    const double x = dot(q, b2_), y = dot(q, b1_);
    Place best{0, 0};
    double best_sq = INFINITY;
    for (int j = 0; j < def_.columns; ++j) {
      const Vec2 pr = wedge_profile(j - 0.5 * (def_.columns - 1));
      const double i = clamp_row((y - pr.y) / row_step_);
      const double dx = x - pr.x, dy = y - pr.y - i * row_step_;
      const double sq = dx * dx + dy * dy;
      if (sq < best_sq) {
        best_sq = sq;
        best = {static_cast<int>(i), j};
      }
    }
    return best;
  }
  Place out;
  column_closest(column_formation(p_w), out);
  return out;
}

void FormationSpace::locate(Vec2 p_w, Vec2& f, Place& clos) const {
  if (!is_column()) {
    f = to_formation(p_w);
    clos = closest_place(p_w);
    return;
  }
  f = column_formation(p_w);
  column_closest(f, clos);
}

double FormationSpace::min_place_distance(int rows) const {
  double best = INFINITY;
  const long count = static_cast<long>(rows) * def_.columns;
  for (long a = 0; a < count; ++a) {
    const Vec2 pa = to_world(place_of_index(a));
    for (long b = a + 1; b < count; ++b)
      best = std::min(best, abs(to_world(place_of_index(b)) - pa));
  }
  return best;
}

}  // namespace swarmform
