// The reply status and added-status codes of HSES (reference: shared/reference/hses.md §2.1, §2.2)
// and what each means. The tables write added statuses as four hex digits ("A001", "2070"); they
// are u16 values, so 2070 is 0x2070.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "seamtrack/error.hpp"

namespace seamtrack::yaskawa {

// Reply status (byte 25 of a reply).
namespace status {
inline constexpr std::uint8_t normal = 0x00;
inline constexpr std::uint8_t command_not_defined = 0x08;  // also: service not defined for it
inline constexpr std::uint8_t invalid_element = 0x09;
inline constexpr std::uint8_t error = 0x1F;  // details in the added status
inline constexpr std::uint8_t no_such_instance = 0x28;
}  // namespace status

// The added statuses this codec's rules answer with, the busy ones a client retries on, and the
// state refusals of a controller (the emulator's).
namespace added_status {
inline constexpr std::uint16_t manipulator_operating = 0x2010;
inline constexpr std::uint16_t hold_by_command = 0x2050;
inline constexpr std::uint16_t alarm_occurring = 0x2060;  // error or alarm occurring
inline constexpr std::uint16_t servo_off = 0x2070;
inline constexpr std::uint16_t incorrect_mode = 0x2080;
inline constexpr std::uint16_t remote_not_set = 0x2100;
inline constexpr std::uint16_t user_coordinate_not_taught = 0x3350;
inline constexpr std::uint16_t incorrect_control_group = 0x3370;
inline constexpr std::uint16_t servo_cannot_turn_on = 0x3450;
inline constexpr std::uint16_t no_such_job = 0x4040;
inline constexpr std::uint16_t set_execution_job = 0x4060;
inline constexpr std::uint16_t undefined_command = 0xA000;
inline constexpr std::uint16_t instance_error = 0xA001;
inline constexpr std::uint16_t attribute_error = 0xA002;
inline constexpr std::uint16_t undefined_position_variable = 0xB001;
inline constexpr std::uint16_t data_size_error = 0xB003;
inline constexpr std::uint16_t data_out_of_range = 0xB004;
inline constexpr std::uint16_t control_group_error = 0xB008;
inline constexpr std::uint16_t speed_error = 0xB009;
inline constexpr std::uint16_t coordinate_system_error = 0xB00B;
inline constexpr std::uint16_t type_error = 0xB00C;
inline constexpr std::uint16_t tool_number_error = 0xB00D;
inline constexpr std::uint16_t user_number_error = 0xB00E;
inline constexpr std::uint16_t busy = 0xD8F1;
inline constexpr std::uint16_t busy_other_command = 0xE444;
inline constexpr std::uint16_t transmission_exclusive = 0xD8FA;
inline constexpr std::uint16_t too_many_requests = 0xFFF6;
inline constexpr std::uint16_t data_size_zero = 0xE49D;
inline constexpr std::uint16_t frame_size_over = 0xE49E;
inline constexpr std::uint16_t frame_size_zero = 0xE49F;
inline constexpr std::uint16_t block_number_error = 0xE4A1;
inline constexpr std::uint16_t ack_error = 0xE4A2;
inline constexpr std::uint16_t division_error = 0xE4A3;
inline constexpr std::uint16_t header_size_error = 0xE4A5;
inline constexpr std::uint16_t identifier_error = 0xE4A6;
inline constexpr std::uint16_t size_mismatch = 0xE4A7;
}  // namespace added_status

// What a reply status means, e.g. "the requested instance does not exist for this command"; a
// status not in the tables gives "unknown status".
std::string_view status_message(std::uint8_t status) noexcept;

// What an added status means, e.g. 0xA001 → "instance error: the instance does not exist for this
// command". Every code of the tables has a message; codes the tables give only as a range
// (5110–5480) have the range's. A code not in the tables gives "unknown added status (not in the
// HSES tables)".
std::string_view added_status_message(std::uint16_t code) noexcept;

// True for an added status listed in the tables at all (exactly or in a range).
bool is_known_added_status(std::uint16_t code) noexcept;

// Busy replies (D8F1, E444, D8FA, FFF6): another command is being processed, or too many requests.
// The request was not executed and may be sent again.
bool is_busy(std::uint16_t code) noexcept;

// "status 0x1F, added status 0xA001 (instance error: ...)", or "status 0x08 (...)" without one.
std::string describe_reply_status(std::uint8_t status, std::uint16_t added_status);

// The SDK error category of a refusal: busy → unavailable; hold, servo, mode, remote
// (0x2000-0x3FFF) → invalid_state; no such job, undefined position data (4040, 4130, B001, B005) →
// not_found; command, instance, attribute, data and setting errors → invalid_argument; system and
// file errors → io.
ErrorCode error_code_for(std::uint8_t status, std::uint16_t added_status) noexcept;

}  // namespace seamtrack::yaskawa
