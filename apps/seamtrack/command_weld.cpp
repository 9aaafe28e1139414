// seamtrack weld JOB: an adaptive multilayer welding job (weld_job.hpp): scan all round, plan,
// weld layer by layer with a re-scan and a re-plan after each, inspect; journaled, resumable.
#include "commands.hpp"
#include "job_command.hpp"
#include "weld_job.hpp"

namespace seamtrack::cli {

using nlohmann::json;

Command add_weld_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "weld",
      "an adaptive multilayer welding job: scan the groove all round, plan the layers, weld them "
      "with a re-scan and re-plan after each, inspect the result");
  struct Options {
    std::string job;
    std::string out;
    std::string calibration;
    bool resume = false;
    int crash_after = -1;
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("JOB", options->job, "the job file (YAML, examples/jobs/)")->required();
  cmd->add_option("--out", options->out,
                  "folder for the journal and the report (default: the job's name)")
      ->type_name("DIR");
  cmd->add_option("--calibration", options->calibration,
                  "overrides the job's calibration: FILE, nominal or truth")
      ->type_name("FILE|nominal|truth");
  cmd->add_flag("--resume", options->resume,
                "continue an interrupted job from its journal (OUT/job-state.json)");
  cmd->add_option(
         "--crash-after", options->crash_after,
         "a drill of the journal: the process kills itself once N bead sections are welded")
      ->type_name("N");
  cmd->footer(R"(Example:
  seamtrack weld examples/jobs/weld-pipe.yaml --out weld --json weld.json
  seamtrack weld examples/jobs/weld-pipe.yaml --out weld --resume     (after an interruption)
Writes OUT/job-state.json (the journal, after every stage and every bead section), weld.html,
gap-speed.png, fill.png and profiles-N.png. JSON: layers, beads, fill_error_max_pct (worst
section, against the target area), max_deviation_mm (the final surface against the target),
inspection (level, passed, findings), sections, layer_plan; refused and findings when the plan
cannot be welded (nothing is welded then). Exit code 0 when the inspection passes, 1 otherwise.)");
  return [options, &global] {
    Output out(global.json);
    WeldRun run;
    run.resume = options->resume;
    run.crash_after_sections = options->crash_after;
    return run_job_command(
        out, read_weld_job(options->job), options->calibration, options->out,
        [&](CellSession& session, const WeldJob& job, const std::filesystem::path& dir) {
          return run_weld_job(session, job, dir, run, out);
        },
        [](const json& result) {
          const bool passed =
              !result.value("refused", false) && result["inspection"]["passed"].get<bool>();
          return passed ? kSuccess : kRuntimeFailure;
        });
  };
}

}  // namespace seamtrack::cli
