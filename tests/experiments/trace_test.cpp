// Trajectory traces (experiments/trace.hpp): tracing does not change a run (records bit-identical
// with and without), the file has the documented rows (every robot at every sample, samples at
// the chosen rate, the first at t = 0 at the start positions, the last at the run's end), the
// local policy's status is filled and the optimal policy's is empty, gzip reads back the same,
// and a non-converged record carries the command that replays it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "../support/scratch_dir.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/initial_configuration.hpp"
#include "swarmform/experiments/page.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/experiments/trace.hpp"

using namespace swarmform;
using namespace swarmform::experiments;
namespace fs = std::filesystem;

namespace {

const char* kPaired = R"(name = "trace-mini"
description = "7 robots, paired"
[formation]
columns = 3
[robots]
generator = "explicit"
positions = [[-3.0, 5.0], [-1.0, 5.5], [1.0, 5.0], [3.0, 5.5], [-2.0, 7.0], [0.0, 7.5], [2.0, 7.0]]
[policy]
pairing = "paired"
[simulation]
time_limit_s = 120.0
[runs]
count = 2
)";

fs::path fresh_dir(const std::string& name) {
  return swarmform::testing::scratch_dir("trace-" + name);
}

}  // namespace

TEST(Trace, RecordIdenticalWithAndWithoutTrace) {
  const Scenario sc = parse_scenario(kPaired, "trace_test");
  TraceOptions trace;
  trace.dir = fresh_dir("identical");
  trace.runs = {1};
  const Task task{0, 1, false, 0.0, 1};
  const reports::RunRecord plain = execute_task(sc, task, 99, reports::kUndefined);
  const reports::RunRecord traced =
      execute_task(sc, task, 99, reports::kUndefined, {.trace = &trace});
  EXPECT_TRUE(reports::same_result(plain, traced));
  // A paired run traces both simulations.
  EXPECT_TRUE(fs::exists(trace.dir / "trace-mini-run1-local.csv"));
  EXPECT_TRUE(fs::exists(trace.dir / "trace-mini-run1-optimal.csv"));
  // Run 0 is not in the list: nothing written for it.
  execute_task(sc, Task{0, 0, false, 0.0, 0}, 99, reports::kUndefined, {.trace = &trace});
  EXPECT_FALSE(fs::exists(trace.dir / "trace-mini-run0-local.csv"));
}

TEST(Trace, RowsFollowTheDocumentedFormat) {
  const Scenario sc = parse_scenario(kPaired, "trace_test");
  TraceOptions trace;
  trace.dir = fresh_dir("format");
  trace.runs = {0};
  trace.rate_hz = 5.0;  // every 24th step at 120 Hz
  const SimulationOutput out = simulate_run(sc, 0, PolicyKind::Local, 7, {.trace = &trace});
  const TraceData t = read_trace(trace.dir / "trace-mini-run0-local.csv");
  ASSERT_EQ(t.robots, 7);
  EXPECT_EQ(t.scenario, "trace-mini");
  EXPECT_EQ(t.run, 0);
  EXPECT_EQ(t.policy, "local");
  // Samples at k / 5 s, then the end of the run (unless it is itself a sample).
  const long steps = out.result.steps;
  const std::size_t expected = static_cast<std::size_t>(steps / 24 + 1 + (steps % 24 != 0));
  ASSERT_EQ(t.times.size(), expected);
  for (std::size_t k = 0; k + 1 < t.times.size(); ++k)
    EXPECT_NEAR(t.times[k], 0.2 * static_cast<double>(k), 1e-4) << k;
  EXPECT_NEAR(t.times.back(), out.result.end_time_s, 1e-4);
  // First sample: the start positions; last: the final positions (0.1 mm rounding).
  const GeneratedConfiguration start = make_initial_configuration(sc, 7, run_seed(sc, 0, 7));
  for (int r = 0; r < 7; ++r) {
    EXPECT_NEAR(t.x[r], start.initial.positions[r].x, 5e-5);
    EXPECT_NEAR(t.y[r], start.initial.positions[r].y, 5e-5);
    const std::size_t last = (t.times.size() - 1) * 7 + r;
    EXPECT_NEAR(t.x[last], out.final_positions[r].x, 5e-5);
    EXPECT_NEAR(t.y[last], out.final_positions[r].y, 5e-5);
    EXPECT_LT(t.status[last], 8) << "the local method publishes a status";
  }
  // The optimal policy has no status: code 8 (empty field).
  simulate_run(sc, 0, PolicyKind::Optimal, 7, {.trace = &trace});
  const TraceData o = read_trace(trace.dir / "trace-mini-run0-optimal.csv");
  for (const int s : o.status) EXPECT_EQ(s, 8);
}

