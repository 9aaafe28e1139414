#include "hses_messages.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "hses_rules.hpp"
#include "little_endian.hpp"

namespace seamtrack::yaskawa {

using rules::Checked;
using rules::expect_attribute;
using rules::expect_command;
using rules::expect_data_size;
using rules::expect_instance;
using rules::expect_service;
using rules::expect_value;
using rules::first_refusal;
using rules::refusal_of;
using rules::refuse;
using rules::to_result;

namespace {

constexpr std::size_t kStatusSize = 8;
constexpr std::size_t kAlarmSize = 60;
constexpr std::size_t kAlarmTimeWidth = 16;
constexpr std::size_t kAlarmNameWidth = 32;
constexpr std::size_t kJobNameWidth = 32;
constexpr std::size_t kJobSelectSize = kJobNameWidth + 4;
constexpr std::uint32_t kJobLineMax = 9999;
constexpr std::uint16_t kMasterJobInstanceBase = 10;
constexpr std::uint8_t kMaxTask = 5;

std::vector<std::uint8_t> u32_data(std::uint32_t value) {
  std::vector<std::uint8_t> out;
  ByteWriter(out).u32(value);
  return out;
}

std::uint32_t u32_at_start(const std::vector<std::uint8_t>& data) {
  return ByteReader(data).u32();
}

bool is_write(Service s) {
  return s == Service::set_attribute_single || s == Service::set_attribute_all;
}

// ---- 0x72 ----

std::uint32_t bit(bool on, int n) {
  return on ? (1u << n) : 0u;
}
bool has_bit(std::uint32_t word, int n) {
  return ((word >> n) & 1u) != 0;
}

Checked<StatusRead> parse_status_read(const Request& r) {
  if (auto refusal = first_refusal({expect_command(r, Command::status),
                                    expect_service(r, {Service::get_attribute_all}),
                                    expect_instance(r, r.header.instance == 1, "must be 1"),
                                    expect_attribute(r, {0}), expect_data_size(r, {0})}))
    return *refusal;
  return StatusRead{};
}

// ---- 0x70, 0x71 ----

Checked<AlarmRead> parse_alarm_read(const Request& r) {
  const std::uint16_t i = r.header.instance;
  if (auto refusal = first_refusal(
          {expect_command(r, Command::alarm), expect_service(r, {Service::get_attribute_all}),
           expect_instance(r, i >= 1 && i <= 4, "must be 1-4 (latest alarm first)"),
           expect_attribute(r, {0}), expect_data_size(r, {0})}))
    return *refusal;
  return AlarmRead{i};
}

Checked<AlarmHistoryRead> parse_alarm_history_read(const Request& r) {
  const std::uint16_t i = r.header.instance;
  const std::uint16_t index = i % 1000;
  const bool ok = i / 1000 <= 4 && index >= 1 && index <= 100;
  if (auto refusal = first_refusal(
          {expect_command(r, Command::alarm_history),
           expect_service(r, {Service::get_attribute_all}),
           expect_instance(r, ok,
                           "must be 1-100 (major), 1001-1100 (minor), 2001-2100 (user, system), "
                           "3001-3100 (user, user) or 4001-4100 (offline)"),
           expect_attribute(r, {0}), expect_data_size(r, {0})}))
    return *refusal;
  return AlarmHistoryRead{static_cast<AlarmHistoryKind>(i - index), index};
}

Status check_alarm_strings(const Alarm& a) {
  if (Status s = rules::check_fixed_string(a.time, kAlarmTimeWidth, "alarm time"); !s) return s;
  return rules::check_fixed_string(a.name, kAlarmNameWidth, "alarm name");
}

Result<Alarm> parse_alarm_reply(const Reply& reply, Command command) {
  if (Status s = reply_status(reply.header, to_string(command)); !s) return std::move(s).error();
  if (Status s = rules::expect_reply_size(reply, kAlarmSize, to_string(command)); !s)
    return std::move(s).error();
  ByteReader r(reply.data);
  Alarm a;
  a.code = r.u32();
  a.data = r.u32();
  a.type = r.u32();
  a.time = r.fixed_string(kAlarmTimeWidth);
  a.name = r.fixed_string(kAlarmNameWidth);
  return a;
}

// ---- 0x75 ----

// 0x75 instances: first + number, number 1 to count.
struct PositionInstances {
  ControlGroup group;
  PositionKind kind;
  std::uint16_t first;
  std::uint8_t count;
};
constexpr PositionInstances kPositionInstances[] = {
    {ControlGroup::robot, PositionKind::pulse, 0, 8},
    {ControlGroup::base, PositionKind::pulse, 10, 8},
    {ControlGroup::station, PositionKind::pulse, 20, 24},
    {ControlGroup::robot, PositionKind::cartesian, 100, 8},
};

// The instance of a position read, or 0 when the message names none.
std::uint16_t position_instance(const PositionRead& m) {
  for (const auto& p : kPositionInstances)
    if (p.group == m.group && p.kind == m.kind && m.number >= 1 && m.number <= p.count)
      return static_cast<std::uint16_t>(p.first + m.number);
  return 0;
}

std::optional<PositionRead> position_read_for(std::uint16_t instance) {
  for (const auto& p : kPositionInstances)
    if (instance > p.first && instance <= p.first + p.count)
      return PositionRead{p.group, static_cast<std::uint8_t>(instance - p.first), p.kind};
  return std::nullopt;
}

Checked<PositionRead> parse_position_read(const Request& r) {
  const auto message = position_read_for(r.header.instance);
  if (auto refusal = first_refusal(
          {expect_command(r, Command::position), expect_service(r, {Service::get_attribute_all}),
           expect_instance(r, message.has_value(),
                           "must be 1-8 (R1-R8 pulse), 11-18 (B1-B8), 21-44 (S1-S24) or "
                           "101-108 (R1-R8 Cartesian)"),
           expect_attribute(r, {0}), expect_data_size(r, {0})}))
    return *refusal;
  return *message;
}

// ---- 0x7A-0x7D ----

constexpr std::size_t value_size(VariableType t) {
  switch (t) {
    case VariableType::b:
      return 1;
    case VariableType::i:
      return 2;
    case VariableType::d:
    case VariableType::r:
      return 4;
  }
  return 0;
}

Command variable_command(VariableType t) {
  return static_cast<Command>(static_cast<std::uint16_t>(Command::b_variable) +
                              static_cast<std::uint16_t>(t));
}

std::optional<VariableType> variable_type_of(Command c) {
  const auto n = static_cast<std::uint16_t>(c);
  if (n < static_cast<std::uint16_t>(Command::b_variable) ||
      n > static_cast<std::uint16_t>(Command::r_variable))
    return std::nullopt;
  return static_cast<VariableType>(n - static_cast<std::uint16_t>(Command::b_variable));
}

// Division, command 0x7A-0x7D and its type.
std::optional<Refusal> expect_variable_command(const Request& r, std::optional<VariableType> type) {
  if (type) return expect_command(r, r.header.command);
  return Refusal{status::command_not_defined, 0,
                 fmt::format("{}: expected a B, I, D or R variable command (0x7A-0x7D)",
                             to_string(r.header.command))};
}

Checked<VariableRead> parse_variable_read(const Request& r) {
  const auto type = variable_type_of(r.header.command);
  if (auto refusal = first_refusal(
          {expect_variable_command(r, type),
           expect_service(r, {Service::get_attribute_single, Service::get_attribute_all}),
           expect_attribute(r, {1, 0}), expect_data_size(r, {0})}))
    return *refusal;
  return VariableRead{*type, r.header.instance};
}

VariableValue read_value(VariableType type, std::span<const std::uint8_t> data) {
  ByteReader in(data);
  switch (type) {
    case VariableType::b:
      return in.u8();
    case VariableType::i:
      return in.i16();
    case VariableType::d:
      return in.i32();
    case VariableType::r:
      return in.f32();
  }
  return std::uint8_t{0};
}

std::vector<std::uint8_t> write_value(const VariableValue& value) {
  std::vector<std::uint8_t> out;
  ByteWriter w(out);
  std::visit(
      [&](auto v) {
        using V = decltype(v);
        if constexpr (std::is_same_v<V, std::uint8_t>) w.u8(v);
        if constexpr (std::is_same_v<V, std::int16_t>) w.i16(v);
        if constexpr (std::is_same_v<V, std::int32_t>) w.i32(v);
        if constexpr (std::is_same_v<V, float>) w.f32(v);
      },
      value);
  return out;
}

Checked<VariableWrite> parse_variable_write(const Request& r) {
  const auto type = variable_type_of(r.header.command);
  // The exact size, or padded to 4 bytes (hses.md §3.3).
  const std::size_t size = type ? value_size(*type) : 4;
  if (auto refusal = first_refusal(
          {expect_variable_command(r, type),
           expect_service(r, {Service::set_attribute_single, Service::set_attribute_all}),
           expect_attribute(r, {1, 0}),
           size == 4 ? expect_data_size(r, {4}) : expect_data_size(r, {size, 4})}))
    return *refusal;
  return VariableWrite{r.header.instance, read_value(*type, r.data)};
}

// ---- 0x7F ----

Checked<PositionVariableRead> parse_position_variable_read(const Request& r) {
  if (auto refusal = first_refusal({expect_command(r, Command::p_variable),
                                    expect_service(r, {Service::get_attribute_all}),
                                    expect_attribute(r, {0}), expect_data_size(r, {0})}))
    return *refusal;
  return PositionVariableRead{r.header.instance};
}

Checked<PositionVariableWrite> parse_position_variable_write(const Request& r) {
  if (auto refusal = first_refusal(
          {expect_command(r, Command::p_variable), expect_service(r, {Service::set_attribute_all}),
           expect_attribute(r, {0}), expect_data_size(r, {kPositionBlockSize}),
           rules::check_position_block(r, r.data)}))
    return *refusal;
  return PositionVariableWrite{r.header.instance, decode_position_block(r.data).value()};
}

// ---- 0x82, 0x83, 0x86: a u32 value with Set_Attribute_Single, attribute 1 ----

std::optional<Refusal> expect_switch_shape(const Request& r, Command command, bool instance_ok,
                                           std::string_view instance_rule) {
  return first_refusal({expect_command(r, command),
                        expect_service(r, {Service::set_attribute_single}),
                        expect_instance(r, instance_ok, instance_rule), expect_attribute(r, {1}),
                        expect_data_size(r, {4})});
}

Checked<AlarmReset> parse_alarm_reset(const Request& r) {
  const std::uint16_t i = r.header.instance;
  if (auto refusal = expect_switch_shape(r, Command::alarm_reset, i == 1 || i == 2,
                                         "must be 1 (reset alarm) or 2 (cancel error)"))
    return *refusal;
  const std::uint32_t v = u32_at_start(r.data);
  if (auto refusal = expect_value(r, v == 1, "value", v, "must be 1")) return *refusal;
  return AlarmReset{static_cast<AlarmResetAction>(i)};
}

Checked<SwitchCommand> parse_switch(const Request& r) {
  const std::uint16_t i = r.header.instance;
  if (auto refusal = expect_switch_shape(r, Command::hold_servo, i >= 1 && i <= 3,
                                         "must be 1 (HOLD), 2 (servo power) or 3 (HLOCK)"))
    return *refusal;
  const std::uint32_t v = u32_at_start(r.data);
  if (auto refusal = expect_value(r, v == 1 || v == 2, "value", v, "must be 1 (ON) or 2 (OFF)"))
    return *refusal;
  return SwitchCommand{static_cast<Switch>(i), v == 1};
}

Checked<JobStart> parse_job_start(const Request& r) {
  if (auto refusal =
          expect_switch_shape(r, Command::job_start, r.header.instance == 1, "must be 1"))
    return *refusal;
  const std::uint32_t v = u32_at_start(r.data);
  if (auto refusal = expect_value(r, v == 1, "value", v, "must be 1")) return *refusal;
  return JobStart{};
}

// ---- 0x87 ----

Checked<JobSelect> parse_job_select(const Request& r) {
  const std::uint16_t i = r.header.instance;
  const bool instance_ok =
      i == 1 || (i >= kMasterJobInstanceBase && i <= kMasterJobInstanceBase + kMaxTask);
  if (auto refusal = first_refusal(
          {expect_command(r, Command::job_select), expect_service(r, {Service::set_attribute_all}),
           expect_instance(r, instance_ok,
                           "must be 1 (the executing job) or 10-15 (master job of task 0-5)"),
           expect_attribute(r, {0}), expect_data_size(r, {kJobSelectSize})}))
    return *refusal;
  ByteReader in(r.data);
  JobSelect m;
  if (i != 1) m.master_of_task = static_cast<std::uint8_t>(i - kMasterJobInstanceBase);
  m.name = in.fixed_string(kJobNameWidth);
  m.line = in.u32();
  if (auto refusal = first_refusal(
          {expect_value(r, !m.name.empty(), "job name length", 0, "must be 1-32 bytes"),
           expect_value(r, m.line <= kJobLineMax, "line", m.line, "must be 0-9999")}))
    return *refusal;
  return m;
}

}  // namespace

// ---- rules ----

namespace rules {
namespace {

// "a or b or c"
template <class T, class Format>
std::string one_of(std::initializer_list<T> values, Format format) {
  std::string out;
  for (const T& v : values) out += (out.empty() ? "" : " or ") + format(v);
  return out;
}
template <class T>
std::string one_of(std::initializer_list<T> values) {
  return one_of(values, [](const T& v) { return fmt::format("{}", v); });
}

}  // namespace

std::optional<Refusal> expect_command(const Request& r, Command command) {
  if (r.header.division != Division::robot_control)
    return refuse(added_status::division_error,
                  fmt::format("{}: division = {}: must be 1 (robot control); file control (2) "
                              "is served on port {}",
                              to_string(r.header.command), static_cast<int>(r.header.division),
                              kFileControlPort));
  if (r.header.command != command)
    return Refusal{status::command_not_defined, 0,
                   fmt::format("{}: expected {}", to_string(r.header.command), to_string(command))};
  return std::nullopt;
}

std::optional<Refusal> expect_service(const Request& r, std::initializer_list<Service> services) {
  if (std::find(services.begin(), services.end(), r.header.service) != services.end())
    return std::nullopt;
  return Refusal{status::command_not_defined, 0,
                 fmt::format("{}: service = 0x{:02X}: must be {}", to_string(r.header.command),
                             static_cast<int>(r.header.service), one_of(services, [](Service s) {
                               return fmt::format("0x{:02X}", static_cast<int>(s));
                             }))};
}

std::optional<Refusal> expect_instance(const Request& r, bool ok, std::string_view rule) {
  if (ok) return std::nullopt;
  return refuse(
      added_status::instance_error,
      fmt::format("{}: instance = {}: {}", to_string(r.header.command), r.header.instance, rule));
}

std::optional<Refusal> expect_attribute(const Request& r,
                                        std::initializer_list<std::uint8_t> attributes) {
  if (std::find(attributes.begin(), attributes.end(), r.header.attribute) != attributes.end())
    return std::nullopt;
  return refuse(added_status::attribute_error,
                fmt::format("{}: attribute = {}: must be {}", to_string(r.header.command),
                            r.header.attribute, one_of(attributes)));
}

std::optional<Refusal> expect_data_size(const Request& r,
                                        std::initializer_list<std::size_t> sizes) {
  if (std::find(sizes.begin(), sizes.end(), r.data.size()) != sizes.end()) return std::nullopt;
  return refuse(added_status::data_size_error,
                fmt::format("{} (service 0x{:02X}): data part = {} bytes: must be {}",
                            to_string(r.header.command), static_cast<int>(r.header.service),
                            r.data.size(), one_of(sizes)));
}

std::optional<Refusal> expect_value(const Request& r, bool ok, std::string_view field,
                                    long long value, std::string_view rule) {
  if (ok) return std::nullopt;
  return refuse(added_status::data_out_of_range,
                fmt::format("{}: {} = {}: {}", to_string(r.header.command), field, value, rule));
}

Status check_fixed_string(std::string_view text, std::size_t width, std::string_view field) {
  if (text.size() > width)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("{} \"{}\" is {} bytes: at most {}", field, text, text.size(), width), "hses");
  if (text.find('\0') != std::string_view::npos)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{} contains a NUL byte (the wire pads with NUL)", field),
                      "hses");
  return {};
}

