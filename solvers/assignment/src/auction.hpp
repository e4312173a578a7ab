#pragma once
// Epsilon-scaling forward auction (D. P. Bertsekas, "The auction algorithm: a distributed
// relaxation method for the assignment problem", Annals of Operations Research 14, 1988;
// scaling: D. P. Bertsekas, J. Eckstein, "Dual coordinate step methods for linear network flow
// problems", Mathematical Programming 42, 1988). Gives an epsilon-optimal matching and column
// duals; both engines use it only as a START (the exact engine's shortest augmenting paths,
// the LP engine's first columns and basis), never as the answer: each engine proves
// optimality by its own means, so a weak start costs time, not correctness.
#include <vector>

#include "swarmform/assignment/cost_matrix.hpp"

namespace swarmform::assignment::detail {

/// First and second minimum of row[j] - v[j] and the first index of the minimum.
struct RowMinima {
  double u1 = kForbidden;  ///< minimum
  double u2 = kForbidden;  ///< second minimum (== u1 on a tie)
  int j1 = -1;             ///< first index attaining u1
};

/// Minima of row[j] - v[j] over j < n: 1.5 passes, SSE2 on x86-64. Exact (min/max only).
RowMinima bid_minima(const double* row, const double* v, int n);

/// Epsilon schedule, relative to the largest allowed cost.
struct AuctionSchedule {
  double first_epsilon = 0.125;  ///< first phase's epsilon / max cost, (0, 1]
  double last_epsilon = 1e-5;    ///< last phase's epsilon / max cost, (0, first]
  double factor = 4.0;           ///< epsilon divided by this per phase, > 1
};

/// Auction result: a perfect matching within last_epsilon * max cost of each row's minimum
/// reduced cost (epsilon-complementary slackness), or completed = false.
struct AuctionResult {
  bool completed = false;       ///< false: bid budget (64 n^2 per phase) ran out
  std::vector<int> col_of_row;  ///< (rows) column of each row
  std::vector<int> row_of_col;  ///< (columns) row of each column
  std::vector<double> v;        ///< (columns) column duals (minus the prices) [cost units]
  long bids = 0;                ///< bids made
};

/// Runs the auction. Throws std::invalid_argument when no perfect matching of allowed pairs
/// exists (checked with Hopcroft-Karp first if any pair is forbidden). costs must be valid.
/// Cost O(bids * n); bids grow about linearly in n on the formation geometry. Costs is
/// CostMatrix (stored) or GeometricCosts (computed rows); both are instantiated in auction.cpp.
template <class Costs>
AuctionResult epsilon_scaling_auction(const Costs& costs, const AuctionSchedule& schedule);

}  // namespace swarmform::assignment::detail
