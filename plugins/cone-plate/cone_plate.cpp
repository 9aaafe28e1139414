// cone-plate: the detector plugin of the cone-hole reference plate (cone_detector.hpp). One
// feature per hole-like region of a scan: "cone-centre" for the indexed reference points,
// "rejected-cone" for the others, with the reason in the message and as a measure.
#include <list>
#include <memory>
#include <utility>

#include "cone_detector.hpp"
#include "seamtrack/sdk.hpp"
#include "seamtrack/world/scene.hpp"

namespace {

using namespace seamtrack;
using cone_plate::DetectorOptions;

constexpr DetectorOptions kDefaults{};

constexpr ParamSpec kParams[] = {
    param::required(param::string("plate", "", "",
                                  "the reference plate: a built-in scene name (cone-plate-small, "
                                  "cone-plate-large) or the path of a plate file")),
    param::number("threshold_mm", "mm", kDefaults.threshold_mm, {0.0, 5.0},
                  "depth below the top surface that makes a hole point; 0: six times the "
                  "surface's noise, within 0.03 mm and 30 % of a cone's depth"),
    param::integer("min_wall_points", "", kDefaults.min_wall_points, {6, 100000},
                   "fewest measured wall points for a cone to count"),
    param::number("max_fit_rms_mm", "mm", kDefaults.max_fit_rms_mm, {0.0, 5.0},
                  "worst cone fit accepted; 0: four times the surface's noise, at least 0.02 mm"),
    param::number("grid_tolerance", "rasters", kDefaults.grid_tolerance, {0.05, 0.5},
                  "largest distance of a centre from its grid node"),
    param::number("size_tolerance", "", kDefaults.size_tolerance, {0.01, 0.5},
                  "largest relative deviation of a fitted diameter from the plate file's"),
    param::boolean("ring_height", kDefaults.ring_height,
                   "each cone centre's height from the ring of top surface around its hole; "
                   "false: from the plane of the whole scan"),
    param::boolean("reuse_segmentation", true,
                   "a scan seen before (re-detection with refined parameters) is re-measured on "
                   "its earlier segmentation instead of segmented again (several times faster)"),
};

// A scan's identity for the segmentation cache: its sizes, every pose, and a sample of its
// points. Re-detection passes the same scan again; another scan differs in its poses.
std::uint64_t fingerprint(const Scan& scan) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto mix = [&h](const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) h = (h ^ bytes[i]) * 0x100000001b3ULL;
  };
  const std::size_t profiles = scan.profiles.size();
  mix(&profiles, sizeof profiles);
  for (const TimedPose& pose : scan.poses) {
    const std::int64_t t = pose.time.ns();
    mix(&t, sizeof t);
    mix(pose.pose.translation().data(), 3 * sizeof(double));
  }
  for (const Profile& profile : scan.profiles) {
    const std::size_t n = profile.points.size();
    mix(&n, sizeof n);
    for (std::size_t k = 0; k < n; k += 64) mix(&profile.points[k], 2 * sizeof(double));
  }
  return h;
}

class ConePlateDetector final : public Detector {
 public:
  Status on_configure(const ParamSet& params) override {
    auto plate = params.get_string("plate");
    auto threshold = params.get_number("threshold_mm");
    auto min_points = params.get_integer("min_wall_points");
    auto max_rms = params.get_number("max_fit_rms_mm");
    auto grid = params.get_number("grid_tolerance");
    auto size = params.get_number("size_tolerance");
    auto reuse = params.get_bool("reuse_segmentation");
    auto ring = params.get_bool("ring_height");
    if (Status s = first_error(plate, threshold, min_points, max_rms, grid, size, reuse, ring); !s)
      return s;
    reuse_segmentation_ = *reuse;
    segmentations_.clear();
    auto scene = world::load_scene(*plate);
    if (!scene) return scene.error();
    plate_ = std::dynamic_pointer_cast<const world::ConePlate>(*scene);
    if (!plate_)
      return make_error(
          ErrorCode::invalid_argument,
          fmt::format("`{}` is a {} scene, not a cone plate", *plate, (*scene)->kind()));
    options_.threshold_mm = *threshold;
    options_.min_wall_points = static_cast<int>(*min_points);
    options_.max_fit_rms_mm = *max_rms;
    options_.grid_tolerance = *grid;
    options_.size_tolerance = *size;
    options_.ring_height = *ring;
    log().info("plate `{}`: {} x {} holes on a {} mm raster", plate_->name(),
               plate_->hole_count().x(), plate_->hole_count().y(), plate_->raster_mm());
    return {};
  }

