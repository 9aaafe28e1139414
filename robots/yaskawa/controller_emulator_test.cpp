// The controller emulator (docs/yaskawa.md, "Emulator rules") through the real HsesClient and
// through raw datagrams, on a free port of 127.0.0.1 with no reply delay unless a test is about
// the delay.
#include "controller_emulator.hpp"

#include <chrono>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "hses_client.hpp"

namespace seamtrack::yaskawa {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

EmulatorOptions fast_options() {
  EmulatorOptions o;
  o.port = 0;
  o.reply_delay_min_ms = o.reply_delay_max_ms = 0;
  return o;
}

// An emulator on a free port, its arm (home: X 0, Y 0, Z 400, Rx 180, 1000 mm/s², exact
// reports) and a client.
struct Cell {
  std::unique_ptr<StandaloneArm> arm;
  std::unique_ptr<StandaloneStation> station;  // with_station only
  std::unique_ptr<ControllerEmulator> emulator;
  std::unique_ptr<HsesClient> client;
};

Cell open_cell(const EmulatorOptions& options = fast_options(),
               std::chrono::milliseconds timeout = 300ms, bool with_station = false) {
  Cell cell;
  cell.arm = StandaloneArm::create(StandaloneArm::default_options(), system_clock()).value();
  if (with_station) cell.station = StandaloneStation::create({}, system_clock()).value();
  auto emulator = ControllerEmulator::start(options, *cell.arm, {}, cell.station.get());
  EXPECT_TRUE(emulator.ok()) << emulator.error().what();
  cell.emulator = std::move(emulator).value();
  ClientOptions client;
  client.controller = cell.emulator->endpoint();
  client.timeout = timeout;
  client.busy_pause = 1ms;
  cell.client = HsesClient::open(client).value();
  return cell;
}

RobotStatus read_status(HsesClient& client) {
  auto status = client.read(StatusRead{});
  EXPECT_TRUE(status.ok()) << status.error().what();
  return status.ok() ? status->value : RobotStatus{};
}

YaskawaPose read_pose(HsesClient& client) {
  auto position = client.read(PositionRead{});
  EXPECT_TRUE(position.ok()) << position.error().what();
  if (!position.ok()) return {};
  return std::get<CartesianPosition>(position->value).pose;
}

// The added status of a refusal: the controller's code quoted in the client's error.
void expect_refused(const Status& s, std::uint16_t added_status) {
  ASSERT_FALSE(s.ok()) << "expected a refusal with 0x" << std::hex << added_status;
  EXPECT_NE(s.error().message.find(fmt::format("added status 0x{:04X}", added_status)),
            std::string::npos)
      << s.error().message;
}
template <class T>
void expect_refused(const Result<T>& r, std::uint16_t added_status) {
  expect_refused(r.ok() ? Status() : Status(r.error()), added_status);
}

CartesianMove move_to(const YaskawaPose& target, double speed_mm_s = 100) {
  CartesianMove m;
  m.type = CartesianMoveType::linear_absolute;
  m.speed = {SpeedClass::linear, speed_mm_s};
  m.target = target;
  return m;
}

const YaskawaPose kHome{0, 0, 400, 180, 0, 0};

// Polls the running bit until it clears; the time that took.
Clock::duration wait_until_still(HsesClient& client, Clock::duration limit = 3s) {
  const Clock::time_point start = Clock::now();
  while (Clock::now() - start < limit) {
    if (!read_status(client).running) break;
    std::this_thread::sleep_for(2ms);
  }
  return Clock::now() - start;
}

// Raw datagrams: one socket, one datagram in, at most one out.
class RawPeer {
 public:
  explicit RawPeer(Endpoint controller)
      : controller_(controller), socket_(UdpSocket::bind({0x7F000001, 0}).value()) {}
  void send(std::span<const std::uint8_t> bytes) {
    ASSERT_TRUE(socket_.send_to(controller_, bytes).ok());
  }
  // The next datagram within `wait`, as bytes.
  std::optional<Datagram> receive(std::chrono::milliseconds wait = 500ms) {
    std::array<std::uint8_t, 2048> buffer{};
    auto got = socket_.receive(buffer, Clock::now() + wait);
    if (!got.ok() || !*got) return std::nullopt;
    return Datagram(buffer.begin(), buffer.begin() + static_cast<long>((*got)->size));
  }
  std::optional<Reply> exchange(std::span<const std::uint8_t> bytes,
                                std::chrono::milliseconds wait = 500ms) {
    send(bytes);
    auto got = receive(wait);
    if (!got) return std::nullopt;
    auto reply = decode_reply(*got);
    EXPECT_TRUE(reply.ok()) << reply.error().what();
    if (!reply.ok()) return std::nullopt;
    return std::move(reply).value();
  }

