// seamtrack track JOB: a lap-seam weld job (seam_job.hpp): pre-scan and teach, the taught pass,
// and the weld pass with real-time tracking.
#include "commands.hpp"
#include "job_command.hpp"
#include "seam_job.hpp"

namespace seamtrack::cli {

using nlohmann::json;

Command add_track_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "track",
      "a lap-seam job: pre-scan, teach the weld path, follow it, then weld the drawn seam with "
      "real-time tracking");
  struct Options {
    std::string job;
    std::string out;
    std::string calibration;
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("JOB", options->job, "the job file (YAML, examples/jobs/)")->required();
  cmd->add_option("--out", options->out, "folder for the path, the corrections and the plot")
      ->type_name("DIR");
  cmd->add_option("--calibration", options->calibration,
                  "overrides the job's calibration: FILE, nominal or truth")
      ->type_name("FILE|nominal|truth");
  cmd->footer(R"(Example:
  seamtrack track examples/jobs/track-lap-seam.yaml --calibration truth --json track.json
Writes taught-path.json and .csv (points, torch poses, confidence), tracking.csv and tracking.png.
JSON: taught (points, length_mm, residual_rms_mm, weak_points, exported), taught_pass and
tracked_pass (positioning_error_mm: lateral and vertical mean, rms, max against the true edge on
the virtual cell), tracking (corrections, limited, holding, max_correction_mm, data_age_ms,
stopped, message).)");
  return [options, &global] {
    Output out(global.json);
    return run_job_command(
        out, read_seam_job(options->job), options->calibration, options->out,
        [&](CellSession& session, const SeamJob& job, const std::filesystem::path& dir) {
          return run_seam_job(session, job, dir, out);
        },
        [](const json& result) {
          const bool stopped =
              result["tracking"].is_object() && result["tracking"]["stopped"].get<bool>();
          return stopped ? kRuntimeFailure : kSuccess;
        });
  };
}

}  // namespace seamtrack::cli
