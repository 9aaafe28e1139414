#include "seamtrack/calibration.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "seamtrack/atomic_file.hpp"

namespace seamtrack {
namespace {

using nlohmann::json;
using namespace model;

struct Range {
  double min, max;
};

// Plausible values: wide enough for any real head, narrow enough to catch a unit mistake (radians
// for degrees, metres for millimetres) or a corrupted file.
constexpr std::array<Range, kParamCount> kRanges = {{
    {0, 20000},         // cu_px
    {0, 20000},         // cv_px
    {-1e-5, 1e-5},      // k1_per_px2: |k1| r^2 < 10 at r = 1000 px
    {-1e-10, 1e-10},    // k2_per_px4
    {-1e-4, 1e-4},      // p1_per_px
    {-1e-4, 1e-4},      // p2_per_px
    {0.5, 500},         // f_mm
    {1e-4, 0.1},        // du_mm
    {1e-4, 0.1},        // dv_mm
    {1, 5000},          // l_mm
    {1, 89},            // alpha_deg
    {-45, 45},          // theta_deg
    {-5000, 5000},      // hand_eye_x_mm
    {-5000, 5000},      // hand_eye_y_mm
    {-5000, 5000},      // hand_eye_z_mm
    {-360, 360},        // hand_eye_rx_deg
    {-360, 360},        // hand_eye_ry_deg
    {-360, 360},        // hand_eye_rz_deg
    {-100000, 100000},  // user_x_mm
    {-100000, 100000},  // user_y_mm
    {-100000, 100000},  // user_z_mm
    {-360, 360},        // user_rx_deg
    {-360, 360},        // user_ry_deg
    {-360, 360},        // user_rz_deg
}};

Error invalid(std::string_view source, std::string message) {
  return make_error(ErrorCode::invalid_argument, std::move(message), std::string(source));
}

json metadata_json(const CalibrationMetadata& m) {
  json out = {{"created_utc", m.created_utc.empty() ? utc_now() : m.created_utc},
              {"source", m.source},
              {"sensor", m.sensor},
              {"plate", m.plate},
              {"poses", m.poses},
              {"observations", m.observations},
              {"note", m.note}};
  if (m.dev_mm) out["dev_mm"] = *m.dev_mm;
  if (m.axes) {
    json axes = json::object();
    for (int i = 0; i < 3; ++i) {
      const AxisStatistics& a = (*m.axes)[i];
      axes[std::string(1, "xyz"[i])] = {{"mean_mm", a.mean_mm},
                                        {"stdev_mm", a.stdev_mm},
                                        {"min_mm", a.min_mm},
                                        {"max_mm", a.max_mm}};
    }
    out["axes"] = axes;
  }
  return out;
}

// Reads metadata leniently in its optional fields but strictly in their types.
Result<CalibrationMetadata> parse_metadata(const json& m, std::string_view source) {
  CalibrationMetadata out;
  if (!m.is_object()) return invalid(source, "metadata: must be an object");
  try {
    auto text = [&](const char* key, std::string& to) {
      if (m.contains(key)) to = m.at(key).get<std::string>();
    };
    text("created_utc", out.created_utc);
    text("source", out.source);
    text("sensor", out.sensor);
    text("plate", out.plate);
    text("note", out.note);
    if (m.contains("poses")) out.poses = m.at("poses").get<int>();
    if (m.contains("observations")) out.observations = m.at("observations").get<int>();
    if (m.contains("dev_mm")) out.dev_mm = m.at("dev_mm").get<double>();
    if (m.contains("axes")) {
      std::array<AxisStatistics, 3> axes{};
      for (int i = 0; i < 3; ++i) {
        const json& a = m.at("axes").at(std::string(1, "xyz"[i]));
        axes[i] = {a.at("mean_mm").get<double>(), a.at("stdev_mm").get<double>(),
                   a.at("min_mm").get<double>(), a.at("max_mm").get<double>()};
      }
      out.axes = axes;
    }
  } catch (const json::exception& e) {
    return invalid(source, fmt::format("metadata: {}", e.what()));
  }
  return out;
}

}  // namespace

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

Status validate_parameters(const Parameters& parameters) {
  for (std::size_t i = 0; i < kParamCount; ++i) {
    const double value = parameters[i];
    if (!std::isfinite(value))
      return invalid(
          {}, fmt::format("parameters.{}: must be a finite number, got {}", kParamNames[i], value));
    if (value < kRanges[i].min || value > kRanges[i].max)
      return invalid({}, fmt::format("parameters.{}: {} is outside the plausible range [{}, {}]",
                                     kParamNames[i], value, kRanges[i].min, kRanges[i].max));
  }
  return {};
}

Result<std::string> calibration_to_json(const Calibration& calibration) {
  if (Status s = validate_parameters(calibration.parameters); !s) return s.error();
  // JSON has no NaN or infinity: they would be written as null and refused when read back.
  const CalibrationMetadata& m = calibration.metadata;
  if (m.dev_mm && !std::isfinite(*m.dev_mm))
    return invalid({}, fmt::format("metadata.dev_mm: must be finite, got {}", *m.dev_mm));
  if (m.axes)
    for (int i = 0; i < 3; ++i)
      for (double v :
           {(*m.axes)[i].mean_mm, (*m.axes)[i].stdev_mm, (*m.axes)[i].min_mm, (*m.axes)[i].max_mm})
        if (!std::isfinite(v))
          return invalid(
              {}, fmt::format("metadata.axes.{}: statistics must be finite, got {}", "xyz"[i], v));
  json parameters = json::object();
  for (std::size_t i = 0; i < kParamCount; ++i)
    parameters[std::string(kParamNames[i])] = calibration.parameters[i];
  const json out = {{"format", kCalibrationFormat},
                    {"version", kCalibrationFileVersion},
                    {"parameters", parameters},
                    {"metadata", metadata_json(calibration.metadata)}};
  // Text from elsewhere (a scene or sensor name) may not be UTF-8: replace, never throw.
  return out.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

Result<Calibration> parse_calibration(std::string_view text, std::string_view source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    return invalid(source, fmt::format("not valid JSON: {}", e.what()));
  }
  if (!doc.is_object() || doc.value("format", json()) != kCalibrationFormat)
    return invalid(source, fmt::format("not a seamtrack calibration file (expected \"format\": "
                                       "\"{}\")",
                                       kCalibrationFormat));
  const json& version = doc.value("version", json());
  if (!version.is_number_integer() || version.get<int>() != kCalibrationFileVersion)
    return invalid(source, fmt::format("version: {} is not supported; this seamtrack reads "
                                       "version {} (a newer seamtrack wrote it?)",
                                       version.dump(), kCalibrationFileVersion));
  for (const auto& [key, value] : doc.items())
    if (key != "format" && key != "version" && key != "parameters" && key != "metadata")
      return invalid(source, fmt::format("{}: unknown key", key));
  const json& parameters = doc.value("parameters", json());
  if (!parameters.is_object()) return invalid(source, "parameters: missing or not an object");

  Calibration out;
  for (const auto& [key, value] : parameters.items()) {
    const auto* name = std::find(kParamNames.begin(), kParamNames.end(), key);
    if (name == kParamNames.end())
      return invalid(source, fmt::format("parameters.{}: unknown parameter", key));
    // JSON has no NaN; a writer that emitted one wrote null or a string.
    if (!value.is_number())
      return invalid(source,
                     fmt::format("parameters.{}: must be a number, got {}", key, value.dump()));
    out.parameters[static_cast<std::size_t>(name - kParamNames.begin())] = value.get<double>();
  }
  for (std::size_t i = 0; i < kParamCount; ++i)
    if (!parameters.contains(std::string(kParamNames[i])))
      return invalid(source, fmt::format("parameters.{}: missing", kParamNames[i]));
  if (Status s = validate_parameters(out.parameters); !s) return s.error().with_source(source);
  if (doc.contains("metadata")) {
    auto metadata = parse_metadata(doc["metadata"], source);
    if (!metadata) return metadata.error();
    out.metadata = std::move(*metadata);
  }
  return out;
}

Status save_calibration(const Calibration& calibration, const std::filesystem::path& file) {
  auto text = calibration_to_json(calibration);
  if (!text) return text.error().with_source(file.string());
  return write_file_atomically(file, *text);
}

Result<Calibration> load_calibration(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    const int error = errno;
    return make_error(error == ENOENT ? ErrorCode::not_found : ErrorCode::io,
                      fmt::format("cannot open the calibration file: {}", std::strerror(error)),
                      file.string());
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_calibration(text.str(), file.string());
}

}  // namespace seamtrack
