// The drawing and number helpers of the report figures (OpenCV), shared by the calibration report
// and the validation plots. Internal to the report library.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration_report.hpp"
#include "seamtrack/atomic_file.hpp"

namespace seamtrack::report::plot {

namespace fs = std::filesystem;

// ---- numbers
// -------------------------------------------------------------------------------------

// Linear interpolation between the order statistics of `sorted` (non-empty, ascending).
inline double quantile(const std::vector<double>& sorted, double p) {
  const double h = p * double(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (h - double(i)) * (sorted[i + 1] - sorted[i]);
}

inline AxisStats statistics(const std::vector<double>& values) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  if (values.empty()) return {nan, nan, nan, nan};
  double sum = 0;
  for (double v : values) sum += v;
  const double mean = sum / double(values.size());
  double squares = 0;
  for (double v : values) squares += (v - mean) * (v - mean);
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  return {mean, values.size() > 1 ? std::sqrt(squares / double(values.size() - 1)) : 0.0, *lo, *hi};
}

inline std::vector<double> axis_values(const std::vector<Eigen::Vector3d>& points, int axis) {
  std::vector<double> values;
  values.reserve(points.size());
  for (const Eigen::Vector3d& p : points) values.push_back(p[axis]);
  return values;
}

// Fixed decimals without "-0.0000" for a value that rounds to zero; "n/a" for NaN.
inline std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0;
  return fmt::format("{:.{}f}", v, decimals);
}

// ---- drawing
// -------------------------------------------------------------------------------------

inline cv::Scalar bgr(Rgb c) {
  return {double(c.b), double(c.g), double(c.r)};
}
const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kMuted(90, 90, 90);
const cv::Scalar kGrid(228, 228, 228);
const cv::Scalar kWhite(255, 255, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTitleScale = 0.6;
constexpr double kLabelScale = 0.45;

// The Hershey fonts are ASCII only: "σ" is drawn as strokes, the rest of a text by putText.
constexpr std::string_view kSigma = "\xCF\x83";

inline cv::Size text_size(const std::string& s, double scale) {
  int baseline = 0;
  return cv::getTextSize(s, kFont, scale, 1, &baseline);
}

inline int sigma_radius(double scale) {
  return std::max(2, static_cast<int>(std::lround(text_size("o", scale).height / 3.0)));
}
inline int sigma_width(double scale) {
  return 3 * sigma_radius(scale) + 4;
}

// The runs of `s` between its sigmas.
inline std::vector<std::string> runs_of(std::string_view s) {
  std::vector<std::string> runs;
  for (std::size_t at; (at = s.find(kSigma)) != std::string_view::npos;
       s.remove_prefix(at + kSigma.size()))
    runs.emplace_back(s.substr(0, at));
  runs.emplace_back(s);
  return runs;
}

inline int text_width(std::string_view s, double scale) {
  const std::vector<std::string> runs = runs_of(s);
  int w = static_cast<int>(runs.size() - 1) * sigma_width(scale);
  for (const std::string& run : runs) w += text_size(run, scale).width;
  return w;
}

enum class Anchor { left, centre, right };

// `at` is the left, centre or right end of the baseline.
inline void draw_text(cv::Mat& img, std::string_view s, cv::Point at, double scale,
                      cv::Scalar colour, Anchor anchor = Anchor::left) {
  const int w = text_width(s, scale);
  int x = at.x - (anchor == Anchor::centre ? w / 2 : anchor == Anchor::right ? w : 0);
  const std::vector<std::string> runs = runs_of(s);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (i > 0) {  // an x-height circle with a stroke from its top to the right
      const int r = sigma_radius(scale);
      const cv::Point centre(x + 1 + r, at.y - r);
      cv::circle(img, centre, r, colour, 1, cv::LINE_AA);
      cv::line(img, {centre.x, at.y - 2 * r}, {centre.x + 2 * r + 1, at.y - 2 * r}, colour, 1,
               cv::LINE_AA);
      x += sigma_width(scale);
    }
    cv::putText(img, runs[i], {x, at.y}, kFont, scale, colour, 1, cv::LINE_AA);
    x += text_size(runs[i], scale).width;
  }
}

