// Accuracy against rendered ground truth, and the rules for saturation, reflections and blanks;
// the fast path against the exact scan, borders, odd widths and strides, threads.
#include "line_extraction.hpp"

#include <cmath>
#include <cstring>
#include <iostream>
#include <thread>

#include <gtest/gtest.h>

#include "column_scan.hpp"
#include "stripe_render.hpp"

namespace seamtrack::sensors {
namespace {

struct Accuracy {
  double rms_px = 0;
  std::size_t found = 0;
};

// RMS distance of the extracted centres from the truth (`offset_rows` from the first stripe's);
// printed with `label` for the record.
Accuracy measure(const char* label, const RenderedStripes& image, double offset_rows = 0) {
  const auto points = LineExtractor().extract(image.view());
  double sum = 0;
  for (const auto& p : points)
    sum += std::pow(p.v - offset_rows - image.true_centre(static_cast<int>(p.u)), 2);
  const Accuracy a{points.empty() ? INFINITY : std::sqrt(sum / points.size()), points.size()};
  std::cout << label << ": RMS " << a.rms_px << " px over " << a.found << " columns\n";
  return a;
}

void expect_same(const std::vector<ProfilePoint>& a, const std::vector<ProfilePoint>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].u, b[i].u);
    EXPECT_EQ(a[i].v, b[i].v) << "column " << a[i].u;
    EXPECT_EQ(a[i].intensity, b[i].intensity) << "column " << a[i].u;
    EXPECT_EQ(a[i].width_px, b[i].width_px) << "column " << a[i].u;
  }
}

// A copy of columns [0, width) of `image` with rows `stride` bytes apart, the padding bright (a
// read past the width would show).
struct Repacked {
  std::vector<std::uint8_t> pixels;
  ImageView view;
  Repacked(const ImageView& image, int width, int stride)
      : pixels(std::size_t(stride) * image.height, 255) {
    for (int r = 0; r < image.height; ++r)
      std::memcpy(&pixels[std::size_t(r) * stride], image.data + r * image.stride, width);
    view = {pixels.data(), width, image.height, stride};
  }
};

TEST(LineExtractionOptions, DefaultsAreValid) {
  EXPECT_TRUE(LineExtractionOptions{}.validate().ok());
  LineExtractionOptions o;
  o.min_width_px = 0;
  EXPECT_FALSE(o.validate().ok());
}

TEST(LineExtraction, NarrowStripeLowNoiseWithinThreeHundredthsOfAPixel) {
  // sigma 1.5 px, peak 200 DN, background 8 DN, noise sigma 2 DN.
  const Accuracy a = measure("sigma 1.5 px, noise 2 DN", RenderedStripes({{1.5, 200}}, 8, 2, 1));
  EXPECT_EQ(a.found, 1280u);
  EXPECT_LE(a.rms_px, 0.03);
}

TEST(LineExtraction, WideStripeHigherNoiseWithinATenthOfAPixel) {
  // sigma 2.5 px, peak 200 DN, background 8 DN, noise sigma 5 DN.
  const Accuracy a = measure("sigma 2.5 px, noise 5 DN", RenderedStripes({{2.5, 200}}, 8, 5, 2));
  EXPECT_EQ(a.found, 1280u);
  EXPECT_LE(a.rms_px, 0.1);
}

TEST(LineExtraction, NoiselessStripeIsFoundAlmostExactly) {
  const Accuracy a =
      measure("noiseless (8-bit rounding only)", RenderedStripes({{1.5, 200}}, 8, 0, 3));
  EXPECT_LE(a.rms_px, 0.01);
}

TEST(LineExtraction, BlankColumnsGiveNothing) {
  for (unsigned seed = 10; seed < 14; ++seed) {
    const RenderedStripes blank({}, 8, 5, seed);
    EXPECT_TRUE(LineExtractor().extract(blank.view()).empty()) << "seed " << seed;
  }
}

