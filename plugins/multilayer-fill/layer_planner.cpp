#include "layer_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "seamtrack/options.hpp"

namespace seamtrack::multilayer {

namespace {

// The groove's depth at `lateral`, 0 outside it (the top surfaces are the chord).
double depth_at(const std::vector<Eigen::Vector2d>& profile, double lateral) {
  if (lateral <= profile.front().x() || lateral >= profile.back().x()) return 0;
  auto it = std::upper_bound(profile.begin(), profile.end(), lateral,
                             [](double y, const Eigen::Vector2d& p) { return y < p.x(); });
  const Eigen::Vector2d& b = *it;
  const Eigen::Vector2d& a = *(it - 1);
  const double f = b.x() > a.x() ? (lateral - a.x()) / (b.x() - a.x()) : 0.0;
  return a.y() + f * (b.y() - a.y());
}

std::string section_name(const LayerPlanProblem& p, std::size_t s) {
  return fmt::format("section {} ({:.0f}°)", s, p.sections[s].angle_deg);
}

// A layer's region at one section, sampled across the groove: per sample its lateral position, its
// thickness and the middle of its depth span.
struct Column {
  double lateral, thickness, middle;
};

std::vector<Column> layer_columns(const GrooveSection& section, double top, double bottom, bool cap,
                                  double cap_width, double cap_height, int samples) {
  const double left =
      cap ? std::min(section.profile.front().x(), -cap_width / 2) : section.profile.front().x();
  const double right =
      cap ? std::max(section.profile.back().x(), cap_width / 2) : section.profile.back().x();
  std::vector<Column> columns;
  columns.reserve(std::size_t(samples));
  const double step = (right - left) / samples;
  for (int i = 0; i < samples; ++i) {
    const double y = left + (i + 0.5) * step;
    const double lower = std::min(depth_at(section.profile, y), bottom);
    const double upper = cap ? -crown_height_at(cap_width, cap_height, y) : top;
    const double t = std::max(0.0, lower - upper);
    columns.push_back({y, t * step, 0.5 * (lower + upper)});
  }
  return columns;
}

}  // namespace

double band_area(const std::vector<Eigen::Vector2d>& profile, double from, double to) {
  const double w = to - from;
  if (w <= 0 || profile.size() < 2) return 0;
  auto f = [&](double depth) { return std::clamp(depth - from, 0.0, w); };
  double area = 0;
  for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
    const Eigen::Vector2d& a = profile[k];
    const Eigen::Vector2d& b = profile[k + 1];
    const double dy = b.x() - a.x();
    if (dy <= 0) continue;
    // Where the depth crosses `from` and `to` within the piece: f is linear between them.
    double t[4] = {0, 1, 0, 1};
    int n = 2;
    const double dd = b.y() - a.y();
    if (dd != 0)
      for (double level : {from, to}) {
        const double s = (level - a.y()) / dd;
        if (s > 0 && s < 1) t[n++] = s;
      }
    for (int i = 1; i < n; ++i)  // insertion sort of at most four
      for (int j = i; j > 0 && t[j] < t[j - 1]; --j) std::swap(t[j], t[j - 1]);
    for (int i = 0; i + 1 < n; ++i) {
      const double fa = f(a.y() + t[i] * dd), fb = f(a.y() + t[i + 1] * dd);
      area += 0.5 * (fa + fb) * (t[i + 1] - t[i]) * dy;
    }
  }
  return area;
}

std::pair<double, double> span_at(const std::vector<Eigen::Vector2d>& profile, double depth) {
  double left = 0, right = 0;
  bool found = false;
  for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
    const Eigen::Vector2d& a = profile[k];
    const Eigen::Vector2d& b = profile[k + 1];
    auto crossing = [&]() {
      if (a.y() >= depth && b.y() >= depth) return std::pair{a.x(), b.x()};
      const double s = (depth - a.y()) / (b.y() - a.y());
      const double y = a.x() + s * (b.x() - a.x());
      return a.y() >= depth ? std::pair{a.x(), y} : std::pair{y, b.x()};
    };
    if (a.y() < depth && b.y() < depth) continue;
    const auto [from, to] = crossing();
    if (!found) left = from;
    right = to;
    found = true;
  }
  return {left, right};
}

