// laser-profilometer: the built-in sensor plugin for a real head: a GenICam camera (Aravis), a
// laser line projector set up and watched over CAN (CANopen-style, head/), and exposures fired on
// a GPIO line. Each exposure: pulse the trigger, stamp the edge, take the frame whose index is the
// trigger's, extract the line. The design and the rules: docs/profilometer.md; this folder's
// README.md lists the parameters.
//
// On the virtual cell (`camera: fake`, `can: simulated`, `trigger: simulated`) the same code runs
// against an in-process fake GigE Vision camera on 127.0.0.1 serving frames the virtual cell
// renders, a simulated head (firmware emulator) on the other end of a socketpair, and a simulated
// trigger line on the world's clock.
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include "aravis_camera.hpp"
#include "camera.hpp"
#include "exposure_queue.hpp"
#include "fake_camera.hpp"
#include "head_client.hpp"
#include "head_emulator.hpp"
#include "line_extraction.hpp"
#include "seamtrack/io/can_pcap.hpp"
#include "seamtrack/io/gpiod_trigger.hpp"
#include "seamtrack/io/simulated_trigger.hpp"
#include "seamtrack/io/slcan.hpp"
#include "seamtrack/io/socketcan.hpp"
#include "seamtrack/sdk.hpp"
#include "seamtrack/virtual/renderer.hpp"
#include "seamtrack/virtual/world.hpp"

namespace {

using namespace seamtrack;
using namespace std::chrono_literals;
namespace lp = seamtrack::laser_profilometer;

constexpr ParamSpec kParams[] = {
    param::string("camera", "fake", "",
                  "the camera: an Aravis device ID (Basler-21234567) or IP address, or `fake`: "
                  "the in-process fake GigE Vision camera serving virtual-cell frames"),
    param::string("can", "simulated", "",
                  "the head's CAN link: `socketcan:IFACE` (can0), `slcan:DEVICE` (a Lawicel "
                  "serial adapter, /dev/ttyACM0), or `simulated`: the simulated head on a "
                  "socketpair"),
    param::integer("can_bitrate", "bit/s", 500000, {10000, 1000000}, "slcan: the CAN bitrate"),
    param::integer("node_id", "", 0x21, {1, 127}, "the head's CANopen node ID"),
    param::string("capture", "", "",
                  "write the CAN traffic to this pcap file (LINKTYPE_CAN_SOCKETCAN); empty: no "
                  "capture"),
    param::string("trigger", "simulated", "gpiod|simulated",
                  "the exposure trigger: a GPIO line through libgpiod, or a simulated line"),
    param::string("gpio_chip", "gpiochip0", "", "gpiod: the chip (path, name, number or label)"),
    param::integer("trigger_out", "", 0, {0, 1023}, "gpiod: the output line's offset"),
    param::integer("trigger_in", "", -1, {-1, 1023},
                   "gpiod: the offset of an input wired to the camera's trigger, whose edges "
                   "stamp the profiles; -1: stamp with the output's own edge"),
    param::number("frame_rate_hz", "Hz", 210.0, {1.0, 10000.0}, "exposures per second"),
    param::number("pulse_us", "us", 50.0, {1.0, 100000.0}, "trigger pulse width"),
    param::number("exposure_us", "us", 100.0, {1.0, 1000000.0}, "camera and head exposure"),
    param::integer("laser_power_pct", "%", 80, {0, 100}, "laser power"),
    param::integer("roi_x", "px", 0, {0, 16384}, "region of interest: first column"),
    param::integer("roi_y", "px", 0, {0, 16384}, "region of interest: first row"),
    param::integer("roi_width", "px", 0, {0, 16384}, "region of interest: width (0: the rest)"),
    param::integer("roi_height", "px", 0, {0, 16384}, "region of interest: height (0: the rest)"),
    param::integer("packet_size", "bytes", 0, {0, 65535},
                   "GigE Vision stream packet size (GevSCPSPacketSize); 0: the camera's, or 8192 "
                   "for the fake camera (loopback has no MTU of 1500)"),
    param::integer("frame_timeout_ms", "ms", 200, {1, 60000},
                   "how long a frame may take after its trigger before it counts as lost"),
    param::integer("exposures_in_flight", "", 4, {1, 6},
                   "exposures fired on schedule while earlier frames are still on their way (in "
                   "real time; on the virtual cell's clock, one at a time)"),
    param::integer("start_timeout_ms", "ms", 5000, {100, 60000},
                   "how long after a start the camera may take to deliver its first frame"),
    param::integer("heartbeat_ms", "ms", 100, {10, 10000}, "heartbeat period, both ways"),
    param::integer("heartbeat_timeout_ms", "ms", 350, {20, 60000},
                   "silence after which the head (or the host) switches the laser off"),
    param::number("over_temperature_c", "degC", 60.0, {20.0, 120.0},
                  "head temperature at which the laser goes off"),
    param::string("virtual_fault", "none",
                  "none|drop-frame|camera-silent|head-silent|over-temperature",
                  "virtual cell only, for tests and drills: at exposure `virtual_fault_at`, the "
                  "fake camera loses that frame, or every frame from then on, or the simulated "
                  "head goes silent, or it overheats"),
    param::integer("virtual_fault_at", "", 100, {0, 1000000000},
                   "the exposure (counted from 0 since configure, without the warm-up exposures "
                   "of each start) at which the fault strikes; camera-silent at 0: from the "
                   "first start's warm-up on"),
    // The fake camera's sensor, on the virtual cell.
    param::integer("width", "px", 1280, {16, 16384}, "fake camera: image width"),
    param::integer("height", "px", 1024, {16, 16384}, "fake camera: image height"),
};

// The virtual cell's side of the hardware: the fake camera drawing the world, the simulated
// head's firmware on the far end of the socketpair. Torn down after the plugin's own side.
struct VirtualHardware {
  std::unique_ptr<virtual_cell::VirtualHead> optics;
  std::mutex optics_mutex;  // the fake camera's thread draws, configure/cleanup replace
  std::unique_ptr<lp::FakeCamera> camera;
  std::unique_ptr<io::CanChannel> head_end;
  std::unique_ptr<laser_head::HeadEmulator> head;
};

Error refuse(std::string message) {
  return make_error(ErrorCode::invalid_argument, std::move(message));
}

class LaserProfilometer final : public Sensor, public SensorModel, public SensorHealth {
 public:
  ~LaserProfilometer() override { shut_down(); }

