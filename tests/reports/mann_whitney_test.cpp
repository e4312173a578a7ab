// Mann-Whitney U test (reports/mann_whitney.hpp): U against its definition, the exact null
// distribution against brute-force enumeration and closed forms, published critical values
// (two-sided alpha = 0.05), the tie-corrected normal approximation against a hand computation,
// symmetry in the two samples.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "swarmform/reports/mann_whitney.hpp"

using namespace swarmform::reports;

namespace {

double binomial(int n, int k) {
  double c = 1.0;
  for (int j = 1; j <= k; ++j) c = c * (n - k + j) / j;
  return c;
}

/// P(U <= u) by enumerating every choice of the x ranks among 1..n1+n2 (independent of the DP).
double brute_force_cdf(int n1, int n2, int u) {
  const int total = n1 + n2;
  long below = 0, all = 0;
  for (unsigned mask = 0; mask < (1u << total); ++mask) {
    if (__builtin_popcount(mask) != n1) continue;
    // U = #(x > y): for each x rank, the y ranks below it.
    int uu = 0, ys_below = 0;
    for (int r = 0; r < total; ++r) {
      if (mask & (1u << r))
        uu += ys_below;
      else
        ++ys_below;
    }
    ++all;
    below += uu <= u;
  }
  return static_cast<double>(below) / static_cast<double>(all);
}

TEST(MannWhitney, UCountsPairsWithHalfTies) {
  // x > y pairs: 3 > 1, 3 > 2, 5 > 1, 5 > 2, 5 > 3 (=5); ties 3 == 3 (1/2 each, one pair).
  const std::vector<double> x{3, 5}, y{1, 2, 3};
  EXPECT_DOUBLE_EQ(mann_whitney(x, y).u, 5.5);
  EXPECT_DOUBLE_EQ(mann_whitney(y, x).u, 6.0 - 5.5);  // U_x + U_y = n1 n2
}

TEST(MannWhitney, ExactCdfMatchesEnumeration) {
  for (int n1 = 1; n1 <= 6; ++n1)
    for (int n2 = 1; n2 <= 6; ++n2)
      for (int u = 0; u <= n1 * n2; ++u)
        EXPECT_NEAR(mann_whitney_exact_cdf(n1, n2, u), brute_force_cdf(n1, n2, u), 1e-15)
            << n1 << " " << n2 << " " << u;
}

TEST(MannWhitney, CompleteSeparationClosedForm) {
  // U = 0 has exactly one arrangement of C(n1 + n2, n1): two-sided p = 2 / C(n1 + n2, n1).
  for (int n : {3, 5, 9, 20}) {
    std::vector<double> x, y;
    for (int i = 0; i < n; ++i) {
      x.push_back(i);
      y.push_back(100 + i);
    }
    const MannWhitneyResult r = mann_whitney(x, y);
    EXPECT_TRUE(r.exact);
    EXPECT_DOUBLE_EQ(r.u, 0.0);
    EXPECT_NEAR(r.p, 2.0 / binomial(2 * n, n), 1e-12 * r.p) << n;
  }
  EXPECT_NEAR(mann_whitney(std::vector<double>{1, 2, 3}, std::vector<double>{4, 5, 6}).p, 0.1,
              1e-15);
}

TEST(MannWhitney, PublishedCriticalValuesTwoSided05) {
  // Critical U of the two-sided test at alpha = 0.05 for n1 = n2 = n (standard tables, e.g.
  // Siegel and Castellan 1988, Table J): the largest u with 2 P(U <= u) <= 0.05.
  const int n_values[] = {5, 6, 7, 8, 9, 10, 15, 20};
  const int critical[] = {2, 5, 8, 13, 17, 23, 64, 127};
  for (int i = 0; i < 8; ++i) {
    const int n = n_values[i], c = critical[i];
    EXPECT_LE(2 * mann_whitney_exact_cdf(n, n, c), 0.05) << n;
    EXPECT_GT(2 * mann_whitney_exact_cdf(n, n, c + 1), 0.05) << n;
  }
}

TEST(MannWhitney, SymmetricInTheSamples) {
  const std::vector<double> x{1.1, 2.3, 0.7, 5.2, 3.3, 4.1}, y{2.0, 6.1, 7.7, 3.9, 8.8};
  const MannWhitneyResult a = mann_whitney(x, y), b = mann_whitney(y, x);
  EXPECT_DOUBLE_EQ(a.u + b.u, 30.0);
  EXPECT_DOUBLE_EQ(a.p, b.p);
  EXPECT_TRUE(a.exact);
  // Ranks of x in the pooled 11: 0.7->1, 1.1->2, 2.3->4, 3.3->5, 4.1->7, 5.2->8: R = 27,
  // U = 27 - 21 = 6; P(U <= 6) for (6, 5) from the enumeration.
  EXPECT_DOUBLE_EQ(a.u, 6.0);
  EXPECT_NEAR(a.p, 2 * brute_force_cdf(6, 5, 6), 1e-15);
}

TEST(MannWhitney, TiesUseTheCorrectedNormalApproximation) {
  // x = {1, 2, 2, 3}, y = {2, 3, 3, 4}. Pooled ranks: 1 -> 1; 2 (x3) -> 3; 3 (x3) -> 6; 4 -> 8.
  // R_x = 1 + 3 + 3 + 6 = 13, U = 13 - 10 = 3. Tie groups of 3 and 3: sum(t^3 - t) = 48.
  // sigma^2 = 16 / 12 (9 - 48 / 56) = 10.857142..., z = (|3 - 8| - 0.5) / sigma.
  const std::vector<double> x{1, 2, 2, 3}, y{2, 3, 3, 4};
  const MannWhitneyResult r = mann_whitney(x, y);
  EXPECT_FALSE(r.exact);
  EXPECT_DOUBLE_EQ(r.u, 3.0);
  const double sigma = std::sqrt(16.0 / 12.0 * (9.0 - 48.0 / 56.0));
  EXPECT_NEAR(r.p, std::erfc(4.5 / sigma / std::sqrt(2.0)), 1e-15);
  EXPECT_DOUBLE_EQ(mann_whitney(y, x).p, r.p);
}

TEST(MannWhitney, LargeSamplesUseTheNormalApproximation) {
  // 30 vs 30 interleaved with a shift of 10 ranks: no ties, N = 60 > 50, normal.
  std::vector<double> x, y;
  for (int i = 0; i < 30; ++i) {
    x.push_back(2.0 * i);
    y.push_back(2.0 * i + 21.0);
  }
  const MannWhitneyResult r = mann_whitney(x, y);
  EXPECT_FALSE(r.exact);
  // #(x > y): x = 2i > 2j + 21 <=> j <= i - 11: sum_{i=11}^{29} (i - 10) = 190.
  EXPECT_DOUBLE_EQ(r.u, 190.0);
  const double sigma = std::sqrt(900.0 * 61.0 / 12.0);
  EXPECT_NEAR(r.p, std::erfc((450.0 - 190.0 - 0.5) / sigma / std::sqrt(2.0)), 1e-15);
}

TEST(MannWhitney, EqualSamplesAndBadInput) {
  const std::vector<double> same{2, 2, 2};
  EXPECT_DOUBLE_EQ(mann_whitney(same, same).p, 1.0);
  const std::vector<double> x{1, 2, 3};
  EXPECT_DOUBLE_EQ(mann_whitney(x, x).p, 1.0);
  EXPECT_THROW(mann_whitney(std::vector<double>{}, x), std::invalid_argument);
  EXPECT_THROW(mann_whitney(std::vector<double>{NAN}, x), std::invalid_argument);
  EXPECT_THROW(mann_whitney_exact_cdf(30, 30, 1), std::invalid_argument);
}

}  // namespace
