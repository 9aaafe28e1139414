// `seamtrack bench hses`: the client against the controller emulator on the loopback with no
// reply delay, beside the floor (a bare UDP echo of the same size on the same loopback), and the
// client's own work per request (encode, decode, match, parse) without a network.
#pragma once

#include "seamtrack/error.hpp"

namespace seamtrack::yaskawa {

struct HsesBenchOptions {
  double seconds = 1.0;  // per measurement
};

struct HsesBenchResult {
  double round_trips_per_s = 0;        // 0x75 Cartesian position reads, client + emulator
  double floor_round_trips_per_s = 0;  // a 32-byte request, a 76-byte reply, echoed
  double floor_ratio = 0;              // floor rate / ours: what the protocol code costs
  double client_overhead_us = 0;       // the client's share of one read, no network
};

Result<HsesBenchResult> run_hses_bench(const HsesBenchOptions& options);

}  // namespace seamtrack::yaskawa