  Status on_configure(const ParamSet& params) override {
    shut_down();  // what a failed configure left behind
    auto camera = params.get_string("camera");
    auto can = params.get_string("can");
    auto bitrate = params.get_integer("can_bitrate");
    auto node = params.get_integer("node_id");
    auto capture = params.get_string("capture");
    auto trigger = params.get_string("trigger");
    auto chip = params.get_string("gpio_chip");
    auto out = params.get_integer("trigger_out");
    auto in = params.get_integer("trigger_in");
    auto rate = params.get_number("frame_rate_hz");
    auto pulse = params.get_number("pulse_us");
    auto exposure = params.get_number("exposure_us");
    auto power = params.get_integer("laser_power_pct");
    auto roi_x = params.get_integer("roi_x");
    auto roi_y = params.get_integer("roi_y");
    auto roi_w = params.get_integer("roi_width");
    auto roi_h = params.get_integer("roi_height");
    auto packet_size = params.get_integer("packet_size");
    auto frame_timeout = params.get_integer("frame_timeout_ms");
    auto in_flight = params.get_integer("exposures_in_flight");
    auto start_timeout = params.get_integer("start_timeout_ms");
    auto heartbeat = params.get_integer("heartbeat_ms");
    auto heartbeat_timeout = params.get_integer("heartbeat_timeout_ms");
    auto over_temperature = params.get_number("over_temperature_c");
    auto fault = params.get_string("virtual_fault");
    auto fault_at = params.get_integer("virtual_fault_at");
    auto width = params.get_integer("width");
    auto height = params.get_integer("height");
    if (Status s = first_error(camera, can, bitrate, node, capture, trigger, chip, out, in, rate,
                               pulse, exposure, power, roi_x, roi_y, roi_w, roi_h, packet_size,
                               frame_timeout, in_flight, start_timeout, heartbeat,
                               heartbeat_timeout, over_temperature, fault, fault_at, width, height);
        !s)
      return s;
    if (*heartbeat_timeout <= 2 * *heartbeat)
      return refuse(
          fmt::format("heartbeat_timeout_ms is {}: it must exceed two heartbeat periods ({} ms)",
                      *heartbeat_timeout, 2 * *heartbeat));
    period_ = Duration(static_cast<std::int64_t>(1e9 / *rate));
    pulse_width_ = Duration(static_cast<std::int64_t>(*pulse * 1e3));
    if (pulse_width_ >= period_)
      return refuse(fmt::format("pulse_us is {}: it must be shorter than a frame period ({} us)",
                                *pulse, period_.count() / 1000));
    frame_timeout_ = std::chrono::milliseconds(*frame_timeout);
    start_timeout_ = std::chrono::milliseconds(*start_timeout);

    world_ = virtual_cell::current_world();
    clock_ = world_ ? static_cast<Clock*>(&world_->clock()) : &system_clock();
    const bool fake_camera = *camera == "fake", simulated_head = *can == "simulated",
               simulated_trigger = *trigger == "simulated";
    if (fake_camera && !simulated_trigger)
      return refuse(
          "camera `fake` is exposed by the simulated trigger line: set trigger: simulated");
    if ((fake_camera || simulated_head) && !world_) {
      // Alone (the conformance kit, a bench): a world of its own, in real time.
      auto own = virtual_cell::World::create(virtual_cell::WorldConfig{});
      if (!own) return own.error();
      world_ = *own;
      clock_ = &system_clock();
      log().info("no world configured: the fake camera looks at '{}' from a fixed pose",
                 world_->scene().name());
    }
    if ((*fault == "drop-frame" || *fault == "camera-silent") && !fake_camera)
      return refuse(fmt::format("virtual_fault `{}` needs the fake camera (camera: fake)", *fault));
    if ((*fault == "head-silent" || *fault == "over-temperature") && !simulated_head)
      return refuse(
          fmt::format("virtual_fault `{}` needs the simulated head (can: simulated)", *fault));
    // A clock that stands still while the host waits for a frame (the virtual cell's) has every
    // frame on time: one exposure at a time keeps the schedule exact.
    const bool real_time = clock_ == &system_clock();
    exposures_ = std::make_unique<lp::ExposureQueue>(lp::ExposureQueue::Options{
        .period = period_,
        .in_flight = real_time ? static_cast<std::size_t>(*in_flight) : 1,
        .frame_timeout = frame_timeout_});
    fault_ = *fault == "none" ? std::string() : *fault;
    fault_at_ = static_cast<std::uint64_t>(*fault_at);
    virtual_ = std::make_unique<VirtualHardware>();

    // The trigger first: the fake camera attaches to it.
    if (simulated_trigger) {
      auto line = io::SimulatedTriggerLine::create(*clock_);
      if (!line) return line.error();
      simulated_line_ = line->get();
      trigger_ = std::move(line).value();
      stamp_with_input_ = true;  // the simulated line loops its output back to its input
    } else {
      io::GpiodTriggerOptions options;
      options.chip = *chip;
      options.output_offset = static_cast<unsigned>(*out);
      if (*in >= 0) options.input_offset = static_cast<unsigned>(*in);
      auto line = io::GpiodTriggerLine::open(options);
      if (!line) return line.error().with_source("trigger");
      trigger_ = std::move(line).value();
      stamp_with_input_ = *in >= 0;
    }

    // The camera.
    lp::AravisCameraOptions camera_options;
    camera_options.device = *camera;
    camera_options.packet_size = static_cast<int>(*packet_size);
    lp::RegionOfInterest roi{static_cast<int>(*roi_x), static_cast<int>(*roi_y),
                             static_cast<int>(*roi_w), static_cast<int>(*roi_h)};
    if (fake_camera) {
      virtual_cell::CameraSettings settings;
      settings.width = static_cast<int>(*width);
      settings.height = static_cast<int>(*height);
      if (Status s = settings.validate(); !s) return s;
      image_width_ = settings.width;
      image_height_ = settings.height;
      virtual_->optics =
          std::make_unique<virtual_cell::VirtualHead>(world_, settings, "laser-profilometer");
      VirtualHardware* hardware = virtual_.get();
      auto draw = [hardware](std::uint64_t frame_id, Timestamp trigger_time,
                             std::span<std::uint8_t> pixels, int w, int h) {
        std::lock_guard lock(hardware->optics_mutex);
        const auto& camera = hardware->optics->camera();
        if (w == camera.width && h == camera.height)
          hardware->optics->render(trigger_time, frame_id, pixels);
      };
      // One fake camera per host (its GVCP port): wait for another run's to finish.
      lp::FakeCameraOptions fake_options;
      fake_options.port_wait = 120s;
      fake_options.on_wait = [this](const std::string& what) { log().info("{}", what); };
      auto fake = lp::FakeCamera::start(*clock_, draw, fake_options);
      if (!fake) return fake.error().with_source("camera");
      virtual_->camera = std::move(fake).value();
      virtual_->camera->attach(*simulated_line_);
      if (fault_ == "camera-silent" && fault_at_ == 0)
        virtual_->camera->drop_frames_from_trigger(0);
      camera_options.device = virtual_->camera->device_id();
      if (camera_options.packet_size == 0) camera_options.packet_size = 8192;
      // The fake camera's sensor is larger than the virtual head's: the frames are its size.
      roi = {0, 0, settings.width, settings.height};
    }
    auto opened = lp::AravisCamera::open(camera_options);
    if (!opened) return opened.error().with_source("camera");
    camera_ = std::move(opened).value();
    lp::CameraSettings settings;
    settings.trigger = lp::TriggerMode::line;
    settings.exposure_us = *exposure;
    settings.roi = roi;
    if (Status s = camera_->configure(settings); !s)
      return std::move(s).error().with_source("camera");
    if (auto accepted = camera_->read_back(); accepted && !fake_camera) {
      image_width_ = accepted->roi.x + accepted->roi.width;
      image_height_ = accepted->roi.y + accepted->roi.height;
    }

    // The head.
    std::unique_ptr<io::CanChannel> channel;
    if (simulated_head) {
      int ends[2];
      if (socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, ends) != 0)
        return make_error(ErrorCode::io, fmt::format("socketpair: {}", std::strerror(errno)));
      auto host = io::FdCanChannel::adopt(ends[0], {.description = "socketpair (simulated head)"});
      auto head = io::FdCanChannel::adopt(ends[1], {.description = "socketpair (host)"});
      if (!host || !head) {
        ::close(ends[0]), ::close(ends[1]);
        return (host ? head.error() : host.error()).with_source("can");
      }
      channel = std::move(host).value();
      virtual_->head_end = std::move(head).value();
      laser_head::HeadEmulatorOptions firmware;
      firmware.node = static_cast<unsigned>(*node);
      firmware.log = log();
      // The head's link runs in real time, also on the virtual cell: heartbeats are about the
      // wire, and simulated time jumps between scans.
      auto emulator =
          laser_head::HeadEmulator::create(*virtual_->head_end, system_clock(), firmware);
      if (!emulator) return emulator.error().with_source("can");
      virtual_->head = std::move(emulator).value();
      virtual_->head->start_thread();
    } else if (can->starts_with("socketcan:")) {
      io::SocketCanOptions options;
      options.interface = can->substr(10);
      auto socket = io::open_socketcan(options);
      if (!socket) return socket.error().with_source("can");
      channel = std::move(socket).value();
    } else if (can->starts_with("slcan:")) {
      io::SlcanOptions options;
      options.device = can->substr(6);
      options.bitrate = static_cast<std::uint32_t>(*bitrate);
      auto serial = io::open_slcan(options);
      if (!serial) return serial.error().with_source("can");
      channel = std::move(serial).value();
    } else {
      return refuse(
          fmt::format("can is `{}`: use socketcan:IFACE, slcan:DEVICE or simulated", *can));
    }
    if (!capture->empty()) {
      auto writer = io::CanPcapWriter::create(*capture);
      if (!writer) return writer.error().with_source("capture");
      channel =
          std::make_unique<io::CapturingCanChannel>(std::move(channel), std::move(writer).value());
    }
    channel_ = std::move(channel);
    laser_head::HeadClientOptions client;
    client.node = static_cast<unsigned>(*node);
    client.host_heartbeat_period = client.head_heartbeat_period =
        std::chrono::milliseconds(*heartbeat);
    client.head_heartbeat_timeout = client.head_consumer_timeout =
        std::chrono::milliseconds(*heartbeat_timeout);
    client.log = log();
    auto head = laser_head::HeadClient::create(*channel_, system_clock(), client);
    if (!head) return head.error().with_source("can");
    head_ = std::move(head).value();
    if (Status s = head_->boot(); !s) return s;
    head_->start_thread();
    if (Status s = first_error(
            head_->set_over_temperature_limit(*over_temperature),
            head_->set_laser_power(static_cast<int>(*power)),
            head_->set_exposure(std::chrono::microseconds(static_cast<std::int64_t>(*exposure))));
        !s)
      return s;
    log().info("camera {}, head 0x{:02x} over {}, trigger {}, {} Hz, {} exposure{} in flight",
               camera_->describe(), *node, channel_->describe(), trigger_->describe(), *rate,
               exposures_->options().in_flight, exposures_->options().in_flight == 1 ? "" : "s");
    return {};
  }

