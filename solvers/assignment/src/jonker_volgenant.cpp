// Design note: the exact engine, written from the papers (no code taken from elsewhere).
//
// Minimisation with column duals v; the row dual is implicit, u_i = min_j (c(i, j) - v_j), so
// every reduced cost c(i, j) - v_j - u_i is >= 0. Invariant of every phase: an assigned row's
// column attains that minimum (complementary slackness), so once all rows are assigned the
// matching is optimal for the LP of Eq. 2.3 and hence for Eq. 2.2.
//
// Start, Jonker-Volgenant (Computing 1987, section 4):
//  1. column reduction v_j = min_i c(i, j), columns from last to first; a row that is the
//     minimum of several columns keeps the cheapest;
//  2. reduction transfer: a row matched once passes its second-best slack to its column;
//  3. augmenting row reduction, two passes: a free row takes its best column j1, lowers v_j1 to
//     its second-best value and evicts the owner, re-processed at once when the step was
//     strict. On near-ties this crawls (each step lowers v by a hair); we cap the re-processing
//     at 4 n steps per pass, which changes speed only.
// On the formation geometry this start leaves about 0.9 n rows free: column reduction sends
// every deep place to the same few southern robots, and the augmenting paths then cross the
// whole swarm (at n = 2000 about 1000 rows scanned per path, 3 s in all). Hence:
//
// Start, epsilon-scaling auction (auction.hpp: Bertsekas 1988, scaling as in Bertsekas and
// Eckstein 1988), the default: it ends with an epsilon-optimal perfect matching and column
// duals v within last_epsilon * max cost of optimal. That is not exact, so it is converted to
// the exact invariant: each assigned pair is made tight by raising its column's v by the
// pair's slack (<= epsilon); a row whose column is then no longer its minimum (beyond 1e-14
// relative, i.e. rounding) is freed. About half the rows are freed (the dual optimum of an
// assignment LP is far from unique, so near-ties within epsilon are everywhere), but with
// near-optimal duals their augmenting paths are short: at n = 2000 the finish takes ~10% of
// the time and the whole solve ~10x less than the JV start. If the auction gives up (bid
// budget) the JV start is used instead.
//
// Finish, shortest augmenting paths (JV section 3, Dijkstra on reduced costs) from every free
// row with the paper's SCAN / TODO / READY column lists: all columns at the current minimum
// distance are scanned together, and only READY columns get their duals updated. Forbidden
// pairs (+inf) are never relaxed; if every unscanned column is at +inf no perfect matching
// exists and we throw. Ties go to the lowest index (strict comparisons, fixed scan order), so
// the result is a deterministic function of the matrix.
#include "swarmform/assignment/jonker_volgenant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "auction.hpp"

