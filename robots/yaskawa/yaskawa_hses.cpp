// yaskawa-hses: the robot link for Yaskawa YRC1000 / DX200 / FS100 controllers over the High
// Speed Ethernet Server protocol (docs/yaskawa.md). Poses are the flange in the base frame (0x75,
// instance 101, tool 0), stamped at the midpoint of their round trip; moves are 0x8A linear
// absolute at V speed; variables, position variables, jobs, a pose stream, path correction and,
// with `station`, a positioner (the station's axis 1: 0x75 instance 20 + S pulses, 0x8B moves of
// the station group alone) are capabilities.
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "hses_client.hpp"
#include "seamtrack/pose_buffer.hpp"
#include "seamtrack/sdk.hpp"
#include "seamtrack/virtual/world.hpp"

namespace {

using namespace seamtrack;
using namespace seamtrack::yaskawa;
using namespace std::chrono_literals;

constexpr ParamSpec kParams[] = {
    param::required(
        param::string("host", "", "", "the controller's address (HSES must be enabled on it)")),
    param::integer("port", "", kRobotControlPort, {1, 65535}, "HSES robot-control port"),
    param::integer("timeout_ms", "ms", 200, {1, 10000},
                   "wait for each reply; a real controller answers within 15-20 ms"),
    param::integer("retries", "", 2, {0, 10}, "further attempts of a read after a timeout"),
    param::integer("robot", "", 1, {1, 8}, "the robot's control group: 1 = R1"),
    param::number("max_speed_mm_s", "mm/s", 250.0, {0.1, 2000.0},
                  "fastest linear speed a move may command"),
    param::number("stream_rate_hz", "Hz", 0.0, {0.0, 500.0},
                  "pose stream started on activation (0: only on request, through the "
                  "pose-stream capability)"),
    param::number("max_gap_ms", "ms", 100.0, {1.0, 10000.0},
                  "longest interval of the pose stream that is interpolated across"),
    param::integer("shift_variable", "", 10, {-1, 127},
                   "path correction: the P variable the weld job shifts its path by (SFTON P010 "
                   "BF); each offset is written to it in the base frame. -1: no path correction"),
    param::number("max_path_offset_mm", "mm", 10.0, {0.0, 100.0},
                  "path correction: the largest offset per axis; a larger one is refused"),
    param::integer("station", "", 0, {0, 24},
                   "positioner: the station control group whose axis 1 it is (1 = S1); 0: none"),
    param::number("station_pulses_per_deg", "pulses/deg", 1000.0, {1e-3, 1e7},
                  "positioner: encoder pulses per degree of the station's axis 1 (a controller "
                  "parameter: the encoder's resolution times the gear ratio)"),
    param::number("station_full_speed_deg_s", "deg/s", 90.0, {0.1, 3600.0},
                  "positioner: the axis's speed at 100 % (moves are sent in % of it)"),
};

Timestamp monotonic(std::chrono::steady_clock::time_point t) {
  return Timestamp::from_ns(
      std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count());
}

// The variable types of the protocol and their ranges.
struct VariableSpec {
  VariableType type;
  double lowest, highest;
};
VariableSpec spec_of(VariableKind kind) {
  switch (kind) {
    case VariableKind::byte:
      return {VariableType::b, 0, 255};
    case VariableKind::integer:
      return {VariableType::i, -32768, 32767};
    case VariableKind::double_integer:
      return {VariableType::d, -2147483648.0, 2147483647.0};
    case VariableKind::real:
      return {VariableType::r, -std::numeric_limits<float>::max(),
              std::numeric_limits<float>::max()};
  }
  return {VariableType::b, 0, 0};
}

class YaskawaHses final : public RobotLink,
                          public Motion,
                          public Variables,
                          public Jobs,
                          public PoseStream,
                          public PathCorrection,
                          public Positioner {
 public:
  ~YaskawaHses() override { (void)stop_streaming(); }

  Status on_configure(const ParamSet& params) override {
    auto host = params.get_string("host");
    auto port = params.get_integer("port");
    auto timeout = params.get_integer("timeout_ms");
    auto retries = params.get_integer("retries");
    auto robot = params.get_integer("robot");
    auto speed = params.get_number("max_speed_mm_s");
    auto rate = params.get_number("stream_rate_hz");
    auto gap = params.get_number("max_gap_ms");
    auto shift = params.get_integer("shift_variable");
    auto max_offset = params.get_number("max_path_offset_mm");
    auto station = params.get_integer("station");
    auto pulses = params.get_number("station_pulses_per_deg");
    auto station_speed = params.get_number("station_full_speed_deg_s");
    if (Status s = first_error(host, port, timeout, retries, robot, speed, rate, gap, shift,
                               max_offset, station, pulses, station_speed);
        !s)
      return s;
    auto controller = resolve(*host, static_cast<std::uint16_t>(*port));
    if (!controller) return controller.error();
    ClientOptions options;
    options.controller = *controller;
    options.timeout = std::chrono::milliseconds(*timeout);
    options.read_retries = static_cast<int>(*retries);
    auto client = HsesClient::open(options);
    if (!client) return client.error();
    client_ = std::move(client).value();
    robot_ = static_cast<std::uint8_t>(*robot);
    max_speed_mm_s_ = *speed;
    stream_rate_hz_ = *rate;
    max_gap_ = Duration(std::llround(*gap * 1e6));
    shift_variable_ = static_cast<int>(*shift);
    max_path_offset_mm_ = *max_offset;
    offset_ = {};
    station_ = static_cast<std::uint8_t>(*station);
    station_pulses_per_deg_ = *pulses;
    station_full_speed_deg_s_ = *station_speed;
    station_target_.reset();
    // On the virtual cell the link stamps poses on the world's simulated clock, like the
    // simulated robot, so that they meet the simulated profilometer's triggers.
    world_ = virtual_cell::current_world();
    clock_ = world_ ? &world_->clock() : &system_clock();
    log().info("controller {} (R{}{}), timeout {} ms, {} read retries", controller->text(), robot_,
               station_ > 0 ? fmt::format(", positioner S{} at {} pulses/deg", station_,
                                          station_pulses_per_deg_)
                            : "",
               *timeout, *retries);
    return {};
  }

  Status on_activate() override {
    auto status = client_->read(StatusRead{});
    if (!status)
      return make_error(status.error().code,
                        fmt::format("the controller does not answer: {} (is HSES enabled and the "
                                    "address right?)",
                                    status.error().message));
    const RobotStatus& s = status->value;
    log().info("{} mode, remote {}, servo {}{}{}", s.play ? "play" : "teach",
               s.remote ? "on" : "off", s.servo_on ? "on" : "off", s.alarm ? ", ALARM" : "",
               s.hold_pendant || s.hold_external || s.hold_command ? ", held" : "");
    link_lost_ = false;
    station_target_.reset();
    if (stream_rate_hz_ > 0) return start_streaming(stream_rate_hz_);
    return {};
  }

  Status on_deactivate() override {
    (void)stop_streaming();
    auto moving = is_moving();
    if (moving && *moving) return stop();
    return {};
  }

  Status on_cleanup() override {
    (void)stop_streaming();
    client_.reset();
    world_.reset();
    clock_ = &system_clock();
    return {};
  }

  // ---- poses ----
  Result<TimedPose> read_pose() override {
    auto position =
        client_->read(PositionRead{ControlGroup::robot, robot_, PositionKind::cartesian});
    if (!position) return std::move(position).error();
    return timed_pose(*position);
  }

  // ---- motion ----
  Status move_linear(const Pose& target, double speed_mm_s) override {
    if (link_lost_) return link_lost_error();
    if (!(speed_mm_s > 0 && speed_mm_s <= max_speed_mm_s_))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("speed {} mm/s is outside (0, {}] (max_speed_mm_s)", speed_mm_s,
                                    max_speed_mm_s_));
    CartesianMove move;
    move.type = CartesianMoveType::linear_absolute;
    move.robot_group = robot_;
    move.speed = {SpeedClass::linear, speed_mm_s};
    move.frame = MoveFrame::base;
    move.target = to_yaskawa(target);
    return confirmed(client_->command(move), "move");
  }

