// Tables 3.1 and 3.2: aggregation and Markdown / CSV / LaTeX formatting (see tables.hpp).
#include "swarmform/reports/tables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace swarmform::reports {

std::string fixed(double x, int decimals, const std::string& missing) {
  if (!std::isfinite(x)) return missing;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  std::string s = buf;
  if (s == "-0" || s.rfind("-0.", 0) == 0) {  // never print a negative zero
    if (s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  }
  return s;
}

LevelRow summarise_level(const std::string& scenario, const std::string& description,
                         const ThesisLevel& thesis, std::span<const RunRecord> records) {
  LevelRow row;
  row.scenario = scenario;
  row.description = description;
  row.thesis = thesis;
  std::vector<double> times;
  for (const RunRecord& r : records) {
    if (r.scenario != scenario) continue;
    if (r.policy == "optimal") {
      if (r.converged) row.optimal_s = r.convergence_time_s;
      continue;
    }
    ++row.runs;
    if (r.converged) {
      ++row.converged;
      times.push_back(r.convergence_time_s);
    }
    if (!std::isfinite(row.optimal_s) && std::isfinite(r.optimal_time_s))
      row.optimal_s = r.optimal_time_s;
  }
  std::sort(times.begin(), times.end());  // order-independent sums
  row.avg_s = mean(times);
  row.sd_s = sample_sd(times);
  row.ratio = row.avg_s / row.optimal_s;
  return row;
}

SeriesBlock summarise_series(const std::string& scenario, int columns,
                             const std::vector<BinSpec>& bins, std::span<const RunRecord> records) {
  SeriesBlock block;
  block.scenario = scenario;
  block.columns = columns;
  for (const BinSpec& bin : bins) {
    BinRow row;
    row.spec = bin;
    std::vector<double> ratios;
    for (const RunRecord& r : records) {
      if (r.scenario != scenario || r.policy != "local") continue;
      if (r.n < bin.min_robots || r.n > bin.max_robots) continue;
      if (std::isfinite(r.ratio))
        ratios.push_back(r.ratio);
      else
        ++row.failed;
    }
    row.ours = summarise(std::move(ratios));
    block.rows.push_back(std::move(row));
  }
  return block;
}

namespace {

std::string avg_sd(double avg, double sd) {
  if (!std::isfinite(avg)) return "-";
  return fixed(avg, 2) + " (± " + fixed(sd, 2) + ")";
}

std::string latex_avg_sd(double avg, double sd) {
  if (!std::isfinite(avg)) return "--";
  return fixed(avg, 2) + " ($\\pm$ " + fixed(sd, 2) + ")";
}

std::string count_text(int tests) { return tests < 0 ? "-" : std::to_string(tests); }

std::string latex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&' || c == '%' || c == '_' || c == '#' || c == '$') out += '\\';
    out += c;
  }
  return out;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string table31_markdown(std::span<const LevelRow> rows) {
  std::ostringstream s;
  s << "Table 3.1: Results of the test levels (ours beside the thesis's). n_c = 10, d = 1.4 m.\n\n";
  s << "| Level | Optimal [s] | thesis | Avg (SD) [s] | thesis | Ratio | thesis | Converged | "
       "Description |\n";
  s << "|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const LevelRow& r : rows) {
    s << "| " << r.scenario << " | " << fixed(r.optimal_s, 2) << " | "
      << fixed(r.thesis.optimal_s, 2) << " | " << avg_sd(r.avg_s, r.sd_s) << " | "
      << avg_sd(r.thesis.avg_s, r.thesis.sd_s) << " | " << fixed(r.ratio, 2) << " | "
      << fixed(r.thesis.ratio, 2) << " | " << r.converged << "/" << r.runs << " | " << r.description
      << " |\n";
  }
  return s.str();
}

std::string table31_csv(std::span<const LevelRow> rows) {
  std::ostringstream s;
  s << "level,description,optimal_s,thesis_optimal_s,avg_s,sd_s,thesis_avg_s,thesis_sd_s,ratio,"
       "thesis_ratio,converged,runs\n";
  for (const LevelRow& r : rows) {
    s << csv_field(r.scenario) << ',' << csv_field(r.description) << ','
      << fixed(r.optimal_s, 4, "") << ',' << fixed(r.thesis.optimal_s, 2, "") << ','
      << fixed(r.avg_s, 4, "") << ',' << fixed(r.sd_s, 4, "") << ',' << fixed(r.thesis.avg_s, 2, "")
      << ',' << fixed(r.thesis.sd_s, 2, "") << ',' << fixed(r.ratio, 4, "") << ','
      << fixed(r.thesis.ratio, 2, "") << ',' << r.converged << ',' << r.runs << '\n';
  }
  return s.str();
}