  Status on_activate() override {
    if (Status s = head_->set_laser_enabled(true); !s) return s;
    Status started = camera_->start();
    if (started) started = warm_up();
    if (!started) {
      (void)camera_->stop();
      (void)head_->set_laser_enabled(false);
    }
    return started;
  }

  Status on_deactivate() override {
    const Status laser = head_->set_laser_enabled(false);
    const Status camera = camera_->stop();
    return first_error(laser, camera);
  }

  Status on_cleanup() override {
    shut_down();
    return {};
  }
  Status on_shutdown() override {
    shut_down();
    return {};
  }
  Status on_error() override {
    if (head_) (void)head_->set_laser_enabled(false);
    return {};
  }

  // The exposures keep their schedule: fired when due (up to `exposures_in_flight` awaiting their
  // frames), while waiting for the oldest one's frame.
  Result<Profile> next_profile(Duration timeout) override {
    const Timestamp deadline = Timestamp::now() + timeout;
    for (;;) {
      if (Status s = head_->health(); !s) {
        set_error(s.error().message);
        return s.error();
      }
      while (exposures_->may_fire() &&
             (exposures_->empty() || clock_->now() >= exposures_->due(clock_->now()))) {
        if (Status s = fire_counted(); !s) return s.error();
      }
      // Until the oldest frame is overdue, or (with room in flight) the next exposure is due: in
      // real time, where the cell's clock is CLOCK_MONOTONIC.
      Timestamp wait_until = std::min(deadline, exposures_->expiry());
      if (exposures_->may_fire()) wait_until = std::min(wait_until, exposures_->due(clock_->now()));
      auto frame = camera_->next_frame(wait_until);
      if (!frame) {
        set_error(frame.error().message);
        return frame.error();
      }
      if (!*frame) {
        if (auto lost = exposures_->expire(Timestamp::now())) {
          ++dropped_;
          log().warn("frame {} lost: none within {} ms of its trigger: {} dropped in all",
                     lost->index - first_index_, frame_timeout_.count() / 1000000, dropped_.load());
        }
        if (Timestamp::now() >= deadline)
          return make_error(ErrorCode::timeout,
                            fmt::format("no frame from {} within {} ms", camera_->describe(),
                                        timeout.count() / 1000000));
        continue;
      }
      lp::Frame& f = **frame;
      if (f.index < first_index_) continue;  // a late frame of the warm-up
      const lp::ExposureQueue::Match m = exposures_->match(f.index);
      if (m.lost > 0) {
        dropped_ += m.lost;
        log().warn("{} frame{} lost before frame {} (frame ID {}): {} dropped in all", m.lost,
                   m.lost == 1 ? "" : "s", f.index - first_index_, f.frame_id, dropped_.load());
      }
      if (!m.exposure) {
        ++unmatched_;  // a frame nobody waits for (late, or noise on the line): never paired
        continue;
      }
      Profile profile;
      profile.trigger_time = m.exposure->edge;
      profile.frame_id = f.index - first_index_;
      extractor_.extract({f.pixels.data(), f.width, f.height, f.width}, profile.points);
      ++frames_;
      return profile;
    }
  }