TEST(LineExtraction, ASaturatedStripeIsCentredOnItsFlatTop) {
  // Twice the sensor's range: the top is clipped at 255 over several rows.
  const Accuracy a = measure("saturated", RenderedStripes({{2.0, 500}}, 8, 2, 4));
  EXPECT_EQ(a.found, 1280u);
  EXPECT_LE(a.rms_px, 0.05);
}

TEST(LineExtraction, TheBrighterStripeWinsOverAWeakerWiderReflection) {
  // A reflection 60 rows below, dimmer (120 DN) but wider, so with more light in total.
  const Accuracy a =
      measure("with a reflection", RenderedStripes({{1.5, 200}, {4.0, 120, 60.0}}, 8, 2, 5));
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
  const RenderedStripes image({{2.0, 150}}, 10, 0, 6, 4, 1024);
  ProfilePoint p;
  ASSERT_TRUE(LineExtractor().extract_column(image.view(), 2, p));
  EXPECT_EQ(p.u, 2);
  EXPECT_NEAR(p.intensity, 150 * 0.95, 8);  // the pixel-integrated peak is a little lower
  EXPECT_NEAR(p.width_px, 2.3548 * 2.0, 0.5);
}

TEST(LineExtraction, TheStorageReusingOverloadGivesTheSamePoints) {
  const RenderedStripes image({{1.5, 200}}, 8, 2, 21);
  const RenderedStripes other({{2.5, 150}}, 8, 5, 22);
  const LineExtractor extractor;
  std::vector<ProfilePoint> out = extractor.extract(other.view());  // stale contents
  extractor.extract(image.view(), out);
  expect_same(out, extractor.extract(image.view()));
}

TEST(LineExtraction, OneColumnGivesThePointOfTheWholeImage) {
  const RenderedStripes image({{1.5, 200}, {4.0, 120, 60.0}}, 8, 2, 23, 256);
  const LineExtractor extractor;
  const auto points = extractor.extract(image.view());
  ASSERT_EQ(points.size(), 256u);
  for (const ProfilePoint& p : points) {
    ProfilePoint q;
    ASSERT_TRUE(extractor.extract_column(image.view(), static_cast<int>(p.u), q));
    expect_same({p}, {q});
  }
}

TEST(LineExtraction, TheFastPathAgreesWithTheExactScan) {
  // The fast path takes the background from 16 rows near the peak, the exact scan from the whole
  // column: the centres differ by the noise of that difference only.
  const RenderedStripes image({{1.5, 200}}, 8, 2, 24);
  double sum = 0;
  int n = 0;
  for (const ProfilePoint& p : LineExtractor().extract(image.view())) {
    ProfilePoint q;
    ASSERT_TRUE(scan_column({}, image.view(), static_cast<int>(p.u), q));
    sum += std::pow(p.v - q.v, 2);
    ++n;
  }
  EXPECT_EQ(n, 1280);
  EXPECT_LE(std::sqrt(sum / n), 0.005);
}

TEST(LineExtraction, AStripeNearTheTopOrBottomRowIsMeasuredAsWell) {
  // 256 columns whose centres span rows 3.7 .. 38 (then 983.7 .. 1018): windows cut by the
  // border, background samples from the other side.
  const Accuracy top =
      measure("near the top", RenderedStripes({{1.5, 200}}, 8, 2, 25, 256, 1024, -485));
  EXPECT_EQ(top.found, 256u);
  EXPECT_LE(top.rms_px, 0.03);
  const Accuracy bottom =
      measure("near the bottom", RenderedStripes({{1.5, 200}}, 8, 2, 26, 256, 1024, 495));
  EXPECT_EQ(bottom.found, 256u);
  EXPECT_LE(bottom.rms_px, 0.03);
}

TEST(LineExtraction, OddWidthsAndStridesGiveTheSamePointsAsTheFullImage) {
  const RenderedStripes image({{1.5, 200}}, 8, 2, 27);
  const LineExtractor extractor;
  const auto full = extractor.extract(image.view());
  for (const auto& [width, stride] :
       {std::pair{1001, 1280}, {1001, 1003}, {77, 83}, {33, 40}, {31, 31}, {5, 7}, {1, 1}}) {
    SCOPED_TRACE(testing::Message() << "width " << width << ", stride " << stride);
    const Repacked copy(image.view(), width, stride);
    const std::vector<ProfilePoint> expected(full.begin(), full.begin() + width);
    expect_same(extractor.extract(copy.view), expected);
  }
}

