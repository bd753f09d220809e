// The project's one deterministic random source: splitmix64 (Steele, Lea and Flood 2014),
// the same 64 bits on every platform and compiler (std:: distributions are not). Every
// random choice flows from an explicit seed through these.
//
//   uint64_t key = SplitMix64(SplitMix64(seed) ^ index);   // a key per (seed, index)
//   double u = UnitInterval(SplitMix64(key));               // uniform in [0, 1)
#ifndef MURAL_BASE_RANDOM_H_
#define MURAL_BASE_RANDOM_H_

#include <cstdint>

namespace mural {

inline constexpr uint64_t kSplitMixGamma = 0x9e3779b97f4a7c15ULL;

// One splitmix64 step from state z: the output for state z (the next state is z + gamma).
constexpr uint64_t SplitMix64(uint64_t z) {
  z += kSplitMixGamma;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The top 53 bits as a double in [0, 1).
constexpr double UnitInterval(uint64_t bits) {
  return static_cast<double>(bits >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace mural

#endif  // MURAL_BASE_RANDOM_H_