Result<Request> checked_request(Command command, std::uint16_t instance, std::uint8_t attribute,
                                Service service, std::vector<std::uint8_t> data) {
  Request request;
  request.header.command = command;
  request.header.instance = instance;
  request.header.attribute = attribute;
  request.header.service = service;
  request.data = std::move(data);
  if (auto refusal = check_request(request)) return refusal->to_error();
  return request;
}

Status expect_reply_size(const Reply& reply, std::size_t size, std::string_view what) {
  if (reply.data.size() == size) return {};
  return make_error(
      ErrorCode::invalid_argument,
      fmt::format("{} reply: data part = {} bytes: must be {}", what, reply.data.size(), size),
      "hses");
}

Status expect_empty_reply(const Reply& reply, Command command) {
  if (Status s = reply_status(reply.header, to_string(command)); !s) return s;
  return expect_reply_size(reply, 0, to_string(command));
}

}  // namespace rules

// ---- check_request ----

std::optional<Refusal> check_request(const Request& r) {
  if (r.header.division != Division::robot_control) return expect_command(r, r.header.command);
  const Service s = r.header.service;
  switch (r.header.command) {
    case Command::alarm:
      return refusal_of(parse_alarm_read(r));
    case Command::alarm_history:
      return refusal_of(parse_alarm_history_read(r));
    case Command::status:
      return refusal_of(parse_status_read(r));
    case Command::position:
      return refusal_of(parse_position_read(r));
    case Command::b_variable:
    case Command::i_variable:
    case Command::d_variable:
    case Command::r_variable:
      if (is_write(s)) return refusal_of(parse_variable_write(r));
      if (auto refusal =
              expect_service(r, {Service::get_attribute_single, Service::get_attribute_all,
                                 Service::set_attribute_single, Service::set_attribute_all}))
        return refusal;
      return refusal_of(parse_variable_read(r));
    case Command::p_variable:
      if (s == Service::set_attribute_all) return refusal_of(parse_position_variable_write(r));
      if (auto refusal =
              expect_service(r, {Service::get_attribute_all, Service::set_attribute_all}))
        return refusal;
      return refusal_of(parse_position_variable_read(r));
    case Command::alarm_reset:
      return refusal_of(parse_alarm_reset(r));
    case Command::hold_servo:
      return refusal_of(parse_switch(r));
    case Command::job_start:
      return refusal_of(parse_job_start(r));
    case Command::job_select:
      return refusal_of(parse_job_select(r));
    case Command::move_cartesian:
      return refusal_of(rules::parse_cartesian_move(r));
    case Command::move_pulse:
      return refusal_of(rules::parse_pulse_move(r));
    case Command::plural_io:
    case Command::plural_m_register:
    case Command::plural_b:
    case Command::plural_i:
    case Command::plural_d:
    case Command::plural_r:
    case Command::plural_s:
    case Command::plural_p:
      if (s == Service::write_plural) return refusal_of(rules::parse_plural_write(r));
      if (auto refusal = expect_service(r, {Service::read_plural, Service::write_plural}))
        return refusal;
      return refusal_of(rules::parse_plural_read(r));
  }
  return Refusal{status::command_not_defined, 0,
                 fmt::format("{}: not a command this codec knows", to_string(r.header.command))};
}

