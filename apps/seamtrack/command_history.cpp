// seamtrack history PATH: the calibrations recorded in a history file, newest first, with DEV, the
// parameter changes since the previous accepted calibration and the drift beyond the limits.
#include <algorithm>
#include <cmath>

#include "commands.hpp"
#include "output.hpp"
#include "seamtrack/history/history.hpp"

namespace seamtrack::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// `seamtrack calibrate --out DIR` records into DIR/history.sqlite.
fs::path history_file(const fs::path& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) ? path / "history.sqlite" : path;
}

// The `count` changes largest against their limits, e.g. "hand_eye_x_mm +0.32, cu_px -1.2".
std::string main_changes(const history::DriftReport& report, std::size_t count) {
  std::vector<const history::ParameterChange*> checked;
  for (const auto& change : report.changes)
    if (change.limit) checked.push_back(&change);
  auto share = [](const history::ParameterChange* c) {
    return *c->limit > 0 ? std::abs(c->delta) / *c->limit : HUGE_VAL;
  };
  std::stable_sort(checked.begin(), checked.end(),
                   [&](auto* a, auto* b) { return share(a) > share(b); });
  checked.resize(std::min(count, checked.size()));
  std::string text;
  for (const auto* c : checked)
    text += fmt::format("{}{} {:+.3g}", text.empty() ? "" : ", ", c->name, c->delta);
  return text.empty() ? "no change" : text;
}

json change_json(const history::ParameterChange& c) {
  return {{"name", c.name},
          {"before", c.before},
          {"after", c.after},
          {"delta", c.delta},
          {"limit", c.limit ? json(*c.limit) : json(nullptr)},
          {"beyond_limit", c.beyond_limit()}};
}

std::string limits_text(const history::DriftLimits& l) {
  return fmt::format("{} mm, {} deg, {} px, {} % for f/L/dU/dV, DEV +{} %", l.position_mm,
                     l.angle_deg, l.pixel_px, 100 * l.relative, 100 * l.dev_increase);
}

}  // namespace

Command add_history_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "history", "list the recorded calibrations with DEV, parameter changes and drift");
  struct Options {
    std::string path;
    int limit = 20;
    history::DriftLimits limits;
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("PATH", options->path,
                  "a history file, or a folder holding history.sqlite (calibrate --out DIR)")
      ->required();
  cmd->add_option("--limit", options->limit, "show the N most recent calibrations (0: all)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option("--drift-mm", options->limits.position_mm,
                  "drift limit of the hand-eye and user-frame positions")
      ->capture_default_str()
      ->type_name("X");
  cmd->add_option("--drift-deg", options->limits.angle_deg,
                  "drift limit of alpha, theta and the rotations")
      ->capture_default_str()
      ->type_name("Y");
  cmd->footer(R"(Examples:
  seamtrack history calibration-out
  seamtrack history calibration-out/history.sqlite --limit 0 --drift-mm 0.05 --json history.json
Each calibration is compared with the previous accepted one. Drift: a position moved more than
--drift-mm, an angle more than --drift-deg, the principal point more than 2 px, f, L, dU or dV more
than 0.5 %, or DEV up by more than 50 %. The distortion coefficients are not checked.)");
  return [options, &global] {
    Output out(global.json);
    const fs::path file = history_file(options->path);
    json result{{"file", file.string()}};
    auto failed = [&](const Error& error, std::string_view next, int code) {
      out.fail(error, next);
      result["error"] = error.what();
      return out.finish(result, code);
    };
    if (Status s = options->limits.validate(); !s)
      return failed(s.error(), "give --drift-mm and --drift-deg as numbers > 0", kInvalidInput);
    auto opened =
        history::CalibrationHistory::open(file, history::CalibrationHistory::Access::read_only);
    if (!opened)
      return failed(opened.error(),
                    opened.error().code == ErrorCode::not_found
                        ? "give a history file, or the --out folder of `seamtrack calibrate`"
                        : "",
                    kInvalidInput);
    auto entries = opened->list(static_cast<std::size_t>(options->limit));
    if (!entries) return failed(entries.error(), "", exit_code_for(entries.error()));
    if (entries->empty()) {
      out.say("{}: no calibrations recorded yet", file.string());
      result["entries"] = json::array();
      return out.finish(result, kSuccess);
    }

    out.say("{}: {} calibration{}, newest first; changes since the previous accepted one",
            file.string(), entries->size(), entries->size() == 1 ? "" : "s");
    out.say("  {:>5}  {:<20}  {:>7}  {:<4}  {:<4}  {:>4}  {}", "id", "created_utc", "DEV mm",
            "conv", "acc", "warn", "main changes");
    json rows = json::array();
    std::vector<std::string> findings;
    for (const history::HistoryEntry& entry : *entries) {
      auto previous = opened->previous_accepted(entry.id);
      if (!previous) return failed(previous.error(), "", exit_code_for(previous.error()));
      json row{{"id", entry.id},
               {"created_utc", entry.created_utc},
               {"cell", entry.cell},
               {"sensor", entry.sensor},
               {"plate", entry.plate},
               {"dev_mm", entry.dev_mm ? json(*entry.dev_mm) : json(nullptr)},
               {"converged", entry.converged},
               {"accepted", entry.accepted},
               {"warnings", entry.warnings},
               {"calibration_file", entry.calibration_file},
               {"note", entry.note},
               {"compared_with", nullptr},
               {"changes", json::array()},
               {"drift", json::array()}};
      std::string changes = "(no earlier accepted calibration)";
      if (*previous) {
        const history::DriftReport report =
            history::drift_between(**previous, entry, options->limits);
        row["compared_with"] = report.reference_id;
        for (const auto& change : report.changes) row["changes"].push_back(change_json(change));
        row["drift"] = report.findings;
        for (const auto& finding : report.findings)
          findings.push_back(fmt::format("calibration {}: {}", entry.id, finding));
        changes = fmt::format("vs {}: {}", report.reference_id, main_changes(report, 3));
      }
      out.say("  {:>5}  {:<20}  {:>7}  {:<4}  {:<4}  {:>4}  {}", entry.id, entry.created_utc,
              entry.dev_mm ? fmt::format("{:.3f}", *entry.dev_mm) : "-",
              entry.converged ? "yes" : "no", entry.accepted ? "yes" : "no", entry.warnings.size(),
              changes);
      rows.push_back(std::move(row));
    }
    result["entries"] = std::move(rows);
    result["limits"] = {{"position_mm", options->limits.position_mm},
                        {"angle_deg", options->limits.angle_deg},
                        {"pixel_px", options->limits.pixel_px},
                        {"relative", options->limits.relative},
                        {"dev_increase", options->limits.dev_increase}};
    if (findings.empty()) {
      out.say("no drift beyond the limits ({})", limits_text(options->limits));
    } else {
      out.say("drift beyond the limits ({}):", limits_text(options->limits));
      for (const auto& finding : findings) out.say("  {}", finding);
    }
    return out.finish(result, kSuccess);
  };
}

}  // namespace seamtrack::cli
