// The profilometer's camera: settings (trigger on a line or free run, exposure, region of interest,
// Mono8), acquisition start/stop, and frames carrying the camera's frame (block) ID. A frame's
// pixels are a view into a stream buffer that goes back to the pool when the Frame is released or
// destroyed: no copy per frame. Frames are matched to triggers by ID; an ID that never arrives is
// a dropped frame, counted and reported with the next frame, never papered over by renumbering.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "seamtrack/error.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack::laser_profilometer {

enum class TriggerMode {
  line,      // one frame per rising edge on `trigger_source` (TriggerSelector=FrameStart)
  free_run,  // the camera's own frame rate
};

// A sub-window of the sensor; width or height 0: the rest of the sensor from the offset.
struct RegionOfInterest {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  friend bool operator==(const RegionOfInterest&, const RegionOfInterest&) = default;
};

struct CameraSettings {
  TriggerMode trigger = TriggerMode::line;
  std::string trigger_source = "Line1";  // the SFNC input line the GPIO trigger is wired to
  double exposure_us = 500;
  RegionOfInterest roi;
  double frame_rate_hz = 25;           // free run only
  std::string pixel_format = "Mono8";  // the only format the line extraction reads
  int buffer_count = 8;                // stream buffers in the pool

  // Names the field, its value and the rule it breaks.
  [[nodiscard]] Status validate() const;
};

struct CameraCounters {
  std::uint64_t frames = 0;      // complete frames delivered by next_frame()
  std::uint64_t incomplete = 0;  // frames that arrived with missing packets or a bad size: dropped
  std::uint64_t dropped = 0;     // frame IDs that never arrived (gaps in the block IDs)
  std::uint64_t timeouts = 0;    // next_frame() calls that reached their deadline
  std::uint64_t underruns = 0;   // frames the stream had no free buffer for (the driver's count)
  std::uint64_t restarts = 0;    // an ID at or before the previous one: the count started again
};

// One image. Move-only; the buffer returns to the pool on release() or destruction, also after the
// camera is gone.
class Frame {
 public:
  // Gives a frame's buffer back; implemented by the camera's stream.
  class Pool {
   public:
    virtual ~Pool() = default;
    virtual void give_back(void* buffer) noexcept = 0;
  };

  Frame() = default;
  Frame(std::shared_ptr<Pool> pool, void* buffer) : pool_(std::move(pool)), buffer_(buffer) {}
  Frame(Frame&& other) noexcept { *this = std::move(other); }
  Frame& operator=(Frame&& other) noexcept;
  Frame(const Frame&) = delete;
  Frame& operator=(const Frame&) = delete;
  ~Frame() { release(); }
  void release() noexcept;

  std::uint64_t frame_id =
      0;  // the camera's block ID, as sent (GigE Vision 1.x: 16 bits, 0 unused)
  // Frames since acquisition started, the dropped and incomplete ones included: the first frame is
  // 0, and a frame's index is the index of the trigger that exposed it.
  std::uint64_t index = 0;
  std::uint64_t dropped_before = 0;     // IDs missing between the previous delivered frame and this
  std::uint64_t incomplete_before = 0;  // incomplete frames between them
  std::uint64_t device_timestamp_ns = 0;  // the camera's clock (a tick counter on real cameras)
  Timestamp received;                     // CLOCK_MONOTONIC when the host took the frame
  int width = 0;
  int height = 0;
  std::span<const std::uint8_t> pixels;  // Mono8, row-major, width × height (rows packed)

 private:
  std::shared_ptr<Pool> pool_;
  void* buffer_ = nullptr;
};

// A camera's lifecycle: configure (while stopped), start, next_frame…, stop, from one thread at a
// time; counters() may be called from any thread.
class Camera {
 public:
  virtual ~Camera() = default;
  Camera() = default;
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  virtual Status configure(const CameraSettings& settings) = 0;
  // The settings as the camera reports them after configure() (the ROI the camera accepted, the
  // exposure it rounded to).
  [[nodiscard]] virtual Result<CameraSettings> read_back() = 0;
  virtual Status start() = 0;
  virtual Status stop() = 0;
  // The next complete frame, nullopt when `deadline` (CLOCK_MONOTONIC) passes first, or an error
  // when the camera is gone or not started.
  virtual Result<std::optional<Frame>> next_frame(Timestamp deadline) = 0;
  // "Aravis-Fake-LASER01 (127.0.0.1), GigE Vision": for messages.
  [[nodiscard]] virtual std::string describe() const = 0;
  [[nodiscard]] virtual CameraCounters counters() const = 0;
};

// Block-ID bookkeeping: the gap before each frame, with the 16-bit wrap of GigE Vision 1.x
// (65535 is followed by 1; 0 is never a valid ID).
class FrameIdTracker {
 public:
  struct Step {
    std::uint64_t index = 0;    // frames since the first, gaps included
    std::uint64_t missing = 0;  // IDs skipped before this one
    bool restarted = false;     // an ID at or before the previous one: counting starts again
  };
  Step next(std::uint64_t frame_id);
  void reset() { previous_.reset(); }

 private:
  std::optional<std::uint64_t> previous_;
  std::uint64_t index_ = 0;
};

}  // namespace seamtrack::laser_profilometer
