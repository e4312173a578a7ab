#pragma once
/// \file local_run.hpp
/// One complete run of the local method on the random-disc start of the thesis's random tests
/// (section 3: robots uniform in a disc centred on the middle of the second row, radius 5-20 m),
/// shared by the integration tests, the convergence sweep and the benchmark, so that all three
/// measure the same scenario. Every run is a pure function of its `LocalRunSpec`.
#include <cstdint>
#include <string>

#include "swarmform/core/simulation.hpp"
#include "swarmform/local/local_params.hpp"
#include "swarmform/local/local_policy.hpp"

namespace swarmform::local {

/// Everything needed to replay one run exactly.
struct LocalRunSpec {
  int robots = 10;                 ///< n, >= 1
  int columns = 10;                ///< n_c, >= 1
  double spacing_m = 1.4;          ///< d [m]
  double radius_m = 10.0;          ///< disc radius [m], > 0 (see disc_radius_for)
  double min_separation_m = 0.65;  ///< minimum centre distance of the start positions [m]
  std::uint64_t seed = 1;          ///< placement, headings and the core's schedule phases
  double time_limit_s = 300.0;     ///< simulated time limit [s]
  LocalParams local;               ///< parameters of the method
  Visibility visibility = Visibility::AfterUpdate;  ///< information-exchange model
  /// One line "n=.. n_c=.. d=.. radius=.. sep=.. seed=.. limit=.." for logs and replay.
  std::string describe() const;
};

/// The formation of a spec: origin (0, 0), columns down +y (formation.hpp), spacing and n_c.
FormationDef formation_of(const LocalRunSpec& spec);

/// Uniform start in the disc of `spec.radius_m` around the middle of the second row, by
/// rejection sampling with min_separation_m; headings uniform in [-pi, pi). Throws
/// std::runtime_error when the disc cannot hold the robots (10^6 rejected draws). Drawn by
/// core/start_geometry.hpp's disc_start() (DiscSampling::PolarSigned, DiscGrowth::Fixed,
/// interleaved headings).
InitialConfiguration disc_start(const FormationSpace& formation, const LocalRunSpec& spec);

/// Smallest disc radius [m] that comfortably holds n robots at `min_separation_m`
/// (packing fraction 0.3), never below 5 m: the lower end of the radius draw for large n
/// (DiscRadiusRule::Packing030Floor5).
double disc_radius_floor(int robots, double min_separation_m);

/// Outcome of one run.
struct LocalRunReport {
  SimulationResult result;       ///< the core's outcome (label, convergence time, counters)
  DecisionCounts decisions;      ///< Algorithm 3 branch counts
  std::uint64_t state_hash = 0;  ///< Simulation::state_hash() at the end
  double wall_s = 0.0;           ///< wall-clock time of the run [s]
};

/// Runs the spec to convergence, a failure label or the time limit.
LocalRunReport run_local(const LocalRunSpec& spec);

}  // namespace swarmform::local
