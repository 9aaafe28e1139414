// The virtual cell's robot controller, for a world with `controller:` (docs/yaskawa.md): the
// world's arm (a simulated arm on the world's clock, with the world's noise, publishing its true
// flange pose for the simulated profilometer) driven by the HSES controller emulator on the
// loopback. A real robot-link plugin (yaskawa-hses) then runs the virtual cell over UDP. With
// `positioner: true` the controller also has a station S1 that turns the world's scene.
#pragma once

#include <memory>

#include "controller_emulator.hpp"
#include "seamtrack/virtual/world.hpp"

namespace seamtrack::cli {

class VirtualController {
 public:
  // Starts the emulator on 127.0.0.1 and attaches the arm to `world`, which must outlive it.
  static Result<std::unique_ptr<VirtualController>> start(
      virtual_cell::World& world, const virtual_cell::WorldConfig::Controller& config);
  ~VirtualController();
  VirtualController(const VirtualController&) = delete;
  VirtualController& operator=(const VirtualController&) = delete;

  [[nodiscard]] yaskawa::Endpoint endpoint() const { return emulator_->endpoint(); }

 private:
  class Arm;
  class Station;
  VirtualController() = default;
  std::unique_ptr<Arm> arm_;
  std::unique_ptr<Station> station_;
  std::unique_ptr<yaskawa::ControllerEmulator> emulator_;
};

}  // namespace seamtrack::cli
