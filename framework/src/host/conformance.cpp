#include "seamtrack/host/conformance.hpp"

#include <fmt/format.h>

#include "seamtrack/host/elf_reader.hpp"
#include "seamtrack/host/instance.hpp"
#include "seamtrack/host/manifest.hpp"

namespace seamtrack::host {
namespace {

constexpr std::string_view kNoSuchProblem = "seamtrack.conformance.no-such-problem";
constexpr std::string_view kNoSuchCapability = "seamtrack.conformance.no-such-capability";

struct UnknownCapability {
  static constexpr std::string_view capability_id = kNoSuchCapability;
};

class NoSuchProblem final : public Problem {
 public:
  [[nodiscard]] std::string_view type() const override { return kNoSuchProblem; }
};

class Kit {
 public:
  explicit Kit(ConformanceReport& report) : report_(report) {}

  bool record(std::string name, bool passed, std::string detail) {
    report_.checks.push_back({std::move(name), passed, std::move(detail)});
    return passed;
  }
  bool expect_ok(std::string name, const Status& s) {
    note(s);
    return record(std::move(name), s.ok(), s.ok() ? "ok" : s.error().what());
  }
  // Remembers every exception the host caught, whatever state the instance went to afterwards.
  void note(const Status& s) {
    if (!s && s.error().code == ErrorCode::plugin_failure) thrown_.push_back(s.error().message);
  }
  [[nodiscard]] const std::vector<std::string>& thrown() const { return thrown_; }
  // The framework must refuse with invalid_state and leave the state as it was.
  bool expect_refused(std::string name, const Status& s, const Instance& instance, State before) {
    note(s);
    if (s.ok()) return record(std::move(name), false, "was accepted, but the state forbids it");
    if (s.error().code != ErrorCode::invalid_state)
      return record(std::move(name), false, "refused with the wrong code: " + s.error().what());
    if (instance.state() != before)
      return record(std::move(name), false,
                    fmt::format("state changed to {}", to_string(instance.state())));
    return record(std::move(name), true, s.error().message);
  }