  Result<Detection> detect(const Scan& scan) override {
    if (!scan.parameters)
      return make_error(ErrorCode::invalid_argument,
                        "the cone detector needs the scan's measurement-model parameters (for "
                        "the hand-eye and the inverse model)");
    const cone_plate::ScanDetection found = detect_or_redetect(scan);
    Detection detection;
    detection.message = found.message;
    for (const cone_plate::DetectedHole& hole : found.holes) {
      Feature f;
      const bool indexed = hole.verdict == cone_plate::Verdict::indexed;
      f.type = indexed ? "cone-centre" : "rejected-cone";
      f.profile_index = static_cast<std::size_t>(std::max(0.0, hole.profile));
      f.point = hole.centre_base;
      f.confidence = indexed ? 1.0 : 0.0;
      f.measures = {{"verdict", static_cast<double>(hole.verdict)},
                    {"diameter_mm", hole.diameter_mm},
                    {"fit_rms_mm", hole.fit_rms_mm},
                    {"wall_points", hole.wall_points},
                    {"large", hole.large ? 1.0 : 0.0},
                    {"surface_sigma_mm", found.surface_sigma_mm}};
      if (indexed || hole.verdict >= cone_plate::Verdict::off_grid) {
        f.measures["hole_i"] = hole.i;
        f.measures["hole_j"] = hole.j;
        f.measures["grid_offset_mm"] = hole.grid_offset_mm;
      }
      if (indexed) {
        f.measures["profile"] = hole.profile;
        f.measures["u_px"] = hole.u_px;
        f.measures["v_px"] = hole.v_px;
        f.measures["reference_x_mm"] = hole.reference_mm.x();
        f.measures["reference_y_mm"] = hole.reference_mm.y();
        f.measures["reference_z_mm"] = hole.reference_mm.z();
      }
      detection.features.push_back(std::move(f));
    }
    return detection;
  }

 private:
  // A scan seen before is re-measured on its segmentation (the most recent kScansKept kept).
  cone_plate::ScanDetection detect_or_redetect(const Scan& scan) {
    if (!reuse_segmentation_) return detect_cones(*plate_, scan, *scan.parameters, options_);
    const std::uint64_t id = fingerprint(scan);
    for (auto it = segmentations_.begin(); it != segmentations_.end(); ++it) {
      if (it->first != id) continue;
      segmentations_.splice(segmentations_.begin(), segmentations_, it);  // most recent first
      return redetect_cones(*plate_, scan, *scan.parameters, it->second, options_);
    }
    cone_plate::Segmentation segmentation;
    cone_plate::ScanDetection found =
        detect_cones(*plate_, scan, *scan.parameters, options_, &segmentation);
    if (found.indexed) {
      segmentations_.emplace_front(id, std::move(segmentation));
      if (segmentations_.size() > kScansKept) segmentations_.pop_back();
    }
    return found;
  }

  static constexpr std::size_t kScansKept = 32;
  std::shared_ptr<const world::ConePlate> plate_;
  DetectorOptions options_;
  bool reuse_segmentation_ = true;
  std::list<std::pair<std::uint64_t, cone_plate::Segmentation>> segmentations_;
};

}  // namespace

SEAMTRACK_PLUGIN(ConePlateDetector, "cone-plate", "1.0.0", "seamtrack",
                 "cone-hole reference plate: cone centres, indexed from the three large holes",
                 kParams)
