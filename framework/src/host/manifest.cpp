#include "seamtrack/host/manifest.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "seamtrack/host/text.hpp"

namespace seamtrack::host {
namespace fs = std::filesystem;
namespace {

const std::vector<std::string> kTopKeys = {"cell",      "plugin_paths", "robot", "sensor",
                                           "detectors", "optimisers",   "world", "calibration"};
const std::vector<std::string> kEntryKeys = {"id", "plugin", "params"};

// A child of a map, or an undefined node when the key is missing. yaml-cpp's operator[] gives an
// invalid node for a missing key, on which most calls throw; and Node::operator= on a bound node
// assigns content into the parsed document, so nodes are only ever copy-constructed or reset().
YAML::Node child(const YAML::Node& map, const std::string& key) {
  const YAML::Node c = map[key];
  return c.IsDefined() ? c : YAML::Node(YAML::NodeType::Undefined);
}

SourceMark mark_of(const YAML::Node& node, SourceMark fallback = {}) {
  if (!node.IsDefined()) return fallback;
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return fallback;
  return SourceMark{m.line + 1, m.column + 1};
}

std::string node_text(const YAML::Node& node) {
  if (node.IsScalar()) return fmt::format("\"{}\"", node.Scalar());
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

std::string unit_suffix(const ParamInfo& p) {
  return p.unit.empty() ? "" : " " + p.unit;
}

bool is_valid_id(const std::string& id) {
  if (id.empty() || id.size() > 64 || !(id[0] >= 'a' && id[0] <= 'z')) return false;
  for (char c : id)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-')) return false;
  return true;
}

class Checker {
 public:
  explicit Checker(std::vector<Diagnostic>& out) : out_(out) {}

  void error(std::string path, SourceMark mark, std::string message) {
    out_.push_back({std::move(path), mark, std::move(message)});
  }

  // Unknown keys of a map (with a did-you-mean) and duplicated keys.
  void keys(const YAML::Node& map, const std::string& path, const std::vector<std::string>& allowed,
            std::string_view what) {
    std::set<std::string> seen;
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = it->first.Scalar();
      const std::string key_path = path.empty() ? key : path + "." + key;
      const SourceMark mark = mark_of(it->first);
      if (!seen.insert(key).second) error(key_path, mark, fmt::format("duplicate key `{}`", key));
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string message = fmt::format("unknown {} `{}`", what, key);
      if (auto guess = closest_match(key, allowed))
        message += fmt::format("; did you mean `{}`?", *guess);
      else
        message += fmt::format(" (allowed: {})", fmt::join(allowed, ", "));
      error(key_path, mark, std::move(message));
    }
  }

  std::optional<std::string> scalar(const YAML::Node& node, const std::string& path,
                                    SourceMark fallback, bool required) {
    if (!node.IsDefined() || node.IsNull()) {
      if (required) error(path, fallback, "missing required value");
      return std::nullopt;
    }
    if (!node.IsScalar()) {
      error(path, mark_of(node, fallback),
            fmt::format("expected a text value, got {}", node_text(node)));
      return std::nullopt;
    }
    return node.Scalar();
  }

 private:
  std::vector<Diagnostic>& out_;
};

void parse_entry(const YAML::Node& node, const std::string& slot, Kind kind, Checker& check,
                 std::set<std::string>& ids, std::vector<ComponentEntry>& out) {
  const SourceMark mark = mark_of(node);
  if (!node.IsMap()) {
    check.error(slot, mark,
                fmt::format("expected a map with id, plugin and params, got {}", node_text(node)));
    return;
  }
  check.keys(node, slot, kEntryKeys, "key");
  ComponentEntry entry;
  entry.slot = slot;
  entry.kind = kind;
  entry.mark = mark;
  if (auto id = check.scalar(node["id"], slot + ".id", mark, true)) {
    if (!is_valid_id(*id))
      check.error(
          slot + ".id", mark_of(node["id"], mark),
          fmt::format("id \"{}\" must match [a-z][a-z0-9_-]* (at most 64 characters)", *id));
    else if (!ids.insert(*id).second)
      check.error(slot + ".id", mark_of(node["id"], mark),
                  fmt::format("id `{}` is used twice; every component needs its own id", *id));
    entry.id = *id;
  }
  if (auto plugin = check.scalar(node["plugin"], slot + ".plugin", mark, true))
    entry.plugin = *plugin;
  entry.plugin_mark = mark_of(node["plugin"], mark);
  entry.params.reset(child(node, "params"));
  if (entry.params.IsDefined() && !entry.params.IsNull() && !entry.params.IsMap()) {
    check.error(slot + ".params", mark_of(entry.params, mark),
                fmt::format("expected a map of parameters, got {}", node_text(entry.params)));
    entry.params.reset(YAML::Node(YAML::NodeType::Undefined));
  }
  out.push_back(std::move(entry));
}

void parse_list(const YAML::Node& node, const std::string& key, Kind kind, Checker& check,
                std::set<std::string>& ids, std::vector<ComponentEntry>& out) {
  if (!node.IsDefined() || node.IsNull()) return;
  if (!node.IsSequence()) {
    check.error(key, mark_of(node),
                fmt::format("expected a list of entries, got {}", node_text(node)));
    return;
  }
  for (std::size_t i = 0; i < node.size(); ++i)
    parse_entry(node[i], fmt::format("{}[{}]", key, i), kind, check, ids, out);
}

void parse_root(const YAML::Node& root, const fs::path& file, ManifestCheck& result) {
  Checker check(result.diagnostics);
  Manifest& m = result.manifest;
  if (!root.IsMap()) {
    check.error("", mark_of(root, {1, 1}), "a cell manifest is a YAML map with `cell` and `robot`");
    return;
  }
  check.keys(root, "", kTopKeys, "key");
  const SourceMark top{1, 1};
  if (auto cell = check.scalar(root["cell"], "cell", top, true)) m.cell = *cell;

  const YAML::Node paths = root["plugin_paths"];
  if (paths.IsDefined() && !paths.IsNull()) {
    if (!paths.IsSequence()) {
      check.error("plugin_paths", mark_of(paths), "expected a list of directories");
    } else {
      for (std::size_t i = 0; i < paths.size(); ++i) {
        auto dir = check.scalar(paths[i], fmt::format("plugin_paths[{}]", i), mark_of(paths), true);
        if (!dir) continue;
        fs::path p(*dir);
        m.plugin_paths.push_back(
            p.is_absolute() ? p : (fs::absolute(file).parent_path() / p).lexically_normal());
      }
    }
  }

  std::set<std::string> ids;
  std::vector<ComponentEntry> single;
  const YAML::Node robot = root["robot"];
  if (!robot.IsDefined() || robot.IsNull())
    check.error("robot", top, "missing required key `robot` (the robot link of the cell)");
  else
    parse_entry(robot, "robot", Kind::robot_link, check, ids, single);
  if (!single.empty()) m.robot.emplace(std::move(single.back()));
  single.clear();
  if (const YAML::Node sensor = root["sensor"]; sensor.IsDefined() && !sensor.IsNull())
    parse_entry(sensor, "sensor", Kind::sensor, check, ids, single);
  if (!single.empty()) m.sensor.emplace(std::move(single.back()));
  parse_list(root["detectors"], "detectors", Kind::detector, check, ids, m.detectors);
  parse_list(root["optimisers"], "optimisers", Kind::optimiser, check, ids, m.optimisers);

  m.world.reset(child(root, "world"));
  if (m.world.IsDefined() && !m.world.IsNull() && !m.world.IsMap())
    check.error("world", mark_of(m.world), "expected a map describing the virtual world");
  m.calibration.reset(child(root, "calibration"));
  if (m.calibration.IsDefined() && !m.calibration.IsNull() && !m.calibration.IsMap())
    check.error("calibration", mark_of(m.calibration),
                "expected a map of calibration settings (docs/calibration.md)");
}

// Converts one YAML value to the declared type, or explains why it cannot.
std::optional<ParamValue> convert(const YAML::Node& node, const ParamInfo& p,
                                  const std::string& path, SourceMark mark, Checker& check) {
  auto expected = [&](std::string_view what) {
    check.error(path, mark, fmt::format("expected {}, got {}", what, node_text(node)));
    return std::nullopt;
  };
  auto check_range = [&](double v, std::string_view prefix) {
    if (v < p.minimum)
      check.error(
          path, mark,
          fmt::format("{}{} is below the minimum {}{}", prefix, v, p.minimum, unit_suffix(p)));
    else if (v > p.maximum)
      check.error(
          path, mark,
          fmt::format("{}{} is above the maximum {}{}", prefix, v, p.maximum, unit_suffix(p)));
  };
  auto number = [&](const YAML::Node& n) -> std::optional<double> {
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
      return std::nullopt;
    return v;
  };
  if (node.IsNull()) return expected(fmt::format("a value ({})", to_string(p.type)));
  // A quoted scalar is text in YAML, even when it looks like a number.
  const bool quoted = node.IsScalar() && node.Tag() == "!";
  if (quoted && p.type != ParamType::string) {
    check.error(
        path, mark,
        fmt::format("expected {}, got the text \"{}\"; remove the quotes",
                    p.type == ParamType::boolean ? "true or false" : "a number", node.Scalar()));
    return std::nullopt;
  }
  switch (p.type) {
    case ParamType::boolean: {
      bool v = false;
      if (!node.IsScalar() || !YAML::convert<bool>::decode(node, v))
        return expected("true or false");
      return v;
    }
    case ParamType::integer: {
      std::int64_t v = 0;
      if (!node.IsScalar() || !YAML::convert<std::int64_t>::decode(node, v))
        return expected("an integer");
      check_range(static_cast<double>(v), "");
      return v;
    }
    case ParamType::number: {
      auto v = number(node);
      if (!v) return expected("a number");
      check_range(*v, "");
      return *v;
    }
    case ParamType::string: {
      if (!node.IsScalar()) return expected("a text value");
      const std::string& v = node.Scalar();
      if (!p.choices.empty() &&
          std::find(p.choices.begin(), p.choices.end(), v) == p.choices.end()) {
        std::string message = fmt::format("\"{}\" is not one of {}", v, fmt::join(p.choices, ", "));
        if (auto guess = closest_match(v, p.choices))
          message += fmt::format("; did you mean `{}`?", *guess);
        check.error(path, mark, std::move(message));
      }
      return v;
    }
    case ParamType::number_list: {
      if (!node.IsSequence()) return expected("a list of numbers");
      std::vector<double> values;
      for (std::size_t i = 0; i < node.size(); ++i) {
        auto v = number(node[i]);
        if (!v) {
          check.error(fmt::format("{}[{}]", path, i), mark_of(node[i], mark),
                      fmt::format("expected a number, got {}", node_text(node[i])));
          continue;
        }
        check_range(*v, fmt::format("element {} = ", i));
        values.push_back(*v);
      }
      if (p.list_size != 0 && node.size() != p.list_size)
        check.error(path, mark,
                    fmt::format("expected {} numbers, got {}", p.list_size, node.size()));
      return values;
    }
  }
  return std::nullopt;
}

}  // namespace

void sort_by_position(std::vector<Diagnostic>& diagnostics) {
  std::stable_sort(
      diagnostics.begin(), diagnostics.end(), [](const Diagnostic& a, const Diagnostic& b) {
        return std::pair(a.mark.line, a.mark.column) < std::pair(b.mark.line, b.mark.column);
      });
}

std::string format_diagnostic(const Diagnostic& d, const fs::path& file) {
  std::string where = file.string();
  if (d.mark.line > 0) where += fmt::format(":{}:{}", d.mark.line, d.mark.column);
  return d.path.empty() ? fmt::format("{}: {}", where, d.message)
                        : fmt::format("{}: {}: {}", where, d.path, d.message);
}

std::vector<const ComponentEntry*> Manifest::components() const {
  std::vector<const ComponentEntry*> out;
  if (robot) out.push_back(&*robot);
  if (sensor) out.push_back(&*sensor);
  for (const auto& d : detectors) out.push_back(&d);
  for (const auto& o : optimisers) out.push_back(&o);
  return out;
}

std::vector<ComponentEntry*> Manifest::components() {
  std::vector<ComponentEntry*> out;
  for (const ComponentEntry* c : std::as_const(*this).components())
    out.push_back(const_cast<ComponentEntry*>(c));
  return out;
}

ManifestCheck parse_manifest_text(const std::string& text, const fs::path& name) {
  ManifestCheck result;
  result.manifest.file = name;
  try {
    parse_root(YAML::Load(text), name, result);
  } catch (const YAML::Exception& e) {
    result.diagnostics.push_back(
        {"", SourceMark{e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg});
  }
  sort_by_position(result.diagnostics);
  return result;
}

ManifestCheck parse_manifest(const fs::path& file) {
  std::ifstream in(file);
  if (!in) {
    ManifestCheck result;
    result.manifest.file = file;
    result.diagnostics.push_back(
        {"", {}, "cannot read the manifest: check the path and the file's permissions"});
    return result;
  }
  std::stringstream text;
  text << in.rdbuf();
  return parse_manifest_text(text.str(), file);
}

ParamSet validate_params(const YAML::Node& params, const PluginInfo& plugin,
                         const std::string& yaml_path, SourceMark fallback,
                         std::vector<Diagnostic>& diagnostics) {
  Checker check(diagnostics);
  ParamSet out;
  std::vector<std::string> names;
  for (const auto& p : plugin.params) names.push_back(p.name);
  const bool has_map = params.IsDefined() && params.IsMap();
  if (has_map) {
    std::set<std::string> seen;
    for (auto it = params.begin(); it != params.end(); ++it) {
      const std::string key = it->first.Scalar();
      const std::string path = yaml_path + "." + key;
      const SourceMark key_mark = mark_of(it->first, fallback);
      if (!seen.insert(key).second) {
        check.error(path, key_mark, fmt::format("duplicate parameter `{}`", key));
        continue;
      }
      const ParamInfo* spec = plugin.find_param(key);
      if (spec == nullptr) {
        std::string message =
            fmt::format("unknown parameter `{}` of plugin `{}`", key, plugin.name);
        if (auto guess = closest_match(key, names))
          message += fmt::format("; did you mean `{}`?", *guess);
        else if (names.empty())
          message += " (it takes no parameters)";
        else
          message += fmt::format(" (it takes: {})", fmt::join(names, ", "));
        check.error(path, key_mark, std::move(message));
        continue;
      }
      if (auto value = convert(it->second, *spec, path, mark_of(it->second, key_mark), check))
        out.set(key, std::move(*value));
    }
  }
  for (const auto& p : plugin.params) {
    if (has_map && params[p.name].IsDefined()) continue;
    if (p.required)
      check.error(yaml_path + "." + p.name, fallback,
                  fmt::format("missing required parameter `{}` ({}{}: {})", p.name,
                              to_string(p.type), unit_suffix(p), p.description));
    else
      out.set(p.name, p.default_value);
  }
  return out;
}

void resolve_plugins(ManifestCheck& check, const PluginRegistry& registry) {
  Checker report(check.diagnostics);
  for (ComponentEntry* entry : check.manifest.components()) {
    if (entry->plugin.empty()) continue;  // already reported
    const SourceMark plugin_mark = entry->plugin_mark;
    auto library = registry.find(entry->plugin);
    if (!library) {
      report.error(entry->slot + ".plugin", plugin_mark, library.error().message);
      continue;
    }
    const PluginInfo& info = (*library)->info();
    if (info.kind != entry->kind) {
      report.error(entry->slot + ".plugin", plugin_mark,
                   fmt::format("plugin `{}` is a {}, but `{}` needs a {}", info.name,
                               to_string(info.kind), entry->slot, to_string(entry->kind)));
      continue;
    }
    entry->library = *library;
    entry->resolved = validate_params(entry->params, info, entry->slot + ".params",
                                      mark_of(entry->params, entry->mark), check.diagnostics);
  }
  sort_by_position(check.diagnostics);
}

ManifestCheck load_manifest(const fs::path& file, PluginRegistry& registry) {
  ManifestCheck check = parse_manifest(file);
  registry.scan(standard_search_dirs(check.manifest.plugin_paths));
  resolve_plugins(check, registry);
  return check;
}

}  // namespace seamtrack::host