 private:
  Endpoint controller_;
  UdpSocket socket_;
};

Datagram status_request(std::uint8_t request_id = 7) {
  Request r = to_request(StatusRead{}).value();
  r.header.request_id = request_id;
  return encode(r).value();
}

// ---- options ----

TEST(EmulatorOptions, DefaultsAreValid) {
  EXPECT_TRUE(EmulatorOptions{}.validate().ok());
  EXPECT_EQ(EmulatorOptions{}.port, 10040);
  EXPECT_EQ(EmulatorOptions{}.reply_delay_min_ms, 15);
  EXPECT_EQ(EmulatorOptions{}.reply_delay_max_ms, 20);
}

TEST(EmulatorOptions, ValidateNamesEveryBrokenField) {
  EmulatorOptions o;
  o.bind_address = "localhost:1";
  o.reply_delay_min_ms = 30;  // above the max
  o.packet_loss = 1.5;
  o.busy_fraction = -0.1;
  o.position_reply_size = 48;
  o.jobs = {{"A", 1}, {"A", -1}, {"", 0}};
  const Status s = o.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().source, "EmulatorOptions");
  for (const char* expected :
       {"bind_address = \"localhost:1\": must be an IPv4 address",
        "reply_delay_max_ms = 20: must be in [reply_delay_min_ms (30), 10000]",
        "packet_loss = 1.5: must be in [0, 1]", "busy_fraction = -0.1: must be in [0, 1]",
        "position_reply_size = 48: must be 44 (6 axes) or 52 (8 axes)",
        "jobs[1].name = \"A\": must differ from jobs[0]'s", "jobs[1].duration_s = -1: must be >= 0",
        "jobs[2].name = \"\": must be 1-32 bytes"})
    EXPECT_NE(s.error().message.find(expected), std::string::npos) << s.error().message;
  auto arm = StandaloneArm::create(StandaloneArm::default_options(), system_clock()).value();
  EXPECT_FALSE(ControllerEmulator::start(o, *arm).ok());
}

// ---- lifecycle ----

TEST(ControllerEmulator, BindsAFreePortOfTheLoopbackAndStops) {
  Cell cell = open_cell(fast_options(), 30ms);
  EXPECT_EQ(cell.emulator->endpoint().address, 0x7F000001u);
  EXPECT_NE(cell.emulator->endpoint().port, 0);
  EXPECT_TRUE(cell.client->read(StatusRead{}).ok());
  cell.emulator->stop();
  cell.emulator->stop();  // idempotent
  EXPECT_EQ(cell.client->read(StatusRead{}).error().code, ErrorCode::timeout);
}

TEST(ControllerEmulator, ASecondEmulatorOnTheSamePortIsRefusedWithAHint) {
  Cell cell = open_cell();
  EmulatorOptions o = fast_options();
  o.port = cell.emulator->endpoint().port;
  auto second = ControllerEmulator::start(o, *cell.arm);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.error().message.find("port 0 picks a free one"), std::string::npos);
}

// ---- status ----

TEST(ControllerEmulator, StatusReflectsTheState) {
  Cell cell = open_cell();
  RobotStatus s = read_status(*cell.client);
  EXPECT_TRUE(s.play && s.remote && s.servo_on && s.one_cycle);
  EXPECT_FALSE(s.teach || s.running || s.held() || s.alarm || s.error);

  EmulatorOptions o = fast_options();
  o.mode = OperatingMode::teach;
  o.remote = false;
  o.servo_on = false;
  Cell other = open_cell(o);
  s = read_status(*other.client);
  EXPECT_TRUE(s.teach);
  EXPECT_FALSE(s.play || s.remote || s.servo_on);
  other.emulator->set_mode(OperatingMode::play);
  other.emulator->set_remote(true);
  s = read_status(*other.client);
  EXPECT_TRUE(s.play && s.remote);
  EXPECT_EQ(other.emulator->status(), s);
}

// ---- position and moves ----

TEST(ControllerEmulator, PositionReadFollowsAMoveAtTheCommandedSpeed) {
  Cell cell = open_cell();
  const YaskawaPose start = read_pose(*cell.client);
  EXPECT_NEAR(start.x_mm, 0, 1e-9);
  EXPECT_NEAR(start.z_mm, 400, 1e-9);
  EXPECT_NEAR(std::abs(start.rx_deg), 180, 1e-9);

  const YaskawaPose target{20.123, -5.5, 390, 180, 0, 0};
  const Clock::time_point sent = Clock::now();
  ASSERT_TRUE(cell.client->command(move_to(target, 100)).ok());
  EXPECT_TRUE(read_status(*cell.client).running);
  const YaskawaPose during = read_pose(*cell.client);
  EXPECT_LT(during.x_mm, target.x_mm);
  wait_until_still(*cell.client);
  const double seconds = std::chrono::duration<double>(Clock::now() - sent).count();
  // 22.96 mm at 100 mm/s with ramps of 0.1 s at 1000 mm/s²: 0.2296 + 0.1 s.
  const double distance = std::sqrt(20.123 * 20.123 + 5.5 * 5.5 + 10 * 10);
  const double expected = distance / 100 + 100.0 / 1000;
  EXPECT_GT(seconds, expected - 0.005);
  EXPECT_LT(seconds, expected + 0.15);
  const YaskawaPose end = read_pose(*cell.client);
  EXPECT_NEAR(end.x_mm, target.x_mm, 1e-3);
  EXPECT_NEAR(end.y_mm, target.y_mm, 1e-3);
  EXPECT_NEAR(end.z_mm, target.z_mm, 1e-3);
  EXPECT_NEAR(std::abs(end.rx_deg), 180, 1e-4);
  EXPECT_FALSE(read_status(*cell.client).running);
}

