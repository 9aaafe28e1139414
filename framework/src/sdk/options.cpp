#include "seamtrack/options.hpp"

#include <fmt/format.h>

namespace seamtrack {

void OptionChecker::require(bool ok, std::string_view field, double value, std::string_view rule) {
  if (!ok) problems_.push_back(fmt::format("{} = {}: {}", field, value, rule));
}

void OptionChecker::at_least(std::string_view field, double value, double minimum) {
  require(value >= minimum, field, value, fmt::format("must be >= {}", minimum));
}

void OptionChecker::in_range(std::string_view field, double value, double minimum, double maximum) {
  require(value >= minimum && value <= maximum, field, value,
          fmt::format("must be in [{}, {}]", minimum, maximum));
}

Status OptionChecker::status() const {
  if (problems_.empty()) return {};
  return make_error(ErrorCode::invalid_argument, fmt::format("{}", fmt::join(problems_, "; ")),
                    name_);
}

}  // namespace seamtrack
