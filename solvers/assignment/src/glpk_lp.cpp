// Design note: the assignment LP of thesis Eq. 2.3 through GLPK's C API.
//
// Rows 1..n: robot r assigned once (sum_p x_rp = 1, fixed); rows n+1..2n: place p taken once.
// Column (r, p): cost c(r, p), bounds x >= 0 (x <= 1 is implied by the rows, and a lower
// bound only saves GLPK the bound flips). Forbidden pairs never become columns.
//
// Column generation (the default): the dense LP has n^2 columns but an optimal assignment
// uses few of them, so the restricted LP starts from
//   - a seed perfect matching, which makes the restricted LP feasible, and
//   - for every robot its k = initial_neighbours best places and for every place its k best
//     robots (the second set covers deep rows that no robot ranks among its own best).
// "Best" is by reduced cost c - v_p - u_r at some prices v. With LpStart::Auction (default)
// v and the seed come from an epsilon-scaling auction (auction.hpp, epsilon down to
// auction_last_epsilon of the largest cost), and the first basis is a network basis near v
// (tree_basis below): the simplex then starts at a nearly optimal vertex, usually needs tens
// of pivots, and one pricing round certifies it (3 ms at n = 200). With LpStart::Nearest,
// v = 0 (each robot's nearest places, each place's nearest robots), the seed is greedy by
// cost and completed by Hopcroft-Karp, and the basis is the seed's n columns plus the slacks
// of the n place rows: the basis matrix is a permutation on the robot rows, so it is
// non-singular and primal feasible. That start needs ~20 n simplex iterations and ~15
// pricing rounds at n = 200 (165 ms). Either way no phase 1 is needed (with LpMethod::Dual
// the all-slack basis is used instead: costs >= 0 make it dual feasible).
// After each solve every omitted pair is priced with the row duals u (robots), v (places):
// d = c - u_r - v_p. Up to columns_per_robot most negative pairs per robot are added as
// non-basic columns (the basis stays primal feasible) and the primal simplex continues warm. When no pair is violated, (u, v) is dual feasible for the
// full LP, so the restricted optimum is the optimum of Eq. 2.3 (weak duality).
// The certificate stats.lower_bound = sum v + sum_r min_p (c - v) uses every pair, so a
// tolerance slip anywhere would show up as cost - lower_bound > 0.
//
// Reading the solution: simplex vertices of this totally unimodular LP are 0/1, but we check
// (|x - round(x)| <= 1e-9 and the ones form a perfect matching). Otherwise the solution is
// repaired: by complementary slackness every pair in the support of an optimal x has zero
// reduced cost, so any perfect matching inside the support is optimal; Hopcroft-Karp finds
// one (Birkhoff-von Neumann: a fractional perfect matching's support contains a perfect
// matching). Interior-point solutions carry tiny non-zeros outside the optimal face, so the
// support is taken at thresholds 1e-6, 1e-9, then every column, first that matches.
#include "swarmform/assignment/glpk_lp.hpp"

#include <glpk.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "auction.hpp"
#include "matching.hpp"

