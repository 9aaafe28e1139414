// The plural commands 0x300-0x307: several consecutive I/O bytes, registers or variables in one
// datagram (reference: shared/reference/hses.md §3.5). Instance = the first element, attribute 0,
// service 0x33 (read) or 0x34 (write). Request data: u32 count, then for a write count × element.
// A read reply is the u32 count and the elements.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "hses_messages.hpp"

namespace seamtrack::yaskawa {

enum class PluralKind : std::uint16_t {  // the command number
  io = 0x300,          // I/O bytes of 8 signals; writes only to network inputs 2701-2956
  m_register = 0x301,  // writes only to 0-559
  b = 0x302,
  i = 0x303,
  d = 0x304,
  r = 0x305,
  s = 0x306,  // 16-byte strings
  p = 0x307,  // position variables, 52 bytes each
};

// The elements; the alternative follows the kind: io and b u8, m_register u16, i i16, d i32,
// r float32, s strings of at most 16 bytes, p positions.
using PluralValues =
    std::variant<std::vector<std::uint8_t>, std::vector<std::uint16_t>, std::vector<std::int16_t>,
                 std::vector<std::int32_t>, std::vector<float>, std::vector<std::string>,
                 std::vector<Position>>;

// The most elements one datagram holds (474 u8, 237 u16/i16, 118 i32/float, 29 strings, 9
// positions); io and b counts must be even as well.
std::uint32_t max_plural_count(PluralKind kind);

struct PluralRead {
  PluralKind kind = PluralKind::d;
  std::uint16_t first = 0;
  std::uint32_t count = 1;  // 1 to max_plural_count(kind)
};

struct PluralWrite {
  PluralKind kind = PluralKind::d;
  std::uint16_t first = 0;
  PluralValues values;  // the alternative of `kind`; its size is the count
};

Result<Request> to_request(const PluralRead& message);
Result<Request> to_request(const PluralWrite& message);
template <>
Result<PluralRead> parse_request(const Request&);
template <>
Result<PluralWrite> parse_request(const Request&);

// The read reply: u32 count and the elements.
Result<Reply> to_reply(const RequestHeader& request, const PluralValues& values);
// A write reply that echoes the count (S3's form); reply_to(request) is the empty one (S4's).
Reply plural_write_reply(const RequestHeader& request, std::uint32_t count);

// The elements, which must be as many as the request asked for.
Result<PluralValues> parse_reply(const PluralRead& request, const Reply& reply);
// Accepts both forms of write reply: empty, or the u32 count of elements written.
Status parse_reply(const PluralWrite& request, const Reply& reply);

}  // namespace seamtrack::yaskawa
