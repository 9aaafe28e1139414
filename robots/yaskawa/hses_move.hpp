// The move commands 0x8A (Cartesian target, 104 bytes) and 0x8B (pulse target, 88 bytes)
// (reference: shared/reference/hses.md §3.4). Both use Set_Attribute_All, attribute 1, and have an
// empty reply. A controller executes them only in remote and play mode with the servo ON.
#pragma once

#include <array>
#include <cstdint>

#include "hses_messages.hpp"
#include "seamtrack/pose.hpp"

namespace seamtrack::yaskawa {

// Word 3. The value is in % of the maximum (joint), mm/s (linear) or deg/s (angular); on the wire
// in 0.01 %, 0.1 mm/s and 0.1°/s.
enum class SpeedClass : std::uint32_t { joint = 0, linear = 1, angular = 2 };

struct MoveSpeed {
  SpeedClass speed_class = SpeedClass::linear;
  double value = 10;  // > 0; joint at most 100 %
};

// Word 5 of 0x8A. Not the P-variable frame codes: here 18 = user and 19 = tool (see README).
enum class MoveFrame : std::uint32_t { base = 16, robot = 17, user = 18, tool = 19 };

enum class CartesianMoveType : std::uint16_t {  // the instance
  joint_absolute = 1,
  linear_absolute = 2,
  linear_incremental = 3,
};

enum class PulseMoveType : std::uint16_t { joint_absolute = 1, linear_absolute = 2 };

// Exactly one of robot_group and station_group is set (B008 otherwise).
struct CartesianMove {
  CartesianMoveType type = CartesianMoveType::linear_absolute;
  std::uint32_t robot_group = 1;    // 1-8 = R1-R8, 0 = none
  std::uint32_t station_group = 0;  // 1-24 = S1-S24, 0 = none
  MoveSpeed speed;
  MoveFrame frame = MoveFrame::base;
  YaskawaPose target;      // mm and degrees (µm and 0.0001° on the wire)
  std::uint32_t form = 0;  // form bits (hses_position.hpp)
  std::uint32_t extended_form = 0;
  std::uint32_t tool = 0;                      // 0-63
  std::uint32_t user_frame = 0;                // 0-63
  std::array<std::int32_t, 3> base_axes{};     // pulses
  std::array<std::int32_t, 6> station_axes{};  // pulses
};

struct PulseMove {
  PulseMoveType type = PulseMoveType::joint_absolute;
  std::uint32_t robot_group = 1;
  std::uint32_t station_group = 0;
  MoveSpeed speed;
  std::array<std::int32_t, 8> robot_axes{};  // pulses
  std::uint32_t tool = 0;                    // 0-63
  std::array<std::int32_t, 3> base_axes{};
  std::array<std::int32_t, 6> station_axes{};
};

Result<Request> to_request(const CartesianMove& message);
Result<Request> to_request(const PulseMove& message);
template <>
Result<CartesianMove> parse_request(const Request&);
template <>
Result<PulseMove> parse_request(const Request&);
Status parse_reply(const CartesianMove& request, const Reply& reply);
Status parse_reply(const PulseMove& request, const Reply& reply);

}  // namespace seamtrack::yaskawa
