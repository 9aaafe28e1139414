// The extraction's first pass: one row-major read of the image, keeping for every column its
// maximum and in which blocks of rows it occurs (line_extraction.cpp explains what for).
#pragma once

#include <cstdint>
#include <vector>

#include "line_extraction.hpp"

namespace seamtrack::sensors {

struct ColumnMaxima {
  // Rows are taken in blocks of `block_rows` (16 up to 4096 rows; more for taller images, so that
  // a block index fits 8 bits). Per column:
  int block_rows = 16;
  std::vector<std::uint8_t> peak;         // the maximum
  std::vector<std::uint8_t> second;       // the maximum of the blocks other than `first_block`
  std::vector<std::uint8_t> first_block;  // the first block holding `peak`
  std::vector<std::uint8_t> last_block;   // the last block holding `peak`

  [[nodiscard]] int block_begin(int block) const { return block * block_rows; }
  // The first row of `column` in `first_block` holding the maximum.
  [[nodiscard]] int peak_row(const ImageView& image, int column) const;
};

[[nodiscard]] int block_rows_for(int height);

// Fills `maxima` for every column of `image` (width >= 1, height >= 1); reuses its storage.
void find_column_maxima(const ImageView& image, ColumnMaxima& maxima);
// ColumnMaxima::peak_row of columns u0 + lane for the lanes set in `lanes` (u0 + 32 <= width),
// into rows[lane].
void find_peak_rows(const ImageView& image, const ColumnMaxima& maxima, int u0, std::uint32_t lanes,
                    int* rows);

}  // namespace seamtrack::sensors
