#include "hses_codes.hpp"

#include <array>

#include <fmt/format.h>

namespace seamtrack::yaskawa {
namespace {

struct AddedStatusEntry {
  std::uint16_t first, last;  // one code (first == last) or a range the tables give as one line
  std::string_view message;
};

// hses.md §2.2, in its order. A code listed on its own comes before the range that contains it, so
// that the first match is the most specific.
constexpr std::array kAddedStatuses = std::to_array<AddedStatusEntry>({
    {0x1010, 0x1010, "command error"},
    {0x1011, 0x1011, "wrong number of command operands"},
    {0x1012, 0x1012, "command operand out of range"},
    {0x1013, 0x1013, "command operand length error"},
    {0x1020, 0x1020, "disk full of files"},
    {0x2010, 0x2010, "manipulator operating"},
    {0x2020, 0x2020, "hold by the programming pendant"},
    {0x2030, 0x2030, "hold by the playback panel"},
    {0x2040, 0x2040, "external hold"},
    {0x2050, 0x2050, "hold by command"},
    {0x2060, 0x2060, "an error or alarm is occurring: reset it first"},
    {0x2070, 0x2070, "servo is OFF: turn the servo power on first"},
    {0x2080, 0x2080, "incorrect mode (teach/play) for this command"},
    {0x2090, 0x2090, "the file is being accessed by another function"},
    {0x2100, 0x2100, "command remote is not set: switch the controller to remote"},
    {0x2110, 0x2110, "this data cannot be accessed"},
    {0x2120, 0x2120, "this data cannot be loaded"},
    {0x2130, 0x2130, "editing in progress"},
    {0x2150, 0x2150, "the coordinate-conversion function is running"},
    {0x3010, 0x3010, "turn ON the servo power"},
    {0x3040, 0x3040, "do home positioning"},
    {0x3050, 0x3050, "confirm positions"},
    {0x3070, 0x3070, "current value not made"},
    {0x3220, 0x3220, "panel lock: mode/cycle prohibit signal is ON"},
    {0x3230, 0x3230, "panel lock: start prohibit signal is ON"},
    {0x3350, 0x3350, "user coordinate is not taught"},
    {0x3360, 0x3360, "user coordinate is destroyed"},
    {0x3370, 0x3370, "incorrect control group"},
    {0x3380, 0x3380, "incorrect base-axis data"},
    {0x3390, 0x3420, "relative-job conversion or master-job call prohibited"},
    {0x3430, 0x3430, "robot calibration data not defined"},
    {0x3450, 0x3450, "servo power cannot be turned ON"},
    {0x3460, 0x3460, "coordinate system cannot be set"},
    {0x4010, 0x4010, "memory full (job memory)"},
    {0x4012, 0x4012, "memory full (position-data memory)"},
    {0x4020, 0x4020, "job editing prohibited"},
    {0x4030, 0x4030, "a job with the same name exists"},
    {0x4040, 0x4040, "no such job"},
    {0x4060, 0x4060, "set an execution job (select a job first)"},
    {0x4120, 0x4120, "position data destroyed"},
    {0x4130, 0x4130, "position data does not exist"},
    {0x4140, 0x4140, "incorrect position-variable type"},
    {0x4150, 0x4150, "END instruction in a job that is not a master job"},
    {0x4170, 0x4170, "instruction data destroyed"},
    {0x4190, 0x4190, "invalid character in the job name"},
    {0x4200, 0x4200, "invalid character in the label name"},
    {0x4230, 0x4230, "invalid instruction for this system"},
    {0x4420, 0x4420, "job conversion error"},
    {0x4430, 0x4430, "job conversion error"},
    {0x4480, 0x4480, "job conversion error"},
    {0x4490, 0x4490, "job conversion error"},
    {0x5200, 0x5200, "data range over (job or file data)"},
    {0x5110, 0x5480, "syntax or format error in job or file data"},
    {0x6010, 0x6010, "robot or station operating"},
    {0x6010, 0x6140, "device or backup error"},
    {0xA000, 0xA000, "undefined command"},
    {0xA001, 0xA001, "instance error: the instance does not exist for this command"},
    {0xA002, 0xA002, "attribute error: the attribute does not exist for this command"},
    {0xA100, 0xA100, "reply data-part size error (hardware limit)"},
    {0xA101, 0xA101, "reply data-part size error (software limit)"},
    {0xB001, 0xB001, "undefined position variable"},
    {0xB002, 0xB002, "data use prohibited"},
    {0xB003, 0xB003, "requested data-size error"},
    {0xB004, 0xB004, "data out of range"},
    {0xB005, 0xB005, "data undefined"},
    {0xB006, 0xB006, "application not registered"},
    {0xB007, 0xB007, "type not registered"},
    {0xB008, 0xB008, "control-group setting error (e.g. robot and station both set in a move)"},
    {0xB009, 0xB009, "speed setting error"},
    {0xB00A, 0xB00A, "operating speed not set"},
    {0xB00B, 0xB00B, "coordinate-system setting error"},
    {0xB00C, 0xB00C, "type setting error"},
    {0xB00D, 0xB00D, "tool-number setting error"},
    {0xB00E, 0xB00E, "user-frame-number setting error"},
    {0xC001, 0xC001, "system error"},
    {0xC002, 0xC002, "system error"},
    {0xC003, 0xC003, "system error"},
    {0xC800, 0xC800, "system error"},
    {0xCFFF, 0xCFFF, "other error"},
    {0xD8F1, 0xD8F1, "busy: another command is being processed; send it again later"},
    {0xE444, 0xE444, "busy: another command is being processed; send it again later"},
    {0xD8FA, 0xD8FA, "transmission exclusive error (busy or semaphore); send it again later"},
    {0xFFF6, 0xFFF6, "too many requests (busy); send one request at a time"},
    {0xFFFE, 0xFFFE, "remote mode detected; communication disconnected"},
    {0xE24F, 0xE24F, "system-backup error"},
    {0xE250, 0xE250, "system-backup error"},
    {0xE28B, 0xE28B, "disconnected after a receive timeout"},
    {0xE28C, 0xE28C, "file error"},
    {0xE29C, 0xE29C, "file error"},
    {0xE2A0, 0xE2A0, "file error"},
    {0xE2A7, 0xE2A7, "file error"},
    {0xE2AF, 0xE2AF, "file error"},
    {0xE2B1, 0xE2B1, "file error"},
    {0xE2B2, 0xE2B2, "file transfer while remote is OFF"},
    {0xE2B3, 0xE2B3, "file not found"},
    {0xE2B4, 0xE2B4, "file error"},
    {0xE49D, 0xE49D, "format error: data size 0"},
    {0xE49E, 0xE49E, "format error: frame size over (a datagram is at most 511 bytes)"},
    {0xE49F, 0xE49F, "format error: frame size 0"},
    {0xE4A1, 0xE4A1, "format error: block number"},
    {0xE4A2, 0xE4A2, "format error: ACK"},
    {0xE4A3, 0xE4A3, "format error: processing division"},
    {0xE4A4, 0xE4A4, "format error: access level"},
    {0xE4A5, 0xE4A5, "format error: header size"},
    {0xE4A6, 0xE4A6, "format error: identifier (must be \"YERC\")"},
    {0xE4A7, 0xE4A7, "format error: the request's data size differs from the received frame"},
    {0xE289, 0xE2B0, "system error"},
    {0xE4A8, 0xE4A9, "system error"},
    {0xFFF0, 0xFFF8, "system error"},
});

const AddedStatusEntry* find_added_status(std::uint16_t code) noexcept {
  for (const AddedStatusEntry& e : kAddedStatuses)
    if (code >= e.first && code <= e.last) return &e;
  return nullptr;
}

}  // namespace

std::string_view status_message(std::uint8_t status) noexcept {
  switch (status) {
    case status::normal:
      return "normal reply";
    case status::command_not_defined:
      return "the requested command (or its service) is not defined";
    case status::invalid_element:
      return "invalid element number";
    case status::error:
      return "error: details in the added status";
    case status::no_such_instance:
      return "the requested instance does not exist for this command";
  }
  return "unknown status";
}

std::string_view added_status_message(std::uint16_t code) noexcept {
  const AddedStatusEntry* e = find_added_status(code);
  return e ? e->message : "unknown added status (not in the HSES tables)";
}

bool is_known_added_status(std::uint16_t code) noexcept {
  return find_added_status(code) != nullptr;
}

bool is_busy(std::uint16_t code) noexcept {
  return code == added_status::busy || code == added_status::busy_other_command ||
         code == added_status::transmission_exclusive || code == added_status::too_many_requests;
}

std::string describe_reply_status(std::uint8_t status, std::uint16_t added_status) {
  if (status == status::error)
    return fmt::format("status 0x{:02X}, added status 0x{:04X} ({})", status, added_status,
                       added_status_message(added_status));
  return fmt::format("status 0x{:02X} ({})", status, status_message(status));
}

ErrorCode error_code_for(std::uint8_t status, std::uint16_t added_status) noexcept {
  if (status != status::error) return ErrorCode::invalid_argument;
  if (is_busy(added_status)) return ErrorCode::unavailable;
  if (added_status >= 0x2000 && added_status <= 0x3FFF) return ErrorCode::invalid_state;
  switch (added_status) {
    case 0x4040:
    case 0x4130:
    case added_status::undefined_position_variable:
    case 0xB005:
      return ErrorCode::not_found;
  }
  if ((added_status >= 0x1000 && added_status <= 0x1FFF) ||
      (added_status >= 0x4000 && added_status <= 0x5FFF) ||
      (added_status >= 0xA000 && added_status <= 0xBFFF))
    return ErrorCode::invalid_argument;
  return ErrorCode::io;
}

}  // namespace seamtrack::yaskawa