  Result<bool> is_moving() override {
    if (link_lost_) return link_lost_error();
    auto status = client_->read(StatusRead{});
    if (status) return status->value.running;
    if (status.error().code != ErrorCode::timeout) return std::move(status).error();
    // The link is gone while the robot may be moving: hold it (best effort: the hold may not
    // arrive either), refuse further motion, and tell the caller.
    (void)client_->command(SwitchCommand{Switch::hold, true});
    link_lost_ = true;
    log().error("link lost: {}; hold sent", status.error().message);
    return link_lost_error();
  }

  Status stop() override {
    // HOLD decelerates to a standstill; releasing it does not resume a 0x8A move.
    if (Status s = client_->command(SwitchCommand{Switch::hold, true}); !s) return s;
    return client_->command(SwitchCommand{Switch::hold, false});
  }

  // ---- variables ----
  Result<double> read_variable(VariableKind kind, int index) override {
    if (Status s = check_index(index, 0, 65535); !s) return s.error();
    auto value = client_->read(VariableRead{spec_of(kind).type, static_cast<std::uint16_t>(index)});
    if (!value) return std::move(value).error();
    return std::visit([](auto v) { return static_cast<double>(v); }, value->value);
  }

  Status write_variable(VariableKind kind, int index, double value) override {
    if (Status s = check_index(index, 0, 65535); !s) return s;
    const VariableSpec spec = spec_of(kind);
    const bool integral = kind != VariableKind::real;
    if (!std::isfinite(value) || value < spec.lowest || value > spec.highest ||
        (integral && value != std::round(value)))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("{} does not fit the variable ({} {} to {})", value,
                                    integral ? "integers" : "reals", spec.lowest, spec.highest));
    VariableValue v;
    switch (kind) {
      case VariableKind::byte:
        v = static_cast<std::uint8_t>(value);
        break;
      case VariableKind::integer:
        v = static_cast<std::int16_t>(value);
        break;
      case VariableKind::double_integer:
        v = static_cast<std::int32_t>(value);
        break;
      case VariableKind::real:
        v = static_cast<float>(value);
        break;
    }
    return client_->command(VariableWrite{static_cast<std::uint16_t>(index), v});
  }

  Result<Pose> read_position_variable(int index) override {
    if (Status s = check_index(index, 0, 127); !s) return s.error();
    auto position = client_->read(PositionVariableRead{static_cast<std::uint16_t>(index)});
    if (!position) return std::move(position).error();
    const auto* cartesian = std::get_if<CartesianPosition>(&position->value);
    if (!cartesian || cartesian->frame != CartesianFrame::base)
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("P{:03} is not a base-frame Cartesian position", index));
    return pose_from_yaskawa(cartesian->pose);
  }

  Status write_position_variable(int index, const Pose& pose) override {
    if (Status s = check_index(index, 0, 127); !s) return s;
    CartesianPosition position;
    position.frame = CartesianFrame::base;
    position.pose = to_yaskawa(pose);
    return client_->command(PositionVariableWrite{static_cast<std::uint16_t>(index), position});
  }

  // ---- jobs ----
  Status select_job(std::string_view name, int line) override {
    JobSelect select;
    select.name = std::string(name);
    select.line = static_cast<std::uint32_t>(std::max(line, 0));
    return client_->command(select);
  }
  Status start_job() override { return client_->command(JobStart{}); }

  // ---- pose stream ----
  Status start_streaming(double rate_hz) override {
    if (!(rate_hz > 0 && rate_hz <= 500))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("stream rate {} Hz is outside (0, 500]", rate_hz));
    (void)stop_streaming();
    PoseBufferOptions options;
    options.capacity = 1 << 16;
    options.max_gap = max_gap_;
    options.max_extrapolation = Duration(0);
    {
      const std::lock_guard held(stream_mutex_);
      buffer_ = std::make_unique<PoseBuffer>(options);
      stats_ = {};
      stream_started_ = std::chrono::steady_clock::now();
      last_sample_.reset();
    }
    const auto period = std::chrono::nanoseconds(std::llround(1e9 / rate_hz));
    streamer_ = std::jthread([this, period](std::stop_token stop) { stream(stop, period); });
    log().info("streaming poses at {} Hz", rate_hz);
    return {};
  }

  Status stop_streaming() override {
    if (streamer_.joinable()) {
      streamer_.request_stop();
      streamer_.join();
    }
    return {};
  }

  Result<Pose> streamed_pose_at(Timestamp t) override {
    const std::lock_guard held(stream_mutex_);
    if (!buffer_)
      return make_error(ErrorCode::invalid_state, "no pose stream: call start_streaming first");
    return buffer_->pose_at(t);
  }

  [[nodiscard]] PoseStreamStats stream_stats() const override {
    const std::lock_guard held(stream_mutex_);
    PoseStreamStats s = stats_;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - stream_started_).count();
    s.rate_hz = seconds > 0 ? double(s.samples) / seconds : 0;
    return s;
  }

  // ---- path correction: the weld job's shift variable ----
  Status set_path_offset(const Eigen::Vector3d& offset_mm, Duration data_age) override {
    if (Status s = check_path_offset(offset_mm, max_path_offset_mm_, "max_path_offset_mm"); !s)
      return s;
    CartesianPosition shift;
    shift.frame = CartesianFrame::base;
    shift.pose = {offset_mm.x(), offset_mm.y(), offset_mm.z(), 0, 0, 0};
    if (Status s = client_->command(
            PositionVariableWrite{static_cast<std::uint16_t>(shift_variable_), shift});
        !s)
      return s;
    const std::lock_guard held(stream_mutex_);
    offset_.record(offset_mm, data_age);
    return {};
  }
  Status clear_path_offset() override {
    return set_path_offset(Eigen::Vector3d::Zero(), Duration(0));
  }
  [[nodiscard]] PathOffsetState path_offset() const override {
    const std::lock_guard held(stream_mutex_);
    return offset_;
  }

  // ---- positioner: the station's axis 1 ----
  Status move_axis(double angle_deg, double speed_deg_s) override {
    if (link_lost_) return link_lost_error();
    if (!(speed_deg_s > 0 && speed_deg_s <= station_full_speed_deg_s_))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("axis speed {} deg/s is outside (0, {}] "
                                    "(station_full_speed_deg_s)",
                                    speed_deg_s, station_full_speed_deg_s_));
    const double pulses = std::round(angle_deg * station_pulses_per_deg_);
    if (!(std::abs(pulses) <= double(std::numeric_limits<std::int32_t>::max())))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("axis target {} deg is beyond the station's pulse range "
                                    "({} pulses/deg)",
                                    angle_deg, station_pulses_per_deg_));
    PulseMove move;
    move.type = PulseMoveType::joint_absolute;
    move.robot_group = 0;  // the station alone: both groups in one move is B008
    move.station_group = station_;
    move.speed = {SpeedClass::joint, 100 * speed_deg_s / station_full_speed_deg_s_};
    move.station_axes[0] = static_cast<std::int32_t>(pulses);
    if (Status s = confirmed(client_->command(move), "axis move"); !s) return s;
    station_target_ = static_cast<std::int32_t>(pulses);
    return {};
  }

  Result<TimedAngle> read_axis() override {
    auto position = read_station();
    if (!position) return std::move(position).error();
    return TimedAngle{position->first, position->second / station_pulses_per_deg_};
  }

  // The running bit covers every group: the axis moves while the controller runs and the axis is
  // short of its last target by more than 0.01 deg (a stop leaves it short with the bit clear,
  // and forgets the target; a read's noise is well inside 0.01 deg).
  Result<bool> axis_moving() override {
    if (!station_target_) return false;  // no axis move since the last stop
    auto running = is_moving();
    if (!running || !*running) return running;
    auto position = read_station();
    if (!position) return std::move(position).error();
    return std::abs(position->second - double(*station_target_)) >
           std::max(1.0, 0.01 * station_pulses_per_deg_);
  }

  // A hold stops the station as it stops the arm.
  Status stop_axis() override {
    station_target_.reset();
    return stop();
  }

  void* query_capability(std::string_view id) noexcept override {
    if (id == PathCorrection::capability_id && shift_variable_ < 0) return nullptr;
    if (id == Positioner::capability_id && station_ == 0) return nullptr;
    return provide_capabilities<Motion, Variables, Jobs, PoseStream, PathCorrection, Positioner>(
        this, id);
  }

 private:
  Result<TimedPose> timed_pose(const Timed<Position>& position) const {
    const auto* cartesian = std::get_if<CartesianPosition>(&position.value);
    if (!cartesian)
      return make_error(ErrorCode::invalid_argument, "the controller answered with pulses");
    return TimedPose{stamp_of(position), pose_from_yaskawa(cartesian->pose)};
  }

  // The station's axis 1 in pulses, with its time stamp (as timed_pose's).
  Result<std::pair<Timestamp, double>> read_station() {
    auto position =
        client_->read(PositionRead{ControlGroup::station, station_, PositionKind::pulse});
    if (!position) return std::move(position).error();
    const auto* pulses = std::get_if<PulsePosition>(&position->value);
    if (!pulses)
      return make_error(
          ErrorCode::invalid_argument,
          fmt::format("the controller answered S{}'s position without pulses", station_));
    return std::pair{stamp_of(*position), double(pulses->axes[0])};
  }

  // The controller sampled somewhere during the round trip: the midpoint halves the worst error.
  // A simulated clock has no round trip to speak of: its present time.
  template <class T>
  Timestamp stamp_of(const Timed<T>& reply) const {
    return clock_ == &system_clock() ? monotonic(reply.midpoint()) : clock_->now();
  }

  void stream(const std::stop_token& stop, std::chrono::nanoseconds period) {
    auto next = std::chrono::steady_clock::now();
    while (!stop.stop_requested()) {
      auto position =
          client_->read(PositionRead{ControlGroup::robot, robot_, PositionKind::cartesian}, 0);
      auto pose = position ? timed_pose(*position) : Result<TimedPose>(position.error());
      {
        const std::lock_guard held(stream_mutex_);
        if (pose && buffer_->push(*pose)) {
          ++stats_.samples;
          if (last_sample_)
            stats_.largest_gap = std::max(stats_.largest_gap, pose->time - *last_sample_);
          last_sample_ = pose->time;
        } else {
          ++stats_.missed;
        }
      }
      next += period;
      std::this_thread::sleep_until(next);
    }
  }

  static Status check_index(int index, int lowest, int highest) {
    if (index < lowest || index > highest)
      return make_error(
          ErrorCode::invalid_argument,
          fmt::format("variable index {} is outside [{}, {}]", index, lowest, highest));
    return {};
  }

  // A move whose reply was lost may or may not have been accepted: it is never sent again
  // blindly, and counts as accepted only if the controller now says it is running.
  Status confirmed(const Status& sent, std::string_view what) {
    if (sent || sent.error().code != ErrorCode::timeout) return sent;
    auto status = client_->read(StatusRead{});
    if (status && status->value.running) {
      log().warn("the {}'s reply was lost; the controller reports it running: accepted", what);
      return {};
    }
    return make_error(
        ErrorCode::timeout,
        fmt::format("{}; the status read afterwards {}: the {} is not confirmed, and not sent "
                    "again",
                    sent.error().message, status ? "shows no motion" : "got no reply either", what),
        "hses");
  }

  Error link_lost_error() const {
    return make_error(ErrorCode::unavailable,
                      "the link to the controller was lost during a move; a hold was sent. Check "
                      "the robot, then deactivate and activate the link again",
                      "hses");
  }

  std::unique_ptr<HsesClient> client_;
  std::uint8_t robot_ = 1;
  double max_speed_mm_s_ = 250;
  double stream_rate_hz_ = 0;
  Duration max_gap_{std::chrono::milliseconds(100)};
  std::shared_ptr<virtual_cell::World> world_;
  Clock* clock_ = &system_clock();
  std::atomic<bool> link_lost_ = false;
  int shift_variable_ = 10;
  double max_path_offset_mm_ = 10;
  PathOffsetState offset_;    // guarded by stream_mutex_
  std::uint8_t station_ = 0;  // the positioner's station group; 0: none
  double station_pulses_per_deg_ = 1000;
  double station_full_speed_deg_s_ = 90;
  std::optional<std::int32_t> station_target_;  // pulses, of the last accepted axis move

  mutable std::mutex stream_mutex_;
  std::unique_ptr<PoseBuffer> buffer_;
  PoseStreamStats stats_;
  std::chrono::steady_clock::time_point stream_started_;
  std::optional<Timestamp> last_sample_;
  std::jthread streamer_;
};

}  // namespace

SEAMTRACK_PLUGIN(YaskawaHses, "yaskawa-hses", "0.1.0", "seamtrack",
                 "Yaskawa YRC1000 / DX200 / FS100 over HSES (UDP 10040): poses, moves, variables, "
                 "jobs, a positioner",
                 kParams)