// ---- requests ----

Result<Request> to_request(const StatusRead&) {
  return rules::checked_request(Command::status, 1, 0, Service::get_attribute_all);
}

Result<Request> to_request(const AlarmRead& m) {
  return rules::checked_request(Command::alarm, m.index, 0, Service::get_attribute_all);
}

Result<Request> to_request(const AlarmHistoryRead& m) {
  const int instance = static_cast<int>(m.kind) + m.index;
  // Checked here: an index over 100 could name another kind's instance.
  if (m.index < 1 || m.index > 100)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("alarm history index = {}: must be 1-100", m.index), "hses");
  return rules::checked_request(Command::alarm_history, static_cast<std::uint16_t>(instance), 0,
                                Service::get_attribute_all);
}

Result<Request> to_request(const PositionRead& m) {
  const std::uint16_t instance = position_instance(m);
  if (instance == 0)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("position read: group number = {}: must be R1-R8, B1-B8 or "
                                  "S1-S24, and Cartesian only for a robot",
                                  m.number),
                      "hses");
  return rules::checked_request(Command::position, instance, 0, Service::get_attribute_all);
}

Result<Request> to_request(const VariableRead& m) {
  return rules::checked_request(variable_command(m.type), m.index, 1,
                                Service::get_attribute_single);
}

