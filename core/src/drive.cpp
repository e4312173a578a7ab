#include "swarmform/core/drive.hpp"

#include <cmath>
#include <numbers>

#include "validate.hpp"

namespace swarmform {

void DriveParams::validate(double max_speed_mps) const {
  detail::require_range("drive.preferred_speed_mps (V)", preferred_speed_mps, 0.0, max_speed_mps,
                        true);
  detail::require_positive("drive.slowdown_distance_m (K)", slowdown_distance_m);
  detail::require_positive("drive.orientation_time_s (T)", orientation_time_s);
  detail::require_positive("drive.max_angular_speed_rps (omega_max)", max_angular_speed_rps);
}

Vec2 preferred_velocity(Vec2 position, Vec2 goal, const DriveParams& params) {
  const Vec2 to_goal = goal - position;
  const double dist = abs(to_goal);
  if (dist == 0.0) return {0.0, 0.0};
  const double scale = dist < params.slowdown_distance_m ? dist / params.slowdown_distance_m : 1.0;
  return (params.preferred_speed_mps * scale / dist) * to_goal;
}

double wrap_angle(double a) {
  constexpr double pi = std::numbers::pi;
  a = std::remainder(a, 2.0 * pi);  // in [-pi, pi]
  return a <= -pi ? a + 2.0 * pi : a;
}

DriveControls nonholonomic_controls(Vec2 v_holonomic, double heading_rad,
                                    const DriveParams& params) {
  const double speed = abs(v_holonomic);
  if (speed == 0.0) return {0.0, 0.0};
  const double theta = wrap_angle(std::atan2(v_holonomic.y, v_holonomic.x) - heading_rad);
  const double abs_theta = std::fabs(theta);
  const double sign = theta < 0.0 ? -1.0 : 1.0;
  if (abs_theta > params.max_angular_speed_rps * params.orientation_time_s) {
    // The heading error cannot be closed within T: turn in place at full rate (Eq. 2.11 text).
    return {0.0, sign * params.max_angular_speed_rps};
  }
  const double omega = theta / params.orientation_time_s;
  // theta sin(theta) / (2 (1 - cos theta)) -> 1 as theta -> 0; series 1 - theta^2/12 below 1e-6.
  double factor;
  if (abs_theta < 1e-6) {
    factor = 1.0 - theta * theta / 12.0;
  } else {
    // 1 - cos(theta) = 2 sin^2(theta / 2), without the cancellation near 0.
    const double s = std::sin(0.5 * theta);
    factor = theta * std::sin(theta) / (4.0 * s * s);
  }
  return {speed * factor, omega};
}

}  // namespace swarmform
