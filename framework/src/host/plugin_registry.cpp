#include "seamtrack/host/plugin_registry.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <system_error>

#include <fmt/format.h>

#include "seamtrack/host/text.hpp"

namespace seamtrack::host {
namespace fs = std::filesystem;
namespace {

bool looks_like_library(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.size() > 3 && (name.ends_with(".so") || name.find(".so.") != std::string::npos);
}

// The directory holding the framework library itself (libseamtrack.so), found with dladdr so that
// an installed tree can be moved to another prefix.
fs::path framework_library_dir() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&framework_library_dir), &info) == 0 ||
      info.dli_fname == nullptr)
    return {};
  std::error_code ec;
  fs::path lib = fs::canonical(info.dli_fname, ec);
  return ec ? fs::path() : lib.parent_path();
}

}  // namespace

std::vector<SearchDir> standard_search_dirs(const std::vector<fs::path>& first_dirs,
                                            std::string_view first_origin) {
  std::vector<SearchDir> dirs;
  // One directory reached under two spellings (a symlink, "a/../b") is searched once.
  auto add = [&](fs::path dir, std::string origin) {
    if (dir.empty()) return;
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(fs::absolute(dir), ec);
    dir = ec ? dir.lexically_normal() : canonical;
    for (const auto& d : dirs)
      if (d.dir == dir) return;
    dirs.push_back({std::move(dir), std::move(origin)});
  };
  for (const auto& d : first_dirs) add(d, std::string(first_origin));
  if (const char* env = std::getenv("SEAMTRACK_PLUGIN_PATH"); env != nullptr) {
    std::string_view rest(env);
    while (!rest.empty()) {
      auto colon = rest.find(':');
      add(fs::path(std::string(rest.substr(0, colon))), "SEAMTRACK_PLUGIN_PATH");
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  const fs::path lib_dir = framework_library_dir();
#ifdef SEAMTRACK_BUILD_LIB_DIR
  // Running uninstalled: the framework library is the one in the build tree.
  std::error_code ec;
  if (!lib_dir.empty() && fs::equivalent(lib_dir, SEAMTRACK_BUILD_LIB_DIR, ec))
    add(SEAMTRACK_BUILD_PLUGIN_DIR, "build tree");
#endif
  if (!lib_dir.empty()) add(lib_dir / "seamtrack" / "plugins", "install");
  return dirs;
}

void PluginRegistry::scan(const std::vector<SearchDir>& dirs) {
  for (const auto& dir : dirs) {
    searched_.push_back(dir);
    std::error_code ec;
    std::vector<fs::path> files;
    for (fs::directory_iterator it(dir.dir, ec), end; !ec && it != end; it.increment(ec))
      if (it->is_regular_file(ec) && looks_like_library(it->path())) files.push_back(it->path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) (void)add_file(file);
  }
}

Result<std::shared_ptr<PluginLibrary>> PluginRegistry::add_file(const fs::path& file) {
  std::error_code ec;
  for (const auto& r : refusals_)  // reached again: the same verdict, recorded once
    if (fs::equivalent(r.file, file, ec)) return r.error;
  std::string refused_name;
  auto library = PluginLibrary::open(file, &refused_name);
  if (!library) {
    refusals_.push_back({file, refused_name, library.error()});
    return library;
  }
  const std::string& name = (*library)->info().name;
  for (const auto& existing : plugins_) {
    if (existing->info().name != name) continue;
    if (fs::equivalent(existing->info().file, (*library)->info().file, ec))
      return existing;  // the same file, reached twice
    Error duplicate = make_error(
        ErrorCode::invalid_argument,
        fmt::format("duplicate plugin name `{}`: already provided by {}; remove one of the two, or "
                    "put the directory of the one you want first in the search path",
                    name, existing->info().file.string()),
        file.string());
    refusals_.push_back({file, name, duplicate});
    return duplicate;
  }
  plugins_.push_back(*library);
  return library;
}

Result<std::shared_ptr<PluginLibrary>> PluginRegistry::find(std::string_view name) const {
  for (const auto& p : plugins_)
    if (p->info().name == name) return p;
  for (const auto& r : refusals_)
    if (r.name == name)
      return make_error(ErrorCode::incompatible,
                        fmt::format("plugin `{}` was found in {} but refused: {}", name,
                                    r.file.string(), r.error.message));
  std::vector<std::string> names;
  for (const auto& p : plugins_) names.push_back(p->info().name);
  std::vector<std::string> where;
  for (const auto& d : searched_) where.push_back(fmt::format("{} ({})", d.dir.string(), d.origin));
  std::string message = fmt::format("unknown plugin `{}`", name);
  if (auto guess = closest_match(name, names))
    message += fmt::format("; did you mean `{}`?", *guess);
  message += names.empty() ? std::string("; no plugins were found")
                           : fmt::format("; found: {}", fmt::join(names, ", "));
  message += where.empty() ? std::string("; no directories were searched")
                           : fmt::format("; searched: {}", fmt::join(where, ", "));
  message += "; add the plugin's directory to plugin_paths or SEAMTRACK_PLUGIN_PATH";
  return make_error(ErrorCode::not_found, std::move(message));
}

}  // namespace seamtrack::host