Result<Request> to_request(const VariableWrite& m) {
  const auto type = static_cast<VariableType>(m.value.index());
  return rules::checked_request(variable_command(type), m.index, 1, Service::set_attribute_single,
                                write_value(m.value));
}

Result<Request> to_request(const PositionVariableRead& m) {
  return rules::checked_request(Command::p_variable, m.index, 0, Service::get_attribute_all);
}

Result<Request> to_request(const PositionVariableWrite& m) {
  auto block = encode_position_block(m.position);
  if (!block) return std::move(block).error();
  return rules::checked_request(Command::p_variable, m.index, 0, Service::set_attribute_all,
                                std::move(*block));
}

Result<Request> to_request(const AlarmReset& m) {
  return rules::checked_request(Command::alarm_reset, static_cast<std::uint16_t>(m.action), 1,
                                Service::set_attribute_single, u32_data(1));
}

Result<Request> to_request(const SwitchCommand& m) {
  return rules::checked_request(Command::hold_servo, static_cast<std::uint16_t>(m.target), 1,
                                Service::set_attribute_single, u32_data(m.on ? 1 : 2));
}

Result<Request> to_request(const JobStart&) {
  return rules::checked_request(Command::job_start, 1, 1, Service::set_attribute_single,
                                u32_data(1));
}

