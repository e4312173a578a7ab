#pragma once
// Sorting a robot's neighbour list by (distance, id): the rank pass (SSE2, AVX-512F) and the
// insertion sort, shared by the neighbour lists (neighbour_lists.cpp) and the movement step
// (movement_step.cpp).
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "simulation_internal.hpp"
#include "swarmform/core/det_math.hpp"

namespace swarmform::step_detail {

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
__attribute__((target("avx512f"))) inline void rank_by_distance_8(int* ids, std::size_t len,
                                                                  const double* d2,
                                                                  const double* idd) {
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

}  // namespace swarmform::step_detail
