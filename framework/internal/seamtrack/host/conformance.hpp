// The conformance kit for plugin authors (`seamtrack plugins --check LIB.so`): loads one library
// and checks its descriptor, its schema, the lifecycle in order, and that calls in the wrong state
// are refused without reaching the plugin, all without an exception escaping the plugin.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "seamtrack/host/plugin_library.hpp"

namespace seamtrack::host {

struct ConformanceCheck {
  std::string name;  // e.g. "lifecycle: configure"
  bool passed = false;
  std::string detail;  // what was seen, or why it failed
};

struct ConformanceReport {
  std::filesystem::path file;
  std::optional<PluginInfo> plugin;  // set when the descriptor was accepted
  std::vector<ConformanceCheck> checks;
  [[nodiscard]] bool passed() const;
};

// `params` is a YAML map of parameters for configure (required ones must be given; defaults fill
// the rest); an undefined node means none.
ConformanceReport check_plugin(const std::filesystem::path& library, const YAML::Node& params);

}  // namespace seamtrack::host
