// The V-groove in one profile: the top corners (where each top surface meets its flank), the
// bottom corners (where each flank ends below), the root gap, the groove's width and depth, the
// flank angles, the mismatch (hi-lo) between the two top surfaces, the remaining cross-section,
// and a confidence. Built on the profile-feature core (segments); the algorithm and its rules are
// in README.md. Works on an empty groove and on one partly filled with beads: the bottom is then
// the last layer's surface. Pure: no state, any thread.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "profile_features.hpp"

namespace seamtrack::v_groove {

using profile_features::Point;

struct Options {
  double min_surface_mm = 3.0;          // each top surface seen over at least this length
  double min_depth_mm = 0.5;            // a shallower groove is none
  double max_top_angle_deg = 10.0;      // largest angle between the two top surfaces
  double min_bevel_deg = 5.0;           // a flank's angle from the top surface's normal, at least
  double max_bevel_deg = 75.0;          // and at most
  double expected_bevel_deg = 0;        // the bevel the joint is made with (0: not checked)
  double bevel_tolerance_deg = 8;       // a flank this far off the expected bevel lowers confidence
  double max_corner_distance_mm = 1.5;  // a top corner is at most this far from its surface's end
  std::size_t max_spike_points = 4;     // longest run of spatter removed before segmenting
  profile_features::SegmentOptions segments;
};

struct Groove {
  // Corners, (y, z) in the sensor frame (mm): y along the laser line, z the depth from the head.
  Point top_left = Point::Zero();  // "left" is the smaller y
  Point top_right = Point::Zero();
  Point bottom_left = Point::Zero();
  Point bottom_right = Point::Zero();
  double root_gap_mm = 0;      // the bottom corners apart, along the chord of the top corners
  double width_mm = 0;         // the top corners apart
  double depth_mm = 0;         // the deepest point below the chord
  double left_bevel_deg = 0;   // each flank's angle from its top surface's normal
  double right_bevel_deg = 0;  // (the included angle is their sum)
  double mismatch_mm = 0;      // hi-lo at the groove's centre: + when the right surface is nearer
  double area_mm2 = 0;         // between the chord and the profile (missing data bridged linearly)
  double coverage = 0;         // the part of the width the points cover, 0 .. 1
  double confidence = 0;       // 0 .. 1
  // What is left to fill, across the groove: (lateral, depth) with lateral from the chord's
  // middle (+ towards the right corner) and depth below the chord, from the left top corner
  // (depth 0) to the right one, lateral increasing. The multilayer planner's GrooveSection.
  std::vector<Point> profile;
};

struct Result {
  std::optional<Groove> groove;
  std::string message;  // why there is none, or what lowered the confidence
};

Result detect_groove(std::span<const Point> points, const Options& options);

}  // namespace seamtrack::v_groove
