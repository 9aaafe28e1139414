// The extraction's second pass: the stripe in up to 32 columns at once ("lanes"), each measured in
// a window of rows centred on the column's brightest pixel. Steps and rules: README.md.
#pragma once

#include <cstdint>

#include "column_maxima.hpp"
#include "line_extraction.hpp"

namespace seamtrack::sensors {

struct StripeLanes {
  static constexpr int kLanes = 32;
  static constexpr int kRows = 49;    // window rows per lane
  static constexpr int kPeak = 24;    // where the column's brightest pixel sits in the window
  static constexpr int kReach = 16;   // the stripe is measured in rows kPeak +- kReach
  static constexpr int kSamples = 8;  // background rows at either end: [0, 8) and [41, 49)

  // How a lane ended: no stripe, a point, or a case for the exact whole-column scan (a second
  // peak as bright, a stripe too wide for the window, ...).
  enum class Outcome : std::uint8_t { none, point, exact };

  // --- inputs, per lane
  // rows[k][lane]: the column's row peak_row - kPeak + k (0 outside the image), except that a
  // window cut by the image's top (bottom) border takes its first (last) kSamples background rows
  // from beyond its other end.
  alignas(32) std::uint8_t rows[kRows][kLanes];
  alignas(32) std::uint8_t peak[kLanes];    // the column's maximum: rows[kPeak]
  alignas(32) std::uint8_t second[kLanes];  // ColumnMaxima::second
  alignas(32) std::uint8_t used[kLanes];    // 0xFF for lanes holding a column
  // 1 where the maximum may recur further down the column than the window shows.
  alignas(32) std::uint8_t may_recur[kLanes];
  int column[kLanes];
  int peak_row[kLanes];
  // The block of rows holding each peak lies inside the window (ColumnMaxima::block_rows <= 16),
  // so `second` covers every row outside it.
  bool blocks_inside_window = true;

  // --- outputs, per used lane
  Outcome outcome[kLanes];
  [[nodiscard]] ProfilePoint point(int lane) const {  // where outcome is point
    const int i = slot(lane);
    return {static_cast<double>(column[lane]), peak_row[lane] + static_cast<double>(centre[i]),
            static_cast<float>(peak[lane] - background[lane]), width[i]};
  }
  // measure() works on floats 8 lanes at a time, lanes q, q + 4, ..., q + 28 together
  // (simd::to_float): lane l's float results are at slot(l).
  static constexpr int slot(int lane) { return lane % 4 * 8 + lane / 4; }
  alignas(32) float centre[kLanes];  // rows from peak_row, at slot(lane)
  alignas(32) float width[kLanes];   // FWHM, at slot(lane)
  alignas(32) std::uint8_t background[kLanes];

  void clear(const ColumnMaxima& maxima);
};

// Lane `lane` <- column `column` of `image`, row by row; `peak_row` is its brightest pixel.
// False when the image is too short for the window: that column needs the exact scan.
bool gather(StripeLanes& lanes, int lane, const ImageView& image, int column,
            const ColumnMaxima& maxima, int peak_row);
// Lanes set in `used` <- columns u0 + lane, one vector per row, each lane's rows shifted by its
// peak row's offset from the lowest: their peak rows must lie within 31 rows, their windows
// inside the image.
void straighten(StripeLanes& lanes, std::uint32_t used, const ImageView& image, int u0,
                const ColumnMaxima& maxima, const int* peak_rows);

// Measures every used lane into `outcome` (and point()).
void measure(StripeLanes& lanes, const LineExtractionOptions& options);

}  // namespace seamtrack::sensors
