// Internal: waiting on one fd until a CLOCK_MONOTONIC deadline, shared by the channels.
#pragma once

#include <string_view>

#include "seamtrack/error.hpp"
#include "seamtrack/time.hpp"

namespace seamtrack::io::detail {

// Waits with ppoll (nanosecond timeout, EINTR resumes) until `fd` polls one of `events`, or hangs
// up or fails (the next I/O call tells which): true; false once `deadline` has passed. An error
// names `who` only if polling itself fails.
Result<bool> wait_until(int fd, short events, Timestamp deadline, std::string_view who);

}  // namespace seamtrack::io::detail