  // SensorModel: the datasheet of the virtual cell's head (a real head's datasheet values come
  // with its first calibration, which starts from these).
  [[nodiscard]] model::Parameters nominal_parameters() const override {
    return virtual_cell::virtual_head_datasheet();
  }
  [[nodiscard]] int image_width() const override { return image_width_; }
  [[nodiscard]] int image_height() const override { return image_height_; }

  [[nodiscard]] SensorHealthReport health() const override {
    SensorHealthReport report;
    report.triggers = triggers_;
    report.frames = frames_;
    report.dropped_frames = dropped_;
    std::lock_guard lock(health_mutex_);
    if (camera_) report.incomplete_frames = camera_->counters().incomplete;
    if (trigger_) report.missed_edges = trigger_->counters().lost;
    if (head_) {
      const laser_head::HeadReport head = head_->report();
      // In its error state the client has switched the laser off (and stopped the heartbeat
      // the head's interlock needs), whatever the last status said.
      report.laser_on = head.laser_on() && head.state != laser_head::ClientState::error;
      report.head_state =
          head.head_state ? std::string(canopen::to_string(*head.head_state)) : std::string("-");
      if (auto t = head.temperature_celsius()) report.head_temperature_c = *t;
      if (head.error) report.error = head.error->message;
    }
    if (report.error.empty()) report.error = error_;
    return report;
  }

