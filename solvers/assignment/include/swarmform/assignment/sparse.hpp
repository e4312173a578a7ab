#pragma once
/// \file sparse.hpp
/// The exact engine at scale (from thousands of robots): the assignment of Eq. 2.2-2.3 for
/// squared-distance costs c(r, p) = |q_p - p_r|^2, solved on a sparse candidate graph (each
/// robot's nearest places), then proved optimal over EVERY robot-place pair with the dual
/// prices, without storing the pairs: a pair whose reduced cost is negative is added, the
/// graph is re-solved warm, until none is left. Memory O(n k), time about n^2 per pricing
/// round (5-8 rounds on the formation geometry). Answers are those of the dense engines (the
/// cross-check) to rounding: the optimum of the dense problem.
#include <cstddef>
#include <span>

#include "swarmform/assignment/cost_matrix.hpp"
#include "swarmform/core/vec2.hpp"

namespace swarmform::assignment {

/// Options of the sparse engine (defaults tuned on the formation geometry, solvers/README.md).
struct SparseOptions {
  int neighbours = 12;        ///< nearest places per robot in the first graph, [1, 10^4]
  int columns_per_robot = 4;  ///< violated pairs added per robot per pricing round, [1, 10^4]
  /// From this many robots the candidates and start duals come from a coarse solve of every
  /// 16th robot and place (recursively), [64, 2^31): 3-6x faster at 20,000 than without
  long coarse_from = 4000;
  double auction_first_epsilon = 1e-2;  ///< first auction epsilon / max candidate cost, (0, 1]
  double auction_last_epsilon = 1e-7;   ///< last auction epsilon / max candidate cost, (0, first]
  double auction_epsilon_factor = 8.0;  ///< epsilon divided by this per auction phase, > 1
  /// Relative dual tolerance t: the answer is certified when every pair of the dense problem
  /// has reduced cost c - u_r - v_p >= -t (1 + c + |u_r| + |v_p|), (0, 1e-6].
  double pricing_tolerance = 1e-12;
  /// Throws std::invalid_argument naming the field and its range.
  void validate() const;
};

/// Minimum-cost perfect matching of the m rows (robots 0..n-1, then m - n dummy robots) to
/// the m places. Robot r costs |places[p] - robots[r]|^2 on every place [m^2] (the bits of
/// GeometricCosts); a dummy costs 0 on places [dummy_first_place, m) and may not take the
/// others (the `last-row-free` baseline). Requires places.size() >= robots.size(), finite
/// coordinates and dummy_first_place <= robots.size() when there are dummies (throws
/// std::invalid_argument otherwise). Deterministic (ties to the lowest index).
/// stats: engine "sparse", pricing_rounds, lp_columns = pairs in the final graph,
/// auction_bids, augmentations, lower_bound = the Lagrangian bound over all m^2 pairs.
Assignment solve_sparse(std::span<const Vec2> robots, std::span<const Vec2> places,
                        std::size_t dummy_first_place, const SparseOptions& options = {});

/// Peak memory estimate of solve_sparse for m places [bytes] (graph, duals, scratch).
double sparse_estimated_bytes(std::size_t m, const SparseOptions& options = {});

}  // namespace swarmform::assignment
