#include "udp_socket.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include <fmt/format.h>

namespace seamtrack::yaskawa {
namespace {

Error system_error(std::string_view what) {
  return make_error(ErrorCode::io, fmt::format("{}: {}", what, std::strerror(errno)));
}

sockaddr_in to_sockaddr(const Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(e.address);
  a.sin_port = htons(e.port);
  return a;
}

Endpoint from_sockaddr(const sockaddr_in& a) {
  return {ntohl(a.sin_addr.s_addr), ntohs(a.sin_port)};
}

}  // namespace

std::string Endpoint::text() const {
  return fmt::format("{}.{}.{}.{}:{}", address >> 24, (address >> 16) & 0xFF, (address >> 8) & 0xFF,
                     address & 0xFF, port);
}

Result<Endpoint> resolve(const std::string& host, std::uint16_t port) {
  in_addr numeric{};
  if (inet_pton(AF_INET, host.c_str(), &numeric) == 1) return Endpoint{ntohl(numeric.s_addr), port};
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &found); rc != 0 || !found)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("cannot resolve the controller's address `{}`: {}", host,
                                  rc != 0 ? gai_strerror(rc) : "no IPv4 address"));
  const auto* a = reinterpret_cast<const sockaddr_in*>(found->ai_addr);
  Endpoint e{ntohl(a->sin_addr.s_addr), port};
  freeaddrinfo(found);
  return e;
}

Result<UdpSocket> UdpSocket::bind(const Endpoint& local) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return system_error("cannot open a UDP socket");
  const sockaddr_in a = to_sockaddr(local);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    Error e = system_error(fmt::format("cannot bind UDP {}", local.text()));
    ::close(fd);
    return e;
  }
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &length);
  return UdpSocket(fd, from_sockaddr(bound));
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), local_(other.local_) {}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    local_ = other.local_;
  }
  return *this;
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

Status UdpSocket::send_to(const Endpoint& to, std::span<const std::uint8_t> bytes) {
  const sockaddr_in a = to_sockaddr(to);
  for (;;) {
    const ssize_t sent = ::sendto(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL,
                                  reinterpret_cast<const sockaddr*>(&a), sizeof a);
    if (sent == static_cast<ssize_t>(bytes.size())) return {};
    if (sent < 0 && errno == EINTR) continue;
    // A full send buffer on a datagram socket: the datagram is lost, as on the wire.
    if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return {};
    return system_error(fmt::format("cannot send to {}", to.text()));
  }
}

Result<std::optional<Received>> UdpSocket::receive(std::span<std::uint8_t> buffer,
                                                   std::chrono::steady_clock::time_point deadline) {
  using namespace std::chrono;
  for (;;) {
    sockaddr_in from{};
    socklen_t length = sizeof from;
    const ssize_t got = ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_TRUNC,
                                   reinterpret_cast<sockaddr*>(&from), &length);
    if (got >= 0) {
      Received d;
      d.size = std::min(static_cast<std::size_t>(got), buffer.size());
      d.from = from_sockaddr(from);
      d.received = steady_clock::now();
      return std::optional<Received>(d);
    }
    if (errno == EINTR) continue;
    // ECONNREFUSED: an ICMP port-unreachable for an earlier send (no one listens yet); the
    // datagram is lost, the socket is fine.
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != ECONNREFUSED)
      return system_error("cannot receive");
    const auto left = duration_cast<milliseconds>(deadline - steady_clock::now());
    if (left.count() < 0) return std::optional<Received>();
    pollfd p{fd_, POLLIN, 0};
    // Rounded up, so that a deadline 0.3 ms away is waited for, not spun on.
    const int rc = ::poll(&p, 1, static_cast<int>(left.count()) + 1);
    if (rc < 0 && errno != EINTR) return system_error("cannot wait for a datagram");
    if (rc == 0 && steady_clock::now() >= deadline) return std::optional<Received>();
  }
}

}  // namespace seamtrack::yaskawa
