#include "controller_state.hpp"

#include <algorithm>
#include <ctime>
#include <type_traits>

#include <fmt/format.h>

namespace seamtrack::yaskawa {
namespace {

using std::chrono::steady_clock;

constexpr std::uint16_t kOtherError = 0xCFFF;  // "other error" (hses.md §2.2)

Refusal refusal(std::uint16_t added_status, std::string message) {
  return Refusal{status::error, added_status, std::move(message)};
}

// A request the codec knows but the emulator does not model: "command not defined", as for an
// unknown command.
Refusal not_modelled(const Request& r, std::string_view why) {
  return Refusal{
      status::command_not_defined, 0,
      fmt::format("{}: not modelled by the emulator: {}", to_string(r.header.command), why)};
}

Answer refuse(const Request& r, const Refusal& why) {
  return Answer{refusal_reply(r.header, why), why.message};
}

Answer accept(const Request& r, Result<Reply> reply) {
  if (reply) return Answer{std::move(reply).value(), {}};
  // A value the codec cannot encode (a pose out of the i32 µm range).
  return refuse(
      r, refusal(kOtherError, fmt::format("{}: cannot encode the reply: {}",
                                          to_string(r.header.command), reply.error().message)));
}

// check_request() accepted `r`, and parse_request<T>() runs the same rules.
template <class T>
T parsed(const Request& r) {
  return parse_request<T>(r).value();
}

bool is_write(Service s) {
  return s == Service::set_attribute_single || s == Service::set_attribute_all;
}

// "2024/05/17 14:03", the alarm block's time format.
std::string alarm_time_now() {
  const std::time_t t = std::time(nullptr);
  std::tm local{};
  localtime_r(&t, &local);
  std::array<char, 32> text{};
  std::strftime(text.data(), text.size(), "%Y/%m/%d %H:%M", &local);
  return text.data();
}

template <class T, std::size_t N>
std::vector<T> slice(const std::array<T, N>& values, std::size_t first, std::size_t count) {
  return std::vector<T>(values.begin() + first, values.begin() + first + count);
}

template <class T, std::size_t N>
void store(std::array<T, N>& values, std::size_t first, const std::vector<T>& written) {
  std::copy(written.begin(), written.end(), values.begin() + first);
}

Refusal undefined_position_variable(std::size_t index) {
  return refusal(added_status::undefined_position_variable,
                 fmt::format("P{:03}: undefined (write it first)", index));
}

}  // namespace

std::optional<RequestHeader> echoed_header(std::span<const std::uint8_t> datagram) {
  auto header = peek_request_header(datagram);
  if (header && header->division != Division::robot_control &&
      header->division != Division::file_control)
    header->division = Division::robot_control;
  return header;
}

ControllerState::ControllerState(const EmulatorOptions& options, EmulatedArm& arm,
                                 EmulatedStation* station)
    : options_(options),
      arm_(arm),
      station_(station),
      mode_(options.mode),
      remote_(options.remote),
      servo_on_(options.servo_on) {}

std::optional<Answer> ControllerState::answer(std::span<const std::uint8_t> datagram) {
  const auto header = echoed_header(datagram);
  if (!header) return std::nullopt;
  if (auto why = check_request_datagram(datagram))
    return Answer{refusal_reply(*header, *why), why->message};
  auto request = decode_request(datagram);  // the header is valid: this cannot fail
  if (!request)
    return Answer{refusal_reply(*header, refusal(kOtherError, request.error().message)),
                  request.error().message};
  return answer(*request);
}

Answer ControllerState::answer(const Request& r) {
  if (auto why = check_request(r)) return refuse(r, *why);
  switch (r.header.command) {
    case Command::status:
      return accept(r, to_reply(r.header, status()));
    case Command::alarm:
      return read_alarm(r);
    case Command::alarm_history:
      return read_alarm_history(r);
    case Command::position:
      return read_position(r);
    case Command::b_variable:
    case Command::i_variable:
    case Command::d_variable:
    case Command::r_variable:
      return access_variable(r);
    case Command::p_variable:
      return access_position_variable(r);
    case Command::alarm_reset:
      return reset_alarm(r);
    case Command::hold_servo:
      return switch_hold_or_servo(r);
    case Command::job_start:
      return start_job(r);
    case Command::job_select:
      return select_job(r);
    case Command::move_cartesian:
      return move(r);
    case Command::move_pulse:
      return move_station(r);
    case Command::plural_io:
    case Command::plural_m_register:
    case Command::plural_b:
    case Command::plural_i:
    case Command::plural_d:
    case Command::plural_r:
    case Command::plural_s:
    case Command::plural_p:
      return access_plural(r);
  }
  return refuse(r, not_modelled(r, "unknown command"));  // check_request() refuses these first
}

RobotStatus ControllerState::status() {
  RobotStatus s;
  s.one_cycle = true;  // the cycle mode (0x84) is not modelled
  s.running = moving();
  s.teach = mode_ == OperatingMode::teach;
  s.play = mode_ == OperatingMode::play;
  s.remote = remote_;
  s.hold_command = hold_;
  s.alarm = !alarms_.empty();
  s.error = error_;
  s.servo_on = servo_on_;
  return s;
}

Status ControllerState::inject_alarm(std::uint32_t code, std::string name, std::uint32_t sub_code) {
  if (code == 0)
    return make_error(ErrorCode::invalid_argument, "alarm code 0 means \"no alarm\": use 1 or more",
                      "yrc-emulator");
  if (name.size() > 32 || name.find('\0') != std::string::npos)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("alarm name \"{}\" is {} bytes: at most 32, without NUL", name, name.size()),
        "yrc-emulator");
  stop_motion();
  servo_on_ = false;
  alarms_.push_front(Alarm{code, sub_code, 0, alarm_time_now(), std::move(name)});
  if (alarms_.size() > kMaxActiveAlarms) alarms_.pop_back();
  return {};
}

