// A YRC1000 controller emulator that speaks HSES on UDP (docs/yaskawa.md, "Emulator rules";
// README "Emulator"): a serving thread answers each datagram through ControllerState, after a
// reply delay, with seeded packet loss and busy replies. yrc-sim is this behind a command line;
// tests embed it on port 0.
//
//   auto arm = StandaloneArm::create(StandaloneArm::default_options(), system_clock()).value();
//   auto emulator = ControllerEmulator::start(options, *arm).value();
//   ... HsesClient on emulator->endpoint() ...
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>

#include "controller_state.hpp"
#include "seamtrack/log.hpp"
#include "udp_socket.hpp"

namespace seamtrack::yaskawa {

// What the emulator did, for the tests and yrc-sim's report.
struct EmulatorCounters {
  std::uint64_t requests = 0;  // datagrams received
  std::uint64_t replies = 0;   // datagrams sent (counted as they are sent)
  std::uint64_t dropped = 0;   // requests lost on purpose (packet_loss)
  std::uint64_t ignored = 0;   // datagrams shorter than a header: nothing to answer
  std::uint64_t refused = 0;   // replies with a status other than 0 (busy ones included)
  // Refusals by added status (0xFFF6, 0xA001, ...), or by the reply status for those without
  // one (0x08); the two never collide, as every added status is 0x1010 or more.
  std::map<std::uint16_t, std::uint64_t> refused_by_code;

  [[nodiscard]] std::uint64_t refused_with(std::uint16_t code) const;
  // "requests 12, replies 11, dropped 1, ignored 0, refused 2 (0x2070 ×1, 0xFFF6 ×1)"
  [[nodiscard]] std::string report() const;
};

class ControllerEmulator {
 public:
  // Validates `options`, binds the socket and starts serving. `arm` (and `station`, the
  // controller's S1 if it has one) must outlive the emulator. Refusals are logged at debug
  // level, arm and socket failures as warnings.
  static Result<std::unique_ptr<ControllerEmulator>> start(const EmulatorOptions& options,
                                                           EmulatedArm& arm, Logger log = {},
                                                           EmulatedStation* station = nullptr);
  ~ControllerEmulator();  // stop()
  ControllerEmulator(const ControllerEmulator&) = delete;
  ControllerEmulator& operator=(const ControllerEmulator&) = delete;

  // The bound address and port (the free port chosen for port 0).
  [[nodiscard]] Endpoint endpoint() const { return socket_.local(); }
  // Ends the serving thread; a pending delayed reply is not sent. Idempotent.
  void stop();

  [[nodiscard]] EmulatorCounters counters() const;

  // The controller's state, as ControllerState (thread-safe).
  RobotStatus status();
  Status inject_alarm(std::uint32_t code, std::string name, std::uint32_t sub_code = 0);
  void set_mode(OperatingMode mode);
  void set_remote(bool on);

 private:
  ControllerEmulator(const EmulatorOptions& options, EmulatedArm& arm, EmulatedStation* station,
                     UdpSocket socket, Logger log);
  // The serving thread: receive, drop, delay, answer (its generator and delayed request are its
  // own).
  void serve(const std::stop_token& stop);
  std::optional<Answer> execute(std::span<const std::uint8_t> datagram);
  void send(const Endpoint& to, const Answer& answer);

  EmulatorOptions options_;
  UdpSocket socket_;
  Logger log_;
  mutable std::mutex state_mutex_;
  ControllerState state_;
  mutable std::mutex counters_mutex_;
  EmulatorCounters counters_;
  std::jthread thread_;  // last: it starts once everything above exists
};

}  // namespace seamtrack::yaskawa
