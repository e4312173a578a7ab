// The performance gate (bench_compare.hpp). Google Benchmark JSON: {"context": {...},
// "benchmarks": [{"name", "run_name", "run_type": "iteration" | "aggregate", "cpu_time",
// "real_time", "time_unit", <counters>...}, ...]}. Times are converted to ns so files written
// with different --benchmark_time_unit compare correctly.
#include "swarmform/reports/bench_compare.hpp"
#include "swarmform/reports/table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "swarmform/reports/mann_whitney.hpp"
#include "swarmform/reports/statistics.hpp"

namespace swarmform::reports {

namespace {

double ns_per_unit(const std::string& unit, const std::string& source) {
  if (unit == "ns") return 1.0;
  if (unit == "us") return 1e3;
  if (unit == "ms") return 1e6;
  if (unit == "s") return 1e9;
  throw std::runtime_error(source + ": unknown time_unit \"" + unit + "\"");
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

/// A number with 4 significant digits (medians span ns to s).
std::string sig4(double v) { return format("%.4g", v); }

}  // namespace

std::string read_text_bounded(const std::string& path, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string text;
  char chunk[1 << 16];
  while (in) {
    in.read(chunk, sizeof chunk);
    const auto got = static_cast<std::size_t>(in.gcount());
    if (text.size() + got > max_bytes)
      throw std::runtime_error(path + ": larger than " + std::to_string(max_bytes >> 20) +
                               " MiB (the limit for a benchmark JSON or history file); not read "
                               "further");
    text.append(chunk, got);
  }
  if (in.bad()) throw std::runtime_error("cannot read " + path);
  return text;
}

BenchFile parse_benchmark_json(const std::string& text, const std::string& source,
                               const std::string& metric) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(source + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("benchmarks") || !j["benchmarks"].is_array())
    throw std::runtime_error(source + ": no \"benchmarks\" array (not Google Benchmark JSON)");
  BenchFile file;
  // A string field of an object, "" when absent; any other type is an error naming the field.
  auto text_field = [&](const nlohmann::json& o, const char* key, const std::string& where) {
    if (!o.contains(key)) return std::string();
    if (!o[key].is_string()) throw std::runtime_error(where + ": \"" + key + "\" is not a string");
    return o[key].get<std::string>();
  };
  if (j.contains("context") && j["context"].is_object()) {
    const auto& c = j["context"];
    if (c.contains("cpu_model") && c["cpu_model"].is_string())
      file.cpu_model = c["cpu_model"].get<std::string>();
    if (c.contains("git_commit") && c["git_commit"].is_string())
      file.git_commit = c["git_commit"].get<std::string>();
  }
  const bool is_time = metric == "cpu_time" || metric == "real_time";
  std::vector<std::string> aggregated;  // run_names seen in aggregate rows
  std::set<std::string> iterated;       // run_names seen in repetition rows (any metric)
  std::set<std::string> aggregated_set;
  std::size_t row = 0;
  for (const auto& b : j["benchmarks"]) {
    ++row;
    const std::string where = source + ": benchmark row " + std::to_string(row);
    if (!b.is_object()) throw std::runtime_error(where + " is not an object");
    std::string name = text_field(b, "run_name", where);
    if (name.empty()) name = text_field(b, "name", where);
    if (name.empty()) throw std::runtime_error(where + " has no name");
    // Aggregates (mean, median, stddev, cv) summarise the repetitions we test directly.
    const std::string run_type = text_field(b, "run_type", where);
    if (run_type == "aggregate") {
      if (aggregated_set.insert(name).second) aggregated.push_back(name);
      continue;
    }
    iterated.insert(name);
    if (b.contains("error_occurred") && b["error_occurred"].is_boolean() &&
        b["error_occurred"].get<bool>())
      continue;
    if (!b.contains(metric)) {
      if (is_time) throw std::runtime_error(where + " (" + name + ") has no " + metric);
      continue;  // a counter only some benchmarks report
    }
    if (!b[metric].is_number())
      throw std::runtime_error(where + " (" + name + "): " + metric + " is not a number");
    double v = b[metric].get<double>();
    if (!std::isfinite(v) || (is_time && v < 0))
      throw std::runtime_error(where + " (" + name + "): " + metric + " = " + format("%g", v) +
                               (is_time ? ", expected a finite time >= 0" : ", expected finite"));
    if (is_time) {
      const std::string unit = text_field(b, "time_unit", where);
      v *= ns_per_unit(unit.empty() ? "ns" : unit, where);
    }
    auto it = std::find_if(file.series.begin(), file.series.end(),
                           [&](const BenchSeries& s) { return s.name == name; });
    if (it == file.series.end()) {
      file.series.push_back({name, {}});
      it = file.series.end() - 1;
    }
    it->values.push_back(v);
  }
  for (const std::string& name : aggregated)
    if (iterated.count(name) == 0) file.aggregates_only.push_back(name);
  return file;
}

BenchFile read_benchmark_json(const std::string& path, const std::string& metric) {
  return parse_benchmark_json(read_text_bounded(path), path, metric);
}

double smallest_p(int n1, int n2) {
  if (n1 < 1 || n2 < 1) return 1.0;
  // Two fully separated samples give the most extreme U; ask the test itself, so the bound is
  // the one the gate applies (exact below kMannWhitneyExactMaxTotal, normal above).
  std::vector<double> x(static_cast<std::size_t>(n1)), y(static_cast<std::size_t>(n2));
  for (int i = 0; i < n1; ++i) x[static_cast<std::size_t>(i)] = i;
  for (int i = 0; i < n2; ++i) y[static_cast<std::size_t>(i)] = n1 + i;
  return mann_whitney(x, y).p;
}

int repetitions_needed(double alpha) {
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("alpha: must be in (0, 1)");
  int m = 1;
  while (smallest_p(m, m) >= alpha && m < 1000) ++m;
  return m;
}

double gauge_median(const BenchFile& file, const std::string& gauge) {
  for (const BenchSeries& s : file.series)
    if (s.name == gauge) return percentile(s.values, 0.5);
  throw std::runtime_error("the gauge benchmark " + gauge + " is not in the file");
}

BenchFile normalized(BenchFile file, double gauge_ns, const std::string& metric) {
  const bool rate = metric_higher_is_better(metric);
  for (BenchSeries& s : file.series)
    for (double& v : s.values) v = rate ? v * gauge_ns : v / gauge_ns;
  return file;
}

bool metric_higher_is_better(const std::string& metric) {
  return ends_with(metric, "_per_s") || ends_with(metric, "per_second");
}

void BenchCompareOptions::validate() const {
  if (metric.empty()) throw std::invalid_argument("metric: must not be empty");
  if (!(max_slowdown_pct >= 0.0) || !std::isfinite(max_slowdown_pct))
    throw std::invalid_argument("max-slowdown: must be a finite percentage >= 0");
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("alpha: must be in (0, 1)");
}

const char* to_string(BenchVerdict verdict) {
  switch (verdict) {
    case BenchVerdict::Unchanged:
      return "unchanged";
    case BenchVerdict::Regression:
      return "regression";
    case BenchVerdict::Improvement:
      return "improvement";
    case BenchVerdict::OnlyInBase:
      return "only in base";
    case BenchVerdict::OnlyInNew:
      return "only in new";
  }
  return "?";
}

std::vector<BenchComparison> compare_benchmarks(const BenchFile& base, const BenchFile& fresh,
                                                const BenchCompareOptions& options) {
  options.validate();
  const bool higher_better = metric_higher_is_better(options.metric);
  std::vector<BenchComparison> rows;
  auto find = [](const BenchFile& f, const std::string& name) -> const BenchSeries* {
    for (const BenchSeries& s : f.series)
      if (s.name == name) return &s;
    return nullptr;
  };
  for (const BenchSeries& b : base.series) {
    BenchComparison c;
    c.name = b.name;
    c.base_count = static_cast<int>(b.values.size());
    c.base_median = percentile(b.values, 0.5);
    const BenchSeries* n = find(fresh, b.name);
    if (n == nullptr) {
      c.verdict = BenchVerdict::OnlyInBase;
      rows.push_back(c);
      continue;
    }
    c.new_count = static_cast<int>(n->values.size());
    c.new_median = percentile(n->values, 0.5);
    c.change_pct = (c.new_median / c.base_median - 1.0) * 100.0;
    c.slowdown_pct = higher_better ? (c.base_median / c.new_median - 1.0) * 100.0 : c.change_pct;
    // Exact counts: any difference is real, so the test is replaced by "differs at all".
    c.p = options.exact ? (c.new_median != c.base_median ? 0.0 : 1.0)
                        : mann_whitney(b.values, n->values).p;
    c.min_p = options.exact ? 0.0 : smallest_p(c.base_count, c.new_count);
    const bool significant = c.p < options.alpha;
    if (significant && c.slowdown_pct > options.max_slowdown_pct)
      c.verdict = BenchVerdict::Regression;
    else if (significant && -c.slowdown_pct > options.max_slowdown_pct)
      c.verdict = BenchVerdict::Improvement;
    rows.push_back(c);
  }
  for (const BenchSeries& n : fresh.series) {
    if (find(base, n.name) != nullptr) continue;
    BenchComparison c;
    c.name = n.name;
    c.new_count = static_cast<int>(n.values.size());
    c.new_median = percentile(n.values, 0.5);
    c.verdict = BenchVerdict::OnlyInNew;
    rows.push_back(c);
  }
  return rows;
}

std::string bench_comparison_markdown(const std::vector<BenchComparison>& rows,
                                      const BenchCompareOptions& options) {
  const bool is_time = options.metric == "cpu_time" || options.metric == "real_time";
  const std::string unit = !options.normalized_by.empty()
                               ? " [in units of " + options.normalized_by + "]"
                               : (is_time ? " [ns]" : "");
  std::ostringstream out;
  out << "Benchmark comparison: median " << options.metric << unit;
  if (options.exact)
    out << ", an exact count (no test; p = 0 when it changed); regression = more than "
        << format("%g", options.max_slowdown_pct) << " %";
  else
    out << ", two-sided Mann-Whitney U test; regression = slower by more than "
        << format("%g", options.max_slowdown_pct) << " % and p < " << format("%g", options.alpha);
  out << (metric_higher_is_better(options.metric) ? " (higher is better)" : " (lower is better)")
      << "\n\n";
  Table t;
  t.columns = {{"benchmark", Align::Left}, "reps base", "reps new", "median base", "median new",
               "change %", "p", {"verdict", Align::Left}};
  int regressions = 0, improvements = 0;
  for (const BenchComparison& c : rows) {
    const bool both = c.base_count > 0 && c.new_count > 0;
    t.rows.push_back({c.name, std::to_string(c.base_count), std::to_string(c.new_count),
                      c.base_count > 0 ? sig4(c.base_median) : "",
                      c.new_count > 0 ? sig4(c.new_median) : "",
                      both ? format("%+.2f", c.change_pct) : "", both ? format("%.2g", c.p) : "",
                      c.verdict == BenchVerdict::Regression ? std::string("**regression**")
                                                            : std::string(to_string(c.verdict))});
    regressions += c.verdict == BenchVerdict::Regression;
    improvements += c.verdict == BenchVerdict::Improvement;
  }
  out << render_markdown(t);
  out << "\n"
      << rows.size() << " benchmarks: " << regressions << " regression(s), " << improvements
      << " improvement(s)\n";
  return out.str();
}

std::vector<BenchComparison> underpowered(const std::vector<BenchComparison>& rows,
                                          const BenchCompareOptions& options) {
  std::vector<BenchComparison> out;
  if (options.exact) return out;
  for (const BenchComparison& c : rows)
    if (c.base_count > 0 && c.new_count > 0 && c.min_p >= options.alpha) out.push_back(c);
  return out;
}

bool any_regression(const std::vector<BenchComparison>& rows) {
  for (const BenchComparison& c : rows)
    if (c.verdict == BenchVerdict::Regression) return true;
  return false;
}

}  // namespace swarmform::reports
