// The movement step of the simulation loop (simulation.hpp, step 2): preferred velocities
// (Eq. 2.10), ORCA (Eq. 2.12-2.13), the drive (Eq. 2.11) and the arc, chunk by chunk, and the
// contact candidates for the physics.
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>

#include "distance_sort.hpp"
#include "orca_kernel.hpp"
#include "simulation_internal.hpp"
#include "swarmform/core/det_math.hpp"

namespace swarmform {

namespace {
/// The movement step's first pass over robot r's movement list ids[0 .. len): appends the
/// contact candidates (r, id > r) closer than r_r + r_id + margin to pairs[pair_count ..],
/// counts the entries within the ORCA distance, and tells whether the segment is still in
/// (distance, id) order. Branch-free: "id > r" and "in order" are coin flips a branch would
/// mispredict. This is the per-pair form, for swarms of mixed radii; scan_segment_uniform is the
/// usual case.
/// xs, ys: stride S as in sort_by_distance.
template <std::size_t S>
inline void scan_segment(const int* ids, std::size_t len, const double* xs, const double* ys,
                         const double* radii, std::size_t r, Vec2 p, double contact_margin,
                         double orca_d2, CandidatePair* pairs, std::size_t& pair_count,
                         std::size_t& within, bool& out_of_order) {
  std::size_t count = pair_count, in_orca = 0;
  bool unordered = false;
  double prev_d2 = -1.0;
  int prev_id = -1;
  const int self = static_cast<int>(r);
  for (std::size_t c = 0; c < len; ++c) {
    const int id = ids[c];
    const double dx = xs[S * static_cast<std::size_t>(id)] - p.x;
    const double dy = ys[S * static_cast<std::size_t>(id)] - p.y;
    const double d2 = dx * dx + dy * dy;
    const double reach = radii[r] + radii[id] + contact_margin;
    pairs[count] = {self, id};
    count += static_cast<std::size_t>((id > self) & (d2 < reach * reach));
    in_orca += d2 <= orca_d2 ? 1 : 0;
    unordered |= (d2 < prev_d2) | ((d2 == prev_d2) & (id < prev_id));
    prev_d2 = d2;
    prev_id = id;
  }
  pair_count = count;
  within = in_orca;
  out_of_order = unordered;
}

/// scan_segment when every robot has the same radius: one constant contact reach
/// (reach_sq = ((r + r) + margin)^2), and two entries per SSE2 instruction. The distances are
/// the scalar expression's, lane by lane (dx * dx + dy * dy, no FMA: -ffp-contract=off and
/// separate multiply and add), and every comparison is the scalar one (ids compared as doubles,
/// exact below 2^53), so the candidates, the count and the order flag are the same as
/// scan_segment's; the pass is 38 instructions per entry in scalar form and 49 % of
/// move_robots' samples in `reproduce` (perf).
/// xs, ys: stride S as in sort_by_distance.
template <std::size_t S>
inline void scan_segment_uniform(const int* ids, std::size_t len, const double* xs,
                                 const double* ys, std::size_t r, Vec2 p, double reach_sq,
                                 double orca_d2, CandidatePair* pairs, std::size_t& pair_count,
                                 std::size_t& within, bool& out_of_order) {
  std::size_t count = pair_count;
  const int self = static_cast<int>(r);
  const __m128d px = _mm_set1_pd(p.x), py = _mm_set1_pd(p.y);
  const __m128d reach = _mm_set1_pd(reach_sq), orca = _mm_set1_pd(orca_d2);
  const __m128d self_d = _mm_set1_pd(static_cast<double>(self));
  __m128i in_orca = _mm_setzero_si128();  // per lane: minus the number of entries within
  __m128d unordered = _mm_setzero_pd();   // per lane: an entry out of order (all-ones)
  // Lane 1 holds the previous entry's distance and id; -1 before the first (below any d2, id).
  __m128d prev_d2 = _mm_set1_pd(-1.0), prev_id = _mm_set1_pd(-1.0);
  std::size_t c = 0;
  for (; c + 2 <= len; c += 2) {
    const int i0 = ids[c], i1 = ids[c + 1];
    const std::size_t o0 = S * static_cast<std::size_t>(i0), o1 = S * static_cast<std::size_t>(i1);
    const __m128d id = _mm_cvtepi32_pd(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(ids + c)));
    const __m128d dx = _mm_sub_pd(_mm_loadh_pd(_mm_load_sd(xs + o0), xs + o1), px);
    const __m128d dy = _mm_sub_pd(_mm_loadh_pd(_mm_load_sd(ys + o0), ys + o1), py);
    const __m128d d2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
    const int contact =
        _mm_movemask_pd(_mm_and_pd(_mm_cmpgt_pd(id, self_d), _mm_cmplt_pd(d2, reach)));
    pairs[count] = {self, i0};
    count += static_cast<std::size_t>(contact & 1);
    pairs[count] = {self, i1};
    count += static_cast<std::size_t>(contact >> 1);
    in_orca = _mm_add_epi64(in_orca, _mm_castpd_si128(_mm_cmple_pd(d2, orca)));
    // Each lane against the entry before it: (previous lane 1, this lane 0).
    const __m128d before_d2 = _mm_shuffle_pd(prev_d2, d2, 1);
    const __m128d before_id = _mm_shuffle_pd(prev_id, id, 1);
    unordered = _mm_or_pd(
        unordered, _mm_or_pd(_mm_cmplt_pd(d2, before_d2),
                             _mm_and_pd(_mm_cmpeq_pd(d2, before_d2), _mm_cmplt_pd(id, before_id))));
    prev_d2 = d2;
    prev_id = id;
  }
  alignas(16) std::int64_t lanes[2];
  _mm_store_si128(reinterpret_cast<__m128i*>(lanes), in_orca);
  std::size_t in = static_cast<std::size_t>(-(lanes[0] + lanes[1]));
  bool out = _mm_movemask_pd(unordered) != 0;
  if (c < len) {  // an odd length: the last entry in scalar form, against lane 1
    const int i = ids[c];
    const double dx = xs[S * static_cast<std::size_t>(i)] - p.x;
    const double dy = ys[S * static_cast<std::size_t>(i)] - p.y;
    const double d2 = dx * dx + dy * dy;
    const double last_d2 = _mm_cvtsd_f64(_mm_unpackhi_pd(prev_d2, prev_d2));
    const double last_id = _mm_cvtsd_f64(_mm_unpackhi_pd(prev_id, prev_id));
    pairs[count] = {self, i};
    count += static_cast<std::size_t>((i > self) & (d2 < reach_sq));
    in += d2 <= orca_d2 ? 1 : 0;
    out = out || (d2 < last_d2) || (d2 == last_d2 && static_cast<double>(i) < last_id);
  }
  pair_count = count;
  within = in;
  out_of_order = out;
}
}  // namespace

