// Percentile definition (Hyndman-Fan type 7) against hand-computed values, mean and SD.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "swarmform/reports/statistics.hpp"

using namespace swarmform::reports;

TEST(Percentile, Type7HandComputed) {
  const std::vector<double> v{1.0, 2.0, 3.0, 4.0};
  // h = (n - 1) p = 3 p.
  EXPECT_DOUBLE_EQ(percentile_sorted(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile_sorted(v, 0.25), 1.75);  // h = 0.75
  EXPECT_DOUBLE_EQ(percentile_sorted(v, 0.5), 2.5);    // h = 1.5
  EXPECT_DOUBLE_EQ(percentile_sorted(v, 0.75), 3.25);  // h = 2.25
  EXPECT_DOUBLE_EQ(percentile_sorted(v, 0.9), 3.7);    // h = 2.7
  EXPECT_DOUBLE_EQ(percentile_sorted(v, 1.0), 4.0);
}

TEST(Percentile, MatchesRAndNumpyDefault) {
  // R: quantile(x, c(.1, .5, .9)) with the default type = 7 gives 1.042, 1.29, 2.038.
  const std::vector<double> v{1.07, 1.14, 1.29, 1.51, 1.73, 2.5, 1.0};
  EXPECT_NEAR(percentile(v, 0.1), 1.042, 1e-12);
  EXPECT_NEAR(percentile(v, 0.9), 2.038, 1e-12);  // h = 5.4: 1.73 + 0.4 (2.5 - 1.73)
  EXPECT_NEAR(percentile(v, 0.5), 1.29, 1e-12);
}

TEST(Percentile, SingleValueAndErrors) {
  const std::vector<double> one{7.5};
  EXPECT_DOUBLE_EQ(percentile_sorted(one, 0.1), 7.5);
  EXPECT_DOUBLE_EQ(percentile_sorted(one, 0.9), 7.5);
  EXPECT_THROW(percentile_sorted(std::vector<double>{}, 0.5), std::invalid_argument);
  EXPECT_THROW(percentile_sorted(one, 1.5), std::invalid_argument);
}

TEST(Statistics, MeanAndSampleSd) {
  const std::vector<double> v{2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(mean(v), 5.0);
  EXPECT_NEAR(sample_sd(v), std::sqrt(32.0 / 7.0), 1e-12);  // divisor n - 1
  EXPECT_EQ(sample_sd(std::vector<double>{3.0}), 0.0);
  EXPECT_TRUE(std::isnan(mean(std::vector<double>{})));
}

TEST(Statistics, SummaryIsOrderIndependent) {
  const Summary a = summarise({5, 1, 4, 2, 3});
  const Summary b = summarise({1, 2, 3, 4, 5});
  EXPECT_EQ(a.count, 5);
  EXPECT_DOUBLE_EQ(a.median, 3.0);
  EXPECT_DOUBLE_EQ(a.p10, 1.4);
  EXPECT_DOUBLE_EQ(a.p90, 4.6);
  EXPECT_DOUBLE_EQ(a.p25, b.p25);
  EXPECT_DOUBLE_EQ(a.mean, 3.0);
  EXPECT_EQ(summarise({}).count, 0);
}
