// The HSES codec against golden datagrams written byte by byte from the protocol tables
// (shared/reference/hses.md), round trips of every message, and malformed input.
#include "hses_codec.hpp"

#include <cctype>
#include <cmath>
#include <functional>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace seamtrack::yaskawa {
namespace {

// "59 45 52 43 ..." → bytes; whitespace is ignored, and '#' starts a comment up to the line's end.
Datagram hex(std::string_view text) {
  Datagram out;
  std::string digits;
  bool comment = false;
  for (char c : text) {
    if (c == '#') comment = true;
    if (c == '\n') comment = false;
    if (!comment && std::isxdigit(static_cast<unsigned char>(c))) digits += c;
  }
  EXPECT_EQ(digits.size() % 2, 0u) << text;
  for (std::size_t i = 0; i + 1 < digits.size(); i += 2)
    out.push_back(static_cast<std::uint8_t>(std::stoi(digits.substr(i, 2), nullptr, 16)));
  return out;
}

Datagram operator+(Datagram a, const Datagram& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The fixed part of every header: "YERC", header size 32.
const std::string kYerc = "59 45 52 43  20 00";
// Bytes 16-23, reserved: "99999999" (on a line of its own, which ends a comment before it).
const std::string kNines = "\n39 39 39 39 39 39 39 39\n";

Datagram request_bytes(const Request& r) {
  auto bytes = encode(r);
  EXPECT_TRUE(bytes.ok()) << bytes.error().what();
  return bytes.ok() ? *bytes : Datagram{};
}

template <class T>
Request request_of(const T& message, std::uint8_t request_id) {
  auto request = to_request(message);
  EXPECT_TRUE(request.ok()) << request.error().what();
  if (!request.ok()) return {};
  request->header.request_id = request_id;
  return *request;
}

Reply decoded_reply(const Datagram& bytes) {
  auto reply = decode_reply(bytes);
  EXPECT_TRUE(reply.ok()) << reply.error().what();
  return reply.ok() ? *reply : Reply{};
}

Reply reply_bytes_round_trip(const Reply& reply) {
  auto bytes = encode(reply);
  EXPECT_TRUE(bytes.ok()) << bytes.error().what();
  return bytes.ok() ? decoded_reply(*bytes) : Reply{};
}

bool mentions(const Error& e, std::string_view text) {
  return e.message.find(text) != std::string::npos;
}

// ---- golden datagrams ----

TEST(GoldenDatagram, StatusRequestIsByteExact) {
  const Datagram expected = hex(kYerc + R"(
      00 00          # data size 0
      03 01 00 05    # reserved 3, division 1, ACK 0, request ID 5
      00 00 00 00    # block 0 )" +
                                kNines + R"(
      72 00 01 00    # command 0x72, instance 1
      00 01 00 00    # attribute 0, service 0x01, padding)");
  ASSERT_EQ(expected.size(), 32u);
  EXPECT_EQ(request_bytes(request_of(StatusRead{}, 5)), expected);

  auto request = decode_request(expected);
  ASSERT_TRUE(request.ok()) << request.error().what();
  EXPECT_EQ(request->header.command, Command::status);
  EXPECT_EQ(request->header.request_id, 5);
  EXPECT_FALSE(check_request(*request).has_value());
  EXPECT_TRUE(parse_request<StatusRead>(*request).ok());
}

// S5's YRC1000 reply: one cycle, play and command remote (0xC2), Data2 = 0.
TEST(GoldenDatagram, StatusReplyWithData1C2MeansOneCyclePlayRemote) {
  const Datagram golden = hex(kYerc + R"(
      08 00          # data size 8
      03 01 01 05    # reserved, division 1, ACK 1, request ID 5
      00 00 00 80    # block 0x80000000 )" +
                              kNines + R"(
      81 00 00 00    # service 0x81, status 0, added-status size 0, padding
      00 00 00 00    # added status 0, padding
      C2 00 00 00    # Data1
      00 00 00 00    # Data2)");
  const Reply reply = decoded_reply(golden);
  EXPECT_TRUE(check_reply_matches(request_of(StatusRead{}, 5).header, reply.header).ok());
  auto status = parse_reply(StatusRead{}, reply);
  ASSERT_TRUE(status.ok()) << status.error().what();
  RobotStatus expected;
  expected.one_cycle = true;
  expected.play = true;
  expected.remote = true;
  EXPECT_EQ(*status, expected);
  EXPECT_FALSE(status->servo_on);

  auto encoded = to_reply(request_of(StatusRead{}, 5).header, expected);
  ASSERT_TRUE(encoded.ok());
  EXPECT_EQ(encode(*encoded).value(), golden);
}

TEST(GoldenDatagram, StatusReplyBitsOfData2) {
  const Datagram golden = hex(kYerc + "08 00 03 01 01 00 00 00 00 80" + kNines +
                              "81 00 00 00 00 00 00 00  20 00 00 00  4A 00 00 00");
  auto status = parse_reply(StatusRead{}, decoded_reply(golden));
  ASSERT_TRUE(status.ok());
  EXPECT_TRUE(status->teach);           // Data1 bit 5
  EXPECT_TRUE(status->hold_pendant);    // Data2 bit 1
  EXPECT_TRUE(status->hold_command);    // bit 3
  EXPECT_TRUE(status->servo_on);        // bit 6
  EXPECT_FALSE(status->hold_external);  // bit 2
  EXPECT_FALSE(status->alarm || status->error);
  EXPECT_TRUE(status->held());
}

// S5: a request with a bad instance is answered with status 0x1F, one word of added status A001.
TEST(GoldenDatagram, InstanceErrorReplyIsRefusalWithA001) {
  const Datagram golden = hex(kYerc + R"(
      00 00          # data size 0
      03 01 01 05    # request ID 5
      00 00 00 80 )" + kNines +
                              R"(
      81 1F 01 00    # service 0x81, status 0x1F, added-status size 1
      01 A0 00 00    # added status 0xA001)");
  const Reply reply = decoded_reply(golden);
  EXPECT_EQ(reply.header.status, status::error);
  EXPECT_EQ(reply.header.added_status, 0xA001);
  auto status = parse_reply(StatusRead{}, reply);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::invalid_argument);
  EXPECT_TRUE(mentions(status.error(), "0xA001")) << status.error().message;
  EXPECT_TRUE(mentions(status.error(), "instance error")) << status.error().message;

  // A controller gives the same bytes for a status read of instance 2.
  Request bad = request_of(StatusRead{}, 5);
  bad.header.instance = 2;
  const auto refusal = check_request(bad);
  ASSERT_TRUE(refusal.has_value());
  EXPECT_EQ(refusal->added_status, 0xA001);
  EXPECT_TRUE(refusal->message.find("instance = 2") != std::string::npos) << refusal->message;
  EXPECT_EQ(encode(refusal_reply(bad.header, *refusal)).value(), golden);
}

TEST(GoldenDatagram, CartesianPositionRequestIsByteExact) {
  const Datagram expected = hex(kYerc + "00 00 03 01 00 07 00 00 00 00" + kNines + R"(
      75 00 65 00    # command 0x75, instance 101 (R1 Cartesian)
      00 01 00 00    # attribute 0, service 0x01)");
  EXPECT_EQ(request_bytes(request_of(PositionRead{}, 7)), expected);
  EXPECT_EQ(
      request_bytes(request_of(PositionRead{ControlGroup::robot, 1, PositionKind::pulse}, 7))[26],
      0x01);
  EXPECT_EQ(
      request_bytes(request_of(PositionRead{ControlGroup::station, 3, PositionKind::pulse}, 7))[26],
      23);
}

// A 6-axis YRC1000 answers 0x75 with 44 bytes.
const std::string kPositionReply44 = kYerc + R"(
    2C 00          # data size 44
    03 01 01 07    # request ID 7
    00 00 00 80 )" + kNines + R"(
    81 00 00 00  00 00 00 00
    10 00 00 00    # data type 16 (base frame)
    04 00 00 00    # form: no flip
    01 00 00 00    # tool 1
    00 00 00 00    # user frame 0
    00 00 00 00    # extended form
    03 67 07 00    # X  485123 µm
    2C CF FF FF    # Y  -12500 µm
    0A 94 04 00    # Z  300042 µm
    40 77 1B 00    # Rx 1800000 × 0.0001°
    FD EB FF FF    # Ry -5123
    64 C5 0D 00    # Rz 902500)";

TEST(GoldenDatagram, CartesianPositionReplyIsConvertedToMillimetresAndDegrees) {
  auto position = parse_reply(PositionRead{}, decoded_reply(hex(kPositionReply44)));
  ASSERT_TRUE(position.ok()) << position.error().what();
  const auto* c = std::get_if<CartesianPosition>(&*position);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->frame, CartesianFrame::base);
  EXPECT_DOUBLE_EQ(c->pose.x_mm, 485.123);
  EXPECT_DOUBLE_EQ(c->pose.y_mm, -12.5);
  EXPECT_DOUBLE_EQ(c->pose.z_mm, 300.042);
  EXPECT_DOUBLE_EQ(c->pose.rx_deg, 180.0);
  EXPECT_DOUBLE_EQ(c->pose.ry_deg, -0.5123);
  EXPECT_DOUBLE_EQ(c->pose.rz_deg, 90.25);
  EXPECT_EQ(c->re_deg, 0.0);
  EXPECT_EQ(c->form, form::no_flip);
  EXPECT_EQ(c->tool, 1u);

  auto reply = to_reply(request_of(PositionRead{}, 7).header, *position, 44);
  ASSERT_TRUE(reply.ok()) << reply.error().what();
  EXPECT_EQ(encode(*reply).value(), hex(kPositionReply44));
}

TEST(GoldenDatagram, PositionReplyOf52BytesCarriesAxes7And8) {
  // The 44-byte reply with Re = 12.5° and axis 8 = 7: data size 52.
  Datagram golden = hex(kPositionReply44) + hex("48 E8 01 00  07 00 00 00");
  golden[6] = 52;
  auto position = parse_reply(PositionRead{}, decoded_reply(golden));
  ASSERT_TRUE(position.ok()) << position.error().what();
  EXPECT_DOUBLE_EQ(std::get<CartesianPosition>(*position).re_deg, 12.5);

  golden[32] = 0;  // data type 0: a pulse block, axes in pulses
  auto pulses =
      parse_reply(PositionRead{ControlGroup::robot, 1, PositionKind::pulse}, decoded_reply(golden));
  ASSERT_TRUE(pulses.ok()) << pulses.error().what();
  const auto& p = std::get<PulsePosition>(*pulses);
  EXPECT_EQ(p.axes[0], 485123);
  EXPECT_EQ(p.axes[1], -12500);
  EXPECT_EQ(p.axes[6], 125000);
  EXPECT_EQ(p.axes[7], 7);
}

TEST(GoldenDatagram, PositionVariableWriteIsByteExact) {
  CartesianPosition c;
  c.pose = {100.0, 200.5, -50.25, 180.0, 0.0, -90.0};
  const Datagram expected = hex(kYerc + R"(
      34 00          # data size 52
      03 01 00 2A    # request ID 42
      00 00 00 00 )" + kNines + R"(
      7F 00 05 00    # command 0x7F, P005
      00 02 00 00    # attribute 0, service 0x02 (Set_Attribute_All)
      10 00 00 00    # data type 16, base frame
      00 00 00 00    # form
      00 00 00 00    # tool
      00 00 00 00    # user frame
      00 00 00 00    # extended form
      A0 86 01 00    # X  100000 µm
      34 0F 03 00    # Y  200500
      B6 3B FF FF    # Z  -50250
      40 77 1B 00    # Rx 1800000 × 0.0001°
      00 00 00 00    # Ry
      60 44 F2 FF    # Rz -900000
      00 00 00 00    # axis 7
      00 00 00 00    # axis 8)");
  EXPECT_EQ(request_bytes(request_of(PositionVariableWrite{5, c}, 42)), expected);

  auto request = decode_request(expected);
  ASSERT_TRUE(request.ok());
  auto write = parse_request<PositionVariableWrite>(*request);
  ASSERT_TRUE(write.ok()) << write.error().what();
  EXPECT_EQ(write->index, 5);
  EXPECT_DOUBLE_EQ(std::get<CartesianPosition>(write->position).pose.z_mm, -50.25);
}

TEST(GoldenDatagram, CartesianMoveRequestIsByteExact) {
  CartesianMove move;  // linear absolute, R1, base frame
  move.speed = {SpeedClass::linear, 25.0};
  move.target = {485.123, -12.5, 300.042, 180.0, 0.0, 90.0};
  move.tool = 1;
  const Datagram expected = hex(kYerc + R"(
      68 00          # data size 104
      03 01 00 10    # request ID 16
      00 00 00 00 )" + kNines + R"(
      8A 00 02 00    # command 0x8A, instance 2 (linear absolute)
      01 02 00 00    # attribute 1, service 0x02
      01 00 00 00    # robot group R1
      00 00 00 00    # station group none
      01 00 00 00    # speed class 1 (V, 0.1 mm/s)
      FA 00 00 00    # speed 250 = 25.0 mm/s
      10 00 00 00    # coordinate 16 (base)
      03 67 07 00    # X  485123 µm
      2C CF FF FF    # Y  -12500
      0A 94 04 00    # Z  300042
      40 77 1B 00    # Rx 1800000 × 0.0001°
      00 00 00 00    # Ry
      A0 BB 0D 00    # Rz 900000
      00 00 00 00    # reserved
      00 00 00 00    # reserved
      00 00 00 00    # form
      00 00 00 00    # extended form
      01 00 00 00    # tool 1
      00 00 00 00    # user frame 0
      00 00 00 00  00 00 00 00  00 00 00 00                             # base axes
      00 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00  # station axes)");
  ASSERT_EQ(expected.size(), 32u + 104u);
  EXPECT_EQ(request_bytes(request_of(move, 16)), expected);

  auto parsed = parse_request<CartesianMove>(decode_request(expected).value());
  ASSERT_TRUE(parsed.ok()) << parsed.error().what();
  EXPECT_EQ(parsed->speed.speed_class, SpeedClass::linear);
  EXPECT_DOUBLE_EQ(parsed->speed.value, 25.0);
  EXPECT_DOUBLE_EQ(parsed->target.x_mm, 485.123);
  EXPECT_EQ(parsed->type, CartesianMoveType::linear_absolute);
}

TEST(GoldenDatagram, PulseMoveRequestIsByteExact) {
  PulseMove move;  // joint absolute, R1
  move.speed = {SpeedClass::joint, 12.5};
  move.robot_axes = {1000, -2000, 0, 0, 0, 0, 0, 0};
  const Datagram expected = hex(kYerc + "58 00  03 01 00 11  00 00 00 00" + kNines + R"(
      8B 00 01 00    # command 0x8B, instance 1 (joint absolute)
      01 02 00 00    # attribute 1, service 0x02
      01 00 00 00  00 00 00 00    # R1, no station
      00 00 00 00    # speed class 0 (%, 0.01 %)
      E2 04 00 00    # speed 1250 = 12.5 %
      E8 03 00 00    # axis 1: 1000 pulses
      30 F8 FF FF    # axis 2: -2000
      00 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00  # axes 3-8
      00 00 00 00    # tool
      00 00 00 00  00 00 00 00  00 00 00 00                             # base axes
      00 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00  00 00 00 00  # station axes)");
  ASSERT_EQ(expected.size(), 32u + 88u);
  EXPECT_EQ(request_bytes(request_of(move, 0x11)), expected);
}

TEST(GoldenDatagram, ServoOnHoldOffJobStartAndAlarmResetAreByteExact) {
  const std::string head = kYerc + "04 00  03 01 00 01  00 00 00 00" + kNines;
  EXPECT_EQ(request_bytes(request_of(SwitchCommand{Switch::servo, true}, 1)),
            hex(head + "83 00 02 00  01 10 00 00  01 00 00 00"));
  EXPECT_EQ(request_bytes(request_of(SwitchCommand{Switch::hold, false}, 1)),
            hex(head + "83 00 01 00  01 10 00 00  02 00 00 00"));
  EXPECT_EQ(request_bytes(request_of(JobStart{}, 1)),
            hex(head + "86 00 01 00  01 10 00 00  01 00 00 00"));
  EXPECT_EQ(request_bytes(request_of(AlarmReset{AlarmResetAction::cancel_error}, 1)),
            hex(head + "82 00 02 00  01 10 00 00  01 00 00 00"));
}

TEST(GoldenDatagram, JobSelectIsByteExact) {
  const Datagram expected = hex(kYerc + "24 00  03 01 00 03  00 00 00 00" + kNines + R"(
      87 00 01 00    # command 0x87, instance 1 (the executing job)
      00 02 00 00    # attribute 0, service 0x02
      53 43 41 4E 31 00 00 00  00 00 00 00 00 00 00 00
      00 00 00 00 00 00 00 00  00 00 00 00 00 00 00 00   # "SCAN1", NUL-padded to 32
      0C 00 00 00    # line 12)");
  EXPECT_EQ(request_bytes(request_of(JobSelect{std::nullopt, "SCAN1", 12}, 3)), expected);
  auto parsed = parse_request<JobSelect>(decode_request(expected).value());
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed->name, "SCAN1");
  EXPECT_EQ(parsed->line, 12u);
  EXPECT_FALSE(parsed->master_of_task.has_value());
}

TEST(GoldenDatagram, VariableReadsAndWritesAreByteExact) {
  const std::string head0 = kYerc + "00 00  03 01 00 02  00 00 00 00" + kNines;
  EXPECT_EQ(request_bytes(request_of(VariableRead{VariableType::d, 7}, 2)),
            hex(head0 + "7C 00 07 00  01 0E 00 00"));
  EXPECT_EQ(
      request_bytes(request_of(VariableWrite{3, std::int16_t{-2}}, 2)),
      hex(kYerc + "02 00  03 01 00 02  00 00 00 00" + kNines + "7B 00 03 00  01 10 00 00  FE FF"));
  EXPECT_EQ(request_bytes(request_of(VariableWrite{99, 1.5f}, 2)),
            hex(kYerc + "04 00  03 01 00 02  00 00 00 00" + kNines +
                "7D 00 63 00  01 10 00 00  00 00 C0 3F"));

  // A B-variable read reply carries exactly 1 byte.
  const Reply reply = decoded_reply(
      hex(kYerc + "01 00 03 01 01 02 00 00 00 80" + kNines + "8E 00 00 00 00 00 00 00  2A"));
  auto value = parse_reply(VariableRead{VariableType::b, 0}, reply);
  ASSERT_TRUE(value.ok()) << value.error().what();
  EXPECT_EQ(std::get<std::uint8_t>(*value), 42);
}

TEST(GoldenDatagram, PluralDReadAndReply) {
  EXPECT_EQ(request_bytes(request_of(PluralRead{PluralKind::d, 10, 2}, 4)),
            hex(kYerc + "04 00  03 01 00 04  00 00 00 00" + kNines +
                "04 03 0A 00  00 33 00 00  02 00 00 00"));
  const Reply reply = decoded_reply(hex(kYerc + "0C 00 03 01 01 04 00 00 00 80" + kNines +
                                        "B3 00 00 00 00 00 00 00"
                                        "02 00 00 00  FF FF FF 7F  60 44 F2 FF"));
  auto values = parse_reply(PluralRead{PluralKind::d, 10, 2}, reply);
  ASSERT_TRUE(values.ok()) << values.error().what();
  EXPECT_EQ(std::get<std::vector<std::int32_t>>(*values),
            (std::vector<std::int32_t>{2147483647, -900000}));
}

TEST(GoldenDatagram, AlarmReplyOfNoAlarmIsAllZeros) {
  Datagram golden =
      hex(kYerc + "3C 00 03 01 01 09 00 00 00 80" + kNines + "81 00 00 00 00 00 00 00") +
      Datagram(60, 0);
  auto alarm = parse_reply(AlarmRead{1}, decoded_reply(golden));
  ASSERT_TRUE(alarm.ok()) << alarm.error().what();
  EXPECT_FALSE(alarm->present());
  EXPECT_EQ(alarm->name, "");

  // Alarm 4107, sub-code 3, type 1, at 2011/10/10 15:49.
  const Datagram with_alarm =
      hex(kYerc + "3C 00 03 01 01 09 00 00 00 80" + kNines + "81 00 00 00 00 00 00 00" +
          "0B 10 00 00  03 00 00 00  01 00 00 00"
          "32 30 31 31 2F 31 30 2F 31 30 20 31 35 3A 34 39"  // "2011/10/10 15:49"
          "4F 55 54 20 4F 46 20 52 41 4E 47 45 00 00 00 00"  // "OUT OF RANGE"
          "00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00");
  alarm = parse_reply(AlarmRead{1}, decoded_reply(with_alarm));
  ASSERT_TRUE(alarm.ok()) << alarm.error().what();
  EXPECT_EQ(alarm->code, 4107u);
  EXPECT_EQ(alarm->time, "2011/10/10 15:49");
  EXPECT_EQ(alarm->name, "OUT OF RANGE");
  auto encoded = to_reply(request_of(AlarmRead{1}, 9).header, *alarm);
  ASSERT_TRUE(encoded.ok());
  EXPECT_EQ(encode(*encoded).value(), with_alarm);
}

// ---- round trips ----

// to_request → encode → decode_request → check_request → parse_request → to_request gives the same
// bytes; returns the parsed message.
template <class T>
T request_round_trip(const T& message) {
  const Request request = request_of(message, 0xA5);
  const Datagram bytes = request_bytes(request);
  auto decoded = decode_request(bytes);
  EXPECT_TRUE(decoded.ok()) << decoded.error().what();
  if (!decoded.ok()) return message;
  EXPECT_EQ(decoded->header, request.header);
  EXPECT_EQ(decoded->data, request.data);
  const auto refusal = check_request(*decoded);
  EXPECT_FALSE(refusal.has_value()) << refusal->message;
  auto parsed = parse_request<T>(*decoded);
  EXPECT_TRUE(parsed.ok()) << parsed.error().what();
  if (!parsed.ok()) return message;
  EXPECT_EQ(request_bytes(request_of(*parsed, 0xA5)), bytes);
  return *parsed;
}

// A write or command: its reply is empty, parse_reply accepts it, and refuses a refusal.
template <class T>
void expect_empty_reply_round_trip(const T& message) {
  const Request request = request_of(message, 3);
  const Reply ok = reply_bytes_round_trip(reply_to(request.header));
  EXPECT_TRUE(check_reply_matches(request.header, ok.header).ok());
  EXPECT_TRUE(parse_reply(message, ok).ok());
  const Reply busy = reply_bytes_round_trip(
      refusal_reply(request.header, Refusal{status::error, added_status::busy, "busy"}));
  const Status refused = parse_reply(message, busy);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::unavailable);
}

TEST(RoundTrip, ReadRequests) {
  request_round_trip(StatusRead{});
  EXPECT_EQ(request_round_trip(AlarmRead{4}).index, 4);
  const auto history = request_round_trip(AlarmHistoryRead{AlarmHistoryKind::offline, 100});
  EXPECT_EQ(history.kind, AlarmHistoryKind::offline);
  EXPECT_EQ(history.index, 100);
  for (const PositionRead m : {PositionRead{ControlGroup::robot, 8, PositionKind::cartesian},
                               PositionRead{ControlGroup::robot, 2, PositionKind::pulse},
                               PositionRead{ControlGroup::base, 8, PositionKind::pulse},
                               PositionRead{ControlGroup::station, 24, PositionKind::pulse}}) {
    const PositionRead back = request_round_trip(m);
    EXPECT_EQ(back.group, m.group);
    EXPECT_EQ(back.number, m.number);
    EXPECT_EQ(back.kind, m.kind);
  }
  for (auto type : {VariableType::b, VariableType::i, VariableType::d, VariableType::r}) {
    const VariableRead back = request_round_trip(VariableRead{type, 99});
    EXPECT_EQ(back.type, type);
    EXPECT_EQ(back.index, 99);
  }
  EXPECT_EQ(request_round_trip(PositionVariableRead{127}).index, 127);
}

TEST(RoundTrip, WriteAndCommandRequests) {
  for (const VariableValue v :
       {VariableValue{std::uint8_t{255}}, VariableValue{std::int16_t{-32768}},
        VariableValue{std::int32_t{-123456789}}, VariableValue{-2.25f}}) {
    EXPECT_EQ(request_round_trip(VariableWrite{12, v}).value, v);
    expect_empty_reply_round_trip(VariableWrite{12, v});
  }
  PulsePosition pulses;
  pulses.axes = {1, -2, 3, -4, 5, -6, 7, -8};
  pulses.tool = 3;
  EXPECT_EQ(std::get<PulsePosition>(request_round_trip(PositionVariableWrite{1, pulses}).position),
            pulses);
  CartesianPosition c;
  c.frame = CartesianFrame::user;
  c.pose = {-1000.001, 0.001, 2147.483, -179.9999, 89.5, 0.0001};
  c.re_deg = -30;
  c.form = form::back | form::from_stored_form;
  c.extended_form = extended_form::w_over_180;
  c.user_frame = 63;
  const auto back =
      std::get<CartesianPosition>(request_round_trip(PositionVariableWrite{2, c}).position);
  EXPECT_DOUBLE_EQ(back.pose.x_mm, -1000.001);
  EXPECT_DOUBLE_EQ(back.pose.rx_deg, -179.9999);
  EXPECT_EQ(back.frame, CartesianFrame::user);
  EXPECT_EQ(back.user_frame, 63u);
  expect_empty_reply_round_trip(PositionVariableWrite{2, c});

  for (auto action : {AlarmResetAction::reset_alarm, AlarmResetAction::cancel_error}) {
    EXPECT_EQ(request_round_trip(AlarmReset{action}).action, action);
    expect_empty_reply_round_trip(AlarmReset{action});
  }
  for (auto target : {Switch::hold, Switch::servo, Switch::hlock})
    for (bool on : {true, false}) {
      const SwitchCommand parsed = request_round_trip(SwitchCommand{target, on});
      EXPECT_EQ(parsed.target, target);
      EXPECT_EQ(parsed.on, on);
      expect_empty_reply_round_trip(SwitchCommand{target, on});
    }
  request_round_trip(JobStart{});
  expect_empty_reply_round_trip(JobStart{});
  const JobSelect select =
      request_round_trip(JobSelect{std::uint8_t{5}, "ABCDEFGHIJKLMNOPQRSTUVWXYZ012345", 9999});
  EXPECT_EQ(select.master_of_task, std::uint8_t{5});
  EXPECT_EQ(select.name.size(), 32u);
  expect_empty_reply_round_trip(select);
}

TEST(RoundTrip, Moves) {
  CartesianMove cartesian;
  cartesian.type = CartesianMoveType::linear_incremental;
  cartesian.robot_group = 2;
  cartesian.speed = {SpeedClass::angular, 12.3};
  cartesian.frame = MoveFrame::tool;
  cartesian.target = {1.5, -2.25, 0.001, 0.0001, -45, 179.9999};
  cartesian.form = form::lower_arm;
  cartesian.tool = 63;
  cartesian.user_frame = 7;
  cartesian.base_axes = {1, 2, 3};
  cartesian.station_axes = {-1, -2, -3, -4, -5, -6};
  const CartesianMove back = request_round_trip(cartesian);
  EXPECT_EQ(back.frame, MoveFrame::tool);
  EXPECT_DOUBLE_EQ(back.speed.value, 12.3);
  EXPECT_DOUBLE_EQ(back.target.z_mm, 0.001);
  EXPECT_EQ(back.station_axes, cartesian.station_axes);
  expect_empty_reply_round_trip(cartesian);

  PulseMove pulse;
  pulse.type = PulseMoveType::linear_absolute;
  pulse.robot_group = 0;
  pulse.station_group = 24;
  pulse.speed = {SpeedClass::joint, 100};
  pulse.robot_axes = {8, 7, 6, 5, 4, 3, 2, 1};
  pulse.tool = 12;
  pulse.station_axes = {100, 200, 300, 400, 500, 600};
  const PulseMove pulse_back = request_round_trip(pulse);
  EXPECT_EQ(pulse_back.station_group, 24u);
  EXPECT_EQ(pulse_back.robot_axes, pulse.robot_axes);
  EXPECT_DOUBLE_EQ(pulse_back.speed.value, 100);
  expect_empty_reply_round_trip(pulse);
}

TEST(RoundTrip, PluralRequestsAndReplies) {
  const std::vector<std::pair<PluralKind, PluralValues>> cases = {
      {PluralKind::io, std::vector<std::uint8_t>{0x01, 0x80}},
      {PluralKind::m_register, std::vector<std::uint16_t>{0, 65535, 42}},
      {PluralKind::b, std::vector<std::uint8_t>(474, 7)},
      {PluralKind::i, std::vector<std::int16_t>{-1, 2, -3}},
      {PluralKind::d, std::vector<std::int32_t>(118, -5)},
      {PluralKind::r, std::vector<float>{0.5f, -1e30f}},
      {PluralKind::s, std::vector<std::string>{"", "sixteen bytes ok", "x"}},
      {PluralKind::p, std::vector<Position>(9, PulsePosition{{1, 2, 3, 4, 5, 6, 7, 8}})},
  };
  for (const auto& [kind, values] : cases) {
    SCOPED_TRACE(to_string(static_cast<Command>(kind)));
    const std::uint16_t first = kind == PluralKind::io ? 2701 : 0;
    const auto count =
        static_cast<std::uint32_t>(std::visit([](const auto& v) { return v.size(); }, values));
    const PluralRead read = request_round_trip(PluralRead{kind, first, count});
    EXPECT_EQ(read.count, count);

    const PluralWrite write{kind, first, values};
    const PluralWrite written = request_round_trip(write);
    EXPECT_EQ(written.values.index(), values.index());
    EXPECT_TRUE(parse_reply(write, reply_to(request_of(write, 1).header)).ok());
    EXPECT_TRUE(parse_reply(write, plural_write_reply(request_of(write, 1).header, count)).ok());
    EXPECT_FALSE(
        parse_reply(write, plural_write_reply(request_of(write, 1).header, count + 1)).ok());

    auto reply = to_reply(request_of(read, 1).header, values);
    ASSERT_TRUE(reply.ok()) << reply.error().what();
    auto parsed = parse_reply(read, reply_bytes_round_trip(*reply));
    ASSERT_TRUE(parsed.ok()) << parsed.error().what();
    auto again = to_reply(request_of(read, 1).header, *parsed);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->data, reply->data);
  }
}

TEST(RoundTrip, ReadReplies) {
  const RequestHeader header = request_of(StatusRead{}, 200).header;
  RobotStatus status;
  status.step = status.continuous = status.running = status.safe_operation = true;
  status.hold_external = status.alarm = status.error = true;
  auto status_reply = to_reply(header, status);
  ASSERT_TRUE(status_reply.ok());
  EXPECT_EQ(parse_reply(StatusRead{}, reply_bytes_round_trip(*status_reply)).value(), status);

  const Alarm alarm{1234, 5, 2, "2024/01/31 23:59", std::string(32, 'N')};
  auto alarm_reply = to_reply(header, alarm);
  ASSERT_TRUE(alarm_reply.ok());
  EXPECT_EQ(parse_reply(AlarmHistoryRead{}, reply_bytes_round_trip(*alarm_reply)).value(), alarm);

  for (const VariableValue v : {VariableValue{std::uint8_t{1}}, VariableValue{std::int16_t{-7}},
                                VariableValue{std::int32_t{1 << 30}}, VariableValue{3.25f}}) {
    const VariableRead read{static_cast<VariableType>(v.index()), 1};
    auto reply = to_reply(request_of(read, 1).header, v);
    ASSERT_TRUE(reply.ok());
    EXPECT_EQ(parse_reply(read, reply_bytes_round_trip(*reply)).value(), v);
  }

  PulsePosition pulses;
  pulses.axes = {10, 20, 30, 40, 50, 60, 0, 0};
  for (std::size_t size : {44u, 48u, 52u}) {
    auto reply = to_reply(header, pulses, size);
    ASSERT_TRUE(reply.ok());
    EXPECT_EQ(reply->data.size(), size);
    auto back = parse_reply(PositionRead{ControlGroup::base, 1, PositionKind::pulse},
                            reply_bytes_round_trip(*reply));
    ASSERT_TRUE(back.ok()) << back.error().what();
    EXPECT_EQ(std::get<PulsePosition>(*back), pulses);
  }
  auto p_reply = to_reply(header, pulses);
  ASSERT_TRUE(p_reply.ok());
  EXPECT_TRUE(parse_reply(PositionVariableRead{0}, *p_reply).ok());
}

// ---- units at the edge ----

TEST(Units, MillimetresAndDegreesRoundToTheWireUnit) {
  EXPECT_EQ(micrometres(485.123, "x").value(), 485123);
  EXPECT_EQ(micrometres(0.0004, "x").value(), 0);
  EXPECT_EQ(micrometres(0.0005, "x").value(), 1);
  EXPECT_EQ(micrometres(-0.0005, "x").value(), -1);
  EXPECT_EQ(ten_thousandths_deg(-0.5123, "ry").value(), -5123);
  EXPECT_DOUBLE_EQ(millimetres(485123), 485.123);
  EXPECT_DOUBLE_EQ(degrees(-5123), -0.5123);
}

TEST(Units, ValuesThatDoNotFitAnI32AreRefusedNamingTheField) {
  const auto nan = micrometres(NAN, "x_mm");
  ASSERT_FALSE(nan.ok());
  EXPECT_TRUE(mentions(nan.error(), "x_mm = nan")) << nan.error().message;
  EXPECT_FALSE(micrometres(2147484.0, "x_mm").ok());  // 2147.484 m
  EXPECT_TRUE(micrometres(-2147483.648, "x_mm").ok());

  CartesianMove move;
  move.target.rz_deg = INFINITY;
  const auto request = to_request(move);
  ASSERT_FALSE(request.ok());
  EXPECT_TRUE(mentions(request.error(), "rz_deg")) << request.error().message;
}

TEST(Units, BlocksTooSmallForTheirAxesAreRefused) {
  CartesianPosition c;
  c.re_deg = 1;
  EXPECT_FALSE(encode_position_block(c, 44).ok());
  EXPECT_TRUE(encode_position_block(c, 48).ok());
  PulsePosition p;
  p.axes[7] = 1;
  EXPECT_FALSE(encode_position_block(p, 48).ok());
  EXPECT_FALSE(encode_position_block(p, 50).ok());  // not 20 + 4 × axes
}

// ---- codes ----

TEST(AddedStatus, EveryCodeOfTheTablesHasAMessage) {
  // hses.md §2.2, every code and both ends of every range.
  const std::vector<std::uint16_t> codes = {
      0x1010, 0x1011, 0x1012, 0x1013, 0x1020, 0x2010, 0x2020, 0x2030, 0x2040, 0x2050, 0x2060,
      0x2070, 0x2080, 0x2090, 0x2100, 0x2110, 0x2120, 0x2130, 0x2150, 0x3010, 0x3040, 0x3050,
      0x3070, 0x3220, 0x3230, 0x3350, 0x3360, 0x3370, 0x3380, 0x3390, 0x3420, 0x3430, 0x3450,
      0x3460, 0x4010, 0x4012, 0x4020, 0x4030, 0x4040, 0x4060, 0x4120, 0x4130, 0x4140, 0x4150,
      0x4170, 0x4190, 0x4200, 0x4230, 0x4420, 0x4430, 0x4480, 0x4490, 0x5110, 0x5200, 0x5480,
      0x6010, 0x6140, 0xA000, 0xA001, 0xA002, 0xA100, 0xA101, 0xB001, 0xB002, 0xB003, 0xB004,
      0xB005, 0xB006, 0xB007, 0xB008, 0xB009, 0xB00A, 0xB00B, 0xB00C, 0xB00D, 0xB00E, 0xC001,
      0xC002, 0xC003, 0xC800, 0xCFFF, 0xD8F1, 0xE444, 0xD8FA, 0xFFF6, 0xFFFE, 0xE24F, 0xE250,
      0xE28B, 0xE28C, 0xE29C, 0xE2A0, 0xE2A7, 0xE2AF, 0xE2B1, 0xE2B2, 0xE2B3, 0xE2B4, 0xE49D,
      0xE49E, 0xE49F, 0xE4A1, 0xE4A2, 0xE4A3, 0xE4A4, 0xE4A5, 0xE4A6, 0xE4A7, 0xE289, 0xE2B0,
      0xE4A8, 0xE4A9, 0xFFF0, 0xFFF8};
  for (std::uint16_t code : codes) {
    EXPECT_TRUE(is_known_added_status(code)) << std::hex << code;
    EXPECT_FALSE(added_status_message(code).empty());
  }
  EXPECT_FALSE(is_known_added_status(0x0001));
  EXPECT_NE(added_status_message(0x0001).find("unknown"), std::string_view::npos);
}

TEST(AddedStatus, ACodeListedOnItsOwnIsMoreSpecificThanItsRange) {
  EXPECT_NE(added_status_message(0x5200).find("data range over"), std::string_view::npos);
  EXPECT_NE(added_status_message(0x5201).find("syntax or format"), std::string_view::npos);
  EXPECT_NE(added_status_message(0x6010).find("robot or station operating"),
            std::string_view::npos);
  EXPECT_NE(added_status_message(0xE2B3).find("file not found"), std::string_view::npos);
  EXPECT_NE(added_status_message(0xE28A).find("system error"), std::string_view::npos);
  EXPECT_NE(added_status_message(0x4040).find("no such job"), std::string_view::npos);
  EXPECT_NE(added_status_message(0x2100).find("remote"), std::string_view::npos);
}

TEST(AddedStatus, StatusesAndCategories) {
  for (int s : {0x00, 0x08, 0x09, 0x1F, 0x28})
    EXPECT_EQ(status_message(static_cast<std::uint8_t>(s)).find("unknown"), std::string_view::npos)
        << s;
  EXPECT_EQ(status_message(0x77), "unknown status");
  EXPECT_EQ(describe_reply_status(0x1F, 0xA001),
            "status 0x1F, added status 0xA001 (instance error: the instance does not exist for "
            "this command)");
  EXPECT_EQ(describe_reply_status(0x08, 0),
            "status 0x08 (the requested command (or its service) "
            "is not defined)");
  for (std::uint16_t busy : {std::uint16_t{0xD8F1}, std::uint16_t{0xE444}, std::uint16_t{0xD8FA},
                             std::uint16_t{0xFFF6}}) {
    EXPECT_TRUE(is_busy(busy));
    EXPECT_EQ(error_code_for(0x1F, busy), ErrorCode::unavailable);
  }
  EXPECT_FALSE(is_busy(0xA001));
  EXPECT_EQ(error_code_for(0x1F, 0x2070), ErrorCode::invalid_state);  // servo off
  EXPECT_EQ(error_code_for(0x1F, 0x4040), ErrorCode::not_found);
  EXPECT_EQ(error_code_for(0x1F, 0xB009), ErrorCode::invalid_argument);
  EXPECT_EQ(error_code_for(0x1F, 0xE2B3), ErrorCode::io);
  EXPECT_EQ(error_code_for(0x08, 0), ErrorCode::invalid_argument);
}

// ---- malformed headers: the validation order ----

const std::string kValidStatusRequest =
    kYerc + "00 00 03 01 00 05 00 00 00 00" + kNines + "72 00 01 00 00 01 00 00";

std::optional<Refusal> header_refusal(const Datagram& d) {
  return check_request_datagram(d);
}

TEST(Malformed, EachHeaderRuleHasItsCodeAndNamesTheField) {
  const Datagram valid = hex(kValidStatusRequest);
  ASSERT_FALSE(header_refusal(valid).has_value());
  struct Case {
    std::string name;
    Datagram datagram;
    std::uint16_t code;
    std::string text;
  };
  auto with = [&](std::size_t at, std::uint8_t v) {
    Datagram d = valid;
    d[at] = v;
    return d;
  };
  const std::vector<Case> cases = {
      {"empty", {}, 0xE49F, "empty"},
      {"over 511 bytes", Datagram(512, 0x59), 0xE49E, "512 bytes"},
      {"short identifier", hex("59 45 52"), 0xE4A6, "identifier"},
      {"wrong identifier", with(3, 'X'), 0xE4A6, "identifier = 59 45 52 58 (\"YERX\")"},
      {"shorter than the header", Datagram(valid.begin(), valid.begin() + 31), 0xE4A5, "31 bytes"},
      {"header size 24", with(4, 24), 0xE4A5, "header size = 24"},
      {"data size 4 without data", with(6, 4), 0xE4A7, "data size = 4"},
      {"data missing",
       hex(kYerc + "01 00 03 01 00 05 00 00 00 00" + kNines + "7A 00 01 00 01 10 00 00"), 0xE4A7,
       "data size = 1"},
      {"division 3", with(9, 3), 0xE4A3, "division = 3"},
      {"ACK 1 in a request", with(10, 1), 0xE4A2, "ACK = 1"},
      {"block number 1", with(12, 1), 0xE4A1, "block number = 0x00000001"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto refusal = header_refusal(c.datagram);
    ASSERT_TRUE(refusal.has_value());
    EXPECT_EQ(refusal->status, status::error);
    EXPECT_EQ(refusal->added_status, c.code);
    EXPECT_NE(refusal->message.find(c.text), std::string::npos) << refusal->message;
    const auto request = decode_request(c.datagram);
    ASSERT_FALSE(request.ok());
    EXPECT_NE(request.error().message.find(c.text), std::string::npos);
    EXPECT_FALSE(decode_reply(c.datagram).ok());
  }
}

TEST(Malformed, TheFirstBrokenRuleInTheOrderIsReported) {
  Datagram d = hex(kValidStatusRequest);
  d[9] = 7;   // division
  d[10] = 1;  // ACK
  d[6] = 9;   // data size
  d[4] = 16;  // header size
  EXPECT_EQ(header_refusal(d)->added_status, 0xE4A5);
  d[4] = 32;
  EXPECT_EQ(header_refusal(d)->added_status, 0xE4A7);
  d[6] = 0;
  EXPECT_EQ(header_refusal(d)->added_status, 0xE4A3);
  d[9] = 1;
  EXPECT_EQ(header_refusal(d)->added_status, 0xE4A2);
  d[0] = 'y';
  EXPECT_EQ(header_refusal(d)->added_status, 0xE4A6);
}

TEST(Malformed, AMalformedHeaderIsAnsweredWithTheFieldsItCarries) {
  Datagram d = hex(kValidStatusRequest);
  d[0] = 'y';  // identifier error
  d[9] = 7;    // division
  const auto header = peek_request_header(d);
  ASSERT_TRUE(header.has_value());
  EXPECT_EQ(static_cast<int>(header->division), 7);
  EXPECT_EQ(header->request_id, 5);
  EXPECT_EQ(header->command, Command::status);
  EXPECT_EQ(header->service, Service::get_attribute_all);
  const Reply reply = refusal_reply(*header, *header_refusal(d));
  EXPECT_EQ(reply.header.request_id, 5);
  EXPECT_EQ(reply.header.service, 0x81);
  EXPECT_EQ(reply.header.added_status, 0xE4A6);
  EXPECT_FALSE(peek_request_header(std::span(d).first(31)).has_value());  // nothing to echo
}

TEST(Malformed, RepliesNeedAck1Block80000000AndAnAddedStatusSizeUpTo2) {
  Datagram reply =
      hex(kYerc + "00 00 03 01 01 05 00 00 00 80" + kNines + "81 00 00 00 00 00 00 00");
  EXPECT_TRUE(decode_reply(reply).ok());
  Datagram bad = reply;
  bad[10] = 0;
  EXPECT_TRUE(mentions(decode_reply(bad).error(), "ACK = 0: must be 1 in a reply"));
  bad = reply;
  bad[15] = 0;
  EXPECT_TRUE(mentions(decode_reply(bad).error(), "block number = 0x00000000"));
  bad = reply;
  bad[26] = 3;
  EXPECT_TRUE(mentions(decode_reply(bad).error(), "added-status size = 3"));
  bad = reply;
  bad[9] = 2;  // file control: the block number is not checked (multi-block transfers)
  bad[15] = 0;
  EXPECT_TRUE(decode_reply(bad).ok());
}

TEST(Malformed, EncodeRefusesADataPartOver479Bytes) {
  Request request;
  request.data.assign(480, 0);
  EXPECT_FALSE(encode(request).ok());
  request.data.resize(479);
  EXPECT_EQ(encode(request).value().size(), 511u);
}

// ---- malformed requests: the command's rules ----

struct RuleCase {
  std::string name;
  Request request;
  std::uint8_t status;
  std::uint16_t added_status;
  std::string text;
};

Request edited(Request r, const std::function<void(Request&)>& edit) {
  edit(r);
  return r;
}

TEST(Malformed, CommandRulesAnswerWithTheProtocolsCodes) {
  const Request status = request_of(StatusRead{}, 1);
  const Request servo = request_of(SwitchCommand{}, 1);
  const Request move = request_of(CartesianMove{}, 1);
  const Request pulse = request_of(PulseMove{}, 1);
  const Request p_write = request_of(PositionVariableWrite{0, PulsePosition{}}, 1);
  const Request plural_b =
      request_of(PluralWrite{PluralKind::b, 0, std::vector<std::uint8_t>{1, 2}}, 1);
  const Request plural_io =
      request_of(PluralWrite{PluralKind::io, 2701, std::vector<std::uint8_t>{1, 2}}, 1);
  const Request job = request_of(JobSelect{std::nullopt, "JOB", 0}, 1);
  auto move_word = [](Request r, std::size_t word, std::uint32_t v) {
    for (std::size_t b = 0; b < 4; ++b)
      r.data[word * 4 + b] = static_cast<std::uint8_t>(v >> (8 * b));
    return r;
  };
  const std::vector<RuleCase> cases = {
      {"file division",
       edited(status, [](Request& r) { r.header.division = Division::file_control; }), 0x1F, 0xE4A3,
       "division = 2"},
      {"unknown command", edited(status, [](Request& r) { r.header.command = Command{0x99}; }),
       0x08, 0, "command 0x99"},
      {"status via 0x0E", edited(status, [](Request& r) { r.header.service = Service{0x0E}; }),
       0x08, 0, "service = 0x0E: must be 0x01"},
      {"status attribute 1", edited(status, [](Request& r) { r.header.attribute = 1; }), 0x1F,
       0xA002, "attribute = 1: must be 0"},
      {"status with data", edited(status, [](Request& r) { r.data = {0}; }), 0x1F, 0xB003,
       "data part = 1 bytes: must be 0"},
      {"alarm instance 5",
       edited(request_of(AlarmRead{}, 1), [](Request& r) { r.header.instance = 5; }), 0x1F, 0xA001,
       "instance = 5: must be 1-4"},
      {"history instance 1000",
       edited(request_of(AlarmHistoryRead{}, 1), [](Request& r) { r.header.instance = 1000; }),
       0x1F, 0xA001, "instance = 1000"},
      {"position instance 9",
       edited(request_of(PositionRead{}, 1), [](Request& r) { r.header.instance = 9; }), 0x1F,
       0xA001, "instance = 9"},
      {"B write of 2 bytes",
       edited(request_of(VariableWrite{}, 1),
              [](Request& r) {
                r.data = {1, 0};
              }),
       0x1F, 0xB003, "must be 1 or 4"},
      {"variable via plural service",
       edited(request_of(VariableRead{}, 1), [](Request& r) { r.header.service = Service{0x33}; }),
       0x08, 0, "service = 0x33"},
      {"servo value 3",
       edited(servo,
              [](Request& r) {
                r.data = {3, 0, 0, 0};
              }),
       0x1F, 0xB004, "value = 3: must be 1 (ON) or 2 (OFF)"},
      {"servo instance 4", edited(servo, [](Request& r) { r.header.instance = 4; }), 0x1F, 0xA001,
       "instance = 4"},
      {"job line 10000",
       edited(job,
              [](Request& r) {
                r.data[32] = 0x10;
                r.data[33] = 0x27;
              }),
       0x1F, 0xB004, "line = 10000"},
      {"job attribute 1", edited(job, [](Request& r) { r.header.attribute = 1; }), 0x1F, 0xA002,
       "attribute = 1"},
      {"move with robot and station", move_word(move, 1, 1), 0x1F, 0xB008,
       "robot group = 1, station group = 1"},
      {"move with no group", move_word(move, 0, 0), 0x1F, 0xB008, "exactly one"},
      {"move speed class 3", move_word(move, 2, 3), 0x1F, 0xB009, "speed class = 3"},
      {"move speed 0", move_word(move, 3, 0), 0x1F, 0xB009, "speed = 0"},
      {"joint speed over 100 %", move_word(move_word(move, 2, 0), 3, 10001), 0x1F, 0xB009,
       "at most 10000"},
      {"move coordinate 20", move_word(move, 4, 20), 0x1F, 0xB00B, "coordinate = 20"},
      {"move tool 64", move_word(move, 15, 64), 0x1F, 0xB00D, "tool = 64"},
      {"move user frame 64", move_word(move, 16, 64), 0x1F, 0xB00E, "user frame = 64"},
      {"move instance 4", edited(move, [](Request& r) { r.header.instance = 4; }), 0x1F, 0xA001,
       "instance = 4"},
      {"move short", edited(move, [](Request& r) { r.data.resize(100); }), 0x1F, 0xB003,
       "data part = 100 bytes: must be 104"},
      {"pulse move tool 64", move_word(pulse, 12, 64), 0x1F, 0xB00D, "tool = 64"},
      {"P write type 5", edited(p_write, [](Request& r) { r.data[0] = 5; }), 0x1F, 0xB00C,
       "data type = 5"},
      {"P write 44 bytes", edited(p_write, [](Request& r) { r.data.resize(44); }), 0x1F, 0xB003,
       "must be 52"},
      {"plural odd B count",
       edited(plural_b,
              [](Request& r) {
                r.data[0] = 1;
                r.data.resize(5);
              }),
       0x1F, 0xB003, "count = 1: must be even"},
      {"plural count 0",
       edited(plural_b,
              [](Request& r) {
                r.data = {0, 0, 0, 0};
              }),
       0x1F, 0xB003, "count = 0"},
      {"plural data short", edited(plural_b, [](Request& r) { r.data.resize(5); }), 0x1F, 0xB003,
       "must be 6"},
      {"plural I/O outside network inputs",
       edited(plural_io, [](Request& r) { r.header.instance = 2956; }), 0x1F, 0xA001,
       "only 2701-2956 are writable"},
      {"plural attribute 1", edited(plural_b, [](Request& r) { r.header.attribute = 1; }), 0x1F,
       0xA002, "attribute = 1"},
  };
  for (const RuleCase& c : cases) {
    SCOPED_TRACE(c.name);
    const auto refusal = check_request(c.request);
    ASSERT_TRUE(refusal.has_value());
    EXPECT_EQ(refusal->status, c.status);
    EXPECT_EQ(refusal->added_status, c.added_status);
    EXPECT_NE(refusal->message.find(c.text), std::string::npos) << refusal->message;
    const Reply reply = refusal_reply(c.request.header, *refusal);
    EXPECT_EQ(reply.header.added_status_size, c.status == status::error ? 1 : 0);
    EXPECT_TRUE(reply.data.empty());
  }
}

TEST(Malformed, ToRequestRefusesWhatAControllerWould) {
  EXPECT_FALSE(to_request(AlarmRead{0}).ok());
  EXPECT_FALSE(to_request(AlarmHistoryRead{AlarmHistoryKind::minor, 101}).ok());
  EXPECT_FALSE(to_request(PositionRead{ControlGroup::base, 1, PositionKind::cartesian}).ok());
  EXPECT_FALSE(to_request(PositionRead{ControlGroup::robot, 9, PositionKind::pulse}).ok());
  EXPECT_FALSE(to_request(JobSelect{std::nullopt, std::string(33, 'J'), 0}).ok());
  EXPECT_FALSE(to_request(JobSelect{std::nullopt, "", 0}).ok());
  EXPECT_FALSE(to_request(JobSelect{std::uint8_t{6}, "JOB", 0}).ok());
  EXPECT_FALSE(to_request(JobSelect{std::nullopt, std::string("A\0B", 3), 0}).ok());
  EXPECT_FALSE(to_request(PluralRead{PluralKind::p, 0, 10}).ok());
  EXPECT_FALSE(to_request(PluralRead{PluralKind::io, 2701, 3}).ok());
  EXPECT_FALSE(
      to_request(PluralWrite{PluralKind::d, 0, std::vector<std::uint8_t>{1, 2}}).ok());  // type
  EXPECT_FALSE(
      to_request(PluralWrite{PluralKind::s, 0, std::vector<std::string>{std::string(17, 's')}})
          .ok());
  CartesianMove move;
  move.speed.value = 0;
  const auto refused = to_request(move);
  ASSERT_FALSE(refused.ok());
  EXPECT_TRUE(mentions(refused.error(), "0xB009")) << refused.error().message;
}

TEST(Malformed, ParseRequestOfAnotherMessageIsRefused) {
  const Request status = request_of(StatusRead{}, 1);
  const auto wrong = parse_request<PositionRead>(status);
  ASSERT_FALSE(wrong.ok());
  EXPECT_TRUE(mentions(wrong.error(), "expected position read (0x75)")) << wrong.error().message;
  EXPECT_FALSE(parse_request<VariableWrite>(request_of(VariableRead{}, 1)).ok());
  EXPECT_FALSE(parse_request<PluralRead>(
                   request_of(PluralWrite{PluralKind::d, 0, std::vector<std::int32_t>{1}}, 1))
                   .ok());
}

// ---- malformed replies ----

Reply reply_with(std::vector<std::uint8_t> data) {
  Reply reply;
  reply.header.service = 0x81;
  reply.data = std::move(data);
  return reply;
}

TEST(Malformed, TruncatedOrOversizedReplyDataIsRefusedNamingTheSize) {
  const auto status = parse_reply(StatusRead{}, reply_with(std::vector<std::uint8_t>(4)));
  ASSERT_FALSE(status.ok());
  EXPECT_TRUE(mentions(status.error(), "data part = 4 bytes: must be 8")) << status.error().message;
  EXPECT_FALSE(parse_reply(AlarmRead{}, reply_with(std::vector<std::uint8_t>(59))).ok());
  for (std::size_t size : {0u, 40u, 43u, 46u, 56u}) {
    const auto p = parse_reply(PositionRead{}, reply_with(std::vector<std::uint8_t>(size)));
    ASSERT_FALSE(p.ok()) << size;
    EXPECT_TRUE(mentions(p.error(), "must be 44, 48 or 52")) << p.error().message;
  }
  EXPECT_FALSE(parse_reply(PositionVariableRead{}, reply_with(Datagram(44, 0))).ok());
  EXPECT_FALSE(parse_reply(VariableRead{VariableType::i, 0}, reply_with({1})).ok());
  EXPECT_FALSE(parse_reply(VariableRead{VariableType::b, 0}, reply_with({1, 0, 0, 0})).ok());
  EXPECT_FALSE(parse_reply(JobStart{}, reply_with({0})).ok());
  EXPECT_FALSE(parse_reply(PluralRead{PluralKind::d, 0, 2}, reply_with(Datagram(8, 0))).ok());
  Datagram count_3 = {3, 0, 0, 0};
  count_3.resize(12);
  const auto wrong_count = parse_reply(PluralRead{PluralKind::d, 0, 2}, reply_with(count_3));
  ASSERT_FALSE(wrong_count.ok());
  EXPECT_TRUE(mentions(wrong_count.error(), "count = 3")) << wrong_count.error().message;
  EXPECT_FALSE(
      parse_reply(PluralWrite{PluralKind::d, 0, std::vector<std::int32_t>{1}}, reply_with({1, 0}))
          .ok());
}

TEST(Malformed, PositionReplyOfTheWrongKindIsRefused) {
  Datagram block(44, 0);  // data type 0: pulse
  EXPECT_FALSE(parse_reply(PositionRead{}, reply_with(block)).ok());
  block[0] = 17;  // robot frame: 0x75 Cartesian answers the base frame only
  EXPECT_FALSE(parse_reply(PositionRead{}, reply_with(block)).ok());
  block[0] = 16;
  EXPECT_TRUE(parse_reply(PositionRead{}, reply_with(block)).ok());
  EXPECT_FALSE(
      parse_reply(PositionRead{ControlGroup::robot, 1, PositionKind::pulse}, reply_with(block))
          .ok());
  EXPECT_FALSE(parse_reply(PositionVariableRead{}, reply_with(Datagram(52, 20))).ok());
}

TEST(Malformed, RepliesToAnotherRequestAreNotMatched) {
  const RequestHeader request = request_of(StatusRead{}, 9).header;
  Reply reply = reply_to(request);
  EXPECT_TRUE(check_reply_matches(request, reply.header).ok());
  reply.header.request_id = 8;
  const Status stale = check_reply_matches(request, reply.header);
  ASSERT_FALSE(stale.ok());
  EXPECT_TRUE(mentions(stale.error(), "request ID = 8")) << stale.error().message;
  reply = reply_to(request);
  reply.header.service = 0x01;
  EXPECT_FALSE(check_reply_matches(request, reply.header).ok());
}

// ---- random and mutated input ----

// Every request parser on `request`: how many accept it (a valid request is exactly one message).
int parsers_accepting(const Request& r) {
  return parse_request<StatusRead>(r).ok() + parse_request<AlarmRead>(r).ok() +
         parse_request<AlarmHistoryRead>(r).ok() + parse_request<PositionRead>(r).ok() +
         parse_request<VariableRead>(r).ok() + parse_request<VariableWrite>(r).ok() +
         parse_request<PositionVariableRead>(r).ok() +
         parse_request<PositionVariableWrite>(r).ok() + parse_request<AlarmReset>(r).ok() +
         parse_request<SwitchCommand>(r).ok() + parse_request<JobStart>(r).ok() +
         parse_request<JobSelect>(r).ok() + parse_request<CartesianMove>(r).ok() +
         parse_request<PulseMove>(r).ok() + parse_request<PluralRead>(r).ok() +
         parse_request<PluralWrite>(r).ok();
}

// Every reply parser on `reply`; only their not crashing matters.
void parse_as_every_reply(const Reply& reply) {
  (void)parse_reply(StatusRead{}, reply);
  (void)parse_reply(AlarmRead{}, reply);
  (void)parse_reply(AlarmHistoryRead{}, reply);
  (void)parse_reply(PositionRead{}, reply);
  (void)parse_reply(PositionRead{ControlGroup::robot, 1, PositionKind::pulse}, reply);
  for (auto type : {VariableType::b, VariableType::i, VariableType::d, VariableType::r})
    (void)parse_reply(VariableRead{type, 0}, reply);
  (void)parse_reply(PositionVariableRead{}, reply);
  (void)parse_reply(JobStart{}, reply);
  for (std::uint16_t k = 0x300; k <= 0x307; ++k) {
    const auto kind = static_cast<PluralKind>(k);
    for (std::uint32_t count : {1u, 2u, 9u, max_plural_count(kind)})
      (void)parse_reply(PluralRead{kind, 0, count}, reply);
  }
  (void)parse_reply(PluralWrite{PluralKind::r, 0, std::vector<float>{1, 2}}, reply);
}

void exercise(const Datagram& d) {
  if (auto request = decode_request(d); request.ok()) {
    const bool valid = !check_request(*request).has_value();
    EXPECT_EQ(parsers_accepting(*request), valid ? 1 : 0);
  }
  if (auto reply = decode_reply(d); reply.ok()) parse_as_every_reply(*reply);
}

TEST(Malformed, RandomBuffersAreRefusedWithoutCrashing) {
  std::mt19937 rng(20240531);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> length(0, 600);
  int decoded = 0;
  for (int n = 0; n < 4000; ++n) {
    Datagram d(length(rng));
    for (auto& b : d) b = static_cast<std::uint8_t>(byte(rng));
    decoded += decode_request(d).ok() + decode_reply(d).ok();
    exercise(d);
  }
  EXPECT_EQ(decoded, 0);  // random bytes never spell "YERC" with matching sizes
}

// A valid header (request or reply) with a random command part and data part: the typed parsers see
// garbage of every size.
TEST(Malformed, RandomCommandsAndDataBehindAValidHeaderNeverCrash) {
  const std::vector<std::uint16_t> commands = {
      0x70, 0x71, 0x72,  0x75,  0x7A,  0x7B,  0x7C,  0x7D,  0x7F,  0x82,  0x83, 0x86,  0x87,
      0x8A, 0x8B, 0x300, 0x301, 0x302, 0x303, 0x304, 0x305, 0x306, 0x307, 0x73, 0xFFFF};
  const std::vector<std::uint8_t> services = {0x01, 0x02, 0x0E, 0x10, 0x33, 0x34, 0x81, 0x00};
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> data_size(0, kMaxDataSize);
  for (int n = 0; n < 4000; ++n) {
    const bool reply = n % 4 == 3;
    Datagram d = hex(kYerc + "00 00 03 01 00 00 00 00 00 00" + kNines);
    d.resize(kHeaderSize + data_size(rng) / (n % 2 ? 1 : 8));  // many short data parts
    for (std::size_t i = 24; i < d.size(); ++i) d[i] = static_cast<std::uint8_t>(byte(rng));
    d[6] = static_cast<std::uint8_t>(d.size() - kHeaderSize);
    d[7] = static_cast<std::uint8_t>((d.size() - kHeaderSize) >> 8);
    if (reply) {
      d[10] = 1;                                         // ACK
      d[15] = 0x80;                                      // block 0x80000000
      d[26] = static_cast<std::uint8_t>(byte(rng) % 3);  // added-status size
    } else {
      const std::uint16_t c = commands[static_cast<std::size_t>(byte(rng)) % commands.size()];
      d[24] = static_cast<std::uint8_t>(c);
      d[25] = static_cast<std::uint8_t>(c >> 8);
      d[29] = services[static_cast<std::size_t>(byte(rng)) % services.size()];
      if (n % 3 == 0) {  // small instance and attribute: more requests get past the instance rule
        d[27] = 0;
        d[28] = static_cast<std::uint8_t>(byte(rng) % 3);
      }
    }
    ASSERT_TRUE(reply ? decode_reply(d).ok() : decode_request(d).ok());
    exercise(d);
  }
}

// Valid datagrams with a random byte changed, truncated or extended: the decoders must refuse or
// accept them consistently and never read outside the input (run under ASan to see it).
TEST(Malformed, MutatedValidDatagramsNeverCrash) {
  std::vector<Datagram> seeds = {
      hex(kValidStatusRequest),
      hex(kPositionReply44),
      request_bytes(request_of(CartesianMove{}, 1)),
      request_bytes(request_of(PulseMove{}, 1)),
      request_bytes(request_of(PositionVariableWrite{3, CartesianPosition{}}, 1)),
      request_bytes(request_of(JobSelect{std::nullopt, "J", 1}, 1)),
      request_bytes(
          request_of(PluralWrite{PluralKind::p, 0, std::vector<Position>(2, PulsePosition{})}, 1)),
      request_bytes(
          request_of(PluralWrite{PluralKind::s, 0, std::vector<std::string>{"a", "b"}}, 1)),
      request_bytes(request_of(VariableWrite{1, std::int32_t{5}}, 1))};
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  int accepted = 0;
  for (int n = 0; n < 6000; ++n) {
    Datagram d = seeds[static_cast<std::size_t>(n) % seeds.size()];
    switch (n % 3) {
      case 0:  // change a byte of the command part or data
        d[std::uniform_int_distribution<std::size_t>(24, d.size() - 1)(rng)] =
            static_cast<std::uint8_t>(byte(rng));
        break;
      case 1:  // truncate, keeping the header's data size consistent
        d.resize(std::uniform_int_distribution<std::size_t>(32, d.size())(rng));
        d[6] = static_cast<std::uint8_t>(d.size() - 32);
        d[7] = 0;
        break;
      case 2:  // change any byte
        d[std::uniform_int_distribution<std::size_t>(0, d.size() - 1)(rng)] =
            static_cast<std::uint8_t>(byte(rng));
        break;
    }
    if (auto r = decode_request(d); r.ok() && !check_request(*r)) ++accepted;
    exercise(d);
  }
  EXPECT_GT(accepted, 0);  // the loop reaches the typed parsers, not only the header checks
}

}  // namespace
}  // namespace seamtrack::yaskawa
