/// \file orca_kernel.hpp
/// ORCA for discs: one half-plane per neighbour, then a small linear program. Internal: the
/// algorithm of core/src/orca.cpp's public entry points, in a header so that the movement step
/// (core/src/simulation.cpp) inlines it into its per-robot loop; the same code, so the same
/// bits, in both places.
///
/// Design note
/// -----------
/// Problem. Thesis Eq. 2.12-2.13: v_cf = argmin |v - v_pref| over P ∩ (∩_j ORCA_{i|j}), P the
/// v_max disc. Everything here follows J. van den Berg, S. J. Guy, M. Lin, D. Manocha,
/// "Reciprocal n-body collision avoidance" (STAR 70, 2011), called [vdB] below, section by
/// section; where the paper leaves a choice open we take the one the RVO2 reference library
/// makes, so our velocities agree with its recorded outputs (tests/data/oracles, 2e-5 m/s).
///
/// 1. Half-plane per neighbour ([vdB] Sec. 4, Eq. 4-5). In relative terms p = p_B - p_A,
///    v = v_A - v_B, R = r_A + r_B. The velocity obstacle VO^tau is the cone from the origin
///    tangent to the disc D(p, R), truncated by the cut-off disc D(p/tau, R/tau). u is the
///    smallest change of v onto the boundary of VO^tau, n its outward normal, and A takes half:
///    ORCA_A|B = { v' : (v' - (v_A + u/2)) . n >= 0 }. The boundary piece nearest to v is found
///    from w = v - p/tau (cut-off centre to v): the arc is nearest when w points into the
///    angular sector that the arc subtends, i.e. angle(w, -p) < acos(R/|p|), which without
///    trigonometry is  w.p < 0  and  (w.p)^2 > R^2 |w|^2.  Otherwise the nearest piece is a leg,
///    the one on w's side of p. The same formulas serve v inside and outside the cone.
/// 2. Overlapping pairs (|p| <= R). The cone is undefined; [vdB] Sec. 5.2 (and RVO2) replace
///    tau by the time step Delta t, projecting v out of D(p/dt, R/dt): the relative velocity
///    that separates the pair within one step.
/// 3. 2-D LP ([vdB] Sec. 5.2; de Berg et al., "Computational Geometry", Sec. 4.4). Incremental:
///    keep the optimum of the first i-1 constraints; if it violates constraint i, the new
///    optimum lies on line i, found by clipping that line against the disc and lines 0..i-1
///    (a 1-D LP). We add constraints in the caller's order, without the paper's random
///    shuffle: expected O(k) becomes O(k^2) worst case, but results are reproducible and the
///    oracle notes that the result does not depend on the order beyond 3e-14 m/s. When v_pref
///    satisfies everything it is returned bit for bit; when it is only outside the disc the
///    start point is v_pref scaled to v_max.
/// 4. Infeasible set ([vdB] Sec. 5.3; not in the thesis, which assumes a non-empty set). Find
///    the velocity in the disc minimising the largest signed distance d by which it violates
///    any half-plane: a 3-D LP in (v, d). As in the paper, each time a constraint i is still
///    violated by more than the current d we solve the 2-D problem restricted to "line i's
///    violation is the largest": the bisectors between line i and each earlier line j become
///    half-planes, and we optimise in the direction of line i's inward normal.
///
/// 5. The engine's velocity set (OrcaParams::velocity_set = Engine; houskan/swarm
///    `PrecomputePAHV`, `CalculateAllowedVelocities`, `GetOptimalHolonomicVelocity`). P is a
///    nonagon inscribed in the v_max circle, vertices at heading + 20 + 40 k degrees, turned
///    with the heading. Its nine edges go first in the line list and are hard: the 2-D LP meets
///    them before any half-plane (the disc stays, redundant, as the 1-D LP's first clip), and
///    the fallback keeps them as they are and forms bisectors only between half-planes, as
///    RVO2's linearProgram3 does with obstacle lines. The engine clips the polygon by the
///    half-planes one by one and returns the point of the clipped polygon nearest v_pref (zero
///    when it becomes empty): the same optimum over the same set.
///
/// Choices where the paper is vague (all as in RVO2, checked against its outputs):
///  - A point exactly on a line counts as satisfying it (violation test is "> 0").
///  - Ties on the leg choice (w exactly along p) go to the right leg.
///  - Two lines are parallel when |det(d_i, d_j)| <= 1e-5 (unit directions, so this is the sine
///    of the angle). RVO2 uses this value in float; we keep it in double so that near-parallel
///    pairs are classified the same way as in the reference.
///  - In the fallback, a same-direction parallel earlier line is skipped (its violation differs
///    from line i's by a constant), an opposite one yields the mid line, and if the projected
///    LP fails through rounding the previous result is kept.
///
/// Precision and cost. Double throughout; no allocation once scratch is reserved; one sqrt
/// and one division per neighbour plus a few per active constraint; no exceptions, virtual
/// calls or std::function on this path. With SSE2 (every x86-64 build) the half-planes of two
/// neighbours are computed together, one per lane, when both pairs are apart (arc or leg, each
/// lane computing both and selecting); each lane does exactly the scalar IEEE operations in the
/// same order, so the lines are bit for bit those of half_plane(), and other targets use that
/// alone.
/// Likewise the 1-D LP takes two earlier lines per step; its bounds are a min and a max over the
/// same candidates (hence the same values; only a tie between +0 and -0 could pick the other
/// zero), and emptiness is tested once at the end (the bounds only ever tighten), so it returns
/// what the line-by-line loop returns, without a data-dependent branch per line.
/// The movement step asks preferred_is_certainly_allowed() first: most robots keep v_pref, and
/// a multiply-only test with a margin proves it for most of them, so that the half-planes and
/// the LP, which would return v_pref bit for bit, are skipped. The public entry points always
/// build the half-planes (they promise them in scratch.lines).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "swarmform/core/orca.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace swarmform::orca_detail {

