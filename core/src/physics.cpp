#include "swarmform/core/physics.hpp"

#include <cmath>

#include "swarmform/core/det_math.hpp"
#include "validate.hpp"

namespace swarmform {

void PhysicsParams::validate() const {
  detail::require_range("physics.overlap_tolerance_m", overlap_tolerance_m, 0.0, 0.01, true);
  if (max_iterations < 1 || max_iterations > 1000)
    detail::reject("physics.max_iterations", "integers [1, 1000]", max_iterations);
}

Pose integrate_unicycle(Pose start, double v, double w, double dt) {
  const double h0 = start.heading;
  const double dh = w * dt;
  Pose end{start.position, h0 + dh};
  if (std::fabs(dh) < kChordTurn) {
    // Straight-line limit of the arc, with the first-order heading change:
    // the chord direction is h0 + dh/2 (exact to O(dh^3)).
    const SinCos m = det_sincos(h0 + 0.5 * dh);
    end.position.x += v * dt * m.cos;
    end.position.y += v * dt * m.sin;
  } else {
    const double rho = v / w;  // signed turning radius [m]
    const SinCos a = det_sincos(h0), b = det_sincos(h0 + dh);
    end.position.x += rho * (b.sin - a.sin);
    end.position.y -= rho * (b.cos - a.cos);
  }
  return end;
}

DirectedPose integrate_unicycle_directed(const DirectedPose& start, double v, double w, double dt) {
  const double h1 = end_heading(start.heading, w, dt);
  const SinCos d1 = det_sincos(h1);
  return integrate_unicycle_directed(start, v, w, dt, h1, {d1.cos, d1.sin});
}

OverlapStats resolve_overlaps(std::span<double> xs, std::span<double> ys,
                              std::span<const double> radii, std::span<const CandidatePair> pairs,
                              const PhysicsParams& params, std::span<const std::uint8_t> fixed,
                              std::vector<std::uint64_t>* touching) {
  OverlapStats stats;
  for (int sweep = 0; sweep < params.max_iterations; ++sweep) {
    double deepest = 0.0;
    for (const CandidatePair& p : pairs) {
      const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
      const double rsum = radii[i] + radii[j];
      double dx = xs[j] - xs[i], dy = ys[j] - ys[i];
      const double d2 = dx * dx + dy * dy;
      if (d2 >= rsum * rsum) continue;
      const double dist = std::sqrt(d2);
      const double overlap = rsum - dist;
      if (sweep == 0) ++stats.touching_pairs;
      if (sweep == 0 && overlap > stats.deepest_before_m) stats.deepest_before_m = overlap;
      if (overlap > deepest) deepest = overlap;
      if (overlap <= params.overlap_tolerance_m * 0.5) continue;
      double nx, ny;
      if (dist > 1e-12) {
        nx = dx / dist;
        ny = dy / dist;
      } else {  // coincident centres: split along x, lower id to -x
        nx = 1.0;
        ny = 0.0;
      }
      if (!fixed.empty() && (fixed[i] || fixed[j])) {  // a static obstacle is not pushed
        if (fixed[i] && fixed[j]) continue;
        const double full = fixed[i] ? overlap : -overlap;  // move j away, or i away
        if (fixed[i]) {
          xs[j] += full * nx;
          ys[j] += full * ny;
        } else {
          xs[i] += full * nx;
          ys[i] += full * ny;
        }
        continue;
      }
      const double push = 0.5 * overlap;  // equal masses share the correction
      xs[i] -= push * nx;
      ys[i] -= push * ny;
      xs[j] += push * nx;
      ys[j] += push * ny;
    }
    if (deepest <= params.overlap_tolerance_m) break;
  }
  // Final measurement after resolution (and the touching pairs, when asked for).
  if (touching != nullptr) touching->clear();
  for (const CandidatePair& p : pairs) {
    const auto i = static_cast<std::size_t>(p.i), j = static_cast<std::size_t>(p.j);
    const double rsum = radii[i] + radii[j];
    const double dx = xs[j] - xs[i], dy = ys[j] - ys[i];
    const double d2 = dx * dx + dy * dy;
    if (d2 < rsum * rsum) {
      const double overlap = rsum - std::sqrt(d2);
      if (overlap > stats.deepest_after_m) stats.deepest_after_m = overlap;
    }
    if (touching != nullptr && d2 < (rsum + kTouchMargin) * (rsum + kTouchMargin))
      touching->push_back((static_cast<std::uint64_t>(p.i) << 32) |
                          static_cast<std::uint32_t>(p.j));
  }
  return stats;
}

}  // namespace swarmform
