// Typed, declared parameters. A plugin declares its schema as a constexpr array of specs built with
// the helpers below; the host validates the manifest against it before anything is configured and
// hands the plugin a ParamSet in which every declared parameter is present with its declared type.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "seamtrack/abi.h"
#include "seamtrack/error.hpp"

namespace seamtrack {

using ParamSpec = seamtrack_param_spec;

enum class ParamType : std::uint32_t {
  boolean = SEAMTRACK_PARAM_BOOL,
  integer = SEAMTRACK_PARAM_INTEGER,
  number = SEAMTRACK_PARAM_NUMBER,
  string = SEAMTRACK_PARAM_STRING,
  number_list = SEAMTRACK_PARAM_NUMBER_LIST,
};

std::string_view to_string(ParamType type) noexcept;

// The bounds of a number, an integer or each element of a number list, inclusive.
struct Range {
  double minimum = -HUGE_VAL;
  double maximum = HUGE_VAL;
};

namespace param {

constexpr ParamSpec boolean(const char* name, bool default_value, const char* description) {
  return ParamSpec{.name = name,
                   .type = SEAMTRACK_PARAM_BOOL,
                   .unit = "",
                   .has_default = 1,
                   .default_number = default_value ? 1.0 : 0.0,
                   .minimum = -HUGE_VAL,
                   .maximum = HUGE_VAL,
                   .description = description};
}
constexpr ParamSpec integer(const char* name, const char* unit, std::int64_t default_value,
                            Range range, const char* description) {
  return ParamSpec{.name = name,
                   .type = SEAMTRACK_PARAM_INTEGER,
                   .unit = unit,
                   .has_default = 1,
                   .default_number = static_cast<double>(default_value),
                   .minimum = range.minimum,
                   .maximum = range.maximum,
                   .description = description};
}
constexpr ParamSpec number(const char* name, const char* unit, double default_value, Range range,
                           const char* description) {
  return ParamSpec{.name = name,
                   .type = SEAMTRACK_PARAM_NUMBER,
                   .unit = unit,
                   .has_default = 1,
                   .default_number = default_value,
                   .minimum = range.minimum,
                   .maximum = range.maximum,
                   .description = description};
}
// choices: allowed values separated by '|', or nullptr for any string.
constexpr ParamSpec string(const char* name, const char* default_value, const char* choices,
                           const char* description) {
  return ParamSpec{.name = name,
                   .type = SEAMTRACK_PARAM_STRING,
                   .unit = "",
                   .has_default = 1,
                   .default_string = default_value,
                   .minimum = -HUGE_VAL,
                   .maximum = HUGE_VAL,
                   .choices = choices,
                   .description = description};
}
// A list of numbers with `size` elements (0: any length), e.g. a pose as [x, y, z, rx, ry, rz].
// The default must outlive the spec: use a static constexpr array.
constexpr ParamSpec number_list(const char* name, const char* unit,
                                std::span<const double> default_value, std::uint32_t size,
                                Range element_range, const char* description) {
  return ParamSpec{.name = name,
                   .type = SEAMTRACK_PARAM_NUMBER_LIST,
                   .unit = unit,
                   .has_default = 1,
                   .default_list = default_value.data(),
                   .default_list_size = static_cast<std::uint32_t>(default_value.size()),
                   .minimum = element_range.minimum,
                   .maximum = element_range.maximum,
                   .list_size = size,
                   .description = description};
}
// Makes any spec required: the manifest has to set it.
constexpr ParamSpec required(ParamSpec spec) {
  spec.has_default = 0;
  return spec;
}

}  // namespace param

using ParamValue = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;

// Writes a value the way the manifest would spell it: true, 42, 0.5, "text", [1, 2, 3].
std::string to_string(const ParamValue& value);

// The validated parameters of one instance. Every declared parameter is present (given or
// defaulted) with the declared type, so the typed getters only fail on a plugin's own bug
// (a name it did not declare, or the wrong type): they then return an Error naming the parameter.
class ParamSet {
 public:
  void set(std::string name, ParamValue value) { values_[std::move(name)] = std::move(value); }
  [[nodiscard]] bool contains(std::string_view name) const;
  [[nodiscard]] const std::map<std::string, ParamValue, std::less<>>& values() const {
    return values_;
  }

  [[nodiscard]] Result<bool> get_bool(std::string_view name) const;
  [[nodiscard]] Result<std::int64_t> get_integer(std::string_view name) const;
  // Accepts integers too.
  [[nodiscard]] Result<double> get_number(std::string_view name) const;
  [[nodiscard]] Result<std::string> get_string(std::string_view name) const;
  [[nodiscard]] Result<std::vector<double>> get_number_list(std::string_view name) const;

 private:
  template <class T>
  Result<T> get(std::string_view name, std::string_view type_name) const;
  std::map<std::string, ParamValue, std::less<>> values_;
};

// The default of a spec as a value (only meaningful when spec.has_default).
ParamValue default_value(const ParamSpec& spec);

}  // namespace seamtrack
