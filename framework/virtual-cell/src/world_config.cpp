#include "seamtrack/virtual/world_config.hpp"

#include <cmath>
#include <map>

#include <fmt/format.h>

#include "seamtrack/host/text.hpp"

namespace seamtrack::virtual_cell {
namespace {

using host::Diagnostic;
using host::SourceMark;

SourceMark mark_of(const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return m.line < 0 ? SourceMark{} : SourceMark{m.line + 1, m.column + 1};
}

// The NoiseModel fields a manifest may override, by name.
const std::map<std::string, double NoiseModel::*, std::less<>>& noise_fields() {
  static const std::map<std::string, double NoiseModel::*, std::less<>> fields = {
      {"image_noise_dn", &NoiseModel::image_noise_dn},
      {"speckle_intensity", &NoiseModel::speckle_intensity},
      {"speckle_centre_px", &NoiseModel::speckle_centre_px},
      {"robot_pose_mm", &NoiseModel::robot_pose_mm},
      {"robot_pose_deg", &NoiseModel::robot_pose_deg},
      {"robot_report_mm", &NoiseModel::robot_report_mm},
      {"robot_report_deg", &NoiseModel::robot_report_deg},
      {"time_offset_ms", &NoiseModel::time_offset_ms},
      {"time_jitter_ms", &NoiseModel::time_jitter_ms},
      {"profile_mode_centre_px", &NoiseModel::profile_mode_centre_px},
  };
  return fields;
}

class Parser {
 public:
  explicit Parser(std::vector<Diagnostic>& diagnostics) : diagnostics_(diagnostics) {}

