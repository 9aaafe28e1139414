// Reading a job file (YAML): every key checked, the first problem kept with its key, unknown keys
// refused (a typo must not silently fall back to a default). Shared by `track` and `weld`.
#pragma once

#include <array>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>

#include "seamtrack/error.hpp"

namespace seamtrack::cli {

// A job file's YAML map, or why it is none.
inline Result<YAML::Node> load_job_file(const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::invalid_argument, std::string("not a YAML job: ") + e.what(),
                      file.string());
  }
  if (!root.IsMap())
    return make_error(ErrorCode::invalid_argument, "a job is a YAML map", file.string());
  return root;
}

struct JobReader {
  const std::filesystem::path& file;
  Status status;

  // The keys every job has: `job` (its name; default the file's stem), `cell` (the manifest,
  // relative to the job file; required) and `calibration` (FILE relative to the job file, nominal
  // or truth).
  void common(const YAML::Node& root, std::string& name, std::filesystem::path& cell,
              std::string& calibration) {
    const std::filesystem::path dir = file.parent_path();
    name = root["job"] ? root["job"].as<std::string>() : file.stem().string();
    if (!root["cell"])
      fail("cell", "missing: the cell manifest, relative to the job file");
    else
      cell = dir / root["cell"].as<std::string>();
    if (root["calibration"]) {
      calibration = root["calibration"].as<std::string>();
      if (calibration != "nominal" && calibration != "truth")
        calibration = (dir / calibration).string();
    }
  }
  void fail(const std::string& key, const std::string& message) {
    if (status)
      status = make_error(ErrorCode::invalid_argument, key + ": " + message, file.string());
  }
  void only(const YAML::Node& node, const std::string& where, std::set<std::string> known) {
    if (!node || !node.IsMap()) return;
    for (const auto& kv : node) {
      const auto key = kv.first.as<std::string>();
      if (!known.contains(key))
        fail(where + key, "unknown key (known: " + fmt::format("{}", fmt::join(known, ", ")) + ")");
    }
  }
  void number(const YAML::Node& node, const std::string& key, double& value, double lo, double hi,
              const std::string& where = "") {
    if (!node[key]) return;
    try {
      const double v = node[key].as<double>();
      if (!(v >= lo && v <= hi))
        return fail(where + key, fmt::format("{} is outside [{}, {}]", v, lo, hi));
      value = v;
    } catch (const YAML::Exception&) {
      fail(where + key, "must be a number");
    }
  }
  void boolean(const YAML::Node& node, const std::string& key, bool& value,
               const std::string& where = "") {
    if (!node[key]) return;
    try {
      value = node[key].as<bool>();
    } catch (const YAML::Exception&) {
      fail(where + key, "must be true or false");
    }
  }
  void integer(const YAML::Node& node, const std::string& key, int& value, int lo, int hi,
               const std::string& where = "") {
    double v = value;
    number(node, key, v, lo, hi, where);
    if (v != std::floor(v)) return fail(where + key, fmt::format("{} is not a whole number", v));
    value = static_cast<int>(v);
  }
  void vector(const YAML::Node& node, const std::string& key, Eigen::Vector3d& value,
              bool required) {
    if (!node[key]) {
      if (required) fail(key, "missing: three numbers [x, y, z] in mm");
      return;
    }
    try {
      const auto v = node[key].as<std::vector<double>>();
      if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
        return fail(key, "must be three finite numbers [x, y, z]");
      value = {v[0], v[1], v[2]};
    } catch (const YAML::Exception&) {
      fail(key, "must be three numbers [x, y, z]");
    }
  }
  // [X, Y, Z mm, Rx, Ry, Rz deg], as a controller shows a pose or a tool.
  void six(const YAML::Node& node, const std::string& key, std::array<double, 6>& value,
           bool required, const std::string& where = "") {
    if (!node[key]) {
      if (required) fail(where + key, "missing: [X, Y, Z, Rx, Ry, Rz] (mm, deg)");
      return;
    }
    try {
      const auto v = node[key].as<std::vector<double>>();
      bool finite = v.size() == 6;
      for (double x : v) finite = finite && std::isfinite(x);
      if (!finite)
        return fail(where + key, "must be six finite numbers [X, Y, Z, Rx, Ry, Rz] (mm, deg)");
      for (int i = 0; i < 6; ++i) value[i] = v[i];
    } catch (const YAML::Exception&) {
      fail(where + key, "must be six numbers [X, Y, Z, Rx, Ry, Rz] (mm, deg)");
    }
  }
};

}  // namespace seamtrack::cli
