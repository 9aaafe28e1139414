// seamtrack validate lap-seam MANIFEST: the paper's lap-seam validation experiment on the virtual
// cell (lap_validation.hpp).
#include "commands.hpp"
#include "lap_validation.hpp"
#include "scan_job.hpp"

namespace seamtrack::cli {

using nlohmann::json;

Command add_validate_command(CLI::App& app, const GlobalOptions& global) {
  auto* cmd =
      app.add_subcommand("validate", "the paper's validation experiments on the virtual cell");
  cmd->require_subcommand(1);
  auto* lap = cmd->add_subcommand(
      "lap-seam",
      "the lap-seam edge from seven poses (REF, ±DZ, ±RX, ±RY), repeated: accuracy and "
      "repeatability along Y and Z, and a plot like the paper's Fig. 6");
  struct Options {
    std::string manifest;
    std::string out = "lap-seam-validation";
    std::string calibration = "nominal";
    LapValidationOptions run;
  };
  auto options = std::make_shared<Options>();
  lap->add_option("MANIFEST", options->manifest, "the cell manifest (YAML)")->required();
  lap->add_option("--calibration", options->calibration,
                  "the calibration the cell has (FILE, from seamtrack calibrate), or nominal "
                  "(the sensor's datasheet), or truth (virtual cell, for evaluation)")
      ->capture_default_str()
      ->type_name("FILE|nominal|truth");
  lap->add_option("--out", options->out, "folder for the plot and the edge points (CSV)")
      ->capture_default_str()
      ->type_name("DIR");
  lap->add_option("--repeats", options->run.repeats, "scans per pose")
      ->capture_default_str()
      ->check(CLI::Range(2, 1000));
  lap->add_option("--length", options->run.length_mm, "mm of edge per scan")
      ->capture_default_str()
      ->check(CLI::Range(5.0, 10000.0));
  lap->add_option("--dz", options->run.dz_mm, "mm of the ±DZ poses")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  lap->add_option("--rx", options->run.rx_deg, "degrees of the ±RX poses")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 45.0));
  lap->add_option("--ry", options->run.ry_deg, "degrees of the ±RY poses")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 45.0));
  lap->add_option("--detector", options->run.detector,
                  "the detector's id (default: the cell's "
                  "lap-seam detector)");
  lap->footer(R"(Examples:
  seamtrack calibrate examples/cells/calibrate-small-plate-wide.yaml --out cal
  seamtrack validate lap-seam examples/cells/validate-lap-seam.yaml --calibration cal/calibration.json --json v.json
JSON: poses (each name, accuracy_y_mm, accuracy_z_mm, repeatability_y_mm, repeatability_z_mm,
profiles, edges, mean_confidence, truth_error_y_mm, truth_error_z_mm), targets, passed, plot.
Accuracy is the mean deviation of the edge from REF's, repeatability the average scatter over
the repeats, both per 1 mm of seam; the seam frame has X along the edge, Z its normal.)");
  return [options, &global] {
    Output out(global.json);
    OpenedCell opened = open_cell(options->manifest, out);
    json result{{"manifest", opened.report}};
    if (!opened.session) return out.finish(result, opened.exit_code);
    CellSession& session = *opened.session;
    auto parameters = choose_calibration(options->calibration, session);
    if (!parameters) {
      out.fail(parameters.error(), "use --calibration FILE|nominal|truth");
      return out.finish(result, exit_code_for(parameters.error()));
    }
    auto summary = validate_lap_seam(session, *parameters, options->calibration, options->run,
                                     options->out, out);
    if (!summary) {
      out.fail(summary.error());
      return out.finish(result, exit_code_for(summary.error()));
    }
    result.update(*summary);
    return out.finish(result, kSuccess);
  };
}

}  // namespace seamtrack::cli
