// The campaign's own tables (campaign_outputs.hpp): the summary and the moving-formation /
// reorganisation table are written as .md, .csv and .tex; each CSV reads back to the values
// its Markdown shows (to the Markdown's printed digits).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../support/scratch_dir.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign_outputs.hpp"
#include "swarmform/reports/table.hpp"

using namespace swarmform;
using namespace swarmform::experiments;
using reports::RunRecord;

namespace {

using Row = std::map<std::string, std::string>;

// The body rows of a Markdown pipe table (no escaped '|' in these tables), as lists of cells.
std::vector<std::vector<std::string>> markdown_rows(const std::string& md) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(md);
  std::string line;
  int seen = 0;
  while (std::getline(in, line)) {
    if (line.rfind("| ", 0) != 0) continue;
    if (seen++ < 1) continue;  // the header (the rule line starts "|-")
    std::vector<std::string> cells;
    std::size_t at = 2;
    for (std::size_t bar; (bar = line.find(" | ", at)) != std::string::npos; at = bar + 3)
      cells.push_back(line.substr(at, bar - at));
    cells.push_back(line.substr(at, line.size() - 2 - at));  // before the closing " |"
    rows.push_back(cells);
  }
  return rows;
}

// RFC 4180: the rows of a CSV as header -> field.
std::vector<Row> csv_rows(const std::string& csv) {
  std::vector<std::vector<std::string>> lines(1);
  std::string field;
  bool quoted = false;
  for (std::size_t k = 0; k < csv.size(); ++k) {
    const char ch = csv[k];
    if (quoted) {
      if (ch == '"' && k + 1 < csv.size() && csv[k + 1] == '"') {
        field += '"';
        ++k;
      } else if (ch == '"') {
        quoted = false;
      } else {
        field += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      lines.back().push_back(field);
      field.clear();
    } else if (ch == '\n') {
      lines.back().push_back(field);
      field.clear();
      lines.emplace_back();
    } else {
      field += ch;
    }
  }
  if (lines.back().empty()) lines.pop_back();
  std::vector<Row> rows;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    EXPECT_EQ(lines[r].size(), lines[0].size()) << "CSV line " << r;
    Row row;
    for (std::size_t j = 0; j < lines[0].size() && j < lines[r].size(); ++j)
      row[lines[0][j]] = lines[r][j];
    rows.push_back(row);
  }
  return rows;
}

// The leading number of a Markdown cell ("7.97 [7.10, 8.80]", "7.97 (n < 5)", "1/3 = ..."),
// NaN for "-"; `digits` gets its decimals.
double leading(const std::string& cell, int* digits = nullptr) {
  if (cell == "-") return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  EXPECT_NE(end, cell.c_str()) << cell;
  if (digits) {
    const std::string num(cell.c_str(), static_cast<std::size_t>(end - cell.c_str()));
    const std::size_t dot = num.find('.');
    *digits = dot == std::string::npos ? 0 : static_cast<int>(num.size() - dot - 1);
  }
  return v;
}

// The CSV field `csv` (4 decimals, empty = undefined) is the number the Markdown `md` shows.
void expect_same_number(const std::string& md, const std::string& csv, const std::string& what) {
  if (md == "-") {
    EXPECT_TRUE(csv.empty() || csv == "-") << what << ": md '-' vs csv '" << csv << "'";
    return;
  }
  ASSERT_FALSE(csv.empty()) << what << ": md '" << md << "' but an empty CSV field";
  int digits = 0;
  const double m = leading(md, &digits);
  const double c = std::strtod(csv.c_str(), nullptr);
  EXPECT_LE(std::fabs(m - c), 0.5 * std::pow(10.0, -digits) + 5e-5 + 1e-12)
      << what << ": md '" << md << "' vs csv '" << csv << "'";
}

// "v [lo, hi]": the interval's two numbers; false without one.
bool interval_of(const std::string& cell, double& lo, double& hi) {
  const std::size_t open = cell.find('[');
  if (open == std::string::npos) return false;
  lo = std::strtod(cell.c_str() + open + 1, nullptr);
  hi = std::strtod(cell.c_str() + cell.find(", ", open) + 2, nullptr);
  return true;
}

RunRecord record(const std::string& scenario, const std::string& policy, long run, double t,
                 double optimal) {
  RunRecord r;
  r.scenario = scenario;
  r.policy = policy;
  r.run = run;
  r.n = 20;
  r.columns = 4;
  r.converged = std::isfinite(t);
  r.convergence_time_s = t;
  r.optimal_time_s = optimal;
  r.ratio = std::isfinite(t) && std::isfinite(optimal) ? t / optimal : reports::kUndefined;
  return r;
}

}  // namespace

