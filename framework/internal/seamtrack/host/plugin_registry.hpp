// Plugin discovery: which directories are searched, in which order, and what was found or refused.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "seamtrack/error.hpp"
#include "seamtrack/host/plugin_library.hpp"

namespace seamtrack::host {

struct SearchDir {
  std::filesystem::path dir;
  std::string origin;  // "manifest", "SEAMTRACK_PLUGIN_PATH", "build tree", "install"
};

// A library the host would not use, and why. `name` is set when the descriptor could be read.
struct Refusal {
  std::filesystem::path file;
  std::string name;
  Error error;
};

// The standard search order: the manifest's plugin_paths (or --path; `first_origin` says which),
// each directory of SEAMTRACK_PLUGIN_PATH (':'-separated), the build tree when running
// uninstalled, the install directory (seamtrack/plugins next to the framework library). A
// directory reached twice (another spelling, a symlink) is kept once, at its first place.
std::vector<SearchDir> standard_search_dirs(const std::vector<std::filesystem::path>& first_dirs,
                                            std::string_view first_origin = "manifest");

class PluginRegistry {
 public:
  // Opens every regular file named *.so (or *.so.*) in each directory, sorted by file name, so the
  // outcome never depends on readdir order. The first library to claim a name keeps it; a later
  // one is refused as a duplicate. Missing directories are skipped silently (they are listed by
  // `searched()` for messages).
  void scan(const std::vector<SearchDir>& dirs);
  // Opens one file (the conformance kit and tests); refused files land in refusals() too.
  Result<std::shared_ptr<PluginLibrary>> add_file(const std::filesystem::path& file);

  // The plugin of that name, or an Error listing the plugins found (or refused under that name)
  // and the directories searched.
  [[nodiscard]] Result<std::shared_ptr<PluginLibrary>> find(std::string_view name) const;

  [[nodiscard]] const std::vector<std::shared_ptr<PluginLibrary>>& plugins() const {
    return plugins_;
  }
  [[nodiscard]] const std::vector<Refusal>& refusals() const { return refusals_; }
  [[nodiscard]] const std::vector<SearchDir>& searched() const { return searched_; }

 private:
  std::vector<std::shared_ptr<PluginLibrary>> plugins_;
  std::vector<Refusal> refusals_;
  std::vector<SearchDir> searched_;
};

}  // namespace seamtrack::host
