// The simulation loop (see simulation.hpp for the step order and the Verlet-list contract).
#include "swarmform/core/simulation.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "orca_kernel.hpp"
#include "swarmform/core/det_math.hpp"
#include "swarmform/core/hash.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"
#include "validate.hpp"

namespace swarmform {

void SimulationParams::validate() const {
  using detail::require_positive;
  using detail::require_range;
  require_range("sim.physics_rate_hz", physics_rate_hz, 10.0, 10000.0, false);
  require_range("sim.update_period_s (1/f_update)", update_period_s, 0.0, 3600.0, true);
  require_range("sim.sensing_period_s (1/f_sensing)", sensing_period_s, 0.0, 3600.0, true);
  require_range("sim.robot_radius_m (r)", robot_radius_m, 0.0, 100.0, true);
  require_range("sim.time_limit_s", time_limit_s, 0.0, 1e7, true);
  require_range("sim.orca_neighbour_distance_m", orca_neighbour_distance_m, 0.0, 1e6, true);
  if (orca_max_neighbours < 1 || orca_max_neighbours > 1000)
    detail::reject("sim.orca_max_neighbours", "integers [1, 1000]", orca_max_neighbours);
  require_range("sim.verlet_skin_m", verlet_skin_m, 0.0, 100.0, true);
  orca.validate();
  drive.validate(orca.max_speed_mps);
  physics.validate();
  convergence.validate();
  faults.validate();
  motion.validate(orca.max_speed_mps);
  reorganise.validate();
  if (reorganise.any() && (motion.any() || faults.changes_robots()))
    throw std::invalid_argument(
        "sim.reorganise with a motion or with faults that change the robots: allowed one of "
        "them");
  if (motion.any() && faults.changes_robots())
    throw std::invalid_argument(
        "sim.motion with faults that change the robots (remove, stop, join): allowed one or "
        "the other");
}

// ---- PolicyContext ---------------------------------------------------------------------

double PolicyContext::time() const { return sim_.time(); }
const FormationSpace& PolicyContext::formation() const { return sim_.formation(); }
const SwarmState& PolicyContext::state() const { return sim_.state(); }
void PolicyContext::neighbours_within(int r, double radius_m, std::vector<int>& out) const {
  sim_.neighbours_within(r, radius_m, out);
}
bool PolicyContext::takes_part(int r) const { return sim_.takes_part(r); }
bool PolicyContext::is_obstacle(int r) const { return sim_.is_obstacle(r); }
const SimulationParams& PolicyContext::params() const { return sim_.params(); }

void GoalPolicy::formation_changed(const PolicyContext& ctx, PolicyWriter& out) {
  (void)ctx;
  for (int r = 0; r < out.robots(); ++r) out.set_goal(r, out.goal(r));
}

void FixedGoalPolicy::initialise(const PolicyContext& ctx, PolicyWriter& out) {
  (void)ctx;
  if (goals_.size() != static_cast<std::size_t>(out.robots()))
    throw std::invalid_argument("FixedGoalPolicy: " + std::to_string(goals_.size()) +
                                " goals for " + std::to_string(out.robots()) + " robots");
  for (std::size_t r = 0; r < goals_.size(); ++r) out.set_goal(static_cast<int>(r), goals_[r]);
}

// ---- Simulation::Impl --------------------------------------------------------------------

namespace {
/// Pairs closer than r_i + r_j + this after a move are handed to the overlap resolution, so
/// pairs that the pushes bring into contact are resolved in the same step [m].
constexpr double kContactMargin = 0.05;
struct Near {
  std::uint64_t d2_bits;  // bit pattern of the squared distance [m^2] (finite, >= +0)
  int id;
};
/// One robot's position and velocity side by side, the movement step's packed copy of the
/// columns x, y, vx, vy (Impl::kin): a neighbour read by id then touches one cache line, not
/// four. The same values as the columns, so the same bits.
struct alignas(32) Kinematics {
  double x, y;    // position [m]
  double vx, vy;  // velocity [m/s]
};
/// Robots ahead whose neighbours the packed movement pass prefetches.
constexpr std::size_t kPrefetchAhead = 2;
/// (distance, id) order: the nearer first, ties by the smaller id.
inline bool nearer(const Near& a, const Near& b) {
  return a.d2_bits < b.d2_bits || (a.d2_bits == b.d2_bits && a.id < b.id);
}
/// Longest list sorted by rank (rank_by_distance); longer ones, rare (dense crowds, faults),
/// by insertion. 64 entries keep the rank pass's scratch on the stack (1 KiB).
constexpr std::size_t kRankSortMax = 64;
/// Answers of neighbours_within off a sensing instant up to this length: sorted by insertion
/// (order_by_distance).
constexpr std::size_t kInsertionMax = 16;

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SWARMFORM_RANK_AVX512 1
/// rank_by_distance's pass with eight comparisons per AVX-512F instruction: the ranks of eight
/// entries at a time, each lane counting the entries nearer than its own. The same comparisons,
/// so the same ranks (they are exact; only their grouping differs). Counting eight ranks per
/// pass over the list, rather than one rank per pass over eight entries at a time, needs no
/// horizontal sum per entry: perf put that form at 10.1 % of formation-200's samples, this one
/// at 7.2 %.
// GCC 12's avx512fintrin.h starts some intrinsics from _mm512_undefined_*(), a self-initialised
// variable that -Wmaybe-uninitialized reports at every use.
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
__attribute__((target("avx512f"))) void rank_by_distance_8(int* ids, std::size_t len,
                                                           const double* d2, const double* idd) {
  const __m512d inf = _mm512_set1_pd(std::numeric_limits<double>::infinity());
  const __m512i one = _mm512_set1_epi64(1);
  alignas(64) std::int64_t rank[8];
  for (std::size_t c = 0; c < len; c += 8) {
    // Eight entries at once, one per lane; every entry j is compared with all eight. Lanes past
    // the end read +inf and are not written.
    const std::size_t lanes = std::min<std::size_t>(8, len - c);
    const auto valid = static_cast<__mmask8>((1u << lanes) - 1u);
    const __m512d dc = _mm512_mask_loadu_pd(inf, valid, d2 + c);
    const __m512d ic = _mm512_mask_loadu_pd(inf, valid, idd + c);
    __m512i count = _mm512_setzero_si512();
    for (std::size_t j = 0; j < len; ++j) {
      const __m512d dj = _mm512_set1_pd(d2[j]);
      const __m512d ij = _mm512_set1_pd(idd[j]);
      const __mmask8 nearer =
          _mm512_cmp_pd_mask(dj, dc, _CMP_LT_OQ) |
          (_mm512_cmp_pd_mask(dj, dc, _CMP_EQ_OQ) & _mm512_cmp_pd_mask(ij, ic, _CMP_LT_OQ));
      count = _mm512_mask_add_epi64(count, nearer, count, one);
    }
    _mm512_store_si512(rank, count);
    for (std::size_t k = 0; k < lanes; ++k) ids[rank[k]] = static_cast<int>(idd[c + k]);
  }
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#endif

/// Writes ids[0 .. len) in (distance, id) order by rank: each entry's place is the number of
/// entries nearer than it. The keys are unique (the ids are), so the ranks are a permutation
/// and the order is the one any correct sort gives. Why not insertion: between two sorts of a
/// Verlet list (12 steps) the robots of a crowd swap places often, and insertion's inner loop
/// then mispredicts once per moved entry (perf, 10,000-robot scaling run: the insertion sort
/// was 14 % of the run, its loop branch the hottest instruction). The rank pass has no
/// data-dependent branch: len^2 / 2 two-lane comparisons. d2 >= +0 and finite, so comparing
/// the doubles orders as comparing their bits (the integer keys of `nearer`). d2 and idd hold
/// len + 1 entries: the last is the pad of an odd length. From 8 entries on, with AVX-512F,
/// rank_by_distance_8 (the same ranks).
inline void rank_by_distance(int* ids, std::size_t len, double* d2, double* idd) {
#if defined(SWARMFORM_RANK_AVX512)
  if (len >= 8 && det_math_lanes() == 8) {  // the process's SIMD width, chosen once
    rank_by_distance_8(ids, len, d2, idd);
    return;
  }
#endif
  d2[len] = std::numeric_limits<double>::infinity();  // the pad is never nearer
  idd[len] = 0.0;
#if defined(__SSE2__)
  const std::size_t even = len + (len & 1);
  for (std::size_t c = 0; c < len; ++c) {
    const __m128d dc = _mm_set1_pd(d2[c]);
    const __m128d ic = _mm_set1_pd(idd[c]);
    __m128i count = _mm_setzero_si128();
    for (std::size_t j = 0; j < even; j += 2) {
      const __m128d dj = _mm_load_pd(d2 + j);
      const __m128d ij = _mm_load_pd(idd + j);
      const __m128d less =
          _mm_or_pd(_mm_cmplt_pd(dj, dc), _mm_and_pd(_mm_cmpeq_pd(dj, dc), _mm_cmplt_pd(ij, ic)));
      count = _mm_sub_epi64(count, _mm_castpd_si128(less));  // a true lane is -1
    }
    const auto rank = static_cast<std::size_t>(_mm_cvtsi128_si64(count) +
                                               _mm_cvtsi128_si64(_mm_unpackhi_epi64(count, count)));
    ids[rank] = static_cast<int>(idd[c]);
  }
#else
  for (std::size_t c = 0; c < len; ++c) {
    std::size_t rank = 0;
    for (std::size_t j = 0; j < len; ++j)
      rank += static_cast<std::size_t>((d2[j] < d2[c]) | ((d2[j] == d2[c]) & (idd[j] < idd[c])));
    ids[rank] = static_cast<int>(idd[c]);
  }
#endif
}

/// Writes ids[0 .. len) in (distance, id) order from the keys d2, idd (len + 1 entries): by
/// insertion up to kInsertionMax entries (it beat the rank pass on such short answers,
/// BM_LocalUpdate/200), by the rank pass beyond. Reorders d2 and idd.
inline void order_by_distance(int* ids, std::size_t len, double* d2, double* idd) {
  if (len > kInsertionMax) {
    rank_by_distance(ids, len, d2, idd);
    return;
  }
  for (std::size_t c = 0; c < len; ++c) {
    std::size_t q = c;
    const double e = d2[c], id = idd[c];
    while (q > 0 && (e < d2[q - 1] || (e == d2[q - 1] && id < idd[q - 1]))) {
      d2[q] = d2[q - 1];
      idd[q] = idd[q - 1];
      --q;
    }
    d2[q] = e;
    idd[q] = id;
  }
  for (std::size_t c = 0; c < len; ++c) ids[c] = static_cast<int>(idd[c]);
}

/// Sorts ids[0 .. len) by (distance from (px, py), id), in place: by rank up to kRankSortMax
/// entries, by insertion beyond (the lists are nearly sorted, so insertion is close to linear
/// there). The distances are computed here with the same operations as in every other pass
/// (the same bits); insertion compares integer keys: a squared distance is finite and >= +0,
/// and such doubles order as their bit patterns, so (distance, id) is one integer comparison
/// chain with no NaN branches. `near` is scratch for len entries.
/// S is the stride of xs and ys in doubles: 1 for the swarm's columns, 4 for the movement
/// step's packed copy (Kinematics): id's coordinates are xs[S id], ys[S id].
template <std::size_t S = 1>
inline void sort_by_distance(int* ids, std::size_t len, const double* xs, const double* ys,
                             double px, double py, Near* near) {
  if (len <= kRankSortMax) {
    alignas(16) double d2[kRankSortMax + 1];
    alignas(16) double idd[kRankSortMax + 1];
    for (std::size_t c = 0; c < len; ++c) {
      const int id = ids[c];
      const double dx = xs[S * static_cast<std::size_t>(id)] - px;
      const double dy = ys[S * static_cast<std::size_t>(id)] - py;
      d2[c] = dx * dx + dy * dy;
      idd[c] = static_cast<double>(id);
    }
    rank_by_distance(ids, len, d2, idd);
    return;
  }
  for (std::size_t c = 0; c < len; ++c) {
    const int id = ids[c];
    const double dx = xs[S * static_cast<std::size_t>(id)] - px;
    const double dy = ys[S * static_cast<std::size_t>(id)] - py;
    const Near e{std::bit_cast<std::uint64_t>(dx * dx + dy * dy), id};
    std::size_t q = c;
    while (q > 0 && nearer(e, near[q - 1])) {
      near[q] = near[q - 1];
      --q;
    }
    near[q] = e;
  }
  for (std::size_t c = 0; c < len; ++c) ids[c] = near[c].id;
}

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
struct PolicyEvent {
  double instant;
  int kind;  // 0 = sense, 1 = update (sense first at equal instants)
  int robot;
};

/// Scratch of one chunk of robots (a contiguous id range) of the threaded step: what the
/// chunk's per-robot work writes that is not a per-robot column. Chunk c is worked by one task
/// at a time, whichever thread runs it, so the chunk's results do not depend on the thread.
struct StepChunk {
  OrcaScratch orca;               // ORCA's half-planes of the current robot
  std::vector<Near> near;         // one robot's movement list with distances (longest list)
  std::vector<double> select_d2;  // one Verlet segment's squared anchor distances
  std::vector<int> query;         // one index query's answer
  // Threaded rebuild only: the chunk's Verlet and movement segments, CSR with offsets
  // relative to the chunk, before they are copied into the shared arrays.
  std::vector<int> verlet, moves;
  // Threaded step only: the policy instants due in the chunk's share of Impl::phase_order, in
  // that order, before they are concatenated in chunk order (run_policy_instants()).
  std::vector<PolicyEvent> events;
  std::size_t pair_begin = 0;  // the chunk writes its contact candidates from pairs[pair_begin]
  std::size_t pair_count = 0;  // ... this many
  std::size_t longest = 0;     // longest Verlet segment of the chunk's robots
  std::size_t offset = 0;      // the chunk's first entry in the shared array being assembled
};
}  // namespace

struct Simulation::Impl {
  Impl(const SimulationParams& p, std::size_t n)
      : index(make_neighbour_index(p.neighbour_backend)), detector(p.convergence, 0, n) {}

