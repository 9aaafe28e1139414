// The head's optics for the lap-seam detector (lap_seam::Optics) from measurement-model
// parameters: each laser-plane point's image column, the laser's apex and the camera's centre.
// Inline on the SDK's measurement model (the plugin and its tests link it), so that the detection
// core itself needs only Eigen.
#pragma once

#include <optional>

#include "lap_seam_detector.hpp"
#include "seamtrack/model.hpp"

namespace seamtrack::lap_seam {

inline Optics optics_of(const model::Parameters& p) {
  Optics o;
  o.column = [p](const Point& yz) -> std::optional<double> {
    const auto pixel = model::image_point(p, Eigen::Vector3d(0, yz.x(), yz.y()));
    if (!pixel) return std::nullopt;
    return pixel->x();
  };
  const Eigen::Vector3d laser = model::laser_origin_in_sensor(p);
  const Eigen::Vector3d camera = model::camera_centre_in_sensor(p);
  o.laser = {laser.y(), laser.z()};
  o.camera = {camera.y(), camera.z()};
  return o;
}

}  // namespace seamtrack::lap_seam
