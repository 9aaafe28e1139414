// Accuracy against rendered ground truth, and the rules for saturation, reflections and blanks.
#include "line_extraction.hpp"

#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

namespace seamtrack::sensors {
namespace {

struct Stripe {
  double sigma_px = 1.5;
  double peak_dn = 200;
  double offset_rows = 0;  // added to the centre row of every column
};

// A 1280 x 1024 image: background plus noise, and stripes whose pixel values are the Gaussian
// integrated over each pixel (row r covers [r - 0.5, r + 0.5]). True centres vary smoothly and
// sub-pixel from column to column.
class Rendered {
 public:
  Rendered(std::vector<Stripe> stripes, double background, double noise, unsigned seed,
           int width = 1280, int height = 1024)
      : width_(width), height_(height), pixels_(std::size_t(width) * height) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> gauss(0.0, noise);
    for (int u = 0; u < width; ++u) {
      const double centre = true_centre(u);
      for (int r = 0; r < height; ++r) {
        double v = background + (noise > 0 ? gauss(rng) : 0.0);
        for (const Stripe& s : stripes) {
          const double c = centre + s.offset_rows;
          const double k = s.sigma_px * std::sqrt(2.0);
          const double area = 0.5 * (std::erf((r + 0.5 - c) / k) - std::erf((r - 0.5 - c) / k));
          v += s.peak_dn * s.sigma_px * std::sqrt(2 * M_PI) * area;
        }
        pixels_[std::size_t(r) * width + u] =
            static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
      }
    }
  }
  static double true_centre(int u) { return 500.0 + 0.0371 * u + 20.0 * std::sin(u / 50.0); }
  [[nodiscard]] ImageView view() const { return {pixels_.data(), width_, height_, width_}; }

 private:
  int width_, height_;
  std::vector<std::uint8_t> pixels_;
};

struct Accuracy {
  double rms_px = 0;
  std::size_t found = 0;
};

// RMS distance of the extracted centres from the truth; printed with `label` for the record.
Accuracy measure(const char* label, const Rendered& image) {
  const auto points = LineExtractor().extract(image.view());
  double sum = 0;
  for (const auto& p : points)
    sum += std::pow(p.v - Rendered::true_centre(static_cast<int>(p.u)), 2);
  const Accuracy a{points.empty() ? INFINITY : std::sqrt(sum / points.size()), points.size()};
  std::cout << label << ": RMS " << a.rms_px << " px over " << a.found << " columns\n";
  return a;
}

TEST(LineExtractionOptions, DefaultsAreValid) {
  EXPECT_TRUE(LineExtractionOptions{}.validate().ok());
  LineExtractionOptions o;
  o.min_width_px = 0;
  EXPECT_FALSE(o.validate().ok());
}

TEST(LineExtraction, NarrowStripeLowNoiseWithinThreeHundredthsOfAPixel) {
  // sigma 1.5 px, peak 200 DN, background 8 DN, noise sigma 2 DN.
  const Accuracy a = measure("sigma 1.5 px, noise 2 DN", Rendered({{1.5, 200}}, 8, 2, 1));
  EXPECT_EQ(a.found, 1280u);
  EXPECT_LE(a.rms_px, 0.03);
}

TEST(LineExtraction, WideStripeHigherNoiseWithinATenthOfAPixel) {
  // sigma 2.5 px, peak 200 DN, background 8 DN, noise sigma 5 DN.
  const Accuracy a = measure("sigma 2.5 px, noise 5 DN", Rendered({{2.5, 200}}, 8, 5, 2));
  EXPECT_EQ(a.found, 1280u);
  EXPECT_LE(a.rms_px, 0.1);
}

TEST(LineExtraction, NoiselessStripeIsFoundAlmostExactly) {
  const Accuracy a = measure("noiseless (8-bit rounding only)", Rendered({{1.5, 200}}, 8, 0, 3));
  EXPECT_LE(a.rms_px, 0.01);
}

TEST(LineExtraction, BlankColumnsGiveNothing) {
  for (unsigned seed = 10; seed < 14; ++seed) {
    const Rendered blank({}, 8, 5, seed);
    EXPECT_TRUE(LineExtractor().extract(blank.view()).empty()) << "seed " << seed;
  }
}

TEST(LineExtraction, ASaturatedStripeIsCentredOnItsFlatTop) {
  // Twice the sensor's range: the top is clipped at 255 over several rows.
  const Accuracy a = measure("saturated", Rendered({{2.0, 500}}, 8, 2, 4));
  EXPECT_EQ(a.found, 1280u);
  EXPECT_LE(a.rms_px, 0.05);
}

TEST(LineExtraction, TheBrighterStripeWinsOverAWeakerWiderReflection) {
  // A reflection 60 rows below, dimmer (120 DN) but wider, so with more light in total.
  const Accuracy a =
      measure("with a reflection", Rendered({{1.5, 200}, {4.0, 120, 60.0}}, 8, 2, 5));
  EXPECT_EQ(a.found, 1280u);
  EXPECT_LE(a.rms_px, 0.03);  // the main stripe everywhere, never the reflection
}

TEST(LineExtraction, AHotPixelIsNotAStripe) {
  std::vector<std::uint8_t> column(1024, 8);
  column[300] = 255;
  const ImageView view{column.data(), 1, 1024, 1};
  ProfilePoint p;
  EXPECT_FALSE(LineExtractor().extract_column(view, 0, p));
}

TEST(LineExtraction, ReportsPeakAndWidth) {
  const Rendered image({{2.0, 150}}, 10, 0, 6, 4, 1024);
  ProfilePoint p;
  ASSERT_TRUE(LineExtractor().extract_column(image.view(), 2, p));
  EXPECT_EQ(p.u, 2);
  EXPECT_NEAR(p.intensity, 150 * 0.95, 8);  // the pixel-integrated peak is a little lower
  EXPECT_NEAR(p.width_px, 2.3548 * 2.0, 0.5);
}

}  // namespace
}  // namespace seamtrack::sensors
