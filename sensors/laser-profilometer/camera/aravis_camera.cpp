#include "aravis_camera.hpp"

#include <arv.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace seamtrack::laser_profilometer {
namespace {

constexpr std::string_view kSource = "aravis";

// Takes ownership of a GError and turns it into our Error.
Error take_error(GError*& error, ErrorCode code, std::string what) {
  std::string message = error ? fmt::format("{}: {}", what, error->message) : std::move(what);
  g_clear_error(&error);
  return make_error(code, std::move(message), std::string(kSource));
}

// The stream's buffers: a Frame gives its buffer back here, also after the camera has stopped
// (the pool holds a reference to the stream, so the buffer is never pushed into a freed stream).
class StreamPool final : public Frame::Pool {
 public:
  explicit StreamPool(ArvStream* stream) : stream_(stream) {}
  ~StreamPool() override { g_object_unref(stream_); }  // frees the buffers it holds
  void give_back(void* buffer) noexcept override {
    arv_stream_push_buffer(stream_, static_cast<ArvBuffer*>(buffer));
  }
  [[nodiscard]] ArvStream* stream() const { return stream_; }

 private:
  ArvStream* stream_;
};

std::string list_devices() {
  arv_update_device_list();
  const unsigned n = arv_get_n_devices();
  if (n == 0) return "no camera found";
  std::vector<std::string> names;
  for (unsigned i = 0; i < n; ++i) {
    const char* id = arv_get_device_id(i);
    const char* address = arv_get_device_address(i);
    names.push_back(fmt::format("{} ({})", id ? id : "?", address ? address : "?"));
  }
  return fmt::format("cameras found: {}", fmt::join(names, ", "));
}

}  // namespace

struct AravisCamera::State {
  AravisCameraOptions options;
  ArvCamera* camera = nullptr;
  std::string name;  // "Aravis-Fake-LASER01 (127.0.0.1), GigE Vision"
  CameraSettings settings;
  bool configured = false;
  std::shared_ptr<StreamPool> pool;  // while acquiring
  FrameIdTracker ids;
  std::uint64_t incomplete_pending = 0;  // since the last delivered frame
  std::uint64_t dropped_pending = 0;
  // Guards the counters and the pool pointer: counters() may be called from any thread.
  mutable std::mutex mutex;
  CameraCounters counters;
  std::uint64_t underruns_before = 0;  // of earlier streams

  ~State() {
    if (camera) g_object_unref(camera);
  }

  Error feature_error(GError*& error, const std::string& feature, const std::string& value = {}) {
    return take_error(error, ErrorCode::unavailable,
                      value.empty() ? fmt::format("{}: cannot read {}", name, feature)
                                    : fmt::format("{}: cannot set {} = {}", name, feature, value));
  }
  bool has(const std::string& feature) {
    GError* error = nullptr;
    const bool available = arv_camera_is_feature_available(camera, feature.c_str(), &error);
    g_clear_error(&error);
    return available;
  }
  Status set_string(const std::string& feature, const std::string& value) {
    GError* error = nullptr;
    arv_camera_set_string(camera, feature.c_str(), value.c_str(), &error);
    if (error) return feature_error(error, feature, value);
    return {};
  }
  Status set_integer(const std::string& feature, std::int64_t value) {
    GError* error = nullptr;
    arv_camera_set_integer(camera, feature.c_str(), value, &error);
    if (error) return feature_error(error, feature, std::to_string(value));
    return {};
  }
  Status set_float(const std::string& feature, double value) {
    GError* error = nullptr;
    arv_camera_set_float(camera, feature.c_str(), value, &error);
    if (error) return feature_error(error, feature, fmt::format("{}", value));
    return {};
  }
  Status set_boolean(const std::string& feature, bool value) {
    GError* error = nullptr;
    arv_camera_set_boolean(camera, feature.c_str(), value, &error);
    if (error) return feature_error(error, feature, value ? "true" : "false");
    return {};
  }
  Result<std::string> get_string(const std::string& feature) {
    GError* error = nullptr;
    const char* value = arv_camera_get_string(camera, feature.c_str(), &error);
    if (error || !value) return feature_error(error, feature);
    return std::string(value);
  }
  Result<std::int64_t> get_integer(const std::string& feature) {
    GError* error = nullptr;
    const gint64 value = arv_camera_get_integer(camera, feature.c_str(), &error);
    if (error) return feature_error(error, feature);
    return static_cast<std::int64_t>(value);
  }
  Result<double> get_float(const std::string& feature) {
    GError* error = nullptr;
    const double value = arv_camera_get_float(camera, feature.c_str(), &error);
    if (error) return feature_error(error, feature);
    return value;
  }
  Result<std::vector<std::string>> entries(const std::string& feature) {
    GError* error = nullptr;
    guint n = 0;
    const char** values =
        arv_camera_dup_available_enumerations_as_strings(camera, feature.c_str(), &n, &error);
    if (error) {
      g_free(values);
      return feature_error(error, feature);
    }
    std::vector<std::string> out(values, values + n);
    g_free(values);  // the array is ours, the strings are the camera's
    return out;
  }
  // ExposureTime (SFNC), or ExposureTimeAbs on older GigE models.
  Result<std::string> exposure_feature() {
    if (has("ExposureTime")) return std::string("ExposureTime");
    if (has("ExposureTimeAbs")) return std::string("ExposureTimeAbs");
    return make_error(ErrorCode::incompatible,
                      fmt::format("{}: has neither ExposureTime nor ExposureTimeAbs", name),
                      std::string(kSource));
  }
};

