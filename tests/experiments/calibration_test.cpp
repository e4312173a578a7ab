// The five test levels are calibrated: the optimal baseline's convergence time on each
// reconstructed initial configuration is within the recorded tolerance (+/-15 %) of the
// thesis's Table 3.1 value.
#include <gtest/gtest.h>

#include <cmath>

#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"

using namespace swarmform::experiments;

TEST(Calibration, OptimalTimesWithinToleranceOfTheThesis) {
  for (int k = 1; k <= 5; ++k) {
    const Scenario sc = load_builtin("level-" + std::to_string(k));
    ASSERT_TRUE(std::isfinite(sc.calibration.thesis_optimal_s));
    const SimulationOutput out = simulate_run(sc, 0, PolicyKind::Optimal, kDefaultCampaignSeed);
    ASSERT_TRUE(out.result.outcome.converged()) << sc.name;
    const double t = out.result.outcome.convergence_time_s;
    const double rel = t / sc.calibration.thesis_optimal_s - 1.0;
    EXPECT_LE(std::abs(rel), sc.calibration.tolerance)
        << sc.name << ": optimal " << t << " s vs thesis " << sc.calibration.thesis_optimal_s
        << " s";
    std::printf("%s: optimal %.3f s, thesis %.2f s (%+.1f %%), recorded %.3f s\n", sc.name.c_str(),
                t, sc.calibration.thesis_optimal_s, 100 * rel, sc.calibration.measured_optimal_s);
  }
}
