// The cell manifest (YAML): which plugins make up a cell and with which parameters.
//
//   cell: demo-cell
//   plugin_paths: [plugins]          # optional, relative to this file
//   robot:      {id: r1, plugin: simulated-robot, params: {max_speed_mm_s: 250}}
//   sensor:     {id: s1, plugin: ..., params: {...}}          # optional
//   detectors:  [{id: d1, plugin: ..., params: {...}}, ...]   # optional
//   optimisers: [{id: o1, plugin: ..., params: {...}}, ...]   # optional
//   world: {...}                     # optional, reserved for the virtual cell
//
// The whole file is checked before anything is configured, and every problem is reported at once
// with its YAML path and line:column.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "seamtrack/component.hpp"
#include "seamtrack/host/plugin_library.hpp"
#include "seamtrack/host/plugin_registry.hpp"
#include "seamtrack/params.hpp"

namespace seamtrack::host {

struct SourceMark {
  int line = 0;  // 1-based; 0 when unknown
  int column = 0;
};

struct Diagnostic {
  std::string path;  // YAML path, e.g. "robot.params.max_speed_mm_s" or "detectors[1].plugin"
  SourceMark mark;
  std::string message;
};

// "cell.yaml:12:5: robot.params.rate_hz: 5000 is above the maximum 1000 Hz"
std::string format_diagnostic(const Diagnostic& d, const std::filesystem::path& file);

// Not assignable: a YAML::Node member assigned to would write into the parsed document.
struct ComponentEntry {
  ComponentEntry() = default;
  ComponentEntry(const ComponentEntry&) = default;
  ComponentEntry(ComponentEntry&&) = default;
  ComponentEntry& operator=(const ComponentEntry&) = delete;
  ComponentEntry& operator=(ComponentEntry&&) = delete;

  std::string slot;  // "robot", "sensor", "detectors[0]", ...
  Kind kind = Kind::robot_link;
  std::string id;
  std::string plugin;
  SourceMark mark;         // of the entry
  SourceMark plugin_mark;  // of its `plugin` value
  YAML::Node params;       // the raw `params` map (may be undefined)
  // Filled once the plugin is found and the params pass its schema:
  std::shared_ptr<PluginLibrary> library;
  ParamSet resolved;
};

struct Manifest {
  Manifest() = default;
  Manifest(const Manifest&) = default;
  Manifest(Manifest&&) = default;
  Manifest& operator=(const Manifest&) = delete;
  Manifest& operator=(Manifest&&) = delete;

  std::filesystem::path file;  // as the user gave it, for messages
  std::string cell;
  std::vector<std::filesystem::path> plugin_paths;  // absolute
  std::optional<ComponentEntry> robot;
  std::optional<ComponentEntry> sensor;
  std::vector<ComponentEntry> detectors;
  std::vector<ComponentEntry> optimisers;
  YAML::Node world;        // reserved for the virtual cell; only required to be a map here
  YAML::Node calibration;  // `seamtrack calibrate` settings; only required to be a map here

  [[nodiscard]] std::vector<const ComponentEntry*> components() const;
  std::vector<ComponentEntry*> components();
};

struct ManifestCheck {
  Manifest manifest;
  std::vector<Diagnostic> diagnostics;
  [[nodiscard]] bool ok() const { return diagnostics.empty(); }
};

// Reads the file and checks its structure: keys, types, ids. Never throws.
ManifestCheck parse_manifest(const std::filesystem::path& file);
ManifestCheck parse_manifest_text(const std::string& text, const std::filesystem::path& name);

// Finds each entry's plugin in `registry` (checking its kind) and validates its params against the
// plugin's schema, filling `library` and `resolved`; appends every problem to check.diagnostics.
void resolve_plugins(ManifestCheck& check, const PluginRegistry& registry);

// Validates one params map against a plugin's schema: unknown names (with a suggestion), types,
// ranges, list sizes, choices and missing required parameters. Defaults fill the rest.
ParamSet validate_params(const YAML::Node& params, const PluginInfo& plugin,
                         const std::string& yaml_path, SourceMark fallback,
                         std::vector<Diagnostic>& diagnostics);

// Puts diagnostics in the order of the file (line, then column), as a reader goes through it.
void sort_by_position(std::vector<Diagnostic>& diagnostics);

// parse_manifest, then a registry scanned over the standard search order (the manifest's
// plugin_paths first), then resolve_plugins.
ManifestCheck load_manifest(const std::filesystem::path& file, PluginRegistry& registry);

}  // namespace seamtrack::host