Result<std::unique_ptr<AravisCamera>> AravisCamera::open(const AravisCameraOptions& options) {
  auto state = std::make_unique<State>();
  state->options = options;
  GError* error = nullptr;
  state->camera = arv_camera_new(options.device.empty() ? nullptr : options.device.c_str(), &error);
  if (!state->camera) {
    const std::string devices = list_devices();
    return take_error(
        error, ErrorCode::unavailable,
        fmt::format("cannot open camera `{}` ({})",
                    options.device.empty() ? "first found" : options.device, devices));
  }
  ArvDevice* device = arv_camera_get_device(state->camera);
  const char* vendor = arv_camera_get_vendor_name(state->camera, &error);
  g_clear_error(&error);
  const char* model = arv_camera_get_model_name(state->camera, &error);
  g_clear_error(&error);
  const char* serial = arv_camera_get_device_id(state->camera, &error);
  g_clear_error(&error);
  std::string address = options.device;
  if (ARV_IS_GV_DEVICE(device)) {
    GSocketAddress* socket = arv_gv_device_get_device_address(ARV_GV_DEVICE(device));
    if (socket && G_IS_INET_SOCKET_ADDRESS(socket)) {
      GInetAddress* inet = g_inet_socket_address_get_address(G_INET_SOCKET_ADDRESS(socket));
      gchar* text = g_inet_address_to_string(inet);
      address = text;
      g_free(text);
    }
  }
  const char* transport = arv_camera_is_gv_device(state->camera)   ? "GigE Vision"
                          : arv_camera_is_uv_device(state->camera) ? "USB3 Vision"
                                                                   : "other transport";
  // vendor-model-serial: the device ID Aravis lists and opens cameras by.
  state->name = fmt::format("{}-{}-{} ({}), {}", vendor ? vendor : "?", model ? model : "?",
                            serial ? serial : "?", address, transport);
  return std::unique_ptr<AravisCamera>(new AravisCamera(std::move(state)));
}

AravisCamera::AravisCamera(std::unique_ptr<State> state) : state_(std::move(state)) {}

AravisCamera::~AravisCamera() {
  (void)stop();
}

