#include "controller_emulator.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <random>

#include <fmt/format.h>

namespace seamtrack::yaskawa {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// How often the serving thread looks at its stop token while nothing arrives.
constexpr auto kStopPoll = 20ms;

Answer busy_answer(const RequestHeader& header) {
  const Refusal busy{status::error, added_status::too_many_requests,
                     "too many requests: another request is being processed, or the busy "
                     "fraction drew this one"};
  return Answer{refusal_reply(header, busy), busy.message};
}

}  // namespace

std::uint64_t EmulatorCounters::refused_with(std::uint16_t code) const {
  const auto found = refused_by_code.find(code);
  return found == refused_by_code.end() ? 0 : found->second;
}

std::string EmulatorCounters::report() const {
  std::string codes;
  for (const auto& [code, n] : refused_by_code)
    codes += fmt::format("{}0x{:04X} ×{}", codes.empty() ? "" : ", ", code, n);
  return fmt::format("requests {}, replies {}, dropped {}, ignored {}, refused {}{}", requests,
                     replies, dropped, ignored, refused, codes.empty() ? "" : " (" + codes + ")");
}

Result<std::unique_ptr<ControllerEmulator>> ControllerEmulator::start(
    const EmulatorOptions& options, EmulatedArm& arm, Logger log, EmulatedStation* station) {
  if (Status s = options.validate(); !s) return std::move(s).error();
  auto local = resolve(options.bind_address, options.port);
  if (!local) return std::move(local).error();
  auto socket = UdpSocket::bind(*local);
  if (!socket)
    return make_error(socket.error().code,
                      socket.error().message +
                          " (another controller or emulator on this port? port 0 picks a free one)",
                      "yrc-emulator");
  return std::unique_ptr<ControllerEmulator>(
      new ControllerEmulator(options, arm, station, std::move(socket).value(), log));
}

ControllerEmulator::ControllerEmulator(const EmulatorOptions& options, EmulatedArm& arm,
                                       EmulatedStation* station, UdpSocket socket, Logger log)
    : options_(options),
      socket_(std::move(socket)),
      log_(log),
      state_(options, arm, station),
      thread_([this](std::stop_token stop) { serve(stop); }) {}

ControllerEmulator::~ControllerEmulator() {
  stop();
}

void ControllerEmulator::stop() {
  thread_.request_stop();
  if (thread_.joinable()) thread_.join();
}

EmulatorCounters ControllerEmulator::counters() const {
  const std::lock_guard held(counters_mutex_);
  return counters_;
}

RobotStatus ControllerEmulator::status() {
  const std::lock_guard held(state_mutex_);
  return state_.status();
}

Status ControllerEmulator::inject_alarm(std::uint32_t code, std::string name,
                                        std::uint32_t sub_code) {
  const std::lock_guard held(state_mutex_);
  return state_.inject_alarm(code, std::move(name), sub_code);
}

void ControllerEmulator::set_mode(OperatingMode mode) {
  const std::lock_guard held(state_mutex_);
  state_.set_mode(mode);
}

void ControllerEmulator::set_remote(bool on) {
  const std::lock_guard held(state_mutex_);
  state_.set_remote(on);
}

std::optional<Answer> ControllerEmulator::execute(std::span<const std::uint8_t> datagram) {
  const std::lock_guard held(state_mutex_);
  return state_.answer(datagram);
}

void ControllerEmulator::send(const Endpoint& to, const Answer& answer) {
  const ReplyHeader& h = answer.reply.header;
  auto bytes = encode(answer.reply);
  if (!bytes) {
    log_.warn("cannot encode the reply to {}: {}", to.text(), bytes.error().message);
    return;
  }
  if (h.status != status::normal)
    log_.debug("request {} from {} refused ({}): {}", h.request_id, to.text(),
               describe_reply_status(h.status, h.added_status), answer.refusal);
  {
    // Counted before it leaves, so that a client that has the reply sees it counted.
    const std::lock_guard held(counters_mutex_);
    ++counters_.replies;
    if (h.status != status::normal) {
      ++counters_.refused;
      ++counters_.refused_by_code[h.status == status::error ? h.added_status : h.status];
    }
  }
  if (Status s = socket_.send_to(to, *bytes); !s) log_.warn("{}", s.error().message);
}

void ControllerEmulator::serve(const std::stop_token& stop) {
  std::mt19937_64 rng(options_.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto draw = [&](double probability) { return probability > 0 && unit(rng) < probability; };
  const auto count = [&](std::uint64_t EmulatorCounters::*field) {
    const std::lock_guard held(counters_mutex_);
    ++(counters_.*field);
  };

  // The request being delayed: executed halfway through its delay, answered at the end.
  struct Delayed {
    Datagram datagram;
    Endpoint from;
    Clock::time_point execute_at, reply_at;
    bool answered = false;  // executed (or drawn busy): `answer` is set
    Answer answer;
  };
  std::optional<Delayed> delayed;
  std::array<std::uint8_t, 2048> buffer{};  // more than 511: oversized datagrams are seen as such

  while (!stop.stop_requested()) {
    Clock::time_point deadline = Clock::now() + kStopPoll;
    if (delayed)
      deadline = std::min(deadline, delayed->answered ? delayed->reply_at : delayed->execute_at);
    auto got = socket_.receive(buffer, deadline);
    if (!got) {
      log_.warn("{}", got.error().message);
      std::this_thread::sleep_for(kStopPoll);
      continue;
    }
    if (*got) {
      const auto datagram = std::span<const std::uint8_t>(buffer.data(), (*got)->size);
      const Endpoint from = (*got)->from;
      count(&EmulatorCounters::requests);
      const auto header = echoed_header(datagram);
      if (draw(options_.packet_loss)) {
        count(&EmulatorCounters::dropped);
      } else if (!header) {
        count(&EmulatorCounters::ignored);
      } else if (delayed) {
        send(from, busy_answer(*header));  // at once: one request is processed at a time
      } else {
        const bool busy = draw(options_.busy_fraction);
        const double delay_ms =
            options_.reply_delay_min_ms +
            (options_.reply_delay_max_ms - options_.reply_delay_min_ms) * unit(rng);
        if (delay_ms <= 0) {
          if (auto answer = busy ? busy_answer(*header) : execute(datagram)) send(from, *answer);
        } else {
          const Clock::time_point now = Clock::now();
          const auto delay = std::chrono::duration_cast<Clock::duration>(
              std::chrono::duration<double, std::milli>(delay_ms));
          Delayed& d = delayed.emplace();
          d.datagram.assign(datagram.begin(), datagram.end());
          d.from = from;
          d.execute_at = now + delay / 2;
          d.reply_at = now + delay;
          if (busy) {
            d.answer = busy_answer(*header);
            d.answered = true;
          }
        }
      }
    }
    if (delayed) {
      const Clock::time_point now = Clock::now();
      if (!delayed->answered && now >= delayed->execute_at) {
        auto answer = execute(delayed->datagram);
        if (!answer) {  // cannot happen: only datagrams of a header or more are delayed
          delayed.reset();
          continue;
        }
        delayed->answer = std::move(*answer);
        delayed->answered = true;
      }
      if (delayed->answered && now >= delayed->reply_at) {
        send(delayed->from, delayed->answer);
        delayed.reset();
      }
    }
  }
}

}  // namespace seamtrack::yaskawa
