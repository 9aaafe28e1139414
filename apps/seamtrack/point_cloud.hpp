// Measured 3D points and the files made of them: a binary PLY (readable by Open3D, MeshLab,
// CloudCompare) and a depth image per pass.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "seamtrack/error.hpp"

namespace seamtrack::cli {

struct CloudPoint {
  Eigen::Vector3d position;  // mm
  float intensity = 0;       // stripe peak, DN
  std::uint16_t pass = 0;    // which scan pass (pose) measured it
};

// binary_little_endian PLY: double x, y, z; uchar red, green, blue (a colour per pass); float
// intensity; ushort pass. Written atomically.
Status write_ply(const std::filesystem::path& file, const std::vector<CloudPoint>& points);

// A depth image: one row per profile, one column per image column, the depth Z_S (mm) or NaN
// where nothing was measured, as a colour PNG (turbo colour map, near = blue, far = red, black =
// no data) scaled to the pass's own depth range.
Status write_depth_png(const std::filesystem::path& file, int width,
                       const std::vector<std::vector<float>>& rows);

}  // namespace seamtrack::cli
