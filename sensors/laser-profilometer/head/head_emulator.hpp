// The laser head's firmware, simulated on a CanChannel (README "Emulator"; the rules in
// docs/profilometer.md, "Safety rules"): the CiA 301 NMT state machine with its boot-up message, an
// expedited SDO server over head_objects.hpp, the heartbeat producer, a heartbeat consumer of the
// host, a first-order thermal model, the status TPDO, and the laser interlock: the laser emits only
// while the head is operational, enabled (0x2000 = 1), hearing the host and not over-temperature.
//
// Time is the injected Clock's: tick() does everything that is due at clock.now(), so a test on a
// simulated clock is deterministic; start_thread() ticks it on its own thread for real-time use.
//
//   auto head = HeadEmulator::create(channel, clock, {}).value();
//   ... head->tick() after every step of the simulated clock ...
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "head_objects.hpp"
#include "seamtrack/clock.hpp"
#include "seamtrack/log.hpp"

namespace seamtrack::laser_head {

// dT/dt = (T_target - T) / time_constant, where T_target = ambient + rise · power / 100 while the
// laser emits, and ambient otherwise.
struct ThermalModel {
  double ambient_celsius = 25.0;
  double rise_at_full_power_celsius = 30.0;
  Duration time_constant = std::chrono::seconds(20);
};

struct HeadEmulatorOptions {
  unsigned node = kDefaultNodeId;
  std::uint32_t serial_number = 1;
  ThermalModel thermal;
  Logger log;

  // ok, or the first field that breaks its rule, by name.
  [[nodiscard]] Status validate() const;
};

// Faults a test injects; they stay until changed.
struct HeadFaults {
  bool mute_heartbeat = false;     // no heartbeat or boot-up goes out (everything else does)
  bool mute = false;               // the head sends nothing at all (a cut cable, a hung firmware)
  std::uint32_t drop_next = 0;     // the next n frames the head would send are lost
  std::uint32_t corrupt_next = 0;  // the next n frames go out with a wrong length and flipped bytes
  std::optional<double>
      forced_temperature_celsius;  // the sensor reads this, whatever the model says
};

// What the head did, so that nothing it drops goes unseen.
struct HeadEmulatorCounters {
  std::uint64_t received = 0;      // frames read from the channel
  std::uint64_t malformed = 0;     // frames on the head's COB-IDs that did not decode: ignored
  std::uint64_t foreign = 0;       // frames for other nodes or functions the head has not: ignored
  std::uint64_t nmt_commands = 0;  // NMT commands addressed to the head (or to all)
  std::uint64_t sdo_requests = 0;  // SDO requests answered
  std::uint64_t sdo_aborts_sent = 0;      // of those, answered with an abort
  std::uint64_t sdo_aborts_received = 0;  // aborts from the client
  std::uint64_t sdo_ignored_stopped = 0;  // SDO requests while stopped (CiA 301: not answered)
  std::uint64_t host_heartbeats = 0;      // heartbeats heard from the host
  std::uint64_t host_timeouts = 0;        // heartbeat-consumer timeouts
  std::uint64_t over_temperatures = 0;    // over-temperature events
  std::uint64_t sent = 0;                 // frames handed to the channel
  std::uint64_t heartbeats_sent = 0;      // boot-up included
  std::uint64_t status_sent = 0;          // status TPDOs
  std::uint64_t emergencies_sent = 0;
  std::uint64_t dropped = 0;           // frames not sent because of an injected fault
  std::uint64_t corrupted = 0;         // frames sent corrupted on purpose
  std::uint64_t send_failures = 0;     // the channel refused a frame
  std::uint64_t receive_failures = 0;  // the channel reported an error when read

  // "received 12, malformed 0, ..." (every counter, for logs and test failures).
  [[nodiscard]] std::string report() const;
};

class HeadEmulator {
 public:
  // `channel` and `clock` must outlive the emulator. The head powers on at the first tick (it sends
  // its boot-up message then).
  static Result<std::unique_ptr<HeadEmulator>> create(io::CanChannel& channel, Clock& clock,
                                                      HeadEmulatorOptions options);
  ~HeadEmulator();  // stop_thread()
  HeadEmulator(const HeadEmulator&) = delete;
  HeadEmulator& operator=(const HeadEmulator&) = delete;

