// The weld job's report: weld.html with three figures (gap and travel speed around the
// circumference, the fill of each layer per section, the final profile against the target at each
// section, four to a figure) and the JSON summary's numbers in tables.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "seamtrack/error.hpp"

namespace seamtrack::cli {

// `result` is the job's JSON summary (weld_job.hpp); `profiles` per section {lateral_mm,
// height_mm, target_mm}: the final cross-section above the plate line and the target's.
Status write_weld_report(const std::filesystem::path& out_dir, const nlohmann::json& result,
                         const nlohmann::json& profiles);

}  // namespace seamtrack::cli