  // Threads inside the step (set_threads()). The robots are split into `chunks` contiguous id
  // ranges of equal size (chunk_begin()); every parallel pass hands chunk c its own range and
  // its own StepChunk, reads the current columns and writes only its robots' entries of the
  // next-step columns; whatever is gathered across chunks (contact candidates, Verlet and
  // movement lists) is concatenated in chunk order, which is robot order. The bits therefore
  // do not depend on the number of chunks (core/README.md, "Determinism").
  std::size_t chunks = 1;
  std::vector<StepChunk> chunk;            // (chunks) scratch
  std::unique_ptr<tbb::task_arena> arena;  // chunks > 1 only
  std::size_t chunk_begin(std::size_t c, std::size_t n) const { return n * c / chunks; }
  /// Runs f(c) for every chunk: in this thread with one chunk, else one task per chunk in the
  /// run's arena. Each chunk is its own task (simple partitioner, grain 1), so an idle thread
  /// takes the next chunk whoever was meant to: work stealing decides only who runs a chunk,
  /// never what it computes.
  template <class F>
  void for_chunks(F&& f) {
    if (chunks == 1) {
      f(std::size_t{0});
      return;
    }
    arena->execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, chunks, 1),
          [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t c = range.begin(); c != range.end(); ++c) f(c);
          },
          tbb::simple_partitioner());
    });
  }
  /// Concatenates the chunks' staged segments (StepChunk::*staged, offsets relative to the
  /// chunk in start[r]) into `ids` in chunk order and makes start[0 .. n] absolute.
  void gather_segments(std::vector<int>& ids, std::vector<std::uint32_t>& start,
                       std::vector<int> StepChunk::*staged, std::size_t n) {
    std::size_t total = 0;
    for (StepChunk& k : chunk) {
      k.offset = total;
      total += (k.*staged).size();
    }
    ids.resize(total);  // within the reserved capacity unless beyond the packing bound
    for_chunks([&](std::size_t c) {
      const StepChunk& k = chunk[c];
      const std::vector<int>& from = k.*staged;
      std::copy(from.begin(), from.end(), ids.begin() + static_cast<std::ptrdiff_t>(k.offset));
      const auto shift = static_cast<std::uint32_t>(k.offset);
      for (std::size_t r = chunk_begin(c, n), end = chunk_begin(c + 1, n); r < end; ++r)
        start[r] += shift;
    });
    start[n] = static_cast<std::uint32_t>(total);
  }

  std::unique_ptr<NeighbourIndex> index;
  // Verlet lists in CSR form: robot r's candidates are ids[start[r] .. start[r+1]), in the
  // index's order after a rebuild and by (distance, id) after each of r's sensing instants
  // (sort_sensing_list()).
  std::vector<std::uint32_t> verlet_start;
  std::vector<int> verlet_ids;
  // Movement lists, also CSR: robot r's movement candidates are move_ids[move_start[r] ..
  // move_start[r + 1]), the entries of its Verlet segment that can be among its ORCA neighbours
  // or contact candidates before the next rebuild (build_movement_lists() says why), in the
  // Verlet segment's order after a rebuild and by (distance, id) after every movement step.
  std::vector<std::uint32_t> move_start, previous_move_start;
  std::vector<int> move_ids, previous_move_ids;  // previous_*: the lists of the last rebuild
  bool have_move_lists = false;
  bool senses = false;  // the policy senses (sensing radius > 0): keep the Verlet order for it
  // (robots) step count at which r's Verlet segment was last sorted (-1: not since a rebuild)
  std::vector<long> sensing_sorted_at;
  // (robots) step count of r's latest sensing instant (-1: none since a rebuild). The sort of
  // that instant (sort_sensing_list) waits for the policy's first neighbours_within(r): a
  // policy that senses nothing for r then (the local method for a robot outside the formation)
  // costs no sort. Bits: the Verlet segment's order reaches nothing but neighbours_within,
  // whose answers are in (distance, id) order either way, and the next rebuild starts from the
  // index's order again.
  std::vector<long> sensing_due_at;
  std::vector<double> anchor_x, anchor_y;  // positions at the last rebuild
  double verlet_radius = 0.0;              // query radius used (reach + skin)
  double reach = 0.0;                      // largest exact query radius allowed
  double sensing_sq = 0.0;                 // the policy's sensing radius squared [m^2]

  // Movement scratch (reused every step).
  double max_radius = 0.0;      // largest robot radius [m]
  bool uniform_radius = false;  // every robot has radius[0] (radii are set once, at construction)
  std::size_t pair_count = 0;   // contact candidates in pairs[0 .. pair_count)
  std::vector<Near> near;       // sort_sensing_list's: one robot's Verlet candidates (longest list)
  // (robots) the movement step's packed copy of x, y, vx, vy, written at the start of every
  // move_robots() when the swarm has at least packed_min_robots robots (empty otherwise). Why:
  // movement lists name neighbours in no memory order, and beyond the L2 cache every
  // neighbour read from four columns was four cache misses (a 50,000-robot run spent ~75 % of
  // the movement pass's samples on those loads, perf; docs/notes/2026-12-25-scale.md).
  std::vector<Kinematics> kin;
  std::size_t packed_min_robots = kPackedMinRobots;
  bool kin_current = false;  // kin holds the current columns (from pack() to the integration)
  /// Copies x, y, vx, vy into kin, chunk by chunk; kin is then complete before anyone reads it.
  void pack(const SwarmState& s) {
    const std::size_t n = s.size();
    kin.resize(n);  // once: the size never changes
    for_chunks([this, &s, n](std::size_t c) {
      Kinematics* const out = kin.data();
      for (std::size_t r = chunk_begin(c, n), e = chunk_begin(c + 1, n); r < e; ++r)
        out[r] = {s.x[r], s.y[r], s.vx[r], s.vy[r]};
    });
    kin_current = true;
  }
  std::vector<double> next_speed, next_turn;
  // The drive and the arc as passes over the robots (issue 14): per robot the products of
  // Eq. 2.11 (|v_cf|, dot and det with the heading), then every heading error in one det_atan2
  // pass, the controls and end headings, every end direction in one det_sincos pass.
  // Columns (robots), all written by move_robots() and read in the same step:
  // err_speed, err_along, err_across [m/s]; theta, end_heading [rad]; end_sin, end_cos [-].
  std::vector<double> err_speed, err_along, err_across, theta, end_heading, end_sin, end_cos;
  // The robots whose turn this step is below 1e-9 rad but not zero move along the chord, whose
  // direction is the sincos of the mid heading (integrate_unicycle_directed): robots settling on
  // their places, every step. Their ids and mid headings are gathered, their sincos taken in one
  // det_sincos pass (as scalar calls, 2.7 % of `reproduce`), and scattered to chord_cos/sin.
  std::vector<int> chord_ids;
  std::vector<double> chord_heading, chord_sin, chord_cos;  // (robots; the first `chords` used)
  std::vector<double> chord_x, chord_y;  // (robots) the chord direction, chord robots only
  std::vector<double> pref_x, pref_y;    // (robots) v_pref of Eq. 2.10 [m/s], written per step
  // (robots) 1: try ORCA's feasibility certificate first (ORCA returned v_pref last time).
  std::vector<std::uint8_t> try_certificate;
  std::vector<CandidatePair> pairs;
  std::vector<std::uint64_t> touching, touching_prev;

  // Schedules.
  std::vector<double> next_sense_s;
  std::vector<int> phase_order;  // (robots) ids by (schedule phase, id)
  std::vector<PolicyEvent> events;

  ConvergenceDetector detector;
  bool finished = false;

  // Metrics.
  long contacts = 0;
  long goal_changes = 0;
  double deepest = 0.0;
  double residual = 0.0;

  // Injected faults (faults.hpp); all empty / off in a fault-free run.
  bool robot_faults = false;         // remove, stop or join configured
  bool dropout = false;              // dropout_probability > 0
  std::uint64_t dropout_seed = 0;    // key of the counter-based dropout hash
  std::vector<std::uint8_t> active;  // (robots) in the world: not removed, joined [robot_faults]
  std::vector<std::uint8_t> part;    // (robots) takes part in policy and formation
  std::vector<std::uint8_t> still;   // (robots) does not move: !active or stopped
  std::vector<std::uint8_t> fixed;   // (robots) stopped: a static obstacle for the physics
  std::vector<std::uint64_t> sense_tick;  // (robots) sensing instants so far [dropout]
  std::vector<int> fault_ids[3];          // robots of each fault: 0 remove, 1 stop, 2 join
  bool pending[3] = {false, false, false};
  double fault_time = std::numeric_limits<double>::quiet_NaN();
  double first_convergence = std::numeric_limits<double>::quiet_NaN();

  // Moving formation (motion.hpp); all off / empty without motion.
  bool motion = false;          // params.motion.any()
  bool motion_started = false;  // the schedule runs (or has run)
  bool motion_done = false;     // the schedule has reached its end
  double motion_start = std::numeric_limits<double>::quiet_NaN();  // [s]
  double motion_length = 0.0;                                      // duration of the motion [s]
  FormationDef motion_base;                  // the formation when the motion started
  FormationDef moving;                       // motion_base at the current pose (reused)
  long error_every = 1;                      // steps between formation-error samples
  std::vector<FormationErrorSample> errors;  // reserved once: never grows in the loop

  // Reorganisation (reorganise.hpp); off without one.
  bool reorganise = false;   // params.reorganise.any()
  bool reorganised = false;  // the change has happened
  double reorganise_time = std::numeric_limits<double>::quiet_NaN();
  InitialConfiguration reorganise_at;

  // Recorder.
  double record_period = 0.0;
  double next_record = 0.0;
  std::vector<double> record_times;
  std::size_t next_record_time = 0;
  std::vector<TrajectoryFrame> frames;

  // Observer (observe()).
  std::function<void(const Simulation&)> observer;
  long observe_every = 0;
  long last_observed = -1;  // step count of the last observer call
};