  void* query_capability(std::string_view id) noexcept override {
    return provide_capabilities<SensorModel, SensorHealth>(this, id);
  }

 private:
  // One exposure when it is due on the cell's clock: the trigger pulse; returns its edge (the
  // input's rising edge where the input is wired, else the output's own).
  Result<Timestamp> expose(Timestamp due) {
    if (const Duration wait = due - clock_->now(); wait > Duration::zero()) clock_->sleep_for(wait);
    auto rising = trigger_->pulse(pulse_width_);
    if (!rising) return rising.error();
    if (!stamp_with_input_) return *rising;
    for (;;) {
      auto edge = trigger_->wait_edge(clock_->now() + 10 * period_);
      if (!edge) return edge.error();
      if (!*edge)
        return make_error(
            ErrorCode::unavailable,
            fmt::format("{}: the trigger input saw no edge of the pulse", trigger_->describe()));
      if ((*edge)->type == io::EdgeType::rising) {
        const Timestamp stamp = (*edge)->time;
        (void)trigger_->wait_edge(clock_->now());  // the falling edge, if it is there
        return stamp;
      }
    }
  }

  // An exposure that makes a profile (counted; the virtual faults strike at theirs).
  Status fire_counted() {
    if (triggers_ == fault_at_ && virtual_) {
      const std::uint64_t next = virtual_->camera ? virtual_->camera->counters().triggers : 0;
      if (fault_ == "drop-frame" && virtual_->camera) virtual_->camera->drop_frame_of_trigger(next);
      if (fault_ == "camera-silent" && virtual_->camera)
        virtual_->camera->drop_frames_from_trigger(next);
      if (fault_ == "head-silent" && virtual_->head) virtual_->head->set_faults({.mute = true});
      if (fault_ == "over-temperature" && virtual_->head)
        virtual_->head->set_faults({.forced_temperature_celsius = 95.0});
    }
    const Timestamp due = exposures_->due(clock_->now());
    auto edge = expose(due);
    if (!edge) return edge.error();
    exposures_->fired(due, *edge, Timestamp::now());
    ++triggers_;
    return {};
  }

