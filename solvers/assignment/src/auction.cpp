// Design note: Gauss-Seidel forward auction in minimisation form. A free row i finds
// j1 = argmin_j (c(i, j) - v_j) and the second minimum, lowers v_j1 by
// (second - first) + epsilon (the price rises) and takes j1, evicting its owner. Every phase
// ends with all rows assigned within epsilon of their minimum. Epsilon starts at
// first_epsilon * max cost and is divided by `factor` until last_epsilon * max cost; between
// phases a row keeps its column if it still satisfies the smaller epsilon, else it bids again.
// Free rows are kept on a stack, first phase in increasing row order: deterministic.
#include "auction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "matching.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace swarmform::assignment::detail {

// Branch-free (first, second) minimum chains: u2 = min(u2, max(u1, h)), u1 = min(u1, h).
// Four chains of two SSE2 lanes each, merged at the end; min/max are exact, so the values do
// not depend on the split. The index pass recomputes the same differences: exact equality.
RowMinima bid_minima(const double* row, const double* v, int n) {
  double u1 = kForbidden, u2 = kForbidden;
  int j = 0;
#if defined(__SSE2__)
  __m128d a1 = _mm_set1_pd(kForbidden), a2 = a1, b1 = a1, b2 = a1;
  for (; j + 4 <= n; j += 4) {
    const __m128d ha = _mm_sub_pd(_mm_loadu_pd(row + j), _mm_loadu_pd(v + j));
    const __m128d hb = _mm_sub_pd(_mm_loadu_pd(row + j + 2), _mm_loadu_pd(v + j + 2));
    a2 = _mm_min_pd(a2, _mm_max_pd(a1, ha));
    a1 = _mm_min_pd(a1, ha);
    b2 = _mm_min_pd(b2, _mm_max_pd(b1, hb));
    b1 = _mm_min_pd(b1, hb);
  }
  alignas(16) double l1[4], l2[4];
  _mm_store_pd(l1, a1);
  _mm_store_pd(l1 + 2, b1);
  _mm_store_pd(l2, a2);
  _mm_store_pd(l2 + 2, b2);
  for (int k = 0; k < 4; ++k) {  // merge each lane's pair (l1 <= l2)
    u2 = std::min(u2, std::max(u1, l1[k]));
    u1 = std::min(u1, l1[k]);
    u2 = std::min(u2, l2[k]);
  }
#endif
  for (; j < n; ++j) {
    const double h = row[j] - v[j];
    u2 = std::min(u2, std::max(u1, h));
    u1 = std::min(u1, h);
  }
  RowMinima m;
  m.u1 = u1;
  m.u2 = u2;
  for (int k = 0; k < n; ++k)
    if (row[k] - v[k] == u1) {
      m.j1 = k;
      break;
    }
  return m;
}

namespace {
// Largest allowed cost and whether some pair is forbidden.
void scan(const CostMatrix& costs, double& cmax, bool& forbidden) {
  for (const double c : costs.data()) {
    if (c == kForbidden)
      forbidden = true;
    else if (c > cmax)
      cmax = c;
  }
}
void scan(const GeometricCosts& costs, double& cmax, bool& forbidden) {
  cmax = costs.max_cost();
  forbidden = false;
}
}  // namespace

template <class Costs>
AuctionResult epsilon_scaling_auction(const Costs& costs, const AuctionSchedule& schedule) {
  const int n = static_cast<int>(costs.size());
  AuctionResult a;
  a.col_of_row.assign(static_cast<std::size_t>(n), -1);
  a.row_of_col.assign(static_cast<std::size_t>(n), -1);
  a.v.assign(static_cast<std::size_t>(n), 0.0);
  double cmax = 0.0;
  bool forbidden = false;
  scan(costs, cmax, forbidden);
  if (forbidden) {  // an infeasible auction would bid forever
    std::vector<int> cor(static_cast<std::size_t>(n), -1), roc(static_cast<std::size_t>(n), -1);
    auto neighbours = [&costs, n](int r, auto&& visit) {
      const double* row = costs.row(static_cast<std::size_t>(r)).data();
      for (int p = 0; p < n; ++p)
        if (row[p] != kForbidden) visit(p);
    };
    if (maximum_matching(n, neighbours, cor, roc) != n)
      throw std::invalid_argument(
          "assignment infeasible: no perfect matching uses only allowed pairs");
  }
  if (cmax == 0.0) cmax = 1.0;  // all allowed costs zero: any epsilon works
  const double last_eps = schedule.last_epsilon * cmax;
  double eps = std::max(schedule.first_epsilon * cmax, last_eps);
  const long budget = 64L * n * n + 1024;
  std::vector<int> stack;
  stack.reserve(static_cast<std::size_t>(n));
  for (int i = n - 1; i >= 0; --i) stack.push_back(i);
  while (true) {
    long bids = 0;
    while (!stack.empty()) {
      if (++bids > budget) return a;  // completed stays false
      ++a.bids;
      const int i = stack.back();
      stack.pop_back();
      const RowMinima m = bid_minima(costs.row(static_cast<std::size_t>(i)).data(), a.v.data(), n);
      // A row with a single allowed column bids as if its second were epsilon away.
      a.v[m.j1] -= (std::isfinite(m.u2) ? m.u2 - m.u1 : 0.0) + eps;
      const int i0 = a.row_of_col[m.j1];
      a.row_of_col[m.j1] = i;
      a.col_of_row[i] = m.j1;
      if (i0 >= 0) {
        a.col_of_row[i0] = -1;
        stack.push_back(i0);
      }
    }
    if (eps <= last_eps) break;
    eps = std::max(eps / schedule.factor, last_eps);
    for (int i = n - 1; i >= 0; --i) {
      const double* row = costs.row(static_cast<std::size_t>(i)).data();
      const int j = a.col_of_row[i];
      if (row[j] - a.v[j] - bid_minima(row, a.v.data(), n).u1 > eps) {
        a.col_of_row[i] = -1;
        a.row_of_col[j] = -1;
        stack.push_back(i);
      }
    }
  }
  a.completed = true;
  return a;
}

template AuctionResult epsilon_scaling_auction(const CostMatrix&, const AuctionSchedule&);
template AuctionResult epsilon_scaling_auction(const GeometricCosts&, const AuctionSchedule&);

}  // namespace swarmform::assignment::detail