Status AravisCamera::configure(const CameraSettings& settings) {
  State& s = *state_;
  if (s.pool)
    return make_error(ErrorCode::invalid_state,
                      fmt::format("{}: configure() while acquiring; stop() first", s.name),
                      std::string(kSource));
  if (Status v = settings.validate(); !v) return v;

  if (Status st = s.set_string("PixelFormat", settings.pixel_format); !st) return st;

  // The region: offsets to 0 first, so that any size fits, then the size, then the offsets.
  if (s.has("OffsetX"))
    if (Status st = s.set_integer("OffsetX", 0); !st) return st;
  if (s.has("OffsetY"))
    if (Status st = s.set_integer("OffsetY", 0); !st) return st;
  GError* error = nullptr;
  gint min_w = 0, max_w = 0, min_h = 0, max_h = 0;
  arv_camera_get_width_bounds(s.camera, &min_w, &max_w, &error);
  if (error) return s.feature_error(error, "Width (bounds)");
  arv_camera_get_height_bounds(s.camera, &min_h, &max_h, &error);
  if (error) return s.feature_error(error, "Height (bounds)");
  const RegionOfInterest& r = settings.roi;
  const int width = r.width > 0 ? r.width : max_w - r.x;
  const int height = r.height > 0 ? r.height : max_h - r.y;
  if (r.x + width > max_w || r.y + height > max_h || width < min_w || height < min_h)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{}: roi {}, {}, {}×{} does not fit the sensor (width {}..{}, "
                                  "height {}..{})",
                                  s.name, r.x, r.y, width, height, min_w, max_w, min_h, max_h),
                      std::string(kSource));
  if (Status st = s.set_integer("Width", width); !st) return st;
  if (Status st = s.set_integer("Height", height); !st) return st;
  if (r.x > 0)
    if (Status st = s.set_integer("OffsetX", r.x); !st) return st;
  if (r.y > 0)
    if (Status st = s.set_integer("OffsetY", r.y); !st) return st;

  // Triggers: every selector off, then FrameStart on the line (or free run at the rate).
  if (s.has("TriggerSelector")) {
    auto selectors = s.entries("TriggerSelector");
    if (!selectors) return selectors.error();
    for (const std::string& selector : *selectors) {
      if (Status st = s.set_string("TriggerSelector", selector); !st) return st;
      if (Status st = s.set_string("TriggerMode", "Off"); !st) return st;
    }
  } else if (settings.trigger == TriggerMode::line) {
    return make_error(ErrorCode::incompatible,
                      fmt::format("{}: has no TriggerSelector, cannot be triggered on {}", s.name,
                                  settings.trigger_source),
                      std::string(kSource));
  }
  if (settings.trigger == TriggerMode::line) {
    if (s.has("AcquisitionFrameRateEnable"))
      if (Status st = s.set_boolean("AcquisitionFrameRateEnable", false); !st) return st;
    if (Status st = s.set_string("TriggerSelector", "FrameStart"); !st) return st;
    if (Status st = s.set_string("TriggerMode", "On"); !st) return st;
    if (Status st = s.set_string("TriggerSource", settings.trigger_source); !st) {
      auto sources = s.entries("TriggerSource");
      return make_error(st.error().code,
                        fmt::format("{} (entries: {})", st.error().message,
                                    sources ? fmt::format("{}", fmt::join(*sources, ", ")) : "?"),
                        std::string(kSource));
    }
    if (s.has("TriggerActivation"))
      if (Status st = s.set_string("TriggerActivation", "RisingEdge"); !st) return st;
  } else {
    if (s.has("AcquisitionFrameRateEnable"))
      if (Status st = s.set_boolean("AcquisitionFrameRateEnable", true); !st) return st;
    const std::string rate =
        s.has("AcquisitionFrameRate") ? "AcquisitionFrameRate" : "AcquisitionFrameRateAbs";
    if (Status st = s.set_float(rate, settings.frame_rate_hz); !st) return st;
  }

  if (s.has("ExposureAuto"))
    if (Status st = s.set_string("ExposureAuto", "Off"); !st) return st;
  if (s.has("ExposureMode"))
    if (Status st = s.set_string("ExposureMode", "Timed"); !st) return st;
  auto exposure = s.exposure_feature();
  if (!exposure) return exposure.error();
  if (Status st = s.set_float(*exposure, settings.exposure_us); !st) return st;
  if (s.has("AcquisitionMode"))
    if (Status st = s.set_string("AcquisitionMode", "Continuous"); !st) return st;

  if (arv_camera_is_gv_device(s.camera)) {
    if (s.options.packet_size > 0) {
      arv_camera_gv_set_packet_size(s.camera, s.options.packet_size, &error);
      if (error)
        return s.feature_error(error, "GevSCPSPacketSize", std::to_string(s.options.packet_size));
    }
    if (s.options.packet_delay_ns > 0) {
      arv_camera_gv_set_packet_delay(s.camera, s.options.packet_delay_ns, &error);
      if (error)
        return s.feature_error(error, "GevSCPD", std::to_string(s.options.packet_delay_ns));
    }
  }
  s.settings = settings;
  s.configured = true;
  return {};
}

