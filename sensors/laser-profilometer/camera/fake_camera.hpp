// An in-process GigE Vision camera on 127.0.0.1 (Aravis' ArvGvFakeCamera) that serves images we
// draw, exposed by the simulated trigger line: the camera the virtual cell's profilometer is
// tested with, reached through the same AravisCamera code as a real one.
//
// Aravis' GV fake camera sends frames only in free run or on a software trigger (Aravis issue
// #564), and its TriggerSource has no Line1. So it is started with an adjusted copy of its own
// GenICam XML: the TriggerSource entry `Software` (register value 1) is named `Line1`, and an SFNC
// `ExposureTime` shares the `ExposureTimeAbs` register. Each rising edge of the simulated line
// then writes the software-trigger register, which exposes exactly one frame. Only names changed;
// the registers are the fake camera's own.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "seamtrack/clock.hpp"
#include "seamtrack/error.hpp"
#include "seamtrack/io/simulated_trigger.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack::laser_profilometer {

// Draws one Mono8 image (row-major, rows packed) for the frame with block ID `frame_id`, exposed
// by the edge at `trigger_time` (free run: the clock's time when the frame is made). Called on
// the fake camera's own thread.
using FrameRenderer = std::function<void(std::uint64_t frame_id, Timestamp trigger_time,
                                         std::span<std::uint8_t> pixels, int width, int height)>;

struct FakeCameraOptions {
  std::string serial = "LASER01";  // the device ID is "Aravis-Fake-" + serial
  std::string interface_address = "127.0.0.1";
  // How long a trigger waits for the camera to take the previous one (the pulse blocks meanwhile).
  // A trigger that finds the camera still busy after that is ignored and counted, as a real
  // camera ignores a trigger during its readout.
  Duration busy_wait = std::chrono::seconds(1);
  // How often the camera's thread looks for a trigger (arv_fake_camera_set_trigger_frequency): the
  // latency from edge to exposure is up to one period. Aravis' default is 25 Hz (40 ms).
  double trigger_poll_hz = 1000;
  // Aravis binds the GVCP port (3956) with SO_REUSEADDR, so a second fake camera on the host
  // starts "fine" and the two then answer each other's clients. start() therefore takes a turn
  // (flock on /tmp/seamtrack-fake-camera-<address>.lock, held while the camera lives) and checks
  // that the port is free, waiting up to this long for another process's camera to go (0: fail
  // at once).
  Duration port_wait = Duration(0);
  // Told once, with what is waited for, when start() has to wait for the port (for a log line).
  std::function<void(const std::string&)> on_wait;
};

struct FakeCameraCounters {
  std::uint64_t triggers = 0;     // rising edges accepted while armed (each one exposes)
  std::uint64_t frames = 0;       // images drawn and sent
  std::uint64_t dropped = 0;      // frames dropped by fault injection: ID used, nothing sent
  std::uint64_t ignored = 0;      // edges while not armed (not acquiring, or not on Line1)
  std::uint64_t busy = 0;         // triggers ignored because the previous one was not taken
  std::uint64_t unsupported = 0;  // frames in a pixel format other than Mono8: sent blank
};

class FakeCamera {
 public:
  // Starts the camera's GVCP/GVSP thread on `interface_address`. `clock` (free-run stamps) must
  // outlive the camera. Fails when the GVCP port stays taken (one fake camera per host at a time).
  static Result<std::unique_ptr<FakeCamera>> start(Clock& clock, FrameRenderer renderer,
                                                   FakeCameraOptions options = {});
  ~FakeCamera();  // detaches from the line, stops the thread
  FakeCamera(const FakeCamera&) = delete;
  FakeCamera& operator=(const FakeCamera&) = delete;

  // Exposes a frame on each rising edge of `line` while armed (TriggerMode=On, TriggerSource=Line1,
  // acquiring). `line` must outlive the attachment (detach() or destruction).
  void attach(io::SimulatedTriggerLine& line);
  void detach();

  // Fault injection: the frame of accepted trigger number `trigger` (0-based, counting
  // counters().triggers) is lost on the way: its block ID is used up, nothing is sent, as when
  // every packet of a frame is lost.
  void drop_frame_of_trigger(std::uint64_t trigger);
  // Every frame from accepted trigger number `trigger` on is lost (a cut stream).
  void drop_frames_from_trigger(std::uint64_t trigger);

  [[nodiscard]] std::string device_id() const;  // "Aravis-Fake-LASER01"
  [[nodiscard]] std::string address() const;    // "127.0.0.1"
  [[nodiscard]] FakeCameraCounters counters() const;

  struct State;

 private:
  explicit FakeCamera(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

// The adjustment described above, on the fake camera's GenICam XML text; an error names the part
// of the XML that was not found (a newer Aravis changed it).
Result<std::string> adjust_fake_camera_xml(std::string xml);

}  // namespace seamtrack::laser_profilometer
