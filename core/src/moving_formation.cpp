// The moving-formation schedule and its error summary (see moving_formation.hpp for the design note).
#include "swarmform/core/moving_formation.hpp"

#include <algorithm>
#include <numbers>
#include <string>

#include "swarmform/core/det_math.hpp"
#include "swarmform/core/reorganise.hpp"
#include "validate.hpp"

namespace swarmform {

double MovingFormationParams::path_time_s(Vec2 from) const {
  double t = 0.0;
  Vec2 at = from;
  for (std::size_t k = 0; k < waypoints.size(); ++k) {
    t += abs(waypoints[k] - at) / speeds_mps[k];
    at = waypoints[k];
  }
  return t;
}

double MovingFormationParams::duration(Vec2 from) const {
  return std::max(duration_s, path_time_s(from));
}

void MovingFormationParams::validate(double v_max) const {
  detail::require_range("motion.start_s", start_s, 0.0, 1e7, false);
  detail::require_range("motion.rotation_dps", rotation_dps, -90.0, 90.0, false);
  detail::require_range("motion.duration_s", duration_s, 0.0, 1e7, false);
  detail::require_range("motion.settle_threshold_m", settle_threshold_m, 0.0, 100.0, true);
  if (speeds_mps.size() != waypoints.size())
    throw std::invalid_argument("motion.speeds_mps: " + std::to_string(speeds_mps.size()) +
                                " speeds for " + std::to_string(waypoints.size()) +
                                " waypoints (allowed: one speed per waypoint)");
  for (const Vec2 w : waypoints)
    if (!std::isfinite(w.x) || !std::isfinite(w.y))
      throw std::invalid_argument("motion.waypoints: a waypoint is not finite");
  for (const double v : speeds_mps)
    detail::require_range("motion.speeds_mps (<= orca v_max)", v, 0.0, v_max, true);
  if (waypoints.empty() && rotation_dps != 0.0 && !(duration_s > 0.0))
    throw std::invalid_argument(
        "motion.duration_s = 0 with a rotation and no waypoints: allowed (0, 1e7] (a rotation "
        "alone needs a duration)");
}

void ReorganiseParams::validate() const {
  detail::require_range("reorganise.at_s", at_s, 0.0, 1e7, false);
  if (columns < 0 || columns > 1000)
    detail::reject("reorganise.columns", "0 (unchanged) or integers [1, 1000]", columns);
  if (spacing_m != 0.0) detail::require_range("reorganise.spacing_m", spacing_m, 0.0, 100.0, true);
  if (arc_radius_m != 0.0)
    detail::require_range("reorganise.arc_radius_m", arc_radius_m, 0.0, 1e9, true);
  if (wedge_angle_deg != 0.0)
    detail::require_range("reorganise.wedge_angle_deg", wedge_angle_deg, 1.0, 180.0, false);
  if (!path.empty() && (path.size() < 2 || path.size() > 1000))
    throw std::invalid_argument("reorganise.path has " + std::to_string(path.size()) +
                                " points (allowed: none, or 2 to 1000 waypoints [x, y])");
}

FormationDef reorganised_formation(const FormationDef& before, const ReorganiseParams& g,
                                   long robots) {
  FormationDef def = before;
  if (g.columns > 0) def.columns = g.columns;
  if (g.spacing_m > 0.0) def.spacing_m = g.spacing_m;
  if (g.shape) def.shape = *g.shape;
  // A parameter of another shape would be silently ignored: refused instead.
  const auto only_for = [&](bool given, const char* key, FormationShape needed) {
    if (given && def.shape != needed)
      throw std::invalid_argument(std::string("reorganise.") + key +
                                  " is only allowed when the "
                                  "shape after the change is \"" +
                                  to_string(needed) + "\" (it is \"" + to_string(def.shape) +
                                  "\")");
  };
  only_for(g.arc_radius_m > 0.0, "arc_radius_m", FormationShape::Arc);
  only_for(g.wedge_angle_deg > 0.0, "wedge_angle_deg", FormationShape::Wedge);
  only_for(!g.path.empty(), "path", FormationShape::Path);
  if (g.arc_radius_m > 0.0) def.arc_radius_m = g.arc_radius_m;
  if (g.wedge_angle_deg > 0.0) def.wedge_angle_deg = g.wedge_angle_deg;
  if (!g.path.empty()) {
    // As the scenario reader does for formation.path: o = P_0, b1 along the first segment.
    def.path = g.path;
    def.origin = g.path[0];
    def.column_dir = g.path[1] - g.path[0];
  }
  // Rounded corners belong to the formation's path: kept for a path (also a new one), gone
  // with any other shape.
  if (def.shape != FormationShape::Path) def.path_corner_radius_m = 0.0;
  // Fewer columns need more rows: a shape's closest_place() clamps to the rows it was built for.
  def.rows = reorganised_rows(before, def.shape, def.columns, robots);
  return def;
}

FormationDef formation_at(const FormationDef& start, const MovingFormationParams& m, double tau) {
  FormationDef f = start;
  const FormationPose pose = formation_pose_at(start, m, tau);
  f.origin = pose.origin;
  f.column_dir = pose.column_dir;
  return f;
}

FormationPose formation_pose_at(const FormationDef& start, const MovingFormationParams& m,
                                double tau) {
  FormationPose f{start.origin, start.column_dir};
  tau = std::clamp(tau, 0.0, m.duration(start.origin));
  // o(t): walk the polyline; the segment in progress is interpolated.
  double left = tau;
  Vec2 at = start.origin;
  for (std::size_t k = 0; k < m.waypoints.size(); ++k) {
    const Vec2 seg = m.waypoints[k] - at;
    const double len = abs(seg);
    const double need = len / m.speeds_mps[k];
    if (left < need) {
      at = at + (left * m.speeds_mps[k] / len) * seg;
      left = 0.0;
      break;
    }
    left -= need;
    at = m.waypoints[k];
  }
  f.origin = at;
  if (m.rotation_dps != 0.0) {
    const SinCos a = det_sincos(m.rotation_dps * (std::numbers::pi / 180.0) * tau);
    const Vec2 b = start.column_dir;
    f.column_dir = {a.cos * b.x - a.sin * b.y, a.sin * b.x + a.cos * b.y};
  }
  return f;
}

std::vector<double> motion_change_times(const FormationDef& start, const MovingFormationParams& m) {
  std::vector<double> out{0.0};
  double t = 0.0;
  Vec2 at = start.origin;
  for (std::size_t k = 0; k + 1 < m.waypoints.size(); ++k) {
    t += abs(m.waypoints[k] - at) / m.speeds_mps[k];
    at = m.waypoints[k];
    if (t > out.back()) out.push_back(t);
  }
  const double end = m.duration(start.origin);
  if (end > out.back()) out.push_back(end);
  return out;
}

MovingFormationSummary summarise_motion(const std::vector<FormationErrorSample>& series,
                                        double start_s, double end_s,
                                        const std::vector<double>& changes, double threshold_m,
                                        double spacing_m) {
  MovingFormationSummary s;
  if (!std::isfinite(start_s)) return s;
  s.start_s = start_s;
  s.end_s = end_s;
  // First sample time in [from, to) after which every sample in the interval is below the
  // threshold; NaN when the interval's last sample is not (or the interval has none).
  const auto settle_in = [&](double from, double to) {
    double since = MovingFormationSummary::kNaN;
    for (const FormationErrorSample& e : series) {
      if (e.time_s < from - 1e-9 || e.time_s >= to - 1e-9) continue;
      if (e.mean_m < threshold_m) {
        if (std::isnan(since)) since = e.time_s;
      } else {
        since = MovingFormationSummary::kNaN;
      }
    }
    return since - from;
  };
  s.settle_s = settle_in(start_s, end_s + 1e-6);
  s.worst_settle_s = 0.0;
  for (std::size_t k = 0; k < changes.size(); ++k) {
    const double from = start_s + changes[k];
    const double to =
        k + 1 < changes.size() ? start_s + changes[k + 1] : std::numeric_limits<double>::infinity();
    const double st = settle_in(from, to);
    s.worst_settle_s = std::isnan(st) ? st : std::max(s.worst_settle_s, st);
    if (std::isnan(s.worst_settle_s)) break;
  }
  double sum = 0.0, mx = 0.0, all_max = 0.0;
  long count = 0;
  for (const FormationErrorSample& e : series) {
    if (e.time_s < start_s - 1e-9 || e.time_s > end_s + 1e-9) continue;
    all_max = std::max(all_max, e.max_m);
    if (std::isnan(s.settle_s) || e.time_s < start_s + s.settle_s - 1e-9) continue;
    sum += e.mean_m;
    mx = std::max(mx, e.max_m);
    ++count;
  }
  s.moving_max_m = all_max;
  if (count > 0) {
    s.settled_mean_m = sum / static_cast<double>(count);
    s.settled_max_m = mx;
  }
  s.lost = std::isnan(s.settle_s) || !(s.settled_max_m <= 0.5 * spacing_m);
  return s;
}

}  // namespace swarmform
