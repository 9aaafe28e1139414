// The behaviour every TriggerLine backend guarantees, written once and instantiated per backend:
// the simulated line (gpio_tests) and a real chip with its output wired to its input
// (gpio_hardware_tests).
#pragma once

#include <functional>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "seamtrack/clock.hpp"
#include "seamtrack/io/trigger.hpp"

namespace seamtrack::io::contract {

struct TriggerBackend {
  std::string name;  // a gtest parameter name: letters, digits, underscores
  // The clock the line stamps edges and reads deadlines on.
  std::function<Clock&()> clock;
  // A fresh line whose output is looped back to its input.
  std::function<Result<std::unique_ptr<TriggerLine>>()> make;
};

class TriggerLineContract : public ::testing::TestWithParam<TriggerBackend> {
 protected:
  void SetUp() override;
  Clock& clock() { return GetParam().clock(); }
  std::unique_ptr<TriggerLine> line;
};

inline std::string backend_name(const ::testing::TestParamInfo<TriggerBackend>& info) {
  return info.param.name;
}

}  // namespace seamtrack::io::contract
