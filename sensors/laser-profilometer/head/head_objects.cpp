#include "head_objects.hpp"

#include <fmt/format.h>

namespace seamtrack::laser_head {

std::string_view to_string(DataType type) {
  switch (type) {
    case DataType::boolean:
      return "BOOLEAN";
    case DataType::integer16:
      return "INTEGER16";
    case DataType::unsigned8:
      return "UNSIGNED8";
    case DataType::unsigned16:
      return "UNSIGNED16";
    case DataType::unsigned32:
      return "UNSIGNED32";
  }
  return "unknown";
}

std::string_view to_string(Access access) {
  switch (access) {
    case Access::constant:
      return "const";
    case Access::read_only:
      return "ro";
    case Access::read_write:
      return "rw";
  }
  return "unknown";
}

std::string describe_object(Multiplexer where) {
  if (const ObjectInfo* info = find_object(where))
    return fmt::format("{} ({})", info->name, canopen::to_string(where));
  return fmt::format("object {}", canopen::to_string(where));
}

std::string format_value(const ObjectInfo& info, std::int64_t value) {
  if (info.unit == "0.1 °C") return fmt::format("{:.1f} °C", static_cast<double>(value) * 0.1);
  if (info.unit.empty() && info.type == DataType::unsigned32)
    return fmt::format("0x{:08X}", static_cast<std::uint32_t>(value));
  if (info.unit.empty()) return fmt::format("{}", value);
  return fmt::format("{} {}", value, info.unit);
}

std::string object_table_markdown() {
  std::string out =
      "| index | name | type | access | unit | range | default | note |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const ObjectInfo& o : kHeadObjects) {
    const bool hex = o.type == DataType::unsigned32 && o.unit.empty();
    const std::string range =
        hex ? fmt::format("0x{:X}..0x{:X}", o.min, o.max) : fmt::format("{}..{}", o.min, o.max);
    const std::string value =
        hex ? fmt::format("0x{:08X}", o.default_value) : fmt::format("{}", o.default_value);
    out +=
        fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", canopen::to_string(o.where),
                    o.name, to_string(o.type), to_string(o.access), o.unit, range, value, o.note);
  }
  return out;
}

}  // namespace seamtrack::laser_head
