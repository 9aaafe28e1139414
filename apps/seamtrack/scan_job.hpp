// Scanning a whole scene on the virtual cell: every pass of the scene's scan, triangulated with a
// calibration, written as a PLY and depth images, and graded against the true surface. Used by
// `seamtrack scan` and `seamtrack demo`.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cell_session.hpp"
#include "seamtrack/model.hpp"

namespace seamtrack::cli {

// The parameters named by --calibration: "truth" (virtual cell only, for evaluation), "nominal"
// (the sensor's datasheet), or a calibration file.
Result<model::Parameters> choose_calibration(const std::string& choice, CellSession& session);

// Scans the world's scene pass by pass and writes `out`/points.ply and `out`/depth-pass-N.png.
// Returns the summary: points, profiles, passes, surface_error_mm {rms, p99, max}, files.
// `session` must have a world.
Result<nlohmann::json> scan_scene(CellSession& session, const model::Parameters& p,
                                  const std::string& calibration_name,
                                  const std::filesystem::path& out_dir, const Output& out);

}  // namespace seamtrack::cli
