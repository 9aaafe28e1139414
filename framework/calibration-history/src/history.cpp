#include "seamtrack/history/history.hpp"

#include "seamtrack/calibration.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <ctime>
#include <initializer_list>
#include <string_view>
#include <system_error>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sqlite3.h>
#include <nlohmann/json.hpp>

namespace seamtrack::history {
namespace {

namespace fs = std::filesystem;
using model::kParamCount;
using model::kParamNames;

// The metadata columns in the order of every SELECT; the parameters follow, in kParamNames order.
enum Column : int {
  col_id,
  col_created_utc,
  col_cell,
  col_sensor,
  col_plate,
  col_converged,
  col_dev_mm,
  col_warnings,
  col_calibration_file,
  col_accepted,
  col_note,
  kMetadataColumnCount
};
constexpr std::array<std::string_view, kMetadataColumnCount> kMetadataColumns = {
    "id",       "created_utc",      "cell",     "sensor", "plate", "converged", "dev_mm",
    "warnings", "calibration_file", "accepted", "note"};

// The SQL below is assembled from these constant column names only; every value is bound.
std::string column_list(std::size_t first_metadata_column) {
  std::string out;
  for (std::size_t i = first_metadata_column; i < kMetadataColumns.size(); ++i)
    out += fmt::format("{}, ", kMetadataColumns[i]);
  for (std::size_t i = 0; i < kParamCount; ++i)
    out += fmt::format("{}{}", kParamNames[i], i + 1 < kParamCount ? ", " : "");
  return out;
}

std::string create_table_sql() {
  // AUTOINCREMENT: an id is never reused, so "calibration 3" keeps meaning one calibration.
  std::string sql =
      "CREATE TABLE calibrations (\n"
      "  id INTEGER PRIMARY KEY AUTOINCREMENT,\n"
      "  created_utc TEXT NOT NULL,\n"
      "  cell TEXT NOT NULL,\n"
      "  sensor TEXT NOT NULL,\n"
      "  plate TEXT NOT NULL,\n"
      "  converged INTEGER NOT NULL CHECK (converged IN (0, 1)),\n"
      "  dev_mm REAL,\n"
      "  warnings TEXT NOT NULL,  -- a JSON array of strings\n"
      "  calibration_file TEXT NOT NULL,\n"
      "  accepted INTEGER NOT NULL CHECK (accepted IN (0, 1)),\n"
      "  note TEXT NOT NULL";
  for (std::string_view name : kParamNames) sql += fmt::format(",\n  {} REAL NOT NULL", name);
  return sql + ")";
}

struct StatementDeleter {
  void operator()(sqlite3_stmt* statement) const { sqlite3_finalize(statement); }
};
using Statement = std::unique_ptr<sqlite3_stmt, StatementDeleter>;

// Rolls an open transaction back unless it was committed.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) {}
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction() {
    if (db_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void committed() { db_ = nullptr; }

 private:
  sqlite3* db_;
};

// What went wrong in SQLite terms, what it means for a history file, and what to do about it.
Error sqlite_error(sqlite3* db, const fs::path& file, std::string_view doing) {
  const int code = db ? sqlite3_extended_errcode(db) : SQLITE_NOMEM;
  const char* message = db ? sqlite3_errmsg(db) : sqlite3_errstr(code);
  ErrorCode kind = ErrorCode::io;
  std::string_view next;
  switch (code & 0xff) {
    case SQLITE_NOTADB:
      kind = ErrorCode::invalid_argument;
      next = "move it away or choose another file";
      break;
    case SQLITE_CORRUPT:
      kind = ErrorCode::invalid_argument;
      next = "the database is damaged; restore it from a backup or move it away";
      break;
    case SQLITE_CANTOPEN:
      next = "check that the folder exists and that it and the file are writable";
      break;
    case SQLITE_READONLY:
    case SQLITE_PERM:
      next = "check the permissions of the file and of its folder";
      break;
    case SQLITE_FULL:
      next = "the disk is full";
      break;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      kind = ErrorCode::unavailable;
      next = "another process holds the file locked; try again";
      break;
    case SQLITE_CONSTRAINT:
    case SQLITE_MISMATCH:
      kind = ErrorCode::invalid_argument;
      break;
    default:
      break;
  }
  return make_error(kind,
                    next.empty() ? fmt::format("{}: {}", doing, message)
                                 : fmt::format("{}: {}; {}", doing, message, next),
                    file.string());
}

std::string_view type_name(int sqlite_type) {
  switch (sqlite_type) {
    case SQLITE_INTEGER:
      return "an integer";
    case SQLITE_FLOAT:
      return "a number";
    case SQLITE_TEXT:
      return "text";
    case SQLITE_BLOB:
      return "a blob";
    default:
      return "NULL";
  }
}

}  // namespace

struct CalibrationHistory::Database {
  Database(sqlite3* handle, fs::path path) : db(handle), file(std::move(path)) {}
  ~Database() { sqlite3_close_v2(db); }
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  sqlite3* db;
  fs::path file;
  bool writable = false;
  bool has_table = true;  // false for an empty database opened read-only