TEST(CampaignOutputs, SummaryCsvReadsBackAsItsMarkdown) {
  // Two scenarios: 7 runs per policy (intervals shown), and 3 (n < 5: no interval), one of
  // them unconverged (an empty time field, a text description with a comma).
  Scenario a = load_builtin("level-1");
  Scenario b = load_builtin("level-4");
  b.description = "few runs, one unconverged";
  std::vector<RunRecord> records;
  for (long k = 0; k < 7; ++k) {
    const double opt = 8.0 + 0.37 * static_cast<double>(k);
    records.push_back(record(a.name, "optimal", k, opt, opt));
    records.push_back(
        record(a.name, "local", k, 12.0 + 1.13 * static_cast<double>(k * k % 5), opt));
  }
  for (long k = 0; k < 3; ++k) {
    const double opt = 12.0 + static_cast<double>(k);
    records.push_back(record(b.name, "optimal", k, opt, opt));
    records.push_back(record(b.name, "local", k, k == 1 ? reports::kUndefined : 17.25 + k, opt));
  }
  const std::vector<Scenario> scenarios{a, b};
  const reports::Table t = summary_table(scenarios, records);
  const auto md = markdown_rows(reports::render_markdown(t));
  const auto csv = csv_rows(reports::render_csv(t));
  ASSERT_EQ(md.size(), 4u);
  ASSERT_EQ(csv.size(), md.size());
  bool saw_interval = false;
  for (std::size_t r = 0; r < md.size(); ++r) {
    const std::vector<std::string>& m = md[r];
    const Row& c = csv[r];
    ASSERT_EQ(m.size(), 15u);
    EXPECT_EQ(m[0], c.at("scenario"));
    EXPECT_EQ(m[1], c.at("policy"));
    EXPECT_EQ(m[2], c.at("runs"));
    EXPECT_EQ(m[14], c.at("description"));
    // "c/r = P % [lo, hi] %": the count and the Wilson bounds (as percentages, 0 decimals).
    EXPECT_EQ(m[3].substr(0, m[3].find('/')), c.at("converged"));
    double lo = 0, hi = 0;
    ASSERT_TRUE(interval_of(m[3], lo, hi));
    EXPECT_NEAR(lo, 100.0 * std::stod(c.at("converged_ci_low")), 0.5 + 5e-3);
    EXPECT_NEAR(hi, 100.0 * std::stod(c.at("converged_ci_high")), 0.5 + 5e-3);
    const char* stats[] = {"median", "p10", "p25", "p75", "p90"};
    for (int s = 0; s < 5; ++s) {
      const std::string key = std::string("time_") + stats[s];
      const std::string& cell = m[static_cast<std::size_t>(4 + s)];
      expect_same_number(cell, c.at(key + "_s"), key);
      if (interval_of(cell, lo, hi)) {
        saw_interval = true;
        EXPECT_NEAR(lo, std::stod(c.at(key + "_ci_low_s")), 0.005 + 5e-5) << key;
        EXPECT_NEAR(hi, std::stod(c.at(key + "_ci_high_s")), 0.005 + 5e-5) << key;
      } else {
        EXPECT_EQ(c.at(key + "_ci_low_s"), "") << key;  // "(n < 5)" or "-": none shown
        EXPECT_EQ(c.at(key + "_ci_high_s"), "") << key;
      }
    }
    // "avg (± sd)".
    expect_same_number(m[9], c.at("time_avg_s"), "avg");
    if (m[9].find("n < 2") == std::string::npos && m[9] != "-")
      expect_same_number(m[9].substr(m[9].find("± ") + 3), c.at("time_sd_s"), "sd");
    // "over N converged of R".
    EXPECT_EQ(m[10].substr(5, m[10].find(' ', 5) - 5), c.at("times_over"));
    expect_same_number(m[11], c.at("optimal_median_s"), "optimal median");
    expect_same_number(m[12], c.at("ratio_median"), "ratio median");
    if (m[13] != "-") {
      EXPECT_EQ(m[13].substr(5, m[13].find(' ', 5) - 5), c.at("ratio_over"));
    }
  }
  EXPECT_TRUE(saw_interval);
  EXPECT_EQ(csv[3].at("times_over"), "2");  // level-4 local: 2 of 3 converged
  // The LaTeX shows the same cells.
  const std::string tex = reports::render_latex(t);
  EXPECT_NE(tex.find("\\begin{tabular}"), std::string::npos);
  EXPECT_NE(tex.find(md[0][4].substr(0, md[0][4].find(' '))), std::string::npos);
}

