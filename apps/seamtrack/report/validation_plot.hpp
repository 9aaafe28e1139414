// The lap-seam validation figure (the paper's Fig. 6): per pose, the accuracy (mean deviation
// from REF) along Y and along Z, each with its repeatability as an error bar, against the targets.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "calibration_report.hpp"
#include "seamtrack/error.hpp"

namespace seamtrack::report {

struct PoseAccuracy {
  std::string name;  // "REF", "+DZ", ...
  double accuracy_y_mm = 0, accuracy_z_mm = 0;
  double repeatability_y_mm = 0, repeatability_z_mm = 0;
};

// Two panels (Y above, Z below), one slot per pose: the accuracy as a dot, ± the repeatability as
// a whisker, the targets ±target_y_mm and ±target_z_mm dashed. Values must be finite.
Status write_pose_accuracy_png(const std::filesystem::path& file,
                               const std::vector<PoseAccuracy>& poses, double target_y_mm,
                               double target_z_mm, FigureSize size = {800, 640});

}  // namespace seamtrack::report

namespace seamtrack::report {

// Curves against one x axis, in panels stacked top to bottom: each panel its own y axis, its
// curves in the axis colours (the first in red, then green, blue; then orange, purple, grey), and
// ±target dashed when given.
struct Curve {
  std::string name;
  std::vector<double> x, y;  // same length; non-finite points are gaps
};
struct Panel {
  std::string y_label;
  std::vector<Curve> curves;
  double target = 0;  // > 0: ±target dashed
};
Status write_curves_png(const std::filesystem::path& file, const std::string& title,
                        const std::string& x_label, const std::vector<Panel>& panels,
                        FigureSize size = {900, 640});

}  // namespace seamtrack::report