Result<Request> to_request(const JobSelect& m) {
  if (Status s = rules::check_fixed_string(m.name, kJobNameWidth, "job name"); !s)
    return std::move(s).error();
  if (m.master_of_task && *m.master_of_task > kMaxTask)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("job select: master_of_task = {}: must be 0-5",
                                  static_cast<int>(*m.master_of_task)),
                      "hses");
  const std::uint16_t instance =
      m.master_of_task ? static_cast<std::uint16_t>(kMasterJobInstanceBase + *m.master_of_task) : 1;
  std::vector<std::uint8_t> data;
  ByteWriter w(data);
  w.fixed_string(m.name, kJobNameWidth);
  w.u32(m.line);
  return rules::checked_request(Command::job_select, instance, 0, Service::set_attribute_all,
                                std::move(data));
}

template <>
Result<StatusRead> parse_request(const Request& r) {
  return to_result(parse_status_read(r));
}
template <>
Result<AlarmRead> parse_request(const Request& r) {
  return to_result(parse_alarm_read(r));
}
template <>
Result<AlarmHistoryRead> parse_request(const Request& r) {
  return to_result(parse_alarm_history_read(r));
}
template <>
Result<PositionRead> parse_request(const Request& r) {
  return to_result(parse_position_read(r));
}
template <>
Result<VariableRead> parse_request(const Request& r) {
  return to_result(parse_variable_read(r));
}
template <>
Result<VariableWrite> parse_request(const Request& r) {
  return to_result(parse_variable_write(r));
}
template <>
Result<PositionVariableRead> parse_request(const Request& r) {
  return to_result(parse_position_variable_read(r));
}
template <>
Result<PositionVariableWrite> parse_request(const Request& r) {
  return to_result(parse_position_variable_write(r));
}
template <>
Result<AlarmReset> parse_request(const Request& r) {
  return to_result(parse_alarm_reset(r));
}
template <>
Result<SwitchCommand> parse_request(const Request& r) {
  return to_result(parse_switch(r));
}
template <>
Result<JobStart> parse_request(const Request& r) {
  return to_result(parse_job_start(r));
}
template <>
Result<JobSelect> parse_request(const Request& r) {
  return to_result(parse_job_select(r));
}