  Error error(std::string_view doing) const { return sqlite_error(db, file, doing); }
  Error invalid(std::string message) const {
    return make_error(ErrorCode::invalid_argument, std::move(message), file.string());
  }

  Result<Statement> prepare(const std::string& sql) const {
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), static_cast<int>(sql.size() + 1), &statement,
                           nullptr) != SQLITE_OK)
      return error("cannot read the calibration history");
    return Statement(statement);
  }

  Status execute(const std::string& sql, std::string_view doing) const {
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) return error(doing);
    return {};
  }

  // The integer a PRAGMA yields.
  Result<std::int64_t> integer(const std::string& sql) const {
    auto statement = prepare(sql);
    if (!statement) return statement.error();
    if (sqlite3_step(statement->get()) != SQLITE_ROW)
      return error("cannot read the calibration history");
    return sqlite3_column_int64(statement->get(), 0);
  }

  Status prepare_schema(bool write);
  Status check_columns() const;
  Result<HistoryEntry> read_row(sqlite3_stmt* statement) const;
  Result<std::vector<HistoryEntry>> select(const std::string& tail,
                                           std::initializer_list<std::int64_t> values) const;
};

// Inside one IMMEDIATE transaction when writing, so that two processes creating the same file
// cannot both create the table.
Status CalibrationHistory::Database::prepare_schema(bool write) {
  std::optional<Transaction> transaction;
  if (write) {
    if (Status s = execute("BEGIN IMMEDIATE", "cannot open the calibration history"); !s) return s;
    transaction.emplace(db);
  }
  const auto version = integer("PRAGMA user_version");
  if (!version) return version.error();
  if (*version > kSchemaVersion)
    return make_error(ErrorCode::incompatible,
                      fmt::format("calibration history schema version {} is newer than this "
                                  "seamtrack reads ({}); use a newer seamtrack to read it",
                                  *version, kSchemaVersion),
                      file.string());
  if (*version == 0) {
    auto statement = prepare("SELECT name FROM sqlite_master ORDER BY name");
    if (!statement) return statement.error();
    std::vector<std::string> objects;
    while (sqlite3_step(statement->get()) == SQLITE_ROW)
      objects.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(statement->get(), 0)));
    if (!objects.empty())
      return invalid(fmt::format(
          "an SQLite database, but not a calibration history (it holds {}); choose another file",
          fmt::join(objects, ", ")));
    if (!write) {
      has_table = false;
      return {};
    }
    if (Status s = execute(create_table_sql(), "cannot create the calibration history"); !s)
      return s;
    if (Status s = execute(fmt::format("PRAGMA user_version = {}", kSchemaVersion),
                           "cannot create the calibration history");
        !s)
      return s;
  } else if (Status s = check_columns(); !s) {
    return s;
  }
  if (write) {
    if (Status s = execute("COMMIT", "cannot open the calibration history"); !s) return s;
    transaction->committed();
  }
  return {};
}

Status CalibrationHistory::Database::check_columns() const {
  auto statement = prepare("PRAGMA table_info(calibrations)");
  if (!statement) return statement.error();
  std::vector<std::string> present;
  while (sqlite3_step(statement->get()) == SQLITE_ROW)
    present.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(statement->get(), 1)));
  auto missing = [&](std::string_view name) {
    return std::find(present.begin(), present.end(), name) == present.end();
  };
  if (present.empty())
    return invalid(
        fmt::format("schema version {} but no table `calibrations`: not a calibration "
                    "history; choose another file",
                    kSchemaVersion));
  for (std::string_view name : kMetadataColumns)
    if (missing(name))
      return invalid(fmt::format("table calibrations: column {} is missing", name));
  for (std::string_view name : kParamNames)
    if (missing(name))
      return invalid(fmt::format("table calibrations: column {} is missing", name));
  return {};
}