namespace swarmform::assignment {

void GlpkOptions::validate() const {
  auto range = [](const char* field, double value, const char* allowed) {
    throw std::invalid_argument(std::string("GlpkOptions.") + field + " = " +
                                std::to_string(value) + " is out of range: allowed " + allowed);
  };
  if (initial_neighbours < 1 || initial_neighbours > 1000000)
    range("initial_neighbours", initial_neighbours, "[1, 1000000]");
  if (columns_per_robot < 1 || columns_per_robot > 1000000)
    range("columns_per_robot", columns_per_robot, "[1, 1000000]");
  if (!(pricing_tolerance > 0.0 && pricing_tolerance <= 1e-3))
    range("pricing_tolerance", pricing_tolerance, "(0, 1e-3]");
  if (!(auction_last_epsilon > 0.0 && auction_last_epsilon <= 0.125))
    range("auction_last_epsilon", auction_last_epsilon, "(0, 0.125]");
  if (!(simplex_dual_tolerance > 0.0 && simplex_dual_tolerance <= 1e-3))
    range("simplex_dual_tolerance", simplex_dual_tolerance, "(0, 1e-3]");
  if (method == LpMethod::Interior && formulation == LpFormulation::ColumnGeneration)
    throw std::invalid_argument(
        "GlpkOptions.method = interior needs formulation = dense (column generation re-solves "
        "warm from a simplex basis)");
}

bool glpk_thread_local() {
  static const bool tls = glp_config("TLS") != nullptr;
  return tls;
}

namespace {

// One per thread that used GLPK: silences the terminal and frees the thread's environment at
// thread exit (GLPK allocates it lazily on first use, in thread-local storage).
struct GlpkThreadEnvironment {
  GlpkThreadEnvironment() { glp_term_out(GLP_OFF); }
  ~GlpkThreadEnvironment() { glp_free_env(); }
  GlpkThreadEnvironment(const GlpkThreadEnvironment&) = delete;
  GlpkThreadEnvironment& operator=(const GlpkThreadEnvironment&) = delete;
};

std::mutex& glpk_global_mutex() {
  static std::mutex m;  // used only when GLPK lacks thread-local storage
  return m;
}

struct ProblemDeleter {
  void operator()(glp_prob* p) const { glp_delete_prob(p); }
};
using Problem = std::unique_ptr<glp_prob, ProblemDeleter>;

struct Pair {
  int r;
  int p;
};

class LpBuilder {
 public:
  // `scale_exponent`: GLPK sees every cost multiplied by 2^scale_exponent (exact).
  LpBuilder(const CostMatrix& costs, int scale_exponent, glp_prob* lp)
      : costs_(costs),
        scale_exponent_(scale_exponent),
        lp_(lp),
        n_(static_cast<int>(costs.size())),
        in_lp_(costs.size() * costs.size(), 0) {
    glp_set_obj_dir(lp_, GLP_MIN);
    glp_add_rows(lp_, 2 * n_);
    for (int i = 1; i <= 2 * n_; ++i) glp_set_row_bnds(lp_, i, GLP_FX, 1.0, 1.0);
  }

  bool contains(int r, int p) const { return in_lp_[index(r, p)] != 0; }

  // Adds the pairs not yet in the LP as non-basic columns at 0.
  void add(const std::vector<Pair>& pairs) {
    std::vector<Pair> fresh;
    fresh.reserve(pairs.size());
    for (const Pair& e : pairs)
      if (!in_lp_[index(e.r, e.p)]) {
        in_lp_[index(e.r, e.p)] = 1;
        fresh.push_back(e);
      }
    if (fresh.empty()) return;
    const int first = glp_add_cols(lp_, static_cast<int>(fresh.size()));
    int ind[3] = {0, 0, 0};
    const double val[3] = {0.0, 1.0, 1.0};
    for (std::size_t k = 0; k < fresh.size(); ++k) {
      const int col = first + static_cast<int>(k);
      const Pair e = fresh[k];
      glp_set_col_bnds(lp_, col, GLP_LO, 0.0, 0.0);
      glp_set_obj_coef(
          lp_, col,
          std::ldexp(costs_(static_cast<std::size_t>(e.r), static_cast<std::size_t>(e.p)),
                     scale_exponent_));
      ind[1] = e.r + 1;
      ind[2] = n_ + e.p + 1;
      glp_set_mat_col(lp_, col, 2, ind, val);
      glp_set_col_stat(lp_, col, GLP_NL);
      columns_.push_back(e);
    }
  }

  const std::vector<Pair>& columns() const { return columns_; }

