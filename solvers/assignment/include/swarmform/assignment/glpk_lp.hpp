#pragma once
/// \file glpk_lp.hpp
/// The LP engine: thesis Eq. 2.3 (the assignment LP) solved with GLPK's simplex
/// (glp_simplex; A. Makhorin, GNU Linear Programming Kit 5.0) and the optimal basis read back
/// as an assignment. Two formulations:
///  - ColumnGeneration (default, engine "glpk"): a restricted LP over each robot's best places
///    and each place's best robots (by reduced cost at the prices of a coarse auction, or
///    nearest first with LpStart::Nearest) plus a feasible seed matching; the omitted pairs
///    are priced with the LP duals (reduced cost c - u_r - v_p), the violated ones are added
///    and the LP is re-solved warm with the primal simplex, until no pair has a negative reduced
///    cost, so the duals certify optimality over the full n x n LP (Dantzig-Wolfe / delayed
///    column generation; e.g. Chvatal, "Linear Programming", 1983, ch. 13);
///  - Dense (engine "glpk-dense"): all n^2 columns at once, for the comparison table.
/// The matrix is totally unimodular, so every simplex vertex is 0/1; the engine still checks
/// integrality and repairs a fractional optimum (from glp_interior, or from a numerical slip)
/// to an integral optimal vertex inside its support, counting the repairs.
///
/// Threads: GLPK 5.0 as built by Debian keeps its environment in thread-local storage
/// (glp_config("TLS") = "_Thread_local"), so solves on different threads are independent; each
/// solve creates and deletes its own glp_prob on the calling thread. If the library was built
/// without TLS, every solve takes one process-wide mutex instead (glpk_thread_local() tells).
/// Terminal output is switched off per thread, and the thread's GLPK environment is freed when
/// the thread exits (no leak reports from TBB workers).
#include "swarmform/assignment/cost_matrix.hpp"

namespace swarmform::assignment {

/// Which columns the LP starts with.
enum class LpFormulation {
  ColumnGeneration,  ///< restricted LP + pricing (fast; default)
  Dense,             ///< all n^2 columns (slow: seconds at n = 200)
};

/// Which GLPK algorithm solves (each) LP.
enum class LpMethod {
  Primal,    ///< glp_simplex, primal simplex (default; warm re-solves keep primal feasibility)
  Dual,      ///< glp_simplex, dual simplex (GLP_DUALP: falls back to primal if it fails)
  Interior,  ///< glp_interior (Dense only): not a vertex, always goes through the repair
};

/// Where the column generation takes its first columns and its feasible basis from.
enum class LpStart {
  Auction,  ///< a coarse epsilon-scaling auction: its matching and the best pairs by its prices
  Nearest,  ///< each robot's nearest places, each place's nearest robots, a greedy matching
};

/// Options of the LP engine; the defaults are the tuned values of solvers/README.md.
struct GlpkOptions {
  LpFormulation formulation = LpFormulation::ColumnGeneration;  ///< see LpFormulation
  LpMethod method = LpMethod::Primal;  ///< first solve; warm re-solves always use primal
  LpStart start = LpStart::Auction;    ///< ColumnGeneration only; see LpStart
  double auction_last_epsilon = 1e-5;  ///< Auction start: last epsilon / max cost, (0, 0.125]
  int initial_neighbours = 6;  ///< k nearest places per robot and robots per place [1, 10^6]
  int columns_per_robot = 2;   ///< most negative pairs added per robot per round [1, 10^6]
  /// A pair is added when c - u - v < -pricing_tolerance (1 + |c| + |u| + |v|); (0, 1e-3].
  /// 1e-11 is far above the rounding of c - u - v (~1e-15 relative) and far below 1e-9.
  double pricing_tolerance = 1e-11;
  /// GLPK's dual feasibility tolerance tol_dj (default 1e-7 in GLPK); (0, 1e-3]. Tight, so
  /// GLPK never stops on a column that pricing would call violated; the basis matrices are
  /// triangular 0/1 here, so the tight value costs no stability.
  double simplex_dual_tolerance = 1e-11;
  /// Throws std::invalid_argument naming the field and its range (also Interior with
  /// ColumnGeneration, which has no warm start).
  void validate() const;
};

/// Minimum-cost perfect matching of `costs` through GLPK. Costs are scaled by a power of two
/// (exact) so the largest is in [1, 2): GLPK's absolute tolerances then resolve reduced costs
/// to ~1e-11 of the largest cost, which is exact for formation geometry but not for matrices
/// whose optimum is a vanishing fraction of their largest entry (use the exact engine there). Throws std::invalid_argument for
/// invalid costs, options, or when no perfect matching of allowed pairs exists, and
/// std::runtime_error if GLPK fails. stats counts LP solves, simplex iterations, pricing
/// rounds, LP columns and fractional repairs; stats.lower_bound is the dual bound of the
/// final LP duals over all n^2 pairs. Cost: about 3 ms at n = 200 and 0.6 s at n = 2000
/// (ColumnGeneration), 0.5 s at n = 200 (Dense); see solvers/README.md.
Assignment solve_glpk(const CostMatrix& costs, const GlpkOptions& options = {});

/// True when the linked GLPK keeps its state per thread (glp_config("TLS") is set); false
/// means solves are serialised by a mutex.
bool glpk_thread_local();

}  // namespace swarmform::assignment