void ControllerState::set_mode(OperatingMode mode) {
  if (mode == OperatingMode::teach) stop_motion();
  mode_ = mode;
}

void ControllerState::set_remote(bool on) {
  remote_ = on;
}

bool ControllerState::job_running() const {
  return job_end_ && steady_clock::now() < *job_end_;
}

bool ControllerState::moving() {
  return arm_.is_moving() || (station_ && station_->is_moving()) || job_running();
}

void ControllerState::stop_motion() {
  arm_.stop();
  if (station_) station_->stop();
  job_end_.reset();
}

std::optional<Refusal> ControllerState::motion_refusal(bool job_may_run) {
  if (!remote_)
    return refusal(added_status::remote_not_set,
                   "command remote is off: turn it on at the pendant (yrc-sim: without "
                   "--no-remote)");
  if (mode_ != OperatingMode::play)
    return refusal(added_status::incorrect_mode,
                   "the controller is in teach mode: switch to play (yrc-sim: without --teach)");
  if (!servo_on_)
    return refusal(added_status::servo_off, "the servo is off: turn it on (0x83 instance 2, ON)");
  if (hold_)
    return refusal(added_status::hold_by_command,
                   "held by command: release the hold (0x83 instance 1, OFF)");
  if (!alarms_.empty() || error_)
    return refusal(added_status::alarm_occurring,
                   alarms_.empty() ? "an error occurred: cancel it (0x82 instance 2)"
                                   : "an alarm is active: reset it (0x82 instance 1)");
  // One move at a time, of the arm or the station: whether a YRC1000 takes an HSES move of one
  // group while the other moves is unconfirmed, so the emulator refuses it as a real one may.
  if (arm_.is_moving() || (station_ && station_->is_moving()) || (!job_may_run && job_running()))
    return refusal(added_status::manipulator_operating,
                   "the manipulator is operating: wait until the running bit clears");
  return std::nullopt;
}

Answer ControllerState::read_alarm(const Request& r) {
  const auto m = parsed<AlarmRead>(r);
  return accept(r, to_reply(r.header, m.index <= alarms_.size() ? alarms_[m.index - 1] : Alarm{}));
}

Answer ControllerState::read_alarm_history(const Request& r) {
  const auto m = parsed<AlarmHistoryRead>(r);
  const bool kept = m.kind == AlarmHistoryKind::major && m.index <= history_.size();
  return accept(r, to_reply(r.header, kept ? history_[m.index - 1] : Alarm{}));
}

