// Finding and reading scene files; the checks shared by every scene.
#include "seamtrack/world/scene.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include <fmt/format.h>

#include "problems.hpp"
#include "seamtrack/host/text.hpp"

namespace seamtrack::world {
namespace fs = std::filesystem;

std::vector<GeometryProblem> scan_problems(const std::vector<ScanPass>& passes) {
  detail::Problems p;
  for (std::size_t i = 0; i < passes.size(); ++i) {
    const ScanPass& pass = passes[i];
    const std::string key = fmt::format("scan.passes[{}]", i);
    if (!pass.from.allFinite()) p.add(key + ".from", "must be finite");
    if (!pass.to.allFinite()) p.add(key + ".to", "must be finite");
    if (pass.from.allFinite() && pass.to.allFinite() && pass.from == pass.to)
      p.add(key + ".to", "must differ from `from`: a pass needs a length");
    if (!pass.up.allFinite() || pass.up.norm() == 0)
      p.add(key + ".up", "must be a non-zero direction");
    p.positive(key + ".speed_mm_s", pass.speed_mm_s);
  }
  return std::move(p.list());
}

std::vector<fs::path> scene_directories() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("SEAMTRACK_SCENE_PATH")) {
    std::stringstream list(env);
    for (std::string dir; std::getline(list, dir, ':');)
      if (!dir.empty()) dirs.emplace_back(dir);
  }
#ifdef SEAMTRACK_SOURCE_SCENE_DIR
  dirs.emplace_back(SEAMTRACK_SOURCE_SCENE_DIR);
#endif
#ifdef SEAMTRACK_INSTALL_SCENE_DIR
  dirs.emplace_back(SEAMTRACK_INSTALL_SCENE_DIR);
#endif
  return dirs;
}

namespace {

Result<std::shared_ptr<const Scene>> load_file(const fs::path& file, const std::string& shown) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad())
    return make_error(ErrorCode::io,
                      fmt::format("{}: cannot read the scene file; check its permissions", shown));
  return parse_scene(text.str(), shown);
}

}  // namespace

Result<std::shared_ptr<const Scene>> load_scene(std::string_view name_or_path) {
  const std::string arg(name_or_path);
  const fs::path path(arg);
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return load_file(path, arg);
  const bool looks_like_path = arg.find('/') != std::string::npos || path.extension() == ".yaml" ||
                               path.extension() == ".yml";
  if (arg.empty() || looks_like_path)
    return make_error(ErrorCode::not_found,
                      fmt::format("{}: no such scene file; give a path to a YAML scene file or "
                                  "the name of a built-in scene",
                                  arg.empty() ? "\"\"" : arg));

  const std::vector<fs::path> dirs = scene_directories();
  std::set<std::string> known;
  for (const fs::path& dir : dirs) {
    const fs::path candidate = dir / (arg + ".yaml");
    if (fs::is_regular_file(candidate, ec)) return load_file(candidate, candidate.string());
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".yaml") known.insert(it->path().stem().string());
  }
  std::string message = fmt::format("no scene named `{}`", arg);
  const std::vector<std::string> names(known.begin(), known.end());
  if (auto guess = host::closest_match(arg, names))
    message += fmt::format("; did you mean `{}`?", *guess);
  std::vector<std::string> searched;
  for (const fs::path& dir : dirs) searched.push_back(dir.string());
  message += fmt::format(" Searched {} (set SEAMTRACK_SCENE_PATH to add directories)",
                         searched.empty() ? std::string("no directories")
                                          : fmt::format("{}", fmt::join(searched, ", ")));
  if (!names.empty()) message += fmt::format("; scenes there: {}", fmt::join(names, ", "));
  return make_error(ErrorCode::not_found, std::move(message));
}

}  // namespace seamtrack::world