/// |det| of two unit directions below which they are treated as parallel (sine of the angle).
constexpr double kParallelSine = 1e-5;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Signed distance by which `v` lies on the forbidden (right) side of `line`; <= 0 is allowed.
constexpr double violation(const OrcaLine& line, Vec2 v) {
  return det(line.direction, line.point - v);
}

/// `a` rotated counter-clockwise by the angle whose cosine and sine are c and s.
constexpr Vec2 rotate(Vec2 a, double c, double s) { return {a.x * c - a.y * s, a.x * s + a.y * c}; }

/// A boundary line through the relative-velocity plane and the correction onto it.
struct Projection {
  Vec2 direction;  // boundary direction (allowed side to the left), unit
  Vec2 u;          // smallest change of the relative velocity onto the boundary [m/s]
};

/// Projection onto the circle of `radius` of a relative velocity at `w` from the circle's
/// centre, w != 0. The outward normal is w/|w|; the boundary runs clockwise of it, so the
/// outside of the disc (the allowed side) is on its left.
inline Projection onto_circle(Vec2 w, double w_len, double radius) {
  const double inv_len = 1.0 / w_len;
  const Vec2 normal{w.x * inv_len, w.y * inv_len};
  return {{normal.y, -normal.x}, (radius - w_len) * normal};
}

/// ORCA half-plane of agent A against one neighbour ([vdB] Sec. 4; design note items 1-2).
/// p = p_B - p_A, v = v_A - v_B, R = r_A + r_B; `own_velocity` is v_A.
inline OrcaLine half_plane(Vec2 p, Vec2 v, double R, Vec2 own_velocity, double inv_tau,
                           double time_step) {
  const double dist_sq = abs_sq(p);
  const double R_sq = R * R;
  Projection pr;
  if (dist_sq > R_sq) [[likely]] {
    const Vec2 w = v - inv_tau * p;  // from the cut-off centre p/tau to v
    const double w_sq = abs_sq(w);
    const double w_dot_p = dot(w, p);
    if (w_dot_p < 0.0 && w_dot_p * w_dot_p > R_sq * w_sq) {
      // Nearest boundary point is on the cut-off arc (the test implies w != 0).
      pr = onto_circle(w, std::sqrt(w_sq), R * inv_tau);
    } else {
      // Nearest boundary point is on a leg. The legs are p rotated by +-beta, where
      // sin(beta) = R/|p| and cos(beta) = leg/|p|; dividing by |p|^2 makes them unit.
      const double leg = std::sqrt(dist_sq - R_sq);
      const double inv_dist_sq = 1.0 / dist_sq;
      Vec2 dir;
      if (det(p, w) > 0.0) {
        dir = inv_dist_sq * rotate(p, leg, R);  // left leg, pointing away from the apex
      } else {
        dir = -inv_dist_sq * rotate(p, leg, -R);  // right leg, reversed: "outside" is left
      }
      // The leg passes through the origin (the cone apex): project v onto it.
      pr = {dir, dot(v, dir) * dir - v};
    }
  } else {
    // Already overlapping: leave D(p/dt, R/dt) within one step. Degenerate inputs get a
    // finite answer instead of NaN: if v sits exactly at the disc centre, push straight away
    // from the neighbour, or along -x if the two centres coincide.
    const double inv_dt = 1.0 / time_step;
    const Vec2 w = v - inv_dt * p;
    const double w_len = abs(w);
    if (w_len > 0.0) {
      pr = onto_circle(w, w_len, R * inv_dt);
    } else {
      const double p_len = std::sqrt(dist_sq);
      const Vec2 away = p_len > 0.0 ? -(p / p_len) : Vec2{-1.0, 0.0};
      pr = {{away.y, -away.x}, R * inv_dt * away};
    }
  }
  return {own_velocity + 0.5 * pr.u, pr.direction};
}