TEST(ControllerEmulator, PositionReplySizeIsConfigurable) {
  for (const std::size_t size : {44u, 52u}) {
    EmulatorOptions o = fast_options();
    o.position_reply_size = size;
    Cell cell = open_cell(o);
    auto reply = cell.client->round_trip(to_request(PositionRead{}).value(), 2, false);
    ASSERT_TRUE(reply.ok());
    EXPECT_EQ(reply->value.data.size(), size);
    EXPECT_TRUE(cell.client->read(PositionRead{}).ok());
  }
}

TEST(ControllerEmulator, PulsePositionIsZerosAndOtherGroupsDoNotExist) {
  Cell cell = open_cell();
  auto pulses = cell.client->read(PositionRead{ControlGroup::robot, 1, PositionKind::pulse});
  ASSERT_TRUE(pulses.ok()) << pulses.error().what();
  EXPECT_EQ(std::get<PulsePosition>(pulses->value), PulsePosition{});
  expect_refused(cell.client->read(PositionRead{ControlGroup::robot, 2}),
                 added_status::instance_error);
  expect_refused(cell.client->read(PositionRead{ControlGroup::station, 1, PositionKind::pulse}),
                 added_status::instance_error);
}

TEST(ControllerEmulator, IncrementalAndJointMoves) {
  Cell cell = open_cell();
  CartesianMove up = move_to({0, 0, 5, 0, 0, 0}, 200);
  up.type = CartesianMoveType::linear_incremental;
  ASSERT_TRUE(cell.client->command(up).ok());
  wait_until_still(*cell.client);
  EXPECT_NEAR(read_pose(*cell.client).z_mm, 405, 1e-3);
  // In the tool frame: the flange points down (Rx 180), so tool +Z is base -Z.
  up.frame = MoveFrame::tool;
  ASSERT_TRUE(cell.client->command(up).ok());
  wait_until_still(*cell.client);
  EXPECT_NEAR(read_pose(*cell.client).z_mm, 400, 1e-3);

  CartesianMove joint = move_to({10, 0, 400, 180, 0, 0});
  joint.type = CartesianMoveType::joint_absolute;
  joint.speed = {SpeedClass::joint, 50};  // 50 % of 250 mm/s
  ASSERT_TRUE(cell.client->command(joint).ok());
  wait_until_still(*cell.client);
  EXPECT_NEAR(read_pose(*cell.client).x_mm, 10, 1e-3);

  CartesianMove bad = move_to(kHome);
  bad.speed = {SpeedClass::joint, 50};  // % on a linear move
  expect_refused(cell.client->command(bad), added_status::speed_error);
  bad = move_to(kHome);
  bad.frame = MoveFrame::user;
  expect_refused(cell.client->command(bad), added_status::user_coordinate_not_taught);
  bad = move_to(kHome);
  bad.tool = 1;
  expect_refused(cell.client->command(bad), added_status::tool_number_error);
  bad = move_to(kHome);
  bad.robot_group = 2;
  expect_refused(cell.client->command(bad), added_status::incorrect_control_group);
  expect_refused(cell.client->command(move_to(kHome, 1000)), added_status::speed_error);  // > 250
}

TEST(ControllerEmulator, AMoveWhileMovingIsRefusedAsOperating) {
  Cell cell = open_cell();
  ASSERT_TRUE(cell.client->command(move_to({50, 0, 400, 180, 0, 0}, 100)).ok());
  expect_refused(cell.client->command(move_to(kHome)), added_status::manipulator_operating);
  cell.arm->stop();
}

TEST(ControllerEmulator, PulseMovesAreNotModelled) {
  Cell cell = open_cell();
  const Status s = cell.client->command(PulseMove{});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("status 0x08"), std::string::npos) << s.error().message;
  EXPECT_EQ(cell.emulator->counters().refused_with(status::command_not_defined), 1u);
}

// S1 at 1000 pulses/deg, 100 % = 90 deg/s.
PulseMove station_move(double deg, double percent) {
  PulseMove m;
  m.robot_group = 0;
  m.station_group = 1;
  m.speed = {SpeedClass::joint, percent};
  m.station_axes[0] = static_cast<std::int32_t>(std::lround(deg * 1000));
  return m;
}

std::int32_t station_pulses(HsesClient& client) {
  auto position = client.read(PositionRead{ControlGroup::station, 1, PositionKind::pulse});
  EXPECT_TRUE(position.ok()) << position.error().what();
  return position.ok() ? std::get<PulsePosition>(position->value).axes[0] : -1;
}

