// The calibration history: what is recorded comes back exactly, newest first, across reopening;
// files it cannot read are refused with a message naming them; drift flags exactly the changes
// beyond their limits.
#include "seamtrack/history/history.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

namespace seamtrack::history {
namespace {

namespace fs = std::filesystem;
using namespace model;

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "in: " << (text)

Parameters sample_parameters() {
  return {640.5,  512.25, 1.5e-8, -2.5e-14, 3e-7,    -4e-7, 16.0,  0.0055,
          0.0055, 120.0,  30.0,   0.5,      10.1,    -20.2, 250.3, 0.1 + 0.2,
          -0.7,   90.0,   800.0,  -300.5,   -100.25, 0.01,  -0.02, 179.9};
}

HistoryEntry sample_entry() {
  HistoryEntry e;
  e.created_utc = "2026-12-14T09:30:00Z";
  e.cell = "virtual-small-plate";
  e.sensor = "simulated-profilometer SN 0042";
  e.plate = "cone-plate-small";
  e.converged = true;
  e.dev_mm = 0.052123456789;
  e.warnings = {"pose 7: 3 holes at the scan's edge rejected",
                "alpha_deg and l_mm correlate 0.93, \"quotes\", commas, ünïcode"};
  e.parameters = sample_parameters();
  e.calibration_file = "out/calibration.json";
  e.accepted = true;
  e.note = "daily check; it's 'quoted'";
  return e;
}

// Runs SQL on a file with the SQLite C API, as a user with the sqlite3 tool would.
void raw_exec(const fs::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  EXPECT_EQ(rc, SQLITE_OK) << (message ? message : "");
  sqlite3_free(message);
  sqlite3_close(db);
}

class HistoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "history-test-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  [[nodiscard]] fs::path file() const { return dir_ / "history.sqlite"; }

  CalibrationHistory open_history() {
    auto history = CalibrationHistory::open(file());
    EXPECT_TRUE(history.ok()) << history.error().what();
    return std::move(history).value();
  }

  fs::path dir_;
};

void expect_same_entry(const HistoryEntry& a, const HistoryEntry& b) {
  EXPECT_EQ(a.created_utc, b.created_utc);
  EXPECT_EQ(a.cell, b.cell);
  EXPECT_EQ(a.sensor, b.sensor);
  EXPECT_EQ(a.plate, b.plate);
  EXPECT_EQ(a.converged, b.converged);
  EXPECT_EQ(a.dev_mm, b.dev_mm);  // exact: SQLite REAL is the same 8-byte double
  EXPECT_EQ(a.warnings, b.warnings);
  for (std::size_t i = 0; i < kParamCount; ++i)
    EXPECT_EQ(a.parameters[i], b.parameters[i]) << kParamNames[i];
  EXPECT_EQ(a.calibration_file, b.calibration_file);
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_EQ(a.note, b.note);
}

TEST_F(HistoryTest, RecordedEntryComesBackWithEveryFieldExact) {
  CalibrationHistory history = open_history();
  const HistoryEntry entry = sample_entry();
  auto id = history.record(entry);
  ASSERT_TRUE(id.ok()) << id.error().what();
  EXPECT_EQ(*id, 1);
  auto entries = history.list();
  ASSERT_TRUE(entries.ok()) << entries.error().what();
  ASSERT_EQ(entries->size(), 1u);
  EXPECT_EQ(entries->front().id, 1);
  expect_same_entry(entries->front(), entry);
}

TEST_F(HistoryTest, EntryWithoutDevWarningsOrTimeKeepsThemEmptyAndGetsTheCurrentTime) {
  CalibrationHistory history = open_history();
  HistoryEntry entry = sample_entry();
  entry.created_utc.clear();
  entry.dev_mm.reset();
  entry.warnings.clear();
  entry.converged = false;
  entry.accepted = false;
  ASSERT_TRUE(history.record(entry).ok());
  auto entries = history.list();
  ASSERT_TRUE(entries.ok()) << entries.error().what();
  const HistoryEntry& back = entries->front();
  EXPECT_FALSE(back.dev_mm.has_value());
  EXPECT_TRUE(back.warnings.empty());
  EXPECT_FALSE(back.converged);
  EXPECT_FALSE(back.accepted);
  EXPECT_TRUE(std::regex_match(back.created_utc, std::regex(R"(20\d\d-\d\d-\d\dT\d\d:\d\d:\d\dZ)")))
      << back.created_utc;
}

TEST_F(HistoryTest, ListIsNewestFirstAndHonoursTheLimit) {
  CalibrationHistory history = open_history();
  for (int i = 0; i < 5; ++i) {
    HistoryEntry entry = sample_entry();
    entry.note = fmt::format("run {}", i + 1);
    entry.parameters[hand_eye_x_mm] += i;
    auto id = history.record(entry);
    ASSERT_TRUE(id.ok()) << id.error().what();
    EXPECT_EQ(*id, i + 1);
  }
  auto all = history.list();
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ((*all)[i].id, 5 - i);
    EXPECT_EQ((*all)[i].note, fmt::format("run {}", 5 - i));
    EXPECT_EQ((*all)[i].parameters[hand_eye_x_mm], 10.1 + (4 - i));
  }
  auto two = history.list(2);
  ASSERT_TRUE(two.ok());
  ASSERT_EQ(two->size(), 2u);
  EXPECT_EQ((*two)[0].id, 5);
  EXPECT_EQ((*two)[1].id, 4);
}

