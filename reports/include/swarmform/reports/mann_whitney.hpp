#pragma once
/// \file mann_whitney.hpp
/// The two-sided Mann-Whitney U test (Mann and Whitney, 1947, "On a test of whether one of two
/// random variables is stochastically larger than the other", Ann. Math. Statist. 18(1),
/// 50-60): the rank test behind both regression gates (bench_compare.hpp, science_compare.hpp).
/// It assumes nothing about the shape of the distributions, which suits benchmark repetitions
/// (skewed by scheduler noise) and convergence-time ratios (bounded below, long right tail).
#include <span>

namespace swarmform::reports {

/// Result of mann_whitney().
struct MannWhitneyResult {
  double u = 0.0;      ///< U of the first sample: #(x > y) + #(x == y) / 2, in [0, n1 n2]
  double p = 1.0;      ///< two-sided p-value, in (0, 1]
  bool exact = false;  ///< p from the exact null distribution (else the normal approximation)
};

/// Largest n1 + n2 for which the exact distribution is used (when there are no ties): the
/// counts stay below 2^53 (C(60, 30) ~ 1.2e17 would not; C(50, 25) ~ 1.3e14 does), so the
/// DP in doubles is exact. Cost O(n1 n2^2) <= ~4e4 operations at the limit.
inline constexpr int kMannWhitneyExactMaxTotal = 50;

/// P(U <= u) under H0 (no ties, every arrangement of n1 + n2 ranks equally likely), from the
/// exact distribution: counts c(m, n, k) = c(m - 1, n, k - n) + c(m, n - 1, k) (Mann and
/// Whitney 1947, eq. 1). n1, n2 >= 1 and n1 + n2 <= kMannWhitneyExactMaxTotal; u is floored.
/// Throws std::invalid_argument outside that range.
double mann_whitney_exact_cdf(int n1, int n2, double u);

/// Two-sided Mann-Whitney U test of samples x and y (any order, each non-empty; NaNs are not
/// allowed). Exact p = min(1, 2 min(P(U <= u), P(U >= u))) when there are no ties and
/// n1 + n2 <= kMannWhitneyExactMaxTotal; otherwise the normal approximation with the tie
/// correction of the variance, sigma^2 = n1 n2 / 12 ((N + 1) - sum(t^3 - t) / (N (N - 1))), and
/// a continuity correction of 1/2. All values equal: p = 1. O((n1 + n2) log(n1 + n2)) plus the
/// exact DP. Throws std::invalid_argument on an empty sample or a NaN.
MannWhitneyResult mann_whitney(std::span<const double> x, std::span<const double> y);

}  // namespace swarmform::reports
