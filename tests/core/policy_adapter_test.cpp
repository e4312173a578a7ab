// TablePolicy (core/policy_adapter.hpp): a policy.hpp table run by the engine in-process.
// Checked against independent truth: the sensed list equals a brute-force radius query in
// (distance, id) order; the writer refuses what the rules forbid; a table of another API
// version is refused; a failing hook names the policy; runs are the same bits twice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmform/core/policy.hpp"
#include "swarmform/core/policy_adapter.hpp"
#include "swarmform/core/simulation.hpp"

namespace {

using namespace swarmform;
namespace sp = swarmform::plugin;

// Every robot heads for its closest place; each update checks what it sensed against brute
// force over the view, and (option "trespass" = 1) tries to write a robot it did not sense.
class Probe final : public sp::Policy {
 public:
  Probe(const sp::Setup& s, const sp::Options& o)
      : radius_(s.vision_large_m()), trespass_(o.number("trespass", 0.0) != 0.0) {
    last = this;
  }
  static inline Probe* last = nullptr;  // the test reads the instance it made (one thread)
  double sensing_radius() const override { return radius_; }
  void initialise(const sp::View& v, const sp::Writer& w) override {
    for (int r = 0; r < v.robots(); ++r) {
      const sp::Robot me = v.robot(r);
      w.set_goal(r, v.closest_place({me.x, me.y}));
    }
  }
  void update(const sp::Sensed& in, const sp::View& v, const sp::Writer& w) override {
    ++updates;
    // Brute force at the sensing instant (sense and update share the instant here).
    std::vector<std::pair<double, int>> want;
    const sp::Robot me = in.self();
    for (int k = 0; k < v.robots(); ++k) {
      if (k == me.id) continue;
      const sp::Robot o = v.robot(k);
      const double d2 = (o.x - me.x) * (o.x - me.x) + (o.y - me.y) * (o.y - me.y);
      if (d2 <= radius_ * radius_) want.push_back({std::sqrt(d2), k});
    }
    std::sort(want.begin(), want.end());
    if (static_cast<int>(want.size()) != in.count()) ++mismatches;
    for (int k = 0; k < in.count() && k < static_cast<int>(want.size()); ++k)
      if (in.neighbour(k).id != want[static_cast<std::size_t>(k)].second) ++mismatches;
    draws += v.random_uniform();
    if (trespass_) {
      std::vector<char> sensed(static_cast<std::size_t>(v.robots()), 0);
      for (const sp::Robot& n : in) sensed[static_cast<std::size_t>(n.id)] = 1;
      for (int k = 0; k < v.robots(); ++k)
        if (k != me.id && !sensed[static_cast<std::size_t>(k)]) {
          w.set_goal(k, {0, 0});  // refused: throws, the layer reports it
          break;
        }
    }
    w.set_status(me.id, 3, "PROBED");
  }
  long updates = 0;
  long mismatches = 0;
  double draws = 0.0;

 private:
  double radius_;
  bool trespass_;
};

const swarmform_policy_api kProbe = sp::make_table<Probe>("probe", "0.1", "test probe");

// 30 robots on a 6 x 5 grid 1 m apart, a 5-column formation below them.
InitialConfiguration grid() {
  InitialConfiguration init;
  for (int k = 0; k < 30; ++k)
    init.positions.push_back({1.0 * (k % 6) - 2.5, -3.0 - 1.0 * (k / 6)});
  return init;
}

TablePolicySetup setup(bool trespass = false) {
  TablePolicySetup s;
  s.robots = 30;
  s.vision_short_m = 1.4 * 1.4;
  s.vision_large_m = 1.9 * 1.4;
  s.scenario = "test";
  s.seed = 11;
  if (trespass) s.options = {{"trespass", "1"}};
  return s;
}

const FormationDef kDef{{0, 0}, {0, 1}, 1.4, 5};

}  // namespace

TEST(TablePolicy, SensedNeighboursAreTheBruteForceRadiusQueryInDistanceIdOrder) {
  const FormationSpace fs(kDef);
  SimulationParams params;
  TablePolicy policy(kProbe, params, fs, setup());
  Simulation sim(fs, params, grid(), policy, 5);
  while (sim.time() < 3.0) sim.step();
  ASSERT_NE(Probe::last, nullptr);
  EXPECT_GT(Probe::last->updates, 30 * 20);
  EXPECT_EQ(Probe::last->mismatches, 0);
  RobotAnnotation a;
  ASSERT_TRUE(policy.annotate(7, a));
  EXPECT_EQ(a.status, 3);
  EXPECT_EQ(a.status_name, "PROBED");
}

TEST(TablePolicy, WriterRefusesARobotTheUpdatingRobotDidNotSense) {
  const FormationSpace fs(kDef);
  SimulationParams params;
  TablePolicy policy(kProbe, params, fs, setup(true));
  Simulation sim(fs, params, grid(), policy, 5);
  try {
    while (sim.time() < 1.0) sim.step();
    FAIL() << "the writer accepted a goal for a robot that was not sensed";
  } catch (const PolicyTableError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("probe 0.1"), std::string::npos) << m;
    EXPECT_NE(m.find("writer refused set_goal"), std::string::npos) << m;
  }
}

TEST(TablePolicy, ATableOfAnotherApiVersionIsRefused) {
  swarmform_policy_api other = kProbe;
  other.api_version = SWARMFORM_POLICY_API_VERSION + 1;
  const std::string why = check_policy_table(&other);
  EXPECT_NE(why.find("version " + std::to_string(SWARMFORM_POLICY_API_VERSION + 1)),
            std::string::npos)
      << why;
  EXPECT_NE(why.find("has version " + std::to_string(SWARMFORM_POLICY_API_VERSION)),
            std::string::npos)
      << why;
  const FormationSpace fs(kDef);
  EXPECT_THROW(TablePolicy(other, SimulationParams{}, fs, setup()), PolicyTableError);
  EXPECT_TRUE(check_policy_table(&kProbe).empty());
  swarmform_policy_api no_update = kProbe;
  no_update.update = nullptr;
  EXPECT_FALSE(check_policy_table(&no_update).empty());
}

TEST(TablePolicy, ARunIsTheSameBitsTwiceRandomStreamIncluded) {
  std::uint64_t hash[2];
  double draws[2];
  for (int k = 0; k < 2; ++k) {
    const FormationSpace fs(kDef);
    SimulationParams params;
    TablePolicy policy(kProbe, params, fs, setup());
    Simulation sim(fs, params, grid(), policy, 5);
    while (sim.time() < 2.0) sim.step();
    hash[k] = sim.state_hash();
    draws[k] = Probe::last->draws;
  }
  EXPECT_EQ(hash[0], hash[1]);
  EXPECT_EQ(draws[0], draws[1]);
  EXPECT_GT(draws[0], 0.0);
}