TEST(ControllerEmulator, AStationTurnsOnPulseMovesAndReportsItsPulses) {
  Cell cell = open_cell(fast_options(), 300ms, true);
  EXPECT_EQ(station_pulses(*cell.client), 0);
  // Moves of 2 s, so that a loaded machine still reads them mid-way.
  ASSERT_TRUE(cell.client->command(station_move(90, 50)).ok());  // 90 deg at 45 deg/s
  EXPECT_TRUE(read_status(*cell.client).running);
  std::this_thread::sleep_for(500ms);
  const std::int32_t halfway = station_pulses(*cell.client);
  EXPECT_GT(halfway, 5000);
  EXPECT_LT(halfway, 85000);
  // One move at a time, of the arm or the station.
  expect_refused(cell.client->command(move_to({50, 0, 400, 180, 0, 0})),
                 added_status::manipulator_operating);
  wait_until_still(*cell.client, 5s);
  EXPECT_EQ(station_pulses(*cell.client), 90000);
  EXPECT_FALSE(read_status(*cell.client).running);
  // Back past zero, and a hold stops it where it is.
  ASSERT_TRUE(cell.client->command(station_move(-90, 100)).ok());  // 180 deg at 90 deg/s
  std::this_thread::sleep_for(200ms);
  ASSERT_TRUE(cell.client->command(SwitchCommand{Switch::hold, true}).ok());
  const std::int32_t held = station_pulses(*cell.client);
  EXPECT_LT(held, 90000);
  EXPECT_GT(held, -90000);
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(station_pulses(*cell.client), held);
}

TEST(ControllerEmulator, StationMovesAreCheckedAndNeedAStation) {
  Cell cell = open_cell(fast_options(), 300ms, true);
  PulseMove both = station_move(10, 10);
  both.robot_group = 1;  // robot and station in one move: the codec refuses to send it
  const Status s = cell.client->command(both);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("exactly one must be set"), std::string::npos)
      << s.error().message;
  PulseMove s2 = station_move(10, 10);
  s2.station_group = 2;
  expect_refused(cell.client->command(s2), added_status::incorrect_control_group);
  PulseMove linear = station_move(10, 10);
  linear.speed = {SpeedClass::linear, 10};
  expect_refused(cell.client->command(linear), added_status::speed_error);
  PulseMove second_axis = station_move(10, 10);
  second_axis.station_axes[1] = 5;
  expect_refused(cell.client->command(second_axis), added_status::instance_error);
  expect_refused(cell.client->read(PositionRead{ControlGroup::station, 2, PositionKind::pulse}),
                 added_status::instance_error);
  EXPECT_EQ(station_pulses(*cell.client), 0);

  Cell without = open_cell();
  expect_refused(without.client->command(station_move(10, 10)),
                 added_status::incorrect_control_group);
}

TEST(ControllerEmulator, HoldStopsAMove) {
  Cell cell = open_cell();
  ASSERT_TRUE(cell.client->command(move_to({100, 0, 400, 180, 0, 0}, 100)).ok());
  std::this_thread::sleep_for(150ms);
  ASSERT_TRUE(cell.client->command(SwitchCommand{Switch::hold, true}).ok());
  const RobotStatus held = read_status(*cell.client);
  EXPECT_TRUE(held.hold_command);
  EXPECT_FALSE(held.running);
  const double stopped_at = read_pose(*cell.client).x_mm;
  EXPECT_GT(stopped_at, 1);
  EXPECT_LT(stopped_at, 50);
  std::this_thread::sleep_for(50ms);
  EXPECT_NEAR(read_pose(*cell.client).x_mm, stopped_at, 1e-9);
  expect_refused(cell.client->command(move_to(kHome)), added_status::hold_by_command);
  ASSERT_TRUE(cell.client->command(SwitchCommand{Switch::hold, false}).ok());
  EXPECT_FALSE(read_status(*cell.client).hold_command);
  EXPECT_TRUE(cell.client->command(move_to(kHome, 250)).ok());
}

TEST(ControllerEmulator, ServoOffDuringAMoveStopsItWithAnError) {
  Cell cell = open_cell();
  ASSERT_TRUE(cell.client->command(move_to({100, 0, 400, 180, 0, 0}, 100)).ok());
  ASSERT_TRUE(cell.client->command(SwitchCommand{Switch::servo, false}).ok());
  RobotStatus s = read_status(*cell.client);
  EXPECT_FALSE(s.running || s.servo_on);
  EXPECT_TRUE(s.error);
  ASSERT_TRUE(cell.client->command(SwitchCommand{Switch::servo, true}).ok());
  expect_refused(cell.client->command(move_to(kHome)), added_status::alarm_occurring);
  ASSERT_TRUE(cell.client->command(AlarmReset{AlarmResetAction::cancel_error}).ok());
  EXPECT_FALSE(read_status(*cell.client).error);
  EXPECT_TRUE(cell.client->command(move_to(kHome, 250)).ok());
}

// ---- alarms ----

