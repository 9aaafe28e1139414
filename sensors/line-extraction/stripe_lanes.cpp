#include "stripe_lanes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "simd.hpp"

namespace seamtrack::sensors {
namespace {

using namespace simd;
using Lanes = StripeLanes;
constexpr int kLanes = Lanes::kLanes, kRows = Lanes::kRows, kPeak = Lanes::kPeak,
              kReach = Lanes::kReach, kSamples = Lanes::kSamples;

// Batcher's odd-even merge sort of 16 values: 63 compare-exchanges.
struct SortingNetwork {
  std::array<std::array<int, 2>, 63> pairs{};
  int size = 0;
};
constexpr SortingNetwork batcher16() {
  SortingNetwork net;
  for (int p = 1; p < 16; p *= 2)
    for (int k = p; k >= 1; k /= 2)
      for (int j = k % p; j + k < 16; j += 2 * k)
        for (int i = 0; i < k && i + j + k < 16; ++i)
          if ((i + j) / (2 * p) == (i + j + k) / (2 * p))
            net.pairs[net.size++] = {i + j, i + j + k};
  return net;
}
constexpr SortingNetwork kSort16 = batcher16();
static_assert(kSort16.size == 63);

SEAMTRACK_SIMD_INLINE void sort16(u8x32 (&x)[16]) {
#pragma GCC unroll 63
  for (const auto& [a, b] : kSort16.pairs) {
    const u8x32 low = min(x[a], x[b]);
    x[b] = max(x[a], x[b]);
    x[a] = low;
  }
}

// Whether column `column`'s maximum may recur after row `checked_until`, up to which the window
// shows it: ColumnMaxima knows the last block holding it.
bool may_recur(const ColumnMaxima& maxima, int height, int column, int checked_until) {
  const int last = maxima.last_block[column];
  const int last_row = std::min(height, maxima.block_begin(last + 1)) - 1;
  return last != maxima.first_block[column] && last_row > checked_until;
}

}  // namespace

void StripeLanes::clear(const ColumnMaxima& maxima) {
  std::fill(std::begin(used), std::end(used), 0);
  blocks_inside_window = maxima.block_rows <= kReach;
}

bool gather(Lanes& lanes, int lane, const ImageView& image, int column, const ColumnMaxima& maxima,
            int peak_row) {
  const int h = image.height, p = peak_row, first = p - kPeak;
  const bool cut_top = first < 0;
  const bool cut_bottom = first + kRows > h;
  if (cut_top && (cut_bottom || first + kRows + kSamples > h)) return false;
  if (cut_bottom && first - kSamples < 0) return false;
  for (int k = 0; k < kRows; ++k) {
    const int r = first + k;
    lanes.rows[k][lane] = r >= 0 && r < h ? image.at(r, column) : 0;
  }
  for (int i = 0; i < kSamples; ++i) {
    if (cut_top) lanes.rows[i][lane] = image.at(first + kRows + i, column);
    if (cut_bottom) lanes.rows[kRows - kSamples + i][lane] = image.at(first - kSamples + i, column);
  }
  lanes.used[lane] = 0xFF;
  lanes.peak[lane] = maxima.peak[column];
  lanes.second[lane] = maxima.second[column];
  lanes.column[lane] = column;
  lanes.peak_row[lane] = p;
  lanes.may_recur[lane] =
      may_recur(maxima, h, column, cut_bottom ? p + kReach : p + kRows - kPeak - 1);
  return true;
}

// Each lane's rows shift by its offset from the lowest peak row, bit by bit: log2(spread) blends
// per row.
__attribute__((target_clones("avx2", "default"))) void straighten(Lanes& lanes, std::uint32_t used,
                                                                  const ImageView& image, int u0,
                                                                  const ColumnMaxima& maxima,
                                                                  const int* peak_rows) {
  int base = image.height, spread = 0;
  for (int l = 0; l < kLanes; ++l)
    if (used >> l & 1) base = std::min(base, peak_rows[l]);
  alignas(32) std::uint8_t offsets[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    offsets[l] = (used >> l & 1) ? static_cast<std::uint8_t>(peak_rows[l] - base) : 0;
    spread = std::max<int>(spread, offsets[l]);
  }
  const int bits = spread == 0 ? 0 : 32 - __builtin_clz(static_cast<unsigned>(spread));
  alignas(32) std::uint8_t t[kRows + kLanes][kLanes];
  for (int k = 0; k < kRows + (1 << bits) - 1; ++k) {
    const int r = std::min(image.height - 1, base - kPeak + k);  // rows past pmax + 23: unused
    store(t[k], load(image.data + r * image.stride + u0));
  }
  const u8x32 offset = load(offsets);
  for (int j = bits - 1; j >= 0; --j) {
    const int s = 1 << j;
    const m8x32 take = (offset & splat(static_cast<std::uint8_t>(s))) != 0;
    std::uint8_t(*to)[kLanes] = j == 0 ? lanes.rows : t;  // the last shift lands in the window
    for (int k = 0; k < kRows + s - 1; ++k) store(to[k], select(take, load(t[k + s]), load(t[k])));
  }
  if (bits == 0) std::memcpy(lanes.rows, t, sizeof lanes.rows);
  std::memcpy(lanes.peak, maxima.peak.data() + u0, kLanes);
  std::memcpy(lanes.second, maxima.second.data() + u0, kLanes);
  std::memcpy(lanes.peak_row, peak_rows, sizeof lanes.peak_row);
  for (int l = 0; l < kLanes; ++l) {
    lanes.used[l] = (used >> l & 1) ? 0xFF : 0;
    lanes.column[l] = u0 + l;
    lanes.may_recur[l] = may_recur(maxima, image.height, u0 + l, peak_rows[l] + kRows - kPeak - 1);
  }
}

__attribute__((target_clones("avx2", "default"))) void measure(Lanes& lanes,
                                                               const LineExtractionOptions& o) {
  // 1. Background and noise: the lower median of the 16 samples, and that of their absolute
  // deviations from it. The deviations of the sorted samples below and above the median are two
  // sorted lists, so their 8th smallest is min over i of max(i-th of one, (8-i)-th of the other).
  u8x32 x[16];
  for (int i = 0; i < kSamples; ++i) {
    x[i] = load(lanes.rows[i]);
    x[kSamples + i] = load(lanes.rows[kRows - kSamples + i]);
  }
  sort16(x);
  const u8x32 background = x[7];
  u8x32 mad = x[15] - background;
  for (int i = 1; i < 8; ++i) mad = min(mad, max(background - x[8 - i], x[15 - i] - background));
  mad = min(mad, background - x[0]);

  // 2. The threshold: a stripe's pixels are brighter than it (at least `limit`).
  const u8x32 peak = load(lanes.peak);
  u8x32 limit{};
  m8x32 live{};
  for (int q = 0; q < 4; ++q) {
    const f32x8 sigma = 1.4826f * max(to_float(mad, q), splat(1.0f));
    const f32x8 threshold =
        to_float(background, q) + max(splat(static_cast<float>(o.min_contrast_dn)),
                                      static_cast<float>(o.noise_factor) * sigma);
    live = pack(live, widen((m8x32)load(lanes.used), q) & (to_float(peak, q) > threshold), q);
    limit = pack(limit, to_int(min(threshold, splat(254.0f))) + 1, q);
  }
  std::memset(lanes.outcome, 0, sizeof lanes.outcome);  // Outcome::none
  if (!any(live)) return;

  // 3. Walking up from the peak row: the run of rows above the threshold (`up` rows), which
  // must end in the measuring range; after it, the peak value again (a second peak as bright);
  // within it, a clipped top (`top` rows after the peak row); and the rows straddling half the
  // peak's height (the last one at or above it `inner_up`, the first below `outer_up`,
  // `steps_up` rows after the peak row).
  const u8x32 saturated = splat(static_cast<std::uint8_t>(o.saturation_dn));
  const u8x32 half = (peak >> 1) + (background >> 1) + ((peak | background) & 1);  // ceil of mean
  u8x32 up{}, top{}, steps_up{}, inner_up = peak, outer_up{};
  m8x32 open_up = live, tie{}, flat = live & (peak >= saturated), crossing_up = live;
  int k = kPeak + 1;
  for (; k <= kPeak + kReach && any(open_up | crossing_up | flat); ++k) {
    const u8x32 v = load(lanes.rows[k]);
    up = count(up, open_up &= v >= limit);
    top = count(top, flat &= open_up & (v >= saturated));
    const m8x32 crossed = crossing_up & (v < half);
    outer_up = select(crossed, v, outer_up);
    crossing_up &= ~crossed;
    steps_up = count(steps_up, crossing_up);
    inner_up = select(crossing_up, v, inner_up);
    tie |= ~open_up & (v == peak);
  }
  for (; k < kRows; ++k) tie |= ~open_up & (load(lanes.rows[k]) == peak);
  // ... and down, where only the run and the half-height matter.
  u8x32 down{}, steps_down{}, inner_down = peak, outer_down{};
  m8x32 open_down = live, crossing_down = live;
  for (int k = kPeak - 1; k >= kPeak - kReach && any(open_down | crossing_down); --k) {
    const u8x32 v = load(lanes.rows[k]);
    down = count(down, open_down &= v >= limit);
    const m8x32 crossed = crossing_down & (v < half);
    outer_down = select(crossed, v, outer_down);
    crossing_down &= ~crossed;
    steps_down = count(steps_down, crossing_down);
    inner_down = select(crossing_down, v, inner_down);
  }

  // 4. Which lanes the window cannot decide (the exact scan), which are too narrow to be a
  // stripe (a hot pixel), which to measure.
  const m8x32 recurs = (m8x32)load(lanes.may_recur) != 0;
  const m8x32 exact = live & (open_up | open_down | tie | recurs | crossing_up | crossing_down);
  const u8x32 min_width = splat(static_cast<std::uint8_t>(std::min(o.min_width_px, 255)));
  const m8x32 narrow = live & ~exact & (up + down + 1 < min_width);
  m8x32 measured = live & ~exact & ~narrow, unsure = exact;
  // A hot pixel hides a stripe only if some pixel elsewhere passes the threshold: in the window,
  // or in another block of rows.
  if (any(narrow)) {
    m8x32 other = (load(lanes.second) >= limit);
    if (!lanes.blocks_inside_window) other = ~m8x32{};
    u8x32 distance = splat(static_cast<std::uint8_t>(kReach));  // from the peak row
    for (int k = kPeak - kReach; k <= kPeak + kReach; ++k) {
      const m8x32 outside = k > kPeak ? up < distance : down < distance;
      other |= outside & (load(lanes.rows[k]) >= limit);
      distance = k < kPeak ? distance - 1 : distance + 1;
    }
    unsure |= narrow & other;
  }

  // 5. In floats, the four sets of 8 lanes side by side (independent chains for the CPU to
  // overlap): the coarse centre, the width, the centre of gravity. Rows relative to the peak.
  i32x8 ok[4];
  f32x8 bg[4], c[4], fwhm[4], reach[4];
  for (int q = 0; q < 4; ++q) {
    ok[q] = widen(measured, q);
    bg[q] = to_float(background, q);
    const f32x8 height = to_float(peak, q) - bg[q];
    auto above = [&](int k) SEAMTRACK_SIMD_LAMBDA { return to_float(lanes.rows[k], q) - bg[q]; };
    // The middle of a clipped top, else a Gaussian through the three top pixels (a parabola
    // through their logarithms). It only seeds the centre of gravity, which moves it by a few
    // hundredths of a pixel, so logarithms to 1e-4 do.
    const f32x8 a = approximate_log2(max(above(kPeak - 1), splat(1.0f))),
                b = approximate_log2(max(height, splat(1.0f))),
                d = approximate_log2(max(above(kPeak + 1), splat(1.0f)));
    const f32x8 curvature = a - 2.0f * b + d;
    const f32x8 offset = min(max(0.5f * (a - d) / curvature, splat(-0.5f)), splat(0.5f));
    c[q] = select(widen(peak >= saturated, q), 0.5f * to_float(top, q),
                  select(curvature < 0, offset, f32x8{}));
    // Width at half height, interpolated between the rows that straddle it.
    const f32x8 half_height = 0.5f * height;
    auto crossing = [&](u8x32 inner, u8x32 outer) SEAMTRACK_SIMD_LAMBDA {
      const f32x8 in = to_float(inner, q) - bg[q], out = to_float(outer, q) - bg[q];
      return (in - half_height) / max(in - out, splat(1e-9f));
    };
    const f32x8 low = -to_float(steps_down, q) - crossing(inner_down, outer_down);
    const f32x8 high = to_float(steps_up, q) + crossing(inner_up, outer_up);
    fwhm[q] = max(high - low, splat(1.0f));
    // Half-width of the window, plus the partial edge row.
    reach[q] = max(splat(2.0f), static_cast<float>(o.window_sigmas / 2.3548) * fwhm[q]) + 0.5f;
  }
  // Centre of gravity of the light above the background in a window symmetric about the centre
  // (edge rows weighted by how much of them falls inside), recentred twice. Inside the window the
  // weight is 1, so a pass needs only running sums of light (and light times row) at the rows
  // inside its edges, and the two edge rows: for each lane picked among the few rows on which
  // the lanes' edges fall. Light is an integer (a pixel minus an integer background), so the
  // running sums are exact.
  struct Row {
    f32x8 light, below, moment_below;  // sums over the filled rows below this one
  };
  Row table[2 * kReach + 1][4];  // rows -kReach .. kReach, filled as needed
  int filled_lo = 0, filled_hi = -1;
  auto light_at = [&](int x, int q) SEAMTRACK_SIMD_LAMBDA {
    return max(to_float(lanes.rows[kPeak + x], q) - bg[q], f32x8{});
  };
  auto fill_up = [&]() SEAMTRACK_SIMD_LAMBDA {
    const int x = ++filled_hi;
    for (int q = 0; q < 4; ++q) {
      Row& r = table[x + kReach][q];
      r.light = light_at(x, q);
      if (x == filled_lo) {
        r.below = r.moment_below = f32x8{};
      } else {
        const Row& prev = table[x - 1 + kReach][q];
        r.below = prev.below + prev.light;
        r.moment_below = prev.moment_below + prev.light * static_cast<float>(x - 1);
      }
    }
  };
  auto fill_down = [&]() SEAMTRACK_SIMD_LAMBDA {
    const int x = --filled_lo;
    for (int q = 0; q < 4; ++q) {
      Row& r = table[x + kReach][q];
      const Row& next = table[x + 1 + kReach][q];
      r.light = light_at(x, q);
      r.below = next.below - r.light;
      r.moment_below = next.moment_below - r.light * static_cast<float>(x);
    }
  };
  const f32x8 none_lo = splat(1e9f), none_hi = splat(-1e9f);
  for (int pass = 0; pass < 3; ++pass) {
    // The window (lo, hi): first row a = floor(lo) + 1 weighs a - lo, last b = ceil(hi) - 1
    // weighs hi - b, those between 1.
    f32x8 lo[4], hi[4], a[4], b[4], a_min = none_lo, a_max = none_hi, b_min = none_lo,
                                    b_max = none_hi;
    bool any_ok = false;
    for (int q = 0; q < 4; ++q) {
      lo[q] = c[q] - reach[q];
      hi[q] = c[q] + reach[q];
      ok[q] &= (lo[q] >= -kReach - 1) & (hi[q] <= kReach + 1);  // inside the measuring range
      any_ok |= any(ok[q]);
      a[q] = __builtin_convertvector(to_int(lo[q] + 64.0f) - 63, f32x8);
      b[q] = -__builtin_convertvector(to_int(64.0f - hi[q]) - 63, f32x8);
      a_min = min(a_min, select(ok[q], a[q], none_lo));
      a_max = max(a_max, select(ok[q], a[q], none_hi));
      b_min = min(b_min, select(ok[q], b[q], none_lo));
      b_max = max(b_max, select(ok[q], b[q], none_hi));
    }
    if (!any_ok) break;
    const int a0 = static_cast<int>(lowest(a_min)), a1 = static_cast<int>(highest(a_max));
    const int b0 = static_cast<int>(lowest(b_min)), b1 = static_cast<int>(highest(b_max));
    if (filled_hi < filled_lo) {  // the first pass
      filled_lo = a0;
      filled_hi = a0 - 1;
      fill_up();
    }
    while (filled_lo > a0) fill_down();
    while (filled_hi < b1) fill_up();
    for (int q = 0; q < 4; ++q) {
      f32x8 light_a{}, below_a{}, moment_a{}, light_b{}, below_b{}, moment_b{};
      for (int k = a0; k <= a1; ++k) {  // a < b, so row a + 1 is filled
        const i32x8 here = a[q] == static_cast<float>(k);
        light_a = select(here, table[k + kReach][q].light, light_a);
        below_a = select(here, table[k + 1 + kReach][q].below, below_a);
        moment_a = select(here, table[k + 1 + kReach][q].moment_below, moment_a);
      }
      for (int k = b0; k <= b1; ++k) {
        const i32x8 here = b[q] == static_cast<float>(k);
        light_b = select(here, table[k + kReach][q].light, light_b);
        below_b = select(here, table[k + kReach][q].below, below_b);
        moment_b = select(here, table[k + kReach][q].moment_below, moment_b);
      }
      const f32x8 edge_a = (a[q] - lo[q]) * light_a, edge_b = (hi[q] - b[q]) * light_b;
      const f32x8 sum = edge_a + (below_b - below_a) + edge_b;
      const f32x8 moment = edge_a * a[q] + (moment_b - moment_a) + edge_b * b[q];
      c[q] = select(ok[q] & (sum > 0), moment / sum, c[q]);
    }
  }
  m8x32 measured_ok{};
  for (int q = 0; q < 4; ++q) {
    measured_ok = pack(measured_ok, ok[q], q);
    store(lanes.centre + 8 * q, c[q]);
    store(lanes.width + 8 * q, fwhm[q]);
  }
  unsure |= measured & ~measured_ok;

  // 6. Out.
  alignas(32) std::uint8_t outcome[kLanes];
  store(outcome, select(unsure, splat(static_cast<std::uint8_t>(Lanes::Outcome::exact)),
                        select(measured_ok, splat(static_cast<std::uint8_t>(Lanes::Outcome::point)),
                               u8x32{})));
  static_assert(sizeof(Lanes::Outcome) == 1);
  std::memcpy(lanes.outcome, outcome, sizeof outcome);
  store(lanes.background, background);
}

}  // namespace seamtrack::sensors