Simulation::Simulation(const FormationSpace& formation, const SimulationParams& params,
                       const InitialConfiguration& initial, GoalPolicy& policy, std::uint64_t seed)
    : formation_(formation), params_(params), policy_(policy) {
  params_.orca.time_step_s = 1.0 / params_.physics_rate_hz;
  params_.validate();
  dt_ = 1.0 / params_.physics_rate_hz;
  const std::size_t n = initial.positions.size();
  if (!initial.headings.empty() && initial.headings.size() != n)
    throw std::invalid_argument(
        "initial configuration: " + std::to_string(initial.headings.size()) + " headings for " +
        std::to_string(n) + " robots");
  state_.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    const Vec2 p = initial.positions[r];
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw std::invalid_argument("initial configuration: robot " + std::to_string(r) +
                                  " has a non-finite position");
    state_.x[r] = p.x;
    state_.y[r] = p.y;
    state_.heading[r] = wrap_angle(initial.headings.empty() ? 0.0 : initial.headings[r]);
    if (!std::isfinite(state_.heading[r]))
      throw std::invalid_argument("initial configuration: robot " + std::to_string(r) +
                                  " has a non-finite heading");
    const SinCos h = det_sincos(state_.heading[r]);
    state_.heading_cos[r] = h.cos;
    state_.heading_sin[r] = h.sin;
    state_.radius[r] = params_.robot_radius_m;
  }
  if (params_.reorganise.any())  // the formation after the change must be valid too (validate())
    (void)FormationSpace(
        reorganised_formation(formation_.def(), params_.reorganise, static_cast<long>(n)));
  impl_ = std::make_unique<Impl>(params_, n);
  impl_->detector = ConvergenceDetector(params_.convergence, formation_.columns(), n);
  Impl& m = *impl_;
  for (double rad : state_.radius) m.max_radius = std::max(m.max_radius, rad);
  m.uniform_radius = n > 0 && std::all_of(state_.radius.begin(), state_.radius.end(),
                                          [&](double rad) { return rad == state_.radius[0]; });
  const double sensing = policy_.sensing_radius();
  if (!(sensing >= 0.0) || !std::isfinite(sensing))
    throw std::invalid_argument("policy sensing radius must be finite and >= 0");
  m.reach = std::max(params_.orca_neighbour_distance_m, sensing);
  m.senses = sensing > 0.0;
  m.sensing_sq = sensing * sensing;
  m.verlet_radius = m.reach + params_.verlet_skin_m;
  // Per-robot schedule phases: the thesis's run-to-run noise came from the timing of each
  // robot's update; here it is a seeded, per-robot uniform phase in [0, period).
  m.next_sense_s.resize(n);
  std::vector<double> phases(n);
  for (std::size_t r = 0; r < n; ++r) {
    Rng rng(derive_seed(seed, r, seed_stream::kSchedulePhase));
    const double phase = rng.uniform01();
    phases[r] = phase;
    state_.next_update_s[r] = phase * params_.update_period_s;
    m.next_sense_s[r] = phase * params_.sensing_period_s;
  }
  // Robots in order of (phase, id): every robot's instants advance by the same period and
  // rounding is monotonic, so visiting them in this order emits a step's instants already in
  // time order (except when the step straddles the end of a period); run_policy_instants()
  // then sorts only when they are not.
  m.phase_order.resize(n);
  for (std::size_t r = 0; r < n; ++r) m.phase_order[r] = static_cast<int>(r);
  std::sort(m.phase_order.begin(), m.phase_order.end(), [&](int a, int b) {
    const double pa = phases[static_cast<std::size_t>(a)], pb = phases[static_cast<std::size_t>(b)];
    return pa < pb || (pa == pb && a < b);
  });
  // Size every scratch once.
  m.next_speed.resize(n);
  m.next_turn.resize(n);
  for (std::vector<double>* column :
       {&m.err_speed, &m.err_along, &m.err_across, &m.theta, &m.end_heading, &m.end_sin, &m.end_cos,
        &m.pref_x, &m.pref_y, &m.chord_heading, &m.chord_sin, &m.chord_cos, &m.chord_x, &m.chord_y})
    column->resize(n);
  m.chord_ids.resize(n);
  m.try_certificate.assign(n, 1);
  m.anchor_x.resize(n);
  m.anchor_y.resize(n);
  m.verlet_start.resize(n + 1);
  m.move_start.resize(n + 1);
  m.previous_move_start.resize(n + 1);
  m.sensing_sorted_at.assign(n, -1);
  m.sensing_due_at.assign(n, -1);
  m.events.reserve(2 * n);
  // Non-overlapping discs of radius r: at most (R + r)^2 / r^2 centres lie within R of a robot,
  // so these capacities are never exceeded while the physics keeps overlaps small; reserving
  // them now keeps the step loop free of heap allocation from the first step on.
  const double rad = params_.robot_radius_m;
  const auto per_robot = [&](double reach) {
    return std::min<std::size_t>(
        n, static_cast<std::size_t>(std::ceil((reach + rad) * (reach + rad) / (rad * rad))) + 1);
  };
  m.verlet_ids.reserve(n * per_robot(m.verlet_radius));
  m.move_ids.reserve(m.verlet_ids.capacity());
  m.previous_move_ids.reserve(m.verlet_ids.capacity());
  m.near.resize(per_robot(m.verlet_radius));
  m.chunk.resize(1);
  size_chunk_scratch();
  m.pairs.resize(m.verlet_ids.capacity() + 1);
  m.touching.reserve(n * per_robot(2.0 * rad + 0.05));
  m.touching_prev.reserve(n * per_robot(2.0 * rad + 0.05));
  setup_faults(seed);
  rebuild_neighbour_lists();
  PolicyContext ctx(*this);
  PolicyWriter out(state_, formation_);
  policy_.initialise(ctx, out);
  m.detector.goals_changed(state_);
  capture_frame();
  m.reorganise = params_.reorganise.any();
  if (params_.motion.any()) {
    m.motion = true;
    m.error_every = std::max(1L, std::lround(params_.sensing_period_s / dt_));
    const auto max_steps = static_cast<long>(std::ceil(params_.time_limit_s / dt_ - 1e-9));
    m.errors.reserve(static_cast<std::size_t>(max_steps / m.error_every + 2));
    sample_formation_error();
  }
}

