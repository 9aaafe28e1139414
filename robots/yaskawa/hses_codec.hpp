// The Yaskawa HSES protocol codec: pure functions from bytes to typed messages and back, for the
// yaskawa-hses robot link and the yrc-sim controller emulator. No sockets, no threads. See
// README.md.
#pragma once

#include "hses_codes.hpp"     // reply statuses and added statuses, with their messages
#include "hses_datagram.hpp"  // the 32-byte header, Request/Reply, validation order
#include "hses_messages.hpp"  // status, alarms, positions, variables, alarm reset, hold/servo, jobs
#include "hses_move.hpp"      // 0x8A, 0x8B
#include "hses_plural.hpp"    // 0x300-0x307
#include "hses_position.hpp"  // the position block, mm/deg at the edge
