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

namespace seamtrack::report {

Status write_curves_png(const fs::path& file, const std::string& title, const std::string& x_label,
                        const std::vector<Panel>& panels, FigureSize size) {
  if (Status s = check_size(size, file); !s) return s;
  if (panels.empty()) return make_error(ErrorCode::invalid_argument, "no panels", file.string());
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  for (const Panel& p : panels)
    for (const Curve& c : p.curves) {
      if (c.x.size() != c.y.size())
        return make_error(
            ErrorCode::invalid_argument,
            fmt::format("curve {}: {} x but {} y values", c.name, c.x.size(), c.y.size()),
            file.string());
      for (double x : c.x)
        if (std::isfinite(x)) x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
    }
  if (!(x_hi > x_lo))
    return make_error(ErrorCode::invalid_argument, "nothing to plot", file.string());
  cv::Mat img(size.height, size.width, CV_8UC3, kWhite);
  draw_text(img, title, {12, 24}, kTitleScale, kInk);
  const int panel_height = (size.height - 40) / static_cast<int>(panels.size());
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const Panel& panel = panels[i];
    double lo = panel.target > 0 ? -panel.target : 0, hi = panel.target > 0 ? panel.target : 0;
    for (const Curve& c : panel.curves)
      for (double y : c.y)
        if (std::isfinite(y)) lo = std::min(lo, y), hi = std::max(hi, y);
    if (!(hi > lo)) hi = lo + 1;
    const double margin = 0.08 * (hi - lo);
    const double step = tick_step(hi - lo + 2 * margin, 5);
    cv::Rect area = plot_area(size.width, panel_height);
    area.y += static_cast<int>(i) * panel_height;
    area.height -= 24;
    const Axes ax{area, x_lo, x_hi, std::floor((lo - margin) / step) * step,
                  std::ceil((hi + margin) / step) * step};
    draw_y_axis(img, ax, step, panel.y_label);
    if (i + 1 == panels.size()) draw_x_axis(img, ax, tick_step(x_hi - x_lo, 8), x_label);
    if (panel.target > 0)
      for (double t : {-panel.target, panel.target})
        dashed_line(img, {ax.area.x, ax.py(t)}, {ax.area.br().x - 1, ax.py(t)}, kMuted, 1);
    int legend_x = ax.area.br().x - 4;
    for (std::size_t k = 0; k < panel.curves.size(); ++k) {
      const Curve& c = panel.curves[k];
      // The axis colours first, then three more (orange, purple, grey) for up to six curves.
      static const cv::Scalar kMore[] = {cv::Scalar(0, 140, 230), cv::Scalar(160, 60, 130),
                                         cv::Scalar(120, 120, 120)};
      const cv::Scalar colour = k < 3 ? bgr(kAxisColours[k]) : kMore[(k - 3) % 3];
      std::vector<cv::Point> run;
      auto flush = [&] {
        if (run.size() > 1) cv::polylines(img, run, false, colour, 1, cv::LINE_AA);
        run.clear();
      };
      for (std::size_t j = 0; j < c.x.size(); ++j) {
        if (!std::isfinite(c.x[j]) || !std::isfinite(c.y[j])) {
          flush();
          continue;
        }
        run.emplace_back(ax.px(c.x[j]), ax.py(c.y[j]));
      }
      flush();
      draw_text(img, c.name, {legend_x, ax.area.y - 8}, kLabelScale, colour, Anchor::right);
      legend_x -= text_width(c.name, kLabelScale) + 24;
    }
    draw_frame(img, ax);
  }
  return write_png(file, img);
}

}  // namespace seamtrack::report
