// SPDX-License-Identifier: MIT
#pragma once

// Small deterministic random numbers: SplitMix64 seeding a PCG32 stream. The same seed gives the
// same sequence on every platform (no std:: distributions, whose output is implementation-defined).

#include <cstdint>

namespace poselod {
namespace internal {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed, uint64_t stream = 0) {
    uint64_t s = seed ^ (stream * 0x632be59bd9b4e019ull);
    state_ = splitmix64(s);
    inc_ = splitmix64(s) | 1u;
  }
  uint32_t next_u32() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() {
    const uint64_t hi = next_u32() >> 5, lo = next_u32() >> 6;
    return double(hi * 67108864ull + lo) * (1.0 / 9007199254740992.0);
  }
  // Uniform integer in [0, n).
  uint32_t below(uint32_t n) { return n ? uint32_t(uniform() * n) % n : 0; }

 private:
  uint64_t state_ = 0, inc_ = 1;
};

}  // namespace internal
}  // namespace poselod
