// What the job commands (`track`, `weld`) share: read the job, apply the command line's
// calibration, open the job's cell, run, and report through Output with the right exit code.
#pragma once

#include <filesystem>
#include <string>

#include "cell_session.hpp"
#include "output.hpp"

namespace seamtrack::cli {

// `run(session, job, out_dir)` returns Result<json>; `exit_code(result)` judges a finished run.
template <class Job, class RunFn, class ExitFn>
int run_job_command(const Output& out, Result<Job> job, const std::string& calibration,
                    const std::string& out_option, RunFn&& run, ExitFn&& exit_code) {
  if (!job) {
    out.fail(job.error());
    return out.finish({{"error", job.error().what()}}, exit_code_for(job.error()));
  }
  if (!calibration.empty()) job->calibration = calibration;
  OpenedCell opened = open_cell(job->cell, out);
  nlohmann::json result{{"manifest", opened.report}};
  if (!opened.session) return out.finish(result, opened.exit_code);
  const std::filesystem::path out_dir =
      out_option.empty() ? std::filesystem::path(job->name) : std::filesystem::path(out_option);
  auto summary = run(*opened.session, *job, out_dir);
  if (!summary) {
    out.fail(summary.error());
    result["error"] = summary.error().what();
    return out.finish(result, exit_code_for(summary.error()));
  }
  result.update(*summary);
  return out.finish(result, exit_code(result));
}

}  // namespace seamtrack::cli