Simulation::~Simulation() = default;

void Simulation::set_threads(int threads, std::size_t min_robots, int chunks_per_thread) {
  if (threads < 1 || threads > 1024)
    throw std::invalid_argument("Simulation::set_threads: threads = " + std::to_string(threads) +
                                " is out of range: allowed [1, 1024]");
  if (chunks_per_thread < 1 || chunks_per_thread > 64)
    throw std::invalid_argument(
        "Simulation::set_threads: chunks_per_thread = " + std::to_string(chunks_per_thread) +
        " is out of range: allowed [1, 64]");
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  const std::size_t wanted = threads == 1 ? 1
                                          : static_cast<std::size_t>(threads) *
                                                static_cast<std::size_t>(chunks_per_thread);
  const std::size_t chunks = n >= min_robots ? std::max<std::size_t>(1, std::min(wanted, n)) : 1;
  const int arena_threads = static_cast<int>(std::min<std::size_t>(threads, chunks));
  if (chunks == m.chunks && (chunks == 1 || m.arena->max_concurrency() == arena_threads)) return;
  m.arena.reset();
  m.chunks = chunks;
  m.chunk.resize(chunks);
  if (chunks > 1) m.arena = std::make_unique<tbb::task_arena>(arena_threads);
  size_chunk_scratch();
}

std::size_t Simulation::step_chunks() const { return impl_->chunks; }

void Simulation::set_packed_min_robots(std::size_t min_robots) {
  impl_->packed_min_robots = min_robots;
}

void Simulation::size_chunk_scratch() {
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  // The constructor's packing bound on a Verlet segment's length (see there).
  const double rad = params_.robot_radius_m;
  const double reach = m.verlet_radius + rad;
  const std::size_t bound = std::min<std::size_t>(
      n, static_cast<std::size_t>(std::ceil(reach * reach / (rad * rad))) + 1);
  const std::size_t longest = std::max(bound, m.near.size());
  for (std::size_t c = 0; c < m.chunks; ++c) {
    StepChunk& k = m.chunk[c];
    k.orca.reserve(static_cast<std::size_t>(params_.orca_max_neighbours));
    if (k.near.size() < longest) k.near.resize(longest);
    if (k.select_d2.size() < longest) k.select_d2.resize(longest);
    // Absent robots (faults) stay in the index: a query may then return any robot.
    k.query.reserve(m.robot_faults ? n + 1 : bound + 1);
    if (m.chunks > 1) {
      const std::size_t robots = m.chunk_begin(c + 1, n) - m.chunk_begin(c, n);
      k.verlet.reserve(robots * bound);
      k.moves.reserve(robots * bound);
      k.events.reserve(2 * robots);  // at most a sensing and an update instant per robot
    }
  }
}

void Simulation::record_trajectory(double period_s) {
  impl_->record_period = period_s;
  impl_->next_record = time() + period_s;
}

void Simulation::record_at(std::vector<double> times_s) {
  std::sort(times_s.begin(), times_s.end());
  impl_->record_times = std::move(times_s);
  impl_->next_record_time = 0;
  while (impl_->next_record_time < impl_->record_times.size() &&
         impl_->record_times[impl_->next_record_time] <= time())
    ++impl_->next_record_time;
}

void Simulation::observe(long every_steps, std::function<void(const Simulation&)> observer) {
  if (every_steps < 1)
    throw std::invalid_argument("Simulation::observe: every_steps must be >= 1, got " +
                                std::to_string(every_steps));
  impl_->observer = std::move(observer);
  impl_->observe_every = every_steps;
  impl_->last_observed = step_count_;
  impl_->observer(*this);
}

void Simulation::capture_frame() {
  TrajectoryFrame f;
  f.time_s = time();
  const std::size_t n = state_.size();
  f.positions.resize(n);
  f.goals.resize(n);
  f.headings = state_.heading;
  for (std::size_t r = 0; r < n; ++r) {
    f.positions[r] = state_.position(r);
    f.goals[r] = state_.goal(r);
  }
  impl_->frames.push_back(std::move(f));
}

void Simulation::rebuild_neighbour_lists() {
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  m.index->build(state_.x, state_.y, m.verlet_radius);
  const std::uint8_t* const active = m.robot_faults ? m.active.data() : nullptr;
  // Every chunk queries the (read-only) index for its robots: with one chunk straight into
  // verlet_ids, with more into the chunk's own array, concatenated in chunk order afterwards
  // (gather_segments), so the lists are the same for any number of chunks.
  const bool staged = m.chunks > 1;
  if (!staged) m.verlet_ids.clear();
  m.for_chunks([this, &m, n, active, staged](std::size_t c) {
    StepChunk& k = m.chunk[c];
    std::vector<int>& out = staged ? k.verlet : m.verlet_ids;
    if (staged) out.clear();
    std::size_t longest = 0;
    for (std::size_t r = m.chunk_begin(c, n), end = m.chunk_begin(c + 1, n); r < end; ++r) {
      const std::size_t first = out.size();
      m.verlet_start[r] = static_cast<std::uint32_t>(first);
      m.anchor_x[r] = state_.x[r];
      m.anchor_y[r] = state_.y[r];
      if (active && !active[r]) continue;  // absent robots neither see nor are seen
      // Unordered: the movement step sorts each segment by (distance, id) before any use.
      m.index->query_radius_unordered(state_.position(r), m.verlet_radius, k.query);
      if (active) {
        for (int id : k.query)
          if (id != static_cast<int>(r) && active[id]) out.push_back(id);
      } else {
        for (int id : k.query)
          if (id != static_cast<int>(r)) out.push_back(id);
      }
      longest = std::max(longest, out.size() - first);
    }
    k.longest = longest;
  });
  if (staged)
    m.gather_segments(m.verlet_ids, m.verlet_start, &StepChunk::verlet, n);
  else
    m.verlet_start[n] = static_cast<std::uint32_t>(m.verlet_ids.size());
  std::fill(m.sensing_sorted_at.begin(), m.sensing_sorted_at.end(), -1L);
  std::fill(m.sensing_due_at.begin(), m.sensing_due_at.end(), -1L);
  std::size_t longest = 0;
  for (const StepChunk& k : m.chunk) longest = std::max(longest, k.longest);
  if (longest > m.near.size()) m.near.resize(longest);  // only beyond the packing bound
  for (StepChunk& k : m.chunk) {
    if (longest > k.near.size()) k.near.resize(longest);
    if (longest > k.select_d2.size()) k.select_d2.resize(longest);
  }
  build_movement_lists();
  if (m.verlet_ids.size() + 1 > m.pairs.size()) m.pairs.resize(m.verlet_ids.size() + 1);
}