TEST(Trace, GzipReadsBackTheSameSamples) {
  const Scenario sc = parse_scenario(kPaired, "trace_test");
  TraceOptions plain, gz;
  plain.dir = fresh_dir("plain");
  gz.dir = fresh_dir("gzip");
  plain.runs = gz.runs = {0};
  gz.gzip = true;
  simulate_run(sc, 0, PolicyKind::Local, 3, {.trace = &plain});
  simulate_run(sc, 0, PolicyKind::Local, 3, {.trace = &gz});
  const fs::path gz_file = gz.dir / "trace-mini-run0-local.csv.gz";
  std::ifstream in(gz_file, std::ios::binary);
  ASSERT_EQ(in.get(), 0x1f);
  ASSERT_EQ(in.get(), 0x8b);
  const TraceData a = read_trace(plain.dir / "trace-mini-run0-local.csv");
  const TraceData b = read_trace(gz_file);
  EXPECT_EQ(a.times, b.times);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.status, b.status);
  EXPECT_LT(fs::file_size(gz_file), fs::file_size(plain.dir / "trace-mini-run0-local.csv") / 2);
}

TEST(Trace, RunListParsing) {
  EXPECT_EQ(parse_run_list("5,0,17,5"), (std::vector<long>{0, 5, 17}));
  EXPECT_THROW(parse_run_list(""), std::invalid_argument);
  EXPECT_THROW(parse_run_list("1,,2"), std::invalid_argument);
  EXPECT_THROW(parse_run_list("-1"), std::invalid_argument);
  EXPECT_THROW(parse_run_list("1x"), std::invalid_argument);
}

TEST(Replay, NonConvergedRecordsCarryTheirReplayCommand) {
  // A time limit too short to converge: every record is a timeout and names its replay.
  std::string text = kPaired;
  text.replace(text.find("time_limit_s = 120.0"), 20, "time_limit_s = 1.0");
  Scenario sc = parse_scenario(text, "dir/short.toml");
  CampaignOptions o;
  o.out = fresh_dir("replay");
  o.seed = 42;
  o.quiet = true;
  o.jobs = 1;
  o.rules_option = "text";
  const CampaignResult res = run_campaign(std::span(&sc, 1), o);
  ASSERT_EQ(res.records.size(), 2u);
  for (const reports::RunRecord& r : res.records) {
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.replay, "swarmform run dir/short.toml --seed 42 --run " + std::to_string(r.run) +
                            " --rules text --jobs 1 --out replay-trace-mini-" +
                            std::to_string(r.run));
  }
}

namespace {
// A policy that is neither the local nor the optimal one: it keeps every robot at a fixed
// place and annotates robot r with status 5, named "TAGGED", linked to robot r + 1 at the top.
// The trace writer and status_code() must see this through GoalPolicy::annotate() alone.
class TaggingPolicy final : public GoalPolicy {
 public:
  explicit TaggingPolicy(std::vector<Place> goals) : fixed_(std::move(goals)) {}
  double sensing_radius() const override { return 0.0; }
  void initialise(const PolicyContext& ctx, PolicyWriter& s) override { fixed_.initialise(ctx, s); }
  void update(int, const PolicyContext&, PolicyWriter&) override {}
  bool annotate(int r, RobotAnnotation& out) const override {
    out.status = 5;
    out.status_name = "TAGGED";
    out.links = {r + 1, -1, -1, -1};
    return true;
  }

 private:
  FixedGoalPolicy fixed_;
};
}  // namespace

TEST(Trace, StatusAndLinksComeFromThePolicyInterface) {
  const FormationSpace space{FormationDef{}};
  SimulationParams params;
  params.time_limit_s = 1.0;
  const InitialConfiguration initial{{{0.0, 3.0}, {2.0, 3.0}, {4.0, 3.0}}, {}};
  TaggingPolicy tagging({{0, 0}, {0, 1}, {0, 2}});
  FixedGoalPolicy plain({{0, 0}, {0, 1}, {0, 2}});
  const fs::path dir = fresh_dir("interface");
  for (const bool tagged : {true, false}) {
    GoalPolicy& policy = tagged ? static_cast<GoalPolicy&>(tagging) : plain;
    const fs::path path = dir / (tagged ? "tagged.csv" : "plain.csv");
    Simulation sim(space, params, initial, policy, 3);
    TraceWriter writer(path, false);
    writer.attach(sim, policy, 10.0);
    sim.run();
    writer.finish();
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    ASSERT_EQ(line, trace_header());
    int rows = 0;
    while (std::getline(in, line)) {
      // t_s,robot,x,y,heading,speed,goal_i,goal_j,status,top,left,down,right
      std::vector<std::string> cells;
      std::size_t pos = 0;
      for (std::size_t comma; (comma = line.find(',', pos)) != std::string::npos; pos = comma + 1)
        cells.push_back(line.substr(pos, comma - pos));
      cells.push_back(line.substr(pos));
      ASSERT_EQ(cells.size(), 13u) << line;
      const int robot = std::stoi(cells[1]);
      if (tagged) {
        EXPECT_EQ(cells[8], "TAGGED") << line;
        EXPECT_EQ(cells[9], std::to_string(robot + 1)) << line;
      } else {
        EXPECT_EQ(cells[8], "") << line;
        EXPECT_EQ(cells[9], "") << line;
      }
      EXPECT_EQ(cells[10] + cells[11] + cells[12], "") << line;
      ++rows;
    }
    EXPECT_GE(rows, 3 * 10);  // 3 robots, >= 10 samples in 1 s at 10 Hz
    for (int r = 0; r < 3; ++r) EXPECT_EQ(status_code(policy, r), tagged ? 5 : kNoStatus);
  }
}
