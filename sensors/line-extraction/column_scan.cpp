#include "column_scan.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace seamtrack::sensors {
namespace {

// The median of a 256-bin histogram holding `count` values.
int histogram_median(const std::array<int, 256>& histogram, int count) {
  int seen = 0;
  for (int v = 0; v < 256; ++v) {
    seen += histogram[v];
    if (2 * seen >= count) return v;
  }
  return 255;
}

struct Candidate {
  int first = 0, last = 0;  // rows above the threshold
  int peak_row = 0;
  int peak = 0;
  double light = 0;  // sum above the background
};

}  // namespace

bool scan_column(const LineExtractionOptions& options, const ImageView& image, int u,
                 ProfilePoint& out) {
  const int rows = image.height;
  if (rows < 3) return false;
  // Background and noise, robustly: the stripe covers a few rows of a thousand.
  std::array<int, 256> histogram{};
  for (int r = 0; r < rows; ++r) ++histogram[image.at(r, u)];
  const int background = histogram_median(histogram, rows);
  std::array<int, 256> deviations{};
  for (int v = 0; v < 256; ++v) deviations[std::abs(v - background)] += histogram[v];
  const double sigma = 1.4826 * std::max(histogram_median(deviations, rows), 1);
  const double threshold =
      background + std::max(options.min_contrast_dn, options.noise_factor * sigma);

  // Candidates: runs of rows above the threshold. The brightest wins; among equally bright
  // (saturated) ones, the one with the most light.
  Candidate best;
  bool found = false;
  for (int r = 0; r < rows;) {
    if (image.at(r, u) <= threshold) {
      ++r;
      continue;
    }
    Candidate c;
    c.first = r;
    for (; r < rows && image.at(r, u) > threshold; ++r) {
      const int v = image.at(r, u);
      c.light += v - background;
      if (v > c.peak) {
        c.peak = v;
        c.peak_row = r;
      }
    }
    c.last = r - 1;
    if (c.last - c.first + 1 < options.min_width_px) continue;
    if (!found || c.peak > best.peak || (c.peak == best.peak && c.light > best.light)) best = c;
    found = true;
  }
  if (!found) return false;

  auto above = [&](int r) { return double(image.at(std::clamp(r, 0, rows - 1), u)) - background; };
  // Coarse centre: the middle of a clipped top, else a Gaussian through the three top pixels.
  double centre = best.peak_row;
  if (best.peak >= options.saturation_dn) {
    int top_last = best.peak_row;
    while (top_last + 1 <= best.last && image.at(top_last + 1, u) >= options.saturation_dn)
      ++top_last;
    centre = 0.5 * (best.peak_row + top_last);
  } else {
    const double a = std::log(std::max(above(best.peak_row - 1), 1.0));
    const double b = std::log(std::max(above(best.peak_row), 1.0));
    const double c = std::log(std::max(above(best.peak_row + 1), 1.0));
    const double curvature = a - 2 * b + c;
    if (curvature < 0) centre += std::clamp(0.5 * (a - c) / curvature, -0.5, 0.5);
  }
  // Width at half height, interpolated between the rows that straddle it.
  const double half = 0.5 * (best.peak - background);
  double low = best.peak_row, high = best.peak_row;
  for (int r = best.peak_row; r > 0; --r)
    if (above(r - 1) < half) {
      low = r - (above(r) - half) / std::max(above(r) - above(r - 1), 1e-9);
      break;
    }
  for (int r = best.peak_row; r < rows - 1; ++r)
    if (above(r + 1) < half) {
      high = r + (above(r) - half) / std::max(above(r) - above(r + 1), 1e-9);
      break;
    }
  const double fwhm = std::max(high - low, 1.0);
  const double window = std::max(2.0, options.window_sigmas * fwhm / 2.3548);

  // Centre of gravity of the light above the background in a window symmetric about the centre
  // (edge rows weighted by how much of them falls inside), recentred twice.
  for (int pass = 0; pass < 3; ++pass) {
    double sum = 0, moment = 0;
    const int r0 = std::max(0, static_cast<int>(std::floor(centre - window - 0.5)));
    const int r1 = std::min(rows - 1, static_cast<int>(std::ceil(centre + window + 0.5)));
    for (int r = r0; r <= r1; ++r) {
      const double inside = std::clamp(window + 0.5 - std::abs(r - centre), 0.0, 1.0);
      const double w = inside * std::max(above(r), 0.0);
      sum += w;
      moment += w * r;
    }
    if (sum <= 0) break;
    centre = moment / sum;
  }
  out = ProfilePoint{static_cast<double>(u), centre, static_cast<float>(best.peak - background),
                     static_cast<float>(fwhm)};
  return true;
}

}  // namespace seamtrack::sensors
