#include "hses_client.hpp"

#include <array>
#include <thread>

#include <fmt/format.h>

namespace seamtrack::yaskawa {

using Clock = std::chrono::steady_clock;

Result<std::unique_ptr<HsesClient>> HsesClient::open(const ClientOptions& options) {
  if (options.timeout.count() <= 0)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("timeout is {} ms: it must be positive", options.timeout.count()));
  if (options.read_retries < 0 || options.busy_retries < 0)
    return make_error(ErrorCode::invalid_argument, "retries must not be negative");
  // The loopback controller is answered from the loopback; any other from any interface.
  const bool loopback = (options.controller.address >> 24) == 127;
  auto socket = UdpSocket::bind({loopback ? 0x7F000001u : 0u, 0});
  if (!socket) return std::move(socket).error();
  return std::unique_ptr<HsesClient>(new HsesClient(options, std::move(socket).value()));
}

ClientCounters HsesClient::counters() const {
  const std::lock_guard held(counters_mutex_);
  return counters_;
}

Result<std::optional<Timed<Reply>>> HsesClient::attempt(Request& request) {
  request.header.request_id = next_id_++;
  auto bytes = encode(request);
  if (!bytes) return std::move(bytes).error();
  const Clock::time_point sent = Clock::now();
  if (Status s = socket_.send_to(options_.controller, *bytes); !s) return std::move(s).error();
  {
    const std::lock_guard held(counters_mutex_);
    ++counters_.requests;
  }
  const Clock::time_point deadline = sent + options_.timeout;
  std::array<std::uint8_t, kMaxDatagramSize + 1> buffer{};
  for (;;) {
    auto got = socket_.receive(buffer, deadline);
    if (!got) return std::move(got).error();
    if (!*got) return std::optional<Timed<Reply>>();
    const Received& d = **got;
    auto count = [&](std::uint64_t ClientCounters::*field) {
      const std::lock_guard held(counters_mutex_);
      ++(counters_.*field);
    };
    if (d.from != options_.controller) {
      count(&ClientCounters::foreign);
      continue;
    }
    auto reply = decode_reply(std::span(buffer.data(), d.size));
    if (!reply) {
      count(&ClientCounters::malformed);
      continue;
    }
    if (!check_reply_matches(request.header, reply->header)) {
      count(&ClientCounters::stale);
      continue;
    }
    count(&ClientCounters::replies);
    return std::optional<Timed<Reply>>(Timed<Reply>{std::move(reply).value(), sent, d.received});
  }
}

Result<Timed<Reply>> HsesClient::round_trip(Request request, int retries, bool command) {
  if (command) retries = 0;
  const std::lock_guard one_at_a_time(mutex_);
  int timeouts = 0, busy = 0;
  for (;;) {
    auto got = attempt(request);
    if (!got) return std::move(got).error();
    if (!*got) {
      {
        const std::lock_guard held(counters_mutex_);
        ++counters_.timeouts;
      }
      if (timeouts++ < retries) continue;
      return make_error(
          ErrorCode::timeout,
          !command ? fmt::format("{}: no reply from {} in {} attempt{} of {} ms",
                                 to_string(request.header.command), options_.controller.text(),
                                 retries + 1, retries == 0 ? "" : "s", options_.timeout.count())
                   : fmt::format("{}: no reply from {} within {} ms; the command is not confirmed "
                                 "(the controller may or may not have acted: read its status)",
                                 to_string(request.header.command), options_.controller.text(),
                                 options_.timeout.count()),
          "hses");
    }
    const ReplyHeader& h = (**got).value.header;
    if (h.status == status::error && is_busy(h.added_status) && busy++ < options_.busy_retries) {
      {
        const std::lock_guard held(counters_mutex_);
        ++counters_.busy;
      }
      std::this_thread::sleep_for(options_.busy_pause);
      continue;  // the controller did not act: sending again is safe, for commands too
    }
    return std::move(**got);
  }
}

}  // namespace seamtrack::yaskawa