TEST(ControllerEmulator, AnInjectedAlarmShowsUntilReset) {
  Cell cell = open_cell();
  EXPECT_FALSE(cell.client->read(AlarmRead{1})->value.present());
  ASSERT_TRUE(cell.client->command(move_to({100, 0, 400, 180, 0, 0}, 100)).ok());
  ASSERT_TRUE(cell.emulator->inject_alarm(4107, "OUT OF RANGE (ABSO DATA)", 2).ok());
  RobotStatus s = read_status(*cell.client);
  EXPECT_TRUE(s.alarm);
  EXPECT_FALSE(s.running || s.servo_on);  // an alarm stops the arm and cuts the servo power
  const Alarm alarm = cell.client->read(AlarmRead{1})->value;
  EXPECT_EQ(alarm.code, 4107u);
  EXPECT_EQ(alarm.data, 2u);
  EXPECT_EQ(alarm.name, "OUT OF RANGE (ABSO DATA)");
  EXPECT_EQ(alarm.time.size(), 16u);  // "2024/05/17 14:03"
  EXPECT_FALSE(cell.client->read(AlarmRead{2})->value.present());
  expect_refused(cell.client->command(SwitchCommand{Switch::servo, true}),
                 added_status::servo_cannot_turn_on);

  ASSERT_TRUE(cell.client->command(AlarmReset{}).ok());
  s = read_status(*cell.client);
  EXPECT_FALSE(s.alarm);
  EXPECT_FALSE(cell.client->read(AlarmRead{1})->value.present());
  EXPECT_EQ(cell.client->read(AlarmHistoryRead{})->value.code, 4107u);
  EXPECT_TRUE(cell.client->command(SwitchCommand{Switch::servo, true}).ok());

  EXPECT_FALSE(cell.emulator->inject_alarm(0, "none").ok());
  EXPECT_FALSE(cell.emulator->inject_alarm(1, std::string(33, 'x')).ok());
}

// ---- variables ----

TEST(ControllerEmulator, PositionVariablesAreWrittenAndReadBack) {
  Cell cell = open_cell();
  CartesianPosition p;
  p.frame = CartesianFrame::base;
  p.pose = {485.123, -12.5, 310.001, 179.9999, -0.5, 45.25};
  p.form = form::no_flip;
  ASSERT_TRUE(cell.client->command(PositionVariableWrite{5, p}).ok());
  auto back = cell.client->read(PositionVariableRead{5});
  ASSERT_TRUE(back.ok()) << back.error().what();
  const auto& q = std::get<CartesianPosition>(back->value);
  EXPECT_EQ(q.pose.x_mm, 485.123);
  EXPECT_EQ(q.pose.y_mm, -12.5);
  EXPECT_EQ(q.pose.rx_deg, 179.9999);
  EXPECT_EQ(q.pose.rz_deg, 45.25);
  EXPECT_EQ(q.form, form::no_flip);

  const auto undefined = cell.client->read(PositionVariableRead{6});
  expect_refused(undefined, added_status::undefined_position_variable);
  EXPECT_EQ(undefined.error().code, ErrorCode::not_found);
  expect_refused(cell.client->read(PositionVariableRead{128}), added_status::instance_error);
  expect_refused(cell.client->command(PositionVariableWrite{128, p}), added_status::instance_error);
}

TEST(ControllerEmulator, BIDRVariablesRoundTrip) {
  Cell cell = open_cell();
  const VariableValue values[] = {std::uint8_t{200}, std::int16_t{-1234}, std::int32_t{-7654321},
                                  2.5f};
  for (const VariableValue& v : values) {
    const auto type = static_cast<VariableType>(v.index());
    ASSERT_TRUE(cell.client->command(VariableWrite{99, v}).ok());
    auto back = cell.client->read(VariableRead{type, 99});
    ASSERT_TRUE(back.ok()) << back.error().what();
    EXPECT_EQ(back->value, v);
    EXPECT_EQ(cell.client->read(VariableRead{type, 0})->value.index(), v.index());  // 0 at start
    expect_refused(cell.client->read(VariableRead{type, 100}), added_status::instance_error);
    expect_refused(cell.client->command(VariableWrite{100, v}), added_status::instance_error);
  }
}

TEST(ControllerEmulator, PluralVariablesRoundTrip) {
  Cell cell = open_cell();
  const std::vector<std::int32_t> d = {1, -2, 300000, -4};
  ASSERT_TRUE(cell.client->command(PluralWrite{PluralKind::d, 10, d}).ok());
  EXPECT_EQ(std::get<std::vector<std::int32_t>>(
                cell.client->read(PluralRead{PluralKind::d, 10, 4})->value),
            d);
  // Single and plural access share the variables.
  EXPECT_EQ(std::get<std::int32_t>(cell.client->read(VariableRead{VariableType::d, 12})->value),
            300000);
  const std::vector<std::uint8_t> b = {1, 2};
  ASSERT_TRUE(cell.client->command(PluralWrite{PluralKind::b, 98, b}).ok());
  EXPECT_EQ(std::get<std::vector<std::uint8_t>>(
                cell.client->read(PluralRead{PluralKind::b, 98, 2})->value),
            b);
  expect_refused(cell.client->read(PluralRead{PluralKind::d, 98, 4}), added_status::instance_error);

  CartesianPosition p;
  p.pose = {1, 2, 3, 4, 5, 6};
  ASSERT_TRUE(
      cell.client->command(PluralWrite{PluralKind::p, 126, std::vector<Position>{p, p}}).ok());
  EXPECT_EQ(
      std::get<std::vector<Position>>(cell.client->read(PluralRead{PluralKind::p, 126, 2})->value)
          .size(),
      2u);
  expect_refused(cell.client->read(PluralRead{PluralKind::p, 125, 2}),
                 added_status::undefined_position_variable);
  const std::vector<std::string> s = {"HELLO", "WORLD"};
  ASSERT_TRUE(cell.client->command(PluralWrite{PluralKind::s, 0, s}).ok());
  EXPECT_EQ(
      std::get<std::vector<std::string>>(cell.client->read(PluralRead{PluralKind::s, 0, 2})->value),
      s);
  // M registers and I/O are not modelled.
  const auto m = cell.client->read(PluralRead{PluralKind::m_register, 0, 1});
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("status 0x08"), std::string::npos) << m.error().message;
}

