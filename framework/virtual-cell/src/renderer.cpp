#include "seamtrack/virtual/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <optional>
#include <span>

#include "random.hpp"
#include "seamtrack/options.hpp"

namespace seamtrack::virtual_cell {

struct LaserRenderer::Sample {
  bool valid = false;
  int surface = -1;
  double angle = 0;
  double u = 0, v = 0;
  double intensity = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

namespace {

constexpr double kRad = std::numbers::pi / 180.0;
// The extractor's default minimum contrast (LineExtractionOptions::min_contrast_dn).
constexpr double kProfileMinIntensityDn = 20.0;

// Neighbouring samples whose normals differ by more than this straddle a kink (a cone's apex, a
// groove's corner): the stripe is not interpolated across it.
const double kKinkCosine = std::cos(2.0 * kRad);

}  // namespace

Status CameraSettings::validate() const {
  OptionChecker check("CameraSettings");
  check.in_range("width", width, 16, 16384);
  check.in_range("height", height, 16, 16384);
  check.in_range("peak_dn", peak_dn, 0.0, 10000.0);
  check.in_range("background_dn", background_dn, 0.0, 255.0);
  check.in_range("stripe_sigma_px", stripe_sigma_px, 0.3, 2.0);  // 2*kHalfRows+1 rows hold 4 sigma
  check.in_range("fan_rays", fan_rays, 16, 100000);
  check.in_range("fan_half_angle_deg", fan_half_angle_deg, 1.0, 80.0);
  return check.status();
}

LaserRenderer::LaserRenderer(std::shared_ptr<const world::Scene> scene,
                             const model::Parameters& truth, const CameraSettings& settings,
                             const NoiseModel& noise, std::uint64_t seed)
    : scene_(std::move(scene)),
      truth_(truth),
      settings_(settings),
      noise_(noise),
      seed_(seed),
      laser_(model::laser_origin_in_sensor(truth)),
      camera_(model::camera_centre_in_sensor(truth)),
      working_range_mm_(laser_.norm()) {
  sensor_to_camera_.linear() = model::sensor_axes_in_camera(truth_.data());
  sensor_to_camera_.translation() = model::sensor_origin_in_camera(truth_.data());
  const double half = settings_.fan_half_angle_deg * kRad;
  for (int k = 0; k < settings_.fan_rays; ++k) {
    const double angle = -half + 2 * half * k / (settings_.fan_rays - 1);
    fan_.emplace_back(std::sin(angle), std::cos(angle));
  }
  // Background and pixel noise come from a pool two frames large; each row of a frame is copied
  // from a pseudo-random place in it, which is indistinguishable from fresh noise for the
  // extractor and costs a memcpy.
  const std::size_t pool = std::size_t(2) * settings_.width * settings_.height;
  noise_pool_.resize(pool);
  for (std::size_t i = 0; i < pool; ++i) {
    const double value =
        settings_.background_dn + noise_.image_noise_dn * normal(hash(seed_, 0xb9, i));
    noise_pool_[i] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
  }
  // The stripe's pixel values: the Gaussian integrated over each pixel's rows, scaled so that a
  // centred stripe's peak pixel is about 1.
  const double sigma = settings_.stripe_sigma_px;
  const double scale = sigma * std::sqrt(2 * std::numbers::pi);
  const int rows = 2 * kHalfRows + 1;
  stripe_table_.resize(std::size_t(kSubpixel) * rows);
  for (int s = 0; s < kSubpixel; ++s) {
    const double offset = double(s) / kSubpixel;  // centre = row + offset
    for (int k = 0; k < rows; ++k) {
      const double d = (k - kHalfRows) - offset;
      const double area = 0.5 * (std::erf((d + 0.5) / (sigma * std::sqrt(2.0))) -
                                 std::erf((d - 0.5) / (sigma * std::sqrt(2.0))));
      stripe_table_[std::size_t(s) * rows + k] = static_cast<float>(scale * area);
    }
  }
}

LaserRenderer::Sample LaserRenderer::cast(const Pose& sensor_in_scene, double angle) const {
  return cast(sensor_in_scene, angle, std::sin(angle), std::cos(angle));
}

LaserRenderer::Sample LaserRenderer::cast(const Pose& sensor_in_scene, double angle,
                                          double sin_angle, double cos_angle) const {
  Sample s;
  s.angle = angle;
  const Eigen::Vector3d direction_s(0, sin_angle, cos_angle);  // in the plane X_S = 0
  const world::Ray ray{sensor_in_scene * laser_, sensor_in_scene.linear() * direction_s};
  const auto hit = scene_->intersect(ray, 1.0, 2000.0);
  if (!hit) return s;
  // The camera must see the lit point.
  const Eigen::Vector3d camera = sensor_in_scene * camera_;
  const Eigen::Vector3d to_camera = camera - hit->point;
  const double distance = to_camera.norm();
  const Eigen::Vector3d view = to_camera / distance;
  if (hit->normal.dot(view) <= 0) return s;
  if (scene_->intersect({hit->point, view}, 1e-3, distance - 1e-3)) return s;
  // model::image_point, with the sensor-to-camera transform computed once.
  const auto undistorted = model::undistorted_pixel(
      truth_, sensor_to_camera_ * (sensor_in_scene.inverse() * hit->point));
  if (!undistorted) return s;
  const auto pixel = model::image_from_undistorted(truth_, *undistorted);
  if (!pixel) return s;
  s.u = pixel->x();
  s.v = pixel->y();
  if (s.u < -1 || s.u > settings_.width || s.v < 0 || s.v > settings_.height - 1) return s;
  // Lambertian: irradiance by the incidence cosine, and a line laser spreads its power linearly
  // with distance.
  const double incidence = std::max(0.0, hit->normal.dot(-ray.direction));
  s.intensity = settings_.peak_dn * incidence * working_range_mm_ / std::max(hit->t, 1.0);
  s.surface = hit->surface;
  s.normal = hit->normal;
  s.valid = true;
  return s;
}

void LaserRenderer::fill(const Sample& a, const Sample& b, int piece,
                         std::vector<StripeColumn>& columns) const {
  const double lo = std::min(a.u, b.u), hi = std::max(a.u, b.u);
  const int first = std::max(0, static_cast<int>(std::ceil(lo)));
  const int last = std::min(settings_.width - 1, static_cast<int>(std::floor(hi)));
  for (int u = first; u <= last; ++u) {
    const double s = hi > lo ? (u - a.u) / (b.u - a.u) : 0.0;
    const double intensity = a.intensity + s * (b.intensity - a.intensity);
    StripeColumn& c = columns[u];
    // Where two pieces of surface map to one column, the brighter stripe is what the camera
    // records most strongly; keep it.
    if (c.lit() && c.intensity >= intensity) continue;
    c.v = static_cast<float>(a.v + s * (b.v - a.v));
    c.intensity = static_cast<float>(intensity);
    c.piece = piece;
  }
}

void LaserRenderer::fill_bent(const Pose& sensor_in_scene, const Sample& a, const Sample& b,
                              int depth, int piece, std::vector<StripeColumn>& columns) const {
  if (depth == 0 || a.normal.dot(b.normal) > kKinkCosine) {
    fill(a, b, piece, columns);
    return;
  }
  const Sample mid = cast(sensor_in_scene, 0.5 * (a.angle + b.angle));
  const bool joined = mid.valid && mid.surface == a.surface && std::abs(mid.u - a.u) < 4.0 &&
                      std::abs(mid.v - a.v) < 4.0 && std::abs(mid.u - b.u) < 4.0 &&
                      std::abs(mid.v - b.v) < 4.0;
  if (!joined) return;  // not one piece after all (a sliver of something else between): dark
  fill_bent(sensor_in_scene, a, mid, depth - 1, piece, columns);
  fill_bent(sensor_in_scene, mid, b, depth - 1, piece, columns);
}

void LaserRenderer::cover_end(const Sample& inner, const Sample& end, bool toward_larger_u,
                              int piece, std::vector<StripeColumn>& columns) const {
  const long u = std::lround(end.u);  // column u spans [u - 1/2, u + 1/2]
  if (u < 0 || u >= settings_.width) return;
  const double coverage = toward_larger_u ? (u + 0.5) - end.u : end.u - (u - 0.5);
  StripeColumn& c = columns[std::size_t(u)];
  if (c.piece == piece) {
    // The piece covers the column's centre and lit it in full.
    c.intensity = static_cast<float>(coverage * c.intensity);
    c.coverage = static_cast<float>(coverage);
  } else if (const double intensity = coverage * end.intensity;
             !c.lit() || c.intensity < intensity) {
    // It reaches into the column short of its centre: the light comes from the covered part,
    // and its centre row is the stripe's in the middle of that part.
    const double s =
        inner.u == end.u ? 0.0 : std::min(1.0, 0.5 * coverage / std::abs(inner.u - end.u));
    c.v = static_cast<float>(end.v + s * (inner.v - end.v));
    c.intensity = static_cast<float>(intensity);
    c.piece = piece;
    c.coverage = static_cast<float>(coverage);
  }
}

void LaserRenderer::trace(const Pose& sensor_in_scene, std::vector<StripeColumn>& columns) const {
  columns.assign(settings_.width, StripeColumn{});
  const double half = settings_.fan_half_angle_deg * kRad;
  const int n = settings_.fan_rays;
  auto ray = [&](int k) {
    return cast(sensor_in_scene, -half + 2 * half * k / (n - 1), fan_[k].x(), fan_[k].y());
  };
  Sample previous = ray(0);
  int piece = 0;
  // Which way the image column runs along the trace (it runs one way over the whole fan), from
  // the last two valid samples that differ: for the side of a piece that ends on a ray itself.
  std::optional<bool> rising;
  // The ends of pieces, found as the fan is traced; their columns are corrected at the end, once
  // every piece has been filled.
  struct End {
    Sample inner, end;
    bool toward_larger_u;  // the side of `end` the piece lies on
    int piece;
  };
  std::vector<End> ends;
  for (int k = 1; k < n; ++k) {
    const Sample next = ray(k);
    if (previous.valid && next.valid && previous.u != next.u) rising = next.u > previous.u;
    // One smooth piece of surface: same surface, no jump in the image, no kink.
    auto same_piece = [](const Sample& x, const Sample& y) {
      return x.valid && y.valid && x.surface == y.surface && std::abs(x.u - y.u) < 4.0 &&
             std::abs(x.v - y.v) < 4.0 && x.normal.dot(y.normal) > kKinkCosine;
    };
    // The same surface, unbroken in the image, but the normals more than the kink limit apart:
    // a curved wall (a cone's, off its axis) or a crease (its apex, a groove's corner).
    const bool bent = previous.valid && next.valid && previous.surface == next.surface &&
                      std::abs(previous.u - next.u) < 4.0 && std::abs(previous.v - next.v) < 4.0 &&
                      previous.normal.dot(next.normal) <= kKinkCosine;
    if (same_piece(previous, next)) {
      fill(previous, next, piece, columns);
    } else if (bent) {
      fill_bent(sensor_in_scene, previous, next, 8, piece, columns);
    } else if (previous.valid || next.valid) {
      // An edge between them: bisect to the last sample on each piece, so that the stripe runs up
      // to within 1/256 of the ray spacing (a few thousandths of a pixel) of every edge. The
      // previous piece's end first; the next piece starts after it, and not necessarily at the
      // same angle (the camera's view past an edge is cut at one angle, the laser's at another).
      Sample left = previous, right = next;
      Sample inner_left = previous, inner_right = next;
      for (int i = 0; i < 8; ++i) {
        const Sample mid = cast(sensor_in_scene, 0.5 * (left.angle + right.angle));
        if (same_piece(previous, mid)) {
          inner_left = left = mid;
        } else {
          if (same_piece(mid, next)) inner_right = mid;
          right = mid;
        }
      }
      // (Unless the first halving ended on the next piece already: one edge, at one angle.)
      if (next.valid && inner_right.angle != right.angle) {
        Sample outside = left;  // on the previous piece or none: not on the next one
        for (int i = 0; i < 8; ++i) {
          const Sample mid = cast(sensor_in_scene, 0.5 * (outside.angle + inner_right.angle));
          if (same_piece(mid, next))
            inner_right = mid;
          else
            outside = mid;
        }
      }
      // At a kink (a cone's rim) the stripe runs on unbroken: the column holding it is lit in
      // full, by both pieces together.
      // Not where either piece runs steeply across the rows there (a sheet's face seen nearly
      // edge-on, a groove's vertical root face): a column spreads that piece's light over its
      // rows, so the other piece lights the column by the part it covers (and the brighter of
      // the two is kept, as anywhere). A piece whose inner sample is its end has no slope here.
      const auto steep = [](const Sample& a, const Sample& b) {
        return std::abs(b.v - a.v) > 4.0 * std::abs(b.u - a.u);
      };
      const bool unbroken = previous.valid && next.valid &&
                            std::abs(inner_left.u - inner_right.u) < 0.1 &&
                            std::abs(inner_left.v - inner_right.v) < 0.5 &&
                            !steep(previous, inner_left) && !steep(inner_right, next);
      // The side each piece lies on: from its inner sample, or, where the edge is at the last or
      // first sample itself (within the bisection's 1/256), from the way the trace runs.
      auto side = [&](const Sample& inner, const Sample& end, bool along) -> std::optional<bool> {
        if (inner.u != end.u) return inner.u > end.u;
        if (!rising) return std::nullopt;
        return *rising == along;
      };
      if (previous.valid) {
        fill(previous, inner_left, piece, columns);
        if (const auto s = side(previous, inner_left, false); s && !unbroken)
          ends.push_back({previous, inner_left, *s, piece});
      }
      ++piece;
      if (next.valid && same_piece(inner_right, next)) {
        fill(inner_right, next, piece, columns);
        if (const auto s = side(next, inner_right, true); s && !unbroken)
          ends.push_back({next, inner_right, *s, piece});
      }
    }
    previous = next;
  }
  for (const End& e : ends) cover_end(e.inner, e.end, e.toward_larger_u, e.piece, columns);
}

void LaserRenderer::render(const std::vector<StripeColumn>& columns, std::uint64_t frame,
                           std::vector<std::uint8_t>& image) const {
  image.resize(std::size_t(settings_.width) * std::size_t(settings_.height));
  render(columns, frame, std::span<std::uint8_t>(image));
}

void LaserRenderer::render(const std::vector<StripeColumn>& columns, std::uint64_t frame,
                           std::span<std::uint8_t> image) const {
  const int width = settings_.width, height = settings_.height;
  if (image.size() < std::size_t(width) * std::size_t(height)) return;  // the caller's bug
  const std::size_t span = noise_pool_.size() - std::size_t(width);
  for (int r = 0; r < height; ++r) {
    const std::size_t from = noise_.image_noise_dn > 0 ? hash(seed_, frame, r) % span : 0;
    std::memcpy(image.data() + std::size_t(r) * width, noise_pool_.data() + from, width);
  }
  const int rows = 2 * kHalfRows + 1;
  for (int u = 0; u < width; ++u) {
    const StripeColumn& c = columns[u];
    if (!c.lit()) continue;
    const std::uint64_t h = hash(seed_, frame, 0x5ec1e000ULL + u);
    const double amplitude = c.intensity * std::max(0.0, 1 + noise_.speckle_intensity * normal(h));
    const double centre = c.v + noise_.speckle_centre_px * normal(mix(h ^ 0xce47));
    // The centre to the nearest 1/256 px: row `base` plus `sub` 256ths.
    const long q = std::lround(centre * kSubpixel);
    const long base = q >= 0 ? q / kSubpixel : -((-q + kSubpixel - 1) / kSubpixel);
    const int sub = static_cast<int>(q - base * kSubpixel);
    const int row0 = static_cast<int>(base) - kHalfRows;
    const float* table = stripe_table_.data() + std::size_t(sub) * rows;
    for (int k = 0; k < rows; ++k) {
      const int r = row0 + k;
      if (r < 0 || r >= height) continue;
      std::uint8_t& px = image[std::size_t(r) * width + u];
      px = static_cast<std::uint8_t>(std::min(255.0, px + amplitude * table[k] + 0.5));
    }
  }
}

void LaserRenderer::profile(const std::vector<StripeColumn>& columns, std::uint64_t frame,
                            std::vector<ProfilePoint>& points) const {
  points.clear();
  const float fwhm = static_cast<float>(2.3548 * settings_.stripe_sigma_px);
  for (int u = 0; u < settings_.width; ++u) {
    const StripeColumn& c = columns[u];
    // What the extractor would not find in image mode (a grazing, dim stripe) is not emitted.
    if (!c.lit() || c.intensity < kProfileMinIntensityDn) continue;
    const double v =
        c.v + noise_.profile_mode_centre_px * normal(hash(seed_, frame, 0x9f0f1e00ULL + u));
    points.push_back({double(u), v, c.intensity, fwhm});
  }
}

}  // namespace seamtrack::virtual_cell

namespace seamtrack::virtual_cell {

VirtualHead::VirtualHead(std::shared_ptr<World> world, const CameraSettings& camera,
                         std::string_view stream)
    : world_(std::move(world)),
      generation_(world_->scene_generation()),
      renderer_(world_->shared_scene(), world_->true_sensor(), camera, world_->noise(),
                world_->stream_seed(stream)),
      seed_(world_->stream_seed(stream)) {}

void VirtualHead::follow_scene() {
  const std::uint64_t now = world_->scene_generation();
  if (now == generation_) return;
  generation_ = now;
  renderer_ = LaserRenderer(world_->shared_scene(), world_->true_sensor(), renderer_.settings(),
                            world_->noise(), seed_);
}

Pose VirtualHead::sensor_in_scene(Timestamp t) const {
  const Pose hand_eye = model::hand_eye_pose(world_->true_sensor());
  if (auto flange = world_->true_flange_at(t))
    return world_->scene_pose_at(t).inverse() * *flange * hand_eye;
  return sensor_pose_on_pass(world_->scene().scan_passes().front());
}

void VirtualHead::render(Timestamp t, std::uint64_t frame, std::span<std::uint8_t> image) {
  follow_scene();
  renderer_.trace(sensor_in_scene(t), columns_);
  renderer_.render(columns_, frame, image);
}

void VirtualHead::profile(Timestamp t, std::uint64_t frame, std::vector<ProfilePoint>& points) {
  follow_scene();
  renderer_.trace(sensor_in_scene(t), columns_);
  renderer_.profile(columns_, frame, points);
}

}  // namespace seamtrack::virtual_cell
