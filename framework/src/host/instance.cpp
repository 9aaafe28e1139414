#include "seamtrack/host/instance.hpp"

#include <cxxabi.h>

#include <array>
#include <exception>
#include <typeinfo>

#include <fmt/format.h>

#include "seamtrack/host/logging.hpp"

namespace seamtrack::host {
namespace {

std::string state_list(std::initializer_list<State> states) {
  std::vector<std::string_view> names;
  for (State s : states) names.push_back(to_string(s));
  return fmt::format("{}", fmt::join(names, " or "));
}

std::string demangled(const std::type_info* type) {
  if (type == nullptr) return "an unknown exception";
  int status = 0;
  char* name = abi::__cxa_demangle(type->name(), nullptr, nullptr, &status);
  std::string out = (status == 0 && name != nullptr) ? name : type->name();
  std::free(name);
  return out;
}

}  // namespace

Instance::Instance(Key, std::shared_ptr<PluginLibrary> library,
                   std::unique_ptr<const std::string> id, Component* component)
    : library_(std::move(library)), id_(std::move(id)), component_(component) {}

Instance::~Instance() {
  const Lock held = lock();
  if (state_ != State::finalized)
    if (Status s = shutdown_locked(); !s) host_logger().warn("{}", s.error().what());
  // The plugin frees what it allocated. destroy() must not throw; a destructor cannot pass an
  // exception on, so one is logged and swallowed. library_ is released after this body, unloading
  // the library when this was its last instance.
  try {
    library_->descriptor().destroy(component_);
  } catch (...) {
    host_logger().error("{}: plugin `{}` threw from destroy(); it may have leaked the instance",
                        id(), plugin().name);
  }
}

Status Instance::require(std::string_view call, std::initializer_list<State> allowed) const {
  for (State s : allowed)
    if (s == state_) return {};
  return make_error(ErrorCode::invalid_state,
                    fmt::format("{} `{}` in {} state trying {}() requiring {}", to_string(kind()),
                                id(), to_string(state_), call, state_list(allowed)),
                    id());
}

Error Instance::caught(std::string_view call, std::string_view what) {
  state_ = State::error;
  return make_error(ErrorCode::plugin_failure,
                    fmt::format("plugin `{}` threw {} in {}(); the instance is now in the error "
                                "state (recover() or shutdown())",
                                plugin().name, what, call),
                    id());
}

template <class F>
auto Instance::guarded(std::string_view call, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::exception& e) {
    return caught(call, fmt::format("{}(\"{}\")", demangled(&typeid(e)), e.what()));
  } catch (...) {
    return caught(call, demangled(abi::__cxa_current_exception_type()));
  }
}

// A lifecycle transition: refused in the wrong state; a returned error leaves the state as it
// was; an exception leads to the error state.
template <class Callback>
Status Instance::transition(std::string_view call, std::initializer_list<State> from,
                            Callback callback, State to) {
  const Lock held = lock();
  if (Status s = require(call, from); !s) return s;
  Status result = guarded(call, callback);
  if (state_ == State::error) return result;  // it threw
  if (!result) return result.error().with_source(id());
  state_ = to;
  return {};
}

Status Instance::configure(const ParamSet& params) {
  return transition(
      "configure", {State::unconfigured}, [&] { return component_->on_configure(params); },
      State::inactive);
}
Status Instance::activate() {
  return transition(
      "activate", {State::inactive}, [&] { return component_->on_activate(); }, State::active);
}
Status Instance::deactivate() {
  return transition(
      "deactivate", {State::active}, [&] { return component_->on_deactivate(); }, State::inactive);
}
Status Instance::cleanup() {
  return transition(
      "cleanup", {State::inactive}, [&] { return component_->on_cleanup(); }, State::unconfigured);
}

Status Instance::shutdown() {
  const Lock held = lock();
  return shutdown_locked();
}

Status Instance::shutdown_locked() {
  if (state_ == State::finalized) return {};
  Status result = guarded("shutdown", [&] { return component_->on_shutdown(); });
  state_ = State::finalized;  // whatever the plugin said or threw, it is not used again
  if (!result) return result.error().with_source(id());
  return {};
}

