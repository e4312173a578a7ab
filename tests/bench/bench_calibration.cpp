// BM_Calibration: a fixed workload that uses no swarmform code, the machine's speed gauge.
// Its time changes only when the machine does (frequency, a noisy neighbour on a shared VM,
// another CPU), so `swarmform bench-compare --normalize BM_Calibration` divides every benchmark
// by it and refuses to compare two files whose gauge differs by more than --max-machine-shift
// (reports/bench_compare.hpp). The work mixes what the simulation does: integer hashing,
// floating-point arithmetic with a square root, and a dependent walk over a 256 KiB buffer
// (L2-sized), plus a dependent random walk over a 32 MiB buffer (beyond the last-level cache),
// because on a shared VM the neighbours' cache and memory traffic, not the clock, is what slows
// the simulation benchmarks (ci/bench-noise: compute alone stayed within 5 % while they moved
// by up to 60 %). ~3 ms per iteration.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace {

void BM_Calibration(benchmark::State& state) {
  std::vector<std::uint32_t> buffer(1u << 16), far(1u << 23);
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  for (auto* v : {&buffer, &far})
    for (std::uint32_t& b : *v) {
      h ^= h >> 31;
      h *= 0xbf58476d1ce4e5b9ull;
      b = static_cast<std::uint32_t>(h >> 32);
    }
  const std::uint32_t far_mask = static_cast<std::uint32_t>(far.size() - 1);
  for (auto _ : state) {
    std::uint32_t at = 0;
    double acc = 0.0;
    for (int k = 0; k < 200000; ++k) {
      at = (buffer[at & 0xffffu] + static_cast<std::uint32_t>(k)) * 2654435761u;
      acc += std::sqrt(static_cast<double>(at & 0xfffu) + acc * 1e-9);
    }
    std::uint32_t j = at;
    for (int k = 0; k < 20000; ++k) j = far[(j ^ static_cast<std::uint32_t>(k)) & far_mask];
    benchmark::DoNotOptimize(acc);
    benchmark::DoNotOptimize(j);
  }
}

}  // namespace

BENCHMARK(BM_Calibration)->Unit(benchmark::kMicrosecond);