double Simulation::contact_margin_m() const {
  // No robot moves more than v_max dt in a step, so a pair within kContactMargin after the move
  // was within this before it.
  return kContactMargin + 2.0 * params_.orca.max_speed_mps * dt_ * (1.0 + 1e-9) + 1e-12;
}

void Simulation::build_movement_lists() {
  // Why a movement list may leave out most of a Verlet segment. Until the next rebuild no robot
  // is more than h = skin / 2 from its anchor (step() rebuilds as soon as one is). Let D_k be
  // r's distance at the anchors to its k-th nearest Verlet entry (k = orca_max_neighbours).
  // Those k robots stay within D_k + 2 h of r, so r's k nearest at any step are within
  // D_k + 2 h, hence were within D_k + 4 h = D_k + 2 skin at the anchors. A contact candidate
  // (r_r + r_j + margin apart before a move) was within 2 r_max + margin + skin. Every robot
  // the ORCA neighbourhood (the k nearest within the ORCA distance, ties by id) or the contact
  // pairs can take is therefore in the list of entries within
  //   rho = max(D_k + 2 skin, 2 r_max + margin + skin),
  // and both are computed from the list exactly as from the whole segment: the same robots in
  // the same (distance, id) order, and the pairs in the order the whole segment, kept in the
  // same order, would give them (the list is its subsequence). In a crowd this drops a third of the
  // entries the movement step scans (formation-200: 20.6 -> 14.2 on average); in a sparse
  // swarm or with fewer than k entries rho reaches the Verlet radius and nothing is dropped.
  // D_k need not be exact: any k distinct robots of the segment bound it from above by their
  // largest distance. The previous movement list's first k entries, r's k nearest at the last
  // step, give a bound that is almost always exact at O(k) cost; the first build (no previous
  // list) and runs with faults (a robot of that list may have left) select D_k instead.
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  const auto k = static_cast<std::size_t>(params_.orca_max_neighbours);
  const double skin = params_.verlet_skin_m;
  const double contact_rho = 2.0 * m.max_radius + contact_margin_m() + skin;
  std::swap(m.move_ids, m.previous_move_ids);
  std::swap(m.move_start, m.previous_move_start);
  const bool previous = m.have_move_lists && !m.robot_faults;
  // Per chunk, as the Verlet lists in rebuild_neighbour_lists(): each robot reads its own
  // Verlet segment and its own previous list and appends its movement list. (The scalars are
  // captured by value: by reference every use was a load through the closure.)
  const bool staged = m.chunks > 1;
  if (!staged) m.move_ids.clear();
  m.for_chunks([this, &m, n, k, skin, contact_rho, previous, staged](std::size_t chunk) {
    const double* const xs = state_.x.data();
    const double* const ys = state_.y.data();
    const auto dist_sq = [xs, ys](std::size_t r, int id) {
      const double dx = xs[static_cast<std::size_t>(id)] - xs[r];
      const double dy = ys[static_cast<std::size_t>(id)] - ys[r];
      return dx * dx + dy * dy;
    };
    StepChunk& scratch = m.chunk[chunk];
    std::vector<int>& out = staged ? scratch.moves : m.move_ids;
    if (staged) out.clear();
    for (std::size_t r = m.chunk_begin(chunk, n), end = m.chunk_begin(chunk + 1, n); r < end; ++r) {
      m.move_start[r] = static_cast<std::uint32_t>(out.size());
      const std::uint32_t seg = m.verlet_start[r];
      const std::size_t len = m.verlet_start[r + 1] - seg;
      const int* const ids = m.verlet_ids.data() + seg;
      if (len <= k) {  // every entry may be an ORCA neighbour
        out.insert(out.end(), ids, ids + len);
        continue;
      }
      double dk_sq = std::numeric_limits<double>::infinity();
      if (previous && m.previous_move_start[r + 1] - m.previous_move_start[r] >= k) {
        const int* const old = m.previous_move_ids.data() + m.previous_move_start[r];
        dk_sq = 0.0;
        for (std::size_t c = 0; c < k; ++c) dk_sq = std::max(dk_sq, dist_sq(r, old[c]));
      } else {
        double* const d2 = scratch.select_d2.data();
        for (std::size_t c = 0; c < len; ++c) d2[c] = dist_sq(r, ids[c]);
        std::nth_element(d2, d2 + (k - 1), d2 + len);
        dk_sq = d2[k - 1];
      }
      const double rho = std::max(std::sqrt(dk_sq) + 2.0 * skin, contact_rho);
      if (rho >= m.verlet_radius) {
        out.insert(out.end(), ids, ids + len);
        continue;
      }
      // A relative 1e-9 more than rho: far above the rounding of these distances.
      const double rho_sq = rho * rho * (1.0 + 1e-9);
      for (std::size_t c = 0; c < len; ++c)
        if (dist_sq(r, ids[c]) <= rho_sq) out.push_back(ids[c]);
    }
  });
  m.have_move_lists = true;
  if (staged)
    m.gather_segments(m.move_ids, m.move_start, &StepChunk::moves, n);
  else
    m.move_start[n] = static_cast<std::uint32_t>(m.move_ids.size());
}

void Simulation::sort_sensing_list(std::size_t r) const {
  // Logically const: it reorders r's Verlet segment, which changes no answer (see
  // Impl::sensing_due_at); called from neighbours_within at r's sensing instant.
  Impl& m = *impl_;
  m.sensing_sorted_at[r] = step_count_;
  const std::uint32_t seg = m.verlet_start[r];
  const std::size_t len = m.verlet_start[r + 1] - seg;
  int* const ids = m.verlet_ids.data() + seg;
  // Neighbour reads from the packed copy when it is current (the same values; Impl::kin).
  const std::size_t stride = m.kin_current ? 4 : 1;
  const double* const xs = m.kin_current ? &m.kin.data()->x : state_.x.data();
  const double* const ys = m.kin_current ? &m.kin.data()->y : state_.y.data();
  const double px = state_.x[r], py = state_.y[r];
  if (len > kRankSortMax) {  // beyond the packing bound's usual lists: sort all of it
    if (m.kin_current)
      sort_by_distance<4>(ids, len, xs, ys, px, py, m.near.data());
    else
      sort_by_distance<1>(ids, len, xs, ys, px, py, m.near.data());
    return;
  }
  // The policy reads only the robots within its sensing radius, nearest first
  // (neighbours_within): those go to the front in (distance, id) order, the rest follow in
  // their old order. In a crowd a third or more of the list lies beyond that radius (the
  // list's radius is the ORCA distance plus the skin), so the rank pass sorts fewer entries.
  // One branch-free pass splits the list and tells whether the front is already sorted and
  // a prefix (most lists at most instants: 12 steps since r's last instant).
  alignas(16) double d2[kRankSortMax + 1];
  alignas(16) double idd[kRankSortMax + 1];
  Near* const beyond = m.near.data();
  std::size_t in = 0, out = 0;
  bool changed = false;
  double last_d2 = -1.0;
  int last_id = -1;
  for (std::size_t c = 0; c < len; ++c) {
    const int id = ids[c];
    const double dx = xs[stride * static_cast<std::size_t>(id)] - px;
    const double dy = ys[stride * static_cast<std::size_t>(id)] - py;
    const double e = dx * dx + dy * dy;
    const bool inside = e <= m.sensing_sq;
    d2[in] = e;
    idd[in] = static_cast<double>(id);
    beyond[out].id = id;
    // Inside after an outside entry, or before the last inside one in (distance, id) order.
    changed |= inside & ((out > 0) | (e < last_d2) | ((e == last_d2) & (id < last_id)));
    last_d2 = inside ? e : last_d2;
    last_id = inside ? id : last_id;
    in += inside ? 1 : 0;
    out += inside ? 0 : 1;
  }
  if (!changed) return;
  rank_by_distance(ids, in, d2, idd);
  for (std::size_t q = 0; q < out; ++q) ids[in + q] = beyond[q].id;
}