Answer ControllerState::read_position(const Request& r) {
  const auto m = parsed<PositionRead>(r);
  const bool s1 = station_ && m.group == ControlGroup::station && m.number == 1;
  if ((m.group != ControlGroup::robot || m.number != 1) && !s1)
    return refuse(r, refusal(added_status::instance_error,
                             fmt::format("position read (0x75): instance = {}: this controller has "
                                         "one robot, R1 (instance 1 pulse, 101 Cartesian), {}",
                                         r.header.instance,
                                         station_ ? "one station, S1 (instance 21 pulse), and no "
                                                    "base axes"
                                                  : "and no base or station axes")));
  Position position = PulsePosition{};  // no joint model: every axis of the robot 0 pulses
  if (s1) {
    PulsePosition station;
    station.axes[0] = static_cast<std::int32_t>(
        std::llround(station_->measured_deg() * options_.station_pulses_per_deg));
    position = station;
  }
  if (m.kind == PositionKind::cartesian) {
    CartesianPosition c;
    c.frame = CartesianFrame::base;
    c.pose = to_yaskawa(arm_.measured_pose());
    c.form = form_;
    c.extended_form = extended_form_;
    position = c;
  }
  return accept(r, to_reply(r.header, position, options_.position_reply_size));
}

Answer ControllerState::access_variable(const Request& r) {
  const std::uint16_t index = r.header.instance;
  if (index >= kVariables)
    return refuse(r, refusal(added_status::instance_error,
                             fmt::format("{}: instance = {}: variables 0-{} exist",
                                         to_string(r.header.command), index, kVariables - 1)));
  if (is_write(r.header.service)) {
    std::visit(
        [&](auto v) {
          using V = decltype(v);
          if constexpr (std::is_same_v<V, std::uint8_t>) b_[index] = v;
          if constexpr (std::is_same_v<V, std::int16_t>) i_[index] = v;
          if constexpr (std::is_same_v<V, std::int32_t>) d_[index] = v;
          if constexpr (std::is_same_v<V, float>) r_[index] = v;
        },
        parsed<VariableWrite>(r).value);
    return accept(r, reply_to(r.header));
  }
  VariableValue value;
  switch (parsed<VariableRead>(r).type) {
    case VariableType::b:
      value = b_[index];
      break;
    case VariableType::i:
      value = i_[index];
      break;
    case VariableType::d:
      value = d_[index];
      break;
    case VariableType::r:
      value = r_[index];
      break;
  }
  return accept(r, to_reply(r.header, value));
}

Answer ControllerState::access_position_variable(const Request& r) {
  const std::uint16_t index = r.header.instance;
  if (index >= kPositionVariables)
    return refuse(r, refusal(added_status::instance_error,
                             fmt::format("P variable (0x7F): instance = {}: P000-P{:03} exist",
                                         index, kPositionVariables - 1)));
  if (r.header.service == Service::set_attribute_all) {
    p_[index] = parsed<PositionVariableWrite>(r).position;
    // The weld job's shift variable: its base-frame X, Y, Z move the path (SFTON ... BF).
    if (static_cast<int>(index) == options_.shift_variable) {
      const auto* c = std::get_if<CartesianPosition>(&*p_[index]);
      if (c && c->frame == CartesianFrame::base)
        arm_.set_path_offset({c->pose.x_mm, c->pose.y_mm, c->pose.z_mm});
    }
    return accept(r, reply_to(r.header));
  }
  if (!p_[index]) return refuse(r, undefined_position_variable(index));
  return accept(r, to_reply(r.header, *p_[index], kPositionBlockSize));
}

Answer ControllerState::access_plural(const Request& r) {
  const auto kind = static_cast<PluralKind>(r.header.command);
  if (kind == PluralKind::io || kind == PluralKind::m_register)
    return refuse(r, not_modelled(r, "the emulator stores B, I, D, R, S and P variables only"));
  const std::size_t size = kind == PluralKind::p ? kPositionVariables : kVariables;
  const std::size_t first = r.header.instance;
  const bool write = r.header.service == Service::write_plural;
  std::optional<PluralWrite> written;
  if (write) written = parsed<PluralWrite>(r);
  const std::size_t count =
      write ? std::visit([](const auto& v) { return v.size(); }, written->values)
            : parsed<PluralRead>(r).count;
  if (first + count > size)
    return refuse(
        r, refusal(added_status::instance_error,
                   fmt::format("{}: elements {}-{}: only 0-{} exist", to_string(r.header.command),
                               first, first + count - 1, size - 1)));
  if (write) {
    const PluralValues& v = written->values;
    switch (kind) {
      case PluralKind::b:
        store(b_, first, std::get<std::vector<std::uint8_t>>(v));
        break;
      case PluralKind::i:
        store(i_, first, std::get<std::vector<std::int16_t>>(v));
        break;
      case PluralKind::d:
        store(d_, first, std::get<std::vector<std::int32_t>>(v));
        break;
      case PluralKind::r:
        store(r_, first, std::get<std::vector<float>>(v));
        break;
      case PluralKind::s:
        store(s_, first, std::get<std::vector<std::string>>(v));
        break;
      case PluralKind::p: {
        const auto& positions = std::get<std::vector<Position>>(v);
        for (std::size_t n = 0; n < count; ++n) p_[first + n] = positions[n];
        break;
      }
      case PluralKind::io:
      case PluralKind::m_register:
        break;
    }
    // The count echoed (S3's form; S4 expects an empty part: clients accept both).
    return accept(r, plural_write_reply(r.header, static_cast<std::uint32_t>(count)));
  }
  PluralValues values;
  switch (kind) {
    case PluralKind::b:
      values = slice(b_, first, count);
      break;
    case PluralKind::i:
      values = slice(i_, first, count);
      break;
    case PluralKind::d:
      values = slice(d_, first, count);
      break;
    case PluralKind::r:
      values = slice(r_, first, count);
      break;
    case PluralKind::s:
      values = slice(s_, first, count);
      break;
    case PluralKind::p: {
      std::vector<Position> positions;
      for (std::size_t n = first; n < first + count; ++n) {
        if (!p_[n]) return refuse(r, undefined_position_variable(n));
        positions.push_back(*p_[n]);
      }
      values = std::move(positions);
      break;
    }
    case PluralKind::io:
    case PluralKind::m_register:
      break;
  }
  return accept(r, to_reply(r.header, values));
}