// ---- replies ----

Result<Reply> to_reply(const RequestHeader& request, const RobotStatus& s) {
  const std::uint32_t data1 = bit(s.step, 0) | bit(s.one_cycle, 1) | bit(s.continuous, 2) |
                              bit(s.running, 3) | bit(s.safe_operation, 4) | bit(s.teach, 5) |
                              bit(s.play, 6) | bit(s.remote, 7);
  const std::uint32_t data2 = bit(s.hold_pendant, 1) | bit(s.hold_external, 2) |
                              bit(s.hold_command, 3) | bit(s.alarm, 4) | bit(s.error, 5) |
                              bit(s.servo_on, 6);
  std::vector<std::uint8_t> data;
  ByteWriter w(data);
  w.u32(data1);
  w.u32(data2);
  return reply_to(request, std::move(data));
}

Result<Reply> to_reply(const RequestHeader& request, const Alarm& a) {
  if (Status s = check_alarm_strings(a); !s) return std::move(s).error();
  std::vector<std::uint8_t> data;
  ByteWriter w(data);
  w.u32(a.code);
  w.u32(a.data);
  w.u32(a.type);
  w.fixed_string(a.time, kAlarmTimeWidth);
  w.fixed_string(a.name, kAlarmNameWidth);
  return reply_to(request, std::move(data));
}

Result<Reply> to_reply(const RequestHeader& request, const Position& position,
                       std::size_t block_size) {
  auto block = encode_position_block(position, block_size);
  if (!block) return std::move(block).error();
  return reply_to(request, std::move(*block));
}