#if defined(__SSE2__)
/// What decides half_plane()'s case for two apart pairs, one per SSE2 lane, with its IEEE
/// operations in its order: w = v - p/tau, |w|^2, w.p, and the arc test (w.p < 0 and
/// (w.p)^2 > R^2 |w|^2; all-ones where the nearest boundary piece is the cut-off arc). Shared by
/// half_planes_pair() and the certificate, so that both classify every pair alike.
struct PairGeometry {
  __m128d wx, wy, w_sq, w_dot_p, arc;
};
inline PairGeometry pair_geometry(__m128d px, __m128d py, __m128d vx, __m128d vy, __m128d R_sq,
                                  __m128d inv_tau) {
  PairGeometry g;
  g.wx = _mm_sub_pd(vx, _mm_mul_pd(inv_tau, px));
  g.wy = _mm_sub_pd(vy, _mm_mul_pd(inv_tau, py));
  g.w_sq = _mm_add_pd(_mm_mul_pd(g.wx, g.wx), _mm_mul_pd(g.wy, g.wy));
  g.w_dot_p = _mm_add_pd(_mm_mul_pd(g.wx, px), _mm_mul_pd(g.wy, py));
  g.arc = _mm_and_pd(_mm_cmplt_pd(g.w_dot_p, _mm_setzero_pd()),
                     _mm_cmpgt_pd(_mm_mul_pd(g.w_dot_p, g.w_dot_p), _mm_mul_pd(R_sq, g.w_sq)));
  return g;
}

