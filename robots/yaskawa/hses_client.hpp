// The client side of HSES (docs/yaskawa.md, "Client rules"): one request outstanding at a time,
// request IDs matched, stale, duplicate and foreign replies dropped, reads retried after a
// timeout, commands never re-sent blindly (a busy reply, which says the controller did nothing,
// is the only case a command is sent again).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>

#include "hses_codec.hpp"
#include "udp_socket.hpp"

namespace seamtrack::yaskawa {

struct ClientOptions {
  Endpoint controller;
  std::chrono::milliseconds timeout{200};  // per attempt
  int read_retries = 2;                    // further attempts of a read after a timeout
  int busy_retries = 5;                    // further attempts after a busy reply
  std::chrono::milliseconds busy_pause{10};
};

// What the client saw, for the log and the tests.
struct ClientCounters {
  std::uint64_t requests = 0;   // datagrams sent
  std::uint64_t replies = 0;    // matching replies received
  std::uint64_t timeouts = 0;   // attempts without a reply
  std::uint64_t busy = 0;       // busy replies (sent again)
  std::uint64_t stale = 0;      // replies to an earlier request (late or duplicated)
  std::uint64_t foreign = 0;    // datagrams from another address or port
  std::uint64_t malformed = 0;  // datagrams that are not HSES replies
};

// A reply with the times of its request and arrival (CLOCK_MONOTONIC).
template <class T>
struct Timed {
  T value;
  std::chrono::steady_clock::time_point sent, received;
  [[nodiscard]] std::chrono::steady_clock::time_point midpoint() const {
    return sent + (received - sent) / 2;
  }
};

class HsesClient {
 public:
  // Binds an ephemeral local port (on the loopback for a loopback controller).
  static Result<std::unique_ptr<HsesClient>> open(const ClientOptions& options);

  // A read (status, position, variables, alarms): retried after a timeout, `retries` times
  // (default: the options' read_retries; a pose stream takes none, as a late sample is worth
  // nothing). The parsed reply with the request's timing.
  template <class Message>
  auto read(const Message& message, std::optional<int> retries = std::nullopt) {
    using Parsed = decltype(parse_reply(message, std::declval<const Reply&>()));  // Result<T>
    using T = std::remove_cvref_t<decltype(std::declval<Parsed&>().value())>;
    using Out = Result<Timed<T>>;
    auto request = to_request(message);
    if (!request) return Out(std::move(request).error());
    auto reply = round_trip(std::move(*request), retries.value_or(options_.read_retries), false);
    if (!reply) return Out(std::move(reply).error());
    Parsed parsed = parse_reply(message, reply->value);
    if (!parsed) return Out(std::move(parsed).error());
    return Out(Timed<T>{std::move(parsed).value(), reply->sent, reply->received});
  }

  // A command (a move, hold, servo, job start, a write): sent once. A timeout is an error that
  // says the command is not confirmed; the caller confirms by reading the status.
  template <class Message>
  Status command(const Message& message) {
    auto request = to_request(message);
    if (!request) return std::move(request).error();
    auto reply = round_trip(std::move(*request), 0, true);
    if (!reply) return std::move(reply).error();
    return parse_reply(message, reply->value);
  }

  [[nodiscard]] ClientCounters counters() const;
  [[nodiscard]] const ClientOptions& options() const { return options_; }

  // The raw exchange: sends `request` with the next request ID until a matching reply arrives,
  // at most 1 + `retries` times after timeouts (a `command` is never retried: retries is 0).
  Result<Timed<Reply>> round_trip(Request request, int retries, bool command);

 private:
  HsesClient(const ClientOptions& options, UdpSocket socket)
      : options_(options), socket_(std::move(socket)) {}
  // One attempt: the matching reply, nullopt on timeout.
  Result<std::optional<Timed<Reply>>> attempt(Request& request);

  ClientOptions options_;
  std::mutex mutex_;  // one request outstanding
  UdpSocket socket_;
  std::uint8_t next_id_ = 0;
  ClientCounters counters_;
  mutable std::mutex counters_mutex_;
};

}  // namespace seamtrack::yaskawa
