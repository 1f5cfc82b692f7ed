#pragma once
// Small, fast, portable random streams for the simulator's inner loop. Each noise stream is a
// xoshiro256** generator (32 bytes of state, a few ns per number) seeded from rng.hpp's
// derive_seed(seed, stream), so streams stay independent and reproducible. The Gaussian is our own
// Marsaglia polar method (not std::normal_distribution, whose algorithm differs between standard
// libraries), so a seed gives the same numbers with any compiler.
#include <cmath>
#include <cstdint>

#include "memsnav/sim/rng.hpp"

namespace memsnav::sim {

class FastRng {
 public:
  FastRng() : FastRng(0) {}
  /// State from the 64-bit seed via splitmix64 (never all-zero).
  explicit FastRng(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& w : s_) {
      x += 0x9e3779b97f4a7c15ULL;
      w = splitmix64(x);
    }
  }
  /// Stream `stream` of `seed` (derive_seed).
  FastRng(std::uint64_t seed, std::uint64_t stream) : FastRng(derive_seed(seed, stream)) {}

  /// Next 64 random bits (xoshiro256**).
  std::uint64_t bits() {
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
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(bits() >> 11) * 0x1.0p-53; }
  /// Uniform in [-1, 1).
  double uniform_pm1() { return static_cast<double>(static_cast<std::int64_t>(bits()) >> 11) * 0x1.0p-52; }
  /// Standard normal N(0, 1) (polar method; the second value of each pair is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, r2;
    do {
      u = uniform_pm1();
      v = uniform_pm1();
      r2 = u * u + v * v;
    } while (r2 >= 1.0 || r2 == 0.0);
    const double f = std::sqrt(-2.0 * std::log(r2) / r2);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace memsnav::sim
