#include "fd_wait.hpp"

#include <poll.h>
#include <time.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

namespace seamtrack::io::detail {

Result<bool> wait_until(int fd, short events, Timestamp deadline, std::string_view who) {
  for (;;) {
    const Duration left = deadline - Timestamp::now();
    if (left.count() <= 0) return false;
    const timespec timeout{static_cast<time_t>(left.count() / 1'000'000'000),
                           static_cast<long>(left.count() % 1'000'000'000)};
    pollfd p{fd, events, 0};
    const int rc = ::ppoll(&p, 1, &timeout, nullptr);
    if (rc > 0) {
      if (p.revents & POLLNVAL)
        return make_error(ErrorCode::io, fmt::format("fd {} is not open", fd), std::string(who));
      return true;
    }
    if (rc < 0 && errno != EINTR)
      return make_error(ErrorCode::io, fmt::format("cannot poll: {}", std::strerror(errno)),
                        std::string(who));
  }
}

}  // namespace seamtrack::io::detail
