#include "hses_plural.hpp"

#include <fmt/format.h>

#include "hses_rules.hpp"
#include "little_endian.hpp"

namespace seamtrack::yaskawa {

using rules::Checked;
using rules::first_refusal;
using rules::refuse;

namespace {

constexpr std::size_t kCountSize = 4;
constexpr std::size_t kStringWidth = 16;

struct KindInfo {
  std::size_t element_size;
  std::size_t alternative;  // of PluralValues
  bool even;                // the count must be even
  std::uint32_t writable_first, writable_last;
};

constexpr std::uint32_t kAnywhere = 0xFFFF;

KindInfo info(PluralKind kind) {
  switch (kind) {
    case PluralKind::io:
      return {1, 0, true, 2701, 2956};
    case PluralKind::m_register:
      return {2, 1, false, 0, 559};
    case PluralKind::b:
      return {1, 0, true, 0, kAnywhere};
    case PluralKind::i:
      return {2, 2, false, 0, kAnywhere};
    case PluralKind::d:
      return {4, 3, false, 0, kAnywhere};
    case PluralKind::r:
      return {4, 4, false, 0, kAnywhere};
    case PluralKind::s:
      return {kStringWidth, 5, false, 0, kAnywhere};
    case PluralKind::p:
      return {kPositionBlockSize, 6, false, 0, kAnywhere};
  }
  return {1, 0, false, 0, kAnywhere};
}

std::optional<PluralKind> plural_kind_of(Command c) {
  const auto n = static_cast<std::uint16_t>(c);
  if (n < static_cast<std::uint16_t>(PluralKind::io) ||
      n > static_cast<std::uint16_t>(PluralKind::p))
    return std::nullopt;
  return static_cast<PluralKind>(n);
}

std::uint32_t value_count(const PluralValues& values) {
  return static_cast<std::uint32_t>(std::visit([](const auto& v) { return v.size(); }, values));
}

// Why `count` elements of `kind` do not fit one datagram, or an empty string.
std::string count_problem(PluralKind kind, std::uint32_t count) {
  const std::uint32_t max = max_plural_count(kind);
  if (count < 1 || count > max) return fmt::format("count = {}: must be 1-{}", count, max);
  if (info(kind).even && count % 2 != 0)
    return fmt::format("count = {}: must be even (read or write one more)", count);
  return {};
}

// The elements after the count; `data` has count × element size bytes and, for positions, blocks
// of a valid type.
Result<PluralValues> read_values(PluralKind kind, std::span<const std::uint8_t> data,
                                 std::uint32_t count) {
  ByteReader in(data);
  const auto read_all = [&](auto read_one) {
    std::vector<decltype(read_one())> out;
    out.reserve(count);
    for (std::uint32_t n = 0; n < count; ++n) out.push_back(read_one());
    return out;
  };
  PluralValues values;
  switch (kind) {
    case PluralKind::io:
    case PluralKind::b:
      values = read_all([&] { return in.u8(); });
      break;
    case PluralKind::m_register:
      values = read_all([&] { return in.u16(); });
      break;
    case PluralKind::i:
      values = read_all([&] { return in.i16(); });
      break;
    case PluralKind::d:
      values = read_all([&] { return in.i32(); });
      break;
    case PluralKind::r:
      values = read_all([&] { return in.f32(); });
      break;
    case PluralKind::s:
      values = read_all([&] { return in.fixed_string(kStringWidth); });
      break;
    case PluralKind::p: {
      std::vector<Position> positions;
      for (std::uint32_t n = 0; n < count; ++n) {
        auto p = decode_position_block(data.subspan(n * kPositionBlockSize, kPositionBlockSize));
        if (!p)
          return make_error(ErrorCode::invalid_argument,
                            fmt::format("position {}: {}", n + 1, p.error().message), "hses");
        positions.push_back(std::move(*p));
      }
      values = std::move(positions);
      break;
    }
  }
  if (!in.ok()) return make_error(ErrorCode::internal, "plural data read past its end", "hses");
  return values;
}

Result<std::vector<std::uint8_t>> write_values(const PluralValues& values) {
  std::vector<std::uint8_t> data;
  ByteWriter out(data);
  out.u32(value_count(values));
  Status status;
  std::visit(
      [&](const auto& v) {
        using E = typename std::decay_t<decltype(v)>::value_type;
        for (const E& e : v) {
          if constexpr (std::is_same_v<E, std::uint8_t>) out.u8(e);
          if constexpr (std::is_same_v<E, std::uint16_t>) out.u16(e);
          if constexpr (std::is_same_v<E, std::int16_t>) out.i16(e);
          if constexpr (std::is_same_v<E, std::int32_t>) out.i32(e);
          if constexpr (std::is_same_v<E, float>) out.f32(e);
          if constexpr (std::is_same_v<E, std::string>) {
            if (status) status = rules::check_fixed_string(e, kStringWidth, "S variable");
            out.fixed_string(e, kStringWidth);
          }
          if constexpr (std::is_same_v<E, Position>) {
            auto block = encode_position_block(e);
            if (!block) {
              if (status) status = std::move(block).error();
              continue;
            }
            out.bytes(*block);
          }
        }
      },
      values);
  if (!status) return std::move(status).error();
  return data;
}

std::optional<Refusal> expect_plural_command(const Request& r, std::optional<PluralKind> kind) {
  if (kind) return rules::expect_command(r, r.header.command);
  return Refusal{
      status::command_not_defined, 0,
      fmt::format("{}: expected a plural command (0x300-0x307)", to_string(r.header.command))};
}

std::optional<Refusal> expect_count(const Request& r, PluralKind kind, std::uint32_t count) {
  const std::string problem = count_problem(kind, count);
  if (problem.empty()) return std::nullopt;
  return refuse(added_status::data_size_error,
                fmt::format("{}: {}", to_string(r.header.command), problem));
}

}  // namespace

std::uint32_t max_plural_count(PluralKind kind) {
  const std::size_t element = info(kind).element_size;
  std::uint32_t max = static_cast<std::uint32_t>((kMaxDataSize - kCountSize) / element);
  if (info(kind).even) max -= max % 2;
  return max;
}

namespace rules {

Checked<PluralRead> parse_plural_read(const Request& r) {
  const auto kind = plural_kind_of(r.header.command);
  if (auto refusal =
          first_refusal({expect_plural_command(r, kind), expect_service(r, {Service::read_plural}),
                         expect_attribute(r, {0}), expect_data_size(r, {kCountSize})}))
    return *refusal;
  const std::uint32_t count = ByteReader(r.data).u32();
  if (auto refusal = expect_count(r, *kind, count)) return *refusal;
  return PluralRead{*kind, r.header.instance, count};
}

Checked<PluralWrite> parse_plural_write(const Request& r) {
  const auto kind = plural_kind_of(r.header.command);
  if (auto refusal =
          first_refusal({expect_plural_command(r, kind), expect_service(r, {Service::write_plural}),
                         expect_attribute(r, {0})}))
    return *refusal;
  if (r.data.size() < kCountSize)
    return refuse(added_status::data_size_error,
                  fmt::format("{}: data part = {} bytes: must start with a u32 count",
                              to_string(r.header.command), r.data.size()));
  const std::uint32_t count = ByteReader(r.data).u32();
  if (auto refusal = expect_count(r, *kind, count)) return *refusal;
  const KindInfo k = info(*kind);
  if (auto refusal = expect_data_size(r, {kCountSize + count * k.element_size})) return *refusal;

  const std::uint32_t first = r.header.instance, last = first + count - 1;
  if (first < k.writable_first || last > k.writable_last)
    return refuse(
        added_status::instance_error,
        fmt::format("{}: elements {}-{}: only {}-{} are writable", to_string(r.header.command),
                    first, last, k.writable_first, k.writable_last));
  const auto elements = std::span(r.data).subspan(kCountSize);
  if (*kind == PluralKind::p)
    for (std::uint32_t n = 0; n < count; ++n)
      if (auto refusal =
              check_position_block(r, elements.subspan(n * kPositionBlockSize, kPositionBlockSize)))
        return *refusal;
  return PluralWrite{*kind, r.header.instance, read_values(*kind, elements, count).value()};
}

}  // namespace rules

Result<Request> to_request(const PluralRead& m) {
  std::vector<std::uint8_t> data;
  ByteWriter(data).u32(m.count);
  return rules::checked_request(static_cast<Command>(m.kind), m.first, 0, Service::read_plural,
                                std::move(data));
}

Result<Request> to_request(const PluralWrite& m) {
  const std::string what = to_string(static_cast<Command>(m.kind));
  if (m.values.index() != info(m.kind).alternative)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{}: the values are of another kind's element type", what),
                      "hses");
  auto data = write_values(m.values);
  if (!data) return std::move(data).error();
  return rules::checked_request(static_cast<Command>(m.kind), m.first, 0, Service::write_plural,
                                std::move(*data));
}

