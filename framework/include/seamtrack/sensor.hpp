// Sensor plugins deliver profiles: one per exposure, stamped with the trigger time.
#pragma once

#include "seamtrack/component.hpp"
#include "seamtrack/profile.hpp"

namespace seamtrack {

class Sensor : public Component {
 public:
  static constexpr Kind kind = Kind::sensor;

  // Waits at most `timeout` for the next profile. A timeout is an Error with code timeout.
  // States: active. Thread: the acquisition thread only.
  virtual Result<Profile> next_profile(Duration timeout) = 0;
};

}  // namespace seamtrack