Result<HistoryEntry> CalibrationHistory::Database::read_row(sqlite3_stmt* statement) const {
  HistoryEntry entry;
  entry.id = sqlite3_column_int64(statement, col_id);
  auto wrong_type = [&](std::string_view column, int type, std::string_view wanted) {
    return invalid(fmt::format("calibration {}: column {} holds {}, not {}", entry.id, column,
                               type_name(type), wanted));
  };
  auto text = [&](int column, std::string& to) -> Status {
    const int type = sqlite3_column_type(statement, column);
    if (type != SQLITE_TEXT) return wrong_type(kMetadataColumns[column], type, "text");
    to = reinterpret_cast<const char*>(sqlite3_column_text(statement, column));
    return {};
  };
  auto flag = [&](int column, bool& to) -> Status {
    const int type = sqlite3_column_type(statement, column);
    const std::int64_t value = sqlite3_column_int64(statement, column);
    if (type != SQLITE_INTEGER || (value != 0 && value != 1))
      return wrong_type(kMetadataColumns[column], type, "0 or 1");
    to = value == 1;
    return {};
  };
  auto number = [&](int column, std::string_view name) -> Result<double> {
    const int type = sqlite3_column_type(statement, column);
    if (type != SQLITE_FLOAT && type != SQLITE_INTEGER) return wrong_type(name, type, "a number");
    return sqlite3_column_double(statement, column);
  };
  std::string warnings;
  if (Status s = first_error(text(col_created_utc, entry.created_utc), text(col_cell, entry.cell),
                             text(col_sensor, entry.sensor), text(col_plate, entry.plate),
                             flag(col_converged, entry.converged), text(col_warnings, warnings),
                             text(col_calibration_file, entry.calibration_file),
                             flag(col_accepted, entry.accepted), text(col_note, entry.note));
      !s)
    return s.error();
  if (sqlite3_column_type(statement, col_dev_mm) != SQLITE_NULL) {
    auto dev = number(col_dev_mm, "dev_mm");
    if (!dev) return dev.error();
    entry.dev_mm = *dev;
  }
  const auto parsed = nlohmann::json::parse(warnings, nullptr, false);
  if (!parsed.is_array() ||
      !std::all_of(parsed.begin(), parsed.end(), [](const auto& w) { return w.is_string(); }))
    return invalid(
        fmt::format("calibration {}: column warnings is not a JSON array of strings", entry.id));
  for (const auto& w : parsed) entry.warnings.push_back(w.template get<std::string>());
  for (std::size_t i = 0; i < kParamCount; ++i) {
    auto value = number(kMetadataColumnCount + static_cast<int>(i), kParamNames[i]);
    if (!value) return value.error();
    entry.parameters[i] = *value;
  }
  return entry;
}

Result<std::vector<HistoryEntry>> CalibrationHistory::Database::select(
    const std::string& tail, std::initializer_list<std::int64_t> values) const {
  std::vector<HistoryEntry> entries;
  if (!has_table) return entries;
  auto statement = prepare(fmt::format("SELECT {} FROM calibrations {}", column_list(0), tail));
  if (!statement) return statement.error();
  int index = 0;
  for (std::int64_t value : values) sqlite3_bind_int64(statement->get(), ++index, value);
  int rc;
  while ((rc = sqlite3_step(statement->get())) == SQLITE_ROW) {
    auto entry = read_row(statement->get());
    if (!entry) return entry.error();
    entries.push_back(std::move(entry).value());
  }
  if (rc != SQLITE_DONE) return error("cannot read the calibration history");
  return entries;
}

CalibrationHistory::CalibrationHistory(std::unique_ptr<Database> database)
    : db_(std::move(database)) {}
CalibrationHistory::CalibrationHistory(CalibrationHistory&&) noexcept = default;
CalibrationHistory& CalibrationHistory::operator=(CalibrationHistory&&) noexcept = default;
CalibrationHistory::~CalibrationHistory() = default;

const fs::path& CalibrationHistory::file() const {
  return db_->file;
}