// ---- jobs ----

TEST(ControllerEmulator, JobSelectAndStart) {
  EmulatorOptions o = fast_options();
  o.jobs = {{"WELD1", 0.15}, {"HOME", 0}};
  Cell cell = open_cell(o);
  expect_refused(cell.client->command(JobStart{}), added_status::set_execution_job);
  expect_refused(cell.client->command(JobSelect{std::nullopt, "NOPE", 0}),
                 added_status::no_such_job);
  expect_refused(cell.client->command(JobSelect{std::uint8_t{1}, "WELD1", 0}),
                 added_status::instance_error);  // sub tasks are not modelled
  ASSERT_TRUE(cell.client->command(JobSelect{std::nullopt, "WELD1", 0}).ok());
  ASSERT_TRUE(cell.client->command(JobStart{}).ok());
  EXPECT_TRUE(read_status(*cell.client).running);
  EXPECT_TRUE(cell.client->command(JobStart{}).ok());  // already running: nothing changes
  expect_refused(cell.client->command(move_to(kHome)), added_status::manipulator_operating);
  expect_refused(cell.client->command(JobSelect{std::nullopt, "HOME", 0}),
                 added_status::manipulator_operating);
  const auto took = wait_until_still(*cell.client);
  EXPECT_GT(took, 100ms);
  EXPECT_LT(took, 400ms);
  EXPECT_TRUE(cell.client->command(JobSelect{std::uint8_t{0}, "HOME", 0}).ok());
}

// Job start and moves need remote, play, servo on, no hold and no alarm, checked in that order.
TEST(ControllerEmulator, JobStartAndMovesNeedRemotePlayServoNoHoldNoAlarm) {
  struct Case {
    const char* what;
    void (*set)(EmulatorOptions&);
    std::uint16_t code;
  };
  const Case cases[] = {
      {"servo off", [](EmulatorOptions& o) { o.servo_on = false; }, added_status::servo_off},
      {"teach", [](EmulatorOptions& o) { o.mode = OperatingMode::teach; },
       added_status::incorrect_mode},
      {"no remote", [](EmulatorOptions& o) { o.remote = false; }, added_status::remote_not_set},
      {"no remote, teach, servo off",
       [](EmulatorOptions& o) {
         o.remote = false;
         o.mode = OperatingMode::teach;
         o.servo_on = false;
       },
       added_status::remote_not_set},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    EmulatorOptions o = fast_options();
    c.set(o);
    Cell cell = open_cell(o);
    ASSERT_TRUE(cell.client->command(JobSelect{std::nullopt, "TEST", 0}).ok());
    const Status start = cell.client->command(JobStart{});
    expect_refused(start, c.code);
    EXPECT_EQ(start.error().code, ErrorCode::invalid_state);
    expect_refused(cell.client->command(move_to(kHome)), c.code);
    EXPECT_EQ(cell.emulator->counters().refused_with(c.code), 2u);
  }
  Cell cell = open_cell();
  ASSERT_TRUE(cell.client->command(JobSelect{std::nullopt, "TEST", 0}).ok());
  ASSERT_TRUE(cell.client->command(SwitchCommand{Switch::hold, true}).ok());
  expect_refused(cell.client->command(JobStart{}), added_status::hold_by_command);
  ASSERT_TRUE(cell.client->command(SwitchCommand{Switch::hold, false}).ok());
  // An error (the servo cut during a move) refuses with 2060 until it is cancelled.
  ASSERT_TRUE(cell.client->command(move_to({50, 0, 400, 180, 0, 0})).ok());
  ASSERT_TRUE(cell.client->command(SwitchCommand{Switch::servo, false}).ok());
  ASSERT_TRUE(cell.client->command(SwitchCommand{Switch::servo, true}).ok());
  expect_refused(cell.client->command(JobStart{}), added_status::alarm_occurring);
  // An alarm turns the servo off as well: the servo (2070) is checked before the alarm (2060).
  ASSERT_TRUE(cell.client->command(AlarmReset{AlarmResetAction::cancel_error}).ok());
  ASSERT_TRUE(cell.emulator->inject_alarm(2, "TEST ALARM").ok());
  expect_refused(cell.client->command(JobStart{}), added_status::servo_off);
  EXPECT_TRUE(cell.client->command(AlarmReset{}).ok());
  EXPECT_TRUE(cell.client->command(SwitchCommand{Switch::servo, true}).ok());
  EXPECT_TRUE(cell.client->command(JobStart{}).ok());
}