Result<CameraSettings> AravisCamera::read_back() {
  State& s = *state_;
  CameraSettings out = s.settings;
  auto format = s.get_string("PixelFormat");
  auto width = s.get_integer("Width");
  auto height = s.get_integer("Height");
  auto x = s.has("OffsetX") ? s.get_integer("OffsetX") : Result<std::int64_t>(0);
  auto y = s.has("OffsetY") ? s.get_integer("OffsetY") : Result<std::int64_t>(0);
  auto exposure_name = s.exposure_feature();
  if (Status st = first_error(format, width, height, x, y, exposure_name); !st) return st.error();
  auto exposure = s.get_float(*exposure_name);
  if (!exposure) return exposure.error();
  out.pixel_format = *format;
  out.roi = {static_cast<int>(*x), static_cast<int>(*y), static_cast<int>(*width),
             static_cast<int>(*height)};
  out.exposure_us = *exposure;
  if (s.has("TriggerSelector")) {
    if (Status st = s.set_string("TriggerSelector", "FrameStart"); !st) return st.error();
    auto mode = s.get_string("TriggerMode");
    auto source = s.get_string("TriggerSource");
    if (Status st = first_error(mode, source); !st) return st.error();
    out.trigger = *mode == "On" ? TriggerMode::line : TriggerMode::free_run;
    out.trigger_source = *source;
  } else {
    out.trigger = TriggerMode::free_run;
  }
  return out;
}

