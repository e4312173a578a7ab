#pragma once
/// \file seed_streams.hpp
/// The labels of every random stream of a run, in one place. A stream's seed is
/// derive_seed(parent, label[, second label]) (rng.hpp): each purpose draws from its own
/// stream, so adding draws to one purpose never shifts another's. The values are part of the
/// recorded results (tests/data/golden): changing one changes every run that draws from it.
/// A new purpose takes a new label here, distinct from all below (tests/core/hash_test.cpp).
///
/// The tree of a campaign run (experiments/campaign.hpp):
///   run seed  = derive_seed(derive_seed(campaign_seed, fnv1a(scenario name), scenario.seed), run)
///   simulation = derive_seed(run seed, kSimulation)      -> the schedules and the faults below
///   start disc = derive_seed(run seed, kDiscStart)       -> generator "disc" (experiments)
///   count draw = derive_seed(run seed, kRobotCount)      -> a [robots] count range (experiments)
///   policy     = derive_seed(run seed, kPolicy)          -> a policy table's stream (policy.hpp)
#include <cstdint>

namespace swarmform::seed_stream {

/// Simulation seed of a campaign run, from its run seed (experiments/src/campaign.cpp).
inline constexpr std::uint64_t kSimulation = 0x51A;
/// Robot r's schedule phases: derive_seed(simulation seed, r, kSchedulePhase) (core).
inline constexpr std::uint64_t kSchedulePhase = 0x5C4ED;
/// Sensing dropout under faults: derive_seed(simulation seed, kDropout, kDropoutSub) (core).
inline constexpr std::uint64_t kDropout = 0xD209;
/// Second label of the dropout stream.
inline constexpr std::uint64_t kDropoutSub = 0x0B5;
/// Which robots a fault hits: derive_seed(simulation seed, kFaultDraw, kFaultDrawSub) (core).
inline constexpr std::uint64_t kFaultDraw = 0xFA17;
/// Second label of the fault-draw stream.
inline constexpr std::uint64_t kFaultDrawSub = 0x1D5;
/// Generator "disc" start positions, from the run seed (experiments/src/initial_configuration.cpp).
inline constexpr std::uint64_t kDiscStart = 0xD15C;
/// A [robots] count range's draw, from the run seed (experiments/src/scenario.cpp).
inline constexpr std::uint64_t kRobotCount = 0xC0C0;
/// Generator "regions": positions and headings from the scenario's layout_seed (experiments).
inline constexpr std::uint64_t kLayout = 0x1E7E1;
/// Generators "explicit" and "regions" with `heading_draw = "per-run"`: derive_seed(run seed,
/// kFixedHeadings); "explicit" otherwise: the fixed headings, derive_seed(0, kFixedHeadings)
/// (experiments).
inline constexpr std::uint64_t kFixedHeadings = 0xE1;
/// solvers/local's own runner (local_run.hpp): the start disc from the spec's seed.
inline constexpr std::uint64_t kLocalRunDisc = 0x1D15C;
/// solvers/local's own runner: the simulation seed from the spec's seed (also the benchmarks).
inline constexpr std::uint64_t kLocalRunSimulation = 0x5157;
/// A policy table's random stream (core/policy.hpp), from the run seed (experiments/src/
/// policy_library.cpp): derive_seed(run seed, kPolicy).
inline constexpr std::uint64_t kPolicy = 0x9017C;

}  // namespace swarmform::seed_stream