void Simulation::neighbours_within(int r, double radius_m, std::vector<int>& out) const {
  const Impl& m = *impl_;
  if (radius_m > m.reach * (1.0 + 1e-12))
    throw std::invalid_argument("neighbours_within: radius " + std::to_string(radius_m) +
                                " m exceeds the policy's sensing radius " +
                                std::to_string(m.reach) + " m");
  out.clear();
  const auto rr = static_cast<std::size_t>(r);
  const double r2 = radius_m * radius_m;
  const double px = state_.x[rr], py = state_.y[rr];
  // Sorted at this step (r's sensing instant, sort_sensing_list()): the robots within the
  // sensing radius, and so within any radius up to it, are a prefix of the segment, already
  // in (distance, id) order.
  if (m.sensing_due_at[rr] == step_count_ && m.sensing_sorted_at[rr] != step_count_)
    sort_sensing_list(rr);  // r's sensing instant: its first query sorts the list
  const bool sorted = m.sensing_sorted_at[rr] == step_count_ && r2 <= m.sensing_sq;
  const std::uint32_t seg = m.verlet_start[rr];
  const std::size_t len = m.verlet_start[rr + 1] - seg;
  bool in_order = sorted;
  if (!sorted && len <= kRankSortMax) {
    // Any other caller (not at r's sensing instant): the entries within the radius, checked
    // for order in the same branch-free pass (often still in order since r's last instant),
    // and sorted (order_by_distance) only if not.
    alignas(16) double d2[kRankSortMax + 1];
    alignas(16) double idd[kRankSortMax + 1];
    std::size_t in = 0;
    bool unordered = false;
    double last_d2 = -1.0;
    int last_id = -1;
    for (std::size_t c = 0; c < len; ++c) {
      const int id = m.verlet_ids[seg + c];
      const double dx = state_.x[static_cast<std::size_t>(id)] - px;
      const double dy = state_.y[static_cast<std::size_t>(id)] - py;
      const double e = dx * dx + dy * dy;
      const bool inside = e <= r2;
      d2[in] = e;
      idd[in] = static_cast<double>(id);
      unordered |= inside & ((e < last_d2) | ((e == last_d2) & (id < last_id)));
      last_d2 = inside ? e : last_d2;
      last_id = inside ? id : last_id;
      in += inside ? 1 : 0;
    }
    out.resize(in);
    if (unordered) {
      order_by_distance(out.data(), in, d2, idd);
    } else {
      for (std::size_t c = 0; c < in; ++c) out[c] = static_cast<int>(idd[c]);
    }
    in_order = true;
  } else {
    for (std::size_t c = 0; c < len; ++c) {
      const int id = m.verlet_ids[seg + c];
      const double dx = state_.x[static_cast<std::size_t>(id)] - px;
      const double dy = state_.y[static_cast<std::size_t>(id)] - py;
      if (dx * dx + dy * dy <= r2)
        out.push_back(id);
      else if (sorted)
        break;
    }
  }
  if (m.robot_faults || m.dropout) {  // what the faults let r see (faults.hpp)
    const std::uint64_t tick = m.dropout ? m.sense_tick[rr] : 0;
    const double p = params_.faults.dropout_probability;
    std::size_t kept = 0;
    for (const int id : out) {
      if (m.robot_faults && !m.part[static_cast<std::size_t>(id)]) continue;
      if (m.dropout && observation_lost(m.dropout_seed, r, id, tick, p)) continue;
      out[kept++] = id;
    }
    out.resize(kept);  // shrinks: no allocation
  }
  auto d2 = [&](int id) {
    const double dx = state_.x[static_cast<std::size_t>(id)] - px;
    const double dy = state_.y[static_cast<std::size_t>(id)] - py;
    return dx * dx + dy * dy;
  };
  const auto nearer = [&](int a, int b) {
    const double da = d2(a), db = d2(b);
    return da < db || (da == db && a < b);
  };
  // A list longer than the rank pass takes, off r's sensing instant: sorted here.
  if (!in_order && !std::is_sorted(out.begin(), out.end(), nearer))
    std::sort(out.begin(), out.end(), nearer);
}

void Simulation::run_policy_instants() {
  Impl& m = *impl_;
  const double t = time();
  const double due = t + 1e-9 * dt_;
  m.events.clear();
  // Robots that do not take part (faults) keep their schedule's phase but get no instants.
  const std::uint8_t* const part = m.robot_faults ? m.part.data() : nullptr;
  // The due instants in phase order. Threaded, chunk c walks its share of phase_order (a
  // permutation: each robot's schedule is written by one chunk) into its own list, and the
  // lists are concatenated in chunk order: the same events in the same order as one walk. (The
  // walk reads two columns in phase order, i.e. at random ids: 6 % of a 10,000-robot step's
  // samples when it was sequential, perf; docs/notes/2026-12-25-scale.md.)
  const std::size_t n = m.phase_order.size();
  m.for_chunks([this, &m, n, due, part](std::size_t chunk) {
    std::vector<PolicyEvent>& events = m.chunks > 1 ? m.chunk[chunk].events : m.events;
    if (m.chunks > 1) events.clear();
    const double sensing_period = params_.sensing_period_s;
    const double update_period = params_.update_period_s;
    double* const next_sense = m.next_sense_s.data();
    double* const next_update = state_.next_update_s.data();
    const int* const order = m.phase_order.data();
    for (std::size_t k = m.chunk_begin(chunk, n), e = m.chunk_begin(chunk + 1, n); k < e; ++k) {
      const auto r = static_cast<std::size_t>(order[k]);
      if (next_sense[r] <= due) {
        if (!part || part[r]) events.push_back({next_sense[r], 0, static_cast<int>(r)});
        next_sense[r] += sensing_period;
      }
      if (next_update[r] <= due) {
        if (!part || part[r]) events.push_back({next_update[r], 1, static_cast<int>(r)});
        next_update[r] += update_period;
      }
    }
  });
  if (m.chunks > 1)
    for (const StepChunk& k : m.chunk)
      m.events.insert(m.events.end(), k.events.begin(), k.events.end());
  if (m.events.empty()) return;
  const auto earlier = [](const PolicyEvent& a, const PolicyEvent& b) {
    if (a.instant != b.instant) return a.instant < b.instant;
    if (a.kind != b.kind) return a.kind < b.kind;
    return a.robot < b.robot;
  };
  if (!std::is_sorted(m.events.begin(), m.events.end(), earlier))
    std::sort(m.events.begin(), m.events.end(), earlier);
  PolicyContext ctx(*this);
  PolicyWriter out(state_, formation_);
  bool changed = false;
  bool any_update = false;
  for (const PolicyEvent& e : m.events) {
    if (e.kind == 0) {
      if (m.dropout) ++m.sense_tick[static_cast<std::size_t>(e.robot)];
      if (m.senses) m.sensing_due_at[static_cast<std::size_t>(e.robot)] = step_count_;
      policy_.sense(e.robot, ctx);
    } else {
      any_update = true;
      const auto r = static_cast<std::size_t>(e.robot);
      const int gi = state_.goal_i[r], gj = state_.goal_j[r];
      out.set_updating(e.robot);
      policy_.update(e.robot, ctx, out);
      if (state_.goal_i[r] != gi || state_.goal_j[r] != gj) {
        changed = true;
        ++m.goal_changes;
      }
    }
  }
  if (any_update) {
    out.set_updating(-1);
    policy_.end_of_updates(ctx, out);
  }
  // A pairwise agreement (policy.hpp) may change another robot's place in an update.
  if (out.other_goal_changes() > 0) {
    changed = true;
    m.goal_changes += out.other_goal_changes();
  }
  if (changed) m.detector.goals_changed(state_);
}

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
    const double* const vxs = state_.vx.data();
    const double* const vys = state_.vy.data();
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
        continue;
      }
      const std::size_t found = std::min(within, max_k);
      // ORCA reads the neighbours from the columns: copying them into OrcaNeighbour structs
      // first cost 16 % of this function's samples at formation-200 (perf). Most robots keep
      // v_pref (87 % of the campaign's calls); a multiply-only certificate proves that for most
      // of them (orca_kernel.hpp), and the half-planes and the LP, which would return v_pref bit
      // for bit, are skipped.
      const std::span<const int> orca_ids(ids + seg, found);
      const Vec2 velocity = state_.velocity(r);
      const double radius = state_.radius[r];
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
                                                    params_.orca, scratch.orca);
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
                                               params_.orca, scratch.orca);
          try_certificate[r] = v_cf.x == v_pref.x && v_cf.y == v_pref.y;
        }
      }
      const HeadingError e =
          heading_error_of(v_cf, Vec2{state_.heading_cos[r], state_.heading_sin[r]});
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
  m.for_chunks(integrate_chunk);
  m.pair_count = pair_count;
}

