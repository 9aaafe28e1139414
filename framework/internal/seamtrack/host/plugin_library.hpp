// One plugin library, opened and validated. Internal to the framework (not part of the SDK).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "seamtrack/abi.h"
#include "seamtrack/component.hpp"
#include "seamtrack/error.hpp"
#include "seamtrack/params.hpp"

namespace seamtrack::host {

// A copy of one declared parameter, owned by the host.
struct ParamInfo {
  std::string name;
  ParamType type = ParamType::number;
  std::string unit;
  bool required = false;
  ParamValue default_value;
  double minimum = -HUGE_VAL;
  double maximum = HUGE_VAL;
  std::uint32_t list_size = 0;
  std::vector<std::string> choices;  // STRING only; empty: any
  std::string description;
};

// What the descriptor says, copied so that it can be shown after the library is closed.
struct PluginInfo {
  std::filesystem::path file;
  std::string name;
  Kind kind = Kind::detector;
  std::string vendor;
  std::string version;
  std::string sdk_version;
  std::string compiler;
  std::string stdlib_tag;
  std::string description;
  std::uint32_t abi_version = 0;
  std::uint32_t api_version = 0;
  std::vector<ParamInfo> params;

  [[nodiscard]] const ParamInfo* find_param(std::string_view param_name) const;
};

// The host's side of the version handshake, shown by `seamtrack --version`.
struct HostVersion {
  std::uint32_t abi_version;
  std::uint32_t api_version;
  const char* sdk_version;
  const char* stdlib_tag;
  const char* compiler;
};
HostVersion host_version() noexcept;

// A plugin name is an identity, never a path: letters, digits, '-', '_' and '.', not starting with
// '.', at most 64 characters.
bool is_valid_plugin_name(std::string_view name) noexcept;

// An open library whose descriptor passed every check. Instances hold a shared_ptr to it, so the
// library stays loaded while any instance lives (dlclose runs in the destructor).
class PluginLibrary {
 public:
  // Reads the version note and the needed libseamtrack soname from the file (refusing without
  // running any of its code), then loads with RTLD_NOW | RTLD_LOCAL and validates the descriptor. A
  // refusal is an Error whose source is the file and whose message names both versions and the fix.
  // When the descriptor could be read, `refused_name` receives the plugin's name (so a manifest can
  // say "found but refused").
  static Result<std::shared_ptr<PluginLibrary>> open(const std::filesystem::path& file,
                                                     std::string* refused_name = nullptr);

  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;

  [[nodiscard]] const PluginInfo& info() const { return info_; }
  [[nodiscard]] const seamtrack_descriptor& descriptor() const { return *descriptor_; }

 private:
  PluginLibrary(void* handle, const seamtrack_descriptor* descriptor, PluginInfo info);
  void* handle_;
  const seamtrack_descriptor* descriptor_;
  PluginInfo info_;
};

}  // namespace seamtrack::host
