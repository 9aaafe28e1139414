#include "point_cloud.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "seamtrack/atomic_file.hpp"

namespace seamtrack::cli {
namespace {

// Well-separated colours, one per pass (Tableau 10).
constexpr std::array<std::array<std::uint8_t, 3>, 10> kPalette = {{{31, 119, 180},
                                                                   {255, 127, 14},
                                                                   {44, 160, 44},
                                                                   {214, 39, 40},
                                                                   {148, 103, 189},
                                                                   {140, 86, 75},
                                                                   {227, 119, 194},
                                                                   {127, 127, 127},
                                                                   {188, 189, 34},
                                                                   {23, 190, 207}}};

template <class T>
void append(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // x86-64 and aarch64 are little-endian
  out.append(bytes, sizeof(T));
}

}  // namespace

Status write_ply(const std::filesystem::path& file, const std::vector<CloudPoint>& points) {
  std::string out = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment seamtrack scan\nelement vertex {}\n"
      "property double x\nproperty double y\nproperty double z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property float intensity\nproperty ushort pass\nend_header\n",
      points.size());
  out.reserve(out.size() + points.size() * 33);
  for (const CloudPoint& p : points) {
    append(out, p.position.x());
    append(out, p.position.y());
    append(out, p.position.z());
    for (std::uint8_t c : kPalette[p.pass % kPalette.size()]) append(out, c);
    append(out, p.intensity);
    append(out, p.pass);
  }
  return write_file_atomically(file, out);
}

Status write_depth_png(const std::filesystem::path& file, int width,
                       const std::vector<std::vector<float>>& rows) {
  if (rows.empty() || width <= 0)
    return make_error(ErrorCode::invalid_argument, "no profiles to draw", file.string());
  float lo = INFINITY, hi = -INFINITY;
  for (const auto& row : rows)
    for (float z : row)
      if (std::isfinite(z)) {
        lo = std::min(lo, z);
        hi = std::max(hi, z);
      }
  cv::Mat grey(static_cast<int>(rows.size()), width, CV_8UC1, cv::Scalar(0));
  cv::Mat valid(grey.size(), CV_8UC1, cv::Scalar(0));
  const float scale = hi > lo ? 254.0f / (hi - lo) : 0.0f;
  for (int r = 0; r < grey.rows; ++r)
    for (int c = 0; c < width && c < static_cast<int>(rows[r].size()); ++c)
      if (std::isfinite(rows[r][c])) {
        grey.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(1 + (rows[r][c] - lo) * scale);
        valid.at<std::uint8_t>(r, c) = 255;
      }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), valid == 0);
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", colour, png))
    return make_error(ErrorCode::io, "cannot encode the PNG", file.string());
  return write_file_atomically(
      file, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace seamtrack::cli
