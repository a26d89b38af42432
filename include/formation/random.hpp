#pragma once
/// \file random.hpp
/// A small, platform-independent pseudo-random generator (SplitMix64 seeding + xoshiro256**),
/// so that the same seed gives the same draws with every compiler and standard library
/// (std::uniform_real_distribution does not promise that).

#include <cmath>
#include <cstdint>

namespace formation {

/// SplitMix64 step: a good 64-bit mixer, also used to derive independent seeds.
constexpr std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// A seed derived from a base seed and a stream index (e.g. a UAV or a run id).
constexpr std::uint64_t deriveSeed(std::uint64_t base, std::uint64_t stream) {
  std::uint64_t x = base ^ (0xD1B54A32D192ED03ull * (stream + 1));
  splitmix64(x);
  return splitmix64(x);
}

/// xoshiro256** (Blackman & Vigna).
class Random {
 public:
  explicit Random(std::uint64_t seed = 1) {
    std::uint64_t x = seed;
    for (auto& w : s_) w = splitmix64(x);
  }
  std::uint64_t next() {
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
  /// Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller, one value per call).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4] = {};
};

/// Standard normal draws for the per-step noise (turbulence, sensors): Marsaglia's polar method
/// on a Random stream, two values per accepted pair (the second kept for the next call), so no
/// trigonometric call and about 0.64 logarithms per value. Deterministic for a given seed.
class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed = 1) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * rng_.uniform() - 1.0;
      v = 2.0 * rng_.uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double k = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * k;
    has_spare_ = true;
    return u * k;
  }

 private:
  Random rng_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace formation
