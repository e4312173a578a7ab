/// \file bench_orca.cpp
/// BM_Orca/<k>: cost of one orca_velocity() call [ns] with k = 5, 10, 20 neighbours.
///
/// Scenes mimic the simulation's ORCA query (simulation.hpp: neighbours within 3 m, at most
/// 10): the agent at the origin, k neighbours uniform in the 3 m disc with centre distances
/// >= 0.62 m (no overlaps, as in the oracle scenes), radius 0.3 m, current velocities uniform
/// in the 1.1 m/s disc, preferred velocities uniform in the 1.65 m/s disc (half of them too
/// fast), Table 2.1 parameters. 512 scenes are cycled so that the branch predictor cannot learn
/// one case and the timing averages a realistic mix (free, speed-limited, constrained and, at
/// k = 10, about 4 % infeasible agents; 17 % at k = 20). Their neighbours lie back to back in
/// one array (200 kB at k = 10: L2-resident, as a gathered neighbour list would be).
/// Data come from swarmform::Rng, so the scenes are identical on every platform.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "swarmform/core/orca.hpp"
#include "swarmform/core/rng.hpp"

namespace {

using swarmform::OrcaNeighbour;
using swarmform::Rng;
using swarmform::Vec2;

constexpr double kRadius = 0.3;          // [m]
constexpr double kNeighbourDist = 3.0;   // [m], simulation.hpp default
constexpr double kMinCentreDist = 0.62;  // [m]

/// One benchmark case; its neighbours are `count` entries of the shared flat array.
struct Scene {
  Vec2 velocity;
  Vec2 preferred;
  std::size_t first;  // index of its first neighbour in Scenes::neighbours
};

/// Many cases with their neighbours stored back to back, as the simulation's gathered
/// neighbour lists are (no pointer chasing between cases).
struct Scenes {
  std::vector<Scene> cases;
  std::vector<OrcaNeighbour> neighbours;
};

/// Uniform point in the disc of radius r (rejection from the square, no std distributions).
Vec2 in_disc(Rng& rng, double r) {
  while (true) {
    const Vec2 p{rng.uniform(-r, r), rng.uniform(-r, r)};
    if (swarmform::abs_sq(p) <= r * r) return p;
  }
}

Scenes make_scenes(std::size_t k, std::size_t count, std::uint64_t seed) {
  Rng rng(seed);
  Scenes out;
  out.cases.resize(count);
  out.neighbours.reserve(k * count);
  std::vector<Vec2> placed;
  for (Scene& s : out.cases) {
    s.velocity = in_disc(rng, 1.1);
    s.preferred = in_disc(rng, 1.65);
    s.first = out.neighbours.size();
    placed.assign(1, Vec2{0.0, 0.0});  // the agent itself
    while (placed.size() < k + 1) {
      const Vec2 p = in_disc(rng, kNeighbourDist);
      bool clear = true;
      for (const Vec2& q : placed) {
        clear = clear && swarmform::abs_sq(p - q) >= kMinCentreDist * kMinCentreDist;
      }
      if (!clear) continue;
      placed.push_back(p);
      out.neighbours.push_back({p, in_disc(rng, 1.1), kRadius});
    }
  }
  return out;
}

void BM_Orca(benchmark::State& state) {
  const auto k = static_cast<std::size_t>(state.range(0));
  constexpr std::size_t kCases = 512;  // power of two: cheap wrap-around
  const Scenes scenes = make_scenes(k, kCases, 0x0BCAull + k);
  const std::span<const OrcaNeighbour> all(scenes.neighbours);
  const swarmform::OrcaParams params;  // Table 2.1 defaults
  swarmform::OrcaScratch scratch;
  scratch.reserve(k);
  std::size_t i = 0;
  for (auto _ : state) {
    const Scene& s = scenes.cases[i++ & (kCases - 1)];
    Vec2 v = swarmform::orca_velocity({0.0, 0.0}, s.velocity, kRadius, s.preferred,
                                      all.subspan(s.first, k), params, scratch);
    benchmark::DoNotOptimize(v);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel("ns per orca_velocity call");
}
BENCHMARK(BM_Orca)->Arg(5)->Arg(10)->Arg(20);

}  // namespace
