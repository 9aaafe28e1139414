#include "hses_move.hpp"

#include <fmt/format.h>

#include "hses_rules.hpp"
#include "little_endian.hpp"

namespace seamtrack::yaskawa {

using rules::Checked;
using rules::first_refusal;
using rules::refuse;

namespace {

constexpr std::size_t kCartesianMoveSize = 26 * 4;
constexpr std::size_t kPulseMoveSize = 22 * 4;
constexpr std::uint32_t kMaxRobotGroup = 8;
constexpr std::uint32_t kMaxStationGroup = 24;
constexpr std::uint32_t kMaxFrameNumber = 63;   // tools and user frames
constexpr std::int32_t kMaxJointSpeed = 10000;  // 100 % in 0.01 %

// Words 1-4 of both moves as they are on the wire.
struct MoveHead {
  std::uint32_t robot_group = 0, station_group = 0, speed_class = 0;
  std::int32_t speed = 0;  // 0.01 %, 0.1 mm/s or 0.1°/s
};

double speed_scale(SpeedClass c) {
  return c == SpeedClass::joint ? 100.0 : 10.0;
}

std::string_view wire_speed_unit(SpeedClass c) {
  switch (c) {
    case SpeedClass::joint:
      return "0.01 %";
    case SpeedClass::linear:
      return "0.1 mm/s";
    case SpeedClass::angular:
      return "0.1 deg/s";
  }
  return "?";
}

Result<MoveHead> head_of(std::uint32_t robot_group, std::uint32_t station_group,
                         const MoveSpeed& speed) {
  auto raw = rules::scaled_i32(speed.value, speed_scale(speed.speed_class), "speed",
                               wire_speed_unit(speed.speed_class));
  if (!raw) return std::move(raw).error();
  return MoveHead{robot_group, station_group, static_cast<std::uint32_t>(speed.speed_class), *raw};
}

MoveSpeed speed_of(const MoveHead& h) {
  const auto c = static_cast<SpeedClass>(h.speed_class);
  return MoveSpeed{c, h.speed / speed_scale(c)};
}

MoveHead read_head(ByteReader& in) {
  MoveHead h;
  h.robot_group = in.u32();
  h.station_group = in.u32();
  h.speed_class = in.u32();
  h.speed = in.i32();
  return h;
}

void write_head(ByteWriter& out, const MoveHead& h) {
  out.u32(h.robot_group);
  out.u32(h.station_group);
  out.u32(h.speed_class);
  out.i32(h.speed);
}

std::optional<Refusal> check_head(const Request& r, const MoveHead& h) {
  const std::string what = to_string(r.header.command);
  const bool groups_ok = h.robot_group <= kMaxRobotGroup && h.station_group <= kMaxStationGroup &&
                         (h.robot_group == 0) != (h.station_group == 0);
  if (!groups_ok)
    return refuse(added_status::control_group_error,
                  fmt::format("{}: robot group = {}, station group = {}: exactly one must be set "
                              "(robot 1-8 or station 1-24)",
                              what, h.robot_group, h.station_group));
  if (h.speed_class > static_cast<std::uint32_t>(SpeedClass::angular))
    return refuse(added_status::speed_error,
                  fmt::format("{}: speed class = {}: must be 0 (joint, 0.01 %), 1 (linear, "
                              "0.1 mm/s) or 2 (angular, 0.1 deg/s)",
                              what, h.speed_class));
  const bool joint = h.speed_class == static_cast<std::uint32_t>(SpeedClass::joint);
  if (h.speed <= 0 || (joint && h.speed > kMaxJointSpeed))
    return refuse(added_status::speed_error,
                  fmt::format("{}: speed = {} × {}: must be > 0{}", what, h.speed,
                              wire_speed_unit(static_cast<SpeedClass>(h.speed_class)),
                              joint ? " and at most 10000 (100 %)" : ""));
  return std::nullopt;
}

std::optional<Refusal> check_coordinate(const Request& r, std::uint32_t frame) {
  if (frame >= static_cast<std::uint32_t>(MoveFrame::base) &&
      frame <= static_cast<std::uint32_t>(MoveFrame::tool))
    return std::nullopt;
  return refuse(added_status::coordinate_system_error,
                fmt::format("{}: coordinate = {}: must be 16 (base), 17 (robot), 18 (user) or 19 "
                            "(tool)",
                            to_string(r.header.command), frame));
}

std::optional<Refusal> check_frame_numbers(const Request& r, std::uint32_t tool,
                                           std::optional<std::uint32_t> user_frame) {
  const std::string what = to_string(r.header.command);
  if (tool > kMaxFrameNumber)
    return refuse(added_status::tool_number_error,
                  fmt::format("{}: tool = {}: must be 0-63", what, tool));
  if (user_frame && *user_frame > kMaxFrameNumber)
    return refuse(added_status::user_number_error,
                  fmt::format("{}: user frame = {}: must be 0-63", what, *user_frame));
  return std::nullopt;
}

template <std::size_t N>
void read_axes(ByteReader& in, std::array<std::int32_t, N>& axes) {
  for (auto& a : axes) a = in.i32();
}
template <std::size_t N>
void write_axes(ByteWriter& out, const std::array<std::int32_t, N>& axes) {
  for (auto a : axes) out.i32(a);
}

}  // namespace

namespace rules {

Checked<CartesianMove> parse_cartesian_move(const Request& r) {
  const std::uint16_t i = r.header.instance;
  if (auto refusal = first_refusal(
          {expect_command(r, Command::move_cartesian),
           expect_service(r, {Service::set_attribute_all}),
           expect_instance(r, i >= 1 && i <= 3,
                           "must be 1 (joint absolute), 2 (linear absolute) or 3 (linear "
                           "incremental)"),
           expect_attribute(r, {1}), expect_data_size(r, {kCartesianMoveSize})}))
    return *refusal;
  ByteReader in(r.data);
  const MoveHead head = read_head(in);
  const std::uint32_t frame = in.u32();
  std::array<std::int32_t, 6> pose{};
  read_axes(in, pose);
  in.skip(8);  // words 12-13, reserved
  CartesianMove m;
  m.form = in.u32();
  m.extended_form = in.u32();
  m.tool = in.u32();
  m.user_frame = in.u32();
  read_axes(in, m.base_axes);
  read_axes(in, m.station_axes);

  if (auto refusal = first_refusal({check_head(r, head), check_coordinate(r, frame),
                                    check_frame_numbers(r, m.tool, m.user_frame)}))
    return *refusal;

  m.type = static_cast<CartesianMoveType>(i);
  m.robot_group = head.robot_group;
  m.station_group = head.station_group;
  m.speed = speed_of(head);
  m.frame = static_cast<MoveFrame>(frame);
  m.target = rules::pose_from_wire(pose);
  return m;
}

Checked<PulseMove> parse_pulse_move(const Request& r) {
  const std::uint16_t i = r.header.instance;
  if (auto refusal = first_refusal(
          {expect_command(r, Command::move_pulse), expect_service(r, {Service::set_attribute_all}),
           expect_instance(r, i == 1 || i == 2,
                           "must be 1 (joint absolute) or 2 (linear absolute)"),
           expect_attribute(r, {1}), expect_data_size(r, {kPulseMoveSize})}))
    return *refusal;
  ByteReader in(r.data);
  const MoveHead head = read_head(in);
  PulseMove m;
  read_axes(in, m.robot_axes);
  m.tool = in.u32();
  read_axes(in, m.base_axes);
  read_axes(in, m.station_axes);
  if (auto refusal = first_refusal({check_head(r, head), check_frame_numbers(r, m.tool, {})}))
    return *refusal;
  m.type = static_cast<PulseMoveType>(i);
  m.robot_group = head.robot_group;
  m.station_group = head.station_group;
  m.speed = speed_of(head);
  return m;
}

}  // namespace rules

Result<Request> to_request(const CartesianMove& m) {
  auto head = head_of(m.robot_group, m.station_group, m.speed);
  if (!head) return std::move(head).error();
  auto pose = rules::pose_to_wire(m.target);
  if (!pose) return std::move(pose).error();
  std::vector<std::uint8_t> data;
  data.reserve(kCartesianMoveSize);
  ByteWriter out(data);
  write_head(out, *head);
  out.u32(static_cast<std::uint32_t>(m.frame));
  write_axes(out, *pose);
  out.u32(0);  // words 12-13, reserved
  out.u32(0);
  out.u32(m.form);
  out.u32(m.extended_form);
  out.u32(m.tool);
  out.u32(m.user_frame);
  write_axes(out, m.base_axes);
  write_axes(out, m.station_axes);
  return rules::checked_request(Command::move_cartesian, static_cast<std::uint16_t>(m.type), 1,
                                Service::set_attribute_all, std::move(data));
}

Result<Request> to_request(const PulseMove& m) {
  auto head = head_of(m.robot_group, m.station_group, m.speed);
  if (!head) return std::move(head).error();
  std::vector<std::uint8_t> data;
  data.reserve(kPulseMoveSize);
  ByteWriter out(data);
  write_head(out, *head);
  write_axes(out, m.robot_axes);
  out.u32(m.tool);
  write_axes(out, m.base_axes);
  write_axes(out, m.station_axes);
  return rules::checked_request(Command::move_pulse, static_cast<std::uint16_t>(m.type), 1,
                                Service::set_attribute_all, std::move(data));
}

template <>
Result<CartesianMove> parse_request(const Request& r) {
  return rules::to_result(rules::parse_cartesian_move(r));
}
template <>
Result<PulseMove> parse_request(const Request& r) {
  return rules::to_result(rules::parse_pulse_move(r));
}

Status parse_reply(const CartesianMove&, const Reply& reply) {
  return rules::expect_empty_reply(reply, Command::move_cartesian);
}
Status parse_reply(const PulseMove&, const Reply& reply) {
  return rules::expect_empty_reply(reply, Command::move_pulse);
}

}  // namespace seamtrack::yaskawa
