// Studies (experiments/study.hpp): typed overrides, the expansion of a study into scenarios
// (names, policies, pairing, run seeds, runs chosen by --runs and --quick), the table renderers,
// and probes: they fill RunRecord::probes, round-trip through runs.jsonl and leave every other
// field of the record as it is without them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/experiments/study.hpp"

using namespace swarmform;
using namespace swarmform::experiments;
namespace fs = std::filesystem;

namespace {

TEST(StudyOverride, ParsesNumbersBooleansAndText) {
  const Override a = parse_override("faults.stop_fraction=0.25");
  EXPECT_EQ(a.key, "faults.stop_fraction");
  ASSERT_TRUE(std::holds_alternative<double>(a.value));
  EXPECT_EQ(std::get<double>(a.value), 0.25);
  const Override b = parse_override("faults.remove_at_convergence=true");
  ASSERT_TRUE(std::holds_alternative<bool>(b.value));
  EXPECT_TRUE(std::get<bool>(b.value));
  const Override c = parse_override("policy.pairing=none");
  ASSERT_TRUE(std::holds_alternative<std::string>(c.value));
  EXPECT_EQ(std::get<std::string>(c.value), "none");
  EXPECT_THROW(parse_override("no-equals"), StudyError);
  EXPECT_THROW(parse_override("=1"), StudyError);
  EXPECT_THROW(parse_override("key="), StudyError);
}

TEST(StudyOverride, AppliesTogetherAndValidatesOnce) {
  const Scenario base = load_builtin("random-nc4");
  // remove_fraction alone would be incomplete: the pair is validated as one.
  const std::vector<Override> set = {parse_override("faults.remove_fraction=0.25"),
                                     parse_override("faults.remove_at_convergence=true"),
                                     parse_override("n=12")};
  const Scenario sc = parse_scenario(with_overrides(base.text, base.source, set), "test");
  EXPECT_EQ(sc.simulation.faults.remove_fraction, 0.25);
  EXPECT_TRUE(sc.simulation.faults.remove_at_convergence);
  EXPECT_TRUE(sc.robots.strata.empty());  // n is robots.count and drops the strata
  EXPECT_EQ(sc.robot_count(0, 1), 12);
  const std::vector<Override> bad = {parse_override("faults.no_such_key=1")};
  EXPECT_THROW(with_overrides(base.text, base.source, bad), ScenarioError);
  const std::vector<Override> fractional = {parse_override("formation.columns=2.5")};
  EXPECT_THROW(with_overrides(base.text, base.source, fractional), ScenarioError);
}

TEST(StudyExpansion, FaultsVariantsPoliciesSeedsAndRuns) {
  StudyOptions o;
  o.runs = 4;
  const StudyPlan plan = expand_study(find_study("faults"), o);
  const Scenario base = load_builtin("random-nc4");
  ASSERT_EQ(plan.variants.size(), 25u);
  // 13 variants change the robots (both policies), 12 only what the robots see (local only).
  EXPECT_EQ(plan.scenarios.size(), 38u);
  std::set<std::string> names;
  for (const Scenario& sc : plan.scenarios) {
    EXPECT_TRUE(names.insert(sc.name).second) << sc.name;
    EXPECT_EQ(sc.pairing, Pairing::None) << sc.name;
    EXPECT_EQ(sc.simulation.time_limit_s, 300.0) << sc.name;
    // --runs 4 over 191 runs: k x 191 / 4.
    EXPECT_EQ(sc.run_subset, (std::vector<long>{0, 47, 95, 143})) << sc.name;
    // The base's run seeds and robot counts, run by run.
    for (const long r : sc.run_subset) {
      EXPECT_EQ(run_seed(sc, r, 7), run_seed(base, r, 7)) << sc.name;
      EXPECT_EQ(sc.robot_count(r, run_seed(sc, r, 7)), base.robot_count(r, run_seed(base, r, 7)));
    }
    EXPECT_FALSE(sc.in_reproduce);
    EXPECT_EQ(sc.report.table, ReportTable::None) << sc.name;  // no thesis table of a variant
  }
  // The variant "stop at 10 s, 0.1": its overrides, under both policies.
  std::size_t v = plan.variants.size();
  for (std::size_t k = 0; k < plan.variants.size(); ++k)
    if (plan.variants[k].label == "stop at 10 s, 0.1") v = k;
  ASSERT_LT(v, plan.variants.size());
  const Scenario* local = plan.scenario(v, StudyPolicy::Local);
  const Scenario* optimal = plan.scenario(v, StudyPolicy::Optimal);
  ASSERT_TRUE(local && optimal);
  EXPECT_EQ(local->name, "faults-stop-at-10-s-0-1-local");
  EXPECT_EQ(local->policy, PolicyKind::Local);
  EXPECT_EQ(optimal->policy, PolicyKind::Optimal);
  EXPECT_EQ(local->simulation.faults.stop_fraction, 0.1);
  EXPECT_EQ(local->simulation.faults.stop_at_s, 10.0);
  EXPECT_EQ(optimal->simulation.faults.stop_fraction, 0.1);
  // A dropout variant runs the local method only.
  for (std::size_t k = 0; k < plan.variants.size(); ++k) {
    if (plan.variants[k].label.rfind("sensing dropout", 0) == 0) {
      EXPECT_EQ(plan.scenario(k, StudyPolicy::Optimal), nullptr);
    }
  }
}

TEST(StudyExpansion, QuickAndFirstRuns) {
  StudyOptions quick;
  quick.quick = true;
  for (const Scenario& sc : expand_study(find_study("faults"), quick).scenarios)
    EXPECT_EQ(sc.run_subset, (std::vector<long>{0, 1})) << sc.name;  // faults: 2 quick runs
  // motion: runs 0..R-1, the count raised when R is beyond the base's 20.
  StudyOptions more;
  more.runs = 25;
  const StudyPlan motion = expand_study(find_study("motion"), more);
  ASSERT_EQ(motion.scenarios.size(), 2u);
  for (const Scenario& sc : motion.scenarios) {
    EXPECT_EQ(sc.runs, 25);
    ASSERT_EQ(sc.run_subset.size(), 25u);
    EXPECT_EQ(sc.run_subset.back(), 24);
  }
  // A stratified base cannot take more runs than its strata hold under RunChoice::First.
  Study first = find_study("faults");
  first.run_choice = RunChoice::First;
  StudyOptions many;
  many.runs = 500;
  EXPECT_THROW(expand_study(first, many), StudyError);
  StudyOptions negative;
  negative.runs = -1;
  EXPECT_THROW(expand_study(find_study("motion"), negative), StudyError);
  EXPECT_THROW(find_study("nope"), StudyError);
}

TEST(StudyTable, RendersMarkdownCsvLatex) {
  // A study's table is a reports::Table: its first column names the row (left), the others
  // hold numbers (right, the default); study.tex is the plain frame (write_study_table).
  StudyTable t;
  t.caption = "Caption `x`";
  t.columns = {{"a", swarmform::reports::Align::Left}, "b_c"};
  t.rows = {{"1, 2", "say \"hi\""}, {"3", "50%"}};
  t.notes = {"note"};
  t.latex_frame = swarmform::reports::LatexFrame::Plain;
  EXPECT_EQ(swarmform::reports::render_markdown(t),
            "Caption `x`\n\n| a | b_c |\n|---|---:|\n| 1, 2 | say \"hi\" |\n| 3 | 50% |\n\nnote\n");
  EXPECT_EQ(swarmform::reports::render_csv(t), "a,b_c\n\"1, 2\",\"say \"\"hi\"\"\"\n3,50%\n");
  EXPECT_EQ(swarmform::reports::render_latex(t),
            "\\begin{table}[ht]\n\\centering\n\\small\n\\begin{tabular}{lr}\n\\hline\n"
            "a & b\\_c \\\\\n\\hline\n1, 2 & say \"hi\" \\\\\n3 & 50\\% \\\\\n\\hline\n"
            "\\end{tabular}\n\\caption{Caption \\texttt{x}}\n\\end{table}\n");
}

/// Counts the steps it saw and writes them with a fixed second key.
class CountingProbe final : public RunProbe {
 public:
  bool wants_steps() const override { return true; }
  void step(const Simulation&) override { ++steps_; }
  void finish(const Simulation&, const SimulationResult& res, ProbeValues& out) override {
    out.emplace_back("seen_steps", static_cast<double>(steps_));
    out.emplace_back("steps_plus_one", static_cast<double>(res.steps + 1));
    out.emplace_back("undefined", reports::kUndefined);
  }

