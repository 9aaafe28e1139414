// Rendered laser stripes with known sub-pixel centres: the ground truth of the extraction's tests
// and of its benchmark (extraction_bench.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "line_extraction.hpp"

namespace seamtrack::sensors {

struct Stripe {
  double sigma_px = 1.5;
  double peak_dn = 200;
  double offset_rows = 0;  // added to the centre row of every column
};

// An 8-bit image: background plus Gaussian noise, and stripes whose pixel values are the
// Gaussian integrated over each pixel (row r covers [r - 0.5, r + 0.5]), rounded and clipped to
// 0..255. True centres vary smoothly and sub-pixel from column to column (true_centre).
class RenderedStripes {
 public:
  RenderedStripes(std::vector<Stripe> stripes, double background, double noise, unsigned seed,
                  int width = 1280, int height = 1024, double centre_shift = 0)
      : width_(width), height_(height), shift_(centre_shift), pixels_(std::size_t(width) * height) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0.0, noise);
    for (int u = 0; u < width; ++u) {
      const double centre = true_centre(u);
      for (int r = 0; r < height; ++r) {
        double v = background + (noise > 0 ? gauss(rng) : 0.0);
        for (const Stripe& s : stripes) {
          const double c = centre + s.offset_rows;
          if (std::abs(r - c) > 12 * s.sigma_px) continue;  // adds nothing a double can hold
          const double k = s.sigma_px * std::sqrt(2.0);
          const double area = 0.5 * (std::erf((r + 0.5 - c) / k) - std::erf((r - 0.5 - c) / k));
          v += s.peak_dn * s.sigma_px * std::sqrt(2 * M_PI) * area;
        }
        pixels_[std::size_t(r) * width + u] =
            static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
    }
  }

  // The first stripe's centre in column u (before its offset_rows).
  [[nodiscard]] double true_centre(int u) const {
    return 500.0 + shift_ + 0.0371 * u + 20.0 * std::sin(u / 50.0);
  }
  [[nodiscard]] ImageView view() const { return {pixels_.data(), width_, height_, width_}; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }

 private:
  int width_, height_;
  double shift_;
  std::vector<std::uint8_t> pixels_;
};

}  // namespace seamtrack::sensors
