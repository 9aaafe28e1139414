#include "svg_chart.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace seamtrack::cli {
namespace {

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void pad() {
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    if (hi - lo < 1e-12) lo -= 0.5, hi += 0.5;
    const double m = 0.05 * (hi - lo);
    lo -= m;
    hi += m;
  }
};

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about 5 ticks.
double tick_step(const Range& r) {
  const double raw = (r.hi - r.lo) / 5;
  const double p = std::pow(10, std::floor(std::log10(raw)));
  for (double f : {1.0, 2.0, 5.0})
    if (raw <= f * p) return f * p;
  return 10 * p;
}

std::string panel(const Chart& chart, int x0, int width, int height) {
  constexpr int left = 64, right = 16, top = 32, bottom = 48;
  const int pw = width - left - right, ph = height - top - bottom;
  Range rx, ry;
  for (const auto& s : chart.series) {
    for (double v : s.x) rx.add(v);
    for (double v : s.y) ry.add(v);
  }
  rx.pad();
  ry.pad();
  if (chart.equal_axes) {  // widen the narrower range so one unit is as long on both axes
    const double scale = std::max((rx.hi - rx.lo) / pw, (ry.hi - ry.lo) / ph);
    const double cx = (rx.lo + rx.hi) / 2, cy = (ry.lo + ry.hi) / 2;
    rx = {cx - scale * pw / 2, cx + scale * pw / 2};
    ry = {cy - scale * ph / 2, cy + scale * ph / 2};
  }
  auto sx = [&](double v) { return x0 + left + (v - rx.lo) / (rx.hi - rx.lo) * pw; };
  auto sy = [&](double v) { return top + ph - (v - ry.lo) / (ry.hi - ry.lo) * ph; };
  std::string out = fmt::format(
      "<text x='{}' y='20' font-size='14' font-weight='bold'>{}</text>\n"
      "<rect x='{}' y='{}' width='{}' height='{}' fill='none' stroke='#444'/>\n",
      x0 + left, xml_escape(chart.title), x0 + left, top, pw, ph);
  for (int axis = 0; axis < 2; ++axis) {
    const Range& r = axis == 0 ? rx : ry;
    const double step = tick_step(r);
    for (double t = std::ceil(r.lo / step) * step; t <= r.hi; t += step) {
      const double v = std::abs(t) < step * 1e-9 ? 0.0 : t;
      if (axis == 0)
        out += fmt::format(
            "<line x1='{0:.1f}' y1='{1}' x2='{0:.1f}' y2='{2}' stroke='#ddd'/>"
            "<text x='{0:.1f}' y='{3}' font-size='11' text-anchor='middle'>{4:g}</text>\n",
            sx(v), top, top + ph, top + ph + 14, v);
      else
        out += fmt::format(
            "<line x1='{1}' y1='{0:.1f}' x2='{2}' y2='{0:.1f}' stroke='#ddd'/>"
            "<text x='{3}' y='{0:.1f}' font-size='11' text-anchor='end' dy='4'>{4:g}</text>\n",
            sy(v), x0 + left, x0 + left + pw, x0 + left - 4, v);
    }
  }
  out += fmt::format(
      "<text x='{}' y='{}' font-size='12' text-anchor='middle'>{}</text>\n"
      "<text x='{}' y='{}' font-size='12' text-anchor='middle' transform='rotate(-90 {} "
      "{})'>{}</text>\n",
      x0 + left + pw / 2, height - 10, xml_escape(chart.x_label), x0 + 16, top + ph / 2, x0 + 16,
      top + ph / 2, xml_escape(chart.y_label));
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    const std::size_t n = std::min(s.x.size(), s.y.size());
    if (s.markers) {
      for (std::size_t k = 0; k < n; ++k)
        out += fmt::format("<circle cx='{:.1f}' cy='{:.1f}' r='1.6' fill='{}'/>", sx(s.x[k]),
                           sy(s.y[k]), s.colour);
    } else {
      std::string points;
      for (std::size_t k = 0; k < n; ++k)
        points += fmt::format("{:.1f},{:.1f} ", sx(s.x[k]), sy(s.y[k]));
      out += fmt::format("<polyline points='{}' fill='none' stroke='{}' stroke-width='1.5'/>",
                         points, s.colour);
    }
    const int ly = top + 14 + 16 * static_cast<int>(i);
    out += fmt::format(
        "\n<rect x='{}' y='{}' width='10' height='10' fill='{}'/>"
        "<text x='{}' y='{}' font-size='11'>{}</text>\n",
        x0 + left + 8, ly - 9, s.colour, x0 + left + 22, ly, xml_escape(s.label));
  }
  return out;
}

}  // namespace

std::string render_svg(const std::vector<Chart>& panels, int width, int height) {
  std::string out = fmt::format(
      "<svg xmlns='http://www.w3.org/2000/svg' width='{0}' height='{1}' viewBox='0 0 {0} {1}' "
      "font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n",
      width * static_cast<int>(panels.size()), height);
  for (std::size_t i = 0; i < panels.size(); ++i)
    out += panel(panels[i], static_cast<int>(i) * width, width, height);
  return out + "</svg>\n";
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

}  // namespace seamtrack::cli