// ---- malformed datagrams ----

Datagram with(Datagram d, std::size_t at, std::initializer_list<std::uint8_t> bytes) {
  std::copy(bytes.begin(), bytes.end(), d.begin() + static_cast<long>(at));
  return d;
}

TEST(ControllerEmulator, MalformedDatagramsGetTheProtocolsErrorReplies) {
  Cell cell = open_cell();
  RawPeer peer(cell.emulator->endpoint());
  const Datagram good = status_request(42);
  struct Case {
    const char* what;
    Datagram datagram;
    std::uint8_t status;
    std::uint16_t added_status;
  };
  Datagram oversized = good;
  oversized.resize(600);
  oversized[6] = static_cast<std::uint8_t>((600 - 32) & 0xFF);
  oversized[7] = static_cast<std::uint8_t>((600 - 32) >> 8);
  Datagram extra = good;
  extra.push_back(0);  // one data byte the header does not declare
  const Case cases[] = {
      {"identifier", with(good, 0, {'Y', 'E', 'R', 'X'}), status::error, 0xE4A6},
      {"identifier before size", with(extra, 3, {'X'}), status::error, 0xE4A6},
      {"header size", with(good, 4, {0x21}), status::error, 0xE4A5},
      {"data size", extra, status::error, 0xE4A7},
      {"division", with(good, 9, {3}), status::error, 0xE4A3},
      {"ACK", with(good, 10, {1}), status::error, 0xE4A2},
      {"block number", with(good, 12, {5}), status::error, 0xE4A1},
      {"oversized", oversized, status::error, 0xE49E},
      {"file control on this port", with(good, 9, {2}), status::error, 0xE4A3},
      {"unknown command", with(good, 24, {0x99}), status::command_not_defined, 0},
      {"instance", with(good, 26, {2}), status::error, 0xA001},
      {"attribute", with(good, 28, {3}), status::error, 0xA002},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const auto reply = peer.exchange(c.datagram);
    ASSERT_TRUE(reply.has_value());
    EXPECT_EQ(reply->header.request_id, 42);
    EXPECT_EQ(reply->header.service, 0x81);
    EXPECT_EQ(reply->header.status, c.status);
    EXPECT_EQ(reply->header.added_status, c.added_status);
    EXPECT_EQ(reply->header.added_status_size, c.status == status::error ? 1 : 0);
    EXPECT_TRUE(reply->data.empty());
  }
  // A wrong data size for the command: B003.
  Request p = to_request(PositionVariableRead{1}).value();
  p.header.service = Service::set_attribute_all;
  p.data.assign(51, 0);
  const auto b003 = peer.exchange(encode(p).value());
  ASSERT_TRUE(b003.has_value());
  EXPECT_EQ(b003->header.added_status, 0xB003);
  // Shorter than a header: no reply; the next request is answered as usual.
  for (std::size_t size : {0u, 1u, 4u, 31u}) {
    peer.send(std::span(good).first(size));
    const auto reply = peer.exchange(good);
    ASSERT_TRUE(reply.has_value());
    EXPECT_EQ(reply->header.status, status::normal);
  }
  const EmulatorCounters counters = cell.emulator->counters();
  EXPECT_EQ(counters.ignored, 4u);
  EXPECT_EQ(counters.refused_with(0xE4A6), 2u);
  EXPECT_EQ(counters.refused_with(0xA001), 1u);
  EXPECT_EQ(counters.refused_with(status::command_not_defined), 1u);
}