Status AravisCamera::start() {
  State& s = *state_;
  if (!s.configured)
    return make_error(ErrorCode::invalid_state,
                      fmt::format("{}: start() before configure()", s.name), std::string(kSource));
  if (s.pool) return {};
  GError* error = nullptr;
  const bool gige = arv_camera_is_gv_device(s.camera);
  if (gige)
    arv_camera_gv_set_stream_options(s.camera, s.options.packet_socket
                                                   ? ARV_GV_STREAM_OPTION_NONE
                                                   : ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
  const guint payload = arv_camera_get_payload(s.camera, &error);
  if (error) return s.feature_error(error, "PayloadSize");
  ArvStream* stream = arv_camera_create_stream(s.camera, nullptr, nullptr, &error);
  if (!stream)
    return take_error(error, ErrorCode::unavailable,
                      fmt::format("{}: cannot open a stream", s.name));
  auto pool = std::make_shared<StreamPool>(stream);
  if (gige) {
    if (s.options.socket_buffer_bytes > 0)
      g_object_set(stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_FIXED, "socket-buffer-size",
                   static_cast<gint>(s.options.socket_buffer_bytes), nullptr);
    else
      g_object_set(stream, "socket-buffer", ARV_GV_STREAM_SOCKET_BUFFER_AUTO, nullptr);
    g_object_set(stream, "packet-resend",
                 s.options.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS
                                         : ARV_GV_STREAM_PACKET_RESEND_NEVER,
                 nullptr);
  }
  for (int i = 0; i < s.settings.buffer_count; ++i)
    arv_stream_push_buffer(stream, arv_buffer_new_allocate(payload));
  s.ids.reset();
  s.incomplete_pending = 0;
  s.dropped_pending = 0;
  arv_camera_start_acquisition(s.camera, &error);
  if (error) return s.feature_error(error, "AcquisitionStart", "execute");
  std::lock_guard lock(s.mutex);
  s.pool = std::move(pool);
  return {};
}

Status AravisCamera::stop() {
  State& s = *state_;
  if (!s.pool) return {};
  GError* error = nullptr;
  arv_camera_stop_acquisition(s.camera, &error);
  guint64 completed = 0, failures = 0, underruns = 0;
  arv_stream_get_statistics(s.pool->stream(), &completed, &failures, &underruns);
  std::shared_ptr<StreamPool> pool;
  {
    std::lock_guard lock(s.mutex);  // counters() reads the pool from other threads
    s.underruns_before += underruns;
    pool = std::move(s.pool);
  }
  pool.reset();  // the stream goes when the last Frame holding one of its buffers does
  if (error) return s.feature_error(error, "AcquisitionStop", "execute");
  return {};
}

Result<std::optional<Frame>> AravisCamera::next_frame(Timestamp deadline) {
  State& s = *state_;
  if (!s.pool)
    return make_error(ErrorCode::invalid_state,
                      fmt::format("{}: next_frame() before start()", s.name), std::string(kSource));
  ArvStream* stream = s.pool->stream();
  for (;;) {
    const Duration left = deadline - Timestamp::now();
    ArvBuffer* buffer = left.count() > 0 ? arv_stream_timeout_pop_buffer(
                                               stream, static_cast<guint64>(left.count() / 1000))
                                         : arv_stream_try_pop_buffer(stream);
    if (!buffer) {
      if (Timestamp::now() < deadline) continue;
      std::lock_guard lock(s.mutex);
      ++s.counters.timeouts;
      return std::optional<Frame>();
    }
    const ArvBufferStatus status = arv_buffer_get_status(buffer);
    const std::uint64_t id = arv_buffer_get_frame_id(buffer);
    if (status == ARV_BUFFER_STATUS_ABORTED || status == ARV_BUFFER_STATUS_CLEARED) {
      arv_stream_push_buffer(stream, buffer);  // nothing was received into it
      continue;
    }
    const FrameIdTracker::Step step = s.ids.next(id);
    // Only a complete image buffer has a region and a pixel format to ask for.
    const bool image = status == ARV_BUFFER_STATUS_SUCCESS &&
                       arv_buffer_get_payload_type(buffer) == ARV_BUFFER_PAYLOAD_TYPE_IMAGE;
    std::size_t size = 0;
    const void* data = image ? arv_buffer_get_image_data(buffer, &size) : nullptr;
    const int width = image ? arv_buffer_get_image_width(buffer) : 0;
    const int height = image ? arv_buffer_get_image_height(buffer) : 0;
    const bool usable =
        data && width > 0 && height > 0 &&
        size >= static_cast<std::size_t>(width) * static_cast<std::size_t>(height) &&
        arv_buffer_get_image_pixel_format(buffer) == ARV_PIXEL_FORMAT_MONO_8;
    std::lock_guard lock(s.mutex);
    s.counters.dropped += step.missing;
    s.dropped_pending += step.missing;
    s.counters.restarts += step.restarted ? 1 : 0;
    if (!usable) {
      ++s.counters.incomplete;
      ++s.incomplete_pending;
      arv_stream_push_buffer(stream, buffer);
      continue;
    }
    Frame frame(s.pool, buffer);
    frame.frame_id = id;
    frame.index = step.index;
    frame.dropped_before = std::exchange(s.dropped_pending, 0);
    frame.incomplete_before = std::exchange(s.incomplete_pending, 0);
    frame.device_timestamp_ns = arv_buffer_get_timestamp(buffer);
    frame.received = Timestamp::now();
    frame.width = width;
    frame.height = height;
    frame.pixels = {static_cast<const std::uint8_t*>(data),
                    static_cast<std::size_t>(width) * static_cast<std::size_t>(height)};
    ++s.counters.frames;
    return std::optional<Frame>(std::move(frame));
  }
}

std::string AravisCamera::describe() const {
  return state_->name;
}

CameraCounters AravisCamera::counters() const {
  std::lock_guard lock(state_->mutex);
  CameraCounters c = state_->counters;
  c.underruns = state_->underruns_before;
  if (state_->pool) {
    guint64 completed = 0, failures = 0, underruns = 0;
    arv_stream_get_statistics(state_->pool->stream(), &completed, &failures, &underruns);
    c.underruns += underruns;
  }
  return c;
}

Result<std::string> AravisCamera::feature_string(const std::string& name) {
  return state_->get_string(name);
}
Result<std::int64_t> AravisCamera::feature_integer(const std::string& name) {
  return state_->get_integer(name);
}
Result<double> AravisCamera::feature_float(const std::string& name) {
  return state_->get_float(name);
}
bool AravisCamera::has_feature(const std::string& name) {
  return state_->has(name);
}

}  // namespace seamtrack::laser_profilometer
