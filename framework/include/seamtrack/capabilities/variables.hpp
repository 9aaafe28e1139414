// Capability of a robot link: the controller's variables, for handing a taught path or a weld's
// parameters to a robot program (Yaskawa B/I/D/R and P variables, KUKA globals, ...).
#pragma once

#include <cstdint>
#include <string_view>

#include "seamtrack/error.hpp"
#include "seamtrack/pose.hpp"

namespace seamtrack {

enum class VariableKind : std::uint8_t {
  byte,            // 0..255 (Yaskawa B)
  integer,         // 16-bit signed (I)
  double_integer,  // 32-bit signed (D)
  real,            // 32-bit float (R)
};

class Variables {
 public:
  static constexpr std::string_view capability_id = "seamtrack.variables.v1";
  virtual ~Variables() = default;

  // Numeric variables; a value outside the kind's range is refused, never wrapped.
  virtual Result<double> read_variable(VariableKind kind, int index) = 0;
  virtual Status write_variable(VariableKind kind, int index, double value) = 0;
  // Position variables: a flange pose in the base frame.
  virtual Result<Pose> read_position_variable(int index) = 0;
  virtual Status write_position_variable(int index, const Pose& pose) = 0;
};

}  // namespace seamtrack
