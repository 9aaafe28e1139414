#include "hses_position.hpp"

#include <algorithm>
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

std::size_t axis_count(std::size_t block_size) {
  return (block_size - 20) / 4;
}

// The block's words as on the wire (Cartesian axes in µm and 0.0001°).
struct BlockWords {
  std::uint32_t type = kPulseType;
  std::uint32_t form = 0, tool = 0, user_frame = 0, extended_form = 0;
  std::array<std::int32_t, 8> axes{};
};

Result<BlockWords> words_of(const Position& position) {
  if (const auto* p = std::get_if<PulsePosition>(&position))
    return BlockWords{kPulseType, p->form, p->tool, p->user_frame, p->extended_form, p->axes};
  const auto& c = std::get<CartesianPosition>(position);
  BlockWords w{
      static_cast<std::uint32_t>(c.frame), c.form, c.tool, c.user_frame, c.extended_form, {}};
  if (!is_cartesian_type(w.type))
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("Cartesian frame = {}: must be 16-19", w.type), "hses");
  auto pose = rules::pose_to_wire(c.pose);
  if (!pose) return std::move(pose).error();
  auto re = ten_thousandths_deg(c.re_deg, "re_deg");
  if (!re) return std::move(re).error();
  std::copy(pose->begin(), pose->end(), w.axes.begin());
  w.axes[6] = *re;  // axis 8 stays 0
  return w;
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
  auto words = words_of(position);
  if (!words) return std::move(words).error();
  const std::size_t axes = axis_count(size);
  for (std::size_t i = axes; i < words->axes.size(); ++i)
    if (words->axes[i] != 0)
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("axis {} = {} (wire units) does not fit a {}-byte block "
                                    "(axes 1-{}); use a larger block",
                                    i + 1, words->axes[i], size, axes),
                        "hses");
  std::vector<std::uint8_t> out;
  out.reserve(size);
  ByteWriter w(out);
  w.u32(words->type);
  w.u32(words->form);
  w.u32(words->tool);
  w.u32(words->user_frame);
  w.u32(words->extended_form);
  for (std::size_t i = 0; i < axes; ++i) w.i32(words->axes[i]);
  return out;
}

Result<Position> decode_position_block(std::span<const std::uint8_t> block) {
  if (!valid_block_size(block.size()))
    return make_error(ErrorCode::invalid_argument, block_size_rule(block.size()), "hses");
  ByteReader r(block);
  BlockWords w;
  w.type = r.u32();
  w.form = r.u32();
  w.tool = r.u32();
  w.user_frame = r.u32();
  w.extended_form = r.u32();
  for (std::size_t i = 0; i < axis_count(block.size()); ++i) w.axes[i] = r.i32();
  if (!r.ok()) return make_error(ErrorCode::internal, "position block read past its end", "hses");

  if (w.type == kPulseType)
    return Position{PulsePosition{w.axes, w.form, w.extended_form, w.tool, w.user_frame}};
  if (!is_cartesian_type(w.type))
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("position data type = {}: must be 0 (pulse) or 16-19 (base, "
                                  "robot, tool, user frame)",
                                  w.type),
                      "hses");
  CartesianPosition c;
  c.frame = static_cast<CartesianFrame>(w.type);
  c.pose = rules::pose_from_wire(std::span(w.axes).first<6>());
  c.re_deg = degrees(w.axes[6]);
  c.form = w.form;
  c.extended_form = w.extended_form;
  c.tool = w.tool;
  c.user_frame = w.user_frame;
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

Result<std::array<std::int32_t, 6>> pose_to_wire(const YaskawaPose& pose) {
  const std::array<Result<std::int32_t>, 6> words = {micrometres(pose.x_mm, "x_mm"),
                                                     micrometres(pose.y_mm, "y_mm"),
                                                     micrometres(pose.z_mm, "z_mm"),
                                                     ten_thousandths_deg(pose.rx_deg, "rx_deg"),
                                                     ten_thousandths_deg(pose.ry_deg, "ry_deg"),
                                                     ten_thousandths_deg(pose.rz_deg, "rz_deg")};
  std::array<std::int32_t, 6> out{};
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (!words[i]) return words[i].error();
    out[i] = *words[i];
  }
  return out;
}

YaskawaPose pose_from_wire(std::span<const std::int32_t, 6> w) {
  return {millimetres(w[0]), millimetres(w[1]), millimetres(w[2]),
          degrees(w[3]),     degrees(w[4]),     degrees(w[5])};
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
