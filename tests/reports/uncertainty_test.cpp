// Uncertainty of the tables (issue 8): Student t CDF and quantile against closed forms (1 and
// 2 dof), published table values, mpmath (30 digits) and round trips; the incomplete beta
// against its binomial closed form; Welch's test against hand-computed examples; the t
// interval; the seeded bootstrap's determinism, order independence and coverage.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "swarmform/core/rng.hpp"
#include "swarmform/reports/statistics.hpp"

using namespace swarmform::reports;

namespace {

constexpr double kPi = std::numbers::pi;

double binomial(int n, int k) {
  double c = 1.0;
  for (int j = 1; j <= k; ++j) c = c * (n - k + j) / j;
  return c;
}

/// I_x(a, b) for integer a, b: P(Binomial(a + b - 1, x) >= a), an independent closed form.
double beta_by_binomial_sum(int a, int b, double x) {
  const int n = a + b - 1;
  double s = 0.0;
  for (int j = a; j <= n; ++j) s += binomial(n, j) * std::pow(x, j) * std::pow(1.0 - x, n - j);
  return s;
}

bool same_bits(const Interval& a, const Interval& b) {
  return std::bit_cast<std::uint64_t>(a.low) == std::bit_cast<std::uint64_t>(b.low) &&
         std::bit_cast<std::uint64_t>(a.high) == std::bit_cast<std::uint64_t>(b.high);
}

bool same_bits(const SummaryIntervals& a, const SummaryIntervals& b) {
  return same_bits(a.p10, b.p10) && same_bits(a.p25, b.p25) && same_bits(a.median, b.median) &&
         same_bits(a.p75, b.p75) && same_bits(a.p90, b.p90) && same_bits(a.mean, b.mean);
}

std::vector<double> uniform_sample(std::uint64_t seed, int n, double lo, double hi) {
  swarmform::Rng rng(seed);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& x : v) x = rng.uniform(lo, hi);
  return v;
}

}  // namespace

TEST(IncompleteBeta, MatchesBinomialClosedForm) {
  for (int a : {1, 2, 3, 7, 20})
    for (int b : {1, 2, 5, 13})
      for (double x : {0.01, 0.2, 0.3, 0.5, 0.77, 0.99})
        EXPECT_NEAR(regularized_incomplete_beta(a, b, x), beta_by_binomial_sum(a, b, x), 1e-13)
            << "a=" << a << " b=" << b << " x=" << x;
  EXPECT_NEAR(regularized_incomplete_beta(2, 3, 0.3), 0.3483,
              1e-15);  // 6(.09)(.49)+4(.027)(.7)+.0081
  EXPECT_EQ(regularized_incomplete_beta(2.5, 0.5, 0.0), 0.0);
  EXPECT_EQ(regularized_incomplete_beta(2.5, 0.5, 1.0), 1.0);
}