void Simulation::move_robots() {
  // One chunk's compute pass. The lambda captures only `this` and declares every local itself,
  // so its locals stay locals: capturing the function's locals by reference made them loads
  // through the closure (+2.3 % instructions at formation-200, callgrind).
  // S = 1: neighbours are read from the columns; S = 4: from the packed copy Impl::kin.
  // flatten: with two instantiations GCC stopped inlining the ORCA solver and the rank sort
  // into the columns pass (+1.8 % instructions at formation-200, callgrind).
  const auto move_chunk = [this]<std::size_t S>(std::size_t chunk) __attribute__((flatten)) {
    Impl& m = *impl_;
    const std::size_t n = state_.size();
    const double orca_d2 = params_.orca_neighbour_distance_m * params_.orca_neighbour_distance_m;
    const auto max_k = static_cast<std::size_t>(params_.orca_max_neighbours);
    // Raw column pointers: the compiler cannot prove the scratch writes below leave the
    // columns alone, and would otherwise reload every vector's data pointer in the inner loop.
    const double* const xs = state_.x.data();
    const double* const ys = state_.y.data();
    // ORCA's velocities: the driven ones, or the previous step's ORCA outputs (engine).
    const bool holonomic = !m.hol_x.empty();
    const double* const vxs = holonomic ? m.hol_x.data() : state_.vx.data();
    const double* const vys = holonomic ? m.hol_y.data() : state_.vy.data();
    const double* const radii = state_.radius.data();
    // Room for every Verlet entry (at most one pair each), sized at rebuild.
    CandidatePair* const pairs = m.pairs.data();
    const double contact_margin = contact_margin_m();
    const OrcaColumns columns{xs, ys, vxs, vys, radii};
    // Where a neighbour's position is read (stride S doubles per robot).
    const double* const gx = S == 1 ? xs : &m.kin.data()->x;
    const double* const gy = S == 1 ? ys : &m.kin.data()->y;
    const Kinematics* const kin = m.kin.data();
    // Every robot the same radius (the usual case): the contact reach is one constant, and the
    // scan need not load the neighbour's radius. (r + r) + margin is the per-pair expression's
    // value for equal radii, so the candidates are the same; -1 means "per pair".
    const double uniform_reach = m.uniform_radius ? (radii[0] + radii[0]) + contact_margin : -1.0;
    const double uniform_reach_sq = m.uniform_radius ? uniform_reach * uniform_reach : -1.0;
    // ORCA's combined radius r_r + r_j of every pair when all radii are equal (-1: per pair).
    const double uniform_R = m.uniform_radius ? radii[0] + radii[0] : -1.0;
    int* const ids = m.move_ids.data();
    const std::uint32_t* const start = m.move_start.data();
    // Robots that do not move (faults: removed, not yet joined, stopped); nullptr without faults.
    const std::uint8_t* const still = m.robot_faults ? m.still.data() : nullptr;
    std::uint8_t* const try_certificate = m.try_certificate.data();
    // Chunk c writes its contact candidates from pairs[move_start[b]] on, b its first robot: a
    // robot adds at most one pair per entry of its movement list, so the chunks' ranges cannot
    // overlap.
    StepChunk& scratch = m.chunk[chunk];
    const std::size_t b = m.chunk_begin(chunk, n), e = m.chunk_begin(chunk + 1, n);
    const std::size_t count = e - b;
    // Scratch as long as the longest Verlet list (sized at rebuild).
    Near* const near = scratch.near.data();
    std::size_t pair_count = start[b];
    scratch.pair_begin = pair_count;
    // First Eq. 2.10 for all robots, as its own pass: each robot's sqrt and two divisions form a
    // chain of ~60 cycles that the CPU overlaps across robots here but not inside the neighbour
    // pass, whose work depends on it. (Element-wise: the same bits for any split.)
    preferred_velocities(xs + b, ys + b, state_.goal_x.data() + b, state_.goal_y.data() + b, count,
                         params_.drive, m.pref_x.data() + b, m.pref_y.data() + b);
    for (std::size_t r = b; r < e; ++r) {
      if constexpr (S == 4) {
        // The neighbours of the robot kPrefetchAhead ahead: their cache lines are on the way
        // while this robot's are used (the loads by id were the pass's stalls).
        if (r + kPrefetchAhead < e)
          for (std::uint32_t q = start[r + kPrefetchAhead], qe = start[r + kPrefetchAhead + 1];
               q < qe; ++q)
            __builtin_prefetch(kin + ids[q]);
      }
      const Vec2 p{xs[r], ys[r]};
      const Vec2 v_pref{m.pref_x[r], m.pref_y[r]};
      // The ORCA neighbourhood: the k nearest within the ORCA distance, ties by smaller id, in
      // order of (distance, id). Each robot's movement list (a subsequence of its Verlet segment
      // that holds every candidate, build_movement_lists()) is kept sorted by (distance, id)
      // from the previous step; robots move little per step, so re-sorting it by insertion is
      // close to linear and nearly branch-predictable. The strict order makes the result
      // independent of the previous order (determinism).
      //
      // The first pass also collects the contact candidates of the physics: pairs (r, j > r)
      // whose distance before the move is below r_r + r_j + margin + 2 v_max dt. No robot moves
      // more than v_max dt in a step (|v_NH| <= |v_cf| <= v_max), so every pair that is within
      // the margin after the move is among them.
      const std::uint32_t seg = start[r];
      const std::size_t len = start[r + 1] - seg;
      // Entries within the ORCA distance (a count: the same in any order) and whether the
      // segment is still in (distance, id) order, both found in this pass; in most steps it is
      // (66 % of the lists at formation-200, 83 % at formation-1000), and then the sort and the
      // write-back are skipped.
      std::size_t within = 0;
      bool out_of_order = false;
      if (uniform_reach_sq >= 0.0)
        scan_segment_uniform<S>(ids + seg, len, gx, gy, r, p, uniform_reach_sq, orca_d2, pairs,
                                pair_count, within, out_of_order);
      else
        scan_segment<S>(ids + seg, len, gx, gy, radii, r, p, contact_margin, orca_d2, pairs,
                        pair_count, within, out_of_order);
      // The scan stores no distances: recomputing them costs less, for the 17-34 % of lists
      // that need the sort.
      if (out_of_order) sort_by_distance<S>(ids + seg, len, gx, gy, p.x, p.y, near);
      // Sorted, so the entries within the ORCA distance are a prefix of `within` entries.
      if (still && still[r]) {  // its pairs are collected above; it has no controls
        m.err_speed[r] = 0.0;   // |v_cf| = 0: controls (0, 0), as the drive gives
        m.err_along[r] = 0.0;
        m.err_across[r] = 0.0;
        if (holonomic) m.next_hol_x[r] = m.next_hol_y[r] = 0.0;
        continue;
      }
      const std::size_t found = std::min(within, max_k);
      // ORCA reads the neighbours from the columns: copying them into OrcaNeighbour structs
      // first cost 16 % of this function's samples at formation-200 (perf). Most robots keep
      // v_pref (87 % of the campaign's calls); a multiply-only certificate proves that for most
      // of them (orca_kernel.hpp), and the half-planes and the LP, which would return v_pref bit
      // for bit, are skipped.
      const std::span<const int> orca_ids(ids + seg, found);
      const Vec2 velocity{vxs[r], vys[r]};
      const double radius = state_.radius[r];
      const Vec2 heading{state_.heading_cos[r], state_.heading_sin[r]};  // the engine's set turns
      // A robot that ORCA constrained in the last step is likely constrained again: it skips
      // the certificate until ORCA returns its v_pref again (a guess that costs only time, never
      // bits: both ways give the same velocity).
      Vec2 v_cf = v_pref;
      if constexpr (S == 1) {
        if (!try_certificate[r] ||
            !orca_detail::preferred_is_certainly_allowed(
                p, velocity, radius, v_pref, found,
                orca_detail::column_neighbour(orca_ids, columns), params_.orca, uniform_R)) {
          v_cf = orca_detail::orca_velocity_columns(p, velocity, radius, v_pref, orca_ids, columns,
                                                    params_.orca, scratch.orca, heading);
          try_certificate[r] = v_cf.x == v_pref.x && v_cf.y == v_pref.y;
        }
      } else {
        // The same neighbours with the same values as column_neighbour's; with equal radii
        // radius[0] is every neighbour's radius, and reading it saves a fifth column.
        const int* const nb = ids + seg;
        const bool uniform = m.uniform_radius;
        const auto neighbour = [nb, kin, radii, uniform](std::size_t c) {
          const auto k = static_cast<std::size_t>(nb[c]);
          const Kinematics& q = kin[k];
          return OrcaNeighbour{{q.x, q.y}, {q.vx, q.vy}, uniform ? radii[0] : radii[k]};
        };
        if (!try_certificate[r] ||
            !orca_detail::preferred_is_certainly_allowed(p, velocity, radius, v_pref, found,
                                                         neighbour, params_.orca, uniform_R)) {
          v_cf = orca_detail::orca_velocity_of(p, velocity, radius, v_pref, found, neighbour,
                                               params_.orca, scratch.orca, heading);
          try_certificate[r] = v_cf.x == v_pref.x && v_cf.y == v_pref.y;
        }
      }
      if (holonomic) {
        m.next_hol_x[r] = v_cf.x;
        m.next_hol_y[r] = v_cf.y;
      }
      const HeadingError e = heading_error_of(v_cf, heading);
      m.err_speed[r] = e.speed;
      m.err_along[r] = e.along;
      m.err_across[r] = e.across;
    }
    scratch.pair_count = pair_count - scratch.pair_begin;
    // The drive (Eq. 2.11) and the arc over all robots: the same operations as
    // nonholonomic_controls and integrate_unicycle_directed robot by robot (the span forms of
    // det_math are bit-identical to its scalar calls, so any split gives the same bits), two
    // robots per SLEEF call.
    const auto part = [&](std::vector<double>& column) {
      return std::span<double>(column.data() + b, count);
    };
    det_atan2(part(m.err_across), part(m.err_along), part(m.theta));
    for (std::size_t r = b; r < e; ++r) {
      const DriveControls c = controls_for_heading_error(
          HeadingError{m.err_speed[r], m.err_along[r], m.err_across[r]}, m.theta[r], params_.drive);
      m.next_speed[r] = c.linear_mps;
      m.next_turn[r] = c.angular_rps;
      m.end_heading[r] = end_heading(state_.heading[r], c.angular_rps, dt_);
    }
    det_sincos(part(m.end_heading), part(m.end_sin), part(m.end_cos));
    // Chord directions, for the robots integrate_unicycle_directed sends along the chord; the
    // chunk gathers its own from entry b on.
    std::size_t chords = b;
    for (std::size_t r = b; r < e; ++r) {
      const double dh = m.next_turn[r] * dt_;
      m.chord_ids[chords] = static_cast<int>(r);
      m.chord_heading[chords] = state_.heading[r] + 0.5 * dh;
      chords += static_cast<std::size_t>(dh != 0.0 && std::fabs(dh) < kChordTurn);
    }
    det_sincos(std::span<const double>(m.chord_heading.data() + b, chords - b),
               std::span<double>(m.chord_sin.data() + b, chords - b),
               std::span<double>(m.chord_cos.data() + b, chords - b));
    for (std::size_t k = b; k < chords; ++k) {
      const auto r = static_cast<std::size_t>(m.chord_ids[k]);
      m.chord_x[r] = m.chord_cos[k];
      m.chord_y[r] = m.chord_sin[k];
    }
  };
  // One chunk's commit pass.
  const auto integrate_chunk = [this](std::size_t chunk) {
    Impl& m = *impl_;
    const std::size_t n = state_.size();
    for (std::size_t r = m.chunk_begin(chunk, n), e = m.chunk_begin(chunk + 1, n); r < e; ++r) {
      const DirectedPose end =
          integrate_unicycle_directed(DirectedPose{state_.position(r),
                                                   state_.heading[r],
                                                   {state_.heading_cos[r], state_.heading_sin[r]}},
                                      m.next_speed[r], m.next_turn[r], dt_, m.end_heading[r],
                                      {m.end_cos[r], m.end_sin[r]}, {m.chord_x[r], m.chord_y[r]});
      state_.x[r] = end.position.x;
      state_.y[r] = end.position.y;
      state_.heading[r] = end.heading;
      state_.heading_cos[r] = end.direction.x;
      state_.heading_sin[r] = end.direction.y;
      state_.speed[r] = m.next_speed[r];
      state_.turn_rate[r] = m.next_turn[r];
      state_.vx[r] = m.next_speed[r] * end.direction.x;
      state_.vy[r] = m.next_speed[r] * end.direction.y;
      state_.path_length[r] += std::fabs(m.next_speed[r]) * dt_;
    }
  };
  Impl& m = *impl_;
  if (m.kin_current) {  // packed at the start of the step (step(), Impl::pack)
    m.for_chunks([&move_chunk](std::size_t c) { move_chunk.template operator()<4>(c); });
  } else {
    // Compute: every robot reads the current columns and writes its own entries of the scratch
    // columns, chunk by chunk (Impl::for_chunks; one chunk without threads).
    m.for_chunks([&move_chunk](std::size_t c) { move_chunk.template operator()<1>(c); });
  }
  // Every robot has written its ORCA output (engine velocities): the next step reads them.
  if (!m.hol_x.empty()) {
    m.hol_x.swap(m.next_hol_x);
    m.hol_y.swap(m.next_hol_y);
  }
  CandidatePair* const pairs = m.pairs.data();
  // The contact candidates in robot order: the chunks' ranges moved down, in chunk order.
  std::size_t pair_count = m.chunk[0].pair_count;
  for (std::size_t c = 1; c < m.chunks; ++c) {
    const StepChunk& k = m.chunk[c];
    std::memmove(pairs + pair_count, pairs + k.pair_begin, k.pair_count * sizeof(CandidatePair));
    pair_count += k.pair_count;
  }
  // ... then commits: integrate every robot over the step (each chunk its own robots).
  m.kin_current = false;  // the integration moves the robots
  const bool sweep = params_.contact_response == RuleChoice::Engine;
  if (sweep) {
    std::copy(state_.x.begin(), state_.x.end(), m.sweep_x0.begin());
    std::copy(state_.y.begin(), state_.y.end(), m.sweep_y0.begin());
  }
  m.for_chunks(integrate_chunk);
  m.pair_count = pair_count;
  if (sweep) {
    // The engine's swept moves, one robot after the other (a serial pass: the order is the
    // behaviour). Speed and velocity stay the commanded ones, as the engine's movement
    // component sets Velocity before its sweep; the path length counts the distance moved.
    std::copy(state_.x.begin(), state_.x.end(), m.sweep_px.begin());
    std::copy(state_.y.begin(), state_.y.end(), m.sweep_py.begin());
    sweep_and_slide(state_.x, state_.y, state_.radius, m.sweep_x0, m.sweep_y0,
                                    std::span<const CandidatePair>(pairs, pair_count), m.sweep,
                                    m.robot_faults ? std::span<const std::uint8_t>(m.fixed)
                                                   : std::span<const std::uint8_t>());
    for (std::size_t r = 0, n = state_.size(); r < n; ++r) {
      if (state_.x[r] == m.sweep_px[r] && state_.y[r] == m.sweep_py[r]) continue;
      const Vec2 from{m.sweep_x0[r], m.sweep_y0[r]};
      state_.path_length[r] += abs(Vec2{state_.x[r], state_.y[r]} - from) -
                               abs(Vec2{m.sweep_px[r], m.sweep_py[r]} - from);
    }
  }
}

}  // namespace swarmform
