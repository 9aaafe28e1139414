#include "hses_position.hpp"

#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "hses_rules.hpp"
#include "little_endian.hpp"

namespace seamtrack::yaskawa {
namespace {

constexpr std::uint32_t kPulseType = 0;

bool valid_block_size(std::size_t size) {
  return size >= kMinPositionBlockSize && size <= kPositionBlockSize && size % 4 == 0;
}

bool is_cartesian_type(std::uint32_t type) {
  return type >= static_cast<std::uint32_t>(CartesianFrame::base) &&
         type <= static_cast<std::uint32_t>(CartesianFrame::user);
}

std::string block_size_rule(std::size_t size) {
  return fmt::format("position block = {} bytes: must be 44, 48 or 52 (20 + 4 per axis, 6-8 axes)",
                     size);
}

}  // namespace

Result<std::int32_t> micrometres(double mm, std::string_view field) {
  return rules::scaled_i32(mm, 1000.0, field, "µm");
}

Result<std::int32_t> ten_thousandths_deg(double deg, std::string_view field) {
  return rules::scaled_i32(deg, 10000.0, field, "0.0001°");
}

Result<std::vector<std::uint8_t>> encode_position_block(const Position& position,
                                                        std::size_t size) {
  if (!valid_block_size(size))
    return make_error(ErrorCode::invalid_argument, block_size_rule(size), "hses");
  const std::size_t axes = (size - 20) / 4;

  std::uint32_t type = kPulseType, form = 0, extended = 0, tool = 0, user = 0;
  std::array<std::int32_t, 8> words{};
  if (const auto* p = std::get_if<PulsePosition>(&position)) {
    form = p->form, extended = p->extended_form, tool = p->tool, user = p->user_frame;
    words = p->axes;
    for (std::size_t i = axes; i < words.size(); ++i)
      if (words[i] != 0)
        return make_error(ErrorCode::invalid_argument,
                          fmt::format("axis {} = {} pulses: does not fit a {}-byte block (axes "
                                      "1-{}); use a larger block",
                                      i + 1, words[i], size, axes),
                          "hses");
  } else {
    const auto& c = std::get<CartesianPosition>(position);
    type = static_cast<std::uint32_t>(c.frame);
    if (!is_cartesian_type(type))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("Cartesian frame = {}: must be 16-19", type), "hses");
    form = c.form, extended = c.extended_form, tool = c.tool, user = c.user_frame;
    const std::array<Result<std::int32_t>, 7> values = {
        micrometres(c.pose.x_mm, "x_mm"),
        micrometres(c.pose.y_mm, "y_mm"),
        micrometres(c.pose.z_mm, "z_mm"),
        ten_thousandths_deg(c.pose.rx_deg, "rx_deg"),
        ten_thousandths_deg(c.pose.ry_deg, "ry_deg"),
        ten_thousandths_deg(c.pose.rz_deg, "rz_deg"),
        ten_thousandths_deg(c.re_deg, "re_deg")};
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!values[i]) return values[i].error();
      words[i] = *values[i];
    }
    if (axes < 7 && words[6] != 0)
      return make_error(
          ErrorCode::invalid_argument,
          fmt::format("re_deg = {}: does not fit a {}-byte block; use 48 or 52", c.re_deg, size),
          "hses");
  }

  std::vector<std::uint8_t> out;
  out.reserve(size);
  ByteWriter w(out);
  w.u32(type);
  w.u32(form);
  w.u32(tool);
  w.u32(user);
  w.u32(extended);
  for (std::size_t i = 0; i < axes; ++i) w.i32(words[i]);
  return out;
}

Result<Position> decode_position_block(std::span<const std::uint8_t> block) {
  if (!valid_block_size(block.size()))
    return make_error(ErrorCode::invalid_argument, block_size_rule(block.size()), "hses");
  ByteReader r(block);
  const std::uint32_t type = r.u32();
  const std::uint32_t form = r.u32();
  const std::uint32_t tool = r.u32();
  const std::uint32_t user = r.u32();
  const std::uint32_t extended = r.u32();
  std::array<std::int32_t, 8> words{};
  for (std::size_t i = 0; r.remaining() > 0; ++i) words[i] = r.i32();
  if (!r.ok()) return make_error(ErrorCode::internal, "position block read past its end", "hses");

  if (type == kPulseType) return Position{PulsePosition{words, form, extended, tool, user}};
  if (!is_cartesian_type(type))
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("position data type = {}: must be 0 (pulse) or 16-19 (base, "
                                  "robot, tool, user frame)",
                                  type),
                      "hses");
  CartesianPosition c;
  c.frame = static_cast<CartesianFrame>(type);
  c.pose = {millimetres(words[0]), millimetres(words[1]), millimetres(words[2]),
            degrees(words[3]),     degrees(words[4]),     degrees(words[5])};
  c.re_deg = degrees(words[6]);
  c.form = form, c.extended_form = extended, c.tool = tool, c.user_frame = user;
  return Position{c};
}

namespace rules {

Result<std::int32_t> scaled_i32(double value, double scale, std::string_view field,
                                std::string_view unit) {
  const double scaled = std::round(value * scale);
  if (!std::isfinite(value) || scaled < std::numeric_limits<std::int32_t>::min() ||
      scaled > std::numeric_limits<std::int32_t>::max())
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("{} = {}: must be finite and fit an i32 in {}", field, value, unit), "hses");
  return static_cast<std::int32_t>(scaled);
}

std::optional<Refusal> check_position_block(const Request& r, std::span<const std::uint8_t> block) {
  if (!valid_block_size(block.size()))
    return refuse(added_status::data_size_error, fmt::format("{}: {}", to_string(r.header.command),
                                                             block_size_rule(block.size())));
  ByteReader reader(block);
  const std::uint32_t type = reader.u32();
  if (type != kPulseType && !is_cartesian_type(type))
    return refuse(added_status::type_error,
                  fmt::format("{}: position data type = {}: must be 0 (pulse) or 16-19",
                              to_string(r.header.command), type));
  return std::nullopt;
}

}  // namespace rules
}  // namespace seamtrack::yaskawa