std::string table31_latex(std::span<const LevelRow> rows) {
  std::ostringstream s;
  s << "\\begin{table}[ht]\n\\centering\n"
       "\\caption{Results of the test levels, ours beside the thesis's. $n_c = 10$, $d = 140$ "
       "cm.}\n"
       "\\label{tab:test-levels}\n"
       "\\begin{tabular}{lrrrrrrrl}\n\\toprule\n"
       " & \\multicolumn{2}{c}{Optimal [s]} & \\multicolumn{2}{c}{Avg (SD) [s]} & "
       "\\multicolumn{2}{c}{Ratio} & & \\\\\n"
       "Level & ours & thesis & ours & thesis & ours & thesis & Conv. & Description \\\\\n"
       "\\midrule\n";
  for (const LevelRow& r : rows) {
    s << latex_escape(r.scenario) << " & " << fixed(r.optimal_s, 2, "--") << " & "
      << fixed(r.thesis.optimal_s, 2, "--") << " & " << latex_avg_sd(r.avg_s, r.sd_s) << " & "
      << latex_avg_sd(r.thesis.avg_s, r.thesis.sd_s) << " & " << fixed(r.ratio, 2, "--") << " & "
      << fixed(r.thesis.ratio, 2, "--") << " & " << r.converged << "/" << r.runs << " & "
      << latex_escape(r.description) << " \\\\\n";
  }
  s << "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
  return s.str();
}

std::string table32_markdown(std::span<const SeriesBlock> blocks) {
  std::ostringstream s;
  s << "Table 3.2: Random testing, ratio local / optimal (ours beside the thesis's). d = 1.4 m. "
       "Percentiles: Hyndman-Fan type 7 (linear interpolation).\n\n";
  s << "| n_c | No. robots | # tests | thesis | p10 | thesis | p25 | thesis | Median | thesis | "
       "p75 | thesis | p90 | thesis | Avg | thesis | Failed |\n";
  s << "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const SeriesBlock& b : blocks) {
    for (const BinRow& r : b.rows) {
      const Summary& o = r.ours;
      const ThesisBin& t = r.spec.thesis;
      s << "| " << b.columns << " | " << r.spec.label << " | " << o.count << " | "
        << count_text(t.tests) << " | " << fixed(o.p10, 2) << " | " << fixed(t.p10, 2) << " | "
        << fixed(o.p25, 2) << " | " << fixed(t.p25, 2) << " | " << fixed(o.median, 2) << " | "
        << fixed(t.median, 2) << " | " << fixed(o.p75, 2) << " | " << fixed(t.p75, 2) << " | "
        << fixed(o.p90, 2) << " | " << fixed(t.p90, 2) << " | " << fixed(o.mean, 2) << " | "
        << fixed(t.avg, 2) << " | " << r.failed << " |\n";
    }
  }
  return s.str();
}

std::string table32_csv(std::span<const SeriesBlock> blocks) {
  std::ostringstream s;
  s << "series,columns,bin,min_robots,max_robots,tests,thesis_tests,p10,thesis_p10,p25,thesis_p25,"
       "median,thesis_median,p75,thesis_p75,p90,thesis_p90,avg,thesis_avg,failed\n";
  for (const SeriesBlock& b : blocks) {
    for (const BinRow& r : b.rows) {
      const Summary& o = r.ours;
      const ThesisBin& t = r.spec.thesis;
      s << csv_field(b.scenario) << ',' << b.columns << ',' << csv_field(r.spec.label) << ','
        << r.spec.min_robots << ',' << r.spec.max_robots << ',' << o.count << ','
        << (t.tests < 0 ? std::string() : std::to_string(t.tests)) << ',' << fixed(o.p10, 4, "")
        << ',' << fixed(t.p10, 2, "") << ',' << fixed(o.p25, 4, "") << ',' << fixed(t.p25, 2, "")
        << ',' << fixed(o.median, 4, "") << ',' << fixed(t.median, 2, "") << ','
        << fixed(o.p75, 4, "") << ',' << fixed(t.p75, 2, "") << ',' << fixed(o.p90, 4, "") << ','
        << fixed(t.p90, 2, "") << ',' << fixed(o.mean, 4, "") << ',' << fixed(t.avg, 2, "") << ','
        << r.failed << '\n';
    }
  }
  return s.str();
}

std::string table32_latex(std::span<const SeriesBlock> blocks) {
  std::ostringstream s;
  s << "\\begin{table}[ht]\n\\centering\n"
       "\\caption{Random testing: ratio local / optimal, ours (thesis in parentheses). "
       "$d = 140$ cm. Percentiles: Hyndman--Fan type 7.}\n"
       "\\label{tab:random}\n"
       "\\begin{tabular}{rlrrrrrrr}\n\\toprule\n"
       "$n_c$ & No. robots & \\# tests & $10p^{th}$ & $25p^{th}$ & Median & $75p^{th}$ & "
       "$90p^{th}$ & Avg \\\\\n\\midrule\n";
  bool first = true;
  for (const SeriesBlock& b : blocks) {
    if (!first) s << "\\midrule\n";
    first = false;
    for (const BinRow& r : b.rows) {
      const Summary& o = r.ours;
      const ThesisBin& t = r.spec.thesis;
      auto cell = [](double ours, double thesis) {
        return fixed(ours, 2, "--") + " (" + fixed(thesis, 2, "--") + ")";
      };
      s << b.columns << " & " << latex_escape(r.spec.label) << " & " << o.count << " ("
        << (t.tests < 0 ? std::string("--") : std::to_string(t.tests)) << ") & "
        << cell(o.p10, t.p10) << " & " << cell(o.p25, t.p25) << " & " << cell(o.median, t.median)
        << " & " << cell(o.p75, t.p75) << " & " << cell(o.p90, t.p90) << " & "
        << cell(o.mean, t.avg) << " \\\\\n";
    }
  }
  s << "\\bottomrule\n\\end{tabular}\n\\end{table}\n";
  return s.str();
}

}  // namespace swarmform::reports
