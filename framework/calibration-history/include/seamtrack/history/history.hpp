// The calibration history: every calibration recorded in one SQLite file, so that calibrating can
// be a daily self-check. One row per calibration with a column per parameter, named as in
// model::kParamNames, so the file can also be read with the sqlite3 tool. drift_between() compares
// a calibration with the previous accepted one and flags changes beyond DriftLimits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "seamtrack/error.hpp"
#include "seamtrack/model.hpp"

namespace seamtrack::history {

// The schema version in PRAGMA user_version; files with a newer one are refused.
inline constexpr int kSchemaVersion = 1;

struct HistoryEntry {
  std::int64_t id = 0;           // assigned by record(), increasing; ignored when recording
  std::string created_utc;       // ISO 8601, e.g. 2026-12-14T09:30:00Z; filled by record if empty
  std::string cell;              // the cell manifest's cell name
  std::string sensor;            // plugin or serial number
  std::string plate;             // reference plate name
  bool converged = false;        // the solver's termination
  std::optional<double> dev_mm;  // mean 3D deviation at the solution
  std::vector<std::string> warnings;
  model::Parameters parameters{};
  std::string calibration_file;  // the calibration file written, if any
  bool accepted = false;         // it became the current calibration
  std::string note;
};

class CalibrationHistory {
 public:
  enum class Access {
    read_write,  // creates the file (and the schema) if missing
    read_only,   // the file must exist; nothing is written
  };

  // Opens or creates a history file. Refused: a file that is not an SQLite database, one that holds
  // other tables, a newer schema version, a folder that is not writable (read_write).
  static Result<CalibrationHistory> open(const std::filesystem::path& file,
                                         Access access = Access::read_write);

  CalibrationHistory(CalibrationHistory&&) noexcept;
  CalibrationHistory& operator=(CalibrationHistory&&) noexcept;
  ~CalibrationHistory();

  // Appends one calibration in one transaction; returns its id. Refuses non-finite parameters and
  // DEV (SQLite would store them as NULL).
  Result<std::int64_t> record(const HistoryEntry& entry);
  // The most recently recorded entries first; limit 0 means all.
  [[nodiscard]] Result<std::vector<HistoryEntry>> list(std::size_t limit = 0) const;
  // The latest accepted entry recorded before `id`, if any: what a new calibration is compared
  // with.
  [[nodiscard]] Result<std::optional<HistoryEntry>> previous_accepted(std::int64_t id) const;

  [[nodiscard]] const std::filesystem::path& file() const;

 private:
  struct Database;
  explicit CalibrationHistory(std::unique_ptr<Database> database);
  std::unique_ptr<Database> db_;
};

// The largest change of each parameter class between two calibrations that is not drift. Positions
// and angles are absolute; f, L, dU and dV relative to their previous value; the distortion
// coefficients are not checked (their relative change is meaningless near zero).
struct DriftLimits {
  double position_mm = 0.1;   // *_x/y/z_mm of the hand-eye and the user frame
  double angle_deg = 0.05;    // alpha, theta and the rotations
  double pixel_px = 2.0;      // the principal point
  double relative = 0.005;    // f_mm, du_mm, dv_mm, l_mm: 0.5 %
  double dev_increase = 0.5;  // DEV may rise by 50 %

  // Every limit finite and > 0; the error names the field and its value.
  [[nodiscard]] Status validate() const;
};

struct ParameterChange {
  std::string name;                         // as in model::kParamNames
  double before = 0, after = 0, delta = 0;  // delta = after - before
  std::optional<double> limit;              // largest |delta| allowed, in the parameter's unit
  [[nodiscard]] bool beyond_limit() const;
};

struct DriftReport {
  std::int64_t reference_id = 0;         // the entry compared with
  std::vector<ParameterChange> changes;  // the parameters that changed, in kParamNames order
  // One line per parameter beyond its limit, then the DEV increase, e.g. "hand_eye_x_mm moved
  // 0.32 mm (limit 0.10 mm) since calibration 3 of 2026-12-14T09:30:00Z".
  std::vector<std::string> findings;
  [[nodiscard]] bool drifted() const { return !findings.empty(); }
};

// `entry` compared with `reference` (normally its previous accepted entry).
DriftReport drift_between(const HistoryEntry& reference, const HistoryEntry& entry,
                          const DriftLimits& limits);

}  // namespace seamtrack::history
