// A UDP socket for HSES: one socket sends and receives (the controller answers to the request's
// source address and port), receive waits on poll() until a deadline on CLOCK_MONOTONIC, and
// every datagram comes with its source so that foreign ones can be dropped.
#pragma once

#include <netinet/in.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "seamtrack/error.hpp"

namespace seamtrack::yaskawa {

// An IPv4 address and port.
struct Endpoint {
  std::uint32_t address = 0;  // host byte order
  std::uint16_t port = 0;
  [[nodiscard]] std::string text() const;  // "127.0.0.1:10040"
  friend bool operator==(const Endpoint&, const Endpoint&) = default;
};

// "127.0.0.1" or a host name, and a port; the error names what could not be resolved.
Result<Endpoint> resolve(const std::string& host, std::uint16_t port);

struct Received {
  std::size_t size = 0;  // bytes in the caller's buffer
  Endpoint from;
  std::chrono::steady_clock::time_point received;  // CLOCK_MONOTONIC
};

class UdpSocket {
 public:
  // A socket bound to `local` (port 0: any free port).
  static Result<UdpSocket> bind(const Endpoint& local);

  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;
  ~UdpSocket();

  [[nodiscard]] Endpoint local() const { return local_; }
  [[nodiscard]] int fd() const { return fd_; }

  Status send_to(const Endpoint& to, std::span<const std::uint8_t> bytes);
  // The next datagram into `buffer` (larger ones are cut to its size, reported by `size`), or
  // nullopt when none arrived before `deadline`. An error only for a broken socket.
  Result<std::optional<Received>> receive(std::span<std::uint8_t> buffer,
                                          std::chrono::steady_clock::time_point deadline);

 private:
  UdpSocket(int fd, Endpoint local) : fd_(fd), local_(local) {}
  int fd_ = -1;
  Endpoint local_;
};

}  // namespace seamtrack::yaskawa
