// Reading a scene file's YAML with diagnostics: typed values, unknown keys with a did-you-mean,
// missing keys, and the position of every key so that geometry problems found later can be
// reported at their line:column too.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include "seamtrack/error.hpp"

namespace seamtrack::world::detail {

struct Mark {
  int line = 0;  // 1-based; 0 when unknown
  int column = 0;
};

class SceneReader {
 public:
  explicit SceneReader(std::string source) : source_(std::move(source)) {}

  void error(const std::string& path, Mark mark, std::string message);
  // An error at the recorded position of `path` (or of its nearest recorded parent).
  void error_at(const std::string& path, std::string message) {
    error(path, position(path), std::move(message));
  }
  [[nodiscard]] bool failed() const { return !diagnostics_.empty(); }
  // Every diagnostic in file order, one "source:line:column: path: message" per line.
  [[nodiscard]] Error to_error() const;

  [[nodiscard]] static Mark mark_of(const YAML::Node& node, Mark fallback = {});
  void remember(const std::string& path, Mark mark) { marks_[path] = mark; }
  [[nodiscard]] Mark position(const std::string& path) const;

  // map[key], or an undefined node when the key is missing (never assigns into the document).
  [[nodiscard]] static YAML::Node child(const YAML::Node& map, const std::string& key);
  [[nodiscard]] static std::string join(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
  }

  // Checks that `node` is a map and that its keys are allowed and unique; records its position.
  bool map(const YAML::Node& node, const std::string& path,
           const std::vector<std::string>& allowed);
  // A required child map (or list): an error when missing or of the wrong shape.
  YAML::Node section(const YAML::Node& map, const std::string& parent, const std::string& key,
                     bool required);

  // map[key] at "parent.key", converted. A missing key leaves `out` unchanged and is an error only
  // when `required`; a value of the wrong type is an error. True when a value was read.
  bool number(const YAML::Node& map, const std::string& parent, const std::string& key, double& out,
              bool required);
  bool integer(const YAML::Node& map, const std::string& parent, const std::string& key, int& out,
               bool required);
  bool boolean(const YAML::Node& map, const std::string& parent, const std::string& key, bool& out,
               bool required);
  bool text(const YAML::Node& map, const std::string& parent, const std::string& key,
            std::string& out, bool required);
  bool vector2(const YAML::Node& map, const std::string& parent, const std::string& key,
               Eigen::Vector2d& out, bool required);
  bool vector3(const YAML::Node& map, const std::string& parent, const std::string& key,
               Eigen::Vector3d& out, bool required);
  bool integers2(const YAML::Node& map, const std::string& parent, const std::string& key,
                 Eigen::Vector2i& out, bool required);

 private:
  struct Diagnostic {
    std::string path;
    Mark mark;
    std::string message;
  };
  // The value node of map[key], recorded; nullopt when missing (reported if required).
  std::optional<YAML::Node> value(const YAML::Node& map, const std::string& parent,
                                  const std::string& key, bool required);
  bool scalar_number(const YAML::Node& node, const std::string& path, double& out);
  bool scalar_integer(const YAML::Node& node, const std::string& path, int& out);
  // A list of exactly `size` numbers (integers when `integers`) into out[0..size).
  bool numbers(const YAML::Node& map, const std::string& parent, const std::string& key, int size,
               bool integers, double* out, bool required);

  std::string source_;
  std::vector<Diagnostic> diagnostics_;
  std::map<std::string, Mark> marks_;
};

}  // namespace seamtrack::world::detail
