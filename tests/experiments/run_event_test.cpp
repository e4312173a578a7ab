// A run event added to a campaign (campaign.hpp EventFactory): it acts on every simulation of a
// task, and its outputs reach the records as probe outputs (RunRecord::probes, runs.jsonl's
// "probes", runs.csv's probe.KEY columns); without it the records have no probes. And the
// scenario's own events ([faults]) report theirs the same way.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>

#include "../support/scratch_dir.hpp"
#include "swarmform/core/run_event.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/records_io.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

namespace {

// Stops nothing, moves nothing: at `at_s` it notes the time and the robots' mean x [m].
class MarkEvent final : public RunEvent {
 public:
  explicit MarkEvent(double at_s) : at_s_(at_s) {}
  std::string_view name() const override { return "mark"; }
  void before_step(RunEventActions& sim) override {
    if (!std::isnan(fired_s_) || at_s_ > sim.time() + 1e-9 * sim.dt()) return;
    fired_s_ = sim.time();
    double sum = 0.0;
    for (double x : sim.state().x) sum += x;
    mean_x_ = sum / static_cast<double>(sim.state().size());
  }
  bool holds_end() const override { return std::isnan(fired_s_); }
  void report(const Simulation&, RunEventOutputs& out) const override {
    out.add("mark.fired_s", fired_s_);
    out.add("mark.mean_x_m", mean_x_);
  }

 private:
  double at_s_;
  double fired_s_ = std::nan("");
  double mean_x_ = std::nan("");
};

double probe(const reports::RunRecord& r, std::string_view key) {
  for (const auto& [k, v] : r.probes)
    if (k == key) return v;
  return std::nan("");
}

}  // namespace

TEST(RunEventCampaign, CustomEventFiresAtItsTimeAndReachesTheRecords) {
  Scenario sc = load_builtin("level-1");
  sc.run_subset = {0, 1};
  CampaignOptions plain;
  plain.out = swarmform::testing::scratch_dir("event-plain");
  plain.quiet = true;
  plain.jobs = 2;
  CampaignOptions marked = plain;
  marked.out = swarmform::testing::scratch_dir("event-marked");
  const double at = 1.25;
  marked.events.push_back({"mark",
                           {"mark.fired_s", "mark.mean_x_m"},
                           [at](const ProbeRun&) -> std::unique_ptr<RunEvent> {
                             return std::make_unique<MarkEvent>(at);
                           }});
  const CampaignResult a = run_campaign(std::span<const Scenario>(&sc, 1), plain);
  const CampaignResult b = run_campaign(std::span<const Scenario>(&sc, 1), marked);
  ASSERT_EQ(a.records.size(), b.records.size());
  ASSERT_GE(b.records.size(), 2u);
  for (std::size_t k = 0; k < b.records.size(); ++k) {
    const reports::RunRecord& r = b.records[k];
    EXPECT_TRUE(a.records[k].probes.empty());
    ASSERT_EQ(r.probes.size(), 2u) << k;
    // At its time: the first step that starts at or after 1.25 s (150 steps of 1/120 s).
    EXPECT_NEAR(probe(r, "mark.fired_s"), at, 1e-9) << k;
    // What it saw is the run's own state at that time: the same run without the event,
    // watched after every step, has that mean x when its clock reads 1.25 s (the state the
    // step starting then begins from).
    double watched = std::nan("");
    const RunWatch watch = [&](const Simulation& s, const GoalPolicy&) {
      if (std::isnan(watched) && s.time() >= at - 1e-9 * s.dt()) {
        double sum = 0.0;
        for (double x : s.state().x) sum += x;
        watched = sum / static_cast<double>(s.state().size());
      }
    };
    const PolicyKind kind = r.policy == "optimal" ? PolicyKind::Optimal : sc.policy;
    (void)simulate_run(sc, r.run, kind, marked.seed, {.watch = watch});
    EXPECT_EQ(probe(r, "mark.mean_x_m"), watched) << k;
    // An event that only reads changes nothing else of the record; the run cannot end before
    // it (it holds the end), and level-1 takes longer than 1.25 s anyway.
    reports::RunRecord without = r;
    without.probes.clear();
    EXPECT_TRUE(reports::same_result(without, a.records[k])) << k;
  }
  // Round trip through runs.jsonl, and the CSV's probe columns.
  const RecordsFile back = read_records(marked.out / "runs.jsonl");
  ASSERT_EQ(back.records.size(), b.records.size());
  EXPECT_TRUE(reports::same_result(back.records[0], b.records[0]));
  std::ifstream csv(marked.out / "runs.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find(",probe.mark.fired_s"), std::string::npos) << header;
  EXPECT_NE(header.find(",probe.mark.mean_x_m"), std::string::npos) << header;
  std::ifstream csv_plain(plain.out / "runs.csv");
  std::getline(csv_plain, header);
  EXPECT_EQ(header.find("probe."), std::string::npos) << header;
}

TEST(RunEventCampaign, ScenarioFaultsReportThroughTheProbes) {
  Scenario sc = load_builtin("level-1");
  sc.run_subset = {0};
  sc.simulation.faults.remove_fraction = 0.2;
  sc.simulation.faults.remove_at_s = 5.0;
  CampaignOptions o;
  o.out = swarmform::testing::scratch_dir("event-faults");
  o.quiet = true;
  o.jobs = 1;
  const CampaignResult res = run_campaign(std::span<const Scenario>(&sc, 1), o);
  ASSERT_FALSE(res.records.empty());
  for (const reports::RunRecord& r : res.records) {
    EXPECT_NEAR(probe(r, "faults.time_s"), 5.0, 1e-9) << r.policy;
    EXPECT_EQ(probe(r, "faults.robots_taking_part"), r.n - std::floor(0.2 * r.n + 0.5)) << r.policy;
    EXPECT_EQ(probe(r, "faults.reachable"), 1.0) << r.policy;
    EXPECT_TRUE(std::isnan(probe(r, "faults.first_convergence_s"))) << r.policy;
  }
}
