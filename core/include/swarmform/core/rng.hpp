#pragma once
/// \file rng.hpp
/// swarmform's own seeded random numbers. Standard-library engines are portable but its
/// distributions are not (libstdc++ and libc++ draw differently), so every distribution used
/// in a run is written here: a run is a pure function of its seed on every platform.
///
/// Generator: xoshiro256** 1.0 (Blackman and Vigna, "Scrambled linear pseudorandom number
/// generators", ACM TOMS 2021), seeded through SplitMix64 (Steele, Lea, Flood 2014).
#include <cstdint>

namespace swarmform {

/// SplitMix64 step: advances `state` and returns a well-mixed 64-bit value.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Derives an independent stream seed from a parent seed and up to two labels
/// (e.g. robot id and purpose), so per-robot streams do not depend on draw order elsewhere.
constexpr std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0) {
  std::uint64_t s = seed ^ (0xA0761D6478BD642Full * (a + 1));
  std::uint64_t x = splitmix64(s);
  s = x ^ (0xE7037ED1A0B428DBull * (b + 1));
  return splitmix64(s);
}

/// xoshiro256** pseudo-random generator; a few ns per draw, period 2^256 - 1.
class Rng {
 public:
  /// Seeds the four state words from `seed` with SplitMix64 (any seed, including 0, is fine).
  explicit constexpr Rng(std::uint64_t seed) {
    for (auto& w : s_) w = splitmix64(seed);
  }
  /// Next raw 64-bit value.
  constexpr std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform double in [0, 1) with 53 random bits.
  constexpr double uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  /// Uniform double in [lo, hi).
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  /// Uniform integer in [0, n) (n > 0), unbiased (rejection of the top partial range).
  constexpr std::uint64_t below(std::uint64_t n) {
    const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
    while (true) {
      const std::uint64_t v = next_u64();
      if (v < limit) return v % n;
    }
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
};

}  // namespace swarmform