void Simulation::step() {
  Impl& m = *impl_;
  if (m.finished) return;
  if (m.robot_faults) apply_due_faults();
  if (m.motion) advance_motion();
  if (m.reorganise && !m.reorganised && !params_.reorganise.at_convergence &&
      params_.reorganise.at_s <= time() + 1e-9 * dt_)
    apply_reorganise();
  // From here to the integration in move_robots() no position or velocity changes (the policy
  // writes goals only): the sensing sorts and the movement pass read the packed copy.
  if (state_.size() >= m.packed_min_robots) m.pack(state_);
  run_policy_instants();
  move_robots();
  // Physics: separate overlapping discs among Verlet pairs near contact.
  const std::size_t n = state_.size();
  // Physics: separate overlapping discs among the contact candidates of move_robots().
  const std::span<const CandidatePair> contact_pairs(m.pairs.data(), m.pair_count);
  // Contacts: pairs touching now that did not touch in the previous step. The touching pairs
  // come from the resolution's final measurement, which visits the same pairs anyway.
  const OverlapStats stats = resolve_overlaps(
      state_.x, state_.y, state_.radius, contact_pairs, params_.physics,
      m.robot_faults ? std::span<const std::uint8_t>(m.fixed) : std::span<const std::uint8_t>(),
      &m.touching);
  m.deepest = std::max(m.deepest, stats.deepest_before_m);
  m.residual = std::max(m.residual, stats.deepest_after_m);
  // Sorted pair keys: a merge walk with the previous step's list counts the new ones.
  std::sort(m.touching.begin(), m.touching.end());
  std::size_t a = 0;
  for (std::uint64_t key : m.touching) {
    while (a < m.touching_prev.size() && m.touching_prev[a] < key) ++a;
    if (a == m.touching_prev.size() || m.touching_prev[a] != key) ++m.contacts;
  }
  std::swap(m.touching, m.touching_prev);
  ++step_count_;
  // Verlet lists stay exact while every robot has moved at most skin/2 since the last build.
  const double half_skin2 = 0.25 * params_.verlet_skin_m * params_.verlet_skin_m;
  for (std::size_t r = 0; r < n; ++r) {
    const double dx = state_.x[r] - m.anchor_x[r], dy = state_.y[r] - m.anchor_y[r];
    if (dx * dx + dy * dy > half_skin2) {
      rebuild_neighbour_lists();
      break;
    }
  }
  const double t = time();
  if (m.motion) {
    if (step_count_ % m.error_every == 0) sample_formation_error();
    // The run cannot end before the motion has run (a pending or running motion, as a pending
    // timed fault); waiting for the first convergence, the detector runs to find it.
    const bool waiting = !m.motion_started && params_.motion.start_at_convergence;
    if ((waiting || m.motion_done) && m.detector.observe(state_, t, policy_.settled())) {
      if (waiting && m.detector.outcome().converged()) {
        m.first_convergence = m.detector.outcome().convergence_time_s;
        start_motion();  // the run goes on; the detector starts again after the motion
      } else {
        m.finished = true;
      }
    }
  } else if (m.reorganise) {
    // As the motion: no end before the change; at the first convergence when so configured.
    const bool waiting = !m.reorganised && params_.reorganise.at_convergence;
    if ((waiting || m.reorganised) && m.detector.observe(state_, t, policy_.settled())) {
      if (waiting && m.detector.outcome().converged()) {
        m.first_convergence = m.detector.outcome().convergence_time_s;
        apply_reorganise();
      } else {
        m.finished = true;
      }
    }
  } else if (!m.robot_faults) {
    if (m.detector.observe(state_, t, policy_.settled())) m.finished = true;
  } else if (!(m.pending[0] && !params_.faults.remove_at_convergence) && !m.pending[1] &&
             !m.pending[2]) {
    // With a timed fault still to come the run cannot end (its verdict would be about robots
    // that are about to change), so the detector only runs after the last timed fault.
    if (m.detector.observe(state_, t, policy_.settled())) {
      if (m.pending[0] && m.detector.outcome().converged()) {
        m.first_convergence = m.detector.outcome().convergence_time_s;
        apply_fault(0);  // remove at convergence; the run goes on with the others
      } else {
        m.finished = true;
      }
    }
  }
  if (m.observe_every > 0 && step_count_ % m.observe_every == 0) {
    m.last_observed = step_count_;
    m.observer(*this);
  }
  if (m.record_period > 0.0 && t >= m.next_record - 1e-9 * dt_) {
    capture_frame();
    m.next_record += m.record_period;
  }
  while (m.next_record_time < m.record_times.size() &&
         m.record_times[m.next_record_time] <= t + 0.5 * dt_) {
    capture_frame();
    ++m.next_record_time;
  }
}

SimulationResult Simulation::run(const std::function<void(double)>& progress) {
  Impl& m = *impl_;
  const auto max_steps = static_cast<long>(std::ceil(params_.time_limit_s / dt_ - 1e-9));
  if (progress) {
    const long per_second = std::max(1L, std::lround(1.0 / dt_));
    while (!m.finished && step_count_ < max_steps) {
      step();
      if (step_count_ % per_second == 0) progress(time());
    }
  }
  while (!m.finished && step_count_ < max_steps) step();
  if (!m.finished) {
    m.detector.finish_at_limit(time());
    m.finished = true;
  }
  if (m.record_period > 0.0 || !m.record_times.empty()) capture_frame();
  if (m.observe_every > 0 && m.last_observed != step_count_) {
    m.last_observed = step_count_;
    m.observer(*this);
  }
  return result();
}

// ---- Injected faults (faults.hpp) --------------------------------------------------------

void Simulation::setup_faults(std::uint64_t seed) {
  Impl& m = *impl_;
  const FaultParams& f = params_.faults;
  const std::size_t n = state_.size();
  m.dropout = f.dropout_probability > 0.0;
  if (m.dropout) {
    m.dropout_seed = derive_seed(seed, seed_stream::kDropout, seed_stream::kDropoutSub);
    m.sense_tick.assign(n, 0);
  }
  m.robot_faults = f.changes_robots();
  if (!m.robot_faults) return;
  const FaultCounts counts = fault_counts(f, static_cast<int>(n));
  // A seeded permutation (Fisher-Yates on our own generator): removed, stopped, joining.
  std::vector<int> order(n);
  for (std::size_t r = 0; r < n; ++r) order[r] = static_cast<int>(r);
  Rng rng(derive_seed(seed, seed_stream::kFaultDraw, seed_stream::kFaultDrawSub));
  for (std::size_t k = n; k > 1; --k) std::swap(order[k - 1], order[rng.below(k)]);
  const int sizes[3] = {counts.removed, counts.stopped, counts.joining};
  std::size_t next = 0;
  for (int kind = 0; kind < 3; ++kind) {
    for (int k = 0; k < sizes[kind]; ++k) m.fault_ids[kind].push_back(order[next++]);
    std::sort(m.fault_ids[kind].begin(), m.fault_ids[kind].end());
    m.pending[kind] = sizes[kind] > 0;
  }
  // Removed and not-yet-joined robots stay in the spatial index at their last (start)
  // position, where active robots may now drive: a query can then return more ids than the
  // packing bound of the constructor, so its scratch gets room for every robot.
  for (StepChunk& c : m.chunk) c.query.reserve(n + 1);
  m.active.assign(n, 1);
  m.part.assign(n, 1);
  m.still.assign(n, 0);
  m.fixed.assign(n, 0);
  for (const int r : m.fault_ids[2]) {  // joining robots are absent until they join
    m.active[static_cast<std::size_t>(r)] = 0;
    m.part[static_cast<std::size_t>(r)] = 0;
    m.still[static_cast<std::size_t>(r)] = 1;
  }
  m.detector.set_participants(&m.part);
}

void Simulation::apply_due_faults() {
  Impl& m = *impl_;
  const FaultParams& f = params_.faults;
  const double due = time() + 1e-9 * dt_;
  if (m.pending[0] && !f.remove_at_convergence && f.remove_at_s <= due) apply_fault(0);
  if (m.pending[1] && f.stop_at_s <= due) apply_fault(1);
  if (m.pending[2] && f.join_at_s <= due) apply_fault(2);
}

void Simulation::apply_fault(int kind) {
  Impl& m = *impl_;
  m.pending[kind] = false;
  const double rad = params_.robot_radius_m;
  for (const int id : m.fault_ids[kind]) {
    const auto r = static_cast<std::size_t>(id);
    if (kind == 2) {
      // Enter at the initial position, or the nearest free point of a spiral around it.
      const double clear = 2.0 * rad + kContactMargin;
      const auto free_at = [&](Vec2 q) {
        for (std::size_t a = 0; a < state_.size(); ++a) {
          if (!m.active[a]) continue;
          const double dx = state_.x[a] - q.x, dy = state_.y[a] - q.y;
          if (dx * dx + dy * dy < clear * clear) return false;
        }
        return true;
      };
      const Vec2 start = state_.position(r);
      Vec2 at = start;
      for (int ring = 1; !free_at(at); ++ring) {
        bool found = false;
        const int steps = 6 * ring;
        for (int k = 0; k < steps && !found; ++k) {
          const SinCos a = det_sincos(2.0 * std::numbers::pi * k / steps);
          const Vec2 q{start.x + ring * clear * a.cos, start.y + ring * clear * a.sin};
          if (free_at(q)) {
            at = q;
            found = true;
          }
        }
      }
      state_.x[r] = at.x;
      state_.y[r] = at.y;
      m.active[r] = 1;
      m.part[r] = 1;
      m.still[r] = 0;
    } else {
      m.part[r] = 0;
      m.still[r] = 1;
      if (kind == 0) m.active[r] = 0;
      if (kind == 1) m.fixed[r] = 1;
    }
    state_.speed[r] = state_.turn_rate[r] = state_.vx[r] = state_.vy[r] = 0.0;
  }
  m.fault_time = time();
  rebuild_neighbour_lists();
  PolicyContext ctx(*this);
  PolicyWriter out(state_, formation_);
  policy_.robots_changed(ctx, out);
  m.detector.restart();
  m.detector.goals_changed(state_);
}

// ---- Moving formation (motion.hpp) ------------------------------------------------------

