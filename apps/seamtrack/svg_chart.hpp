// Minimal SVG line/scatter charts for reports: no dependency, readable in any browser.
#pragma once

#include <string>
#include <vector>

namespace seamtrack::cli {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::string colour = "#1f77b4";
  bool markers = false;  // dots instead of a polyline
};

struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  bool equal_axes = false;  // same scale on both axes (plans, paths)
};

// Text for an SVG or HTML page: <, > and & as entities.
std::string xml_escape(const std::string& s);

// Panels side by side, each width x height pixels, with axes, ticks, labels and a legend.
std::string render_svg(const std::vector<Chart>& panels, int width = 520, int height = 400);

}  // namespace seamtrack::cli