namespace swarmform::assignment {

void ExactOptions::validate() const {
  auto reject = [](const char* field, double value, const char* range) {
    throw std::invalid_argument(std::string("ExactOptions.") + field + " = " +
                                std::to_string(value) + " is out of range: allowed " + range);
  };
  if (!(auction_first_epsilon > 0.0 && auction_first_epsilon <= 1.0))
    reject("auction_first_epsilon", auction_first_epsilon, "(0, 1]");
  if (!(auction_last_epsilon > 0.0 && auction_last_epsilon <= auction_first_epsilon))
    reject("auction_last_epsilon", auction_last_epsilon, "(0, auction_first_epsilon]");
  if (!(auction_epsilon_factor > 1.0 && std::isfinite(auction_epsilon_factor)))
    reject("auction_epsilon_factor", auction_epsilon_factor, "(1, inf)");
}

namespace {

// Matching and duals handed from phase to phase (see the invariant above).
struct State {
  explicit State(int n)
      : x(static_cast<std::size_t>(n), -1),
        y(static_cast<std::size_t>(n), -1),
        v(static_cast<std::size_t>(n), 0.0) {}
  std::vector<int> x;          // (rows) column of row, -1 = free
  std::vector<int> y;          // (columns) row of column, -1 = free
  std::vector<double> v;       // (columns) column duals [m^2]
  std::vector<int> free_rows;  // unassigned rows, in processing order
};

// First and second minimum of row[j] - v[j] with both indices (lowest index on ties).
struct RowMinima2 {
  double u1 = kForbidden, u2 = kForbidden;
  int j1 = -1, j2 = -1;
};

inline RowMinima2 row_minima(const double* row, const double* v, int n) {
  RowMinima2 m;
  for (int j = 0; j < n; ++j) {
    const double h = row[j] - v[j];
    if (h < m.u2) {
      if (h < m.u1) {
        m.u2 = m.u1;
        m.j2 = m.j1;
        m.u1 = h;
        m.j1 = j;
      } else {
        m.u2 = h;
        m.j2 = j;
      }
    }
  }
  return m;
}

// Start of JV: column reduction, reduction transfer, augmenting row reduction.
template <class Costs>
void jv_start(const Costs& costs, State& s) {
  const int n = static_cast<int>(costs.size());
  auto c = [&costs](int i, int j) {
    return costs(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
  };
  std::fill(s.x.begin(), s.x.end(), -1);
  std::fill(s.y.begin(), s.y.end(), -1);
  auto& x = s.x;
  auto& y = s.y;
  auto& v = s.v;

  // 1. Column reduction.
  std::vector<int> matches(static_cast<std::size_t>(n), 0);
  for (int j = n - 1; j >= 0; --j) {
    double best = kForbidden;
    int ibest = -1;
    for (int i = 0; i < n; ++i) {
      const double h = c(i, j);
      if (h < best) {
        best = h;
        ibest = i;
      }
    }
    v[j] = best;  // finite: CostMatrix::validate() guarantees an allowed entry per column
    if (matches[ibest]++ == 0) {
      x[ibest] = j;
      y[j] = ibest;
    } else if (best < v[x[ibest]]) {  // keep the cheaper of the two columns
      y[x[ibest]] = -1;
      x[ibest] = j;
      y[j] = ibest;
    }
  }

  // 2. Reduction transfer.
  s.free_rows.clear();
  for (int i = 0; i < n; ++i) {
    if (matches[i] == 0) {
      s.free_rows.push_back(i);
    } else if (matches[i] == 1) {
      const int j1 = x[i];
      double mu = kForbidden;
      for (int j = 0; j < n; ++j)
        if (j != j1) {
          const double h = c(i, j) - v[j];
          if (h < mu) mu = h;
        }
      if (std::isfinite(mu)) v[j1] -= mu;
    }
  }

  // 3. Augmenting row reduction, two passes.
  for (int pass = 0; pass < 2 && !s.free_rows.empty(); ++pass) {
    std::vector<int> next_free;
    long budget = 4L * n;
    std::size_t k = 0;
    while (k < s.free_rows.size()) {
      const int i = s.free_rows[k++];
      const RowMinima2 m = row_minima(costs.row(static_cast<std::size_t>(i)).data(), v.data(), n);
      int j1 = m.j1;
      int i0 = y[j1];
      const bool strict = m.u1 < m.u2 && std::isfinite(m.u2);
      if (strict) {
        v[j1] -= m.u2 - m.u1;
      } else if (i0 >= 0 && m.j2 >= 0) {
        j1 = m.j2;  // tie: take the second column, which may be free
        i0 = y[j1];
      }
      if (i0 >= 0) x[i0] = -1;
      x[i] = j1;
      y[j1] = i;
      if (i0 >= 0) {
        if (strict && budget-- > 0)
          s.free_rows[--k] = i0;  // re-process the evicted row at once
        else
          next_free.push_back(i0);
      }
    }
    s.free_rows.swap(next_free);
  }
}

// Start by epsilon-scaling auction, then conversion to the exact invariant. Returns false
// (state unspecified) when the auction's bid budget ran out.
template <class Costs>
bool auction_start(const Costs& costs, const ExactOptions& options, State& s, SolveStats& stats) {
  const int n = static_cast<int>(costs.size());
  detail::AuctionSchedule schedule;
  schedule.first_epsilon = options.auction_first_epsilon;
  schedule.last_epsilon = options.auction_last_epsilon;
  schedule.factor = options.auction_epsilon_factor;
  detail::AuctionResult a = detail::epsilon_scaling_auction(costs, schedule);
  stats.auction_bids += a.bids;
  if (!a.completed) return false;
  s.x = std::move(a.col_of_row);
  s.y = std::move(a.row_of_col);
  s.v = std::move(a.v);

  // Conversion: make each assigned pair tight, then free the rows that lost their minimum.
  std::vector<double> raise(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) {
    const double* row = costs.row(static_cast<std::size_t>(i)).data();
    const int j = s.x[i];
    raise[j] = std::max(0.0, (row[j] - s.v[j]) - detail::bid_minima(row, s.v.data(), n).u1);
  }
  for (int j = 0; j < n; ++j) s.v[j] += raise[j];
  s.free_rows.clear();
  for (int i = 0; i < n; ++i) {
    const double* row = costs.row(static_cast<std::size_t>(i)).data();
    const double u1 = detail::bid_minima(row, s.v.data(), n).u1;
    const int j = s.x[i];
    const double h = row[j] - s.v[j];
    if (h > u1 + 1e-14 * (std::abs(row[j]) + std::abs(s.v[j]) + std::abs(u1))) {
      s.y[j] = -1;
      s.x[i] = -1;
      s.free_rows.push_back(i);
    }
  }
  return true;
}

// JV section 3: one shortest augmenting path per free row.
template <class Costs>
void augment(const Costs& costs, State& s, SolveStats& stats) {
  const int n = static_cast<int>(costs.size());
  auto c = [&costs](int i, int j) {
    return costs(static_cast<std::size_t>(i), static_cast<std::size_t>(j));
  };
  auto& x = s.x;
  auto& y = s.y;
  auto& v = s.v;
  std::vector<double> d(static_cast<std::size_t>(n));
  std::vector<int> pred(static_cast<std::size_t>(n));
  std::vector<int> cols(static_cast<std::size_t>(n));
  for (const int f : s.free_rows) {
    for (int j = 0; j < n; ++j) {
      d[j] = c(f, j) - v[j];
      pred[j] = f;
      cols[j] = j;
    }
    // cols[0, last) READY, cols[low, up) SCAN (all at distance dmin), cols[up, n) TODO.
    int low = 0, up = 0, last = 0, end = -1;
    double dmin = 0.0;
    while (end < 0) {
      if (low == up) {  // SCAN empty: move every TODO column at the new minimum into it
        last = low;
        dmin = d[cols[up++]];
        for (int k = up; k < n; ++k) {
          const int j = cols[k];
          if (d[j] <= dmin) {
            if (d[j] < dmin) {
              up = low;
              dmin = d[j];
            }
            std::swap(cols[k], cols[up++]);
          }
        }
        if (!std::isfinite(dmin))
          throw std::invalid_argument(
              "assignment infeasible: no perfect matching uses only allowed pairs (row " +
              std::to_string(f) + ")");
        for (int k = low; k < up; ++k)
          if (y[cols[k]] < 0) {
            end = cols[k];
            break;
          }
        if (end >= 0) break;
      }
      const int j1 = cols[low++];
      const int i = y[j1];
      const double* row = costs.row(static_cast<std::size_t>(i)).data();
      const double u1 = row[j1] - v[j1] - dmin;
      for (int k = up; k < n; ++k) {
        const int j = cols[k];
        const double h = row[j] - v[j] - u1;
        if (h < d[j]) {
          d[j] = h;
          pred[j] = i;
          if (h == dmin) {
            if (y[j] < 0) {
              end = j;
              break;
            }
            std::swap(cols[k], cols[up++]);
          }
        }
      }
    }
    for (int k = 0; k < last; ++k) {  // READY columns: reduced costs stay >= 0, path tight
      const int j = cols[k];
      v[j] += d[j] - dmin;
    }
    int j = end;
    while (true) {
      const int i = pred[j];
      y[j] = i;
      std::swap(j, x[i]);
      if (i == f) break;
    }
    ++stats.augmentations;
  }
  s.free_rows.clear();
}

template <class Costs>
Assignment solve_exact(const Costs& costs, const ExactOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  costs.validate();
  const int n = static_cast<int>(costs.size());
  Assignment result;
  result.stats.engine = "exact";
  State s(n);

  bool started = false;
  if (options.start == ExactStart::Auction)
    started = auction_start(costs, options, s, result.stats);
  if (!started) jv_start(costs, s);
  augment(costs, s, result.stats);

  result.column_of_row = std::move(s.x);
  result.cost = assignment_cost(costs, result.column_of_row);
  result.stats.lower_bound = dual_lower_bound(costs, s.v);
  result.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace

Assignment solve_jonker_volgenant(const CostMatrix& costs, const ExactOptions& options) {
  return solve_exact(costs, options);
}

Assignment solve_jonker_volgenant(const GeometricCosts& costs, const ExactOptions& options) {
  return solve_exact(costs, options);
}

}  // namespace swarmform::assignment
