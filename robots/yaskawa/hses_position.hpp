// The position block of the 0x75 reply, of P variables (0x7F, 0x307) (hses.md §3.2): 5 header words
// and up to 8 axes. Cartesian axes are µm and 0.0001° on the wire and mm and degrees here.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>
#include <vector>

#include "seamtrack/error.hpp"
#include "seamtrack/pose.hpp"

namespace seamtrack::yaskawa {

// 20 + 4 × axes: 44 bytes for 6 axes (a YRC1000's 0x75 reply), 52 for 8 (P variables).
inline constexpr std::size_t kPositionBlockSize = 52;
inline constexpr std::size_t kMinPositionBlockSize = 44;

// The data type of a Cartesian block (word 0; 0 is pulse). The 0x75 reply is always `base`.
// 18/19 follow the manual's transcription (S3) and S4: 18 = tool, 19 = user. Yaskawa's dissector
// (S1) has them the other way round, and the move command's frame codes (MoveFrame) are
// 18 = user, 19 = tool in every source: see README.
enum class CartesianFrame : std::uint32_t { base = 16, robot = 17, tool = 18, user = 19 };

// Form ("configuration") bits (word 1).
namespace form {
inline constexpr std::uint32_t back = 1u << 0;        // 0 = front
inline constexpr std::uint32_t lower_arm = 1u << 1;   // 0 = upper arm
inline constexpr std::uint32_t no_flip = 1u << 2;     // 0 = flip
inline constexpr std::uint32_t r_over_180 = 1u << 3;  // R >= 180°
inline constexpr std::uint32_t t_over_180 = 1u << 4;
inline constexpr std::uint32_t s_over_180 = 1u << 5;
inline constexpr std::uint32_t redundant_back = 1u << 6;
inline constexpr std::uint32_t from_stored_form = 1u << 7;  // 0 = IK from the previous step
}  // namespace form

// Extended form bits (word 4).
namespace extended_form {
inline constexpr std::uint32_t l_over_180 = 1u << 0;
inline constexpr std::uint32_t u_over_180 = 1u << 1;
inline constexpr std::uint32_t b_over_180 = 1u << 2;
inline constexpr std::uint32_t e_over_180 = 1u << 3;
inline constexpr std::uint32_t w_over_180 = 1u << 4;
}  // namespace extended_form

struct PulsePosition {
  std::array<std::int32_t, 8> axes{};  // pulses; 0 for axes the robot does not have
  std::uint32_t form = 0;
  std::uint32_t extended_form = 0;
  std::uint32_t tool = 0;
  std::uint32_t user_frame = 0;
  bool operator==(const PulsePosition&) const = default;
};

struct CartesianPosition {
  CartesianFrame frame = CartesianFrame::base;
  YaskawaPose pose;   // X, Y, Z in mm, Rx, Ry, Rz in degrees (µm and 0.0001° on the wire)
  double re_deg = 0;  // axis 7, the elbow angle of 7-axis robots; 0 if absent
  std::uint32_t form = 0;
  std::uint32_t extended_form = 0;
  std::uint32_t tool = 0;
  std::uint32_t user_frame = 0;
};

using Position = std::variant<PulsePosition, CartesianPosition>;

// The block in `size` bytes: 44, 48 or 52 (6, 7 or 8 axes). Fails for another size, for an axis
// that would be cut off while not 0, and for a Cartesian value that is not finite or does not fit
// an i32 in µm or 0.0001°. Values are rounded to the nearest µm and 0.0001°. Axis 8 of a Cartesian
// block has no meaning in the tables and is written 0.
Result<std::vector<std::uint8_t>> encode_position_block(const Position& position,
                                                        std::size_t size = kPositionBlockSize);
// A block of 44, 48 or 52 bytes; data type 0 gives a PulsePosition, 16-19 a CartesianPosition.
Result<Position> decode_position_block(std::span<const std::uint8_t> block);

// Wire units: mm ⟷ µm, degrees ⟷ 0.0001°. The to-wire direction fails for values that are not
// finite or do not fit an i32, naming `field`.
Result<std::int32_t> micrometres(double mm, std::string_view field);
Result<std::int32_t> ten_thousandths_deg(double deg, std::string_view field);
constexpr double millimetres(std::int32_t um) {
  return um / 1000.0;
}
constexpr double degrees(std::int32_t ten_thousandths) {
  return ten_thousandths / 10000.0;
}

}  // namespace seamtrack::yaskawa