Answer ControllerState::reset_alarm(const Request& r) {
  if (parsed<AlarmReset>(r).action == AlarmResetAction::reset_alarm) {
    for (auto a = alarms_.rbegin(); a != alarms_.rend(); ++a) history_.push_front(*a);
    while (history_.size() > kAlarmHistory) history_.pop_back();
    alarms_.clear();
  } else {
    error_ = false;
  }
  return accept(r, reply_to(r.header));
}

Answer ControllerState::switch_hold_or_servo(const Request& r) {
  const auto m = parsed<SwitchCommand>(r);
  switch (m.target) {
    case Switch::hold:
      hold_ = m.on;
      if (m.on) stop_motion();
      break;
    case Switch::servo:
      if (m.on && !alarms_.empty())
        return refuse(r, refusal(added_status::servo_cannot_turn_on,
                                 "an alarm is active: reset it (0x82 instance 1) first"));
      if (!m.on && moving()) {
        stop_motion();
        error_ = true;  // power cut during motion
      }
      servo_on_ = m.on;
      break;
    case Switch::hlock:
      hlock_ = m.on;  // interlocks the pendant and I/O, which the emulator does not have
      break;
  }
  return accept(r, reply_to(r.header));
}

Answer ControllerState::select_job(const Request& r) {
  const auto m = parsed<JobSelect>(r);
  if (m.master_of_task && *m.master_of_task != 0)
    return refuse(r, refusal(added_status::instance_error,
                             fmt::format("job select (0x87): instance = {}: only task 0 (instance "
                                         "1 or 10) is modelled",
                                         r.header.instance)));
  if (moving())
    return refuse(r, refusal(added_status::manipulator_operating,
                             "a move or a job is running: wait until the running bit clears"));
  const auto job = std::find_if(options_.jobs.begin(), options_.jobs.end(),
                                [&](const EmulatedJob& j) { return j.name == m.name; });
  if (job == options_.jobs.end()) {
    std::string names;
    for (const EmulatedJob& j : options_.jobs) names += (names.empty() ? "" : ", ") + j.name;
    return refuse(r, refusal(added_status::no_such_job,
                             fmt::format("job \"{}\" is not in the job table ({})", m.name,
                                         names.empty() ? "empty" : names)));
  }
  selected_job_ = static_cast<std::size_t>(job - options_.jobs.begin());
  return accept(r, reply_to(r.header));
}

Answer ControllerState::start_job(const Request& r) {
  if (auto why = motion_refusal(true)) return refuse(r, *why);
  if (!selected_job_)
    return refuse(
        r, refusal(added_status::set_execution_job, "no job is selected: select one (0x87) first"));
  if (!job_running()) {  // starting a running job changes nothing
    const double seconds = options_.jobs[*selected_job_].duration_s;
    job_end_ = steady_clock::now() + std::chrono::duration_cast<steady_clock::duration>(
                                         std::chrono::duration<double>(seconds));
  }
  return accept(r, reply_to(r.header));
}

