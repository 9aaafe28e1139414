// Managed plugin instances: the framework's side of the lifecycle. An Instance owns one object
// created by a plugin, keeps its library loaded, enforces the state machine of component.hpp, and
// converts every exception thrown by plugin code into an Error naming the manifest id.
//
// Calls into one instance are serialised (a per-instance mutex), so a plugin never sees two of its
// calls at once: a lifecycle call from one thread waits for a next_profile() running on another,
// at most that call's timeout.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "seamtrack/capabilities/motion.hpp"
#include "seamtrack/capabilities/path_correction.hpp"
#include "seamtrack/capabilities/positioner.hpp"
#include "seamtrack/component.hpp"
#include "seamtrack/detector.hpp"
#include "seamtrack/host/plugin_library.hpp"
#include "seamtrack/optimiser.hpp"
#include "seamtrack/robot_link.hpp"
#include "seamtrack/sensor.hpp"

namespace seamtrack::host {

class Instance {
 public:
  virtual ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  [[nodiscard]] const std::string& id() const { return *id_; }
  [[nodiscard]] Kind kind() const { return library_->info().kind; }
  [[nodiscard]] State state() const { return state_.load(); }
  [[nodiscard]] const PluginInfo& plugin() const { return library_->info(); }
  // The library, shared: an instance keeps it loaded.
  [[nodiscard]] const std::shared_ptr<PluginLibrary>& library() const { return library_; }

  // unconfigured -> inactive. `params` must have been validated against the plugin's schema.
  Status configure(const ParamSet& params);
  Status activate();    // inactive -> active
  Status deactivate();  // active -> inactive
  Status cleanup();     // inactive -> unconfigured
  Status shutdown();    // any -> finalized (idempotent)
  Status recover();     // error -> unconfigured (or finalized when the plugin cannot recover)

  // The capability interface, or nullptr when the plugin does not offer it. Call it through the
  // typed instance (move_linear(), ...): the interface itself bypasses the lifecycle checks.
  template <class Capability>
  Capability* capability() const {
    const Lock held = lock();
    return static_cast<Capability*>(query(Capability::capability_id));
  }

  // Only instantiate() can make one: the constructors take this key.
  class Key {
    Key() = default;
    template <class Derived>
    friend Result<std::unique_ptr<Derived>> instantiate(std::shared_ptr<PluginLibrary>,
                                                        std::string);
  };
  // `id` is heap-held because the plugin's log sink points to it.
  Instance(Key, std::shared_ptr<PluginLibrary> library, std::unique_ptr<const std::string> id,
           Component* component);

 protected:
  using Lock = std::unique_lock<std::mutex>;
  [[nodiscard]] Lock lock() const { return Lock(mutex_); }
  // The plugin's answer to a capability query; the caller holds the lock.
  void* query(std::string_view capability_id) const;

  // ok when the state is one of `allowed` (the caller holds the lock); otherwise invalid_state:
  // "robot-link `r1` in inactive state trying move_linear() requiring active".
  [[nodiscard]] Status require(std::string_view call, std::initializer_list<State> allowed) const;

  // Runs plugin code. An exception becomes an Error (plugin_failure, source = id) and moves the
  // instance to the error state.
  template <class F>
  auto guarded(std::string_view call, F&& f) -> decltype(f());

  [[nodiscard]] Component& component() const { return *component_; }

 private:
  template <class Callback>
  Status transition(std::string_view call, std::initializer_list<State> from, Callback callback,
                    State to);
  Status shutdown_locked();
  [[nodiscard]] Error caught(std::string_view call, std::string_view what);

  std::shared_ptr<PluginLibrary> library_;
  std::unique_ptr<const std::string> id_;
  Component* component_;
  std::atomic<State> state_ = State::unconfigured;
  mutable std::mutex mutex_;
};

class RobotLinkInstance : public Instance {
 public:
  using Interface = RobotLink;
  using Instance::Instance;
  // States: inactive, active.
  Result<TimedPose> read_pose();
  // Motion capability; all three require the active state.
  [[nodiscard]] bool has_motion() const { return capability<Motion>() != nullptr; }
  Status move_linear(const Pose& target, double speed_mm_s);
  Result<bool> is_moving();
  Status stop();
  // Path-correction capability; active state.
  [[nodiscard]] bool has_path_correction() const { return capability<PathCorrection>() != nullptr; }
  Status set_path_offset(const Eigen::Vector3d& offset_mm, Duration data_age);
  Status clear_path_offset();
  // Positioner capability (one axis beside the arm); active state.
  [[nodiscard]] bool has_positioner() const { return capability<Positioner>() != nullptr; }
  Status move_axis(double angle_deg, double speed_deg_s);
  Result<TimedAngle> read_axis();
  Result<bool> axis_moving();
  Status stop_axis();

 private:
  RobotLink& link() const { return static_cast<RobotLink&>(component()); }
  // The capability for `call` in the active state, or an error naming what is missing.
  template <class Capability>
  Result<Capability*> active_capability(std::string_view call, std::string_view what) const;
  // Calls f(capability) under the instance's lock and guard, or fails as active_capability does.
  template <class Capability, class F>
  auto with_capability(std::string_view call, std::string_view what, F&& f)
      -> decltype(f(std::declval<Capability&>()));
};

class SensorInstance : public Instance {
 public:
  using Interface = Sensor;
  using Instance::Instance;
  Result<Profile> next_profile(Duration timeout);  // active
};

class DetectorInstance : public Instance {
 public:
  using Interface = Detector;
  using Instance::Instance;
  Result<Detection> detect(const Scan& scan);  // active
};

class OptimiserInstance : public Instance {
 public:
  using Interface = Optimiser;
  using Instance::Instance;
  bool accepts(std::string_view problem_type);  // any state but finalized
  Result<Summary> optimise(Problem& problem);   // active; refuses problems it does not accept

 private:
  Result<bool> accepts_locked(std::string_view problem_type);
};

// Creates an instance of `library` under the manifest id `id` through the plugin's create
// function. Refused when the library's kind is not Derived's, when create throws or returns null.
template <class Derived>
Result<std::unique_ptr<Derived>> instantiate(std::shared_ptr<PluginLibrary> library,
                                             std::string id);

// The instance type for a kind, without knowing it statically (the conformance kit).
Result<std::unique_ptr<Instance>> instantiate_any(std::shared_ptr<PluginLibrary> library,
                                                  std::string id);

}  // namespace seamtrack::host