 private:
  ConformanceReport& report_;
  std::vector<std::string> thrown_;
};

// The kind's main call; `timeout` keeps a sensor without data from blocking the kit.
Status kind_call(Instance& instance) {
  if (auto* robot = dynamic_cast<RobotLinkInstance*>(&instance)) {
    auto r = robot->read_pose();
    return r ? Status() : Status(r.error());
  }
  if (auto* sensor = dynamic_cast<SensorInstance*>(&instance)) {
    auto r = sensor->next_profile(std::chrono::milliseconds(200));
    if (!r && r.error().code == ErrorCode::timeout) return {};  // no data is a valid answer
    return r ? Status() : Status(r.error());
  }
  if (auto* detector = dynamic_cast<DetectorInstance*>(&instance)) {
    auto r = detector->detect(Scan{});
    return r ? Status() : Status(r.error());
  }
  if (auto* optimiser = dynamic_cast<OptimiserInstance*>(&instance)) {
    NoSuchProblem problem;
    auto r = optimiser->optimise(problem);
    if (!r && r.error().code == ErrorCode::invalid_argument) return {};  // refused: correct
    if (r) return make_error(ErrorCode::plugin_failure, "accepted a problem type it cannot know");
    return r.error();
  }
  return make_error(ErrorCode::internal, "unknown instance type");
}

// A call that is only allowed when active, to check the refusal in other states.
Status active_only_call(Instance& instance) {
  auto* robot = dynamic_cast<RobotLinkInstance*>(&instance);
  if (robot != nullptr && robot->has_motion()) return robot->stop();
  return kind_call(instance);
}

std::string_view active_only_name(const Instance& instance) {
  if (const auto* robot = dynamic_cast<const RobotLinkInstance*>(&instance))
    return robot->has_motion() ? "stop()" : "read_pose()";
  switch (instance.kind()) {
    case Kind::sensor:
      return "next_profile()";
    case Kind::detector:
      return "detect()";
    case Kind::optimiser:
      return "optimise()";
    case Kind::robot_link:
      break;
  }
  return "read_pose()";
}

void run_lifecycle(Kit& kit, Instance& instance, const ParamSet& params) {
  const std::string call = std::string(active_only_name(instance));
  // Unconfigured: nothing but configure and shutdown is allowed.
  kit.expect_refused("unconfigured: refuses activate()", instance.activate(), instance,
                     State::unconfigured);
  kit.expect_refused("unconfigured: refuses " + call, active_only_call(instance), instance,
                     State::unconfigured);
  if (!kit.expect_ok("lifecycle: configure", instance.configure(params))) return;
  kit.expect_refused("inactive: refuses configure()", instance.configure(params), instance,
                     State::inactive);
  if (instance.kind() != Kind::robot_link ||
      dynamic_cast<RobotLinkInstance&>(instance).has_motion())
    kit.expect_refused("inactive: refuses " + call, active_only_call(instance), instance,
                       State::inactive);
  if (!kit.expect_ok("lifecycle: activate", instance.activate())) return;
  kit.expect_refused("active: refuses activate()", instance.activate(), instance, State::active);
  kit.expect_refused("active: refuses cleanup()", instance.cleanup(), instance, State::active);
  const Status main_call = kind_call(instance);
  kit.note(main_call);
  kit.record(
      "active: " + std::string(to_string(instance.kind())) + " call returns without throwing",
      instance.state() == State::active,
      main_call.ok() ? "ok" : "returned an error value: " + main_call.error().what());
  if (!kit.expect_ok("lifecycle: deactivate", instance.deactivate())) return;
  if (!kit.expect_ok("lifecycle: cleanup", instance.cleanup())) return;
  if (!kit.expect_ok("lifecycle: configure again after cleanup", instance.configure(params)))
    return;
  if (!kit.expect_ok("lifecycle: activate again", instance.activate())) return;
  kit.expect_ok("lifecycle: shutdown from active", instance.shutdown());
  kit.record("lifecycle: finalized after shutdown", instance.state() == State::finalized,
             std::string(to_string(instance.state())));
  kit.expect_refused("finalized: refuses configure()", instance.configure(params), instance,
                     State::finalized);
}

// Hidden visibility: the descriptor must be the library's only export of its own (standard-library
// template instances are exported by the compiler whatever the flags say).
void check_exports(Kit& kit, const std::filesystem::path& file) {
  auto elf = read_elf_linkage(file);
  if (!elf) {
    kit.record("exports: only the descriptor", false, elf.error().message);
    return;
  }
  std::vector<std::string> extra;
  for (const auto& s : elf->exported)
    if (s != SEAMTRACK_DESCRIPTOR_SYMBOL && !is_standard_library_symbol(s) && s != "_init" &&
        s != "_fini")
      extra.push_back(s);
  const std::size_t shown = std::min<std::size_t>(extra.size(), 5);
  kit.record("exports: only the descriptor", extra.empty(),
             extra.empty() ? std::string(SEAMTRACK_DESCRIPTOR_SYMBOL)
                           : fmt::format("{} other symbols, e.g. {}; build with "
                                         "-fvisibility=hidden (seamtrack_add_plugin does)",
                                         extra.size(),
                                         fmt::join(extra.begin(), extra.begin() + shown, ", ")));
}

}  // namespace

bool ConformanceReport::passed() const {
  if (!plugin || checks.empty()) return false;
  for (const auto& c : checks)
    if (!c.passed) return false;
  return true;
}

ConformanceReport check_plugin(const std::filesystem::path& file, const YAML::Node& params) {
  ConformanceReport report;
  report.file = file;
  Kit kit(report);
  auto library = PluginLibrary::open(file);
  if (!kit.record(
          "descriptor: accepted by the host", library.ok(),
          library ? fmt::format("{} {} ({}), ABI {} API {}, SDK {}, {}", (*library)->info().name,
                                (*library)->info().version, to_string((*library)->info().kind),
                                (*library)->info().abi_version, (*library)->info().api_version,
                                (*library)->info().sdk_version, (*library)->info().stdlib_tag)
                  : library.error().message))
    return report;
  report.plugin = (*library)->info();
  const PluginInfo& info = *report.plugin;
  check_exports(kit, file);

  std::vector<Diagnostic> diagnostics;
  const ParamSet resolved = validate_params(params, info, "params", {}, diagnostics);
  std::vector<std::string> problems;
  for (const auto& d : diagnostics) problems.push_back(d.path + ": " + d.message);
  if (!kit.record("schema: parameters for the check are valid", diagnostics.empty(),
                  diagnostics.empty() ? "defaults and --params accepted"
                                      : fmt::format("{}; pass the required ones with --params FILE",
                                                    fmt::join(problems, "; "))))
    return report;

  {
    auto first = instantiate_any(*library, "conformance-1");
    if (!kit.record("create/destroy: one instance", first.ok(),
                    first ? "created" : first.error().message))
      return report;
    auto second = instantiate_any(*library, "conformance-2");
    if (!kit.record("create/destroy: a second instance beside the first", second.ok(),
                    second ? "independent instances" : second.error().message))
      return report;
    // Shut down unconfigured, then destroyed in the reverse order of creation.
    kit.expect_ok("lifecycle: shutdown while unconfigured", (*second)->shutdown());
    kit.expect_ok("lifecycle: shutdown of the first while unconfigured", (*first)->shutdown());
    second->reset();
    first->reset();
  }
  auto instance = instantiate_any(*library, "conformance");
  if (!kit.record("create/destroy: a third instance for the lifecycle", instance.ok(),
                  instance ? "created" : instance.error().message))
    return report;
  Instance& i = **instance;
  kit.record("capabilities: an unknown id answers null",
             i.capability<UnknownCapability>() == nullptr,
             i.capability<Motion>() != nullptr ? "offers motion" : "no optional capabilities");
  run_lifecycle(kit, i, resolved);
  kit.record(
      "no exception escaped the plugin", kit.thrown().empty(),
      kit.thrown().empty() ? "none caught" : fmt::format("{}", fmt::join(kit.thrown(), "; ")));
  return report;
}

}  // namespace seamtrack::host
