/// @file rng.h
/// A small seeded random number generator (xoshiro256**, seeded by splitmix64) whose output does not
/// depend on the standard library's distribution implementations, so a seed gives the same run everywhere.
#pragma once

#include <cmath>
#include <cstdint>

namespace lifelong_nav
{
class Rng
{
public:
  explicit Rng(uint64_t seed = 0)
  {
    reseed(seed);
  }

  void reseed(uint64_t seed)
  {
    uint64_t x = seed;
    for (auto& s : s_)
    {
      x += 0x9E3779B97F4A7C15ULL;
      uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      s = z ^ (z >> 31);
    }
  }

  /// Next 64 random bits.
  uint64_t next()
  {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform double in [0, 1).
  double uniform()
  {
    return static_cast<double>(next() >> 11) * 0x1.0p-53;
  }

  /// Uniform integer in [0, n); n > 0. Lemire's multiply-shift (bias < 2^-32 for the sizes used here).
  uint32_t below(uint32_t n)
  {
    return static_cast<uint32_t>(((next() >> 32) * static_cast<uint64_t>(n)) >> 32);
  }

  /// Standard normal variate (Box-Muller, one of the pair).
  double normal()
  {
    double u1 = uniform();
    while (u1 <= 0.0)
      u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

private:
  static uint64_t rotl(uint64_t x, int k)
  {
    return (x << k) | (x >> (64 - k));
  }
  uint64_t s_[4];
};
}  // namespace lifelong_nav
