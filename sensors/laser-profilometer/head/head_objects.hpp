// The laser head's object dictionary: one table, read by the head emulator (its SDO server checks
// access and range against it) and by the host client (its messages name objects from it). The
// README's table is object_table_markdown() of this table (a test keeps the two equal).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "canopen.hpp"

namespace seamtrack::laser_head {

using canopen::Multiplexer;

// CiA 301 data types, by their index in the dictionary's data-type area.
enum class DataType : std::uint16_t {
  boolean = 0x0001,
  integer16 = 0x0003,
  unsigned8 = 0x0005,
  unsigned16 = 0x0006,
  unsigned32 = 0x0007,
};
// Bytes on the wire (an expedited SDO's size).
[[nodiscard]] constexpr std::uint8_t size_of(DataType type) {
  switch (type) {
    case DataType::boolean:
    case DataType::unsigned8:
      return 1;
    case DataType::integer16:
    case DataType::unsigned16:
      return 2;
    case DataType::unsigned32:
      return 4;
  }
  return 4;
}
std::string_view to_string(DataType type);  // "UNSIGNED8"

enum class Access : std::uint8_t {
  constant,    // "const": read only, never changes
  read_only,   // "ro": read only, the head changes it
  read_write,  // "rw"
};
std::string_view to_string(Access access);

struct ObjectInfo {
  Multiplexer where;
  std::string_view name;  // "laser power": how messages name the object
  DataType type;
  Access access;
  std::string_view unit;  // "%", "µs", "0.1 °C", "ms", or "" for none
  std::int64_t min;       // the range a write must be in (inclusive)
  std::int64_t max;
  std::int64_t default_value;  // after power-on and reset node
  std::string_view note;
};

// The head's identity (0x1018) and device type (0x1000). The vendor ID is a placeholder: CiA
// assigns real ones; 0x5EA7 is not one of them as far as we know.
inline constexpr std::uint32_t kDeviceType = 0x00000000;  // no standard device profile
inline constexpr std::uint32_t kVendorId = 0x00005EA7;
inline constexpr std::uint32_t kProductCode = 0x00000601;
inline constexpr std::uint32_t kRevision = 0x00010000;  // 1.0
inline constexpr unsigned kDefaultNodeId = 0x21;

namespace object {
inline constexpr Multiplexer kDeviceType{0x1000, 0};
inline constexpr Multiplexer kErrorRegister{0x1001, 0};
inline constexpr Multiplexer kConsumerHeartbeatCount{0x1016, 0};
inline constexpr Multiplexer kConsumerHeartbeat{0x1016, 1};
inline constexpr Multiplexer kProducerHeartbeat{0x1017, 0};
inline constexpr Multiplexer kIdentityCount{0x1018, 0};
inline constexpr Multiplexer kVendorId{0x1018, 1};
inline constexpr Multiplexer kProductCode{0x1018, 2};
inline constexpr Multiplexer kRevision{0x1018, 3};
inline constexpr Multiplexer kSerialNumber{0x1018, 4};
inline constexpr Multiplexer kLaserEnable{0x2000, 0};
inline constexpr Multiplexer kLaserPower{0x2001, 0};
inline constexpr Multiplexer kExposure{0x2002, 0};
inline constexpr Multiplexer kTemperature{0x2003, 0};
inline constexpr Multiplexer kOverTemperatureLimit{0x2004, 0};
inline constexpr Multiplexer kStatus{0x2005, 0};
inline constexpr Multiplexer kStatusPeriod{0x2006, 0};
}  // namespace object

// 0x1016:01 packs the producer's node ID into bits 23..16 and its time (ms) into bits 15..0.
[[nodiscard]] constexpr std::uint32_t consumer_heartbeat_entry(unsigned node, unsigned time_ms) {
  return ((node & 0x7FU) << 16) | (time_ms & 0xFFFFU);
}

inline constexpr std::array kHeadObjects = {
    ObjectInfo{object::kDeviceType, "device type", DataType::unsigned32, Access::constant, "", 0,
               0xFFFFFFFF, kDeviceType, "0: no standard device profile"},
    ObjectInfo{object::kErrorRegister, "error register", DataType::unsigned8, Access::read_only, "",
               0, 0xFF, 0, "bit 0 generic, bit 3 temperature, bit 4 communication"},
    ObjectInfo{object::kConsumerHeartbeatCount, "consumer heartbeat entries", DataType::unsigned8,
               Access::constant, "", 1, 1, 1, "one entry: the host"},
    ObjectInfo{object::kConsumerHeartbeat, "consumer heartbeat time", DataType::unsigned32,
               Access::read_write, "", 0, 0x007FFFFF, 0,
               "bits 23..16 the host's node, 15..0 its timeout in ms; 0: off (laser stays off)"},
    ObjectInfo{object::kProducerHeartbeat, "producer heartbeat time", DataType::unsigned16,
               Access::read_write, "ms", 0, 0xFFFF, 1000, "0 disables the head's heartbeat"},
    ObjectInfo{object::kIdentityCount, "identity entries", DataType::unsigned8, Access::constant,
               "", 4, 4, 4, ""},
    ObjectInfo{object::kVendorId, "vendor ID", DataType::unsigned32, Access::constant, "", 0,
               0xFFFFFFFF, kVendorId, ""},
    ObjectInfo{object::kProductCode, "product code", DataType::unsigned32, Access::constant, "", 0,
               0xFFFFFFFF, kProductCode, ""},
    ObjectInfo{object::kRevision, "revision number", DataType::unsigned32, Access::constant, "", 0,
               0xFFFFFFFF, kRevision, "major in bits 31..16, minor in 15..0"},
    ObjectInfo{object::kSerialNumber, "serial number", DataType::unsigned32, Access::constant, "",
               0, 0xFFFFFFFF, 1, "set per head"},
    ObjectInfo{
        object::kLaserEnable, "laser enable", DataType::boolean, Access::read_write, "", 0, 1, 0,
        "1: on while operational and hearing the host; cleared by faults and leaving operational"},
    ObjectInfo{object::kLaserPower, "laser power", DataType::unsigned8, Access::read_write, "%", 0,
               100, 50, "set-point"},
    ObjectInfo{object::kExposure, "exposure", DataType::unsigned32, Access::read_write, "µs", 10,
               100000, 500, "laser pulse per trigger"},
    ObjectInfo{object::kTemperature, "head temperature", DataType::integer16, Access::read_only,
               "0.1 °C", -400, 1250, 250, ""},
    ObjectInfo{object::kOverTemperatureLimit, "over-temperature limit", DataType::integer16,
               Access::read_write, "0.1 °C", 300, 700, 600,
               "laser off at or above; cleared 2.0 °C below"},
    ObjectInfo{object::kStatus, "status", DataType::unsigned8, Access::read_only, "", 0,
               canopen::status_bit::kDefined, 0, "the TPDO's status bits"},
    ObjectInfo{object::kStatusPeriod, "status TPDO period", DataType::unsigned16,
               Access::read_write, "ms", 0, 10000, 100, "0: on change only"},
};

// The entry at `where`, or nullptr.
[[nodiscard]] constexpr const ObjectInfo* find_object(Multiplexer where) {
  for (const ObjectInfo& info : kHeadObjects)
    if (info.where == where) return &info;
  return nullptr;
}
// Whether any sub-index of `index` exists (to tell abort 0x06020000 from 0x06090011).
[[nodiscard]] constexpr bool has_index(std::uint16_t index) {
  for (const ObjectInfo& info : kHeadObjects)
    if (info.where.index == index) return true;
  return false;
}

// The wire value (little-endian, `size_of(type)` bytes) as a number: sign-extended for INTEGER16.
[[nodiscard]] constexpr std::int64_t from_raw(DataType type, std::uint32_t raw) {
  switch (type) {
    case DataType::boolean:
    case DataType::unsigned8:
      return raw & 0xFF;
    case DataType::unsigned16:
      return raw & 0xFFFF;
    case DataType::integer16:
      return static_cast<std::int16_t>(raw & 0xFFFF);
    case DataType::unsigned32:
      return raw;
  }
  return raw;
}
[[nodiscard]] constexpr std::uint32_t to_raw(DataType type, std::int64_t value) {
  const auto bits = static_cast<std::uint32_t>(value);
  switch (type) {
    case DataType::boolean:
    case DataType::unsigned8:
      return bits & 0xFF;
    case DataType::integer16:
    case DataType::unsigned16:
      return bits & 0xFFFF;
    case DataType::unsigned32:
      return bits;
  }
  return bits;
}

// "laser power (0x2001:00)", or "object 0x2100:00" for one the table does not have.
std::string describe_object(Multiplexer where);
// "60 %", "60.0 °C" (for 0.1 °C), "0x00005EA7" (unsigned32 without unit), "1".
std::string format_value(const ObjectInfo& info, std::int64_t value);
// The table as a Markdown table (index, name, type, access, unit, range, default, note).
std::string object_table_markdown();

}  // namespace seamtrack::laser_head
