#include "head_client.hpp"

#include <cmath>

#include <fmt/format.h>

namespace seamtrack::laser_head {
namespace {

using canopen::NmtCommand;
using canopen::NmtState;
using std::chrono::milliseconds;

std::int64_t ms_of(Duration d) {
  return std::chrono::duration_cast<milliseconds>(d).count();
}

std::int16_t int16_at(const std::array<std::uint8_t, 5>& bytes, std::size_t at) {
  return static_cast<std::int16_t>(bytes[at] | (bytes[at + 1] << 8));
}

}  // namespace

std::string_view to_string(ClientState state) {
  switch (state) {
    case ClientState::idle:
      return "idle";
    case ClientState::booting:
      return "booting";
    case ClientState::operational:
      return "operational";
    case ClientState::error:
      return "error";
  }
  return "unknown";
}

Status HeadClientOptions::validate() const {
  const auto bad = [](std::string message) {
    return Status(make_error(ErrorCode::invalid_argument, std::move(message), "laser head client"));
  };
  if (Status s = canopen::check_node_id(node, "options.node:"); !s) return bad(s.error().message);
  if (Status s = canopen::check_node_id(host_node, "options.host_node:"); !s)
    return bad(s.error().message);
  if (host_node == node)
    return bad(
        fmt::format("options.host_node = options.node = {}: the host needs a node id of "
                    "its own for its heartbeat",
                    canopen::node_name(node)));
  const auto in_range = [&](std::string_view name, milliseconds value, milliseconds min,
                            milliseconds max) -> Status {
    if (value >= min && value <= max) return {};
    return bad(fmt::format("options.{} = {} ms: must be in {}..{} ms", name, value.count(),
                           min.count(), max.count()));
  };
  const milliseconds u16_max{0xFFFF};
  if (Status s = first_error(
          in_range("host_heartbeat_period", host_heartbeat_period, milliseconds(1), u16_max),
          in_range("head_heartbeat_period", head_heartbeat_period, milliseconds(1), u16_max),
          in_range("head_heartbeat_timeout", head_heartbeat_timeout, milliseconds(1), u16_max),
          in_range("head_consumer_timeout", head_consumer_timeout, milliseconds(1), u16_max),
          in_range("status_period", status_period, milliseconds(0), milliseconds(10000)),
          in_range("sdo_timeout", sdo_timeout, milliseconds(1), milliseconds(60000)),
          in_range("boot_timeout", boot_timeout, milliseconds(1), milliseconds(600000)),
          in_range("poll_interval", poll_interval, milliseconds(1), milliseconds(100)));
      !s)
    return s;
  if (head_heartbeat_timeout <= head_heartbeat_period)
    return bad(
        fmt::format("options.head_heartbeat_timeout = {} ms: must be longer than "
                    "head_heartbeat_period ({} ms)",
                    head_heartbeat_timeout.count(), head_heartbeat_period.count()));
  if (head_consumer_timeout <= host_heartbeat_period)
    return bad(
        fmt::format("options.head_consumer_timeout = {} ms: must be longer than "
                    "host_heartbeat_period ({} ms)",
                    head_consumer_timeout.count(), host_heartbeat_period.count()));
  return {};
}

std::string HeadClientCounters::report() const {
  return fmt::format(
      "sent {}, received {}, malformed {}, foreign {}, heartbeats {}, status {} ({} missed), "
      "EMCY {}, SDO {} ({} aborted, {} timed out, {} unexpected answers), host heartbeats {}, send "
      "failures {}, receive failures {}, faults {}",
      sent, received, malformed, foreign, heartbeats, status, status_missed, emergencies,
      sdo_transfers, sdo_aborts, sdo_timeouts, sdo_unexpected, host_heartbeats, send_failures,
      receive_failures, faults);
}

Result<std::unique_ptr<HeadClient>> HeadClient::create(io::CanChannel& channel, Clock& clock,
                                                       HeadClientOptions options) {
  if (Status s = options.validate(); !s) return std::move(s).error();
  return std::unique_ptr<HeadClient>(new HeadClient(channel, clock, std::move(options)));
}

HeadClient::HeadClient(io::CanChannel& channel, Clock& clock, HeadClientOptions options)
    : channel_(channel),
      clock_(clock),
      options_(std::move(options)),
      source_("laser head " + canopen::node_name(options_.node)) {}

HeadClient::~HeadClient() {
  stop_thread();
  if (Status s = stop(); !s) options_.log.warn("{}", s.error().what());
}

void HeadClient::start_thread(Duration period) {
  if (thread_.joinable()) return;
  thread_ = std::jthread([this, period](const std::stop_token& stop) {
    while (!stop.stop_requested()) {
      tick();
      clock_.sleep_for(period);
    }
  });
}

void HeadClient::stop_thread() {
  if (!thread_.joinable()) return;
  thread_.request_stop();
  thread_.join();
}

Error HeadClient::error(ErrorCode code, std::string message) const {
  return make_error(code, std::move(message), source_);
}

// ---- state ----

ClientState HeadClient::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

Status HeadClient::health() const {
  std::lock_guard lock(mutex_);
  if (state_ == ClientState::error && error_) return *error_;
  return {};
}

HeadReport HeadClient::report() const {
  std::lock_guard lock(mutex_);
  return HeadReport{state_, head_state_, status_, last_heartbeat_, error_};
}

std::optional<HeadIdentity> HeadClient::identity() const {
  std::lock_guard lock(mutex_);
  return identity_;
}

HeadClientCounters HeadClient::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

// ---- ticking ----

void HeadClient::tick() {
  std::lock_guard lock(mutex_);
  tick_locked(clock_.now());
}

void HeadClient::tick_locked(Timestamp now) {
  for (;;) {
    auto got = channel_.receive(Timestamp{});  // a deadline in the past: whatever is waiting
    if (!got) {
      // A broken channel (peer gone, device removed) hears no heartbeat either: a fault at once.
      if (counters_.receive_failures++ == 0 || watching_)
        options_.log.warn("{}: {}", source_, got.error().with_source(channel_.describe()).what());
      if (watching_)
        fail(error(ErrorCode::io,
                   fmt::format("the CAN channel failed ({}): laser switched off (best effort)",
                               got.error().with_source(channel_.describe()).what())));
      break;
    }
    if (!*got) break;
    ++counters_.received;
    handle((*got)->frame, now);
  }
  if (producing_ && now >= next_host_heartbeat_) {
    if (send(encode(canopen::Heartbeat{static_cast<std::uint8_t>(options_.host_node),
                                       NmtState::operational})))
      ++counters_.host_heartbeats;
    next_host_heartbeat_ += options_.host_heartbeat_period;
    if (next_host_heartbeat_ <= now) next_host_heartbeat_ = now + options_.host_heartbeat_period;
  }
  if (watching_ && last_heartbeat_ && now - *last_heartbeat_ > options_.head_heartbeat_timeout)
    fail(error(ErrorCode::unavailable,
               fmt::format("no heartbeat for {} ms (expected every {} ms): laser switched off",
                           ms_of(now - *last_heartbeat_), options_.head_heartbeat_period.count())));
}

template <class Done>
bool HeadClient::wait_until(Timestamp deadline, Done done) {
  for (;;) {
    {
      std::lock_guard lock(mutex_);
      const Timestamp now = clock_.now();
      tick_locked(now);
      if (done()) return true;
      if (now >= deadline) return false;
    }
    clock_.sleep_for(options_.poll_interval);
  }
}

// ---- input ----

void HeadClient::handle(const io::CanFrame& frame, Timestamp now) {
  using canopen::Function;
  const auto cob = canopen::split_cob_id(frame);
  if (!cob || cob->node != options_.node) {
    ++counters_.foreign;
    return;
  }
  const auto malformed = [&](const Error& e) {
    ++counters_.malformed;
    options_.log.debug("{}: ignored: {}", source_, e.message);
  };
  switch (cob->function) {
    case Function::heartbeat: {
      const auto heartbeat = canopen::decode_heartbeat(frame);
      if (!heartbeat) return malformed(heartbeat.error());
      return handle_heartbeat(*heartbeat, now);
    }
    case Function::tpdo1: {
      const auto status = canopen::decode_head_status(frame);
      if (!status) return malformed(status.error());
      return handle_status(*status);
    }
    case Function::emcy: {
      const auto emergency = canopen::decode_emergency(frame);
      if (!emergency) return malformed(emergency.error());
      return handle_emergency(*emergency);
    }
    case Function::sdo_tx:
      return handle_sdo(frame);
    default:
      ++counters_.foreign;
      return;
  }
}

void HeadClient::handle_heartbeat(const canopen::Heartbeat& heartbeat, Timestamp now) {
  ++counters_.heartbeats;
  last_heartbeat_ = now;
  if (heartbeat.state == NmtState::boot_up) {
    boot_up_seen_ = true;
    head_state_ = NmtState::pre_operational;  // where a boot-up leaves a node
    if (watching_)
      fail(error(ErrorCode::unavailable,
                 "boot-up message while operational (the head was reset or lost power): laser "
                 "switched off; boot() again"));
    return;
  }
  head_state_ = heartbeat.state;
  if (watching_ && heartbeat.state != NmtState::operational)
    fail(error(ErrorCode::unavailable,
               fmt::format("left the operational state unasked (heartbeat: {}): laser switched off",
                           canopen::to_string(heartbeat.state))));
}

void HeadClient::handle_status(const canopen::HeadStatus& status) {
  ++counters_.status;
  if (status_) {
    const auto gap = static_cast<std::uint8_t>(status.sequence - status_->sequence - 1);
    counters_.status_missed += gap;
  }
  status_ = status;
  if (!watching_) return;
  if (status.over_temperature())
    fail(error(ErrorCode::unavailable,
               fmt::format("over-temperature {:.1f} °C (status TPDO): laser switched off",
                           status.temperature_celsius())));
  else if ((status.bits & canopen::status_bit::kHostHeartbeatLost) != 0)
    fail(error(ErrorCode::unavailable,
               fmt::format("the head stopped hearing the host's heartbeat (node {}, status TPDO): "
                           "laser switched off",
                           canopen::node_name(options_.host_node))));
}

void HeadClient::handle_emergency(const canopen::Emergency& e) {
  ++counters_.emergencies;
  if (e.error_code == canopen::emcy_code::kErrorReset) {
    options_.log.info("{}: EMCY error reset (error register 0x{:02X})", source_, e.error_register);
    return;
  }
  std::string message;
  if (e.error_code == canopen::emcy_code::kDeviceOverTemperature)
    message = fmt::format(
        "over-temperature {:.1f} °C (limit {:.1f} °C; EMCY 0x4210): laser "
        "switched off",
        int16_at(e.manufacturer, 0) * 0.1, int16_at(e.manufacturer, 2) * 0.1);
  else if (e.error_code == canopen::emcy_code::kHeartbeat)
    message = fmt::format(
        "the head stopped hearing the host's heartbeat (node {}; EMCY 0x8130): "
        "laser switched off",
        canopen::node_name(e.manufacturer[0]));
  else
    message = fmt::format("emergency 0x{:04X} ({}), error register 0x{:02X}: laser switched off",
                          e.error_code, canopen::emergency_text(e.error_code), e.error_register);
  // While booting the laser is off (the reset cleared its enable), and an EMCY may be a stale one.
  if (watching_)
    fail(error(ErrorCode::unavailable, std::move(message)));
  else
    options_.log.warn("{}: {}", source_, message);
}

void HeadClient::handle_sdo(const io::CanFrame& frame) {
  const auto response = canopen::decode_sdo_response(frame);
  if (!response) {
    ++counters_.malformed;
    options_.log.debug("{}: ignored: {}", source_, response.error().message);
    return;
  }
  const Multiplexer where = std::visit([](const auto& r) { return r.where; }, *response);
  if (sdo_pending_ && *sdo_pending_ == where && !sdo_response_) {
    sdo_response_ = *response;
  } else if (sdo_unconfirmed_ > 0) {
    --sdo_unconfirmed_;
  } else {
    ++counters_.sdo_unexpected;
    options_.log.debug("{}: unexpected SDO answer for {}", source_, canopen::to_string(where));
  }
}

// ---- output ----

Status HeadClient::send(const io::CanFrame& frame) {
  Status s = channel_.send(frame);
  if (!s) {
    ++counters_.send_failures;
    options_.log.warn("{}: {} ({})", source_, s.error().what(), channel_.describe());
    return s;
  }
  ++counters_.sent;
  return {};
}

Status HeadClient::send_nmt(NmtCommand command) {
  return send(encode(canopen::NmtMessage{command, static_cast<std::uint8_t>(options_.node)}));
}

void HeadClient::fail(Error e) {
  if (state_ == ClientState::error) return;  // the first cause is the one reported
  ++counters_.faults;
  state_ = ClientState::error;
  watching_ = false;
  switch_laser_off_now();
  producing_ = false;  // the head's consumer then switches the laser off even if those were lost
  options_.log.error("{}", e.what());
  error_ = std::move(e);
}

void HeadClient::switch_laser_off_now() {
  const auto off =
      canopen::encode_sdo_request(options_.node, canopen::SdoDownload{object::kLaserEnable, 0, 1});
  if (off && send(*off)) ++sdo_unconfirmed_;
  (void)send_nmt(NmtCommand::enter_pre_operational);
}

// ---- SDO ----

Result<canopen::SdoResponse> HeadClient::transfer(const canopen::SdoRequest& request,
                                                  std::string what) {
  std::lock_guard one_at_a_time(transfer_mutex_);
  auto frame = canopen::encode_sdo_request(options_.node, request);
  if (!frame) return error(ErrorCode::invalid_argument, what + ": " + frame.error().message);
  const Multiplexer where = std::visit([](const auto& r) { return r.where; }, request);
  Timestamp deadline;
  {
    std::lock_guard lock(mutex_);
    sdo_pending_ = where;
    sdo_response_.reset();
    ++counters_.sdo_transfers;
    if (Status s = send(*frame); !s) {
      sdo_pending_.reset();
      return error(s.error().code, what + ": " + s.error().what());
    }
    deadline = clock_.now() + options_.sdo_timeout;
  }
  const bool answered = wait_until(deadline, [&] { return sdo_response_.has_value(); });
  std::lock_guard lock(mutex_);
  sdo_pending_.reset();
  if (!answered) {
    ++counters_.sdo_timeouts;
    const auto abort = canopen::encode_sdo_request(
        options_.node, canopen::SdoAbort{where, canopen::sdo_abort::kTimeout});
    if (abort) (void)send(*abort);
    return error(ErrorCode::timeout,
                 fmt::format("{}: no SDO answer within {} ms", what, options_.sdo_timeout.count()));
  }
  canopen::SdoResponse response = std::move(*sdo_response_);
  sdo_response_.reset();
  if (const auto* abort = std::get_if<canopen::SdoAbort>(&response)) {
    ++counters_.sdo_aborts;
    std::string message =
        fmt::format("{}: the head aborted: {}", what, canopen::describe_abort(abort->code));
    const ObjectInfo* info = find_object(where);
    namespace code = canopen::sdo_abort;
    if (info && (abort->code == code::kValueTooHigh || abort->code == code::kValueTooLow ||
                 abort->code == code::kInvalidValue))
      message += fmt::format(" (the dictionary allows {}..{})", format_value(*info, info->min),
                             format_value(*info, info->max));
    const bool refused_by_state = abort->code == code::kDeviceState;
    return error(refused_by_state ? ErrorCode::invalid_state : ErrorCode::invalid_argument,
                 std::move(message));
  }
  return response;
}

Status HeadClient::write(Multiplexer where, std::int64_t value) {
  const ObjectInfo* info = find_object(where);
  const std::string what =
      fmt::format("writing {} = {}", describe_object(where),
                  info ? format_value(*info, value) : fmt::format("{}", value));
  const canopen::SdoDownload request{
      where, info ? to_raw(info->type, value) : static_cast<std::uint32_t>(value),
      info ? size_of(info->type) : std::uint8_t{4}};
  auto response = transfer(request, what);
  if (!response) return std::move(response).error();
  if (!std::holds_alternative<canopen::SdoDownloadAck>(*response))
    return error(ErrorCode::io, what + ": the head answered with an upload reply");
  return {};
}

Result<std::int64_t> HeadClient::read(Multiplexer where) {
  const std::string what = "reading " + describe_object(where);
  auto response = transfer(canopen::SdoUpload{where}, what);
  if (!response) return std::move(response).error();
  const auto* reply = std::get_if<canopen::SdoUploadReply>(&*response);
  if (reply == nullptr)
    return error(ErrorCode::io, what + ": the head answered with a download ack");
  const ObjectInfo* info = find_object(where);
  if (info == nullptr) return static_cast<std::int64_t>(reply->value);
  if (reply->size != 0 && reply->size != size_of(info->type))
    return error(ErrorCode::incompatible,
                 fmt::format("{}: {} bytes, but the dictionary's {} has {}", what, reply->size,
                             to_string(info->type), size_of(info->type)));
  return from_raw(info->type, reply->value);
}

Status HeadClient::set_laser_enabled(bool on) {
  if (on) {
    std::lock_guard lock(mutex_);
    if (state_ != ClientState::operational)
      return error(ErrorCode::invalid_state,
                   fmt::format("laser enable refused: the client is {}{}; boot() first",
                               to_string(state_), error_ ? " (" + error_->message + ")" : ""));
  }
  return write(object::kLaserEnable, on ? 1 : 0);
}
Status HeadClient::set_laser_power(int percent) {
  return write(object::kLaserPower, percent);
}
Status HeadClient::set_exposure(std::chrono::microseconds exposure) {
  return write(object::kExposure, exposure.count());
}
Status HeadClient::set_over_temperature_limit(double celsius) {
  if (!std::isfinite(celsius))
    return error(ErrorCode::invalid_argument, "over-temperature limit: not a finite number");
  return write(object::kOverTemperatureLimit, std::lround(celsius * 10.0));
}

// ---- boot and stop ----

Status HeadClient::boot() {
  {
    std::lock_guard lock(mutex_);
    state_ = ClientState::booting;
    error_.reset();
    producing_ = watching_ = boot_up_seen_ = false;
    head_state_.reset();
    last_heartbeat_.reset();
    status_.reset();
    identity_.reset();
  }
  Status s = boot_steps();
  std::lock_guard lock(mutex_);
  if (!s) {
    fail(s.error());
    return *error_;
  }
  if (state_ == ClientState::error) return *error_;  // a fault while booting (an EMCY)
  state_ = ClientState::operational;
  watching_ = true;
  options_.log.info("{}: operational (serial {}, heartbeat every {} ms)", source_,
                    identity_ ? identity_->serial : 0, options_.head_heartbeat_period.count());
  return {};
}

Status HeadClient::boot_steps() {
  {
    std::lock_guard lock(mutex_);
    tick_locked(clock_.now());  // what waits is from before the reset: a boot-up there is stale
    boot_up_seen_ = false;
    if (Status s = send_nmt(NmtCommand::reset_communication); !s) return s;
  }
  if (!wait_until(clock_.now() + options_.boot_timeout, [&] { return boot_up_seen_; }))
    return error(ErrorCode::unavailable,
                 fmt::format("no boot-up message within {} ms of NMT reset communication (is the "
                             "head powered, on {}, with node id {}?)",
                             options_.boot_timeout.count(), channel_.describe(),
                             canopen::node_name(options_.node)));

  HeadIdentity id;
  const auto read_u32 = [&](Multiplexer where, std::uint32_t& out) -> Status {
    auto value = read(where);
    if (!value) return std::move(value).error();
    out = static_cast<std::uint32_t>(*value);
    return {};
  };
  if (Status s = read_u32(object::kDeviceType, id.device_type); !s) return s;
  if (Status s = read_u32(object::kVendorId, id.vendor); !s) return s;
  if (Status s = read_u32(object::kProductCode, id.product); !s) return s;
  if (Status s = read_u32(object::kRevision, id.revision); !s) return s;
  if (Status s = read_u32(object::kSerialNumber, id.serial); !s) return s;
  if (options_.expected_vendor && id.vendor != *options_.expected_vendor)
    return error(
        ErrorCode::incompatible,
        fmt::format("vendor ID (0x1018:01) is 0x{:08X}, expected 0x{:08X}: another "
                    "device has node id {}",
                    id.vendor, *options_.expected_vendor, canopen::node_name(options_.node)));
  if (options_.expected_product && id.product != *options_.expected_product)
    return error(ErrorCode::incompatible,
                 fmt::format("product code (0x1018:02) is 0x{:08X}, expected 0x{:08X}", id.product,
                             *options_.expected_product));
  {
    std::lock_guard lock(mutex_);
    identity_ = id;
  }

  if (Status s = write(object::kProducerHeartbeat, options_.head_heartbeat_period.count()); !s)
    return s;
  if (Status s = write(object::kStatusPeriod, options_.status_period.count()); !s) return s;
  {
    std::lock_guard lock(mutex_);
    producing_ = true;
    next_host_heartbeat_ = clock_.now();
  }
  if (Status s = write(
          object::kConsumerHeartbeat,
          consumer_heartbeat_entry(options_.host_node,
                                   static_cast<unsigned>(options_.head_consumer_timeout.count())));
      !s)
    return s;
  {
    std::lock_guard lock(mutex_);
    if (Status s = send_nmt(NmtCommand::start); !s) return s;
  }
  if (!wait_until(clock_.now() + options_.head_heartbeat_timeout,
                  [&] { return head_state_ == NmtState::operational; })) {
    std::lock_guard lock(mutex_);
    return error(ErrorCode::timeout,
                 fmt::format("no operational heartbeat within {} ms of NMT start (last state: {})",
                             options_.head_heartbeat_timeout.count(),
                             head_state_ ? canopen::to_string(*head_state_) : "none"));
  }
  return {};
}

Status HeadClient::stop() {
  bool was_error = false;
  {
    std::lock_guard lock(mutex_);
    if (state_ == ClientState::idle) return {};
    was_error = state_ == ClientState::error;
    watching_ = false;
  }
  Status first;
  if (!was_error) {  // in the error state the laser-off frames are already out
    first = set_laser_enabled(false);
  }
  {
    std::lock_guard lock(mutex_);
    if (Status s = send_nmt(NmtCommand::enter_pre_operational); !s && first) first = s;
  }
  if (!was_error)
    if (Status s = write(object::kConsumerHeartbeat, 0); !s && first) first = s;
  std::lock_guard lock(mutex_);
  producing_ = false;
  state_ = ClientState::idle;
  return first;
}

}  // namespace seamtrack::laser_head
