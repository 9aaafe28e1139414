// Portable SIMD for the extraction kernels: GCC vector extensions, whose operators compile to SSE2
// or AVX2 instructions in each `target_clones` variant of the kernels (no -march flag: the library
// runs on any x86-64; elsewhere the same code compiles for that target's vectors). Lanes are 8-bit
// pixels (32 per vector) or floats (8 per vector); comparisons give lane masks (all bits set, or
// zero) for `select`.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>

// The helpers take and return vectors by value but are always inlined into the kernels: no vector
// crosses a call boundary, so GCC's notes on the AVX calling convention (-Wpsabi) are moot and
// switched off for this library.

namespace seamtrack::sensors::simd {

using u8x32 = std::uint8_t __attribute__((vector_size(32)));
using m8x32 = std::int8_t __attribute__((vector_size(32)));   // what comparing u8x32 gives
using i32x8 = std::int32_t __attribute__((vector_size(32)));  // also what comparing f32x8 gives
using f32x8 = float __attribute__((vector_size(32)));

#define SEAMTRACK_SIMD_INLINE [[gnu::always_inline]] inline
// The same for a lambda in a kernel, written after its parameters. A lambda is a function of its
// own, compiled for the default target rather than for the kernel's clone: called rather than
// inlined (in a Debug build), it would take and return vectors by another calling convention
// than the AVX2 clone's, and read garbage (the sanitizer builds crashed so).
#define SEAMTRACK_SIMD_LAMBDA __attribute__((always_inline))

SEAMTRACK_SIMD_INLINE u8x32 load(const std::uint8_t* p) {
  u8x32 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
SEAMTRACK_SIMD_INLINE void store(std::uint8_t* p, u8x32 v) {
  std::memcpy(p, &v, sizeof v);
}
SEAMTRACK_SIMD_INLINE u8x32 splat(std::uint8_t x) {
  return u8x32{} + x;
}
SEAMTRACK_SIMD_INLINE f32x8 splat(float x) {
  return f32x8{} + x;
}

SEAMTRACK_SIMD_INLINE u8x32 max(u8x32 a, u8x32 b) {
  return a > b ? a : b;
}
SEAMTRACK_SIMD_INLINE u8x32 min(u8x32 a, u8x32 b) {
  return a < b ? a : b;
}
SEAMTRACK_SIMD_INLINE f32x8 max(f32x8 a, f32x8 b) {
  return a > b ? a : b;
}
SEAMTRACK_SIMD_INLINE f32x8 min(f32x8 a, f32x8 b) {
  return a < b ? a : b;
}
// Lane-wise `mask ? a : b`; the mask comes from a comparison.
SEAMTRACK_SIMD_INLINE u8x32 select(m8x32 mask, u8x32 a, u8x32 b) {
  return mask ? a : b;
}
SEAMTRACK_SIMD_INLINE f32x8 select(i32x8 mask, f32x8 a, f32x8 b) {
  return mask ? a : b;
}
// Adds 1 to the lanes set in `mask`.
SEAMTRACK_SIMD_INLINE u8x32 count(u8x32 counter, m8x32 mask) {
  return counter - (u8x32)mask;
}

SEAMTRACK_SIMD_INLINE bool any(m8x32 mask) {
  std::uint64_t q[4];
  std::memcpy(q, &mask, sizeof q);
  return (q[0] | q[1] | q[2] | q[3]) != 0;
}
SEAMTRACK_SIMD_INLINE bool any(i32x8 mask) {
  std::uint64_t q[4];
  std::memcpy(q, &mask, sizeof q);
  return (q[0] | q[1] | q[2] | q[3]) != 0;
}
// The first lane whose mask is set, or -1.
SEAMTRACK_SIMD_INLINE int first_lane(m8x32 mask) {
  std::uint64_t q[4];
  std::memcpy(q, &mask, sizeof q);
  for (int i = 0; i < 4; ++i)
    if (q[i] != 0) return 8 * i + __builtin_ctzll(q[i]) / 8;
  return -1;
}

// Eight of the 32 8-bit lanes as floats: lanes q, q + 4, ..., q + 28 (q in 0..3). Every 4th lane,
// since that takes a shift and a mask where the first eight would take a shuffle; `pack` is the
// inverse, for masks and small integers.
SEAMTRACK_SIMD_INLINE f32x8 to_float(u8x32 v, int q) {
  return __builtin_convertvector(((i32x8)v >> (8 * q)) & 0xFF, f32x8);
}
SEAMTRACK_SIMD_INLINE f32x8 to_float(const std::uint8_t* p, int q) {
  return to_float(load(p), q);
}
// The lane mask of lanes q, q + 4, ... as 8 float-lane masks.
SEAMTRACK_SIMD_INLINE i32x8 widen(m8x32 mask, int q) {
  return ((i32x8)mask << (24 - 8 * q)) >> 24;
}
// Sets lanes q, q + 4, ... of `to` from the low bytes of `v` (whose other bits are 0).
SEAMTRACK_SIMD_INLINE u8x32 pack(u8x32 to, i32x8 v, int q) {
  return to | (u8x32)((v & 0xFF) << (8 * q));
}
SEAMTRACK_SIMD_INLINE m8x32 pack(m8x32 to, i32x8 mask, int q) {
  return to | (m8x32)((mask & 0xFF) << (8 * q));
}
SEAMTRACK_SIMD_INLINE void store(float* p, f32x8 v) {
  std::memcpy(p, &v, sizeof v);
}
// Rounded toward 0.
SEAMTRACK_SIMD_INLINE i32x8 to_int(f32x8 v) {
  return __builtin_convertvector(v, i32x8);
}

// log2(x) for x > 0, to 1.1e-4: x = m 2^e with m in [1, 2), and log2(m) from a quartic in m - 1
// (least-squares fit of the maximum error).
SEAMTRACK_SIMD_INLINE f32x8 approximate_log2(f32x8 x) {
  const i32x8 bits = (i32x8)x;
  const f32x8 e = __builtin_convertvector((bits >> 23) - 127, f32x8);
  const f32x8 t = (f32x8)((bits & 0x007FFFFF) | 0x3F800000) - 1.0f;
  return e + t * (1.43901826f + t * (-0.679986488f + t * (0.325700822f - t * 0.0848386867f)));
}
// The smallest and the largest lane.
SEAMTRACK_SIMD_INLINE float lowest(f32x8 v) {
  const auto half = min(__builtin_shufflevector(v, v, 0, 1, 2, 3, 0, 1, 2, 3),
                        __builtin_shufflevector(v, v, 4, 5, 6, 7, 4, 5, 6, 7));
  const auto quarter = min(half, __builtin_shufflevector(half, half, 2, 3, 0, 1, 6, 7, 4, 5));
  return std::min(quarter[0], quarter[1]);
}
SEAMTRACK_SIMD_INLINE float highest(f32x8 v) {
  return -lowest(-v);
}

}  // namespace seamtrack::sensors::simd
