#pragma once
/// \file statistics.hpp
/// Summary statistics of the tables. ONE percentile definition is used everywhere:
/// Hyndman and Fan (1996) type 7, "linear interpolation between order statistics" (the default
/// of R's quantile(), NumPy's percentile() and Excel's PERCENTILE.INC): for sorted values
/// x_0 <= ... <= x_{n-1} and p in [0, 1], h = (n - 1) p, and
///     Q(p) = x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h)).
/// The thesis does not say which definition it used.
#include <span>
#include <vector>

namespace swarmform::reports {

/// Hyndman-Fan type 7 percentile of `sorted` (ascending, non-empty) at p in [0, 1]. O(1).
/// Throws std::invalid_argument when `sorted` is empty or p is outside [0, 1].
double percentile_sorted(std::span<const double> sorted, double p);
/// Same on unsorted values (copies and sorts them). O(n log n).
double percentile(std::span<const double> values, double p);
/// Arithmetic mean; NaN for no values.
double mean(std::span<const double> values);
/// Sample standard deviation (divisor n - 1); 0 for one value, NaN for none.
double sample_sd(std::span<const double> values);

/// The five-number summary used by Table 3.2 and the box plots.
struct Summary {
  int count = 0;        ///< number of values
  double p10 = 0.0;     ///< 10th percentile (type 7)
  double p25 = 0.0;     ///< 25th percentile
  double median = 0.0;  ///< 50th percentile
  double p75 = 0.0;     ///< 75th percentile
  double p90 = 0.0;     ///< 90th percentile
  double mean = 0.0;    ///< arithmetic mean
  double min = 0.0;     ///< smallest value
  double max = 0.0;     ///< largest value
};
/// Summary of `values` (any order). count == 0 and NaN fields for no values.
Summary summarise(std::vector<double> values);

}  // namespace swarmform::reports