  // After a start, exposures until the camera delivers a frame (its stream is up, its trigger
  // wired): the profiles then start on schedule, and a camera that sends nothing is refused here,
  // with its cause, rather than by the first scan. These exposures are not counted.
  Status warm_up() {
    const Timestamp start = Timestamp::now(), give_up = start + start_timeout_;
    exposures_->restart(clock_->now(), 0);
    std::uint64_t fired = 0;
    Timestamp due;
    for (;;) {
      due = exposures_->due(clock_->now());
      auto edge = expose(due);
      if (!edge) return edge.error();
      exposures_->fired(due, *edge, Timestamp::now());
      ++fired;
      const Timestamp wait_until =
          std::min(give_up, Timestamp::now() + std::max<Duration>(frame_timeout_, 1s));
      auto frame = camera_->next_frame(wait_until);
      if (!frame) return frame.error();
      if (*frame) break;
      if (Timestamp::now() >= give_up)
        return make_error(
            ErrorCode::unavailable,
            fmt::format("{} sent no frame within {} ms of the start ({} trigger{} on {}): check "
                        "the trigger wiring (TriggerSource Line1), the stream (packet size, a "
                        "firewall on the GVSP port) and the exposure",
                        camera_->describe(), start_timeout_.count() / 1000000, fired,
                        fired == 1 ? "" : "s", trigger_->describe()));
    }
    first_index_ = fired;  // the camera's index of the first counted exposure
    exposures_->restart(due + period_, fired);
    return {};
  }

