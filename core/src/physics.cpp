#include "swarmform/core/physics.hpp"

#include <algorithm>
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

namespace {

/// Earliest t in [0, 1] at which a disc moving from p along d first touches the disc at q
/// (centre distance R), or a value > 1 for none. Touching or overlapping at t = 0 blocks only
/// a move towards q (d . (p - q) < 0).
double first_contact(Vec2 p, Vec2 d, Vec2 q, double R) {
  const Vec2 w = p - q;
  const double a = dot(d, d), half_b = dot(d, w), c = dot(w, w) - R * R;
  if (half_b >= 0.0 || a == 0.0) return 2.0;  // not approaching
  if (c <= 0.0) return 0.0;                   // in contact already, moving in
  const double disc = half_b * half_b - a * c;
  if (disc < 0.0) return 2.0;  // the line passes by
  const double t = (-half_b - std::sqrt(disc)) / a;
  return t < 0.0 ? 0.0 : t;
}

}  // namespace

long sweep_and_slide(std::span<double> xs, std::span<double> ys, std::span<const double> radii,
                     std::span<const double> start_x, std::span<const double> start_y,
                     std::span<const CandidatePair> pairs, SweepScratch& s,
                     std::span<const std::uint8_t> fixed) {
  const std::size_t n = xs.size();
  // Both directions of every candidate pair, robot by robot (pairs keep their order).
  if (s.start.size() < n + 1) s.start.resize(n + 1);
  if (s.fill.size() < n) s.fill.resize(n);
  if (s.ids.size() < 2 * pairs.size()) s.ids.resize(2 * pairs.size());
  std::fill(s.start.begin(), s.start.begin() + static_cast<std::ptrdiff_t>(n + 1), 0);
  for (const CandidatePair& p : pairs) {
    ++s.start[static_cast<std::size_t>(p.i) + 1];
    ++s.start[static_cast<std::size_t>(p.j) + 1];
  }
  for (std::size_t r = 0; r < n; ++r) s.start[r + 1] += s.start[r];
  std::copy(s.start.begin(), s.start.begin() + static_cast<std::ptrdiff_t>(n), s.fill.begin());
  for (const CandidatePair& p : pairs) {
    s.ids[static_cast<std::size_t>(s.fill[static_cast<std::size_t>(p.i)]++)] = p.j;
    s.ids[static_cast<std::size_t>(s.fill[static_cast<std::size_t>(p.j)]++)] = p.i;
  }
  long hits = 0;
  for (std::size_t r = 0; r < n; ++r) {
    const Vec2 from{start_x[r], start_y[r]};
    const Vec2 to{xs[r], ys[r]};
    if (!fixed.empty() && fixed[r]) continue;
    const int b = s.start[r], e = s.start[r + 1];
    if (b == e || (to.x == from.x && to.y == from.y)) continue;  // nothing to meet, or no move
    // Partner j's position now: final if it moved already (lower id), else its start.
    const auto at = [&](std::size_t j) {
      return j < r ? Vec2{xs[j], ys[j]} : Vec2{start_x[j], start_y[j]};
    };
    // Earliest contact along a segment; ties by the order of the list (robot order).
    const auto sweep = [&](Vec2 p, Vec2 d, Vec2& normal) {
      double best = 2.0;
      for (int k = b; k < e; ++k) {
        const auto j = static_cast<std::size_t>(s.ids[static_cast<std::size_t>(k)]);
        const Vec2 q = at(j);
        const double t = first_contact(p, d, q, radii[r] + radii[j]);
        if (t < best) {
          best = t;
          normal = p + t * d - q;
        }
      }
      return best;
    };
    Vec2 d = to - from, normal{};
    const double t1 = sweep(from, d, normal);
    if (t1 > 1.0) continue;  // free: the planned end stands
    ++hits;
    Vec2 p = from + t1 * d;
    // The rest of the move projected on the contact's tangent (UE SlideAlongSurface).
    const double len = abs(normal);
    if (len > 0.0) {
      const Vec2 nrm = normal / len;
      const Vec2 rest = (1.0 - t1) * d;
      const Vec2 slide = rest - dot(rest, nrm) * nrm;
      if (slide.x != 0.0 || slide.y != 0.0) {
        Vec2 normal2{};
        const double t2 = sweep(p, slide, normal2);
        if (t2 <= 1.0) ++hits;
        p = p + std::min(t2, 1.0) * slide;
      }
    }
    xs[r] = p.x;
    ys[r] = p.y;
  }
  return hits;
}

}  // namespace swarmform
