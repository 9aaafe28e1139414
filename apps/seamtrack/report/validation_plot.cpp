#include "validation_plot.hpp"

#include "plot.hpp"

namespace seamtrack::report {

using namespace plot;  // NOLINT: the figure helpers

Status write_pose_accuracy_png(const fs::path& file, const std::vector<PoseAccuracy>& poses,
                               double target_y_mm, double target_z_mm, FigureSize size) {
  if (Status s = check_size(size, file); !s) return s;
  if (poses.empty())
    return make_error(ErrorCode::invalid_argument, "no poses to plot", file.string());
  for (const PoseAccuracy& p : poses)
    if (!std::isfinite(p.accuracy_y_mm) || !std::isfinite(p.accuracy_z_mm) ||
        !std::isfinite(p.repeatability_y_mm) || !std::isfinite(p.repeatability_z_mm))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("pose {}: a value is not finite", p.name), file.string());
  cv::Mat img(size.height, size.width, CV_8UC3, kWhite);
  draw_text(img, "Lap-seam edge: accuracy (dot) and repeatability (bar) per pose", {12, 24},
            kTitleScale, kInk);
  const int panel_height = size.height / 2;
  for (int axis = 0; axis < 2; ++axis) {
    const double target = axis == 0 ? target_y_mm : target_z_mm;
    double largest = target;
    for (const PoseAccuracy& p : poses) {
      const double a = axis == 0 ? p.accuracy_y_mm : p.accuracy_z_mm;
      const double r = axis == 0 ? p.repeatability_y_mm : p.repeatability_z_mm;
      largest = std::max(largest, std::abs(a) + r);
    }
    const double top = largest * 1.15;
    const double step = tick_step(2 * top, 6);
    cv::Rect area = plot_area(size.width, panel_height);
    area.y += axis * panel_height - (axis == 0 ? 0 : 24);
    area.height -= axis == 0 ? 16 : 0;
    const Axes ax{area, 0, double(poses.size()), -std::ceil(top / step) * step,
                  std::ceil(top / step) * step};
    draw_y_axis(img, ax, step, axis == 0 ? "along Y (mm)" : "along Z (mm)");
    const cv::Scalar colour = bgr(kAxisColours[axis + 1]);
    for (double t : {-target, target})
      dashed_line(img, {ax.area.x, ax.py(t)}, {ax.area.br().x - 1, ax.py(t)}, kMuted, 1);
    cv::line(img, {ax.area.x, ax.py(0)}, {ax.area.br().x - 1, ax.py(0)}, kMuted, 1);
    for (std::size_t k = 0; k < poses.size(); ++k) {
      const PoseAccuracy& p = poses[k];
      const double a = axis == 0 ? p.accuracy_y_mm : p.accuracy_z_mm;
      const double r = axis == 0 ? p.repeatability_y_mm : p.repeatability_z_mm;
      const int cx = ax.px(double(k) + 0.5);
      cv::line(img, {cx, ax.py(a - r)}, {cx, ax.py(a + r)}, colour, 2);
      cv::line(img, {cx - 6, ax.py(a - r)}, {cx + 6, ax.py(a - r)}, colour, 2);
      cv::line(img, {cx - 6, ax.py(a + r)}, {cx + 6, ax.py(a + r)}, colour, 2);
      cv::circle(img, {cx, ax.py(a)}, 5, colour, cv::FILLED, cv::LINE_AA);
      if (axis == 1)
        draw_text(img, p.name, {cx, ax.area.br().y + 22}, kLabelScale, kInk, Anchor::centre);
    }
    draw_text(img, fmt::format("target +/-{} mm", target), {ax.area.br().x - 4, ax.area.y - 12},
              kLabelScale, kMuted, Anchor::right);
    draw_frame(img, ax);
  }
  return write_png(file, img);
}

}  // namespace seamtrack::report