TEST_F(HistoryTest, EntriesPersistAcrossReopeningAndIdsContinue) {
  {
    CalibrationHistory history = open_history();
    ASSERT_TRUE(history.record(sample_entry()).ok());
    ASSERT_TRUE(history.record(sample_entry()).ok());
  }
  CalibrationHistory history = open_history();
  HistoryEntry third = sample_entry();
  third.note = "after reopening";
  auto id = history.record(third);
  ASSERT_TRUE(id.ok());
  EXPECT_EQ(*id, 3);

  auto reader = CalibrationHistory::open(file(), CalibrationHistory::Access::read_only);
  ASSERT_TRUE(reader.ok()) << reader.error().what();
  auto entries = reader->list();
  ASSERT_TRUE(entries.ok());
  ASSERT_EQ(entries->size(), 3u);
  EXPECT_EQ(entries->front().note, "after reopening");
  expect_same_entry((*entries)[2], sample_entry());
}

TEST_F(HistoryTest, SecondConnectionSeesWhatTheFirstRecorded) {
  CalibrationHistory writer = open_history();
  CalibrationHistory reader = open_history();
  ASSERT_TRUE(writer.record(sample_entry()).ok());
  auto entries = reader.list();
  ASSERT_TRUE(entries.ok());
  EXPECT_EQ(entries->size(), 1u);
  ASSERT_TRUE(reader.record(sample_entry()).ok());
  auto from_writer = writer.list();
  ASSERT_TRUE(from_writer.ok());
  EXPECT_EQ(from_writer->size(), 2u);
}

TEST_F(HistoryTest, TableHasAColumnPerParameterNamedAsInTheModel) {
  CalibrationHistory history = open_history();
  ASSERT_TRUE(history.record(sample_entry()).ok());
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(file().c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  for (std::size_t i = 0; i < kParamCount; ++i) {
    const std::string sql = fmt::format("SELECT {} FROM calibrations WHERE id = 1", kParamNames[i]);
    sqlite3_stmt* statement = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    ASSERT_EQ(sqlite3_step(statement), SQLITE_ROW);
    EXPECT_EQ(sqlite3_column_double(statement, 0), sample_parameters()[i]) << kParamNames[i];
    sqlite3_finalize(statement);
  }
  sqlite3_stmt* version = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &version, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(version), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(version, 0), kSchemaVersion);
  sqlite3_finalize(version);
  sqlite3_close(db);
}

TEST_F(HistoryTest, NewerSchemaVersionIsRefusedNamingTheFileAndBothVersions) {
  { CalibrationHistory history = open_history(); }
  raw_exec(file(), "PRAGMA user_version = 99");
  for (auto access :
       {CalibrationHistory::Access::read_write, CalibrationHistory::Access::read_only}) {
    auto history = CalibrationHistory::open(file(), access);
    ASSERT_FALSE(history.ok());
    EXPECT_EQ(history.error().code, ErrorCode::incompatible);
    EXPECT_EQ(history.error().source, file().string());
    EXPECT_EQ(history.error().message,
              "calibration history schema version 99 is newer than this seamtrack reads (1); use a "
              "newer seamtrack to read it");
  }
}