TEST(LineExtraction, ABottomUpViewGivesTheMirroredCentres) {
  // A negative stride: the same pixels, rows counted from the bottom. The window is symmetric, so
  // the centres mirror exactly, except where the top is two equal pixels: the first of them from
  // the top is not the first from the bottom, so the centre of gravity starts elsewhere.
  const RenderedStripes image({{1.5, 200}}, 8, 2, 32);
  const ImageView v = image.view();
  const ImageView flipped{v.data + std::ptrdiff_t(v.height - 1) * v.stride, v.width, v.height,
                          -v.stride};
  const auto points = LineExtractor().extract(v);
  const auto mirrored = LineExtractor().extract(flipped);
  ASSERT_EQ(points.size(), mirrored.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int u = static_cast<int>(points[i].u), r = static_cast<int>(std::lround(points[i].v));
    const bool flat_top = v.at(r, u) == v.at(r - 1, u) || v.at(r, u) == v.at(r + 1, u);
    EXPECT_NEAR(mirrored[i].v, v.height - 1 - points[i].v, flat_top ? 0.02 : 1e-6)
        << "column " << u;
  }
}

TEST(LineExtraction, AmongSaturatedStripesTheOneWithMostLightWins) {
  // Both clipped at 255, so equally bright; the one 60 rows below is wider: more light.
  const Accuracy a =
      measure("two saturated", RenderedStripes({{2.0, 500}, {3.0, 500, 60.0}}, 8, 2, 28), 60.0);
  EXPECT_EQ(a.found, 1280u);
  EXPECT_LE(a.rms_px, 0.05);
}

TEST(LineExtraction, AHotPixelDoesNotHideADimmerStripe) {
  // A hot pixel at row 300, a stripe of sigma 1.5 px and 100 DN at row 600.
  std::vector<std::uint8_t> column(1024, 8);
  column[300] = 255;
  for (int r = 596; r <= 604; ++r)
    column[r] =
        static_cast<std::uint8_t>(std::lround(8 + 100 * std::exp(-(r - 600) * (r - 600) / 4.5)));
  ProfilePoint p;
  ASSERT_TRUE(LineExtractor().extract_column({column.data(), 1, 1024, 1}, 0, p));
  EXPECT_NEAR(p.v, 600, 0.05);
}

TEST(LineExtraction, AStripeWiderThanTheWindowIsMeasuredByTheExactScan) {
  const Accuracy a = measure("sigma 6 px", RenderedStripes({{6.0, 200}}, 8, 2, 29));
  EXPECT_EQ(a.found, 1280u);
  EXPECT_LE(a.rms_px, 0.1);
}

TEST(LineExtraction, ATallImageUsesLargerRowBlocks) {
  // Over 4096 rows the blocks of pass 1 grow beyond 16 rows.
  const RenderedStripes image({{1.5, 200}}, 8, 2, 30, 64, 6000, 3000);
  const Accuracy a = measure("6000 rows", image);
  EXPECT_EQ(a.found, 64u);
  EXPECT_LE(a.rms_px, 0.03);
}

TEST(LineExtraction, ThreadsExtractingAtOnceGetTheSamePoints) {
  const RenderedStripes image({{1.5, 200}}, 8, 2, 31);
  const LineExtractor extractor;
  const auto expected = extractor.extract(image.view());
  std::vector<std::vector<ProfilePoint>> got(4);
  std::vector<std::thread> threads;
  for (auto& points : got)
    threads.emplace_back([&] {
      for (int i = 0; i < 20; ++i) extractor.extract(image.view(), points);
    });
  for (auto& t : threads) t.join();
  for (const auto& points : got) expect_same(points, expected);
}

}  // namespace
}  // namespace seamtrack::sensors