 private:
  std::size_t index(int r, int p) const {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(p);
  }
  const CostMatrix& costs_;
  int scale_exponent_;
  glp_prob* lp_;
  int n_;
  std::vector<unsigned char> in_lp_;  // (n^2) pair (r, p) is a column
  std::vector<Pair> columns_;         // GLPK column k + 1 is columns_[k]
};

// Pairs (r, p) of every robot's k best places and every place's k best robots, allowed only,
// by the reduced cost c(r, p) - v_p - u_r with u_r = min_p (c(r, p) - v_p). With v = 0 that is
// "each robot's k nearest places and each place's k nearest robots" (u only shifts a row).
// Result sorted by (c, r, p). Cost O(n^2) (nth_element per row and per column).
std::vector<Pair> best_pairs(const CostMatrix& costs, const std::vector<double>& v, int k) {
  const int n = static_cast<int>(costs.size());
  const int kk = std::min(k, n);
  auto cost = [&costs](int r, int p) {
    return costs(static_cast<std::size_t>(r), static_cast<std::size_t>(p));
  };
  std::vector<double> u(static_cast<std::size_t>(n), kForbidden);
  for (int r = 0; r < n; ++r)
    for (int p = 0; p < n; ++p) u[r] = std::min(u[r], cost(r, p) - v[p]);
  std::vector<Pair> pairs;
  pairs.reserve(static_cast<std::size_t>(2 * n * kk));
  std::vector<std::pair<double, int>> scratch(static_cast<std::size_t>(n));
  auto take = [&](bool by_row) {
    for (int a = 0; a < n; ++a) {
      int m = 0;
      for (int b = 0; b < n; ++b) {
        const int r = by_row ? a : b;
        const int p = by_row ? b : a;
        const double c = cost(r, p);
        if (c != kForbidden) scratch[static_cast<std::size_t>(m++)] = {c - v[p] - u[r], b};
      }
      const int take_count = std::min(kk, m);
      std::nth_element(scratch.begin(), scratch.begin() + (take_count - 1), scratch.begin() + m);
      for (int t = 0; t < take_count; ++t) {
        const int b = scratch[static_cast<std::size_t>(t)].second;
        pairs.push_back(by_row ? Pair{a, b} : Pair{b, a});
      }
    }
  };
  take(true);
  take(false);
  std::sort(pairs.begin(), pairs.end(), [&cost](Pair a, Pair b) {
    const double ca = cost(a.r, a.p), cb = cost(b.r, b.p);
    if (ca != cb) return ca < cb;
    if (a.r != b.r) return a.r < b.r;
    return a.p < b.p;
  });
  pairs.erase(std::unique(pairs.begin(), pairs.end(),
                          [](Pair a, Pair b) { return a.r == b.r && a.p == b.p; }),
              pairs.end());
  return pairs;
}

// A perfect matching of allowed pairs: greedy over `preferred` (in order), completed by
// Hopcroft-Karp over the whole allowed graph. Throws when none exists.
std::vector<int> seed_matching(const CostMatrix& costs, const std::vector<Pair>& preferred) {
  const int n = static_cast<int>(costs.size());
  std::vector<int> col_of_row(static_cast<std::size_t>(n), -1);
  std::vector<int> row_of_col(static_cast<std::size_t>(n), -1);
  for (const Pair e : preferred)
    if (col_of_row[e.r] < 0 && row_of_col[e.p] < 0) {
      col_of_row[e.r] = e.p;
      row_of_col[e.p] = e.r;
    }
  auto neighbours = [&costs, n](int r, auto&& visit) {
    const double* row = costs.row(static_cast<std::size_t>(r)).data();
    for (int p = 0; p < n; ++p)
      if (row[p] != kForbidden) visit(p);
  };
  if (detail::maximum_matching(n, neighbours, col_of_row, row_of_col) != n)
    throw std::invalid_argument(
        "assignment infeasible: no perfect matching uses only allowed pairs");
  return col_of_row;
}

// A primal feasible network basis near the dual optimum: the seed matching's columns, joined
// into a spanning forest by the columns of least reduced cost at the start prices v (Kruskal
// over robots + places), plus one row slack per tree of the forest. The forest's incidence
// columns with one unit column per tree are non-singular; x = 1 on the seed and 0 elsewhere
// is feasible. The basis duals then solve u_r + v_p = c on near-tight columns, i.e. they are
// close to the start prices, and the primal simplex has little left to do.
void tree_basis(glp_prob* lp, const std::vector<Pair>& columns, const CostMatrix& costs,
                const std::vector<int>& seed, const std::vector<double>& v) {
  const int n = static_cast<int>(costs.size());
  std::vector<int> parent(static_cast<std::size_t>(2 * n));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  std::vector<double> u(static_cast<std::size_t>(n), kForbidden);
  for (int r = 0; r < n; ++r) {
    const double* row = costs.row(static_cast<std::size_t>(r)).data();
    for (int p = 0; p < n; ++p) u[r] = std::min(u[r], row[p] - v[p]);
  }
  std::vector<int> basic(columns.size(), 0);
  std::vector<std::pair<double, std::size_t>> order;
  order.reserve(columns.size());
  for (std::size_t k = 0; k < columns.size(); ++k) {
    const Pair e = columns[k];
    if (seed[static_cast<std::size_t>(e.r)] == e.p) {
      basic[k] = 1;
      parent[find(e.r)] = find(n + e.p);
    } else {
      const double c = costs(static_cast<std::size_t>(e.r), static_cast<std::size_t>(e.p));
      order.push_back({c - v[e.p] - u[e.r], k});
    }
  }
  std::sort(order.begin(), order.end());
  for (const auto& [d, k] : order) {
    const int a = find(columns[k].r), b = find(n + columns[k].p);
    if (a == b) continue;
    parent[a] = b;
    basic[k] = 1;
  }
  std::vector<unsigned char> root_has_slack(static_cast<std::size_t>(2 * n), 0);
  for (int node = 0; node < 2 * n; ++node) {  // rows: robots 1..n, places n+1..2n
    const int root = find(node);
    const bool slack = !root_has_slack[root];
    root_has_slack[root] = 1;
    glp_set_row_stat(lp, node + 1, slack ? GLP_BS : GLP_NS);
  }
  for (std::size_t k = 0; k < columns.size(); ++k)
    glp_set_col_stat(lp, static_cast<int>(k) + 1, basic[k] ? GLP_BS : GLP_NL);
}

int method_code(LpMethod m) { return m == LpMethod::Dual ? GLP_DUALP : GLP_PRIMAL; }

void run_simplex(glp_prob* lp, LpMethod method, const GlpkOptions& options, SolveStats& stats) {
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.meth = method_code(method);
  parm.tol_dj = options.simplex_dual_tolerance;
  parm.presolve = GLP_OFF;  // keep the warm basis
  const int before = glp_get_it_cnt(lp);
  const int ret = glp_simplex(lp, &parm);
  ++stats.lp_solves;
  stats.simplex_iterations += glp_get_it_cnt(lp) - before;
  if (ret != 0 || glp_get_status(lp) != GLP_OPT)
    throw std::runtime_error("GLPK simplex failed on the assignment LP (glp_simplex returned " +
                             std::to_string(ret) + ", status " +
                             std::to_string(glp_get_status(lp)) + ")");
}

void run_interior(glp_prob* lp, SolveStats& stats) {
  glp_iptcp parm;
  glp_init_iptcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  const int ret = glp_interior(lp, &parm);
  ++stats.lp_solves;
  if (ret != 0 || glp_ipt_status(lp) != GLP_OPT)
    throw std::runtime_error(
        "GLPK interior point failed on the assignment LP (glp_interior "
        "returned " +
        std::to_string(ret) + ")");
}

// Integral assignment from the LP solution; repairs a fractional one (see the design note).
std::vector<int> read_assignment(glp_prob* lp, const LpBuilder& builder, int n, bool interior,
                                 SolveStats& stats) {
  const auto& columns = builder.columns();
  std::vector<double> x(columns.size());
  for (std::size_t k = 0; k < columns.size(); ++k)
    x[k] = interior ? glp_ipt_col_prim(lp, static_cast<int>(k) + 1)
                    : glp_get_col_prim(lp, static_cast<int>(k) + 1);
  bool integral = true;
  std::vector<int> col_of_row(static_cast<std::size_t>(n), -1);
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (std::abs(x[k] - std::round(x[k])) > 1e-9) integral = false;
    if (x[k] > 0.5) {
      if (col_of_row[columns[k].r] >= 0) integral = false;
      col_of_row[columns[k].r] = columns[k].p;
    }
  }
  if (integral && is_perfect_matching(static_cast<std::size_t>(n), col_of_row)) return col_of_row;