  void set_error(std::string message) {
    std::lock_guard lock(health_mutex_);
    error_ = std::move(message);
  }

  // Laser off first, then the camera, then the virtual side; safe to call twice.
  void shut_down() {
    std::lock_guard lock(health_mutex_);
    if (head_) {
      (void)head_->stop();
      head_->stop_thread();
    }
    if (camera_) (void)camera_->stop();
    camera_.reset();
    head_.reset();
    channel_.reset();
    if (virtual_ && virtual_->camera) virtual_->camera->detach();
    trigger_.reset();
    simulated_line_ = nullptr;
    virtual_.reset();
  }

  std::shared_ptr<virtual_cell::World> world_;
  Clock* clock_ = &system_clock();
  std::unique_ptr<VirtualHardware> virtual_;
  std::unique_ptr<io::TriggerLine> trigger_;
  io::SimulatedTriggerLine* simulated_line_ = nullptr;
  bool stamp_with_input_ = false;
  std::unique_ptr<lp::Camera> camera_;
  std::unique_ptr<io::CanChannel> channel_;
  std::unique_ptr<laser_head::HeadClient> head_;
  sensors::LineExtractor extractor_;
  Duration period_{}, pulse_width_{}, frame_timeout_{}, start_timeout_{};
  std::unique_ptr<lp::ExposureQueue> exposures_;
  std::uint64_t first_index_ = 0;  // the camera's index of the first counted exposure
  std::atomic<std::uint64_t> triggers_ = 0, frames_ = 0, dropped_ = 0, unmatched_ = 0;
  int image_width_ = 0, image_height_ = 0;
  std::string fault_;  // virtual_fault, empty for none
  std::uint64_t fault_at_ = 0;
  mutable std::mutex health_mutex_;
  std::string error_;
};

}  // namespace

SEAMTRACK_PLUGIN(LaserProfilometer, "laser-profilometer", "0.1.0", "seamtrack",
                 "laser profilometer: GenICam camera (Aravis), laser head over CAN (CANopen), "
                 "exposures on a GPIO trigger, line extraction",
                 kParams)
