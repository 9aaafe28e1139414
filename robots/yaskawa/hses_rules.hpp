// Internal: the building blocks of the request rules (check_request()) and of the reply parsers,
// shared by the message, move and plural sources.
#pragma once

#include <array>
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include <fmt/format.h>

#include "hses_messages.hpp"
#include "hses_move.hpp"
#include "hses_plural.hpp"

namespace seamtrack::yaskawa::rules {

// A request's message, or why a controller refuses it.
template <class T>
using Checked = std::variant<T, Refusal>;

inline Refusal refuse(std::uint16_t added_status, std::string message) {
  return Refusal{status::error, added_status, std::move(message)};
}

// The first refusal, or nullopt. (Every argument is evaluated; each is a cheap comparison.)
inline std::optional<Refusal> first_refusal(std::initializer_list<std::optional<Refusal>> checks) {
  for (const auto& c : checks)
    if (c) return c;
  return std::nullopt;
}

// Division 1 (E4A3) and the expected command (status 0x08).
std::optional<Refusal> expect_command(const Request& r, Command command);
// One of `services` (status 0x08); `services` is non-empty.
std::optional<Refusal> expect_service(const Request& r, std::initializer_list<Service> services);
// A001 unless `ok`; `rule` completes "instance = N: ...", e.g. "must be 1".
std::optional<Refusal> expect_instance(const Request& r, bool ok, std::string_view rule);
// One of `attributes` (A002).
std::optional<Refusal> expect_attribute(const Request& r,
                                        std::initializer_list<std::uint8_t> attributes);
// One of `sizes` bytes of data (B003).
std::optional<Refusal> expect_data_size(const Request& r, std::initializer_list<std::size_t> sizes);
// B004 unless `ok`: "<field> = <value>: <rule>".
std::optional<Refusal> expect_value(const Request& r, bool ok, std::string_view field,
                                    long long value, std::string_view rule);

// A position block of `size` bytes in a request: B003 for a size other than 44-52 (multiple of 4),
// B00C for an unknown data type.
std::optional<Refusal> check_position_block(const Request& r, std::span<const std::uint8_t> block);

// round(value × scale) as an i32 for the wire; fails, naming `field`, for a value that is not
// finite or does not fit in `unit`.
Result<std::int32_t> scaled_i32(double value, double scale, std::string_view field,
                                std::string_view unit);

// X, Y, Z in µm and Rx, Ry, Rz in 0.0001°, as in the position block and the move command.
Result<std::array<std::int32_t, 6>> pose_to_wire(const YaskawaPose& pose);
YaskawaPose pose_from_wire(std::span<const std::int32_t, 6> words);

// A string for a fixed-width field: at most `width` bytes and no NUL.
Status check_fixed_string(std::string_view text, std::size_t width, std::string_view field);

template <class T>
Result<T> to_result(Checked<T>&& checked) {
  if (auto* refusal = std::get_if<Refusal>(&checked)) return refusal->to_error();
  return std::get<T>(std::move(checked));
}

template <class T>
std::optional<Refusal> refusal_of(const Checked<T>& checked) {
  if (const auto* refusal = std::get_if<Refusal>(&checked)) return *refusal;
  return std::nullopt;
}

// A frame from the request header fields and the data, checked by check_request().
Result<Request> checked_request(Command command, std::uint16_t instance, std::uint8_t attribute,
                                Service service, std::vector<std::uint8_t> data = {});

// A reply's data part after reply_status(): an error when it is not `size` bytes.
Status expect_reply_size(const Reply& reply, std::size_t size, std::string_view what);
// reply_status(), then an empty data part (write and command replies).
Status expect_empty_reply(const Reply& reply, Command command);

// The request parsers behind check_request(), one per message.
Checked<CartesianMove> parse_cartesian_move(const Request& r);
Checked<PulseMove> parse_pulse_move(const Request& r);
Checked<PluralRead> parse_plural_read(const Request& r);
Checked<PluralWrite> parse_plural_write(const Request& r);

}  // namespace seamtrack::yaskawa::rules
