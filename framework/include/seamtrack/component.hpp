// The base of every plugin instance: lifecycle callbacks and the capability query.
//
// The framework owns the state machine (ros2_control's managed lifecycle):
//
//   unconfigured --configure--> inactive --activate--> active
//   unconfigured <--cleanup---- inactive <-deactivate- active
//   any state --shutdown--> finalized;  a throwing call --> error
//   a transition whose callback returns an error does not happen: the state stays as it was
//   error --recover (on_error ok)--> unconfigured, otherwise finalized
//
// A plugin implements the on_* callbacks; it never tracks its own state, and the framework refuses
// calls in the wrong state before they reach the plugin ("robot `r1` in inactive state trying
// move_linear() requiring active"). Callbacks return a Status; they may throw, but the host catches
// everything at the boundary and turns it into an Error naming the instance.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "seamtrack/abi.h"
#include "seamtrack/error.hpp"
#include "seamtrack/log.hpp"
#include "seamtrack/params.hpp"

namespace seamtrack {

enum class Kind : std::uint32_t {
  sensor = SEAMTRACK_KIND_SENSOR,
  robot_link = SEAMTRACK_KIND_ROBOT_LINK,
  detector = SEAMTRACK_KIND_DETECTOR,
  optimiser = SEAMTRACK_KIND_OPTIMISER,
};

// "sensor", "robot-link", "detector", "optimiser"
std::string_view to_string(Kind kind) noexcept;
std::optional<Kind> kind_from_string(std::string_view text) noexcept;

enum class State { unconfigured, inactive, active, finalized, error };

std::string_view to_string(State state) noexcept;

class Component {
 public:
  virtual ~Component() = default;

  // unconfigured -> inactive. Read the validated parameters, open connections, allocate. A returned
  // error leaves the instance unconfigured, so the plugin releases what it took before failing.
  virtual Status on_configure(const ParamSet& params) = 0;
  // inactive -> active: start streaming, enable motion or exposure.
  virtual Status on_activate() { return {}; }
  // active -> inactive: stop streaming, stop motion.
  virtual Status on_deactivate() { return {}; }
  // inactive -> unconfigured: release what on_configure acquired.
  virtual Status on_cleanup() { return {}; }
  // any state -> finalized, just before destruction. Release everything; must not fail silently.
  virtual Status on_shutdown() { return {}; }
  // error -> unconfigured when it returns ok (it can be configured again), else finalized.
  virtual Status on_error() { return {}; }

  // Optional abilities (motion, variables, exposure control, ...) are separate small interfaces,
  // each with a static `capability_id`. Return the interface for `id`, or nullptr. Implement it
  // with provide_capabilities<Motion, ...>(this, id). Called in any state; must not throw.
  virtual void* query_capability(std::string_view id) noexcept {
    (void)id;
    return nullptr;
  }

  // Called once by the generated create function, before the host sees the instance.
  void attach(const seamtrack_create_context& context) {
    log_ = Logger(context.log);
    id_ = context.instance_id != nullptr ? context.instance_id : "";
  }

 protected:
  // Lines are prefixed with the manifest id by the host.
  [[nodiscard]] const Logger& log() const { return log_; }
  [[nodiscard]] const std::string& instance_id() const { return id_; }

 private:
  Logger log_;
  std::string id_;
};

// Answers a capability query for the listed interfaces, all of which `self` implements.
template <class... Capabilities, class Self>
void* provide_capabilities(Self* self, std::string_view id) noexcept {
  void* found = nullptr;
  ((found == nullptr && id == Capabilities::capability_id
        ? (found = static_cast<void*>(static_cast<Capabilities*>(self)), true)
        : false),
   ...);
  return found;
}

}  // namespace seamtrack
