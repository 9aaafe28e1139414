#include "seamtrack/params.hpp"

#include <fmt/format.h>

namespace seamtrack {

std::string_view to_string(ParamType type) noexcept {
  switch (type) {
    case ParamType::boolean:
      return "bool";
    case ParamType::integer:
      return "integer";
    case ParamType::number:
      return "number";
    case ParamType::string:
      return "string";
    case ParamType::number_list:
      return "number list";
  }
  return "unknown";
}

std::string to_string(const ParamValue& value) {
  struct Writer {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return fmt::format("{}", d); }
    std::string operator()(const std::string& s) const { return fmt::format("\"{}\"", s); }
    std::string operator()(const std::vector<double>& v) const {
      return fmt::format("[{}]", fmt::join(v, ", "));
    }
  };
  return std::visit(Writer{}, value);
}

bool ParamSet::contains(std::string_view name) const {
  return values_.find(name) != values_.end();
}

template <class T>
Result<T> ParamSet::get(std::string_view name, std::string_view type_name) const {
  auto it = values_.find(name);
  if (it == values_.end())
    return make_error(ErrorCode::not_found,
                      fmt::format("parameter `{}` is not declared in the plugin's schema", name));
  if (const T* v = std::get_if<T>(&it->second)) return *v;
  return make_error(ErrorCode::invalid_argument, fmt::format("parameter `{}` is {}, not {}", name,
                                                             to_string(it->second), type_name));
}

Result<bool> ParamSet::get_bool(std::string_view name) const {
  return get<bool>(name, "a bool");
}
Result<std::int64_t> ParamSet::get_integer(std::string_view name) const {
  return get<std::int64_t>(name, "an integer");
}
Result<double> ParamSet::get_number(std::string_view name) const {
  auto it = values_.find(name);
  if (it != values_.end())
    if (const auto* i = std::get_if<std::int64_t>(&it->second)) return static_cast<double>(*i);
  return get<double>(name, "a number");
}
Result<std::string> ParamSet::get_string(std::string_view name) const {
  return get<std::string>(name, "a string");
}
Result<std::vector<double>> ParamSet::get_number_list(std::string_view name) const {
  return get<std::vector<double>>(name, "a number list");
}

ParamValue default_value(const ParamSpec& spec) {
  switch (static_cast<ParamType>(spec.type)) {
    case ParamType::boolean:
      return spec.default_number != 0.0;
    case ParamType::integer:
      return static_cast<std::int64_t>(spec.default_number);
    case ParamType::number:
      return spec.default_number;
    case ParamType::string:
      return std::string(spec.default_string != nullptr ? spec.default_string : "");
    case ParamType::number_list:
      return std::vector<double>(spec.default_list, spec.default_list + spec.default_list_size);
  }
  return spec.default_number;
}

}  // namespace seamtrack
