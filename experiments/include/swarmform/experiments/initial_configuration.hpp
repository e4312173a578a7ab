#pragma once
/// \file initial_configuration.hpp
/// Initial-configuration generators of the scenarios (scenario.hpp, GeneratorKind).
///  - Explicit: the listed positions, every run.
///  - Regions (the five test levels): each region filled uniformly at random with a minimum
///    centre distance, from the scenario's fixed layout seed: every run starts identically and
///    only the run seed (update phases) differs, as the thesis's 30 runs per level.
///  - Disc (the random series, Table 3.2): per run, a radius R uniform in [radius_min,
///    radius_max] and the robots uniform in the disc of radius R around the middle of the
///    second row, with a minimum centre distance. "Grown where the robots would not fit":
///    R is raised to at least (s / 2) sqrt(n / 0.35) (packing fraction 0.35 of discs of
///    diameter s, well below the ~0.55 jamming limit of random sequential placement), and
///    grown by 10 % whenever 2000 attempts fail to place a robot.
/// Uniform points in a disc are drawn by rejection from the bounding square (no trigonometry,
/// so the same bits on every libm); headings uniform in [-pi, pi) unless fixed. The draws are
/// core/start_geometry.hpp's (disc_start() with its default options, fill_regions(),
/// draw_headings()): this file only turns a scenario's [robots] keys into their options.
#include <cstdint>

#include "swarmform/core/swarm_state.hpp"
#include "swarmform/experiments/scenario.hpp"

namespace swarmform::experiments {

/// The generated configuration and the disc radius actually used (Disc only, else 0).
struct GeneratedConfiguration {
  InitialConfiguration initial;  ///< positions [m] and headings [rad], (robots)
  double disc_radius_m = 0.0;    ///< R after growth [m] (Disc generator)
};

/// Initial configuration of run `run` with robot count `n` (Scenario::robot_count) and seed
/// `run_seed`. Pure function of its arguments. Throws ScenarioError when a region cannot
/// hold its robots at the minimum separation. Cost O(n) expected (grid-hashed separation test).
GeneratedConfiguration make_initial_configuration(const Scenario& scenario, int n,
                                                  std::uint64_t run_seed);

}  // namespace swarmform::experiments
