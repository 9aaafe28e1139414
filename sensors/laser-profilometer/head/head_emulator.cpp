#include "head_emulator.hpp"

#include <cmath>

#include <fmt/format.h>

namespace seamtrack::laser_head {
namespace {

using canopen::NmtCommand;
using canopen::NmtState;
using namespace std::chrono_literals;

constexpr std::int64_t kHysteresisDecidegrees = 20;  // over-temperature clears 2.0 °C below

std::size_t slot_of(Multiplexer where) {
  for (std::size_t i = 0; i < kHeadObjects.size(); ++i)
    if (kHeadObjects[i].where == where) return i;
  return kHeadObjects.size();
}

bool is_communication_object(const ObjectInfo& info) {
  return info.where.index >= 0x1000 && info.where.index < 0x2000;
}

Duration ms(std::int64_t n) {
  return std::chrono::milliseconds(n);
}

}  // namespace

Status HeadEmulatorOptions::validate() const {
  const auto bad = [](std::string message) {
    return Status(make_error(ErrorCode::invalid_argument, std::move(message), "head emulator"));
  };
  if (Status s = canopen::check_node_id(node, "options.node:"); !s) return bad(s.error().message);
  if (!std::isfinite(thermal.ambient_celsius) || thermal.ambient_celsius < -40 ||
      thermal.ambient_celsius > 100)
    return bad(fmt::format("options.thermal.ambient_celsius = {}: must be in -40..100",
                           thermal.ambient_celsius));
  if (!std::isfinite(thermal.rise_at_full_power_celsius) ||
      thermal.rise_at_full_power_celsius < 0 || thermal.rise_at_full_power_celsius > 100)
    return bad(fmt::format("options.thermal.rise_at_full_power_celsius = {}: must be in 0..100",
                           thermal.rise_at_full_power_celsius));
  if (thermal.time_constant <= Duration::zero())
    return bad(fmt::format("options.thermal.time_constant = {} ns: must be positive",
                           thermal.time_constant.count()));
  return {};
}

std::string HeadEmulatorCounters::report() const {
  return fmt::format(
      "received {}, malformed {}, foreign {}, NMT {}, SDO {} ({} aborted, {} aborts received, {} "
      "ignored while stopped), host heartbeats {}, host timeouts {}, over-temperatures {}, sent {} "
      "(heartbeats {}, status {}, EMCY {}), dropped {}, corrupted {}, send failures {}, receive "
      "failures {}",
      received, malformed, foreign, nmt_commands, sdo_requests, sdo_aborts_sent,
      sdo_aborts_received, sdo_ignored_stopped, host_heartbeats, host_timeouts, over_temperatures,
      sent, heartbeats_sent, status_sent, emergencies_sent, dropped, corrupted, send_failures,
      receive_failures);
}

Result<std::unique_ptr<HeadEmulator>> HeadEmulator::create(io::CanChannel& channel, Clock& clock,
                                                           HeadEmulatorOptions options) {
  if (Status s = options.validate(); !s) return std::move(s).error();
  return std::unique_ptr<HeadEmulator>(new HeadEmulator(channel, clock, std::move(options)));
}

HeadEmulator::HeadEmulator(io::CanChannel& channel, Clock& clock, HeadEmulatorOptions options)
    : channel_(channel),
      clock_(clock),
      options_(std::move(options)),
      temperature_(options_.thermal.ambient_celsius) {
  reset_values(false);
}

HeadEmulator::~HeadEmulator() {
  stop_thread();
}

void HeadEmulator::start_thread(Duration period) {
  if (thread_.joinable()) return;
  thread_ = std::jthread([this, period](const std::stop_token& stop) {
    while (!stop.stop_requested()) {
      tick();
      clock_.sleep_for(period);
    }
  });
}

void HeadEmulator::stop_thread() {
  if (!thread_.joinable()) return;
  thread_.request_stop();
  thread_.join();
}

void HeadEmulator::tick() {
  std::lock_guard lock(mutex_);
  const Timestamp now = clock_.now();
  if (!powered_) boot(now);
  for (;;) {
    auto got = channel_.receive(Timestamp{});  // a deadline in the past: whatever is waiting
    if (!got) {
      if (counters_.receive_failures++ == 0)
        options_.log.warn("head emulator {}: {}", canopen::node_name(options_.node),
                          got.error().what());
      break;
    }
    if (!*got) break;
    ++counters_.received;
    handle((*got)->frame, now);
  }
  update_temperature(now);
  watch_host(now);
  watch_temperature();
  update_laser();
  produce(now);
}

void HeadEmulator::power_cycle() {
  std::lock_guard lock(mutex_);
  reset_values(false);
  powered_ = false;
  state_ = NmtState::boot_up;
  host_heard_at_.reset();
  host_lost_ = false;
  laser_on_ = false;
  last_status_bits_.reset();
}

void HeadEmulator::set_faults(const HeadFaults& faults) {
  std::lock_guard lock(mutex_);
  faults_ = faults;
}

HeadFaults HeadEmulator::faults() const {
  std::lock_guard lock(mutex_);
  return faults_;
}

NmtState HeadEmulator::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

bool HeadEmulator::laser_on() const {
  std::lock_guard lock(mutex_);
  return laser_on_;
}

double HeadEmulator::temperature_celsius() const {
  std::lock_guard lock(mutex_);
  return temperature_;
}

std::uint8_t HeadEmulator::error_register() const {
  std::lock_guard lock(mutex_);
  return error_register_locked();
}

std::uint8_t HeadEmulator::status_bits() const {
  std::lock_guard lock(mutex_);
  return status_bits_locked();
}

std::optional<std::int64_t> HeadEmulator::value(Multiplexer where) const {
  std::lock_guard lock(mutex_);
  if (find_object(where) == nullptr) return std::nullopt;
  return get(where);
}

HeadEmulatorCounters HeadEmulator::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

// ---- state ----

void HeadEmulator::reset_values(bool communication_only) {
  for (std::size_t i = 0; i < kHeadObjects.size(); ++i)
    if (!communication_only || is_communication_object(kHeadObjects[i]))
      values_[i] = kHeadObjects[i].default_value;
  values_[slot_of(object::kSerialNumber)] = options_.serial_number;
}

std::int64_t HeadEmulator::get(Multiplexer where) const {
  if (where == object::kErrorRegister) return error_register_locked();
  if (where == object::kStatus) return status_bits_locked();
  if (where == object::kTemperature) return std::lround(temperature_ * 10.0);
  return values_[slot_of(where)];
}

void HeadEmulator::set(Multiplexer where, std::int64_t value) {
  values_[slot_of(where)] = value;
}

std::uint8_t HeadEmulator::error_register_locked() const {
  std::uint8_t r = 0;
  if (over_temperature_) r |= canopen::error_register::kTemperature;
  if (host_lost_) r |= canopen::error_register::kCommunication;
  if (r != 0) r |= canopen::error_register::kGeneric;
  return r;
}

std::uint8_t HeadEmulator::status_bits_locked() const {
  namespace bit = canopen::status_bit;
  std::uint8_t b = 0;
  if (laser_on_) b |= bit::kLaserOn;
  if (get(object::kLaserEnable) != 0) b |= bit::kLaserEnabled;
  if (host_heard_at_ && !host_lost_) b |= bit::kHostHeard;
  if (over_temperature_) b |= bit::kOverTemperature;
  if (host_lost_) b |= bit::kHostHeartbeatLost;
  return b;
}

unsigned HeadEmulator::host_node() const {
  return static_cast<unsigned>((values_[slot_of(object::kConsumerHeartbeat)] >> 16) & 0x7F);
}

Duration HeadEmulator::host_timeout() const {
  return ms(values_[slot_of(object::kConsumerHeartbeat)] & 0xFFFF);
}

void HeadEmulator::boot(Timestamp now) {
  powered_ = true;
  state_ = NmtState::boot_up;
  send(encode(canopen::Heartbeat{static_cast<std::uint8_t>(options_.node), NmtState::boot_up}),
       true);
  state_ = NmtState::pre_operational;
  next_heartbeat_ = now + ms(get(object::kProducerHeartbeat));
  last_status_bits_.reset();
  last_error_register_ = error_register_locked();
  options_.log.debug("head emulator {}: boot-up", canopen::node_name(options_.node));
}

void HeadEmulator::enter(NmtState state, Timestamp now) {
  if (state == state_) return;
  state_ = state;
  if (state != NmtState::operational) set(object::kLaserEnable, 0);
  // The new state goes out at once, not at the next period, so a master sees it without waiting.
  if (get(object::kProducerHeartbeat) != 0) {
    send(encode(canopen::Heartbeat{static_cast<std::uint8_t>(options_.node), state_}), true);
    next_heartbeat_ = now + ms(get(object::kProducerHeartbeat));
  }
  if (state == NmtState::operational) next_status_ = now;  // a status TPDO at once
}

// ---- input ----

void HeadEmulator::handle(const io::CanFrame& frame, Timestamp now) {
  using canopen::Function;
  const auto cob = canopen::split_cob_id(frame);
  if (!cob) {  // extended, remote, error or FD frames: other traffic on the bus
    ++counters_.foreign;
    return;
  }
  if (cob->function == Function::nmt && cob->node == 0) {
    const auto nmt = canopen::decode_nmt(frame);
    if (!nmt) {
      ++counters_.malformed;
      return;
    }
    if (nmt->node != 0 && nmt->node != options_.node) {
      ++counters_.foreign;
      return;
    }
    handle_nmt(*nmt, now);
    return;
  }
  if (cob->function == Function::sdo_rx && cob->node == options_.node) {
    handle_sdo(frame, now);
    return;
  }
  if (cob->function == Function::heartbeat) {
    const auto heartbeat = canopen::decode_heartbeat(frame);
    if (!heartbeat) {
      ++counters_.malformed;
      return;
    }
    handle_heartbeat(*heartbeat, now);
    return;
  }
  ++counters_.foreign;
}

void HeadEmulator::handle_nmt(const canopen::NmtMessage& message, Timestamp now) {
  ++counters_.nmt_commands;
  options_.log.debug("head emulator {}: NMT {}", canopen::node_name(options_.node),
                     canopen::to_string(message.command));
  switch (message.command) {
    case NmtCommand::start:
      enter(NmtState::operational, now);
      break;
    case NmtCommand::stop:
      enter(NmtState::stopped, now);
      break;
    case NmtCommand::enter_pre_operational:
      enter(NmtState::pre_operational, now);
      break;
    case NmtCommand::reset_node:
    case NmtCommand::reset_communication:
      reset_values(message.command == NmtCommand::reset_communication);
      set(object::kLaserEnable, 0);
      host_heard_at_.reset();
      host_lost_ = false;
      laser_on_ = false;
      boot(now);
      break;
  }
}

void HeadEmulator::handle_heartbeat(const canopen::Heartbeat& heartbeat, Timestamp now) {
  const unsigned host = host_node();
  if (host == 0 || heartbeat.node != host || host_timeout() == Duration::zero()) {
    ++counters_.foreign;
    return;
  }
  ++counters_.host_heartbeats;
  host_heard_at_ = now;
  if (host_lost_) {
    host_lost_ = false;
    options_.log.info("head emulator {}: hearing the host {} again",
                      canopen::node_name(options_.node), canopen::node_name(host));
    send_emergency(canopen::emcy_code::kErrorReset, {});
  }
}

void HeadEmulator::handle_sdo(const io::CanFrame& frame, Timestamp now) {
  if (state_ == NmtState::stopped) {
    ++counters_.sdo_ignored_stopped;
    return;
  }
  const auto request = canopen::decode_sdo_request(frame);
  canopen::SdoResponse response;
  if (!request) {
    const auto where = canopen::peek_multiplexer(frame);
    if (request.error().code != ErrorCode::incompatible || !where) {
      ++counters_.malformed;
      return;
    }
    response = canopen::SdoAbort{*where, canopen::sdo_abort::kCommandSpecifier};
  } else if (const auto* abort = std::get_if<canopen::SdoAbort>(&*request)) {
    ++counters_.sdo_aborts_received;
    options_.log.debug("head emulator {}: the client aborted {}: {}",
                       canopen::node_name(options_.node), canopen::to_string(abort->where),
                       canopen::describe_abort(abort->code));
    return;
  } else if (const auto* read = std::get_if<canopen::SdoUpload>(&*request)) {
    response = upload(read->where);
  } else {
    response = download(std::get<canopen::SdoDownload>(*request), now);
  }
  ++counters_.sdo_requests;
  if (std::holds_alternative<canopen::SdoAbort>(response)) ++counters_.sdo_aborts_sent;
  send(canopen::encode_sdo_response(options_.node, response).value());
}

canopen::SdoResponse HeadEmulator::upload(Multiplexer where) const {
  namespace abort = canopen::sdo_abort;
  const ObjectInfo* info = find_object(where);
  if (info == nullptr)
    return canopen::SdoAbort{where, has_index(where.index) ? abort::kNoSubIndex : abort::kNoObject};
  return canopen::SdoUploadReply{where, to_raw(info->type, get(where)), size_of(info->type)};
}

canopen::SdoResponse HeadEmulator::download(const canopen::SdoDownload& request, Timestamp now) {
  namespace abort = canopen::sdo_abort;
  const Multiplexer where = request.where;
  const auto refuse = [&](std::uint32_t code) { return canopen::SdoAbort{where, code}; };
  const ObjectInfo* info = find_object(where);
  if (info == nullptr)
    return refuse(has_index(where.index) ? abort::kNoSubIndex : abort::kNoObject);
  if (info->access != Access::read_write) return refuse(abort::kReadOnly);
  const std::uint8_t size = size_of(info->type);
  if (request.size != 0 && request.size != size)
    return refuse(request.size > size ? abort::kLengthTooHigh : abort::kLengthTooLow);
  const std::int64_t value = from_raw(info->type, request.value);
  if (info->type == DataType::boolean && value > 1) return refuse(abort::kInvalidValue);
  if (value > info->max) return refuse(abort::kValueTooHigh);
  if (value < info->min) return refuse(abort::kValueTooLow);

  if (where == object::kConsumerHeartbeat) {
    const auto node = static_cast<unsigned>(value >> 16);
    const auto time = value & 0xFFFF;
    // An entry names a node 1..127 with a time, or is all 0 (off); the head's own node is no host.
    if ((time != 0 && (!canopen::is_valid_node_id(node) || node == options_.node)) ||
        (time == 0 && node != 0))
      return refuse(abort::kInvalidValue);
    host_heard_at_.reset();  // armed again by the next heartbeat of the (new) host
    if (host_lost_) {
      host_lost_ = false;
      send_emergency(canopen::emcy_code::kErrorReset, {});
    }
  } else if (where == object::kLaserEnable && value == 1) {
    // The interlock refuses what it would not do: the laser is only enabled when it could emit.
    const bool hearing = host_heard_at_.has_value() && !host_lost_;
    if (state_ != NmtState::operational || over_temperature_ || !hearing)
      return refuse(abort::kDeviceState);
  } else if (where == object::kProducerHeartbeat) {
    next_heartbeat_ = now + ms(value);
  } else if (where == object::kStatusPeriod) {
    next_status_ = now + ms(value);
  }
  set(where, value);
  return canopen::SdoDownloadAck{where};
}

// ---- time ----

void HeadEmulator::update_temperature(Timestamp now) {
  if (faults_.forced_temperature_celsius) {
    temperature_ = *faults_.forced_temperature_celsius;
    last_thermal_update_ = now;
    return;
  }
  if (last_thermal_update_ && now > *last_thermal_update_) {
    const ThermalModel& m = options_.thermal;
    const double power = laser_on_ ? static_cast<double>(get(object::kLaserPower)) / 100.0 : 0.0;
    const double target = m.ambient_celsius + m.rise_at_full_power_celsius * power;
    const double dt = std::chrono::duration<double>(now - *last_thermal_update_).count();
    const double tau = std::chrono::duration<double>(m.time_constant).count();
    temperature_ = target + (temperature_ - target) * std::exp(-dt / tau);
  }
  last_thermal_update_ = now;
}

void HeadEmulator::watch_host(Timestamp now) {
  const Duration timeout = host_timeout();
  if (!host_heard_at_ || timeout == Duration::zero() || host_lost_) return;
  if (now - *host_heard_at_ <= timeout) return;
  host_lost_ = true;
  host_heard_at_.reset();
  ++counters_.host_timeouts;
  set(object::kLaserEnable, 0);
  options_.log.warn("head emulator {}: no heartbeat from the host {} for {} ms: laser off",
                    canopen::node_name(options_.node), canopen::node_name(host_node()),
                    std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count());
  send_emergency(canopen::emcy_code::kHeartbeat,
                 {static_cast<std::uint8_t>(host_node()), 0, 0, 0, 0});
}

void HeadEmulator::watch_temperature() {
  const std::int64_t t = std::lround(temperature_ * 10.0);
  const std::int64_t limit = get(object::kOverTemperatureLimit);
  const auto t16 = static_cast<std::uint16_t>(t);
  const auto l16 = static_cast<std::uint16_t>(limit);
  const std::array<std::uint8_t, 5> detail = {
      static_cast<std::uint8_t>(t16), static_cast<std::uint8_t>(t16 >> 8),
      static_cast<std::uint8_t>(l16), static_cast<std::uint8_t>(l16 >> 8), 0};
  if (!over_temperature_ && t >= limit) {
    over_temperature_ = true;
    ++counters_.over_temperatures;
    set(object::kLaserEnable, 0);
    options_.log.warn("head emulator {}: over-temperature {:.1f} °C (limit {:.1f} °C): laser off",
                      canopen::node_name(options_.node), t * 0.1, limit * 0.1);
    send_emergency(canopen::emcy_code::kDeviceOverTemperature, detail);
  } else if (over_temperature_ && t < limit - kHysteresisDecidegrees) {
    over_temperature_ = false;
    send_emergency(canopen::emcy_code::kErrorReset, detail);
  }
}

void HeadEmulator::update_laser() {
  const bool hearing = host_heard_at_.has_value() && !host_lost_;
  laser_on_ = state_ == NmtState::operational && get(object::kLaserEnable) == 1 && hearing &&
              !over_temperature_;
}

void HeadEmulator::produce(Timestamp now) {
  const std::int64_t heartbeat_ms = get(object::kProducerHeartbeat);
  if (heartbeat_ms != 0 && now >= next_heartbeat_) {
    send(encode(canopen::Heartbeat{static_cast<std::uint8_t>(options_.node), state_}), true);
    next_heartbeat_ += ms(heartbeat_ms);
    if (next_heartbeat_ <= now) next_heartbeat_ = now + ms(heartbeat_ms);  // fell behind
  }
  if (state_ != NmtState::operational) {
    last_status_bits_.reset();
    return;
  }
  const std::uint8_t bits = status_bits_locked();
  const std::uint8_t errors = error_register_locked();
  const std::int64_t period_ms = get(object::kStatusPeriod);
  const bool changed =
      !last_status_bits_ || *last_status_bits_ != bits || errors != last_error_register_;
  if (changed || (period_ms != 0 && now >= next_status_)) {
    send_status();
    last_status_bits_ = bits;
    last_error_register_ = errors;
    if (period_ms != 0) next_status_ = now + ms(period_ms);
  }
}

// ---- output ----

void HeadEmulator::send_status() {
  canopen::HeadStatus status;
  status.node = static_cast<std::uint8_t>(options_.node);
  status.bits = status_bits_locked();
  status.error_register = error_register_locked();
  status.temperature_decidegrees = static_cast<std::int16_t>(get(object::kTemperature));
  status.power_percent = static_cast<std::uint8_t>(get(object::kLaserPower));
  status.sequence = status_sequence_++;
  ++counters_.status_sent;
  send(encode(status));
}

void HeadEmulator::send_emergency(std::uint16_t code, std::array<std::uint8_t, 5> manufacturer) {
  if (state_ == NmtState::stopped) return;  // CiA 301: no EMCY while stopped
  ++counters_.emergencies_sent;
  send(encode(canopen::Emergency{static_cast<std::uint8_t>(options_.node), code,
                                 error_register_locked(), manufacturer}));
}

void HeadEmulator::send(io::CanFrame frame, bool is_heartbeat) {
  if (faults_.mute || (faults_.mute_heartbeat && is_heartbeat)) {
    ++counters_.dropped;
    return;
  }
  if (faults_.drop_next > 0) {
    --faults_.drop_next;
    ++counters_.dropped;
    return;
  }
  if (faults_.corrupt_next > 0) {
    --faults_.corrupt_next;
    ++counters_.corrupted;
    frame.len = frame.len == 3 ? 2 : 3;
    for (auto& b : frame.data) b ^= 0xA5;
  }
  if (is_heartbeat) ++counters_.heartbeats_sent;
  if (Status s = channel_.send(frame); !s) {
    ++counters_.send_failures;
    options_.log.warn("head emulator {}: {}", canopen::node_name(options_.node), s.error().what());
    return;
  }
  ++counters_.sent;
}

}  // namespace seamtrack::laser_head
