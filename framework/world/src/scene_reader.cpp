#include "scene_reader.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "seamtrack/host/text.hpp"

namespace seamtrack::world::detail {
namespace {

std::string node_text(const YAML::Node& node) {
  if (node.IsScalar()) return fmt::format("\"{}\"", node.Scalar());
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

// A quoted scalar is text in YAML, even when it looks like a number.
bool quoted(const YAML::Node& node) {
  return node.IsScalar() && node.Tag() == "!";
}

}  // namespace

void SceneReader::error(const std::string& path, Mark mark, std::string message) {
  diagnostics_.push_back({path, mark, std::move(message)});
}

Error SceneReader::to_error() const {
  std::vector<Diagnostic> sorted = diagnostics_;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return std::pair(a.mark.line, a.mark.column) < std::pair(b.mark.line, b.mark.column);
  });
  std::string text;
  for (const Diagnostic& d : sorted) {
    if (!text.empty()) text += '\n';
    text += source_;
    if (d.mark.line > 0) text += fmt::format(":{}:{}", d.mark.line, d.mark.column);
    text += d.path.empty() ? fmt::format(": {}", d.message)
                           : fmt::format(": {}: {}", d.path, d.message);
  }
  return make_error(ErrorCode::invalid_argument, std::move(text));
}

Mark SceneReader::mark_of(const YAML::Node& node, Mark fallback) {
  if (!node.IsDefined()) return fallback;
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return fallback;
  return Mark{m.line + 1, m.column + 1};
}

Mark SceneReader::position(const std::string& path) const {
  std::string p = path;
  while (!p.empty()) {
    if (auto it = marks_.find(p); it != marks_.end()) return it->second;
    const std::size_t cut = p.find_last_of(".[");
    p = cut == std::string::npos ? std::string() : p.substr(0, cut);
  }
  return Mark{1, 1};
}

YAML::Node SceneReader::child(const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node c = map[key];
  return c.IsDefined() ? c : YAML::Node(YAML::NodeType::Undefined);
}

bool SceneReader::map(const YAML::Node& node, const std::string& path,
                      const std::vector<std::string>& allowed) {
  if (!node.IsMap()) {
    error(path, mark_of(node, position(path)),
          fmt::format("expected a map, got {}", node_text(node)));
    return false;
  }
  // A section is reported at its key ("plate:"), the file's root at its start.
  if (marks_.find(path) == marks_.end()) remember(path, mark_of(node, position(path)));
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = it->first.Scalar();
    const std::string key_path = join(path, key);
    const Mark key_mark = mark_of(it->first, position(path));
    if (!seen.insert(key).second) {
      error(key_path, key_mark, fmt::format("duplicate key `{}`", key));
      continue;
    }
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) {
      remember(key_path, key_mark);  // a value read later records its own position
      continue;
    }
    std::string message = fmt::format("unknown key `{}`", key);
    if (auto guess = host::closest_match(key, allowed))
      message += fmt::format("; did you mean `{}`?", *guess);
    else
      message += fmt::format(" (allowed here: {})", fmt::join(allowed, ", "));
    error(key_path, key_mark, std::move(message));
  }
  return true;
}

YAML::Node SceneReader::section(const YAML::Node& map, const std::string& parent,
                                const std::string& key, bool required) {
  const YAML::Node node = child(map, key);
  if (!node.IsDefined() && required)
    error(join(parent, key), position(parent), fmt::format("missing required key `{}`", key));
  return node;
}

std::optional<YAML::Node> SceneReader::value(const YAML::Node& map, const std::string& parent,
                                             const std::string& key, bool required) {
  const std::string path = join(parent, key);
  const YAML::Node node = child(map, key);
  if (!node.IsDefined()) {
    if (required) error(path, position(parent), fmt::format("missing required key `{}`", key));
    return std::nullopt;
  }
  remember(path, mark_of(node, position(parent)));
  if (node.IsNull()) {
    error_at(path, "expected a value, got nothing");
    return std::nullopt;
  }
  return node;
}