TEST_F(HistoryTest, FileThatIsNotADatabaseIsRefusedAndLeftAlone) {
  const std::string text = "seamtrack_scene: 1\nkind: cone-plate\n" + std::string(2000, 'x');
  std::ofstream(file()) << text;
  for (auto access :
       {CalibrationHistory::Access::read_write, CalibrationHistory::Access::read_only}) {
    auto history = CalibrationHistory::open(file(), access);
    ASSERT_FALSE(history.ok());
    EXPECT_EQ(history.error().code, ErrorCode::invalid_argument);
    EXPECT_EQ(history.error().source, file().string());
    EXPECT_CONTAINS(history.error().message, "file is not a database");
    EXPECT_CONTAINS(history.error().message, "move it away or choose another file");
  }
  EXPECT_EQ(fs::file_size(file()), text.size());
}

TEST_F(HistoryTest, OtherSqliteDatabaseIsRefusedWithoutAddingTheTable) {
  raw_exec(file(), "CREATE TABLE points (x REAL, y REAL)");
  auto history = CalibrationHistory::open(file());
  ASSERT_FALSE(history.ok());
  EXPECT_EQ(history.error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(history.error().message,
            "an SQLite database, but not a calibration history (it holds points); choose another "
            "file");
  raw_exec(file(), "CREATE TABLE calibrations (x REAL)");  // fails if open() had created it
}

TEST_F(HistoryTest, TableWithAMissingParameterColumnIsRefusedNamingIt) {
  { CalibrationHistory history = open_history(); }
  raw_exec(file(), "ALTER TABLE calibrations DROP COLUMN theta_deg");
  auto history = CalibrationHistory::open(file());
  ASSERT_FALSE(history.ok());
  EXPECT_EQ(history.error().message, "table calibrations: column theta_deg is missing");
}

TEST_F(HistoryTest, ParameterEditedToTextIsReportedWithItsCalibrationAndColumn) {
  CalibrationHistory history = open_history();
  ASSERT_TRUE(history.record(sample_entry()).ok());
  ASSERT_TRUE(history.record(sample_entry()).ok());
  raw_exec(file(), "UPDATE calibrations SET f_mm = 'sixteen' WHERE id = 2");
  auto entries = history.list();
  ASSERT_FALSE(entries.ok());
  EXPECT_EQ(entries.error().message, "calibration 2: column f_mm holds text, not a number");
}

TEST_F(HistoryTest, NonFiniteParameterIsRefusedNamingItAndNothingIsRecorded) {
  CalibrationHistory history = open_history();
  HistoryEntry entry = sample_entry();
  entry.parameters[l_mm] = std::nan("");
  auto id = history.record(entry);
  ASSERT_FALSE(id.ok());
  EXPECT_EQ(id.error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(id.error().message, "parameters.l_mm: must be a finite number, got nan");
  auto entries = history.list();
  ASSERT_TRUE(entries.ok());
  EXPECT_TRUE(entries->empty());
}

TEST_F(HistoryTest, MissingFileOpenedReadOnlyIsNotFoundAndNotCreated) {
  auto history = CalibrationHistory::open(file(), CalibrationHistory::Access::read_only);
  ASSERT_FALSE(history.ok());
  EXPECT_EQ(history.error().code, ErrorCode::not_found);
  EXPECT_EQ(history.error().source, file().string());
  EXPECT_FALSE(fs::exists(file()));
}

TEST_F(HistoryTest, ReadOnlyHistoryRefusesToRecord) {
  { CalibrationHistory history = open_history(); }
  auto history = CalibrationHistory::open(file(), CalibrationHistory::Access::read_only);
  ASSERT_TRUE(history.ok()) << history.error().what();
  auto id = history->record(sample_entry());
  ASSERT_FALSE(id.ok());
  EXPECT_EQ(id.error().code, ErrorCode::invalid_state);
  EXPECT_CONTAINS(id.error().message, "opened read-only");
}

TEST_F(HistoryTest, FileInAMissingFolderIsAnIoErrorSayingWhatToCheck) {
  const fs::path missing = dir_ / "no-such-folder" / "history.sqlite";
  auto history = CalibrationHistory::open(missing);
  ASSERT_FALSE(history.ok());
  EXPECT_EQ(history.error().code, ErrorCode::io);
  EXPECT_EQ(history.error().source, missing.string());
  EXPECT_CONTAINS(history.error().message, "unable to open database file");
  EXPECT_CONTAINS(history.error().message, "check that the folder exists");
}

TEST_F(HistoryTest, WriteProtectedFileIsRefusedForWriting) {
  if (geteuid() == 0) GTEST_SKIP() << "running as root: write protection does not apply";
  { CalibrationHistory history = open_history(); }
  fs::permissions(file(), fs::perms::owner_read);
  auto history = CalibrationHistory::open(file());
  ASSERT_FALSE(history.ok());
  EXPECT_EQ(history.error().code, ErrorCode::io);
  EXPECT_CONTAINS(history.error().message, "read-only");
  EXPECT_TRUE(CalibrationHistory::open(file(), CalibrationHistory::Access::read_only).ok());
}

TEST_F(HistoryTest, FolderIsRefusedAsAHistoryFile) {
  auto history = CalibrationHistory::open(dir_);
  ASSERT_FALSE(history.ok());
  EXPECT_EQ(history.error().code, ErrorCode::invalid_argument);
  EXPECT_CONTAINS(history.error().message, "is a folder");
}

TEST_F(HistoryTest, PreviousAcceptedSkipsRejectedEntries) {
  CalibrationHistory history = open_history();
  HistoryEntry accepted = sample_entry(), rejected = sample_entry();
  rejected.accepted = false;
  ASSERT_TRUE(history.record(accepted).ok());  // 1
  ASSERT_TRUE(history.record(rejected).ok());  // 2
  ASSERT_TRUE(history.record(accepted).ok());  // 3
  ASSERT_TRUE(history.record(rejected).ok());  // 4
  auto expect_previous = [&](std::int64_t id, std::optional<std::int64_t> previous) {
    auto found = history.previous_accepted(id);
    ASSERT_TRUE(found.ok()) << found.error().what();
    ASSERT_EQ(found->has_value(), previous.has_value()) << "before " << id;
    if (previous) {
      EXPECT_EQ((*found)->id, *previous) << "before " << id;
    }
  };
  expect_previous(1, std::nullopt);
  expect_previous(2, 1);
  expect_previous(3, 1);
  expect_previous(4, 3);
  expect_previous(5, 3);
}

// ---- drift ----

HistoryEntry reference_entry() {
  HistoryEntry e = sample_entry();
  e.id = 3;
  e.dev_mm = 0.05;
  return e;
}

TEST(DriftLimits, DefaultsAreValidAndEachBadFieldIsNamed) {
  EXPECT_TRUE(DriftLimits{}.validate().ok());
  DriftLimits limits;
  limits.angle_deg = -0.1;
  ASSERT_FALSE(limits.validate().ok());
  EXPECT_EQ(limits.validate().error().message,
            "drift limits: angle_deg must be a finite number > 0, got -0.1");
  limits = {};
  limits.relative = std::nan("");
  EXPECT_CONTAINS(limits.validate().error().message, "relative must be a finite number > 0");
}

TEST(Drift, FlagsExactlyTheChangesBeyondTheirLimits) {
  const HistoryEntry reference = reference_entry();
  HistoryEntry entry = reference;
  entry.id = 5;
  Parameters& p = entry.parameters;
  p[hand_eye_x_mm] += 0.32;  // beyond 0.1 mm
  p[user_y_mm] += 0.09;      // below
  p[hand_eye_z_mm] -= 0.2;   // beyond, downwards
  p[alpha_deg] += 0.06;      // beyond 0.05 deg
  p[theta_deg] += 0.04;      // below
  p[cu_px] += 2.5;           // beyond 2 px
  p[cv_px] -= 1.9;           // below
  p[f_mm] *= 1.006;          // beyond 0.5 %
  p[l_mm] *= 1.004;          // below
  p[k1_per_px2] *= 10;       // distortion: not checked
  entry.dev_mm = 0.08;       // +60 %, beyond +50 %

  const DriftReport report = drift_between(reference, entry, DriftLimits{});
  EXPECT_EQ(report.reference_id, 3);
  const std::string since = " since calibration 3 of 2026-12-14T09:30:00Z";
  EXPECT_EQ(report.findings, (std::vector<std::string>{
                                 "cu_px moved 2.50 px (limit 2.00 px)" + since,
                                 "f_mm moved 0.096 mm = 0.60 % (limit 0.50 %)" + since,
                                 "alpha_deg moved 0.060 deg (limit 0.050 deg)" + since,
                                 "hand_eye_x_mm moved 0.32 mm (limit 0.10 mm)" + since,
                                 "hand_eye_z_mm moved 0.20 mm (limit 0.10 mm)" + since,
                                 "DEV rose from 0.050 mm to 0.080 mm (+60 %, limit +50 %)" + since,
                             }));
  EXPECT_TRUE(report.drifted());

  std::vector<std::string> changed;
  for (const ParameterChange& c : report.changes) changed.push_back(c.name);
  EXPECT_EQ(changed,
            (std::vector<std::string>{"cu_px", "cv_px", "k1_per_px2", "f_mm", "l_mm", "alpha_deg",
                                      "theta_deg", "hand_eye_x_mm", "hand_eye_z_mm", "user_y_mm"}));
  const ParameterChange& x = report.changes[7];
  EXPECT_EQ(x.before, 10.1);
  EXPECT_EQ(x.after, 10.1 + 0.32);
  EXPECT_EQ(x.delta, (10.1 + 0.32) - 10.1);
  EXPECT_EQ(x.limit, 0.1);
  EXPECT_TRUE(x.beyond_limit());
  EXPECT_FALSE(report.changes[2].limit.has_value());  // k1
  EXPECT_FALSE(report.changes[2].beyond_limit());
  EXPECT_DOUBLE_EQ(*report.changes[3].limit, 0.005 * 16.0);  // f: relative to its value
  EXPECT_NEAR(report.changes[1].delta, -1.9, 1e-12);
}

TEST(Drift, NothingIsFlaggedJustBelowEveryLimit) {
  const HistoryEntry reference = reference_entry();
  HistoryEntry entry = reference;
  Parameters& p = entry.parameters;
  p[cu_px] += 1.99;
  p[du_mm] *= 1.0049;
  p[theta_deg] -= 0.049;
  p[hand_eye_rz_deg] += 0.049;
  p[user_x_mm] -= 0.099;
  p[p2_per_px] = 1e-5;
  entry.dev_mm = 0.05 * 1.49;
  const DriftReport report = drift_between(reference, entry, DriftLimits{});
  EXPECT_TRUE(report.findings.empty()) << report.findings.front();
  EXPECT_EQ(report.changes.size(), 6u);
  for (const ParameterChange& c : report.changes) EXPECT_FALSE(c.beyond_limit()) << c.name;
}

TEST(Drift, LimitsAreConfigurable) {
  const HistoryEntry reference = reference_entry();
  HistoryEntry entry = reference;
  entry.parameters[hand_eye_x_mm] += 0.32;
  entry.parameters[user_rx_deg] += 0.03;
  DriftLimits limits;
  limits.position_mm = 0.5;
  limits.angle_deg = 0.02;
  const DriftReport report = drift_between(reference, entry, limits);
  EXPECT_EQ(report.findings,
            (std::vector<std::string>{"user_rx_deg moved 0.030 deg (limit 0.020 deg) since "
                                      "calibration 3 of 2026-12-14T09:30:00Z"}));
}

TEST(Drift, IdenticalCalibrationsOrMissingDevGiveNoChangesAndNoFindings) {
  const HistoryEntry reference = reference_entry();
  HistoryEntry entry = reference;
  entry.dev_mm.reset();
  const DriftReport report = drift_between(reference, entry, DriftLimits{});
  EXPECT_TRUE(report.changes.empty());
  EXPECT_FALSE(report.drifted());
}

}  // namespace
}  // namespace seamtrack::history