/// Half-planes of two neighbours at once, one per SSE2 lane, when both pairs are apart (the
/// overlapping case is rare and stays scalar). Each lane computes both of half_plane()'s
/// apart-case answers, the cut-off arc and the leg on w's side, with exactly its IEEE
/// operations in the same order, and keeps the one half_plane() would take: the lines are bit
/// for bit the scalar ones (tests/core/orca_test.cpp, "PairedLanesEqualTheScalarPath"). One
/// sqrt and one division serve both cases (their operands are selected first). Two arcs, the
/// common case, take an arc-only branch. Mixed lanes, a leg next to an arc, used to send both
/// neighbours to the scalar path: 8-16 % of all pairs in the formation scenarios. Returns false
/// (nothing written) when either pair overlaps.
inline bool half_planes_pair(const OrcaNeighbour& a, const OrcaNeighbour& b, Vec2 position,
                             Vec2 velocity, double radius_m, double inv_tau, OrcaLine* out) {
  const __m128d px = _mm_sub_pd(_mm_set_pd(b.position.x, a.position.x), _mm_set1_pd(position.x));
  const __m128d py = _mm_sub_pd(_mm_set_pd(b.position.y, a.position.y), _mm_set1_pd(position.y));
  const __m128d vx = _mm_sub_pd(_mm_set1_pd(velocity.x), _mm_set_pd(b.velocity.x, a.velocity.x));
  const __m128d vy = _mm_sub_pd(_mm_set1_pd(velocity.y), _mm_set_pd(b.velocity.y, a.velocity.y));
  const __m128d R = _mm_add_pd(_mm_set1_pd(radius_m), _mm_set_pd(b.radius_m, a.radius_m));
  const __m128d dist_sq = _mm_add_pd(_mm_mul_pd(px, px), _mm_mul_pd(py, py));
  const __m128d R_sq = _mm_mul_pd(R, R);
  if (_mm_movemask_pd(_mm_cmpgt_pd(dist_sq, R_sq)) != 3) return false;
  const __m128d it = _mm_set1_pd(inv_tau);
  const auto [wx, wy, w_sq, w_dot_p, arc] = pair_geometry(px, py, vx, vy, R_sq, it);
  const __m128d half = _mm_set1_pd(0.5);
  const __m128d sign = _mm_set1_pd(-0.0);
  // Lane 0 -> out[0], lane 1 -> out[1]; OrcaLine is {point.x, point.y, direction.x, direction.y}.
  double* o = &out[0].point.x;
  const auto store = [&](__m128d ux, __m128d uy, __m128d dx, __m128d dy) {
    // own_velocity + 0.5 u.
    const __m128d ptx = _mm_add_pd(_mm_set1_pd(velocity.x), _mm_mul_pd(half, ux));
    const __m128d pty = _mm_add_pd(_mm_set1_pd(velocity.y), _mm_mul_pd(half, uy));
    _mm_storeu_pd(o + 0, _mm_unpacklo_pd(ptx, pty));
    _mm_storeu_pd(o + 2, _mm_unpacklo_pd(dx, dy));
    _mm_storeu_pd(o + 4, _mm_unpackhi_pd(ptx, pty));
    _mm_storeu_pd(o + 6, _mm_unpackhi_pd(dx, dy));
  };
  if (_mm_movemask_pd(arc) == 3) {
    // Both on the cut-off arc, the common case (about 85 % of pairs): the arc alone, computing
    // both answers here cost more than the mixed pairs' scalar fallback saved.
    const __m128d w_len = _mm_sqrt_pd(w_sq);
    const __m128d inv_len = _mm_div_pd(_mm_set1_pd(1.0), w_len);
    const __m128d nx = _mm_mul_pd(wx, inv_len);
    const __m128d ny = _mm_mul_pd(wy, inv_len);
    const __m128d k = _mm_sub_pd(_mm_mul_pd(R, it), w_len);
    store(_mm_mul_pd(k, nx), _mm_mul_pd(k, ny), ny, _mm_xor_pd(nx, sign));
    return true;
  }
  const auto select = [](__m128d mask, __m128d if_set, __m128d if_clear) {
    return _mm_or_pd(_mm_and_pd(mask, if_set), _mm_andnot_pd(mask, if_clear));
  };
  // arc: w_len = sqrt(w_sq), inv_len = 1 / w_len;  leg: leg = sqrt(dist_sq - R_sq),
  // inv_dist_sq = 1 / dist_sq.
  const __m128d root = _mm_sqrt_pd(select(arc, w_sq, _mm_sub_pd(dist_sq, R_sq)));
  const __m128d inv = _mm_div_pd(_mm_set1_pd(1.0), select(arc, root, dist_sq));
  // Arc (onto_circle(w, w_len, R * inv_tau)): normal n = w / |w|, direction (n.y, -n.x),
  // u = (R inv_tau - w_len) n.
  const __m128d nx = _mm_mul_pd(wx, inv);
  const __m128d ny = _mm_mul_pd(wy, inv);
  const __m128d k = _mm_sub_pd(_mm_mul_pd(R, it), root);
  const __m128d arc_ux = _mm_mul_pd(k, nx), arc_uy = _mm_mul_pd(k, ny);
  const __m128d arc_dx = ny, arc_dy = _mm_xor_pd(nx, sign);
  // Leg: left (det(p, w) > 0) inv (p.x leg - p.y R, p.x R + p.y leg); right, as
  // -inv rotate(p, leg, -R) evaluates: -(inv (p.x leg + p.y R)), -(inv (p.y leg - p.x R)).
  const __m128d xl = _mm_mul_pd(px, root), yl = _mm_mul_pd(py, root);
  const __m128d xr = _mm_mul_pd(px, R), yr = _mm_mul_pd(py, R);
  const __m128d left =
      _mm_cmpgt_pd(_mm_sub_pd(_mm_mul_pd(px, wy), _mm_mul_pd(py, wx)), _mm_setzero_pd());
  const __m128d leg_dx = select(left, _mm_mul_pd(inv, _mm_sub_pd(xl, yr)),
                                _mm_xor_pd(_mm_mul_pd(inv, _mm_add_pd(xl, yr)), sign));
  const __m128d leg_dy = select(left, _mm_mul_pd(inv, _mm_add_pd(xr, yl)),
                                _mm_xor_pd(_mm_mul_pd(inv, _mm_sub_pd(yl, xr)), sign));
  // Projection of v onto the leg through the apex: u = (v . dir) dir - v.
  const __m128d v_dot = _mm_add_pd(_mm_mul_pd(vx, leg_dx), _mm_mul_pd(vy, leg_dy));
  const __m128d leg_ux = _mm_sub_pd(_mm_mul_pd(v_dot, leg_dx), vx);
  const __m128d leg_uy = _mm_sub_pd(_mm_mul_pd(v_dot, leg_dy), vy);
  const __m128d ux = select(arc, arc_ux, leg_ux), uy = select(arc, arc_uy, leg_uy);
  store(ux, uy, select(arc, arc_dx, leg_dx), select(arc, arc_dy, leg_dy));
  return true;
}
#endif