  ++stats.fractional_repairs;
  for (const double threshold : {1e-6, 1e-9, -1.0}) {
    // Support adjacency by row, each row's columns in increasing p (deterministic).
    std::vector<std::vector<int>> adjacency(static_cast<std::size_t>(n));
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (x[k] > threshold) {
        adjacency[columns[k].r].push_back(columns[k].p);
        order.push_back(k);
      }
    for (auto& a : adjacency) std::sort(a.begin(), a.end());
    // Greedy start by decreasing x, then Hopcroft-Karp inside the support.
    std::stable_sort(order.begin(), order.end(),
                     [&x](std::size_t a, std::size_t b) { return x[a] > x[b]; });
    std::vector<int> cor(static_cast<std::size_t>(n), -1), roc(static_cast<std::size_t>(n), -1);
    for (const std::size_t k : order)
      if (cor[columns[k].r] < 0 && roc[columns[k].p] < 0) {
        cor[columns[k].r] = columns[k].p;
        roc[columns[k].p] = columns[k].r;
      }
    auto neighbours = [&adjacency](int r, auto&& visit) {
      for (const int p : adjacency[static_cast<std::size_t>(r)]) visit(p);
    };
    if (detail::maximum_matching(n, neighbours, cor, roc) == n) return cor;
  }
  throw std::runtime_error("GLPK returned an LP solution with no perfect matching in its support");
}

}  // namespace

