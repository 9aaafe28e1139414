// seamtrack calibrate MANIFEST --out DIR: the cone-plate calibration of the cell's scanner (all 24
// parameters in one optimisation), with its report and history entry.
#include "calibration_job.hpp"
#include "commands.hpp"

namespace seamtrack::cli {

using nlohmann::json;

Command add_calibrate_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd = app.add_subcommand(
      "calibrate", "calibrate the scanner on the cone-hole reference plate (all 24 parameters)");
  struct Options {
    std::string manifest;
    std::string out;
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("MANIFEST", options->manifest, "the cell manifest (YAML)")->required();
  cmd->add_option("--out", options->out,
                  "the cell's calibration folder: calibration.json, report/, history.sqlite")
      ->required()
      ->type_name("DIR");
  cmd->footer(R"(Examples:
  seamtrack calibrate examples/cells/virtual-small-plate.yaml --out calibration
  seamtrack calibrate cell.yaml --out /var/lib/seamtrack/cell1 --json result.json
  seamtrack history /var/lib/seamtrack/cell1
The manifest names a cone-plate detector and a calibration optimiser, and may have a
`calibration:` section (plate_pose, distance_mm, tilt_deg, ...; docs/calibration.md). Only a
converged calibration without warnings is written as DIR/calibration.json; otherwise it is kept as
DIR/calibration-candidate.json and the last good calibration stays. Exit code 1 when not accepted.)");
  return [options, &global] {
    Output out(global.json);
    OpenedCell opened = open_cell(options->manifest, out);
    json result{{"manifest", opened.report}};
    if (!opened.session) return out.finish(result, opened.exit_code);
    auto settings = parse_calibration_settings(opened.session->check.manifest.calibration);
    if (!settings) {
      out.fail(settings.error(), "fix the manifest's `calibration:` section");
      return out.finish(result, kInvalidInput);
    }
    auto calibrated = run_calibration(*opened.session, *settings, options->out, out);
    if (!calibrated) {
      out.fail(calibrated.error(), "the previous calibration (if any) is unchanged");
      return out.finish(result, exit_code_for(calibrated.error()));
    }
    result.update(*calibrated);
    const bool accepted = (*calibrated)["accepted"].get<bool>();
    return out.finish(result, accepted ? kSuccess : kRuntimeFailure);
  };
}

}  // namespace seamtrack::cli