/// 1-D LP on line `lines[k]`: the point on it inside the disc |x| <= radius and on the allowed
/// side of lines[0..k). With `along_direction`, the extreme point furthest along the unit
/// vector `target`; otherwise the point nearest to `target`. Returns false when empty.
inline bool solve_on_line(const OrcaLine* lines, std::size_t k, double radius, Vec2 target,
                          bool along_direction, Vec2& result) {
  const OrcaLine& line = lines[k];
  // |point + t dir|^2 <= radius^2  <=>  t^2 + 2 t (point.dir) + |point|^2 - radius^2 <= 0.
  const double b = dot(line.point, line.direction);
  const double disc = b * b + radius * radius - abs_sq(line.point);
  if (disc < 0.0) return false;  // the line misses the speed disc entirely
  const double root = std::sqrt(disc);
  double t_lo = -b - root;
  double t_hi = -b + root;

  std::size_t j = 0;
#if defined(__SSE2__)
  // Two earlier lines per step, one per lane, with the same per-line arithmetic as the scalar
  // loop below. The bounds are a min and a max over the same set of candidates whatever the
  // grouping, and they only ever tighten, so checking emptiness once at the end gives the
  // scalar loop's answer (a line parallel and wholly forbidden is remembered in `bad`).
  if (k >= 2) {
    const __m128d ldx = _mm_set1_pd(line.direction.x);
    const __m128d ldy = _mm_set1_pd(line.direction.y);
    const __m128d lpx = _mm_set1_pd(line.point.x);
    const __m128d lpy = _mm_set1_pd(line.point.y);
    const __m128d zero = _mm_setzero_pd();
    const __m128d inf = _mm_set1_pd(kInf);
    const __m128d abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
    const __m128d parallel_sine = _mm_set1_pd(kParallelSine);
    __m128d hi = _mm_set1_pd(t_hi);
    __m128d lo = _mm_set1_pd(t_lo);
    __m128d bad = zero;
    for (; j + 2 <= k; j += 2) {
      const __m128d p0 = _mm_loadu_pd(&lines[j].point.x);
      const __m128d d0 = _mm_loadu_pd(&lines[j].direction.x);
      const __m128d p1 = _mm_loadu_pd(&lines[j + 1].point.x);
      const __m128d d1 = _mm_loadu_pd(&lines[j + 1].direction.x);
      const __m128d djx = _mm_unpacklo_pd(d0, d1);
      const __m128d djy = _mm_unpackhi_pd(d0, d1);
      const __m128d ex = _mm_sub_pd(lpx, _mm_unpacklo_pd(p0, p1));
      const __m128d ey = _mm_sub_pd(lpy, _mm_unpackhi_pd(p0, p1));
      const __m128d den = _mm_sub_pd(_mm_mul_pd(ldx, djy), _mm_mul_pd(ldy, djx));
      const __m128d num = _mm_sub_pd(_mm_mul_pd(djx, ey), _mm_mul_pd(djy, ex));
      const __m128d parallel = _mm_cmple_pd(_mm_and_pd(den, abs_mask), parallel_sine);
      bad = _mm_or_pd(bad, _mm_and_pd(parallel, _mm_cmplt_pd(num, zero)));
      const __m128d t = _mm_div_pd(num, den);  // unused in parallel lanes
      const __m128d above = _mm_andnot_pd(parallel, _mm_cmpge_pd(den, zero));
      const __m128d below = _mm_andnot_pd(parallel, _mm_cmplt_pd(den, zero));
      hi = _mm_min_pd(_mm_or_pd(_mm_and_pd(above, t), _mm_andnot_pd(above, inf)), hi);
      lo = _mm_max_pd(_mm_or_pd(_mm_and_pd(below, t), _mm_andnot_pd(below, _mm_sub_pd(zero, inf))),
                      lo);
    }
    if (_mm_movemask_pd(bad) != 0) return false;
    const double hi_1 = _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi));
    const double lo_1 = _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo));
    t_hi = std::min(_mm_cvtsd_f64(hi), hi_1);
    t_lo = std::max(_mm_cvtsd_f64(lo), lo_1);
  }
#endif
  for (; j < k; ++j) {
    // point + t dir is allowed by line j  <=>  num - t * den >= 0.
    const double den = det(line.direction, lines[j].direction);
    const double num = det(lines[j].direction, line.point - lines[j].point);
    if (std::fabs(den) <= kParallelSine) {
      if (num < 0.0) return false;  // parallel and entirely on j's forbidden side
      continue;
    }
    // Written as selects, not an if/else: which side bounds is a coin flip per line, and a
    // mispredicted branch here costs more than the two min/max.
    const double t = num / den;
    const bool bounds_above = den >= 0.0;
    t_hi = std::min(t_hi, bounds_above ? t : kInf);
    t_lo = std::max(t_lo, bounds_above ? -kInf : t);
    if (t_lo > t_hi) return false;
  }
  if (t_lo > t_hi) return false;

  if (along_direction) {
    result = line.point + (dot(target, line.direction) > 0.0 ? t_hi : t_lo) * line.direction;
  } else {
    const double t = std::clamp(dot(line.direction, target - line.point), t_lo, t_hi);
    result = line.point + t * line.direction;
  }
  return true;
}

/// Incremental 2-D LP over lines[0..n) and the disc |x| <= radius (design note item 3).
/// Returns n on success, else the index of the first line that cannot be satisfied together
/// with its predecessors; `result` then holds the optimum of lines[0..index).
inline std::size_t solve_2d(const OrcaLine* lines, std::size_t n, double radius, Vec2 target,
                            bool along_direction, Vec2& result) {
  if (along_direction) {
    result = radius * target;  // `target` is a unit direction here
  } else if (abs_sq(target) > radius * radius) {
    result = radius * normalize(target);
  } else {
    result = target;  // bit for bit when no line objects
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (violation(lines[i], result) > 0.0) {
      const Vec2 previous = result;
      if (!solve_on_line(lines, i, radius, target, along_direction, result)) {
        result = previous;
        return i;
      }
    }
  }
  return n;
}