bool SceneReader::scalar_number(const YAML::Node& node, const std::string& path, double& out) {
  double v = 0;
  if (quoted(node)) {
    error(path, mark_of(node, position(path)),
          fmt::format("expected a number, got the text \"{}\"; remove the quotes", node.Scalar()));
    return false;
  }
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, v) || !std::isfinite(v)) {
    error(path, mark_of(node, position(path)),
          fmt::format("expected a number, got {}", node_text(node)));
    return false;
  }
  out = v;
  return true;
}

bool SceneReader::scalar_integer(const YAML::Node& node, const std::string& path, int& out) {
  int v = 0;
  if (quoted(node) || !node.IsScalar() || !YAML::convert<int>::decode(node, v)) {
    error(path, mark_of(node, position(path)),
          fmt::format("expected an integer, got {}", node_text(node)));
    return false;
  }
  out = v;
  return true;
}

bool SceneReader::number(const YAML::Node& map, const std::string& parent, const std::string& key,
                         double& out, bool required) {
  const auto node = value(map, parent, key, required);
  return node && scalar_number(*node, join(parent, key), out);
}

bool SceneReader::integer(const YAML::Node& map, const std::string& parent, const std::string& key,
                          int& out, bool required) {
  const auto node = value(map, parent, key, required);
  return node && scalar_integer(*node, join(parent, key), out);
}

bool SceneReader::boolean(const YAML::Node& map, const std::string& parent, const std::string& key,
                          bool& out, bool required) {
  const auto node = value(map, parent, key, required);
  if (!node) return false;
  bool v = false;
  if (quoted(*node) || !node->IsScalar() || !YAML::convert<bool>::decode(*node, v)) {
    error_at(join(parent, key), fmt::format("expected true or false, got {}", node_text(*node)));
    return false;
  }
  out = v;
  return true;
}

bool SceneReader::text(const YAML::Node& map, const std::string& parent, const std::string& key,
                       std::string& out, bool required) {
  const auto node = value(map, parent, key, required);
  if (!node) return false;
  if (!node->IsScalar() || node->Scalar().empty()) {
    error_at(join(parent, key), fmt::format("expected a text value, got {}", node_text(*node)));
    return false;
  }
  out = node->Scalar();
  return true;
}

bool SceneReader::numbers(const YAML::Node& map, const std::string& parent, const std::string& key,
                          int size, bool integers, double* out, bool required) {
  const std::string path = join(parent, key);
  const auto node = value(map, parent, key, required);
  if (!node) return false;
  const std::string what = fmt::format("a list of {} {}", size, integers ? "integers" : "numbers");
  if (!node->IsSequence()) {
    error_at(path, fmt::format("expected {}, got {}", what, node_text(*node)));
    return false;
  }
  if (node->size() != static_cast<std::size_t>(size)) {
    error_at(path, fmt::format("expected {}, got {} element{}", what, node->size(),
                               node->size() == 1 ? "" : "s"));
    return false;
  }
  bool ok = true;
  for (int i = 0; i < size; ++i) {
    const YAML::Node element = (*node)[static_cast<std::size_t>(i)];
    const std::string element_path = fmt::format("{}[{}]", path, i);
    remember(element_path, mark_of(element, position(path)));
    if (integers) {
      int v = 0;
      ok = scalar_integer(element, element_path, v) && ok;
      out[i] = v;
    } else {
      ok = scalar_number(element, element_path, out[i]) && ok;
    }
  }
  return ok;
}

bool SceneReader::vector2(const YAML::Node& map, const std::string& parent, const std::string& key,
                          Eigen::Vector2d& out, bool required) {
  double v[2];
  if (!numbers(map, parent, key, 2, false, v, required)) return false;
  out = {v[0], v[1]};
  return true;
}

bool SceneReader::vector3(const YAML::Node& map, const std::string& parent, const std::string& key,
                          Eigen::Vector3d& out, bool required) {
  double v[3];
  if (!numbers(map, parent, key, 3, false, v, required)) return false;
  out = {v[0], v[1], v[2]};
  return true;
}

bool SceneReader::integers2(const YAML::Node& map, const std::string& parent,
                            const std::string& key, Eigen::Vector2i& out, bool required) {
  double v[2];
  if (!numbers(map, parent, key, 2, true, v, required)) return false;
  out = {static_cast<int>(v[0]), static_cast<int>(v[1])};
  return true;
}

}  // namespace seamtrack::world::detail