TEST(CampaignOutputs, FormationChangeCsvReadsBackAsItsMarkdown) {
  const Scenario m = load_builtin("moving-formation");
  const Scenario g = load_builtin("reorganise");
  ASSERT_TRUE(m.simulation.motion.any());
  ASSERT_TRUE(g.simulation.reorganise.any());
  std::vector<RunRecord> records;
  for (long k = 0; k < 4; ++k)
    for (const char* policy : {"optimal", "local"}) {
      RunRecord r = record(m.name, policy, k, 40.0 + k, 35.0 + k);
      reports::FormationChange c;
      c.kind = "motion";
      c.time_s = 10.0;
      c.end_s = 30.0;
      c.reconvergence_s = 0.37 + 0.11 * static_cast<double>(k);
      c.optimal_reconvergence_s = 0.21 * static_cast<double>(k);
      c.settle_s = k == 3 ? reports::kUndefined : 1.234 + static_cast<double>(k);
      c.settled_mean_m = 0.0771 + 0.001 * static_cast<double>(k);
      c.settled_max_m = 0.1583;
      c.moving_max_m = 0.2019 + 0.01 * static_cast<double>(k);
      c.lost = k == 3;
      r.change = c;
      records.push_back(r);
      RunRecord q = record(g.name, policy, k, 50.0, 45.0);
      reports::FormationChange d;
      d.kind = "reorganise";
      d.time_s = d.end_s = 12.0;
      d.reconvergence_s = 3.456 + static_cast<double>(k);
      q.change = d;
      records.push_back(q);
    }
  const std::vector<Scenario> scenarios{m, g};
  const reports::Table t = formation_change_table(scenarios, records);
  const auto md = markdown_rows(formation_change_markdown(scenarios, records));
  const std::string csv_text = reports::render_csv(t);
  const auto csv = csv_rows(csv_text);
  ASSERT_EQ(md.size(), 4u);
  ASSERT_EQ(csv.size(), md.size());
  // The header: every column under its key (experiments/REFERENCE.md), in the table's order.
  ASSERT_EQ(csv_text.substr(0, csv_text.find('\n')),
            "scenario,change,policy,runs,changed,settled,lost,settle_median_s,"
            "settled_mean_error_m,settled_max_error_m,moving_max_error_m,reconvergence_median_s,"
            "optimal_reconvergence_median_s");
  std::vector<std::string> keys;
  for (const reports::Column& c : t.columns) keys.push_back(c.key);
  for (std::size_t r = 0; r < md.size(); ++r) {
    ASSERT_EQ(md[r].size(), 13u);
    ASSERT_EQ(csv[r].size(), 13u);
    for (std::size_t j = 0; j < 7; ++j) EXPECT_EQ(md[r][j], csv[r].at(keys[j])) << keys[j];
    for (std::size_t j = 7; j < 13; ++j) expect_same_number(md[r][j], csv[r].at(keys[j]), keys[j]);
  }
  // Spot values: the motion rows' settling median over the 3 settled runs (1.234, 2.234,
  // 3.234) and the reorganisation's "-" (no settling) kept as a text.
  EXPECT_EQ(csv[0].at("settle_median_s"), "2.2340");
  EXPECT_EQ(csv[0].at("lost"), "1");
  EXPECT_EQ(csv[2].at("settled"), "-");
  EXPECT_EQ(csv[2].at("change"), "reorganise");
  EXPECT_NE(reports::render_latex(t).find("reorganise"), std::string::npos);
}

TEST(CampaignOutputs, WritesSummaryAndFormationChangeInThreeFormats) {
  const std::filesystem::path dir = swarmform::testing::scratch_dir("campaign-outputs");
  std::filesystem::create_directories(dir);
  const Scenario m = load_builtin("moving-formation");
  RunRecord r = record(m.name, "local", 0, 40.0, 35.0);
  reports::FormationChange c;
  c.kind = "motion";
  c.time_s = 10.0;
  c.end_s = 30.0;
  r.change = c;
  ReportOptions opt;
  opt.out = dir;
  opt.figures = false;
  write_reports(std::vector<Scenario>{m}, std::vector<RunRecord>{r}, opt);
  for (const char* f : {"summary.md", "summary.csv", "summary.tex", "formation-change.md",
                        "formation-change.csv", "formation-change.tex"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  // Without [motion] / [reorganise]: the summary in three formats, no formation-change file.
  const std::filesystem::path plain = swarmform::testing::scratch_dir("campaign-outputs-plain");
  std::filesystem::create_directories(plain);
  opt.out = plain;
  const Scenario level = load_builtin("level-1");
  write_reports(std::vector<Scenario>{level},
                std::vector<RunRecord>{record(level.name, "local", 0, 13.0, 8.0)}, opt);
  EXPECT_TRUE(std::filesystem::exists(plain / "summary.csv"));
  EXPECT_TRUE(std::filesystem::exists(plain / "summary.tex"));
  EXPECT_FALSE(std::filesystem::exists(plain / "formation-change.md"));
  EXPECT_FALSE(std::filesystem::exists(plain / "formation-change.csv"));
}