void Simulation::start_motion() {
  Impl& m = *impl_;
  m.motion_started = true;
  m.motion_start = time();
  m.motion_base = formation_.def();
  m.moving = m.motion_base;
  m.motion_length = params_.motion.duration(m.motion_base.origin);
}

void Simulation::advance_motion() {
  Impl& m = *impl_;
  if (m.motion_done) return;
  if (!m.motion_started) {
    if (params_.motion.start_at_convergence || params_.motion.start_s > time() + 1e-9 * dt_) return;
    start_motion();
  }
  const double tau = time() - m.motion_start;
  const FormationPose pose = formation_pose_at(m.motion_base, params_.motion, tau);
  m.moving.origin = pose.origin;
  m.moving.column_dir = pose.column_dir;
  formation_.assign(m.moving);  // as FormationSpace(formation_at(...)), without allocating
  for (std::size_t r = 0; r < state_.size(); ++r) {
    const Vec2 w = formation_.to_world(state_.goal(r));
    state_.goal_x[r] = w.x;
    state_.goal_y[r] = w.y;
  }
  if (tau >= m.motion_length - 1e-9 * dt_) {
    // At rest from here on: the detector judges the robots again, from this step.
    m.motion_done = true;
    m.detector.restart();
    m.detector.goals_changed(state_);
  }
}

void Simulation::apply_reorganise() {
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  m.reorganised = true;
  m.reorganise_time = time();
  m.reorganise_at.positions.resize(n);
  m.reorganise_at.headings = state_.heading;
  for (std::size_t r = 0; r < n; ++r) m.reorganise_at.positions[r] = state_.position(r);
  // Checked in the constructor: a bad change fails before the run, not in the middle of it.
  formation_ = FormationSpace(
      reorganised_formation(formation_.def(), params_.reorganise, static_cast<long>(n)));
  PolicyContext ctx(*this);
  PolicyWriter out(state_, formation_);
  policy_.formation_changed(ctx, out);
  // The policy's sensing radius may have changed with d: new reach, room and Verlet lists.
  m.reach = std::max(params_.orca_neighbour_distance_m, policy_.sensing_radius());
  m.senses = policy_.sensing_radius() > 0.0;
  m.verlet_radius = m.reach + params_.verlet_skin_m;
  const double rad = params_.robot_radius_m;
  const double reach = m.verlet_radius + rad;  // the constructor's packing bound
  const std::size_t bound = std::min<std::size_t>(
      n, static_cast<std::size_t>(std::ceil(reach * reach / (rad * rad))) + 1);
  m.verlet_ids.reserve(n * bound);
  m.move_ids.reserve(m.verlet_ids.capacity());
  m.previous_move_ids.reserve(m.verlet_ids.capacity());
  if (m.near.size() < bound) m.near.resize(bound);
  size_chunk_scratch();
  for (StepChunk& k : m.chunk) k.query.reserve(n + 1);
  if (m.pairs.size() < m.verlet_ids.capacity() + 1) m.pairs.resize(m.verlet_ids.capacity() + 1);
  rebuild_neighbour_lists();
  m.detector = ConvergenceDetector(params_.convergence, formation_.columns(), n);
  m.detector.goals_changed(state_);
}

void Simulation::sample_formation_error() {
  Impl& m = *impl_;
  if (m.errors.size() == m.errors.capacity()) return;  // bounded: the time limit's samples
  const std::size_t n = state_.size();
  double sum = 0.0, mx = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    const double dx = state_.x[r] - state_.goal_x[r], dy = state_.y[r] - state_.goal_y[r];
    const double e = std::sqrt(dx * dx + dy * dy);
    sum += e;
    mx = std::max(mx, e);
  }
  m.errors.push_back({time(), n > 0 ? sum / static_cast<double>(n) : 0.0, mx});
}

bool Simulation::formation_reachable() const {
  const Impl& m = *impl_;
  if (!m.robot_faults || m.fault_ids[1].empty()) return true;
  long count = 0;  // robots that end in the formation (pending joiners included)
  for (std::size_t r = 0; r < state_.size(); ++r) count += m.part[r] ? 1 : 0;
  if (m.pending[2]) count += static_cast<long>(m.fault_ids[2].size());
  if (m.pending[1]) return true;  // nobody has stopped (yet)
  const long nc = formation_.columns();
  const long rows = (count + nc - 1) / nc;
  const double block = 2.0 * params_.robot_radius_m;
  long free_last = 0;
  for (long i = 0; i < rows; ++i)
    for (long j = 0; j < nc; ++j) {
      const Vec2 w = formation_.to_world(Place{static_cast<int>(i), static_cast<int>(j)});
      bool blocked = false;
      for (const int s : m.fault_ids[1]) {
        const double dx = state_.x[static_cast<std::size_t>(s)] - w.x;
        const double dy = state_.y[static_cast<std::size_t>(s)] - w.y;
        blocked = blocked || dx * dx + dy * dy < block * block;
      }
      if (i + 1 < rows && blocked) return false;
      if (i + 1 == rows && !blocked) ++free_last;
    }
  return free_last >= count - (rows - 1) * nc;
}

bool Simulation::is_obstacle(int r) const {
  const Impl& m = *impl_;
  return m.robot_faults && m.fixed[static_cast<std::size_t>(r)] != 0;
}

bool Simulation::takes_part(int r) const {
  const Impl& m = *impl_;
  return !m.robot_faults || m.part[static_cast<std::size_t>(r)];
}

SimulationResult Simulation::result() const {
  const Impl& m = *impl_;
  SimulationResult res;
  res.outcome = m.detector.outcome();
  res.end_time_s = time();
  res.steps = step_count_;
  res.contacts = m.contacts;
  res.deepest_penetration_m = m.deepest;
  res.residual_penetration_m = m.residual;
  res.goal_changes = m.goal_changes;
  res.fault_time_s = m.fault_time;
  res.first_convergence_s = m.first_convergence;
  res.robots_taking_part = static_cast<int>(state_.size());
  if (m.robot_faults)
    res.robots_taking_part = static_cast<int>(std::count(m.part.begin(), m.part.end(), 1));
  res.formation_reachable = formation_reachable();
  for (double len : state_.path_length) res.longest_path_m = std::max(res.longest_path_m, len);
  res.trajectory = m.frames;
  res.reorganise_time_s = m.reorganise_time;
  res.reorganise_at = m.reorganise_at;
  if (m.motion) {
    res.formation_error = m.errors;
    if (m.motion_started) {
      const double end = m.motion_start + m.motion_length;
      res.motion = summarise_motion(m.errors, m.motion_start, end,
                                    motion_change_times(m.motion_base, params_.motion),
                                    params_.motion.settle_threshold_m, formation_.spacing());
    }
  }
  return res;
}

std::span<const int> Simulation::movement_candidates(int r) const {
  const Impl& m = *impl_;
  const auto rr = static_cast<std::size_t>(r);
  if (r < 0 || rr >= state_.size())
    throw std::out_of_range("movement_candidates: robot " + std::to_string(r) + " of " +
                            std::to_string(state_.size()));
  return {m.move_ids.data() + m.move_start[rr], m.move_start[rr + 1] - m.move_start[rr]};
}

std::size_t Simulation::scratch_capacity_bytes() const {
  const Impl& m = *impl_;
  std::size_t chunks = 0;
  for (const StepChunk& k : m.chunk)
    chunks += k.query.capacity() * 4 + k.select_d2.capacity() * 8 +
              k.near.capacity() * sizeof(Near) + k.orca.lines.capacity() * sizeof(OrcaLine) +
              k.orca.projected.capacity() * sizeof(OrcaLine) + k.verlet.capacity() * 4 +
              k.moves.capacity() * 4 + k.events.capacity() * sizeof(PolicyEvent);
  return chunks + m.verlet_start.capacity() * 4 + m.verlet_ids.capacity() * 4 +
         m.move_start.capacity() * 4 + m.move_ids.capacity() * 4 +
         m.previous_move_start.capacity() * 4 + m.previous_move_ids.capacity() * 4 +
         m.near.capacity() * sizeof(Near) + m.pairs.capacity() * sizeof(CandidatePair) +
         m.touching.capacity() * 8 + m.touching_prev.capacity() * 8 +
         m.events.capacity() * sizeof(PolicyEvent) + m.kin.capacity() * sizeof(Kinematics);
}

std::uint64_t Simulation::state_hash() const {
  std::uint64_t h = kFnv1aOffset;
  auto mix = [&](const void* data, std::size_t bytes) { h = fnv1a_bytes(data, bytes, h); };
  for (const auto* c : {&state_.x, &state_.y, &state_.heading, &state_.heading_cos,
                        &state_.heading_sin, &state_.speed, &state_.turn_rate, &state_.vx,
                        &state_.vy, &state_.goal_x, &state_.goal_y, &state_.path_length})
    mix(c->data(), c->size() * sizeof(double));
  mix(state_.goal_i.data(), state_.goal_i.size() * sizeof(int));
  mix(state_.goal_j.data(), state_.goal_j.size() * sizeof(int));
  mix(&step_count_, sizeof step_count_);
  return h;
}

}  // namespace swarmform