  // Reads every frame waiting on the channel (without waiting), answers them, and does what is due
  // at clock.now(): thermal model, heartbeat consumer and producer, faults, interlock, status TPDO.
  void tick();
  // Ticks on a thread of its own, every `period` of the clock, until stop_thread() (idempotent).
  // Then the thread owns the channel: call tick() from nowhere else.
  void start_thread(Duration period = std::chrono::milliseconds(1));
  void stop_thread();

  // Power off and on: the dictionary returns to its defaults, the laser is off, and the next tick
  // sends a boot-up message. The temperature stays (it is physical).
  void power_cycle();
  void set_faults(const HeadFaults& faults);
  [[nodiscard]] HeadFaults faults() const;

  // The head's state, as the firmware sees it (thread-safe).
  [[nodiscard]] canopen::NmtState state() const;
  [[nodiscard]] bool laser_on() const;
  [[nodiscard]] double temperature_celsius() const;
  [[nodiscard]] std::uint8_t error_register() const;
  [[nodiscard]] std::uint8_t status_bits() const;
  // The value of a dictionary entry (what an SDO upload would read); nullopt for none.
  [[nodiscard]] std::optional<std::int64_t> value(Multiplexer where) const;
  [[nodiscard]] HeadEmulatorCounters counters() const;
  [[nodiscard]] unsigned node() const { return options_.node; }

 private:
  HeadEmulator(io::CanChannel& channel, Clock& clock, HeadEmulatorOptions options);

  // All below run with mutex_ held.
  void boot(Timestamp now);
  void reset_values(bool communication_only);
  void handle(const io::CanFrame& frame, Timestamp now);
  void handle_nmt(const canopen::NmtMessage& message, Timestamp now);
  void handle_sdo(const io::CanFrame& frame, Timestamp now);
  canopen::SdoResponse upload(Multiplexer where) const;
  canopen::SdoResponse download(const canopen::SdoDownload& request, Timestamp now);
  void handle_heartbeat(const canopen::Heartbeat& heartbeat, Timestamp now);
  void enter(canopen::NmtState state, Timestamp now);
  void update_temperature(Timestamp now);
  void watch_host(Timestamp now);
  void watch_temperature();
  void update_laser();
  void produce(Timestamp now);
  void send_status();
  void send_emergency(std::uint16_t code, std::array<std::uint8_t, 5> manufacturer);
  void send(io::CanFrame frame, bool is_heartbeat = false);

  [[nodiscard]] std::int64_t get(Multiplexer where) const;
  void set(Multiplexer where, std::int64_t value);
  [[nodiscard]] std::uint8_t error_register_locked() const;
  [[nodiscard]] std::uint8_t status_bits_locked() const;
  [[nodiscard]] unsigned host_node() const;
  [[nodiscard]] Duration host_timeout() const;

  io::CanChannel& channel_;
  Clock& clock_;
  HeadEmulatorOptions options_;

  mutable std::mutex mutex_;
  std::array<std::int64_t, kHeadObjects.size()> values_{};
  bool powered_ = false;  // false until the boot-up message is out
  canopen::NmtState state_ = canopen::NmtState::boot_up;
  double temperature_;
  std::optional<Timestamp> last_thermal_update_;
  std::optional<Timestamp> host_heard_at_;  // the consumer is armed by the first heartbeat
  bool host_lost_ = false;                  // latched until the host is heard again
  bool over_temperature_ = false;           // latched until 2.0 °C below the limit
  bool laser_on_ = false;
  Timestamp next_heartbeat_;
  Timestamp next_status_;
  std::optional<std::uint8_t> last_status_bits_;  // for a TPDO on change
  std::uint8_t last_error_register_ = 0;
  std::uint8_t status_sequence_ = 0;
  HeadFaults faults_;
  HeadEmulatorCounters counters_;
  std::jthread thread_;
};

}  // namespace seamtrack::laser_head