double crown_area(double width, double height) {
  return 2.0 / 3.0 * width * height;
}

double crown_height_at(double width, double height, double lateral) {
  const double u = 2 * lateral / width;
  return std::abs(u) < 1 ? height * (1 - u * u) : 0.0;
}

Status validate(const LayerPlanProblem& p) {
  OptionChecker check("layer plan");
  const WeldProcess& w = p.process;
  check.in_range("process.wire_diameter_mm", w.wire_diameter_mm, 0.3, 5.0);
  check.in_range("process.wire_feed_m_min", w.wire_feed_m_min, 0.5, 30.0);
  check.in_range("process.deposition_efficiency", w.deposition_efficiency, 0.5, 1.0);
  check.in_range("process.min_travel_mm_s", w.min_travel_mm_s, 0.1, 100.0);
  check.in_range("process.max_travel_mm_s", w.max_travel_mm_s, 0.1, 100.0);
  check.in_range("process.voltage_v", w.voltage_v, 5.0, 60.0);
  check.in_range("process.current_a", w.current_a, 10.0, 1000.0);
  check.in_range("process.arc_efficiency", w.arc_efficiency, 0.1, 1.0);
  check.in_range("process.min_heat_input_kj_mm", w.min_heat_input_kj_mm, 0.0, 10.0);
  check.in_range("process.max_heat_input_kj_mm", w.max_heat_input_kj_mm, 0.01, 10.0);
  check.in_range("process.max_bead_width_mm", w.max_bead_width_mm, 1.0, 50.0);
  check.in_range("process.wall_angle_deg", w.wall_angle_deg, 0.0, 45.0);
  check.in_range("process.overlap_mm", w.overlap_mm, 0.0, 200.0);
  check.in_range("process.start_shift_deg", w.start_shift_deg, 0.0, 360.0);
  check.in_range("layers", p.layers, 1, 50);
  check.in_range("layers_done", p.layers_done, 0, 1000);
  check.in_range("cap_height_mm", p.cap_height_mm, 0.0, 10.0);
  check.in_range("cap_overhang_mm", p.cap_overhang_mm, 0.0, 10.0);
  if (Status s = check.status(); !s) return s;
  auto invalid = [](std::string message) {
    return make_error(ErrorCode::invalid_argument, "layer plan: " + std::move(message));
  };
  if (w.min_travel_mm_s >= w.max_travel_mm_s)
    return invalid(fmt::format("process.min_travel_mm_s ({}) must be below max_travel_mm_s ({})",
                               w.min_travel_mm_s, w.max_travel_mm_s));
  if (w.min_heat_input_kj_mm >= w.max_heat_input_kj_mm)
    return invalid(
        fmt::format("process.min_heat_input_kj_mm ({}) must be below max_heat_input_kj_mm ({})",
                    w.min_heat_input_kj_mm, w.max_heat_input_kj_mm));
  if (p.sections.empty()) return invalid("sections: none");
  for (std::size_t s = 0; s < p.sections.size(); ++s) {
    const GrooveSection& g = p.sections[s];
    if (!(g.length_mm > 0) || !std::isfinite(g.length_mm))
      return invalid(fmt::format("sections[{}].length_mm is {}: it must be > 0", s, g.length_mm));
    if (g.profile.size() < 2)
      return invalid(
          fmt::format("sections[{}].profile has {} points: at least 2", s, g.profile.size()));
    for (std::size_t k = 0; k < g.profile.size(); ++k) {
      if (!g.profile[k].allFinite())
        return invalid(fmt::format("sections[{}].profile[{}] is not finite", s, k));
      if (k > 0 && g.profile[k].x() < g.profile[k - 1].x())
        return invalid(fmt::format("sections[{}].profile: lateral decreases at point {}", s, k));
    }
  }
  return {};
}