/// Least-violation fallback from line `first_failed` on (design note item 4). `result` enters
/// as the 2-D LP's partial optimum and leaves as the velocity minimising the largest violation
/// of lines[hard..n); lines[0..hard) (the engine's velocity set, item 5) are kept as they are.
inline void solve_least_violation(const OrcaLine* lines, std::size_t n, std::size_t first_failed,
                                  std::size_t hard, double radius, std::vector<OrcaLine>& projected,
                                  Vec2& result) {
  double worst = 0.0;  // largest violation of the current result over lines[hard..i)
  for (std::size_t i = std::max(first_failed, hard); i < n; ++i) {
    const OrcaLine& li = lines[i];
    if (violation(li, result) <= worst) continue;
    // Half-planes "line j is violated no more than line i", for every earlier line j, after
    // the hard lines.
    projected.assign(lines, lines + hard);
    for (std::size_t j = hard; j < i; ++j) {
      const OrcaLine& lj = lines[j];
      const double d = det(li.direction, lj.direction);
      Vec2 point;
      if (std::fabs(d) <= kParallelSine) {
        if (dot(li.direction, lj.direction) > 0.0) continue;  // same way: constant offset
        point = 0.5 * (li.point + lj.point);                  // opposite: the mid line
      } else {
        point = li.point + (det(lj.direction, li.point - lj.point) / d) * li.direction;
      }
      projected.push_back({point, normalize(lj.direction - li.direction)});
    }
    const Vec2 previous = result;
    const Vec2 inward{-li.direction.y, li.direction.x};  // decreases line i's violation
    if (solve_2d(projected.data(), projected.size(), radius, inward, true, result) <
        projected.size()) {
      result = previous;  // only through rounding: the previous result is feasible here
    }
    worst = violation(li, result);
  }
}

/// Relative margin of the feasibility certificate below: it certifies only half-planes that
/// v_pref clears by at least this times the magnitudes involved (m/s), a million times the
/// rounding error of the half-plane and violation arithmetic (a few dozen ulps of them).
constexpr double kCertificateMargin = 1e-9;

/// Unit normals of the engine's velocity-set edges relative to the heading: cos, sin of 40 j
/// degrees, j = 0..8 (edge j's midpoint is at heading + 40 j; its ends at +-20), mirror
/// symmetric about the heading so that mirrored scenes give mirrored velocities.
constexpr double kEdgeNormals[kVelocitySetEdges][2] = {{1.0, 0.0},
                                                       {0.766044443118978, 0.6427876096865393},
                                                       {0.17364817766693041, 0.984807753012208},
                                                       {-0.5, 0.8660254037844387},
                                                       {-0.9396926207859083, 0.3420201433256689},
                                                       {-0.9396926207859083, -0.3420201433256689},
                                                       {-0.5, -0.8660254037844387},
                                                       {0.17364817766693041, -0.984807753012208},
                                                       {0.766044443118978, -0.6427876096865393}};
/// cos 20 degrees: the nonagon's inscribed radius over its circumscribed one.
constexpr double kInscribed = 0.9396926207859083;

/// The nine edges of the engine's velocity set for an agent with unit `heading`, counter-
/// clockwise (the inside on each line's left): edge j through v_max cos 20 n_j, along n_j
/// turned by +90 degrees, n_j the heading turned by 40 j degrees.
inline void velocity_set_edges(Vec2 heading, double v_max, OrcaLine* out) {
  const double foot = v_max * kInscribed;
  for (std::size_t j = 0; j < kVelocitySetEdges; ++j) {
    const Vec2 n = rotate(heading, kEdgeNormals[j][0], kEdgeNormals[j][1]);
    out[j] = {foot * n, {-n.y, n.x}};
  }
}

/// The radius of the disc centred at 0 that lies inside P: v_max for the disc, the nonagon's
/// inscribed radius less a relative margin for the engine's set (a v_pref within it satisfies
/// every edge by far more than rounding, so the LP returns it bit for bit).
inline double inner_speed(const OrcaParams& params) {
  return params.velocity_set == RuleChoice::Engine
             ? params.max_speed_mps * (kInscribed * (1.0 - kCertificateMargin))
             : params.max_speed_mps;
}

#if defined(__SSE2__)
/// The certificate's bound for neighbours of combined radius R (two lanes): K^2 with
/// K = (R/tau)/2 + margin (|v_A|_1 + |v_pref|_1 + R/tau); `own_scale` is the first two terms.
inline __m128d certificate_bound(__m128d R, __m128d inv_tau, __m128d own_scale) {
  const __m128d radius = _mm_mul_pd(R, inv_tau);  // R / tau, the cut-off circle's radius
  const __m128d K =
      _mm_add_pd(_mm_mul_pd(_mm_set1_pd(0.5), radius),
                 _mm_mul_pd(_mm_set1_pd(kCertificateMargin), _mm_add_pd(own_scale, radius)));
  return _mm_mul_pd(K, K);
}

