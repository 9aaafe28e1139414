#include "camera.hpp"

#include <utility>

#include <fmt/format.h>

namespace seamtrack::laser_profilometer {
namespace {

constexpr std::uint64_t kGev1MaxId = 0xFFFF;

}  // namespace

Status CameraSettings::validate() const {
  auto refuse = [](std::string message) {
    return Status(make_error(ErrorCode::invalid_argument, std::move(message), "camera"));
  };
  if (trigger == TriggerMode::line && trigger_source.empty())
    return refuse("trigger_source = \"\": name the input line the trigger is wired to (Line1)");
  if (!(exposure_us > 0))
    return refuse(fmt::format("exposure_us = {}: must be positive", exposure_us));
  if (roi.x < 0 || roi.y < 0 || roi.width < 0 || roi.height < 0)
    return refuse(fmt::format("roi = {}, {}, {}×{}: offsets and sizes cannot be negative", roi.x,
                              roi.y, roi.width, roi.height));
  if (trigger == TriggerMode::free_run && !(frame_rate_hz > 0))
    return refuse(fmt::format("frame_rate_hz = {}: free run needs a positive rate", frame_rate_hz));
  if (pixel_format != "Mono8")
    return refuse(
        fmt::format("pixel_format = {}: only Mono8 is supported (the line extraction "
                    "reads 8-bit grey)",
                    pixel_format));
  if (buffer_count < 2)
    return refuse(
        fmt::format("buffer_count = {}: at least 2 (one filling, one being read)", buffer_count));
  return {};
}

Frame& Frame::operator=(Frame&& other) noexcept {
  if (this != &other) {
    release();
    frame_id = other.frame_id;
    index = other.index;
    dropped_before = other.dropped_before;
    incomplete_before = other.incomplete_before;
    device_timestamp_ns = other.device_timestamp_ns;
    received = other.received;
    width = other.width;
    height = other.height;
    pixels = std::exchange(other.pixels, {});
    pool_ = std::move(other.pool_);
    buffer_ = std::exchange(other.buffer_, nullptr);
  }
  return *this;
}

void Frame::release() noexcept {
  if (pool_ && buffer_) pool_->give_back(buffer_);
  buffer_ = nullptr;
  pool_.reset();
  pixels = {};
}

FrameIdTracker::Step FrameIdTracker::next(std::uint64_t id) {
  Step step;
  if (!previous_) {
    index_ = 0;
  } else if (id > *previous_) {
    step.missing = id - *previous_ - 1;
    index_ += 1 + step.missing;
  } else if (*previous_ <= kGev1MaxId && id >= 1 &&
             kGev1MaxId - *previous_ + id <= kGev1MaxId / 2) {
    // 16-bit wrap: 65535 is followed by 1.
    step.missing = kGev1MaxId - *previous_ + id - 1;
    index_ += 1 + step.missing;
  } else {
    step.restarted = true;
    index_ += 1;
  }
  previous_ = id;
  step.index = index_;
  return step;
}

}  // namespace seamtrack::laser_profilometer
