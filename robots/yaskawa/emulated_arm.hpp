// The arm a controller emulator drives (docs/yaskawa.md, "Emulator rules"): the emulator reads
// the flange pose from it and hands it linear moves. The virtual cell plugs in the arm it renders
// from; StandaloneArm is a sim::SimulatedArm on a clock of its own, for yrc-sim and the tests.
#pragma once

#include <memory>
#include <mutex>

#include "seamtrack/clock.hpp"
#include "seamtrack/error.hpp"
#include "seamtrack/pose.hpp"
#include "simulated_arm.hpp"
#include "simulated_axis.hpp"

namespace seamtrack::yaskawa {

// Called from the emulator's serving thread, one call at a time; an implementation shared with
// other threads (the virtual cell's renderer) guards itself.
class EmulatedArm {
 public:
  virtual ~EmulatedArm() = default;
  // The flange in the robot's base frame, as the controller measures it now.
  virtual Pose measured_pose() = 0;
  // A straight-line move from where the arm is, at `speed_mm_s`. A refusal (a speed outside the
  // arm's range, a move already running) is reported to the client as a speed error (B009).
  virtual Status move_linear(const Pose& target, double speed_mm_s) = 0;
  virtual bool is_moving() = 0;
  // Ends the move where the arm is.
  virtual void stop() = 0;
  // Shifts the path by `offset_mm` (base frame) from the next interpolation cycle on, as a running
  // job's SFTON does when the host rewrites its shift variable (docs/yaskawa.md).
  virtual void set_path_offset(const Eigen::Vector3d& offset_mm) = 0;
};

// A sim::SimulatedArm on `clock` (system_clock() for a real-time emulator), guarded by a mutex.
class StandaloneArm final : public EmulatedArm {
 public:
  // The emulator's defaults: a trapezoidal profile at 1000 mm/s² and exact reports (no
  // repeatability noise, so that a read-back equals the target to the µm).
  static sim::SimulatedArmOptions default_options();

  // Fails when `options` do not validate.
  static Result<std::unique_ptr<StandaloneArm>> create(const sim::SimulatedArmOptions& options,
                                                       Clock& clock);

  Pose measured_pose() override;
  Status move_linear(const Pose& target, double speed_mm_s) override;
  bool is_moving() override;
  void stop() override;
  void set_path_offset(const Eigen::Vector3d& offset_mm) override;

 private:
  StandaloneArm(const sim::SimulatedArmOptions& options, Clock& clock)
      : clock_(clock), arm_(options, clock.now()) {}

  Clock& clock_;
  std::mutex mutex_;
  sim::SimulatedArm arm_;
};

// A station axis the emulator drives beside the arm: S1, one rotary axis (a positioner), in
// degrees; the emulator converts to and from pulses (EmulatorOptions::station_pulses_per_deg).
// Called like EmulatedArm.
class EmulatedStation {
 public:
  virtual ~EmulatedStation() = default;
  virtual double measured_deg() = 0;
  // A move from where the axis is; a refusal is reported to the client as a speed error (B009).
  virtual Status move(double target_deg, double speed_deg_s) = 0;
  virtual bool is_moving() = 0;
  virtual void stop() = 0;
};

// A sim::SimulatedAxis on `clock`, guarded by a mutex, for yrc-sim and the tests.
class StandaloneStation final : public EmulatedStation {
 public:
  static Result<std::unique_ptr<StandaloneStation>> create(const sim::SimulatedAxisOptions& options,
                                                           Clock& clock);

  double measured_deg() override;
  Status move(double target_deg, double speed_deg_s) override;
  bool is_moving() override;
  void stop() override;
  // Where the axis is at t, without the report noise (the virtual cell renders from it).
  [[nodiscard]] double true_deg_at(Timestamp t) const;

 private:
  StandaloneStation(const sim::SimulatedAxisOptions& options, Clock& clock)
      : clock_(clock), axis_(options, clock.now()) {}

  Clock& clock_;
  mutable std::mutex mutex_;
  sim::SimulatedAxis axis_;
};

}  // namespace seamtrack::yaskawa
