// lap-seam: the detector plugin of the lap joint (lap_seam_detector.hpp). One "lap-edge" feature
// per profile where the upper sheet's edge is found: its point in the base frame (when the scan
// has poses and parameters; else in the sensor frame), its confidence, and the measures y_mm and
// z_mm (sensor frame), normal_x/_y/_z (the upper sheet's normal towards the head, in the point's
// frame), step_height_mm, gap_mm, inclination_deg, from_face, candidates, edge_coverage.
#include <cmath>
#include <numbers>
#include <vector>

#include "head_optics.hpp"
#include "lap_seam_detector.hpp"
#include "scan_profiles.hpp"
#include "seamtrack/sdk.hpp"

namespace {

using namespace seamtrack;
namespace pf = profile_features;

const lap_seam::Options kDefaults{};

constexpr ParamSpec kParams[] = {
    param::number("thickness_mm", "mm", 2.0, {0.0, 50.0},
                  "the upper sheet's nominal thickness: the gap is the step minus this; a step "
                  "much thinner lowers the confidence (0: not checked)"),
    param::number("min_step_mm", "mm", 0.5, {0.05, 50.0}, "smallest step that is a sheet edge"),
    param::number("max_step_mm", "mm", 8.0, {0.1, 100.0}, "largest step that is a sheet edge"),
    param::number("max_angle_deg", "deg", 12.0, {0.5, 45.0},
                  "largest angle between the two sheets' surfaces"),
    param::number("max_span_mm", "mm", 4.0, {0.1, 50.0},
                  "missing data (shadow, the edge's face) allowed across the step"),
    param::number("min_surface_mm", "mm", 3.0, {0.5, 100.0},
                  "each sheet must be seen over at least this length"),
    param::number("tolerance_mm", "mm", 0.12, {0.01, 2.0},
                  "largest distance of a point from its surface's line (about 3x the noise)"),
    param::number("min_confidence", "", 0.0, {0.0, 1.0},
                  "edges below this confidence are not reported"),
};

class LapSeamDetector final : public Detector {
 public:
  Status on_configure(const ParamSet& params) override {
    auto thickness = params.get_number("thickness_mm");
    auto min_step = params.get_number("min_step_mm");
    auto max_step = params.get_number("max_step_mm");
    auto max_angle = params.get_number("max_angle_deg");
    auto max_span = params.get_number("max_span_mm");
    auto min_surface = params.get_number("min_surface_mm");
    auto tolerance = params.get_number("tolerance_mm");
    auto min_confidence = params.get_number("min_confidence");
    if (Status s = first_error(thickness, min_step, max_step, max_angle, max_span, min_surface,
                               tolerance, min_confidence);
        !s)
      return s;
    if (*max_step <= *min_step)
      return make_error(
          ErrorCode::invalid_argument,
          fmt::format("max_step_mm ({}) must exceed min_step_mm ({})", *max_step, *min_step));
    options_ = kDefaults;
    options_.thickness_mm = *thickness;
    options_.min_step_mm = *min_step;
    options_.max_step_mm = *max_step;
    options_.max_angle_deg = *max_angle;
    options_.max_span_mm = *max_span;
    options_.min_surface_mm = *min_surface;
    options_.segments.tolerance_mm = *tolerance;
    min_confidence_ = *min_confidence;
    return {};
  }

  Result<Detection> detect(const Scan& scan) override {
    Detection detection;
    pf::DetectionTally tally;
    // The head's geometry for the edge's parallax, when the scan has its parameters.
    const std::optional<lap_seam::Optics> optics =
        scan.parameters ? std::optional(lap_seam::optics_of(*scan.parameters)) : std::nullopt;
    for (std::size_t k = 0; k < scan.profiles.size(); ++k) {
      if (Status s = pf::sensor_points(scan, k, "lap-seam", points_, &intensity_); !s)
        return s.error();
      const lap_seam::Result r =
          lap_seam::detect_lap_edge(points_, options_, intensity_, optics ? &*optics : nullptr);
      if (!r.edge) {
        tally.last_reason = r.message;
        continue;
      }
      const lap_seam::LapEdge& e = *r.edge;
      if (e.confidence < min_confidence_) {
        ++tally.low;
        tally.last_reason = r.message;
        continue;
      }
      ++tally.found;
      Feature f;
      f.type = "lap-edge";
      f.profile_index = k;
      f.point = pf::feature_point(scan, k, e.edge);
      f.confidence = e.confidence;
      // The upper sheet's normal in the laser plane, towards the head (−Z_S), in the point's
      // frame: path teaching makes it square to the seam.
      const double incline = e.inclination_deg * std::numbers::pi / 180;
      Eigen::Vector3d normal(0, -std::sin(incline), std::cos(incline));
      if (normal.z() > 0) normal = -normal;
      normal = pf::feature_direction(scan, k, normal);
      f.measures = {{"y_mm", e.edge.x()},
                    {"normal_x", normal.x()},
                    {"normal_y", normal.y()},
                    {"normal_z", normal.z()},
                    {"z_mm", e.edge.y()},
                    {"step_height_mm", e.step_height_mm},
                    {"gap_mm", e.gap_mm},
                    {"inclination_deg", e.inclination_deg},
                    {"from_face", e.from_face ? 1.0 : 0.0},
                    {"candidates", static_cast<double>(e.candidates)},
                    {"edge_coverage", e.edge_coverage}};
      detection.features.push_back(std::move(f));
    }
    detection.message = tally.message("lap edge", scan, min_confidence_);
    return detection;
  }

 private:
  lap_seam::Options options_;
  double min_confidence_ = 0;
  std::vector<pf::Point> points_;
  std::vector<float> intensity_;
};

}  // namespace

SEAMTRACK_PLUGIN(LapSeamDetector, "lap-seam", "1.0.0", "seamtrack",
                 "lap joint: the upper sheet's edge point, step height, gap, inclination and a "
                 "confidence per profile",
                 kParams)
