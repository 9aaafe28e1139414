#include "hses_bench.hpp"

#include <array>
#include <chrono>
#include <thread>

#include "controller_emulator.hpp"
#include "emulated_arm.hpp"
#include "hses_client.hpp"

namespace seamtrack::yaskawa {
namespace {

using Clock = std::chrono::steady_clock;

// Calls work() until `seconds` have passed; the calls per second.
template <class Work>
Result<double> rate_of(double seconds, Work&& work) {
  long calls = 0;
  const Clock::time_point start = Clock::now();
  double elapsed = 0;
  do {
    if (Status s = work(); !s) return s.error();
    ++calls;
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds);
  return calls / elapsed;
}

constexpr PositionRead kRead{ControlGroup::robot, 1, PositionKind::cartesian};

}  // namespace

Result<HsesBenchResult> run_hses_bench(const HsesBenchOptions& options) {
  HsesBenchResult r;
  auto arm = StandaloneArm::create(StandaloneArm::default_options(), system_clock());
  if (!arm) return arm.error();

  // Ours: the real client against the real emulator.
  {
    EmulatorOptions e;
    e.port = 0;
    e.reply_delay_min_ms = e.reply_delay_max_ms = 0;
    auto emulator = ControllerEmulator::start(e, **arm);
    if (!emulator) return emulator.error();
    ClientOptions c;
    c.controller = (*emulator)->endpoint();
    auto client = HsesClient::open(c);
    if (!client) return client.error();
    auto rate = rate_of(options.seconds, [&]() -> Status {
      auto p = (*client)->read(kRead);
      return p ? Status{} : Status(p.error());
    });
    if (!rate) return rate.error();
    r.round_trips_per_s = *rate;
  }

  // The floor: the same datagram sizes echoed by a thread doing nothing else.
  {
    auto server = UdpSocket::bind({0x7F000001, 0});
    auto client = UdpSocket::bind({0x7F000001, 0});
    if (!server) return server.error();
    if (!client) return client.error();
    std::jthread echo([&](std::stop_token stop) {
      std::array<std::uint8_t, 600> buffer{};
      const std::array<std::uint8_t, kHeaderSize + 44> reply{};
      while (!stop.stop_requested()) {
        auto got = server->receive(buffer, Clock::now() + std::chrono::milliseconds(20));
        if (got && *got) (void)server->send_to((*got)->from, reply);
      }
    });
    const std::array<std::uint8_t, kHeaderSize> request{};
    std::array<std::uint8_t, 600> buffer{};
    auto rate = rate_of(options.seconds, [&]() -> Status {
      if (Status s = client->send_to(server->local(), request); !s) return s;
      auto got = client->receive(buffer, Clock::now() + std::chrono::seconds(1));
      if (!got) return got.error();
      if (!*got) return make_error(ErrorCode::timeout, "the echo did not answer");
      return {};
    });
    if (!rate) return rate.error();
    r.floor_round_trips_per_s = *rate;
  }
  r.floor_ratio = r.floor_round_trips_per_s / r.round_trips_per_s;

  // The client's work without a network: request encoded, the reply decoded, matched, parsed.
  {
    const Request request = to_request(kRead).value();
    const Reply reply = to_reply(request.header, Position{CartesianPosition{}}, 44).value();
    const Datagram reply_bytes = encode(reply).value();
    auto rate = rate_of(options.seconds, [&]() -> Status {
      auto out = encode(to_request(kRead).value());
      auto in = decode_reply(reply_bytes);
      if (!out || !in) return make_error(ErrorCode::internal, "codec failure");
      if (Status s = check_reply_matches(request.header, in->header); !s) return s;
      auto parsed = parse_reply(kRead, *in);
      return parsed ? Status{} : Status(parsed.error());
    });
    if (!rate) return rate.error();
    r.client_overhead_us = 1e6 / *rate;
  }
  return r;
}

}  // namespace seamtrack::yaskawa
