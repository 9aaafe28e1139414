// The host side of the laser head (README "Client"; the rules in docs/profilometer.md, "Safety
// rules"): boots and configures the head, sets laser power, exposure and enable by confirmed
// expedited SDO, produces the host's heartbeat, and watches the head's heartbeat, status TPDO and
// EMCY. On a missing heartbeat, an over-temperature, an emergency or an unexpected state change it
// switches the laser off (best effort: SDO 0x2000 = 0 and NMT enter pre-operational, without
// waiting), stops its own heartbeat (so the head's consumer switches the laser off too, should
// those frames be lost) and enters its error state with a message that names the head.
//
// Time is the injected Clock's: tick() does what is due at clock.now(); the blocking calls (boot,
// reads, writes) tick and sleep on the clock in steps of `poll_interval` until their answer or
// deadline, so on a simulated clock whose sleep_for ticks the head they are deterministic.
//
//   auto head = HeadClient::create(channel, clock, {}).value();
//   if (Status s = head->boot(); !s) ...;          // identity checked, heartbeats on, operational
//   (void)head->set_laser_power(60);
//   (void)head->set_laser_enabled(true);
//   ... head->tick() every millisecond or so (or start_thread()) ...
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

struct HeadClientOptions {
  unsigned node = kDefaultNodeId;  // the head
  unsigned host_node = 0x01;       // the host's heartbeat goes out on 0x700 + host_node
  std::chrono::milliseconds host_heartbeat_period{100};
  std::chrono::milliseconds head_heartbeat_period{100};   // written to the head's 0x1017
  std::chrono::milliseconds head_heartbeat_timeout{350};  // the host's error after this silence
  std::chrono::milliseconds head_consumer_timeout{350};   // written to 0x1016:01: the head's limit
  std::chrono::milliseconds status_period{100};           // written to 0x2006 (0: on change only)
  std::chrono::milliseconds sdo_timeout{100};             // per transfer
  std::chrono::milliseconds boot_timeout{2000};           // for the boot-up after the reset
  std::optional<std::uint32_t> expected_vendor = kVendorId;      // 0x1018:01; nullopt: any
  std::optional<std::uint32_t> expected_product = kProductCode;  // 0x1018:02; nullopt: any
  std::chrono::milliseconds poll_interval{1};                    // the blocking calls' step
  Logger log;

  // ok, or the first field that breaks its rule, named with its value.
  [[nodiscard]] Status validate() const;
};

enum class ClientState {
  idle,         // created, or after stop(): nothing is watched
  booting,      // boot() is running
  operational,  // the head is operational and watched
  error,        // a fault: the laser was switched off; boot() again to recover
};
std::string_view to_string(ClientState state);

struct HeadIdentity {
  std::uint32_t device_type = 0;
  std::uint32_t vendor = 0;
  std::uint32_t product = 0;
  std::uint32_t revision = 0;
  std::uint32_t serial = 0;
};

// What the client knows of the head.
struct HeadReport {
  ClientState state = ClientState::idle;
  std::optional<canopen::NmtState> head_state;  // from the last heartbeat
  std::optional<canopen::HeadStatus> status;    // the last status TPDO
  std::optional<Timestamp> last_heartbeat;      // on the client's clock
  std::optional<Error> error;                   // in the error state: why

  [[nodiscard]] bool laser_on() const { return status && status->laser_on(); }
  [[nodiscard]] std::optional<double> temperature_celsius() const {
    return status ? std::optional(status->temperature_celsius()) : std::nullopt;
  }
};

struct HeadClientCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
  std::uint64_t malformed = 0;      // frames on the head's COB-IDs that did not decode: ignored
  std::uint64_t foreign = 0;        // frames of other nodes or functions: ignored
  std::uint64_t heartbeats = 0;     // the head's heartbeats (boot-ups included)
  std::uint64_t status = 0;         // status TPDOs
  std::uint64_t status_missed = 0;  // status TPDOs lost, from gaps in the sequence numbers
  std::uint64_t emergencies = 0;
  std::uint64_t sdo_transfers = 0;
  std::uint64_t sdo_aborts = 0;      // transfers the head aborted
  std::uint64_t sdo_timeouts = 0;    // transfers without an answer
  std::uint64_t sdo_unexpected = 0;  // SDO responses nobody waited for (late, or mismatched)
  std::uint64_t host_heartbeats = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t receive_failures = 0;
  std::uint64_t faults = 0;  // entries into the error state

  [[nodiscard]] std::string report() const;
};