TEST(ControllerEmulator, RandomDatagramsNeverCrashItAndGetErrorRepliesOrNone) {
  Cell cell = open_cell();
  RawPeer peer(cell.emulator->endpoint());
  std::mt19937 rng(20240517);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::uint16_t commands[] = {0x70, 0x71, 0x72, 0x75, 0x7A, 0x7B,  0x7C,  0x7D,  0x7F, 0x82,
                                    0x83, 0x86, 0x87, 0x8A, 0x8B, 0x300, 0x304, 0x307, 0x99};
  std::uint64_t answered = 0, short_ones = 0;
  for (int n = 0; n < 600; ++n) {
    Datagram d(static_cast<std::size_t>(std::uniform_int_distribution<int>(0, 560)(rng)));
    for (auto& b : d) b = static_cast<std::uint8_t>(byte(rng));
    const bool behind_a_header = n % 2 == 1 && d.size() >= 32;
    if (behind_a_header) {  // a valid header, random command fields and data
      Request r;
      r.header.request_id = d[11];
      r.header.command = static_cast<Command>(commands[n % std::size(commands)]);
      r.header.instance = static_cast<std::uint16_t>(d[26] % 8);
      r.header.attribute = d[28] % 3;
      r.header.service = static_cast<Service>(d[29] % 2 ? 0x01 : 0x02);
      r.data.assign(d.begin() + 32, d.begin() + std::min<long>(d.size(), 32 + 120));
      d = encode(r).value();
    }
    peer.send(d);
    if (d.size() < 32) {
      ++short_ones;
      continue;
    }
    const auto got = peer.receive();
    ASSERT_TRUE(got.has_value()) << "datagram " << n << " of " << d.size() << " bytes";
    auto reply = decode_reply(*got);
    ASSERT_TRUE(reply.ok()) << reply.error().what();
    EXPECT_EQ(reply->header.request_id, d[11]);
    if (!behind_a_header) {
      EXPECT_NE(reply->header.status, status::normal);
    }
    ++answered;
  }
  cell.arm->stop();  // a random datagram may have been a valid move
  const auto reply = peer.exchange(status_request());
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(reply->header.status, status::normal);
  const EmulatorCounters counters = cell.emulator->counters();
  EXPECT_EQ(counters.ignored, short_ones);
  EXPECT_EQ(counters.replies, answered + 1);
  EXPECT_FALSE(peer.receive(20ms).has_value());  // nothing else was sent
}

// ---- network faults and timing ----

TEST(ControllerEmulator, PacketLossOneLosesEveryRequest) {
  EmulatorOptions o = fast_options();
  o.packet_loss = 1;
  Cell cell = open_cell(o, 30ms);
  const auto status = cell.client->read(StatusRead{});
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::timeout);
  const EmulatorCounters counters = cell.emulator->counters();
  EXPECT_EQ(counters.requests, 3u);  // the read and its two retries
  EXPECT_EQ(counters.dropped, 3u);
  EXPECT_EQ(counters.replies, 0u);
}

TEST(ControllerEmulator, BusyFractionOneAnswersEveryRequestBusy) {
  EmulatorOptions o = fast_options();
  o.busy_fraction = 1;
  Cell cell = open_cell(o);
  const auto status = cell.client->read(StatusRead{});
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().code, ErrorCode::unavailable);
  expect_refused(status, added_status::too_many_requests);
  EXPECT_EQ(cell.client->counters().busy, 5u);  // the client's busy retries
  EXPECT_EQ(cell.emulator->counters().refused_with(added_status::too_many_requests), 6u);
  // A busy command was not executed.
  expect_refused(cell.client->command(SwitchCommand{Switch::hold, true}),
                 added_status::too_many_requests);
  EXPECT_FALSE(cell.emulator->status().hold_command);
}

TEST(ControllerEmulator, RepliesWaitTheConfiguredDelay) {
  EmulatorOptions o = fast_options();
  o.reply_delay_min_ms = 30;
  o.reply_delay_max_ms = 40;
  Cell cell = open_cell(o);
  for (int n = 0; n < 3; ++n) {
    auto status = cell.client->read(StatusRead{});
    ASSERT_TRUE(status.ok());
    const auto took = status->received - status->sent;
    EXPECT_GE(took, 30ms);
    EXPECT_LT(took, 80ms);
  }
}

TEST(ControllerEmulator, ASecondRequestDuringTheDelayIsAnsweredBusyAtOnce) {
  EmulatorOptions o = fast_options();
  o.reply_delay_min_ms = o.reply_delay_max_ms = 100;
  Cell cell = open_cell(o);
  RawPeer peer(cell.emulator->endpoint());
  const Clock::time_point sent = Clock::now();
  peer.send(status_request(1));
  peer.send(status_request(2));
  const auto busy = peer.receive();
  ASSERT_TRUE(busy.has_value());
  EXPECT_LT(Clock::now() - sent, 80ms);
  const Reply busy_reply = decode_reply(*busy).value();
  EXPECT_EQ(busy_reply.header.request_id, 2);
  EXPECT_EQ(busy_reply.header.added_status, added_status::too_many_requests);
  const auto first = peer.receive();
  ASSERT_TRUE(first.has_value());
  EXPECT_GE(Clock::now() - sent, 100ms);
  const Reply first_reply = decode_reply(*first).value();
  EXPECT_EQ(first_reply.header.request_id, 1);
  EXPECT_EQ(first_reply.header.status, status::normal);
}

TEST(ControllerEmulator, CountersAddUp) {
  Cell cell = open_cell();
  ASSERT_TRUE(cell.client->read(StatusRead{}).ok());
  expect_refused(cell.client->read(PositionVariableRead{3}),
                 added_status::undefined_position_variable);
  const EmulatorCounters c = cell.emulator->counters();
  EXPECT_EQ(c.requests, 2u);
  EXPECT_EQ(c.replies, 2u);
  EXPECT_EQ(c.refused, 1u);
  EXPECT_EQ(c.refused_with(added_status::undefined_position_variable), 1u);
  EXPECT_EQ(c.report(), "requests 2, replies 2, dropped 0, ignored 0, refused 1 (0xB001 ×1)");
}

}  // namespace
}  // namespace seamtrack::yaskawa
