#include "hses_datagram.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include <fmt/format.h>

#include "hses_rules.hpp"
#include "little_endian.hpp"

namespace seamtrack::yaskawa {

using rules::refuse;

namespace {

constexpr std::array<std::uint8_t, 4> kIdentifier = {'Y', 'E', 'R', 'C'};
constexpr std::uint8_t kReservedByte = 3;
constexpr std::string_view kReservedText = "99999999";

// "59 45 52 58 ("YERX")": the bytes, and those that are printable as text.
std::string quote_bytes(std::span<const std::uint8_t> bytes) {
  std::string hex, text;
  for (std::uint8_t b : bytes) {
    hex += fmt::format("{}{:02X}", hex.empty() ? "" : " ", b);
    text += (b >= 0x20 && b < 0x7F) ? static_cast<char>(b) : '.';
  }
  return fmt::format("{} (\"{}\")", hex, text);
}

// Steps 1-8 of the validation order (hses_datagram.hpp).
std::optional<Refusal> check_header(std::span<const std::uint8_t> d, bool reply) {
  if (d.empty()) return refuse(added_status::frame_size_zero, "the datagram is empty");
  if (d.size() > kMaxDatagramSize)
    return refuse(added_status::frame_size_over,
                  fmt::format("the datagram is {} bytes: at most {} (32-byte header + {} data)",
                              d.size(), kMaxDatagramSize, kMaxDataSize));
  const auto id = d.first(std::min<std::size_t>(d.size(), kIdentifier.size()));
  if (!std::equal(id.begin(), id.end(), kIdentifier.begin(), kIdentifier.end()))
    return refuse(added_status::identifier_error,
                  fmt::format("identifier = {}: must be \"YERC\"", quote_bytes(id)));
  if (d.size() < kHeaderSize)
    return refuse(
        added_status::header_size_error,
        fmt::format("the datagram is {} bytes: shorter than the 32-byte header", d.size()));

  ByteReader r(d.subspan(4));
  const std::uint16_t header_size = r.u16();
  const std::uint16_t data_size = r.u16();
  r.skip(1);  // reserved (3)
  const std::uint8_t division = r.u8();
  const std::uint8_t ack = r.u8();
  r.skip(1);  // request ID
  const std::uint32_t block = r.u32();
  r.skip(8 + 2);  // reserved "99999999"; reply: service, status
  const std::uint8_t added_status_size = r.u8();

  if (header_size != kHeaderSize)
    return refuse(added_status::header_size_error,
                  fmt::format("header size = {}: must be 32", header_size));
  if (data_size != d.size() - kHeaderSize)
    return refuse(added_status::size_mismatch,
                  fmt::format("data size = {}, but the datagram carries {} data bytes ({} - 32)",
                              data_size, d.size() - kHeaderSize, d.size()));
  if (division != static_cast<std::uint8_t>(Division::robot_control) &&
      division != static_cast<std::uint8_t>(Division::file_control))
    return refuse(
        added_status::division_error,
        fmt::format("division = {}: must be 1 (robot control) or 2 (file control)", division));
  const std::uint8_t expected_ack = reply ? 1 : 0;
  if (ack != expected_ack)
    return refuse(added_status::ack_error, fmt::format("ACK = {}: must be {} in a {}", ack,
                                                       expected_ack, reply ? "reply" : "request"));
  const std::uint32_t expected_block = reply ? kSingleReplyBlock : 0;
  if (division == static_cast<std::uint8_t>(Division::robot_control) && block != expected_block)
    return refuse(added_status::block_number_error,
                  fmt::format("block number = 0x{:08X}: must be 0x{:08X} in a robot-control {}",
                              block, expected_block, reply ? "reply" : "request"));
  if (reply && added_status_size > 2)
    return refuse(0,  // replies only, where the code is not used
                  fmt::format("added-status size = {}: must be 0, 1 or 2", added_status_size));
  return std::nullopt;
}

void write_common(ByteWriter& w, std::size_t data_size, Division division, bool reply,
                  std::uint8_t request_id, std::uint32_t block) {
  w.bytes(kIdentifier);
  w.u16(kHeaderSize);
  w.u16(static_cast<std::uint16_t>(data_size));
  w.u8(kReservedByte);
  w.u8(static_cast<std::uint8_t>(division));
  w.u8(reply ? 1 : 0);
  w.u8(request_id);
  w.u32(block);
  w.fixed_string(kReservedText, kReservedText.size());
}

Status check_data_size(std::size_t size) {
  if (size <= kMaxDataSize) return {};
  return make_error(ErrorCode::invalid_argument,
                    fmt::format("data part = {} bytes: at most {}", size, kMaxDataSize), "hses");
}

}  // namespace

std::string to_string(Command command) {
  static constexpr std::pair<Command, std::string_view> kNames[] = {
      {Command::alarm, "alarm read"},
      {Command::alarm_history, "alarm history read"},
      {Command::status, "status read"},
      {Command::position, "position read"},
      {Command::b_variable, "B variable"},
      {Command::i_variable, "I variable"},
      {Command::d_variable, "D variable"},
      {Command::r_variable, "R variable"},
      {Command::p_variable, "P variable"},
      {Command::alarm_reset, "alarm reset"},
      {Command::hold_servo, "hold/servo"},
      {Command::job_start, "job start"},
      {Command::job_select, "job select"},
      {Command::move_cartesian, "Cartesian move"},
      {Command::move_pulse, "pulse move"},
      {Command::plural_io, "plural I/O"},
      {Command::plural_m_register, "plural M register"},
      {Command::plural_b, "plural B variable"},
      {Command::plural_i, "plural I variable"},
      {Command::plural_d, "plural D variable"},
      {Command::plural_r, "plural R variable"},
      {Command::plural_s, "plural S variable"},
      {Command::plural_p, "plural P variable"},
  };
  const auto n = static_cast<std::uint16_t>(command);
  for (const auto& [c, name] : kNames)
    if (c == command) return fmt::format("{} (0x{:02X})", name, n);
  return fmt::format("command 0x{:02X}", n);
}

Error Refusal::to_error() const {
  return make_error(ErrorCode::invalid_argument,
                    fmt::format("{} (a controller answers {})", message,
                                describe_reply_status(status, added_status)),
                    "hses");
}

Result<Datagram> encode(const Request& request) {
  if (Status s = check_data_size(request.data.size()); !s) return std::move(s).error();
  const RequestHeader& h = request.header;
  Datagram out;
  out.reserve(kHeaderSize + request.data.size());
  ByteWriter w(out);
  write_common(w, request.data.size(), h.division, false, h.request_id, h.block_number);
  w.u16(static_cast<std::uint16_t>(h.command));
  w.u16(h.instance);
  w.u8(h.attribute);
  w.u8(static_cast<std::uint8_t>(h.service));
  w.u16(0);
  w.bytes(request.data);
  return out;
}

Result<Datagram> encode(const Reply& reply) {
  if (Status s = check_data_size(reply.data.size()); !s) return std::move(s).error();
  const ReplyHeader& h = reply.header;
  Datagram out;
  out.reserve(kHeaderSize + reply.data.size());
  ByteWriter w(out);
  write_common(w, reply.data.size(), h.division, true, h.request_id, h.block_number);
  w.u8(h.service);
  w.u8(h.status);
  w.u8(h.added_status_size);
  w.u8(0);
  w.u16(h.added_status);
  w.u16(h.second_added_status);
  w.bytes(reply.data);
  return out;
}

std::optional<Refusal> check_request_datagram(std::span<const std::uint8_t> datagram) {
  return check_header(datagram, false);
}

std::optional<RequestHeader> peek_request_header(std::span<const std::uint8_t> datagram) {
  if (datagram.size() < kHeaderSize) return std::nullopt;
  ByteReader r(datagram.subspan(9));
  RequestHeader h;
  h.division = static_cast<Division>(r.u8());
  r.skip(1);  // ACK
  h.request_id = r.u8();
  h.block_number = r.u32();
  r.skip(8);
  h.command = static_cast<Command>(r.u16());
  h.instance = r.u16();
  h.attribute = r.u8();
  h.service = static_cast<Service>(r.u8());
  return h;
}

Result<Request> decode_request(std::span<const std::uint8_t> datagram) {
  if (auto refusal = check_header(datagram, false)) return refusal->to_error();
  Request request;
  request.header = *peek_request_header(datagram);
  const auto data = datagram.subspan(kHeaderSize);
  request.data.assign(data.begin(), data.end());
  return request;
}

Result<Reply> decode_reply(std::span<const std::uint8_t> datagram) {
  if (auto refusal = check_header(datagram, true))
    return make_error(ErrorCode::invalid_argument, "reply: " + refusal->message, "hses");
  ByteReader r(datagram.subspan(9));
  Reply reply;
  ReplyHeader& h = reply.header;
  h.division = static_cast<Division>(r.u8());
  r.skip(1);  // ACK
  h.request_id = r.u8();
  h.block_number = r.u32();
  r.skip(8);
  h.service = r.u8();
  h.status = r.u8();
  h.added_status_size = r.u8();
  r.skip(1);
  h.added_status = r.u16();
  h.second_added_status = r.u16();
  const auto data = datagram.subspan(kHeaderSize);
  reply.data.assign(data.begin(), data.end());
  return reply;
}

Reply reply_to(const RequestHeader& request, std::vector<std::uint8_t> data) {
  Reply reply;
  reply.header.division = request.division;
  reply.header.request_id = request.request_id;
  reply.header.service = reply_service(request.service);
  reply.data = std::move(data);
  return reply;
}

Reply refusal_reply(const RequestHeader& request, const Refusal& refusal) {
  Reply reply = reply_to(request);
  reply.header.status = refusal.status;
  if (refusal.status == status::error) {
    reply.header.added_status_size = 1;
    reply.header.added_status = refusal.added_status;
  }
  return reply;
}

Status check_reply_matches(const RequestHeader& request, const ReplyHeader& reply) {
  if (reply.request_id != request.request_id)
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("reply request ID = {}: the request's is {} (a stale or foreign "
                                  "reply; drop it and keep waiting)",
                                  reply.request_id, request.request_id),
                      "hses");
  if (reply.division != request.division)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("reply division = {}: the request's is {}", static_cast<int>(reply.division),
                    static_cast<int>(request.division)),
        "hses");
  if (reply.service != reply_service(request.service))
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("reply service = 0x{:02X}: must be the request's 0x{:02X} + 0x80",
                                  reply.service, static_cast<int>(request.service)),
                      "hses");
  return {};
}

Status reply_status(const ReplyHeader& reply, std::string_view what) {
  if (reply.status == status::normal) return {};
  return make_error(error_code_for(reply.status, reply.added_status),
                    fmt::format("the controller refused the {}: {}", what,
                                describe_reply_status(reply.status, reply.added_status)),
                    "hses");
}

}  // namespace seamtrack::yaskawa