Result<Reply> to_reply(const RequestHeader& request, const VariableValue& value) {
  return reply_to(request, write_value(value));
}

Result<RobotStatus> parse_reply(const StatusRead&, const Reply& reply) {
  const std::string what = to_string(Command::status);
  if (Status s = reply_status(reply.header, what); !s) return std::move(s).error();
  if (Status s = rules::expect_reply_size(reply, kStatusSize, what); !s)
    return std::move(s).error();
  ByteReader r(reply.data);
  const std::uint32_t d1 = r.u32(), d2 = r.u32();
  RobotStatus s;
  s.step = has_bit(d1, 0);
  s.one_cycle = has_bit(d1, 1);
  s.continuous = has_bit(d1, 2);
  s.running = has_bit(d1, 3);
  s.safe_operation = has_bit(d1, 4);
  s.teach = has_bit(d1, 5);
  s.play = has_bit(d1, 6);
  s.remote = has_bit(d1, 7);
  s.hold_pendant = has_bit(d2, 1);
  s.hold_external = has_bit(d2, 2);
  s.hold_command = has_bit(d2, 3);
  s.alarm = has_bit(d2, 4);
  s.error = has_bit(d2, 5);
  s.servo_on = has_bit(d2, 6);
  return s;
}

Result<Alarm> parse_reply(const AlarmRead&, const Reply& reply) {
  return parse_alarm_reply(reply, Command::alarm);
}

Result<Alarm> parse_reply(const AlarmHistoryRead&, const Reply& reply) {
  return parse_alarm_reply(reply, Command::alarm_history);
}

Result<Position> parse_reply(const PositionRead& request, const Reply& reply) {
  const std::string what = to_string(Command::position);
  if (Status s = reply_status(reply.header, what); !s) return std::move(s).error();
  auto position = decode_position_block(reply.data);
  if (!position)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{} reply: {}", what, position.error().message), "hses");
  const auto* cartesian = std::get_if<CartesianPosition>(&*position);
  if (request.kind == PositionKind::pulse && cartesian)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{} reply: data type = {}: a pulse read must answer 0", what,
                                  static_cast<std::uint32_t>(cartesian->frame)),
                      "hses");
  if (request.kind == PositionKind::cartesian &&
      (!cartesian || cartesian->frame != CartesianFrame::base))
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("{} reply: data type = {}: a Cartesian read must answer 16 (base "
                    "frame)",
                    what, cartesian ? static_cast<std::uint32_t>(cartesian->frame) : 0),
        "hses");
  return position;
}

Result<VariableValue> parse_reply(const VariableRead& request, const Reply& reply) {
  const std::string what = to_string(variable_command(request.type));
  if (Status s = reply_status(reply.header, what); !s) return std::move(s).error();
  if (Status s = rules::expect_reply_size(reply, value_size(request.type), what); !s)
    return std::move(s).error();
  return read_value(request.type, reply.data);
}

Result<Position> parse_reply(const PositionVariableRead&, const Reply& reply) {
  const std::string what = to_string(Command::p_variable);
  if (Status s = reply_status(reply.header, what); !s) return std::move(s).error();
  if (Status s = rules::expect_reply_size(reply, kPositionBlockSize, what); !s)
    return std::move(s).error();
  auto position = decode_position_block(reply.data);
  if (!position)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{} reply: {}", what, position.error().message), "hses");
  return position;
}

Status parse_reply(const VariableWrite& request, const Reply& reply) {
  return rules::expect_empty_reply(
      reply, variable_command(static_cast<VariableType>(request.value.index())));
}
Status parse_reply(const PositionVariableWrite&, const Reply& reply) {
  return rules::expect_empty_reply(reply, Command::p_variable);
}
Status parse_reply(const AlarmReset&, const Reply& reply) {
  return rules::expect_empty_reply(reply, Command::alarm_reset);
}
Status parse_reply(const SwitchCommand&, const Reply& reply) {
  return rules::expect_empty_reply(reply, Command::hold_servo);
}
Status parse_reply(const JobStart&, const Reply& reply) {
  return rules::expect_empty_reply(reply, Command::job_start);
}
Status parse_reply(const JobSelect&, const Reply& reply) {
  return rules::expect_empty_reply(reply, Command::job_select);
}

}  // namespace seamtrack::yaskawa
