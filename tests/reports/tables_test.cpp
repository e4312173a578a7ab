// Table 3.1 / 3.2 aggregation and formatting (Markdown, CSV, LaTeX).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "swarmform/reports/tables.hpp"

using namespace swarmform::reports;

namespace {
RunRecord rec(const std::string& sc, const std::string& policy, long run, int n, double t,
              double opt) {
  RunRecord r;
  r.scenario = sc;
  r.policy = policy;
  r.run = run;
  r.n = n;
  r.columns = 10;
  r.converged = std::isfinite(t);
  r.label = r.converged ? "converged" : "timeout";
  r.convergence_time_s = t;
  r.optimal_time_s = opt;
  r.ratio = std::isfinite(t) && std::isfinite(opt) ? t / opt : kUndefined;
  return r;
}
}  // namespace

TEST(Table31, AggregatesOneLevel) {
  std::vector<RunRecord> rs{
      rec("l1", "optimal", 0, 41, 8.0, 8.0), rec("l1", "local", 0, 41, 12.0, 8.0),
      rec("l1", "local", 1, 41, 14.4, 8.0), rec("l1", "local", 2, 41, kUndefined, 8.0),
      rec("other", "local", 0, 41, 99.0, 1.0)};
  const LevelRow row = summarise_level("l1", "41 robots", ThesisLevel{8.08, 12.71, 1.16, 1.57}, rs);
  EXPECT_EQ(row.runs, 3);
  EXPECT_EQ(row.converged, 2);
  EXPECT_DOUBLE_EQ(row.optimal_s, 8.0);
  EXPECT_NEAR(row.avg_s, 13.2, 1e-12);
  EXPECT_NEAR(row.sd_s, std::sqrt(2 * 1.2 * 1.2), 1e-12);
  EXPECT_NEAR(row.ratio, 13.2 / 8.0, 1e-12);

  const std::vector<LevelRow> rows{row};
  const std::string md = table31_markdown(rows);
  EXPECT_NE(
      md.find(
          "| l1 | 8.00 | 8.08 | 13.20 (± 1.70) | 12.71 (± 1.16) | 1.65 | 1.57 | 2/3 | 41 robots |"),
      std::string::npos)
      << md;
  const std::string csv = table31_csv(rows);
  EXPECT_EQ(
      csv.substr(0, csv.find('\n')),
      "level,description,optimal_s,thesis_optimal_s,avg_s,sd_s,thesis_avg_s,thesis_sd_s,ratio,"
      "thesis_ratio,converged,runs");
  EXPECT_NE(csv.find("l1,41 robots,8.0000,8.08,13.2000,1.6971,12.71,1.16,1.6500,1.57,2,3"),
            std::string::npos)
      << csv;
  const std::string tex = table31_latex(rows);
  EXPECT_NE(tex.find("\\begin{tabular}"), std::string::npos);
  EXPECT_NE(tex.find("13.20 ($\\pm$ 1.70)"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\bottomrule"), std::string::npos);
}

TEST(Table32, CumulativeBinsAndFailures) {
  std::vector<RunRecord> rs;
  for (int k = 0; k < 5; ++k)
    rs.push_back(rec("s", "local", k, 10 + 10 * k, 10.0 + k, 10.0));  // n = 10..50
  rs.push_back(rec("s", "local", 5, 20, kUndefined, 10.0));           // failed
  std::vector<BinSpec> bins{{"up to 30", 10, 30, {66, 1.07, 1.14, 1.29, 1.51, 1.73, 1.35}},
                            {"up to 50", 10, 50, {}},
                            {"31 to 50", 31, 50, {}}};
  const SeriesBlock b = summarise_series("s", 10, bins, rs);
  ASSERT_EQ(b.rows.size(), 3u);
  EXPECT_EQ(b.rows[0].ours.count, 3);
  EXPECT_EQ(b.rows[0].failed, 1);
  EXPECT_DOUBLE_EQ(b.rows[0].ours.median, 1.1);
  EXPECT_EQ(b.rows[1].ours.count, 5);
  EXPECT_NEAR(b.rows[1].ours.p90, 1.36, 1e-12);  // ratios 1.0..1.4, h = 3.6
  EXPECT_EQ(b.rows[2].ours.count, 2);
  const std::vector<SeriesBlock> blocks{b};
  const std::string md = table32_markdown(blocks);
  EXPECT_NE(md.find("| 10 | up to 30 | 3 | 66 | 1.02 | 1.07 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Hyndman-Fan type 7"), std::string::npos);
  EXPECT_NE(md.find("| 10 | 31 to 50 | 2 | - | "), std::string::npos) << md;
  const std::string csv = table32_csv(blocks);
  EXPECT_NE(csv.find("s,10,up to 30,10,30,3,66,1.0200,1.07,"), std::string::npos) << csv;
  const std::string tex = table32_latex(blocks);
  EXPECT_NE(tex.find("1.10 (1.29)"), std::string::npos) << tex;
}

TEST(Tables, FixedFormatting) {
  EXPECT_EQ(fixed(1.005, 2), "1.00");  // binary 1.005 is below 1.005
  EXPECT_EQ(fixed(2.5, 0), "2");
  EXPECT_EQ(fixed(kUndefined, 2), "-");
  EXPECT_EQ(fixed(-0.0001, 2), "0.00");
}

TEST(RunRecord, SameResultIgnoresWallTime) {
  RunRecord a = rec("s", "local", 0, 10, 5.0, kUndefined), b = a;
  b.wall_time_s = 123.0;
  b.solve_time_s = 0.5;
  EXPECT_TRUE(same_result(a, b));  // NaN optimal time equals NaN bitwise
  b.longest_path_m = 1.0;
  EXPECT_FALSE(same_result(a, b));
  b.longest_path_m = a.longest_path_m;
  b.convergence_time_s = std::nextafter(5.0, 6.0);
  EXPECT_FALSE(same_result(a, b));
}
