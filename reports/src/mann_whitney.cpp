// The Mann-Whitney U test (mann_whitney.hpp).
//
// Design note: U comes from the ranks of the pooled sample (midranks for ties), U_x = R_x -
// n1 (n1 + 1) / 2, which equals #(x > y) + #(x == y) / 2 without the O(n1 n2) double loop.
// The exact null distribution is the recurrence of Mann and Whitney (1947): of the arrangements
// of m x's and n y's, those ending in an x have that x above all n y's (it adds n to U), those
// ending in a y add nothing, so c(m, n, k) = c(m - 1, n, k - n) + c(m, n - 1, k). We keep one
// (n + 1) x (k + 1) layer per m. With ties the exact distribution would depend on the tie
// pattern (a permutation test); the benchmark times and ratios we test are continuous, so ties
// are rare and the tie-corrected normal approximation (e.g. Lehmann, Nonparametrics, 1975,
// eq. 1.48) is enough there.
#include "swarmform/reports/mann_whitney.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace swarmform::reports {

double mann_whitney_exact_cdf(int n1, int n2, double u) {
  if (n1 < 1 || n2 < 1 || n1 + n2 > kMannWhitneyExactMaxTotal)
    throw std::invalid_argument("mann_whitney_exact_cdf: need n1, n2 >= 1 and n1 + n2 <= " +
                                std::to_string(kMannWhitneyExactMaxTotal));
  const int max_u = n1 * n2;
  if (std::isnan(u)) throw std::invalid_argument("mann_whitney_exact_cdf: u is NaN");
  if (u < 0) return 0.0;
  if (u >= max_u) return 1.0;
  const int k_max = static_cast<int>(std::floor(u));
  // layer[n][k] = c(m, n, k) for the current m; c(0, n, k) = [k == 0].
  const auto width = static_cast<std::size_t>(max_u + 1);
  std::vector<double> prev(static_cast<std::size_t>(n2 + 1) * width, 0.0);
  for (int n = 0; n <= n2; ++n) prev[static_cast<std::size_t>(n) * width] = 1.0;
  std::vector<double> cur(prev.size(), 0.0);
  for (int m = 1; m <= n1; ++m) {
    std::fill(cur.begin(), cur.end(), 0.0);
    cur[0] = 1.0;  // c(m, 0, 0) = 1
    for (int n = 1; n <= n2; ++n) {
      const auto row = static_cast<std::size_t>(n) * width;
      for (int k = 0; k <= m * n; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        double c = cur[row - width + kk];  // ends in a y: c(m, n - 1, k)
        if (k >= n) c += prev[row + kk - static_cast<std::size_t>(n)];  // ends in an x
        cur[row + kk] = c;
      }
    }
    std::swap(prev, cur);
  }
  const auto row = static_cast<std::size_t>(n2) * width;
  double below = 0.0, total = 0.0;
  for (int k = 0; k <= max_u; ++k) {
    const double c = prev[row + static_cast<std::size_t>(k)];
    total += c;
    if (k <= k_max) below += c;
  }
  return below / total;
}

MannWhitneyResult mann_whitney(std::span<const double> x, std::span<const double> y) {
  if (x.empty() || y.empty()) throw std::invalid_argument("mann_whitney: empty sample");
  const std::size_t n1 = x.size(), n2 = y.size(), total = n1 + n2;
  struct Item {
    double v;
    bool first;
  };
  std::vector<Item> pooled;
  pooled.reserve(total);
  for (double v : x) pooled.push_back({v, true});
  for (double v : y) pooled.push_back({v, false});
  for (const Item& it : pooled)
    if (std::isnan(it.v)) throw std::invalid_argument("mann_whitney: NaN in a sample");
  std::sort(pooled.begin(), pooled.end(), [](const Item& a, const Item& b) { return a.v < b.v; });
  double rank_sum_x = 0.0, tie_term = 0.0;
  bool ties = false;
  for (std::size_t i = 0; i < total;) {
    std::size_t j = i;
    while (j < total && pooled[j].v == pooled[i].v) ++j;
    const double t = static_cast<double>(j - i);
    const double midrank = (static_cast<double>(i + 1) + static_cast<double>(j)) / 2.0;
    for (std::size_t k = i; k < j; ++k)
      if (pooled[k].first) rank_sum_x += midrank;
    if (t > 1) {
      ties = true;
      tie_term += t * t * t - t;
    }
    i = j;
  }
  const double d1 = static_cast<double>(n1), d2 = static_cast<double>(n2);
  const double dn = static_cast<double>(total);
  MannWhitneyResult r;
  r.u = rank_sum_x - d1 * (d1 + 1.0) / 2.0;
  if (!ties && total <= static_cast<std::size_t>(kMannWhitneyExactMaxTotal)) {
    const int a = static_cast<int>(n1), b = static_cast<int>(n2);
    const double lower = mann_whitney_exact_cdf(a, b, r.u);
    // P(U >= u) = P(U' <= n1 n2 - u) by the symmetry of the null distribution.
    const double upper = mann_whitney_exact_cdf(a, b, d1 * d2 - r.u);
    r.p = std::min(1.0, 2.0 * std::min(lower, upper));
    r.exact = true;
    return r;
  }
  const double var = d1 * d2 / 12.0 * ((dn + 1.0) - tie_term / (dn * (dn - 1.0)));
  if (!(var > 0.0)) return r;  // every value equal: no evidence of a shift
  const double z = std::max(0.0, std::abs(r.u - d1 * d2 / 2.0) - 0.5) / std::sqrt(var);
  r.p = std::min(1.0, std::erfc(z / std::sqrt(2.0)));
  return r;
}

}  // namespace swarmform::reports
