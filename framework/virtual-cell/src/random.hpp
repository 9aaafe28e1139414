// Counter-based random numbers: a value depends only on (seed, stream indices), never on the order
// in which frames or columns are computed, so a render is the same bytes however it is scheduled.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace seamtrack::virtual_cell {

inline std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline std::uint64_t hash(std::uint64_t a, std::uint64_t b, std::uint64_t c = 0) {
  return mix(mix(mix(a) ^ b) ^ c);
}

// Uniform in (0, 1).
inline double uniform(std::uint64_t h) {
  return (double(h >> 11) + 0.5) * 0x1.0p-53;
}

// Standard normal (Box-Muller on two derived uniforms).
inline double normal(std::uint64_t h) {
  const double u1 = uniform(h), u2 = uniform(mix(h));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace seamtrack::virtual_cell
