// The chaos floor's initial kick (dem.velocity_perturbation_m_s, issue 16): a tiny, seeded, per-grain
// velocity perturbation at t = 0. A granular collapse is chaotic: two runs that differ by ~1e-9 m/s end
// measurably apart, and that spread is the floor under which a difference between two codes is not a
// difference of models.
#pragma once

#include <cstdint>

namespace runout {

/// SplitMix64 (Steele, Lea & Flood 2014): a stateless mix, so each grain's kick depends on (seed, tag,
/// component) alone, not on the order or the rank the grain is visited on.
inline std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// The kick of one velocity component (0: x, 1: y) of the grain with this tag: uniform in
/// [-amplitude, amplitude) [m/s], 53 random bits.
inline double velocity_kick(std::uint32_t seed, long tag, int component, double amplitude) {
  const std::uint64_t key = (static_cast<std::uint64_t>(seed) << 32) ^
                            (static_cast<std::uint64_t>(tag) << 1) ^ static_cast<std::uint64_t>(component);
  const double unit = static_cast<double>(splitmix64(splitmix64(key)) >> 11) * 0x1.0p-53;  // [0, 1)
  return amplitude * (2.0 * unit - 1.0);
}

}  // namespace runout
