// v-groove: the detector plugin of the V-groove (v_groove_detector.hpp). One "v-groove" feature
// per profile where the groove is found: its root point (the middle of the bottom corners) in the
// base frame (when the scan has poses and parameters; else in the sensor frame), its confidence,
// and the measures root_gap_mm, width_mm, depth_mm, left_bevel_deg, right_bevel_deg,
// included_angle_deg, mismatch_mm, area_mm2, coverage, and the corners in the sensor frame
// (top_left_y_mm, top_left_z_mm, top_right_…, bottom_left_…, bottom_right_…).
#include <cmath>
#include <vector>

#include "scan_profiles.hpp"
#include "seamtrack/sdk.hpp"
#include "v_groove_detector.hpp"

namespace {

using namespace seamtrack;
namespace pf = profile_features;

const v_groove::Options kDefaults{};

constexpr ParamSpec kParams[] = {
    param::number("min_surface_mm", "mm", 3.0, {0.5, 100.0},
                  "each top surface must be seen over at least this length"),
    param::number("min_depth_mm", "mm", 0.5, {0.05, 100.0}, "a shallower groove is none"),
    param::number("max_top_angle_deg", "deg", 10.0, {0.5, 45.0},
                  "largest angle between the two top surfaces"),
    param::number("expected_bevel_deg", "deg", 0.0, {0.0, 75.0},
                  "the joint's bevel (half the included angle); a flank far from it lowers the "
                  "confidence (0: not checked)"),
    param::number("tolerance_mm", "mm", 0.12, {0.01, 2.0},
                  "largest distance of a point from its surface's line (about 3x the noise)"),
    param::number("min_confidence", "", 0.0, {0.0, 1.0},
                  "grooves below this confidence are not reported"),
};

class VGrooveDetector final : public Detector {
 public:
  Status on_configure(const ParamSet& params) override {
    auto min_surface = params.get_number("min_surface_mm");
    auto min_depth = params.get_number("min_depth_mm");
    auto max_top_angle = params.get_number("max_top_angle_deg");
    auto bevel = params.get_number("expected_bevel_deg");
    auto tolerance = params.get_number("tolerance_mm");
    auto min_confidence = params.get_number("min_confidence");
    if (Status s =
            first_error(min_surface, min_depth, max_top_angle, bevel, tolerance, min_confidence);
        !s)
      return s;
    options_ = kDefaults;
    options_.min_surface_mm = *min_surface;
    options_.min_depth_mm = *min_depth;
    options_.max_top_angle_deg = *max_top_angle;
    options_.expected_bevel_deg = *bevel;
    options_.segments.tolerance_mm = *tolerance;
    min_confidence_ = *min_confidence;
    return {};
  }

  Result<Detection> detect(const Scan& scan) override {
    Detection detection;
    pf::DetectionTally tally;
    for (std::size_t k = 0; k < scan.profiles.size(); ++k) {
      if (Status s = pf::sensor_points(scan, k, "v-groove", points_); !s) return s.error();
      const v_groove::Result r = v_groove::detect_groove(points_, options_);
      if (!r.groove) {
        tally.last_reason = r.message;
        continue;
      }
      const v_groove::Groove& g = *r.groove;
      if (g.confidence < min_confidence_) {
        ++tally.low;
        tally.last_reason = r.message;
        continue;
      }
      ++tally.found;
      Feature f;
      f.type = "v-groove";
      f.profile_index = k;
      const pf::Point root = 0.5 * (g.bottom_left + g.bottom_right);
      f.point = pf::feature_point(scan, k, root);
      f.confidence = g.confidence;
      f.measures = {{"root_gap_mm", g.root_gap_mm},
                    {"width_mm", g.width_mm},
                    {"depth_mm", g.depth_mm},
                    {"left_bevel_deg", g.left_bevel_deg},
                    {"right_bevel_deg", g.right_bevel_deg},
                    {"included_angle_deg", g.left_bevel_deg + g.right_bevel_deg},
                    {"mismatch_mm", g.mismatch_mm},
                    {"area_mm2", g.area_mm2},
                    {"coverage", g.coverage},
                    {"y_mm", root.x()},
                    {"z_mm", root.y()}};
      const std::pair<const char*, pf::Point> corners[] = {{"top_left", g.top_left},
                                                           {"top_right", g.top_right},
                                                           {"bottom_left", g.bottom_left},
                                                           {"bottom_right", g.bottom_right}};
      for (const auto& [name, at] : corners) {
        f.measures[std::string(name) + "_y_mm"] = at.x();
        f.measures[std::string(name) + "_z_mm"] = at.y();
      }
      detection.features.push_back(std::move(f));
    }
    detection.message = tally.message("v-groove", scan, min_confidence_);
    return detection;
  }

 private:
  v_groove::Options options_;
  double min_confidence_ = 0;
  std::vector<pf::Point> points_;
};

}  // namespace

SEAMTRACK_PLUGIN(VGrooveDetector, "v-groove", "1.0.0", "seamtrack",
                 "V-groove: root gap, width, depth, bevels, corners, mismatch (hi-lo), remaining "
                 "cross-section and a confidence per profile",
                 kParams)
