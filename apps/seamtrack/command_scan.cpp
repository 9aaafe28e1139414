// seamtrack scan MANIFEST --out DIR: scans the scene with the cell's robot and sensor, turns the
// profiles into 3D with a calibration, and writes a PLY point cloud and a depth image per pass. On
// the virtual cell it also grades the points against the true surface.
#include "commands.hpp"
#include "scan_job.hpp"

namespace seamtrack::cli {

namespace fs = std::filesystem;
using nlohmann::json;

Command add_scan_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "scan", "scan the scene with the cell's robot and sensor; write a PLY and depth images");
  struct Options {
    std::string manifest;
    std::string out;
    std::string calibration = "nominal";
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("MANIFEST", options->manifest, "the cell manifest (YAML)")->required();
  cmd->add_option("--out", options->out, "output folder")->required()->type_name("DIR");
  cmd->add_option("--calibration", options->calibration,
                  "truth (virtual cell), nominal (sensor datasheet) or a calibration FILE")
      ->capture_default_str()
      ->type_name("truth|nominal|FILE");
  cmd->footer(R"(Examples:
  seamtrack scan examples/cells/virtual-small-plate.yaml --out scan --calibration truth
  seamtrack scan cell.yaml --out scan --calibration calibration.json --json scan.json
Points are written in the calibration's user frame; on the virtual cell `truth` puts them in the
scene frame. surface_error_mm (virtual cell) is the distance of each point to the true surface.)");
  return [options, &global] {
    Output out(global.json);
    OpenedCell opened = open_cell(options->manifest, out);
    json result{{"manifest", opened.report}};
    if (!opened.session) return out.finish(result, opened.exit_code);
    CellSession& session = *opened.session;
    if (!session.world) {
      out.fail(make_error(ErrorCode::invalid_argument,
                          "this cell has no `world:` section, so no scene with a scan path; "
                          "scanning a real cell along a taught path comes with calibration",
                          options->manifest));
      return out.finish(result, kInvalidInput);
    }
    auto parameters = choose_calibration(options->calibration, session);
    if (!parameters) {
      out.fail(parameters.error(), "use --calibration truth|nominal|FILE");
      return out.finish(result, exit_code_for(parameters.error()));
    }
    auto summary = scan_scene(session, *parameters, options->calibration, options->out, out);
    if (!summary) {
      out.fail(summary.error(),
               summary.error().code == ErrorCode::io ? "choose a writable --out" : "");
      return out.finish(result, exit_code_for(summary.error()));
    }
    result.update(*summary);
    return out.finish(result, kSuccess);
  };
}

}  // namespace seamtrack::cli