Status Instance::recover() {
  const Lock held = lock();
  if (Status s = require("recover", {State::error}); !s) return s;
  Status result = guarded("recover", [&] { return component_->on_error(); });
  state_ = result ? State::unconfigured : State::finalized;
  if (!result) return result.error().with_source(id());
  return {};
}

// query_capability is noexcept by contract (a throw would terminate inside the plugin).
void* Instance::query(std::string_view capability_id) const {
  return component_->query_capability(capability_id);
}

// --- robot link

Result<TimedPose> RobotLinkInstance::read_pose() {
  const Lock held = lock();
  if (Status s = require("read_pose", {State::inactive, State::active}); !s) return s.error();
  return guarded("read_pose", [&] { return link().read_pose(); });
}

template <class Capability>
Result<Capability*> RobotLinkInstance::active_capability(std::string_view call,
                                                         std::string_view what) const {
  // Motion, path correction and the positioner are only possible when the link is active.
  if (Status s = require(call, {State::active}); !s) return s.error();
  auto* c = static_cast<Capability*>(query(Capability::capability_id));
  if (c == nullptr)
    return make_error(ErrorCode::not_found,
                      fmt::format("robot link `{}` (plugin `{}`) has no {} capability ({}); "
                                  "use a plugin that offers it",
                                  id(), plugin().name, what, Capability::capability_id),
                      id());
  return c;
}

template <class Capability, class F>
auto RobotLinkInstance::with_capability(std::string_view call, std::string_view what, F&& f)
    -> decltype(f(std::declval<Capability&>())) {
  const Lock held = lock();
  auto c = active_capability<Capability>(call, what);
  if (!c) return c.error();
  return guarded(call, [&] { return f(**c); });
}

Status RobotLinkInstance::move_linear(const Pose& target, double speed_mm_s) {
  return with_capability<Motion>("move_linear", "motion",
                                 [&](Motion& c) { return c.move_linear(target, speed_mm_s); });
}

Result<bool> RobotLinkInstance::is_moving() {
  return with_capability<Motion>("is_moving", "motion", [&](Motion& c) { return c.is_moving(); });
}

Status RobotLinkInstance::stop() {
  return with_capability<Motion>("stop", "motion", [&](Motion& c) { return c.stop(); });
}

Status RobotLinkInstance::set_path_offset(const Eigen::Vector3d& offset_mm, Duration data_age) {
  return with_capability<PathCorrection>(
      "set_path_offset", "path-correction",
      [&](PathCorrection& c) { return c.set_path_offset(offset_mm, data_age); });
}

Status RobotLinkInstance::clear_path_offset() {
  return with_capability<PathCorrection>("clear_path_offset", "path-correction",
                                         [&](PathCorrection& c) { return c.clear_path_offset(); });
}

Status RobotLinkInstance::move_axis(double angle_deg, double speed_deg_s) {
  return with_capability<Positioner>("move_axis", "positioner", [&](Positioner& c) {
    return c.move_axis(angle_deg, speed_deg_s);
  });
}

Result<TimedAngle> RobotLinkInstance::read_axis() {
  return with_capability<Positioner>("read_axis", "positioner",
                                     [&](Positioner& c) { return c.read_axis(); });
}

Result<bool> RobotLinkInstance::axis_moving() {
  return with_capability<Positioner>("axis_moving", "positioner",
                                     [&](Positioner& c) { return c.axis_moving(); });
}

Status RobotLinkInstance::stop_axis() {
  return with_capability<Positioner>("stop_axis", "positioner",
                                     [&](Positioner& c) { return c.stop_axis(); });
}

// --- sensor, detector, optimiser

Result<Profile> SensorInstance::next_profile(Duration timeout) {
  const Lock held = lock();
  if (Status s = require("next_profile", {State::active}); !s) return s.error();
  return guarded("next_profile",
                 [&] { return static_cast<Sensor&>(component()).next_profile(timeout); });
}

Result<Detection> DetectorInstance::detect(const Scan& scan) {
  const Lock held = lock();
  if (Status s = require("detect", {State::active}); !s) return s.error();
  return guarded("detect", [&] { return static_cast<Detector&>(component()).detect(scan); });
}

bool OptimiserInstance::accepts(std::string_view problem_type) {
  const Lock held = lock();
  auto r = accepts_locked(problem_type);
  return r && *r;
}

