// The lap joint in one profile: the upper sheet's edge point (y, z in the sensor frame), the step
// height, the gap between the sheets, the upper sheet's inclination and a confidence. Built on
// the profile-feature core (segments and steps); the algorithm and its rules are in README.md.
// Pure: no state, any thread.
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>

#include "profile_features.hpp"

namespace seamtrack::lap_seam {

using profile_features::Point;

struct Options {
  double thickness_mm = 2.0;    // the upper sheet's nominal thickness: gap = step − thickness
  double min_step_mm = 0.5;     // smaller steps are not a sheet edge
  double max_step_mm = 8.0;     // nor are larger ones
  double max_angle_deg = 12.0;  // largest angle between the two sheets' surfaces
  double max_span_mm = 4.0;     // missing data (shadow, the edge's face) allowed across the step
  double min_surface_mm = 3.0;  // each sheet seen over at least this length
  std::size_t max_spike_points = 4;  // longest run of spatter removed before segmenting
  profile_features::SegmentOptions segments;
};

struct LapEdge {
  Point edge = Point::Zero();  // (y, z), sensor frame, mm
  double step_height_mm = 0;   // the edge's distance from the lower sheet's surface
  double gap_mm = 0;           // step − thickness, at least 0
  double inclination_deg = 0;  // the upper sheet's slope in the sensor frame (0: square to Z_S)
  double confidence = 0;       // 0 .. 1
  bool upper_on_negative_y = true;  // which side of the edge the upper sheet lies on
  bool from_face = false;           // the edge is where the upper surface meets the edge's own face
  double edge_coverage = -1;        // the part of the last column the upper sheet covers, from its
                                    // brightness (-1: not measured)
  std::size_t candidates = 0;  // steps that could be the edge; another seen about as well lowers
                               // the confidence
};

struct Result {
  std::optional<LapEdge> edge;
  std::string message;  // why there is none, or what lowered the confidence
};

// The head's geometry in the laser plane (sensor frame y, z), for the parallax at the edge: where
// a point falls in the camera's columns, and where the laser's apex and the camera's centre are
// (the camera's projected along X_S, the seam's direction). Without it the lower sheet's dark
// part is taken to end at the edge's own column place.
struct Optics {
  std::function<std::optional<double>(const Point&)> column;  // (y, z) -> image column u, px
  Point laser = Point::Zero();
  Point camera = Point::Zero();
};

// `intensity`, when given, is each point's stripe peak (ProfilePoint::intensity), in the points'
// order: the upper sheet's last column, lit in proportion to the part of it the sheet covers,
// then places the edge within that column.
Result detect_lap_edge(std::span<const Point> points, const Options& options,
                       std::span<const float> intensity = {}, const Optics* optics = nullptr);

}  // namespace seamtrack::lap_seam