  void error(const std::string& path, const YAML::Node& node, std::string message) {
    diagnostics_.push_back({path, mark_of(node), std::move(message)});
    ok_ = false;
  }
  void unknown_key(const std::string& prefix, const YAML::Node& key,
                   const std::vector<std::string>& known) {
    const std::string name = key.as<std::string>("");
    std::string message = fmt::format("unknown key '{}'", name);
    if (auto close = host::closest_match(name, known))
      message += fmt::format("; did you mean '{}'?", *close);
    else
      message += fmt::format("; known keys: {}", fmt::join(known, ", "));
    error(prefix + name, key, std::move(message));
  }
  std::optional<double> number(const std::string& path, const YAML::Node& node) {
    try {
      const double v = node.as<double>();
      if (std::isfinite(v)) return v;
    } catch (const YAML::Exception&) {
    }
    error(path, node, fmt::format("expected a finite number, got '{}'", node.Scalar()));
    return std::nullopt;
  }
  std::optional<std::string> choice(const std::string& path, const YAML::Node& node,
                                    const std::vector<std::string>& options) {
    const std::string v = node.IsScalar() ? node.Scalar() : "";
    if (std::find(options.begin(), options.end(), v) != options.end()) return v;
    error(path, node, fmt::format("expected one of {}, got '{}'", fmt::join(options, " | "), v));
    return std::nullopt;
  }
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  std::vector<Diagnostic>& diagnostics_;
  bool ok_ = true;
};

void parse_controller(Parser& p, const YAML::Node& section, WorldConfig& config) {
  if (!section.IsMap()) {
    p.error("world.controller", section,
            "expected a map: {protocol: hses, port: 10040, reply_delay_ms: 0, packet_loss: 0}");
    return;
  }
  WorldConfig::Controller c;
  const std::vector<std::string> keys = {"protocol",    "port",       "reply_delay_ms",
                                         "packet_loss", "positioner", "station_pulses_per_deg"};
  for (auto it = section.begin(); it != section.end(); ++it) {
    const std::string key = it->first.as<std::string>("");
    const std::string path = "world.controller." + key;
    const YAML::Node value = it->second;
    if (key == "protocol") {
      if (auto v = p.choice(path, value, {"hses"})) c.protocol = *v;
    } else if (key == "port") {
      const auto v = p.number(path, value);
      if (v && (*v < 0 || *v > 65535 || std::floor(*v) != *v))
        p.error(path, value,
                fmt::format("expected a port in [0, 65535] (0: any free), got {}", *v));
      else if (v)
        c.port = static_cast<std::uint16_t>(*v);
    } else if (key == "reply_delay_ms") {
      const auto v = p.number(path, value);
      if (v && (*v < 0 || *v > 1000))
        p.error(path, value, fmt::format("expected [0, 1000] ms, got {}", *v));
      else if (v)
        c.reply_delay_ms = *v;
    } else if (key == "packet_loss") {
      const auto v = p.number(path, value);
      if (v && (*v < 0 || *v >= 1))
        p.error(path, value, fmt::format("expected a probability in [0, 1), got {}", *v));
      else if (v)
        c.packet_loss = *v;
    } else if (key == "positioner") {
      try {
        c.positioner = value.as<bool>();
      } catch (const YAML::Exception&) {
        p.error(path, value, "expected true or false");
      }
    } else if (key == "station_pulses_per_deg") {
      const auto v = p.number(path, value);
      if (v && !(*v > 0 && *v <= 1e7))
        p.error(path, value, fmt::format("expected (0, 1e7] pulses per degree, got {}", *v));
      else if (v)
        c.station_pulses_per_deg = *v;
    } else {
      p.unknown_key("world.controller.", it->first, keys);
    }
  }
  config.controller = c;
}

}  // namespace

std::optional<WorldConfig> parse_world_config(const YAML::Node& world,
                                              std::vector<Diagnostic>& diagnostics) {
  WorldConfig config;
  Parser p(diagnostics);
  if (!world.IsDefined() || world.IsNull()) return config;
  if (!world.IsMap()) {
    p.error("world", world, "expected a map describing the virtual world");
    return std::nullopt;
  }
  const std::vector<std::string> keys = {
      "scene", "seed", "noise", "scene_pose", "noise_overrides", "sensor_truth", "controller"};
  YAML::Node overrides;
  for (auto it = world.begin(); it != world.end(); ++it) {
    const std::string key = it->first.as<std::string>("");
    const YAML::Node value = it->second;
    const std::string path = "world." + key;
    if (key == "scene") {
      if (!value.IsScalar() || value.Scalar().empty())
        p.error(path, value,
                "expected a scene name (cone-plate-small | cone-plate-large | lap-joint | "
                "v-groove-pipe) or a scene file");
      else
        config.scene = value.Scalar();
    } else if (key == "seed") {
      const auto v = p.number(path, value);
      if (v && (*v < 0 || *v > 4294967295.0 || std::floor(*v) != *v))
        p.error(path, value, fmt::format("expected an integer in [0, 4294967295], got {}", *v));
      else if (v)
        config.seed = static_cast<std::uint64_t>(*v);
    } else if (key == "noise") {
      if (auto v = p.choice(path, value, {"none", "paper"})) {
        config.noise_name = *v;
        config.noise = *v == "none" ? NoiseModel::none() : NoiseModel::paper();
      }
    } else if (key == "sensor_truth") {
      if (auto v = p.choice(path, value, {"perturbed", "nominal"}))
        config.perturbed_sensor = *v == "perturbed";
    } else if (key == "scene_pose") {
      if (!value.IsSequence() || value.size() != 6) {
        p.error(path, value, "expected [X, Y, Z, Rx, Ry, Rz] in mm and degrees (R = Rz*Ry*Rx)");
        continue;
      }
      std::array<double, 6> v{};
      bool good = true;
      for (std::size_t i = 0; i < 6; ++i) {
        const auto n = p.number(fmt::format("{}[{}]", path, i), value[i]);
        good = good && n.has_value();
        if (n) v[i] = *n;
      }
      if (good) config.scene_pose = pose_from_yaskawa({v[0], v[1], v[2], v[3], v[4], v[5]});
    } else if (key == "noise_overrides") {
      overrides.reset(value);
    } else if (key == "controller") {
      parse_controller(p, value, config);
    } else {
      p.unknown_key("world.", it->first, keys);
    }
  }
  // Overrides apply on top of the preset, whichever order the keys came in.
  if (overrides.IsDefined() && !overrides.IsNull()) {
    if (!overrides.IsMap()) {
      p.error("world.noise_overrides", overrides, "expected a map of noise sources to values");
    } else {
      std::vector<std::string> names;
      for (const auto& [name, field] : noise_fields()) names.push_back(name);
      for (auto it = overrides.begin(); it != overrides.end(); ++it) {
        const std::string name = it->first.as<std::string>("");
        const auto field = noise_fields().find(name);
        if (field == noise_fields().end()) {
          p.unknown_key("world.noise_overrides.", it->first, names);
          continue;
        }
        const std::string path = "world.noise_overrides." + name;
        const auto v = p.number(path, it->second);
        if (!v) continue;
        if (*v < 0 && name != "time_offset_ms")
          p.error(path, it->second, fmt::format("must be >= 0, got {}", *v));
        else
          config.noise.*(field->second) = *v;
      }
      config.noise_name += "+overrides";
    }
  }
  if (!p.ok()) return std::nullopt;
  return config;
}

}  // namespace seamtrack::virtual_cell