/// The certificate for one neighbour, two at once: lanes where the pair is apart, the nearest
/// boundary piece is the cut-off arc (classified with half_plane()'s own operations, so the
/// same answer), and v_pref lies inside that arc's half-plane by the margin.
///
/// With s = |w|, n = w / s and e = v_pref - v_A, the arc's line has the violation
/// -(L - (R/tau)/2 s) / s at v_pref, L = e.w + s^2/2. It is at most -mu, with
/// mu = margin (|v_A|_1 + |v_pref|_1 + R/tau + s) (an upper bound of every magnitude in the
/// line's arithmetic), exactly when L' = e.w + (1/2 - margin) s^2 >= K s, K as in
/// certificate_bound(). That is tested squared, with no sqrt and no division: L' > 0 and
/// L'^2 > K^2 s^2. NaN or overflow fails every comparison. `R_sq` is R^2, `K_sq` the bound.
inline __m128d arc_certified_pair(__m128d px, __m128d py, __m128d vx, __m128d vy, __m128d R_sq,
                                  __m128d inv_tau, __m128d ex, __m128d ey, __m128d K_sq) {
  const __m128d dist_sq = _mm_add_pd(_mm_mul_pd(px, px), _mm_mul_pd(py, py));
  const PairGeometry g = pair_geometry(px, py, vx, vy, R_sq, inv_tau);
  const __m128d wx = g.wx, wy = g.wy, w_sq = g.w_sq;
  const __m128d zero = _mm_setzero_pd();
  const __m128d arc = _mm_and_pd(_mm_cmpgt_pd(dist_sq, R_sq), g.arc);
  const __m128d L = _mm_add_pd(_mm_add_pd(_mm_mul_pd(ex, wx), _mm_mul_pd(ey, wy)),
                               _mm_mul_pd(_mm_set1_pd(0.5 - kCertificateMargin), w_sq));
  const __m128d clear =
      _mm_and_pd(_mm_cmpgt_pd(L, zero), _mm_cmpgt_pd(_mm_mul_pd(L, L), _mm_mul_pd(K_sq, w_sq)));
  return _mm_and_pd(arc, clear);
}
#endif

/// True only if v_pref lies inside the v_max disc and, with a margin, inside every neighbour's
/// half-plane, each of them on its cut-off arc. Then orca_velocity_of() returns v_pref bit for
/// bit (solve_2d starts at v_pref and finds no violated line: each computed violation is
/// within rounding of the exact one, far below the margin), so it can skip the half-planes.
/// Sound, not complete: a leg or overlapping pair, or a half-plane that v_pref clears by less
/// than the margin, answers false and leaves the decision to the full computation. In the
/// campaign 87 % of the calls return v_pref, and 96 % of those have arc pairs only.
/// `uniform_R` >= 0 says that every neighbour's radius_m + r_j is this value (all robots of one
/// radius: the bound is computed once per call); -1 computes it per neighbour.
template <class NeighbourAt>
[[gnu::always_inline]] inline bool preferred_is_certainly_allowed(
    Vec2 position, Vec2 velocity, double radius_m, Vec2 preferred, std::size_t n,
    NeighbourAt neighbour, const OrcaParams& params, double uniform_R = -1.0) {
  const double v_in = inner_speed(params);
  if (!(abs_sq(preferred) <= v_in * v_in)) return false;  // solve_2d would scale or clip it
#if defined(__SSE2__)
  const double inv_tau = 1.0 / params.time_horizon_s;
  const __m128d it = _mm_set1_pd(inv_tau);
  const __m128d ex = _mm_set1_pd(preferred.x - velocity.x);
  const __m128d ey = _mm_set1_pd(preferred.y - velocity.y);
  const __m128d own_scale = _mm_set1_pd((std::fabs(velocity.x) + std::fabs(velocity.y)) +
                                        (std::fabs(preferred.x) + std::fabs(preferred.y)));
  const __m128d pos_x = _mm_set1_pd(position.x), pos_y = _mm_set1_pd(position.y);
  const __m128d vel_x = _mm_set1_pd(velocity.x), vel_y = _mm_set1_pd(velocity.y);
  const __m128d own_r = _mm_set1_pd(radius_m);
  const bool uniform = uniform_R >= 0.0;
  const __m128d uniform_R_v = _mm_set1_pd(uniform_R);
  const __m128d uniform_R_sq = _mm_mul_pd(uniform_R_v, uniform_R_v);
  const __m128d uniform_K_sq = certificate_bound(uniform_R_v, it, own_scale);
  // A pair's verdict, from the lanes' neighbours a (lane 0) and b (lane 1).
  const auto verdict = [&](const OrcaNeighbour& a, const OrcaNeighbour& b) {
    __m128d R_sq = uniform_R_sq, K_sq = uniform_K_sq;
    if (!uniform) {
      const __m128d R = _mm_add_pd(own_r, _mm_set_pd(b.radius_m, a.radius_m));
      R_sq = _mm_mul_pd(R, R);
      K_sq = certificate_bound(R, it, own_scale);
    }
    return _mm_movemask_pd(arc_certified_pair(
        _mm_sub_pd(_mm_set_pd(b.position.x, a.position.x), pos_x),
        _mm_sub_pd(_mm_set_pd(b.position.y, a.position.y), pos_y),
        _mm_sub_pd(vel_x, _mm_set_pd(b.velocity.x, a.velocity.x)),
        _mm_sub_pd(vel_y, _mm_set_pd(b.velocity.y, a.velocity.y)), R_sq, it, ex, ey, K_sq));
  };
  std::size_t j = 0;
  for (; j + 2 <= n; j += 2)
    if (verdict(neighbour(j), neighbour(j + 1)) != 3) return false;
  if (j < n) {  // the odd one in both lanes
    const OrcaNeighbour a = neighbour(j);
    if (verdict(a, a) != 3) return false;
  }
  return true;
#else
  (void)position, (void)velocity, (void)radius_m, (void)n, (void)neighbour, (void)uniform_R;
  return false;
#endif
}