Result<Summary> plan_layers(LayerPlanProblem& p, const PlannerOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  if (Status s = validate(p); !s) return s.error();
  p.plan.clear();
  p.findings.clear();
  p.target_area_mm2.clear();
  const std::size_t sections = p.sections.size();
  const WeldProcess& w = p.process;
  const int layers = p.layers;

  // The cap's width: the widest groove plus the overhang on each side.
  double groove_width = 0, deepest = 0, circumference = 0;
  for (const GrooveSection& g : p.sections) {
    groove_width = std::max(groove_width, g.profile.back().x() - g.profile.front().x());
    for (const Eigen::Vector2d& q : g.profile) deepest = std::max(deepest, q.y());
    circumference += g.length_mm;
  }
  const double cap_width = groove_width + 2 * p.cap_overhang_mm;
  const double crown = crown_area(cap_width, p.cap_height_mm);
  // The mean section (weighted by length), between two depths.
  auto mean_band = [&](double from, double to) {
    double sum = 0;
    for (const GrooveSection& g : p.sections) sum += g.length_mm * band_area(g.profile, from, to);
    return sum / circumference;
  };
  for (const GrooveSection& g : p.sections)
    p.target_area_mm2.push_back(band_area(g.profile, 0, deepest) + crown);

  // Layer depths: equal areas on the mean section, the cap's crown in the last.
  const double per_layer = (mean_band(0, deepest) + crown) / layers;
  std::vector<double> bounds{deepest};  // bottoms first: bounds[k] is layer k's bottom
  for (int k = 0; k + 1 < layers; ++k) {
    const double bottom = bounds.back();
    double lo = 0, hi = bottom;
    if (mean_band(0, bottom) <= per_layer) {
      hi = lo = 0;
    } else {
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (mean_band(mid, bottom) > per_layer ? lo : hi) = mid;
      }
    }
    bounds.push_back(0.5 * (lo + hi));
  }
  bounds.push_back(0.0);  // the cap's bottom-most top: the chord (its crown rises above)

  const double deposition = w.deposition_mm3_s();
  const double bead_min = deposition / w.max_travel_mm_s, bead_max = deposition / w.min_travel_mm_s;
  const double overlap_deg = w.overlap_mm / circumference * 360.0;
  for (int k = 0; k < layers; ++k) {
    const bool cap = k == layers - 1;
    PlannedLayer layer;
    layer.index = k;
    layer.bottom_depth_mm = bounds[std::size_t(k)];
    layer.top_depth_mm = cap ? -p.cap_height_mm : bounds[std::size_t(k) + 1];
    double width = cap ? cap_width : 0, most = 0, least = 1e300;
    for (const GrooveSection& g : p.sections) {
      const double area =
          band_area(g.profile, std::max(0.0, bounds[std::size_t(k) + 1]), layer.bottom_depth_mm) +
          (cap ? crown : 0.0);
      layer.area_mm2.push_back(area);
      most = std::max(most, area), least = std::min(least, area);
      if (!cap) {
        const auto [l, r] = span_at(g.profile, layer.top_depth_mm);
        width = std::max(width, r - l);
      }
    }
    // Beads: the fewest whose areas the speed limits allow in every section and which are not
    // wider than the widest bead; if the speed limits allow no count that narrow, the most they
    // allow (wider beads: the torch weaves). If they allow none, the count that leaves the fewest
    // sections out, which are named.
    const int by_width = std::max(1, int(std::ceil(width / w.max_bead_width_mm - 1e-9)));
    int beads = 0, narrowest_feasible = 0, best = by_width, best_bad = int(sections) + 1;
    for (int n = 1; n <= options.max_beads_per_layer; ++n) {
      int bad = 0;
      for (double area : layer.area_mm2)
        if (area / n > bead_max * (1 + 1e-12) || area / n < bead_min * (1 - 1e-12)) ++bad;
      if (bad < best_bad || (bad == best_bad && n <= by_width)) best = n, best_bad = bad;
      if (bad > 0) continue;
      narrowest_feasible = n;
      if (n >= by_width) {
        beads = n;
        break;
      }
    }
    if (beads == 0) beads = narrowest_feasible;
    if (beads == 0) {
      beads = best;
      for (std::size_t s = 0; s < sections; ++s) {
        const double area = layer.area_mm2[s] / beads;
        if (area > bead_max)
          p.findings.push_back(
              {k, s,
               fmt::format("layer {}, {}: {} bead{} of {:.1f} mm² each, but at the slowest travel "
                           "speed ({} mm/s) a bead is at most {:.1f} mm² (the gap is too wide)",
                           k + 1, section_name(p, s), beads, beads == 1 ? "" : "s", area,
                           w.min_travel_mm_s, bead_max)});
        else if (area < bead_min)
          p.findings.push_back(
              {k, s,
               fmt::format("layer {}, {}: {} bead{} of {:.1f} mm² each, but at the fastest travel "
                           "speed ({} mm/s) a bead is at least {:.1f} mm² (too little to fill)",
                           k + 1, section_name(p, s), beads, beads == 1 ? "" : "s", area,
                           w.max_travel_mm_s, bead_min)});
      }
    }
    // Placement: per section the layer cut across into `beads` slices of equal area, each bead
    // aiming at its slice's centroid. Wall beads first, leaning towards their walls.
    std::vector<PlannedBead> slices(static_cast<std::size_t>(beads));
    const double start = std::fmod((p.layers_done + k) * w.start_shift_deg, 360.0);
    for (int j = 0; j < beads; ++j) {
      PlannedBead& b = slices[std::size_t(j)];
      b.layer = k;
      b.slice = j;
      b.work_angle_deg = beads == 1       ? 0.0
                         : j == 0         ? -w.wall_angle_deg
                         : j == beads - 1 ? w.wall_angle_deg
                                          : 0.0;
      b.start_deg = start;
      b.end_deg = start + 360.0 + overlap_deg;
    }
    for (std::size_t s = 0; s < sections; ++s) {
      const std::vector<Column> columns =
          layer_columns(p.sections[s], layer.top_depth_mm, layer.bottom_depth_mm, cap, cap_width,
                        p.cap_height_mm, options.slice_samples);
      double total = 0;
      for (const Column& c : columns) total += c.thickness;
      std::size_t i = 0;
      double before = 0;
      for (int j = 0; j < beads; ++j) {
        const double limit = total * (j + 1) / beads;
        double area = 0, lateral = 0, depth = 0;
        for (; i < columns.size() &&
               (before + columns[i].thickness <= limit + 1e-12 || j == beads - 1);
             ++i) {
          area += columns[i].thickness;
          lateral += columns[i].thickness * columns[i].lateral;
          depth += columns[i].thickness * columns[i].middle;
          before += columns[i].thickness;
        }
        PlannedBead& b = slices[std::size_t(j)];
        const double bead_area = layer.area_mm2[s] / beads;
        const double speed = deposition / bead_area;
        b.lateral_mm.push_back(area > 0 ? lateral / area : 0.0);
        b.depth_mm.push_back(area > 0 ? depth / area
                                      : 0.5 * (layer.top_depth_mm + layer.bottom_depth_mm));
        b.area_mm2.push_back(bead_area);
        b.speed_mm_s.push_back(speed);
        b.heat_input_kj_mm.push_back(w.arc_efficiency * w.voltage_v * w.current_a / speed / 1000);
      }
    }
    // Heat input: each section's speed within the window.
    for (std::size_t s = 0; s < sections; ++s) {
      const double q = slices.front().heat_input_kj_mm[s];
      if (q < w.min_heat_input_kj_mm || q > w.max_heat_input_kj_mm)
        p.findings.push_back(
            {k, s,
             fmt::format("layer {}, {}: heat input {:.2f} kJ/mm at {:.1f} mm/s, outside {}–{} "
                         "kJ/mm",
                         k + 1, section_name(p, s), q, slices.front().speed_mm_s[s],
                         w.min_heat_input_kj_mm, w.max_heat_input_kj_mm)});
    }
    // Welding order: the walls first, then inwards (0, n-1, 1, n-2, ...).
    for (int j = 0, lo = 0, hi = beads - 1; lo <= hi; ++j) {
      PlannedBead b = slices[std::size_t((j % 2 == 0) ? lo++ : hi--)];
      b.order = j;
      layer.beads.push_back(std::move(b));
    }
    p.plan.push_back(std::move(layer));
  }

  Summary summary;
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  summary.iterations = 1;
  std::size_t beads = 0;
  for (const PlannedLayer& l : p.plan) beads += l.beads.size();
  if (p.findings.empty()) {
    summary.termination = Termination::converged;
    summary.message = fmt::format("{} layers, {} beads, {} sections", layers, beads, sections);
  } else {
    summary.termination = Termination::failure;
    summary.message = fmt::format("the plan cannot be welded: {} finding{}", p.findings.size(),
                                  p.findings.size() == 1 ? "" : "s");
  }
  return summary;
}

}  // namespace seamtrack::multilayer
