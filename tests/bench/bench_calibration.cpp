// BM_Calibration: a fixed workload that uses no swarmform code, the machine's speed gauge.
// Its time changes only when the machine does (clock frequency, another CPU), so
// `swarmform bench-compare --normalize BM_Calibration` can divide every benchmark by it and
// refuse two files whose gauge differs by more than --max-machine-shift
// (reports/bench_compare.hpp). ci/nightly shows it but does not normalise by it: on the shared
// 2-core VM of the measurement (ci/bench-noise, README "Nightly regressions") this gauge stayed
// within 7 % while the simulation benchmarks jumped by 25-60 % between runs (cache and memory
// contention from neighbours), and a variant with a 32 MiB random walk varied by itself
// (CV up to 37 % within a run) without tracking them either. The work: integer hashing,
// floating-point arithmetic with a square root, a dependent walk over a 256 KiB buffer.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace {

void BM_Calibration(benchmark::State& state) {
  std::vector<std::uint32_t> buffer(1u << 16);
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  for (std::uint32_t& b : buffer) {
    h ^= h >> 31;
    h *= 0xbf58476d1ce4e5b9ull;
    b = static_cast<std::uint32_t>(h >> 32);
  }
  for (auto _ : state) {
    std::uint32_t at = 0;
    double acc = 0.0;
    for (int k = 0; k < 200000; ++k) {
      at = (buffer[at & 0xffffu] + static_cast<std::uint32_t>(k)) * 2654435761u;
      acc += std::sqrt(static_cast<double>(at & 0xfffu) + acc * 1e-9);
    }
    benchmark::DoNotOptimize(acc);
    benchmark::DoNotOptimize(at);
  }
}

}  // namespace

BENCHMARK(BM_Calibration)->Unit(benchmark::kMicrosecond);