/// orca_velocity() over n neighbours, neighbour(c) giving the c-th as an OrcaNeighbour: from a
/// span, or built from the swarm's columns, which the inlined call reads straight into
/// registers.
template <class NeighbourAt>
[[gnu::always_inline]] inline Vec2 orca_velocity_of(Vec2 position, Vec2 velocity, double radius_m,
                                                    Vec2 preferred, std::size_t n,
                                                    NeighbourAt neighbour, const OrcaParams& params,
                                                    OrcaScratch& scratch, Vec2 heading) {
  const double inv_tau = 1.0 / params.time_horizon_s;
  const double v_max = params.max_speed_mps;
  // The engine's velocity set: its edges first, hard (design note item 5); none for the disc.
  const std::size_t hard = params.velocity_set == RuleChoice::Engine ? kVelocitySetEdges : 0;

  const auto scalar = [&](const OrcaNeighbour& nb) {
    return half_plane(nb.position - position, velocity - nb.velocity, radius_m + nb.radius_m,
                      velocity, inv_tau, params.time_step_s);
  };
  // Sized up front (no allocation once reserved), then every element is overwritten.
  scratch.lines.resize(hard + n);
  if (hard != 0) velocity_set_edges(heading, v_max, scratch.lines.data());
  OrcaLine* out = scratch.lines.data() + hard;
  std::size_t j = 0;
#if defined(__SSE2__)
  for (; j + 2 <= n; j += 2) {
    const OrcaNeighbour a = neighbour(j), b = neighbour(j + 1);
    if (!half_planes_pair(a, b, position, velocity, radius_m, inv_tau, out + j)) {
      out[j] = scalar(a);
      out[j + 1] = scalar(b);
    }
  }
#endif
  for (; j < n; ++j) out[j] = scalar(neighbour(j));

  const OrcaLine* lines = scratch.lines.data();
  Vec2 result;
  const std::size_t failed = solve_2d(lines, hard + n, v_max, preferred, false, result);
  if (failed < hard + n) {
    if (params.infeasible == RuleChoice::Engine) return {0.0, 0.0};  // the engine waits
    solve_least_violation(lines, hard + n, failed, hard, v_max, scratch.projected, result);
  }
  return result;
}

/// neighbour(c) of the column form: the c-th of `neighbour_ids`, read from the columns.
inline auto column_neighbour(std::span<const int> neighbour_ids, const OrcaColumns& columns) {
  return [neighbour_ids, &columns](std::size_t c) {
    const auto k = static_cast<std::size_t>(neighbour_ids[c]);
    return OrcaNeighbour{
        {columns.x[k], columns.y[k]}, {columns.vx[k], columns.vy[k]}, columns.radius[k]};
  };
}

/// orca_velocity()'s column form (neighbours as ids into the swarm's columns), inlined into
/// the movement step: a call per robot cost its frame set-up and a store-forwarding stall on
/// `preferred`, passed in two registers and read back as one 16-byte value.
[[gnu::always_inline]] inline Vec2 orca_velocity_columns(Vec2 position, Vec2 velocity,
                                                         double radius_m, Vec2 preferred,
                                                         std::span<const int> neighbour_ids,
                                                         const OrcaColumns& columns,
                                                         const OrcaParams& params,
                                                         OrcaScratch& scratch, Vec2 heading) {
  return orca_velocity_of(position, velocity, radius_m, preferred, neighbour_ids.size(),
                          column_neighbour(neighbour_ids, columns), params, scratch, heading);
}

}  // namespace swarmform::orca_detail
