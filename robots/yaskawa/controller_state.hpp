// What an emulated YRC1000 answers (docs/yaskawa.md, "Emulator rules"; README "Emulator"): the
// controller's state (teach/play, remote, servo, hold, alarms, error, the selected and running
// job, the variables) and the reply to each request. No sockets, no threads: ControllerEmulator
// carries the datagrams and guards this with a mutex.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>

#include "emulated_arm.hpp"
#include "emulator_options.hpp"
#include "hses_codec.hpp"

namespace seamtrack::yaskawa {

// A reply and, for a refusal, why (for the log; the wire carries only the codes).
struct Answer {
  Reply reply;
  std::string refusal;  // empty when the reply's status is 0
};

// The header fields a reply to `datagram` echoes: peek_request_header(), except that a division
// other than 1 or 2 is answered as 1 (this port's), so that every reply is a valid reply. nullopt
// for fewer than 32 bytes.
std::optional<RequestHeader> echoed_header(std::span<const std::uint8_t> datagram);

class ControllerState {
 public:
  // `options` must validate; `arm` (and `station`, S1, if any) must outlive this.
  ControllerState(const EmulatorOptions& options, EmulatedArm& arm,
                  EmulatedStation* station = nullptr);

  // The reply to a datagram, in the validation order: the header (check_request_datagram), the
  // command's rules (check_request), then the controller's own (ranges of its configuration,
  // preconditions of its state). nullopt for a datagram shorter than the 32-byte header: there
  // is nothing to echo, so a controller sends nothing.
  std::optional<Answer> answer(std::span<const std::uint8_t> datagram);

  // The status bits of 0x72.
  RobotStatus status();

  // An alarm as if the controller had raised it: motion stops and the servo goes off, as for a
  // real major alarm; the status shows it and 0x70 reads it until an alarm reset (0x82
  // instance 1). At most 4 are active (the oldest is dropped). Fails for code 0 (no alarm) or a
  // name over 32 bytes.
  Status inject_alarm(std::uint32_t code, std::string name, std::uint32_t sub_code = 0);
  // The pendant's mode key and remote switch. Teach stops motion.
  void set_mode(OperatingMode mode);
  void set_remote(bool on);

  static constexpr std::size_t kVariables = 100;          // B, I, D, R, S: 0-99
  static constexpr std::size_t kPositionVariables = 128;  // P: 0-127
  static constexpr std::size_t kMaxActiveAlarms = 4;
  static constexpr std::size_t kAlarmHistory = 100;

 private:
  using TimePoint = std::chrono::steady_clock::time_point;

  Answer answer(const Request& request);
  Answer read_alarm(const Request& r);
  Answer read_alarm_history(const Request& r);
  Answer read_position(const Request& r);
  Answer access_variable(const Request& r);
  Answer access_position_variable(const Request& r);
  Answer access_plural(const Request& r);
  Answer reset_alarm(const Request& r);
  Answer switch_hold_or_servo(const Request& r);
  Answer select_job(const Request& r);
  Answer start_job(const Request& r);
  Answer move(const Request& r);
  Answer move_station(const Request& r);

  // Why a job start or a move cannot run now (2100, 2080, 2070, 2050, 2060, 2010), or nullopt.
  std::optional<Refusal> motion_refusal(bool job_may_run);
  [[nodiscard]] bool job_running() const;
  bool moving();  // the arm or the station moves, or a job runs
  void stop_motion();

  EmulatorOptions options_;
  EmulatedArm& arm_;
  EmulatedStation* station_;

  OperatingMode mode_;
  bool remote_, servo_on_;
  bool hold_ = false, hlock_ = false;
  bool error_ = false;         // Data2 bit 5: set by servo off during motion, cleared by 0x82/2
  std::deque<Alarm> alarms_;   // latest first
  std::deque<Alarm> history_;  // reset alarms, latest first
  std::optional<std::size_t> selected_job_;
  std::optional<TimePoint> job_end_;
  std::uint32_t form_ = 0, extended_form_ = 0;  // of the last move, reported by 0x75

  std::array<std::uint8_t, kVariables> b_{};
  std::array<std::int16_t, kVariables> i_{};
  std::array<std::int32_t, kVariables> d_{};
  std::array<float, kVariables> r_{};
  std::array<std::string, kVariables> s_{};
  std::array<std::optional<Position>, kPositionVariables> p_{};
};

}  // namespace seamtrack::yaskawa