Result<CalibrationHistory> CalibrationHistory::open(const fs::path& file, Access access) {
  const bool write = access == Access::read_write;
  std::error_code ec;
  if (fs::is_directory(file, ec))
    return make_error(ErrorCode::invalid_argument,
                      "is a folder, not a calibration history file (history.sqlite)",
                      file.string());
  if (!write && !fs::exists(file, ec))
    return make_error(ErrorCode::not_found, "no calibration history here: the file does not exist",
                      file.string());
  sqlite3* handle = nullptr;
  const int rc = sqlite3_open_v2(
      file.c_str(), &handle,
      write ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE : SQLITE_OPEN_READONLY, nullptr);
  auto db = std::make_unique<Database>(handle, file);
  db->writable = write;
  if (rc != SQLITE_OK) return db->error("cannot open the calibration history");
  sqlite3_extended_result_codes(handle, 1);
  sqlite3_busy_timeout(handle, 5000);  // a calibration being recorded elsewhere takes milliseconds
  // SQLite silently opens a write-protected file read-only.
  if (write && sqlite3_db_readonly(handle, "main") == 1)
    return make_error(ErrorCode::io,
                      "the calibration history is read-only; check the permissions of the file "
                      "and of its folder",
                      file.string());
  // The rollback journal with full sync: one writer a day needs no WAL, and a history on a network
  // share stays safe (WAL needs shared memory).
  if (write) {
    if (Status s = db->execute("PRAGMA synchronous = FULL", "cannot open the calibration history");
        !s)
      return s.error();
  }
  if (Status s = db->prepare_schema(write); !s) return s.error();
  return CalibrationHistory(std::move(db));
}

