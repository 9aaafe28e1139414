// The calibration file: the 24 parameters of the measurement model (seamtrack/model.hpp) with
// units in their names, and where they came from. JSON, versioned, written atomically; the format
// is described in docs/model.md.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "seamtrack/error.hpp"
#include "seamtrack/model.hpp"

namespace seamtrack {

inline constexpr std::string_view kCalibrationFormat = "seamtrack-calibration";
inline constexpr int kCalibrationFileVersion = 1;

// Deviations of the measured reference points from the plate, along one axis of the plate frame.
struct AxisStatistics {
  double mean_mm = 0, stdev_mm = 0, min_mm = 0, max_mm = 0;
};

struct CalibrationMetadata {
  std::string created_utc;       // ISO 8601, e.g. 2026-12-14T09:30:00Z; filled by save if empty
  std::string source;            // what produced it: "seamtrack calibrate", "datasheet", ...
  std::string sensor;            // the sensor it belongs to (plugin or serial number)
  std::string plate;             // reference plate name, if calibrated on one
  std::optional<double> dev_mm;  // mean 3D deviation at the solution
  std::optional<std::array<AxisStatistics, 3>> axes;  // X, Y, Z statistics
  int poses = 0;                                      // scans used
  int observations = 0;                               // reference points used
  std::string note;
};

struct Calibration {
  model::Parameters parameters{};
  CalibrationMetadata metadata;
};

// The current time in UTC as ISO 8601 to the second, e.g. 2026-12-14T09:30:00Z (the metadata's
// created_utc).
std::string utc_now();

// Every parameter finite and inside its plausible range (docs/model.md); the error names the
// field, its value and the range.
Status validate_parameters(const model::Parameters& parameters);

// JSON text of a calibration (validated first).
Result<std::string> calibration_to_json(const Calibration& calibration);
// Parses and validates; `source` names the file in messages. Refuses other formats and versions,
// unknown, missing, non-numeric, NaN and out-of-range parameters.
Result<Calibration> parse_calibration(std::string_view text, std::string_view source);

// Atomic: temporary file, fsync, rename. A failed save leaves the previous file untouched.
Status save_calibration(const Calibration& calibration, const std::filesystem::path& file);
Result<Calibration> load_calibration(const std::filesystem::path& file);

}  // namespace seamtrack