TEST(IncompleteBeta, NonIntegerAgainstMpmath) {
  // mpmath.betainc(a, b, 0, x, regularized=True) at 30 digits.
  EXPECT_NEAR(regularized_incomplete_beta(2.5, 0.5, 0.3), 0.018927124071945652, 1e-15);
  EXPECT_NEAR(regularized_incomplete_beta(30, 40, 0.45), 0.64474800855856811, 1e-13);
  // Symmetry I_x(a, b) = 1 - I_{1-x}(b, a).
  EXPECT_NEAR(regularized_incomplete_beta(3.3, 1.7, 0.6),
              1.0 - regularized_incomplete_beta(1.7, 3.3, 0.4), 1e-14);
  EXPECT_THROW(regularized_incomplete_beta(0.0, 1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(regularized_incomplete_beta(1.0, 1.0, 1.5), std::invalid_argument);
}

TEST(StudentT, OneDofIsCauchy) {
  // Quantile tan(pi (p - 1/2)); near p = 0 or 1 that form is ill-conditioned in doubles
  // (pi (p - 1/2) rounds next to the pole), so the tails use the equal -1 / tan(pi p) and
  // 1 / tan(pi (1 - p)) (1 - p is exact for p >= 1/2).
  for (double p : {1e-9, 0.001, 0.025, 0.1, 0.3, 0.5, 0.6, 0.9, 0.975, 0.999}) {
    const double expected = p < 0.5 ? -1.0 / std::tan(kPi * p) : 1.0 / std::tan(kPi * (1.0 - p));
    EXPECT_NEAR(student_t_quantile(p, 1.0), expected, 1e-12 * std::max(1.0, std::abs(expected)))
        << p;
    if (p >= 0.01 && p <= 0.99) {
      EXPECT_NEAR(student_t_quantile(p, 1.0), std::tan(kPi * (p - 0.5)), 1e-12 * 100) << p;
    }
  }
  for (double t : {-50.0, -3.0, -0.2, 0.0, 0.7, 12.0, 1e6})
    EXPECT_NEAR(student_t_cdf(t, 1.0), 0.5 + std::atan(t) / kPi, 1e-15) << t;
}

TEST(StudentT, TwoDofClosedForm) {
  for (double p : {0.001, 0.05, 0.2, 0.5, 0.75, 0.95, 0.9999}) {
    const double expected = (2.0 * p - 1.0) / std::sqrt(2.0 * p * (1.0 - p));
    EXPECT_NEAR(student_t_quantile(p, 2.0), expected, 1e-12 * std::max(1.0, std::abs(expected)))
        << p;
  }
  for (double t : {-20.0, -1.0, 0.3, 4.0})
    EXPECT_NEAR(student_t_cdf(t, 2.0), 0.5 + t / (2.0 * std::sqrt(2.0 + t * t)), 1e-15) << t;
}

TEST(StudentT, PublishedTableValues) {
  // Critical values as printed in t tables (6 decimals).
  EXPECT_NEAR(student_t_quantile(0.975, 29), 2.045230, 5e-7);
  EXPECT_NEAR(student_t_quantile(0.975, 10), 2.228139, 5e-7);
  // 30-digit mpmath values (findroot on betainc), including non-integer dof as Welch uses.
  EXPECT_NEAR(student_t_quantile(0.975, 29), 2.0452296421327039, 1e-13);
  EXPECT_NEAR(student_t_quantile(0.9, 4.5), 1.5008853175085577, 1e-13);
  EXPECT_NEAR(student_t_quantile(0.995, 100), 2.6258905214380176, 1e-12);
  EXPECT_NEAR(student_t_quantile(0.025, 3), -3.1824463052837095, 1e-13);
  EXPECT_NEAR(student_t_quantile(0.999999, 7), 14.241469651921153, 1e-10);
  EXPECT_NEAR(student_t_cdf(2.0, 5), 0.94903026058507082, 1e-15);
  EXPECT_NEAR(student_t_cdf(-1.3, 2.5), 0.15024339463535412, 1e-15);
  EXPECT_NEAR(student_t_cdf(0.5, 30), 0.68963849755743636, 1e-15);
  EXPECT_NEAR(student_t_sf(10.0, 3), 1.0 - 0.99893580047079292, 1e-16);
  EXPECT_NEAR(student_t_cdf(-40.0, 1.5), 0.0014898121954656227, 1e-17);
  // Large dof tends to the normal: z_{0.975} = 1.959964.
  EXPECT_NEAR(student_t_quantile(0.975, 1e5), 1.959964, 1e-4);
}

TEST(StudentT, SymmetryAndRoundTrips) {
  for (double dof : {0.7, 1.0, 2.0, 3.5, 9.0, 29.0, 58.3, 400.0}) {
    for (double p : {1e-6, 0.01, 0.025, 0.2, 0.45, 0.5, 0.55, 0.8, 0.975, 0.99, 1 - 1e-6}) {
      const double t = student_t_quantile(p, dof);
      EXPECT_NEAR(student_t_cdf(t, dof), p, 1e-13 * std::max(1.0, p / (1 - p))) << dof << " " << p;
    }
    // Symmetry Q(1 - p) = -Q(p), on p >= 1/2 where 1 - p is exact (Sterbenz).
    for (double p : {0.5, 0.55, 0.8, 0.975, 0.99, 0.999999}) {
      const double t = student_t_quantile(p, dof);
      EXPECT_NEAR(student_t_quantile(1.0 - p, dof), -t, 1e-13 * std::max(1.0, std::abs(t)))
          << dof << " " << p;
    }
    for (double t : {0.1, 1.0, 3.0, 30.0}) {
      EXPECT_NEAR(student_t_cdf(-t, dof), 1.0 - student_t_cdf(t, dof), 1e-15);
      EXPECT_NEAR(student_t_sf(t, dof), student_t_cdf(-t, dof), 1e-18);
    }
    EXPECT_EQ(student_t_cdf(0.0, dof), 0.5);
    EXPECT_EQ(student_t_quantile(0.5, dof), 0.0);
  }
  EXPECT_EQ(student_t_quantile(1.0, 4), std::numeric_limits<double>::infinity());
  EXPECT_EQ(student_t_quantile(0.0, 4), -std::numeric_limits<double>::infinity());
  EXPECT_THROW(student_t_quantile(1.5, 4), std::invalid_argument);
  EXPECT_THROW(student_t_cdf(1.0, 0.0), std::invalid_argument);
}

TEST(TInterval, TwoValuesHandComputed) {
  // {12.0, 14.4}: mean 13.2, sd 1.2 sqrt(2), n = 2, t_{0.975, 1} = tan(0.475 pi).
  const std::vector<double> v{14.4, 12.0};
  const double half = std::tan(0.475 * kPi) * 1.2 * std::sqrt(2.0) / std::sqrt(2.0);
  const Interval i = t_interval(v);
  EXPECT_NEAR(i.low, 13.2 - half, 1e-10);
  EXPECT_NEAR(i.high, 13.2 + half, 1e-10);
  EXPECT_TRUE(i.contains(13.2));
  EXPECT_FALSE(i.contains(13.2 + 1.01 * half));
  EXPECT_FALSE(t_interval(std::vector<double>{1.0}).defined());
  EXPECT_FALSE(Interval{}.contains(0.0));
  EXPECT_THROW(t_interval(v, 1.0), std::invalid_argument);
}

TEST(TInterval, CoverageOnUniformData) {
  // 1000 samples of 30 from U(0, 1): a 95 % interval should cover 0.5 about 950 times
  // (binomial SD ~7); a wrong quantile (z instead of t, or sd / n) moves this far outside.
  int covered = 0;
  for (int k = 0; k < 1000; ++k)
    covered += t_interval(uniform_sample(1000 + k, 30, 0.0, 1.0)).contains(0.5) ? 1 : 0;
  EXPECT_GE(covered, 925);
  EXPECT_LE(covered, 975);
}

TEST(Welch, HandComputedExample) {
  // A = {1..5}: mean 3, s^2 = 2.5; B = {2, 4, ..., 14}: mean 8, s^2 = 56 / 3.
  // v1 = 2.5 / 5 = 0.5, v2 = (56 / 3) / 7 = 8 / 3; se^2 = 19 / 6;
  // t = -5 / sqrt(19 / 6) = -2.80975743...;
  // dof = (19 / 6)^2 / (0.5^2 / 4 + (8 / 3)^2 / 6) = (361 / 36) / (1 / 16 + 32 / 27) = 8.03710575...
  // p = 2 P(T_dof > |t|) = 0.0227472552796709 (mpmath).
  const WelchResult w = welch_test(3.0, std::sqrt(2.5), 5, 8.0, std::sqrt(56.0 / 3.0), 7);
  EXPECT_NEAR(w.t, -5.0 / std::sqrt(19.0 / 6.0), 1e-14);
  EXPECT_NEAR(w.dof, (361.0 / 36.0) / (1.0 / 16.0 + 32.0 / 27.0), 1e-12);
  EXPECT_NEAR(w.dof, 8.0371057513914657, 1e-12);
  EXPECT_NEAR(w.p, 0.022747255279670925, 1e-13);
}

TEST(Welch, TwoDofClosedForm) {
  // Equal SDs 1 and n = 2 each: se^2 = 1, t = difference, dof = 1 / (1/4 + 1/4) = 2, and with
  // 2 dof p = 1 - |t| / sqrt(2 + t^2).
  for (double d : {0.5, 1.0, 3.0}) {
    const WelchResult w = welch_test(d, 1.0, 2, 0.0, 1.0, 2);
    EXPECT_NEAR(w.t, d, 1e-15);
    EXPECT_NEAR(w.dof, 2.0, 1e-15);
    EXPECT_NEAR(w.p, 1.0 - d / std::sqrt(2.0 + d * d), 1e-14) << d;
  }
  EXPECT_NEAR(welch_test(1.0, 1.0, 2, 1.0, 1.0, 2).p, 1.0, 1e-15);   // identical means
  EXPECT_TRUE(std::isnan(welch_test(1.0, 1.0, 1, 0.0, 1.0, 30).p));  // n < 2
  EXPECT_TRUE(std::isnan(welch_test(1.0, 0.0, 5, 0.0, 0.0, 30).p));  // no spread
  EXPECT_TRUE(std::isnan(welch_test(1.0, 1.0, 5, std::nan(""), 1.0, 30).p));
}

TEST(Bootstrap, DeterministicAndOrderIndependent) {
  std::vector<double> v = uniform_sample(7, 57, 1.0, 2.5);
  const SummaryIntervals a = bootstrap_summary(v, 42);
  const SummaryIntervals b = bootstrap_summary(v, 42);
  EXPECT_TRUE(same_bits(a, b));
  std::reverse(v.begin(), v.end());
  std::rotate(v.begin(), v.begin() + 13, v.end());
  EXPECT_TRUE(same_bits(a, bootstrap_summary(v, 42)));   // shuffled input: same bits
  EXPECT_FALSE(same_bits(a, bootstrap_summary(v, 43)));  // the seed matters
  BootstrapOptions fewer;
  fewer.resamples = 200;
  EXPECT_FALSE(same_bits(a, bootstrap_summary(v, 42, fewer)));
}

TEST(Bootstrap, ContainsThePointEstimateAndNarrowsWithData) {
  for (int n : {20, 80, 320}) {
    const std::vector<double> v = uniform_sample(11 + n, n, 1.0, 3.0);
    const Summary s = summarise(v);
    const SummaryIntervals ci = bootstrap_summary(v, 5);
    EXPECT_TRUE(ci.p10.contains(s.p10)) << n;
    EXPECT_TRUE(ci.p25.contains(s.p25)) << n;
    EXPECT_TRUE(ci.median.contains(s.median)) << n;
    EXPECT_TRUE(ci.p75.contains(s.p75)) << n;
    EXPECT_TRUE(ci.p90.contains(s.p90)) << n;
    EXPECT_TRUE(ci.mean.contains(s.mean)) << n;
    EXPECT_GT(ci.mean.high - ci.mean.low, 0.0);
  }
  // Width of the mean's interval ~ 1 / sqrt(n): x16 data, about a quarter of the width.
  auto width = [](int n) {
    const SummaryIntervals ci = bootstrap_summary(uniform_sample(99, n, 0.0, 1.0), 3);
    return std::array<double, 2>{ci.mean.high - ci.mean.low, ci.median.high - ci.median.low};
  };
  const auto small = width(25), large = width(400);
  EXPECT_NEAR(large[0] / small[0], 0.25, 0.08);
  EXPECT_LT(large[1], 0.5 * small[1]);
}

TEST(Bootstrap, DegenerateInputs) {
  EXPECT_FALSE(bootstrap_summary({}, 1).median.defined());
  const SummaryIntervals one = bootstrap_summary({1.7}, 1);
  EXPECT_EQ(one.median.low, 1.7);
  EXPECT_EQ(one.median.high, 1.7);
  BootstrapOptions bad;
  bad.resamples = 5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.confidence = 1.0;
  EXPECT_THROW(bootstrap_summary({1.0, 2.0}, 1, bad), std::invalid_argument);
}

TEST(Bootstrap, CoverageOnUniformData) {
  // 300 samples of 60 from U(0, 1), B = 500: the true median and mean are 0.5, the true p90
  // is 0.9. Percentile-bootstrap intervals at 95 % cover them roughly 90-97 % of the time
  // (small-sample undercoverage); an interval of the wrong width would fall far outside.
  BootstrapOptions o;
  o.resamples = 500;
  int median = 0, mean = 0, p90 = 0;
  const int trials = 300;
  for (int k = 0; k < trials; ++k) {
    const SummaryIntervals ci =
        bootstrap_summary(uniform_sample(5000 + k, 60, 0.0, 1.0), 77 + k, o);
    median += ci.median.contains(0.5) ? 1 : 0;
    mean += ci.mean.contains(0.5) ? 1 : 0;
    p90 += ci.p90.contains(0.9) ? 1 : 0;
  }
  for (int c : {median, mean, p90}) {
    EXPECT_GE(c, 0.87 * trials);
    EXPECT_LE(c, 0.99 * trials);
  }
}

TEST(Bootstrap, NameHashIsFnv1a) {
  EXPECT_EQ(name_hash(""), 0xCBF29CE484222325ull);   // offset basis
  EXPECT_EQ(name_hash("a"), 0xAF63DC4C8601EC8Cull);  // published FNV-1a 64 test vector
  EXPECT_NE(name_hash("up to 40"), name_hash("up to 41"));
}