template <>
Result<PluralRead> parse_request(const Request& r) {
  return rules::to_result(rules::parse_plural_read(r));
}
template <>
Result<PluralWrite> parse_request(const Request& r) {
  return rules::to_result(rules::parse_plural_write(r));
}

Result<Reply> to_reply(const RequestHeader& request, const PluralValues& values) {
  auto data = write_values(values);
  if (!data) return std::move(data).error();
  if (data->size() > kMaxDataSize)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("plural reply of {} elements: {} bytes, more than one datagram's "
                                  "{}",
                                  value_count(values), data->size(), kMaxDataSize),
                      "hses");
  return reply_to(request, std::move(*data));
}

Reply plural_write_reply(const RequestHeader& request, std::uint32_t count) {
  std::vector<std::uint8_t> data;
  ByteWriter(data).u32(count);
  return reply_to(request, std::move(data));
}

Result<PluralValues> parse_reply(const PluralRead& request, const Reply& reply) {
  const std::string what = to_string(static_cast<Command>(request.kind));
  if (Status s = reply_status(reply.header, what); !s) return std::move(s).error();
  const std::size_t element = info(request.kind).element_size;
  if (Status s = rules::expect_reply_size(reply, kCountSize + request.count * element, what); !s)
    return std::move(s).error();
  const std::uint32_t count = ByteReader(reply.data).u32();
  if (count != request.count)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("{} reply: count = {}: the request asked for {}", what, count, request.count),
        "hses");
  auto values = read_values(request.kind, std::span(reply.data).subspan(kCountSize), count);
  if (!values)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{} reply: {}", what, values.error().message), "hses");
  return values;
}

Status parse_reply(const PluralWrite& request, const Reply& reply) {
  const std::string what = to_string(static_cast<Command>(request.kind));
  if (Status s = reply_status(reply.header, what); !s) return s;
  if (reply.data.empty()) return {};
  if (Status s = rules::expect_reply_size(reply, kCountSize, what); !s)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{} reply: data part = {} bytes: must be empty or a u32 count",
                                  what, reply.data.size()),
                      "hses");
  const std::uint32_t count = ByteReader(reply.data).u32();
  if (count != value_count(request.values))
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{} reply: count = {}: {} were written", what, count,
                                  value_count(request.values)),
                      "hses");
  return {};
}

}  // namespace seamtrack::yaskawa
