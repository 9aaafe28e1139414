// Capability of a sensor: its datasheet, the nominal measurement model (seamtrack/model.hpp), the
// starting point of a calibration and what `seamtrack scan --calibration nominal` measures with.
#pragma once

#include <string_view>

#include "seamtrack/model.hpp"

namespace seamtrack {

class SensorModel {
 public:
  static constexpr std::string_view capability_id = "seamtrack.sensor-model.v1";
  virtual ~SensorModel() = default;

  // The 24 nominal parameters: intrinsics and laser plane from the datasheet, the hand-eye of
  // the standard mount, the user frame the identity.
  [[nodiscard]] virtual model::Parameters nominal_parameters() const = 0;
  // Image size in pixels.
  [[nodiscard]] virtual int image_width() const = 0;
  [[nodiscard]] virtual int image_height() const = 0;
};

}  // namespace seamtrack