Answer ControllerState::move(const Request& r) {
  if (auto why = motion_refusal(false)) return refuse(r, *why);
  const auto m = parsed<CartesianMove>(r);
  if (m.robot_group != 1)
    return refuse(r, refusal(added_status::incorrect_control_group,
                             fmt::format("Cartesian move (0x8A): robot group = {}, station group "
                                         "= {}: this controller has one robot, R1{}",
                                         m.robot_group, m.station_group,
                                         station_ ? " (its station S1 takes pulse moves, 0x8B)"
                                                  : ", and no station")));
  if (m.tool != 0)
    return refuse(r, refusal(added_status::tool_number_error,
                             fmt::format("Cartesian move (0x8A): tool = {}: only tool 0 (the "
                                         "flange) is defined",
                                         m.tool)));
  const bool incremental = m.type == CartesianMoveType::linear_incremental;
  const bool joint = m.type == CartesianMoveType::joint_absolute;
  double speed_mm_s = m.speed.value;
  switch (m.speed.speed_class) {
    case SpeedClass::linear:
      break;
    case SpeedClass::joint:
      if (!joint)
        return refuse(r, refusal(added_status::speed_error,
                                 "Cartesian move (0x8A): a linear move needs speed class 1 (V, "
                                 "0.1 mm/s)"));
      speed_mm_s = m.speed.value / 100 * options_.full_joint_speed_mm_s;
      break;
    case SpeedClass::angular:
      return refuse(r, refusal(added_status::speed_error,
                               "Cartesian move (0x8A): speed class 2 (VR) is not modelled: use "
                               "V (class 1)"));
  }
  const Pose command = pose_from_yaskawa(m.target);
  Pose target = command;
  switch (m.frame) {
    case MoveFrame::user:
      return refuse(r, refusal(added_status::user_coordinate_not_taught,
                               fmt::format("Cartesian move (0x8A): user frame {} is not taught "
                                           "(the emulator has none): use the base frame (16)",
                                           m.user_frame)));
    case MoveFrame::tool:
      if (!incremental)
        return refuse(r, refusal(added_status::coordinate_system_error,
                                 "Cartesian move (0x8A): an absolute target in the tool frame is "
                                 "not modelled: use the base (16) or robot (17) frame"));
      target = arm_.measured_pose() * command;
      break;
    case MoveFrame::base:
    case MoveFrame::robot:  // no travelling base: the robot frame is the base frame
      if (incremental) {
        const Pose now = arm_.measured_pose();
        target.translation() = now.translation() + command.translation();
        target.linear() = command.linear() * now.linear();
      }
      break;
  }
  if (Status s = arm_.move_linear(target, speed_mm_s); !s)
    return refuse(r, refusal(added_status::speed_error,
                             fmt::format("Cartesian move (0x8A): the arm refused it: {}",
                                         s.error().message)));
  form_ = m.form;
  extended_form_ = m.extended_form;
  return accept(r, reply_to(r.header));
}

Answer ControllerState::move_station(const Request& r) {
  const auto m = parsed<PulseMove>(r);
  if (m.robot_group != 0)
    return refuse(r, not_modelled(r,
                                  "pulse targets of the robot need a joint model; send a "
                                  "Cartesian move (0x8A)"));
  if (!station_ || m.station_group != 1)
    return refuse(
        r, refusal(added_status::incorrect_control_group,
                   fmt::format("pulse move (0x8B): station group = {}: this controller "
                               "has {}",
                               m.station_group, station_ ? "one station, S1" : "no station")));
  if (auto why = motion_refusal(false)) return refuse(r, *why);
  if (m.speed.speed_class != SpeedClass::joint)
    return refuse(r, refusal(added_status::speed_error,
                             "pulse move (0x8B) of a station: the speed is in % of the axis's "
                             "maximum (class 0)"));
  for (std::size_t i = 1; i < m.station_axes.size(); ++i)
    if (m.station_axes[i] != 0)
      return refuse(r, refusal(added_status::instance_error,
                               fmt::format("pulse move (0x8B): station axis {} = {} pulses: S1 "
                                           "has one axis",
                                           i + 1, m.station_axes[i])));
  const double target_deg = m.station_axes[0] / options_.station_pulses_per_deg;
  const double speed_deg_s = m.speed.value / 100 * options_.station_full_speed_deg_s;
  if (Status s = station_->move(target_deg, speed_deg_s); !s)
    return refuse(r, refusal(added_status::speed_error,
                             fmt::format("pulse move (0x8B): the station refused it: {}",
                                         s.error().message)));
  return accept(r, reply_to(r.header));
}

}  // namespace seamtrack::yaskawa