Assignment solve_glpk(const CostMatrix& costs, const GlpkOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  costs.validate();
  const int n = static_cast<int>(costs.size());
  Assignment result;
  result.stats.engine = options.formulation == LpFormulation::Dense ? "glpk-dense" : "glpk";
  if (n == 0) return result;

  std::unique_lock<std::mutex> lock;  // released after the problem is deleted
  if (glpk_thread_local()) {
    thread_local GlpkThreadEnvironment environment;
    (void)environment;
  } else {
    lock = std::unique_lock<std::mutex>(glpk_global_mutex());
    glp_term_out(GLP_OFF);  // one shared environment: never freed while others may use it
  }

  Problem lp(glp_create_prob());
  // GLPK's tolerances are absolute, so the costs are scaled by a power of two (exact) that
  // brings the largest allowed cost into [1, 2); duals are scaled back the same way.
  double cmax = 0.0;
  for (const double c : costs.data())
    if (c != kForbidden) cmax = std::max(cmax, c);
  const int scale_exponent = cmax > 0.0 ? -std::ilogb(cmax) : 0;
  const double scale = std::ldexp(1.0, scale_exponent);
  LpBuilder builder(costs, scale_exponent, lp.get());

  // Seed matching and first columns.
  const bool dense = options.formulation == LpFormulation::Dense;
  std::vector<Pair> first;
  std::vector<int> seed;
  std::vector<double> start_v;  // the auction's column prices, if any
  if (!dense && options.start == LpStart::Auction) {
    detail::AuctionSchedule schedule;
    schedule.last_epsilon = options.auction_last_epsilon;
    detail::AuctionResult a = detail::epsilon_scaling_auction(costs, schedule);
    result.stats.auction_bids = a.bids;
    if (a.completed) {
      first = best_pairs(costs, a.v, options.initial_neighbours);
      seed = std::move(a.col_of_row);
      start_v = std::move(a.v);
    }
  }
  if (seed.empty()) {
    first = best_pairs(costs, std::vector<double>(static_cast<std::size_t>(n), 0.0),
                       dense ? 1 : options.initial_neighbours);
    seed = seed_matching(costs, first);
  }
  for (int r = 0; r < n; ++r) first.push_back({r, seed[static_cast<std::size_t>(r)]});
  if (dense) {
    first.clear();
    for (int r = 0; r < n; ++r)
      for (int p = 0; p < n; ++p)
        if (costs(static_cast<std::size_t>(r), static_cast<std::size_t>(p)) != kForbidden)
          first.push_back({r, p});
  }
  builder.add(first);

  if (options.method == LpMethod::Dual) {
    // All-slack basis: costs >= 0 make it dual feasible (every reduced cost is c >= 0).
    glp_std_basis(lp.get());
  } else if (!start_v.empty()) {
    tree_basis(lp.get(), builder.columns(), costs, seed, start_v);
  } else {
    // Hand-made feasible basis: the seed columns and the slacks of the place rows.
    for (int i = 1; i <= n; ++i) glp_set_row_stat(lp.get(), i, GLP_NS);
    for (int i = n + 1; i <= 2 * n; ++i) glp_set_row_stat(lp.get(), i, GLP_BS);
    const auto& columns = builder.columns();
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (seed[static_cast<std::size_t>(columns[k].r)] == columns[k].p)
        glp_set_col_stat(lp.get(), static_cast<int>(k) + 1, GLP_BS);
  }

  const bool interior = options.method == LpMethod::Interior;
  std::vector<double> u(static_cast<std::size_t>(n)), v(static_cast<std::size_t>(n));
  auto read_duals = [&] {
    for (int i = 0; i < n; ++i) {
      u[i] = interior ? glp_ipt_row_dual(lp.get(), i + 1) : glp_get_row_dual(lp.get(), i + 1);
      v[i] =
          interior ? glp_ipt_row_dual(lp.get(), n + i + 1) : glp_get_row_dual(lp.get(), n + i + 1);
    }
  };

  if (interior)
    run_interior(lp.get(), result.stats);
  else
    run_simplex(lp.get(), options.method, options, result.stats);
  read_duals();

  if (!dense) {
    const auto per_robot = static_cast<std::size_t>(options.columns_per_robot);
    std::vector<std::pair<double, int>> best;  // most negative reduced costs of one robot
    std::vector<Pair> violated;
    while (true) {
      ++result.stats.pricing_rounds;
      violated.clear();
      for (int r = 0; r < n; ++r) {
        best.clear();
        const double* row = costs.row(static_cast<std::size_t>(r)).data();
        const double ur = u[r];
        for (int p = 0; p < n; ++p) {
          const double c = row[p] * scale;  // a power of two: exact
          if (c == kForbidden) continue;
          const double d = c - ur - v[p];
          if (!(d <
                -options.pricing_tolerance * (1.0 + std::abs(c) + std::abs(ur) + std::abs(v[p]))))
            continue;
          if (builder.contains(r, p)) continue;  // GLPK's own tolerance said optimal
          if (best.size() < per_robot) {
            best.push_back({d, p});
            std::push_heap(best.begin(), best.end());  // max-heap: least negative on top
          } else if (d < best.front().first) {
            std::pop_heap(best.begin(), best.end());
            best.back() = {d, p};
            std::push_heap(best.begin(), best.end());
          }
        }
        std::sort(best.begin(), best.end());
        for (const auto& [d, p] : best) violated.push_back({r, p});
      }
      if (violated.empty()) break;
      builder.add(violated);
      run_simplex(lp.get(), LpMethod::Primal, options, result.stats);
      read_duals();
    }
  }

  result.column_of_row = read_assignment(lp.get(), builder, n, interior, result.stats);
  result.cost = assignment_cost(costs, result.column_of_row);
  result.stats.lp_columns = static_cast<long>(builder.columns().size());
  for (double& x : v) x = std::ldexp(x, -scale_exponent);
  result.stats.lower_bound = dual_lower_bound(costs, v);
  lp.reset();
  result.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace swarmform::assignment
