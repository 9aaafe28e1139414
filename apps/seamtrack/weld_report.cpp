#include "weld_report.hpp"

#include <fmt/format.h>

#include "seamtrack/atomic_file.hpp"
#include "svg_chart.hpp"
#include "validation_plot.hpp"

namespace seamtrack::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Around the circumference, closed: the first section again at 360 deg.
report::Curve around(const std::string& name, const json& sections, const std::vector<double>& y) {
  report::Curve c{name, {}, {}};
  for (std::size_t s = 0; s < sections.size() && s < y.size(); ++s) {
    c.x.push_back(sections[s]["angle_deg"].get<double>());
    c.y.push_back(y[s]);
  }
  if (!c.x.empty()) {
    c.x.push_back(360);
    c.y.push_back(c.y.front());
  }
  return c;
}

}  // namespace

Status write_weld_report(const fs::path& out_dir, const json& result, const json& profiles) {
  const json& sections = result["sections"];
  const json& layers = result["layer_plan"];

  std::vector<double> gap;
  for (const json& s : sections) gap.push_back(s["root_gap_mm"].get<double>());
  report::Panel gap_panel{"root gap (mm)", {around("measured", sections, gap)}, 0};
  report::Panel speed_panel{"travel speed (mm/s)", {}, 0};
  report::Panel fill_panel{"fill error (%)", {}, 3.0};
  for (const json& layer : layers) {
    const std::string name = fmt::format("layer {}", layer["index"].get<int>() + 1);
    speed_panel.curves.push_back(
        around(name, sections, layer["speed_mm_s"].get<std::vector<double>>()));
    std::vector<double> error;
    for (const json& f : layer["fill"]) error.push_back(f["error_pct"].get<double>());
    fill_panel.curves.push_back(around(name, sections, error));
  }
  std::vector<double> total;
  for (const json& s : sections) total.push_back(s["fill_error_pct"].get<double>());
  report::Panel total_panel{
      "all layers (%)", {around("weld against its target", sections, total)}, 3.0};
  if (Status s = report::write_curves_png(out_dir / "gap-speed.png",
                                          "Root gap and travel speed around the pipe",
                                          "angle (deg)", {gap_panel, speed_panel}, {900, 560});
      !s)
    return s;
  if (Status s = report::write_curves_png(out_dir / "fill.png",
                                          "Fill per layer and section (measured, against the plan)",
                                          "angle (deg)", {fill_panel, total_panel}, {900, 560});
      !s)
    return s;
  // The final profiles, four sections to a figure (a panel needs some 250 px to be read).
  std::vector<std::string> profile_files;
  for (std::size_t first = 0; first < profiles.size(); first += 4) {
    std::vector<report::Panel> panels;
    for (std::size_t s = first; s < std::min(first + 4, profiles.size()); ++s) {
      const json& p = profiles[s];
      const auto lateral = p["lateral_mm"].get<std::vector<double>>();
      panels.push_back(
          {fmt::format("{:.0f} deg: height (mm)", sections[s]["angle_deg"].get<double>()),
           {{"final", lateral, p["height_mm"].get<std::vector<double>>()},
            {"target", lateral, p["target_mm"].get<std::vector<double>>()}},
           0});
    }
    const std::string name = fmt::format("profiles-{}.png", first / 4 + 1);
    if (Status s = report::write_curves_png(
            out_dir / name, "The final cap above the plate line, against the target",
            "across the weld (mm)", panels, {900, 40 + 250 * int(panels.size())});
        !s)
      return s;
    profile_files.push_back(name);
  }

  const json& inspection = result["inspection"];
  std::string html = fmt::format(
      "<!doctype html><html><head><meta charset=\"utf-8\"><title>weld {0}</title>"
      "<style>body{{font-family:sans-serif;max-width:960px;margin:2em auto}}"
      "table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 8px;"
      "text-align:right}}.fail{{color:#b00}}</style></head><body>"
      "<h1>Weld job {0}</h1><p>{1} layers, {2} beads. Fill: worst section {3:.2f} % of its target "
      "area (target 3 %). Largest deviation from the target geometry {4:.3f} mm (tolerance "
      "{5} mm). Inspection at ISO 5817 level {6} ({7}): <b>{8}</b>.</p>",
      xml_escape(result["job"].get<std::string>()), result["layers"].get<int>(),
      result["beads"].get<int>(), result["fill_error_max_pct"].get<double>(),
      result["max_deviation_mm"].get<double>(), inspection["tolerance_mm"].get<double>(),
      inspection["level"].get<std::string>(), inspection["edition"].get<std::string>(),
      inspection["passed"].get<bool>() ? "passed" : "failed");
  html +=
      "<h2>Sections</h2><table><tr><th>section</th><th>angle (deg)</th><th>root gap (mm)</th>"
      "<th>target area (mm²)</th><th>fill error (%)</th><th>deviation (mm)</th>"
      "<th>cap height (mm)</th><th>cap width (mm)</th></tr>";
  for (const json& s : sections)
    html += fmt::format(
        "<tr><td>{}</td><td>{:.0f}</td><td>{:.2f}</td><td>{:.1f}</td><td>{:+.2f}</td>"
        "<td>{:.3f}</td><td>{:.2f}</td><td>{:.1f}</td></tr>",
        s["section"].get<int>(), s["angle_deg"].get<double>(), s["root_gap_mm"].get<double>(),
        s["target_area_mm2"].get<double>(), s["fill_error_pct"].get<double>(),
        s["deviation_mm"].get<double>(), s["cap_height_mm"].get<double>(),
        s["cap_width_mm"].get<double>());
  html +=
      "</table><p><img src=\"gap-speed.png\" width=\"900\"></p>"
      "<p><img src=\"fill.png\" width=\"900\"></p>";
  html +=
      "<h2>Inspection</h2><table><tr><th>section</th><th>imperfection</th>"
      "<th>measured (mm)</th><th>limit (mm)</th><th></th></tr>";
  for (const json& f : inspection["findings"])
    html += fmt::format(
        "<tr{}><td>{}</td><td style=\"text-align:left\">{}</td><td>{:.3f}</td>"
        "<td>{:.2f}</td><td>{}</td></tr>",
        f["passed"].get<bool>() ? "" : " class=\"fail\"", f["section"].get<int>(),
        xml_escape(f["imperfection"].get<std::string>()), f["measured_mm"].get<double>(),
        f["limit_mm"].get<double>(), f["passed"].get<bool>() ? "ok" : "FAILED");
  html += "</table>";
  for (const std::string& f : profile_files)
    html += fmt::format("<p><img src=\"{}\" width=\"900\"></p>", f);
  html +=
      "<p>The job's state, stage by stage: <a href=\"job-state.json\">job-state.json</a>.</p>"
      "</body></html>\n";
  return write_file_atomically(out_dir / "weld.html", html);
}

}  // namespace seamtrack::cli
