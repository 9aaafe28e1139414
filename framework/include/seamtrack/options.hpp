// The options-with-validate() pattern (Ceres' Solver::Options::IsValid): every component's options
// are a struct with commented in-class defaults and a `Status validate() const` whose messages name
// the field, its value and the rule it breaks. A unit test asserts that the defaults are valid.
//
//   Status validate() const {
//     OptionChecker check("SimulatedRobot::Options");
//     check.positive("speed_mm_s", speed_mm_s);
//     check.at_least("rate_hz", rate_hz, 1.0);
//     return check.status();
//   }
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "seamtrack/error.hpp"

namespace seamtrack {

class OptionChecker {
 public:
  explicit OptionChecker(std::string options_name) : name_(std::move(options_name)) {}

  // Records "field = value: rule" when `ok` is false.
  void require(bool ok, std::string_view field, double value, std::string_view rule);
  void positive(std::string_view field, double value) {
    require(value > 0, field, value, "must be > 0");
  }
  void non_negative(std::string_view field, double value) {
    require(value >= 0, field, value, "must be >= 0");
  }
  void at_least(std::string_view field, double value, double minimum);
  void in_range(std::string_view field, double value, double minimum, double maximum);

  // ok, or one invalid_argument Error listing every broken rule ("; "-separated).
  [[nodiscard]] Status status() const;

 private:
  std::string name_;
  std::vector<std::string> problems_;
};

}  // namespace seamtrack