Result<std::int64_t> CalibrationHistory::record(const HistoryEntry& entry) {
  for (std::size_t i = 0; i < kParamCount; ++i)
    if (!std::isfinite(entry.parameters[i]))
      return db_->invalid(fmt::format("parameters.{}: must be a finite number, got {}",
                                      kParamNames[i], entry.parameters[i]));
  if (entry.dev_mm && !std::isfinite(*entry.dev_mm))
    return db_->invalid(fmt::format("dev_mm: must be a finite number, got {}", *entry.dev_mm));
  if (!db_->writable)
    return make_error(ErrorCode::invalid_state,
                      "the calibration history was opened read-only; open it with "
                      "Access::read_write to record",
                      db_->file.string());

  std::string placeholders;
  for (std::size_t i = 1; i < kMetadataColumns.size() + kParamCount; ++i)
    placeholders += i > 1 ? ", ?" : "?";
  auto statement = db_->prepare(
      fmt::format("INSERT INTO calibrations ({}) VALUES ({})", column_list(1), placeholders));
  if (!statement) return statement.error();
  sqlite3_stmt* s = statement->get();
  // Bind indexes are 1-based and skip the id: the column index of each metadata field.
  auto bind_text = [s](int column, const std::string& value) {
    sqlite3_bind_text(s, column, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
  };
  bind_text(col_created_utc, entry.created_utc.empty() ? utc_now() : entry.created_utc);
  bind_text(col_cell, entry.cell);
  bind_text(col_sensor, entry.sensor);
  bind_text(col_plate, entry.plate);
  sqlite3_bind_int(s, col_converged, entry.converged ? 1 : 0);
  if (entry.dev_mm)
    sqlite3_bind_double(s, col_dev_mm, *entry.dev_mm);
  else
    sqlite3_bind_null(s, col_dev_mm);
  bind_text(col_warnings, nlohmann::json(entry.warnings)
                              .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  bind_text(col_calibration_file, entry.calibration_file);
  sqlite3_bind_int(s, col_accepted, entry.accepted ? 1 : 0);
  bind_text(col_note, entry.note);
  for (std::size_t i = 0; i < kParamCount; ++i)
    sqlite3_bind_double(s, kMetadataColumnCount + static_cast<int>(i), entry.parameters[i]);
  // One INSERT in autocommit mode is one transaction: the row is there in full or not at all.
  if (sqlite3_step(s) != SQLITE_DONE) return db_->error("cannot record the calibration");
  return sqlite3_last_insert_rowid(db_->db);
}

Result<std::vector<HistoryEntry>> CalibrationHistory::list(std::size_t limit) const {
  // LIMIT -1: no limit.
  return db_->select("ORDER BY id DESC LIMIT ?",
                     {limit == 0 ? std::int64_t{-1} : static_cast<std::int64_t>(limit)});
}

Result<std::optional<HistoryEntry>> CalibrationHistory::previous_accepted(std::int64_t id) const {
  auto entries = db_->select("WHERE accepted = 1 AND id < ? ORDER BY id DESC LIMIT 1", {id});
  if (!entries) return entries.error();
  if (entries->empty()) return std::optional<HistoryEntry>{};
  return std::optional<HistoryEntry>{std::move(entries->front())};
}

// ---- drift ----

namespace {

enum class LimitKind { position, angle, pixel, relative, unchecked };

LimitKind limit_kind(std::size_t parameter) {
  using namespace model;
  switch (static_cast<Param>(parameter)) {
    case cu_px:
    case cv_px:
      return LimitKind::pixel;
    case k1_per_px2:
    case k2_per_px4:
    case p1_per_px:
    case p2_per_px:
      return LimitKind::unchecked;
    case f_mm:
    case du_mm:
    case dv_mm:
    case l_mm:
      return LimitKind::relative;
    case alpha_deg:
    case theta_deg:
    case hand_eye_rx_deg:
    case hand_eye_ry_deg:
    case hand_eye_rz_deg:
    case user_rx_deg:
    case user_ry_deg:
    case user_rz_deg:
      return LimitKind::angle;
    case hand_eye_x_mm:
    case hand_eye_y_mm:
    case hand_eye_z_mm:
    case user_x_mm:
    case user_y_mm:
    case user_z_mm:
    case kParamCount:
      break;
  }
  return LimitKind::position;
}

// Enough decimals to show the limit with two significant digits: 0.10, 0.050, 2.00.
int decimals_for(double limit) {
  if (!(limit > 0) || !std::isfinite(limit)) return 6;
  return std::clamp(1 - static_cast<int>(std::floor(std::log10(limit))), 2, 9);
}

Status positive(std::string_view field, double value) {
  if (std::isfinite(value) && value > 0) return {};
  return make_error(
      ErrorCode::invalid_argument,
      fmt::format("drift limits: {} must be a finite number > 0, got {}", field, value));
}

}  // namespace

Status DriftLimits::validate() const {
  return first_error(positive("position_mm", position_mm), positive("angle_deg", angle_deg),
                     positive("pixel_px", pixel_px), positive("relative", relative),
                     positive("dev_increase", dev_increase));
}

bool ParameterChange::beyond_limit() const {
  return limit && std::abs(delta) > *limit;
}

DriftReport drift_between(const HistoryEntry& reference, const HistoryEntry& entry,
                          const DriftLimits& limits) {
  DriftReport report;
  report.reference_id = reference.id;
  const std::string since =
      fmt::format("since calibration {} of {}", reference.id, reference.created_utc);
  for (std::size_t i = 0; i < kParamCount; ++i) {
    const double before = reference.parameters[i], after = entry.parameters[i];
    if (before == after) continue;
    ParameterChange change{std::string(kParamNames[i]), before, after, after - before, {}};
    const double moved = std::abs(change.delta);
    const LimitKind kind = limit_kind(i);
    std::string finding;
    switch (kind) {
      case LimitKind::unchecked:
        break;
      case LimitKind::relative: {
        change.limit = limits.relative * std::abs(before);
        const int d = decimals_for(limits.relative * 100);
        finding = fmt::format("{} moved {:.{}f} mm = {:.{}f} % (limit {:.{}f} %) {}", change.name,
                              moved, decimals_for(*change.limit), 100 * moved / std::abs(before), d,
                              100 * limits.relative, d, since);
        break;
      }
      case LimitKind::position:
      case LimitKind::angle:
      case LimitKind::pixel: {
        const auto [limit, unit] = kind == LimitKind::position ? std::pair{limits.position_mm, "mm"}
                                   : kind == LimitKind::angle  ? std::pair{limits.angle_deg, "deg"}
                                                               : std::pair{limits.pixel_px, "px"};
        change.limit = limit;
        const int d = decimals_for(limit);
        finding = fmt::format("{} moved {:.{}f} {} (limit {:.{}f} {}) {}", change.name, moved, d,
                              unit, limit, d, unit, since);
        break;
      }
    }
    if (change.beyond_limit()) report.findings.push_back(std::move(finding));
    report.changes.push_back(std::move(change));
  }
  if (reference.dev_mm && entry.dev_mm && *reference.dev_mm > 0) {
    const double rise = (*entry.dev_mm - *reference.dev_mm) / *reference.dev_mm;
    if (rise > limits.dev_increase)
      report.findings.push_back(fmt::format(
          "DEV rose from {:.3f} mm to {:.3f} mm (+{:.0f} %, limit +{:.0f} %) {}", *reference.dev_mm,
          *entry.dev_mm, 100 * rise, 100 * limits.dev_increase, since));
  }
  return report;
}

}  // namespace seamtrack::history