Result<bool> OptimiserInstance::accepts_locked(std::string_view problem_type) {
  if (state() == State::finalized) return false;
  return guarded("accepts", [&]() -> Result<bool> {
    return static_cast<Optimiser&>(component()).accepts(problem_type);
  });
}

Result<Summary> OptimiserInstance::optimise(Problem& problem) {
  const Lock held = lock();
  if (Status s = require("optimise", {State::active}); !s) return s.error();
  auto accepted = accepts_locked(problem.type());
  if (!accepted) return std::move(accepted).error();  // it threw: that, not "does not solve"
  if (!*accepted)
    return make_error(
        ErrorCode::invalid_argument,
        fmt::format("optimiser `{}` (plugin `{}`) does not solve problems of type `{}`", id(),
                    plugin().name, problem.type()),
        id());
  return guarded("optimise",
                 [&] { return static_cast<Optimiser&>(component()).optimise(problem); });
}

// --- creation

template <class Derived>
Result<std::unique_ptr<Derived>> instantiate(std::shared_ptr<PluginLibrary> library,
                                             std::string id) {
  const PluginInfo& info = library->info();
  constexpr Kind wanted = Derived::Interface::kind;
  if (info.kind != wanted)
    return make_error(ErrorCode::incompatible,
                      fmt::format("plugin `{}` is a {}, but a {} is needed here", info.name,
                                  to_string(info.kind), to_string(wanted)),
                      id);
  auto held_id = std::make_unique<const std::string>(std::move(id));
  seamtrack_create_context context{sizeof(seamtrack_create_context), held_id->c_str(),
                                   plugin_log_sink(held_id.get())};
  std::array<char, 512> reason{};  // the plugin writes a NUL-terminated reason here
  void* created = nullptr;
  try {
    created = library->descriptor().create(&context, reason.data(), reason.size());
  } catch (const std::exception& e) {
    // A hand-written create that lets an exception escape: refuse it like one that returns null.
    fmt::format_to_n(reason.data(), reason.size() - 1, "threw {}", e.what());
  } catch (...) {
    fmt::format_to_n(reason.data(), reason.size() - 1, "threw a non-standard exception");
  }
  reason.back() = '\0';  // whatever the plugin wrote
  if (created == nullptr) {
    const std::string why = reason[0] != '\0' ? std::string(reason.data())
                                              : std::string("it returned null without a reason");
    return make_error(ErrorCode::plugin_failure,
                      fmt::format("plugin `{}` ({}) failed to create an instance: {}", info.name,
                                  info.file.string(), why),
                      *held_id);
  }
  auto* component = static_cast<Component*>(created);
  return std::make_unique<Derived>(Instance::Key(), std::move(library), std::move(held_id),
                                   component);
}

template Result<std::unique_ptr<RobotLinkInstance>> instantiate(std::shared_ptr<PluginLibrary>,
                                                                std::string);
template Result<std::unique_ptr<SensorInstance>> instantiate(std::shared_ptr<PluginLibrary>,
                                                             std::string);
template Result<std::unique_ptr<DetectorInstance>> instantiate(std::shared_ptr<PluginLibrary>,
                                                               std::string);
template Result<std::unique_ptr<OptimiserInstance>> instantiate(std::shared_ptr<PluginLibrary>,
                                                                std::string);

Result<std::unique_ptr<Instance>> instantiate_any(std::shared_ptr<PluginLibrary> library,
                                                  std::string id) {
  auto upcast = [](auto r) -> Result<std::unique_ptr<Instance>> {
    if (!r) return std::move(r).error();
    return std::unique_ptr<Instance>(std::move(r).value());
  };
  switch (library->info().kind) {
    case Kind::robot_link:
      return upcast(instantiate<RobotLinkInstance>(library, std::move(id)));
    case Kind::sensor:
      return upcast(instantiate<SensorInstance>(library, std::move(id)));
    case Kind::detector:
      return upcast(instantiate<DetectorInstance>(library, std::move(id)));
    case Kind::optimiser:
      return upcast(instantiate<OptimiserInstance>(library, std::move(id)));
  }
  return make_error(ErrorCode::internal, "unknown kind", id);
}

}  // namespace seamtrack::host
