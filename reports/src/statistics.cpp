// Statistics of the tables: Hyndman-Fan type 7 percentiles (see statistics.hpp), mean, SD.
#include "swarmform/reports/statistics.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "swarmform/reports/run_record.hpp"

namespace swarmform::reports {

namespace {
bool same_double(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
}  // namespace

bool same_result(const RunRecord& a, const RunRecord& b) {
  return a.scenario == b.scenario && a.run == b.run && a.seed == b.seed && a.n == b.n &&
         a.columns == b.columns && a.policy == b.policy && a.baseline == b.baseline &&
         a.converged == b.converged && a.label == b.label &&
         same_double(a.convergence_time_s, b.convergence_time_s) &&
         same_double(a.optimal_time_s, b.optimal_time_s) && same_double(a.ratio, b.ratio) &&
         a.contacts == b.contacts &&
         same_double(a.deepest_penetration_m, b.deepest_penetration_m) &&
         same_double(a.longest_path_m, b.longest_path_m) &&
         same_double(a.assignment_cost_m2, b.assignment_cost_m2);
}

double percentile_sorted(std::span<const double> sorted, double p) {
  if (sorted.empty()) throw std::invalid_argument("percentile of no values");
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("percentile p must be in [0, 1]");
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  const double frac = h - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]);
}

double percentile(std::span<const double> values, double p) {
  std::vector<double> v(values.begin(), values.end());
  std::sort(v.begin(), v.end());
  return percentile_sorted(v, p);
}

double mean(std::span<const double> values) {
  if (values.empty()) return std::nan("");
  double s = 0.0;
  for (double v : values) s += v;  // fixed order: deterministic
  return s / static_cast<double>(values.size());
}

double sample_sd(std::span<const double> values) {
  if (values.empty()) return std::nan("");
  if (values.size() == 1) return 0.0;
  const double m = mean(values);
  double s = 0.0;
  for (double v : values) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(values.size() - 1));
}

Summary summarise(std::vector<double> values) {
  Summary s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) {
    const double nan = std::nan("");
    s.p10 = s.p25 = s.median = s.p75 = s.p90 = s.mean = s.min = s.max = nan;
    return s;
  }
  std::sort(values.begin(), values.end());
  s.p10 = percentile_sorted(values, 0.10);
  s.p25 = percentile_sorted(values, 0.25);
  s.median = percentile_sorted(values, 0.50);
  s.p75 = percentile_sorted(values, 0.75);
  s.p90 = percentile_sorted(values, 0.90);
  s.mean = mean(values);
  s.min = values.front();
  s.max = values.back();
  return s;
}

}  // namespace swarmform::reports
