// Laser-line extraction, shared by every profilometer plugin: for each image column, the sub-pixel
// row of the laser stripe's centre, or nothing. The algorithm and its measured accuracy are in
// README.md next to this file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "seamtrack/error.hpp"
#include "seamtrack/profile.hpp"

namespace seamtrack::sensors {

// An 8-bit monochrome image in memory (not owned): rows of `width` pixels, `stride` bytes apart.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;
  [[nodiscard]] std::uint8_t at(int row, int column) const { return data[row * stride + column]; }
};

struct LineExtractionOptions {
  // A stripe must rise this far above the column's background (a median: of 16 rows near the
  // column's brightest pixel, or of the whole column where the exact scan decides; README), and
  // above noise_factor times the noise (from the median absolute deviation), whichever is more.
  double min_contrast_dn = 20.0;
  double noise_factor = 6.0;
  // ... over at least this many consecutive rows (a single hot pixel is not a stripe).
  int min_width_px = 2;
  // Pixels at or above this value are saturated: the centre of a clipped peak comes from the
  // middle of its flat top, not from its (meaningless) maximum.
  int saturation_dn = 255;
  // The centre of gravity is taken over +- window_sigmas standard deviations of the stripe, the
  // stripe's width being measured in each column (at half its height).
  double window_sigmas = 3.0;

  [[nodiscard]] Status validate() const;
};

// Per column: the winner among the candidate stripes (README: the brightest; among equally bright
// ones, several saturated, the one with the most light above the background), as a ProfilePoint
// with u the column, v the centre row, intensity the peak above the background, width_px the FWHM.
// Points come in column order. Thread-safe: each thread has its own working memory.
class LineExtractor {
 public:
  explicit LineExtractor(LineExtractionOptions options = {});  // options must validate
  [[nodiscard]] std::vector<ProfilePoint> extract(const ImageView& image) const;
  // The same into `out` (cleared first), reusing its storage: no allocation per frame once warm.
  void extract(const ImageView& image, std::vector<ProfilePoint>& out) const;

  // One column, the same point extract() gives for it; false when it holds no stripe.
  bool extract_column(const ImageView& image, int column, ProfilePoint& out) const;

 private:
  LineExtractionOptions options_;
};

}  // namespace seamtrack::sensors
