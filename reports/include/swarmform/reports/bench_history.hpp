#pragma once
/// \file bench_history.hpp
/// The nightly performance history: ci/history/bench.csv, one line per benchmark per night
/// (date, commit, benchmark, median CPU time [ns]), and its SVG trend of the last nights.
/// The trend is drawn here rather than with svg.hpp's scatter_svg because a trend needs lines
/// and a y axis around 100 % (scatter_svg starts its axes at 0 and has no lines).
#include <string>
#include <vector>

#include "swarmform/reports/bench_compare.hpp"

namespace swarmform::reports {

/// The header line of bench.csv (no newline).
inline constexpr const char* kBenchHistoryHeader = "date,commit,benchmark,median_cpu_time_ns";

/// One line of bench.csv.
struct HistoryPoint {
  std::string date;       ///< e.g. "2026-12-16" (UTC), any text without a comma
  std::string commit;     ///< git commit (may end in "-dirty")
  std::string benchmark;  ///< run_name
  double median = 0.0;    ///< median of the metric over the night's repetitions
};

/// The lines (each ending in '\n', no header) to append for one night's file: one per
/// benchmark, in file order, median of its repetitions. Throws std::invalid_argument when date
/// or commit contains a comma or a newline.
std::string bench_history_lines(const BenchFile& night, const std::string& date,
                                const std::string& commit);

/// Parses bench.csv text (header first). Throws std::runtime_error naming the line when a line
/// does not have four fields or the median is not a number.
std::vector<HistoryPoint> parse_bench_history(const std::string& text);

/// Trend of the last `nights` nights (a night = a distinct (date, commit) in file order): one
/// line per benchmark, y = median / the benchmark's median on the first night shown x 100 %, so
/// every benchmark starts at 100 and a slowdown goes up. Deterministic text.
std::string bench_trend_svg(const std::vector<HistoryPoint>& points, int nights = 30);

}  // namespace swarmform::reports