 private:
  long steps_ = 0;
};

TEST(StudyProbes, FillRecordsAndChangeNothingElse) {
  const fs::path dir = fs::temp_directory_path() / "swarmform_study_probes";
  fs::remove_all(dir);
  Scenario sc = load_builtin("level-1");
  sc.run_subset = {0, 2};
  CampaignOptions plain;
  plain.out = dir / "plain";
  plain.quiet = true;
  plain.jobs = 2;
  CampaignOptions probed = plain;
  probed.out = dir / "probed";
  probed.probes.push_back({"count",
                           {"seen_steps", "steps_plus_one", "undefined"},
                           [](const ProbeRun&) -> std::unique_ptr<RunProbe> {
                             return std::make_unique<CountingProbe>();
                           }});
  const CampaignResult a = run_campaign(std::span<const Scenario>(&sc, 1), plain);
  const CampaignResult b = run_campaign(std::span<const Scenario>(&sc, 1), probed);
  // The subset only: local runs 0 and 2, and the optimal reference run of a "reference"-paired
  // scenario (level-1), which the probes observe too.
  ASSERT_EQ(a.records.size(), 3u);
  ASSERT_EQ(b.records.size(), 3u);
  for (std::size_t k = 0; k < a.records.size(); ++k) {
    EXPECT_TRUE(a.records[k].probes.empty());
    const RunRecord& r = b.records[k];
    ASSERT_EQ(r.probes.size(), 3u);
    // The observer runs at t = 0 and after every step.
    EXPECT_EQ(StudyPlan::probe(r, "seen_steps"), static_cast<double>(r.steps + 1));
    EXPECT_EQ(StudyPlan::probe(r, "steps_plus_one"), static_cast<double>(r.steps + 1));
    EXPECT_TRUE(std::isnan(StudyPlan::probe(r, "undefined")));
    RunRecord without = r;
    without.probes.clear();
    EXPECT_TRUE(reports::same_result(without, a.records[k]));
    EXPECT_FALSE(reports::same_result(r, a.records[k]));  // probes are part of the result
  }
  // Round trip through runs.jsonl, and the CSV's probe columns (sorted).
  const RecordsFile back = read_records(probed.out / "runs.jsonl");
  ASSERT_EQ(back.records.size(), 3u);
  EXPECT_TRUE(reports::same_result(back.records[0], b.records[0]));
  std::ifstream csv(probed.out / "runs.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_TRUE(header.ends_with(",probe.seen_steps,probe.steps_plus_one,probe.undefined")) << header;
  std::ifstream plain_csv(plain.out / "runs.csv");
  std::getline(plain_csv, header);
  EXPECT_EQ(header.find("probe."), std::string::npos) << header;  // other folders unchanged
  fs::remove_all(dir);
}

}  // namespace
