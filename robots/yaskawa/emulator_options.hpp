// The options of the controller emulator (ControllerEmulator, yrc-sim): where it listens, how its
// network and timing behave, and the controller's state at start-up (docs/yaskawa.md, "Emulator
// rules").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "hses_datagram.hpp"
#include "seamtrack/error.hpp"

namespace seamtrack::yaskawa {

// The pendant's mode key.
enum class OperatingMode : std::uint8_t { teach, play };

// A job the controller has in memory. Starting it sets the running bit for `duration_s` (the
// emulator has no job interpreter: a job moves nothing).
struct EmulatedJob {
  std::string name;       // 1-32 bytes, no NUL; matched exactly by job select (0x87)
  double duration_s = 1;  // >= 0
};

struct EmulatorOptions {
  // -- network --
  std::string bind_address = "127.0.0.1";  // an IPv4 address
  std::uint16_t port =
      kRobotControlPort;  // 10040; 0: any free port (ControllerEmulator::endpoint())

  // -- timing and faults (drawn from one generator seeded with `seed`) --
  // Each reply waits a delay drawn uniformly from [min, max] ms: 15-20 ms is what a YRC1000 takes
  // (hses.md §4); 0 answers at once (fast tests). The request is executed halfway through the
  // delay, so a client that stamps a reply at its round trip's midpoint is right on average.
  double reply_delay_min_ms = 15;
  double reply_delay_max_ms = 20;
  double packet_loss = 0;    // probability that a request is dropped without a reply, [0, 1]
  double busy_fraction = 0;  // fraction of requests answered 0x1F / FFF6 unexecuted, [0, 1]
  std::uint64_t seed = 1;

  // -- the controller --
  std::size_t position_reply_size = 44;  // bytes of a 0x75 reply: 44 (6 axes, a YRC1000) or 52
  OperatingMode mode = OperatingMode::play;
  bool remote = true;    // command remote
  bool servo_on = true;  // servo power
  std::vector<EmulatedJob> jobs = {{"TEST", 1.0}};
  // A joint move (0x8A instance 1) is executed as a straight line; at 100 % it runs at this speed.
  double full_joint_speed_mm_s = 250;
  // The P variable the running weld job shifts its path by (as `SFTON P010 BF` would): a
  // base-frame write to it offsets the arm's path by its X, Y, Z from the next interpolation cycle
  // on (path correction for a seam tracker). -1: none.
  int shift_variable = 10;
  // The station S1, when the emulator is given one (a positioner, one rotary axis): its pulses
  // per degree (a controller parameter: encoder resolution times the gear ratio) and the speed
  // of a pulse move at 100 %.
  double station_pulses_per_deg = 1000;
  double station_full_speed_deg_s = 90;

  // ok, or one invalid_argument Error (source "EmulatorOptions") naming every broken field, its
  // value and the rule.
  [[nodiscard]] Status validate() const;
};

}  // namespace seamtrack::yaskawa