inline void dashed_line(cv::Mat& img, cv::Point from, cv::Point to, cv::Scalar colour,
                        int thickness) {
  constexpr double dash = 8, gap = 5;
  const cv::Point2d d = cv::Point2d(to - from);
  const double length = std::hypot(d.x, d.y);
  if (length < 1) return;
  const cv::Point2d unit = d / length;
  for (double s = 0; s < length; s += dash + gap) {
    const double e = std::min(length, s + dash);
    cv::line(img, cv::Point2d(from) + unit * s, cv::Point2d(from) + unit * e, colour, thickness,
             cv::LINE_AA);
  }
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `ticks` ticks over `span`.
inline double tick_step(double span, int ticks) {
  const double raw = span / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0})
    if (raw <= f * p * (1 + 1e-9)) return f * p;
  return 10 * p;
}

inline int tick_decimals(double step) {
  return std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
}

// A plot area and the data ranges it shows.
struct Axes {
  cv::Rect area;
  double x_lo, x_hi, y_lo, y_hi;
  [[nodiscard]] int px(double x) const {
    return area.x + static_cast<int>(std::lround((x - x_lo) / (x_hi - x_lo) * area.width));
  }
  [[nodiscard]] int py(double y) const {
    return area.y + area.height -
           static_cast<int>(std::lround((y - y_lo) / (y_hi - y_lo) * area.height));
  }
};

// Horizontal grid lines and tick labels on the left, with the axis name above them.
inline void draw_y_axis(cv::Mat& img, const Axes& ax, double step, std::string_view name) {
  const int decimals = tick_decimals(step);
  for (double t = std::ceil(ax.y_lo / step) * step; t <= ax.y_hi + 1e-9 * step; t += step) {
    const int y = ax.py(t);
    cv::line(img, {ax.area.x, y}, {ax.area.br().x - 1, y}, kGrid, 1);
    cv::line(img, {ax.area.x - 5, y}, {ax.area.x, y}, kInk, 1);
    draw_text(img, fixed(t, decimals), {ax.area.x - 8, y + 5}, kLabelScale, kInk, Anchor::right);
  }
  draw_text(img, name, {12, ax.area.y - 12}, kLabelScale, kInk);
}

inline void draw_x_axis(cv::Mat& img, const Axes& ax, double step, std::string_view name) {
  const int decimals = tick_decimals(step);
  const int bottom = ax.area.br().y;
  for (double t = std::ceil(ax.x_lo / step) * step; t <= ax.x_hi + 1e-9 * step; t += step) {
    const int x = ax.px(t);
    cv::line(img, {x, bottom}, {x, bottom + 5}, kInk, 1);
    draw_text(img, fixed(t, decimals), {x, bottom + 22}, kLabelScale, kInk, Anchor::centre);
  }
  draw_text(img, name, {ax.area.x + ax.area.width / 2, bottom + 48}, kLabelScale, kInk,
            Anchor::centre);
}

inline void draw_frame(cv::Mat& img, const Axes& ax) {
  cv::rectangle(img, ax.area, kMuted, 1);
}

inline cv::Rect plot_area(int width, int height) {
  constexpr int left = 76, right = 24, top = 64, bottom = 64;
  return {left, top, width - left - right, height - top - bottom};
}

inline Status check_size(FigureSize size, const fs::path& file) {
  if (size.width < 320 || size.height < 240)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("figure size {} x {} is too small: at least 320 x 240 pixels",
                                  size.width, size.height),
                      file.string());
  return {};
}

inline Status write_png(const fs::path& file, const cv::Mat& image) {
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", image, png))
    return make_error(ErrorCode::io, "cannot encode the PNG", file.string());
  return write_file_atomically(
      file, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace seamtrack::report::plot
