#include "column_maxima.hpp"

#include <algorithm>

#include "simd.hpp"

namespace seamtrack::sensors {
namespace {

using simd::m8x32;
using simd::u8x32;

struct Running {
  std::uint8_t* peak;
  std::uint8_t* second;
  std::uint8_t* first;
  std::uint8_t* last;
};

// Folds block `b`'s maximum `m` of one column into its running statistics.
void fold(const Running& s, int column, std::uint8_t m, std::uint8_t b) {
  std::uint8_t& peak = s.peak[column];
  s.second[column] = m > peak ? peak : std::max(s.second[column], m);
  if (m > peak) s.first[column] = b;
  if (m >= peak) s.last[column] = b;
  peak = std::max(peak, m);
}

// The same for 32 columns from `u`; lanes set in `keep` are left alone.
SEAMTRACK_SIMD_INLINE void fold(const Running& s, int u, u8x32 m, u8x32 b, m8x32 keep) {
  using namespace simd;
  const u8x32 peak = load(s.peak + u), second = load(s.second + u);
  const m8x32 higher = (m > peak) & ~keep, reaches = (m >= peak) & ~keep;
  store(s.second + u, select(keep, second, select(higher, peak, max(second, m))));
  store(s.first + u, select(higher, b, load(s.first + u)));
  store(s.last + u, select(reaches, b, load(s.last + u)));
  store(s.peak + u, select(keep, peak, max(peak, m)));
}

SEAMTRACK_SIMD_INLINE u8x32 block_max(const std::uint8_t* p, std::ptrdiff_t stride, int rows) {
  u8x32 m = simd::load(p);
  for (int r = 1; r < rows; ++r) m = simd::max(m, simd::load(p += stride));
  return m;
}

Running prepare(ColumnMaxima& maxima, int width, int height) {
  maxima.block_rows = block_rows_for(height);
  for (auto* v : {&maxima.peak, &maxima.second, &maxima.first_block, &maxima.last_block})
    v->assign(static_cast<std::size_t>(width), 0);
  return {maxima.peak.data(), maxima.second.data(), maxima.first_block.data(),
          maxima.last_block.data()};
}

}  // namespace

int block_rows_for(int height) {
  return std::max(16, (height + 255) / 256);
}

int ColumnMaxima::peak_row(const ImageView& image, int column) const {
  const int u = column;
  const int begin = block_begin(first_block[u]), end = std::min(image.height, begin + block_rows);
  for (int r = begin; r < end; ++r)
    if (image.at(r, u) == peak[u]) return r;
  return begin;  // not reached: the block holds the maximum
}

// Blocks of rows, and within each 64 columns at a time (one cache line per row) with the block's
// maxima in registers. Reading 16 rows at once is more streams than the hardware prefetcher
// follows, so each row is prefetched twice: two lines ahead into L1 (what a row needs next), and
// its line in the next block of rows (20 KB ahead at 1280 columns) into L2, early enough to hide
// a busy host's memory latency; and the rows are unrolled (no counter, compare and branch per
// row). Measured against a plain read of the same frames, frame by frame on a shared host: 0.96
// to 1.29 times its time with the first prefetch alone, 0.87 to 1.14 with both and the unrolling.
__attribute__((target_clones("avx2", "default"))) void find_column_maxima(const ImageView& image,
                                                                          ColumnMaxima& maxima) {
  using namespace simd;
  const int w = image.width, h = image.height;
  const Running s = prepare(maxima, w, h);
  const int br = maxima.block_rows;
  const std::ptrdiff_t stride = image.stride;
  const u8x32 lane = {0,  1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 14, 15,
                      16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31};
  const m8x32 none{};
  for (int b = 0, r0 = 0; r0 < h; ++b, r0 += br) {
    const int rows = std::min(br, h - r0);
    const std::uint8_t* base = image.data + r0 * stride;
    if (w < 32) {  // too narrow for a vector
      for (int u = 0; u < w; ++u) {
        std::uint8_t m = 0;
        for (int r = 0; r < rows; ++r) m = std::max(m, base[r * stride + u]);
        fold(s, u, m, static_cast<std::uint8_t>(b));
      }
      continue;
    }
    const u8x32 index = splat(static_cast<std::uint8_t>(b));
    const std::ptrdiff_t ahead = r0 + br < h ? br * stride : 0;  // to the row in the next block
    int u = 0;
    for (; u + 64 <= w; u += 64) {
      const std::uint8_t* p = base + u;
      u8x32 m0 = load(p), m1 = load(p + 32);
      __builtin_prefetch(p + ahead, 0, 2);  // locality 2: into L2 (PREFETCHT1)
#pragma GCC unroll 16
      for (int r = 1; r < rows; ++r) {
        p += stride;
        __builtin_prefetch(p + 128);
        __builtin_prefetch(p + ahead, 0, 2);
        m0 = max(m0, load(p));
        m1 = max(m1, load(p + 32));
      }
      fold(s, u, m0, index, none);
      fold(s, u + 32, m1, index, none);
    }
    for (; u + 32 <= w; u += 32) fold(s, u, block_max(base + u, stride, rows), index, none);
    if (u < w) {  // the last columns, in a vector overlapping columns already done
      const int v = w - 32;
      const m8x32 keep = lane < splat(static_cast<std::uint8_t>(u - v));
      fold(s, v, block_max(base + v, stride, rows), index, keep);
    }
  }
}

// The lanes' blocks are read one distinct block at a time: across 32 neighbouring columns a stripe
// crosses few blocks.
__attribute__((target_clones("avx2", "default"))) void find_peak_rows(const ImageView& image,
                                                                      const ColumnMaxima& maxima,
                                                                      int u0, std::uint32_t lanes,
                                                                      int* rows) {
  using namespace simd;
  if (maxima.block_rows > 256) {  // offsets in a block would not fit 8 bits
    for (int l = 0; l < 32; ++l)
      if (lanes >> l & 1) rows[l] = maxima.peak_row(image, u0 + l);
    return;
  }
  alignas(32) std::uint8_t wanted[32], offsets[32];
  for (int l = 0; l < 32; ++l) wanted[l] = (lanes >> l & 1) ? 0xFF : 0;
  const std::uint8_t* first_block = maxima.first_block.data() + u0;
  const u8x32 peak = load(maxima.peak.data() + u0), block = load(first_block);
  m8x32 pending = (m8x32)load(wanted);
  u8x32 offset{};
  for (int l; (l = first_lane(pending)) >= 0;) {
    const m8x32 in_block = pending & (block == splat(first_block[l]));
    const int begin = maxima.block_begin(first_block[l]);
    const int end = std::min(image.height, begin + maxima.block_rows);
    m8x32 found{};
    u8x32 row{};  // from `begin`
    for (int r = begin; r < end; ++r, row += 1) {
      const m8x32 hit = in_block & ~found & (load(image.data + r * image.stride + u0) == peak);
      offset = select(hit, row, offset);
      found |= hit;
    }
    pending &= ~in_block;
  }
  store(offsets, offset);
  for (int l = 0; l < 32; ++l)
    if (lanes >> l & 1) rows[l] = maxima.block_begin(first_block[l]) + offsets[l];
}

}  // namespace seamtrack::sensors