class HeadClient {
 public:
  // `channel` and `clock` must outlive the client.
  static Result<std::unique_ptr<HeadClient>> create(io::CanChannel& channel, Clock& clock,
                                                    HeadClientOptions options);
  // Laser off and the head to pre-operational, as stop() does (best effort, errors logged).
  ~HeadClient();
  HeadClient(const HeadClient&) = delete;
  HeadClient& operator=(const HeadClient&) = delete;

  // NMT reset communication, the boot-up message, identity (0x1000, 0x1018) checked against the
  // options, heartbeat times (0x1017, 0x1016:01) and status period (0x2006) written, the host's
  // heartbeat started, NMT start, the operational heartbeat awaited. Also the way out of the error
  // state. On failure the client is in its error state.
  Status boot();
  // Laser off (0x2000 = 0, confirmed), NMT enter pre-operational, the head's heartbeat consumer
  // off (0x1016:01 = 0), then the host's heartbeat stops; in the error state, whose laser-off
  // frames are out already, only the NMT command. Idle afterwards, whatever failed; the first
  // failure is returned. Idempotent.
  Status stop();

  // Confirmed SDO writes of the head's objects; an abort or timeout is an error naming the object.
  // Switching the laser on is refused by the client itself unless it is operational.
  Status set_laser_enabled(bool on);
  Status set_laser_power(int percent);
  Status set_exposure(std::chrono::microseconds exposure);
  Status set_over_temperature_limit(double celsius);
  // Any object (the dictionary's type gives the size; unknown objects go as 4 bytes).
  Status write(Multiplexer where, std::int64_t value);
  Result<std::int64_t> read(Multiplexer where);

  // Reads what waits on the channel (without waiting) and does what is due at clock.now(): the
  // host's heartbeat, the head-heartbeat timeout.
  void tick();
  // Ticks on a thread of its own every `period` until stop_thread() (idempotent). The blocking
  // calls may still be made from another thread; the channel is used under one lock.
  void start_thread(Duration period = std::chrono::milliseconds(1));
  void stop_thread();

  [[nodiscard]] ClientState state() const;
  // ok, or the error that put the client in its error state.
  [[nodiscard]] Status health() const;
  [[nodiscard]] HeadReport report() const;
  [[nodiscard]] std::optional<HeadIdentity> identity() const;  // after a boot
  [[nodiscard]] HeadClientCounters counters() const;
  [[nodiscard]] const HeadClientOptions& options() const { return options_; }

 private:
  HeadClient(io::CanChannel& channel, Clock& clock, HeadClientOptions options);

  // With mutex_ held.
  void tick_locked(Timestamp now);
  void handle(const io::CanFrame& frame, Timestamp now);
  void handle_heartbeat(const canopen::Heartbeat& heartbeat, Timestamp now);
  void handle_status(const canopen::HeadStatus& status);
  void handle_emergency(const canopen::Emergency& emergency);
  void handle_sdo(const io::CanFrame& frame);
  void fail(Error error);
  void switch_laser_off_now();
  Status send(const io::CanFrame& frame);
  Status send_nmt(canopen::NmtCommand command);
  [[nodiscard]] Error error(ErrorCode code, std::string message) const;

  // Blocking: tick and sleep on the clock until `done()` or `deadline`; false on the deadline.
  template <class Done>
  bool wait_until(Timestamp deadline, Done done);
  Result<canopen::SdoResponse> transfer(const canopen::SdoRequest& request, std::string what);
  Status boot_steps();

  io::CanChannel& channel_;
  Clock& clock_;
  HeadClientOptions options_;
  std::string source_;  // "laser head 0x21"

  mutable std::mutex mutex_;   // everything below, and the channel
  std::mutex transfer_mutex_;  // one SDO transfer at a time
  ClientState state_ = ClientState::idle;
  std::optional<Error> error_;
  bool producing_ = false;  // the host's heartbeat
  bool watching_ = false;   // the head's heartbeat, status and EMCY
  Timestamp next_host_heartbeat_;
  std::optional<canopen::NmtState> head_state_;
  std::optional<Timestamp> last_heartbeat_;
  bool boot_up_seen_ = false;
  std::optional<canopen::HeadStatus> status_;
  std::optional<HeadIdentity> identity_;
  // The SDO transfer in flight and its answer.
  std::optional<Multiplexer> sdo_pending_;
  std::optional<canopen::SdoResponse> sdo_response_;
  unsigned sdo_unconfirmed_ = 0;  // best-effort writes whose answers are expected and dropped
  HeadClientCounters counters_;
  std::jthread thread_;
};

}  // namespace seamtrack::laser_head
