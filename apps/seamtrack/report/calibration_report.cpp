#include "calibration_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <system_error>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "plot.hpp"
#include "seamtrack/atomic_file.hpp"

namespace seamtrack::report {
namespace {

using namespace plot;  // NOLINT: the figure helpers

namespace fs = std::filesystem;

constexpr std::string_view kSource = "calibration report";
constexpr std::array<std::string_view, 3> kAxisNames = {"X", "Y", "Z"};
constexpr std::array<std::string_view, 3> kHistogramFiles = {"histogram-x.png", "histogram-y.png",
                                                             "histogram-z.png"};
constexpr std::string_view kPoseFile = "residuals-by-pose.png";
constexpr std::string_view kHtmlFile = "report.html";

// ---- HTML
// ----------------------------------------------------------------------------------------

std::string escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Parameters span px, mm, degrees and 1e-8 / px^2: significant digits, not decimals.
std::string value(double v) {
  return std::isfinite(v) ? fmt::format("{:.8g}", v) : "n/a";
}
std::string difference(double v) {
  return std::isfinite(v) ? fmt::format("{:+.3g}", v) : "n/a";
}

constexpr std::string_view kStyle = R"(
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222;
       padding: 0 1em; }
h1 { margin-bottom: 0.2em; }
.subtitle { color: #555; margin-top: 0; }
.verdict { padding: 0.8em 1em; border-radius: 6px; font-size: 1.1em; margin: 1em 0; }
.verdict.ok { background: #e3f4e1; border: 2px solid #2ca02c; }
.verdict.fail { background: #fbe3e3; border: 2px solid #d62728; }
.verdict .message { font-size: 0.9em; color: #444; }
ul.warnings li { color: #8a4b00; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; }
td { text-align: right; font-variant-numeric: tabular-nums; }
thead th { background: #f2f2f2; }
tbody th { text-align: left; font-weight: normal; font-family: monospace; }
tr.fixed td, tr.fixed th { color: #888; background: #f8f8f8; }
.axis-x { color: #d62728; } .axis-y { color: #2ca02c; } .axis-z { color: #1f77b4; }
img { max-width: 100%; height: auto; border: 1px solid #ddd; margin: 0.3em 0; }
.note { color: #555; font-size: 0.9em; }
pre { background: #f6f6f6; padding: 1em; overflow-x: auto; }
)";

void stats_section(std::string& out, const std::array<AxisStats, 3>& stats, std::size_t n) {
  out += "<h2>Final deviations of the reference points (mm)</h2>\n";
  out += "<table class=\"deviations\">\n<thead><tr><th></th>";
  for (int a = 0; a < 3; ++a)
    out += fmt::format("<th class=\"axis-{}\">{}</th>", char('x' + a), kAxisNames[a]);
  out += "</tr></thead>\n<tbody>\n";
  const std::array<std::pair<std::string_view, double AxisStats::*>, 4> rows = {
      {{"mean", &AxisStats::mean},
       {"stdev", &AxisStats::stdev},
       {"min", &AxisStats::min},
       {"max", &AxisStats::max}}};
  for (const auto& [name, field] : rows) {
    out += fmt::format("<tr><th>{}</th>", name);
    for (const AxisStats& s : stats) out += fmt::format("<td>{}</td>", fixed(s.*field, 4));
    out += "</tr>\n";
  }
  out += "</tbody>\n</table>\n";
  out += fmt::format(
      "<p class=\"note\">Measured minus reference in the plate frame, over the {} reference "
      "points used; stdev is the sample standard deviation.</p>\n",
      n);
  for (int a = 0; a < 3; ++a)
    out += fmt::format(
        "<img src=\"{}\" alt=\"Histogram of the deviations along {}\" width=\"800\" "
        "height=\"500\">\n",
        kHistogramFiles[a], kAxisNames[a]);
}

void parameter_section(std::string& out, const std::vector<ParameterRow>& rows) {
  out += "<h2>Parameters</h2>\n";
  if (rows.empty()) {
    out += "<p>No parameters given.</p>\n";
    return;
  }
  out +=
      "<table class=\"parameters\">\n<thead><tr><th>parameter</th><th>start</th><th>solution</th>"
      "<th>change</th><th>&plusmn; stdev</th><th>truth</th><th>error</th><th></th></tr></thead>\n"
      "<tbody>\n";
  for (const ParameterRow& p : rows) {
    const std::string dash = "&mdash;";
    out += fmt::format(
        "<tr{}><th>{}</th><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td></tr>\n",
        p.fixed ? " class=\"fixed\"" : "", escape(p.name), value(p.start), value(p.solution),
        p.fixed ? dash : difference(p.solution - p.start),
        p.stdev && !p.fixed ? value(*p.stdev) : dash, p.truth ? value(*p.truth) : dash,
        p.truth ? difference(p.solution - *p.truth) : dash, p.fixed ? "fixed" : "");
  }
  out += "</tbody>\n</table>\n";
  out +=
      "<p class=\"note\">change: solution minus start; error: solution minus truth; fixed "
      "parameters are held at their start value.</p>\n";
}

std::string render_html(const CalibrationReport& r, const std::array<AxisStats, 3>& stats) {
  std::map<int, int> points_per_pose;
  for (int pose : r.residual_pose) ++points_per_pose[pose];

  std::string out = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>Calibration report: {}</title>\n<style>{}</style>\n</head>\n<body>\n"
      "<h1>Calibration report</h1>\n<p class=\"subtitle\">{} &middot; created {}</p>\n",
      escape(r.title), kStyle, escape(r.title), escape(r.created_utc));

  out += fmt::format(
      "<div class=\"verdict {}\"><strong>{}</strong> &mdash; DEV {} mm over {} reference points "
      "in {} poses, {} s.<div class=\"message\">{}</div></div>\n",
      r.converged ? "ok" : "fail", r.converged ? "Converged" : "Not converged", fixed(r.dev_mm, 4),
      r.residuals_mm.size(), points_per_pose.size(), fixed(r.processing_s, 1),
      escape(r.termination_message));

  out += "<h2>Warnings</h2>\n";
  if (r.warnings.empty()) {
    out += "<p>None.</p>\n";
  } else {
    out += "<ul class=\"warnings\">\n";
    for (const std::string& w : r.warnings) out += fmt::format("<li>{}</li>\n", escape(w));
    out += "</ul>\n";
  }

  stats_section(out, stats, r.residuals_mm.size());

  out += fmt::format(
      "<h2>Deviation per pose</h2>\n<img src=\"{}\" alt=\"Absolute deviation per pose\">\n"
      "<p class=\"note\">Per pose: the whisker spans min to max, the box the quartiles, the black "
      "line is the median; the dashed line is the mean over all poses.</p>\n",
      kPoseFile);

  parameter_section(out, r.parameters);

  out += "<h2>Strong correlations</h2>\n";
  if (r.correlations.empty()) {
    out += "<p>None reported.</p>\n";
  } else {
    out +=
        "<table class=\"correlations\">\n<thead><tr><th>parameter</th><th>parameter</th>"
        "<th>correlation</th></tr></thead>\n<tbody>\n";
    for (const Correlation& c : r.correlations)
      out += fmt::format("<tr><th>{}</th><th>{}</th><td>{}</td></tr>\n", escape(c.first),
                         escape(c.second), fixed(c.coefficient, 3));
    out += "</tbody>\n</table>\n";
  }

  out += "<h2>Rejected reference points</h2>\n";
  if (r.rejected.empty()) {
    out += "<p>None: every reference point was used.</p>\n";
  } else {
    out += "<ul class=\"rejected\">\n";
    for (const std::string& s : r.rejected) out += fmt::format("<li>{}</li>\n", escape(s));
    out += "</ul>\n";
  }

  if (r.holdout_rms_mm) {
    const Eigen::Vector3d& h = *r.holdout_rms_mm;
    out += fmt::format(
        "<h2>Hold-out check</h2>\n<table class=\"holdout\">\n<thead><tr><th></th>"
        "<th class=\"axis-x\">X</th><th class=\"axis-y\">Y</th><th class=\"axis-z\">Z</th>"
        "<th>3D</th></tr></thead>\n<tbody><tr><th>RMS (mm)</th><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td></tr></tbody>\n</table>\n"
        "<p class=\"note\">Points not used by the calibration, measured with its solution.</p>\n",
        fixed(h.x(), 4), fixed(h.y(), 4), fixed(h.z(), 4), fixed(h.norm(), 4));
  }

  if (!r.plate_ply.empty())
    out += fmt::format(
        "<h2>Point cloud</h2>\n<p><a href=\"{}\">{}</a>: the plate as measured, a colour per pose "
        "(PLY; opens in MeshLab, CloudCompare, Open3D).</p>\n",
        escape(r.plate_ply), escape(r.plate_ply));

  if (!r.summary.is_null())
    out += fmt::format(
        "<details>\n<summary>JSON summary</summary>\n<pre>{}</pre>\n</details>\n",
        escape(r.summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace)));
  out += "</body>\n</html>\n";
  return out;
}

}  // namespace

Status validate(const CalibrationReport& report) {
  if (report.residuals_mm.empty())
    return make_error(ErrorCode::invalid_argument,
                      "residuals_mm is empty: a report needs the final deviations of the "
                      "reference points used (were all of them rejected?)",
                      std::string(kSource));
  if (report.residual_pose.size() != report.residuals_mm.size())
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("residual_pose has {} entries and residuals_mm {}: give the pose "
                                  "index of every residual",
                                  report.residual_pose.size(), report.residuals_mm.size()),
                      std::string(kSource));
  for (std::size_t i = 0; i < report.residuals_mm.size(); ++i)
    if (!report.residuals_mm[i].allFinite())
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("residuals_mm[{}] (pose {}) is ({}, {}, {}): every residual "
                                    "must be finite",
                                    i, report.residual_pose[i], report.residuals_mm[i].x(),
                                    report.residuals_mm[i].y(), report.residuals_mm[i].z()),
                        std::string(kSource));
  if (fs::path(report.plate_ply).is_absolute())
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("plate_ply '{}' must be relative to the report directory, so "
                                  "that the report can be moved with it",
                                  report.plate_ply),
                      std::string(kSource));
  return {};
}

std::array<AxisStats, 3> axis_statistics(const std::vector<Eigen::Vector3d>& deviations) {
  return {statistics(axis_values(deviations, 0)), statistics(axis_values(deviations, 1)),
          statistics(axis_values(deviations, 2))};
}

int histogram_bin_count(const std::vector<double>& values) {
  constexpr double lo = 10, hi = 60;
  if (values.empty()) return int(lo);
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  const double n = double(sorted.size());
  const double iqr = quantile(sorted, 0.75) - quantile(sorted, 0.25);
  const double range = sorted.back() - sorted.front();
  const double bins =
      iqr > 0 ? std::ceil(range / (2 * iqr / std::cbrt(n))) : std::ceil(std::sqrt(n));
  return static_cast<int>(std::clamp(bins, lo, hi));
}

Status write_histogram_png(const fs::path& file, const std::vector<double>& values_mm,
                           std::string_view axis_label, Rgb colour, FigureSize size) {
  if (Status s = check_size(size, file); !s) return s;
  if (values_mm.empty())
    return make_error(ErrorCode::invalid_argument, "no values to draw a histogram of",
                      file.string());
  if (!std::all_of(values_mm.begin(), values_mm.end(), [](double v) { return std::isfinite(v); }))
    return make_error(ErrorCode::invalid_argument, "the histogram values must be finite",
                      file.string());

  const AxisStats s = statistics(values_mm);
  double lo = s.min, hi = s.max;
  if (hi - lo < 1e-9) {  // one value: a single bar of visible width
    const double half = std::max(1e-3, 1e-3 * std::abs(lo));
    lo -= half;
    hi += half;
  }
  const int bins = histogram_bin_count(values_mm);
  const double bin_width = (hi - lo) / bins;
  std::vector<int> counts(bins, 0);
  for (double v : values_mm)
    ++counts[std::clamp(static_cast<int>((v - lo) / bin_width), 0, bins - 1)];
  const int most = *std::max_element(counts.begin(), counts.end());

  double x_lo = std::min(lo, s.mean - s.stdev), x_hi = std::max(hi, s.mean + s.stdev);
  const double margin = 0.04 * (x_hi - x_lo);
  x_lo -= margin;
  x_hi += margin;
  const double y_step = std::max(1.0, tick_step(most * 1.1, 5));
  const Axes ax{plot_area(size.width, size.height), x_lo, x_hi, 0,
                std::ceil(most * 1.1 / y_step) * y_step};

  cv::Mat img(size.height, size.width, CV_8UC3, kWhite);
  draw_y_axis(img, ax, y_step, "count");
  const cv::Scalar fill = bgr(colour);
  for (int b = 0; b < bins; ++b) {
    if (counts[b] == 0) continue;
    const int x0 = ax.px(lo + b * bin_width), x1 = ax.px(lo + (b + 1) * bin_width);
    const int gap = x1 - x0 > 5 ? 1 : 0;  // white seams between wide bars
    cv::rectangle(img, cv::Point(x0 + gap, ax.py(counts[b])),
                  cv::Point(x1 - 1 - gap, ax.area.br().y - 1), fill, cv::FILLED);
  }
  draw_frame(img, ax);
  draw_x_axis(img, ax, tick_step(x_hi - x_lo, 8),
              fmt::format("deviation along {} (mm)", axis_label));

  const int top = ax.area.y, bottom = ax.area.br().y - 1, mean_x = ax.px(s.mean);
  for (int sign : {-1, 1}) {
    const int x = ax.px(s.mean + sign * s.stdev);
    dashed_line(img, {x, top}, {x, bottom}, kInk, 1);
    if (std::abs(x - mean_x) > 40)  // else the labels would overlap; the title gives sigma
      draw_text(img, sign < 0 ? "-1\xCF\x83" : "+1\xCF\x83", {x, top - 8}, kLabelScale, kInk,
                Anchor::centre);
  }
  cv::line(img, {mean_x, top}, {mean_x, bottom}, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  draw_text(img, "mean", {mean_x, top - 8}, kLabelScale, kInk, Anchor::centre);

  draw_text(img,
            fmt::format("Deviation along {} (mm): mean {}, \xCF\x83 {}, n {}", axis_label,
                        fixed(s.mean, 4), fixed(s.stdev, 4), values_mm.size()),
            {size.width / 2, 28}, kTitleScale, kInk, Anchor::centre);
  return write_png(file, img);
}

Status write_pose_deviation_png(const fs::path& file,
                                const std::vector<Eigen::Vector3d>& deviations_mm,
                                const std::vector<int>& pose, FigureSize size) {
  if (Status s = check_size(size, file); !s) return s;
  if (deviations_mm.empty() || pose.size() != deviations_mm.size())
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("{} deviations and {} pose indices: need one pose index per "
                                  "deviation, at least one",
                                  deviations_mm.size(), pose.size()),
                      file.string());
  std::map<int, std::vector<double>> by_pose;
  double sum = 0, largest = 0;
  for (std::size_t i = 0; i < deviations_mm.size(); ++i) {
    const double d = deviations_mm[i].norm();
    if (!std::isfinite(d))
      return make_error(ErrorCode::invalid_argument,
                        fmt::format("deviation {} (pose {}) is not finite", i, pose[i]),
                        file.string());
    by_pose[pose[i]].push_back(d);
    sum += d;
    largest = std::max(largest, d);
  }
  const double mean = sum / double(deviations_mm.size());
  const int poses = static_cast<int>(by_pose.size());

  constexpr int kMinSlot = 14;  // pixels per pose
  const int width =
      std::max(size.width, plot_area(size.width, size.height).x + 24 + kMinSlot * poses);
  const double top_value = largest > 0 ? largest * 1.08 : 1e-3;
  const double y_step = tick_step(top_value, 5);
  const Axes ax{plot_area(width, size.height), 0, double(poses), 0,
                std::ceil(top_value / y_step) * y_step};

  cv::Mat img(size.height, width, CV_8UC3, kWhite);
  draw_y_axis(img, ax, y_step, "|d| (mm)");
  const double slot = double(ax.area.width) / poses;
  const int half = std::clamp(static_cast<int>(slot * 0.3), 2, 18);
  const int label_every = std::max(1, static_cast<int>(std::ceil(30.0 / slot)));
  const cv::Scalar box_fill(225, 202, 158), box_edge = bgr(kAxisColours[2]);
  int k = 0;
  for (auto& [index, values] : by_pose) {
    std::sort(values.begin(), values.end());
    const int cx = ax.area.x + static_cast<int>(std::lround((k + 0.5) * slot));
    const int y_min = ax.py(values.front()), y_max = ax.py(values.back());
    cv::line(img, {cx, y_min}, {cx, y_max}, kMuted, 1);
    cv::line(img, {cx - half / 2, y_min}, {cx + half / 2, y_min}, kMuted, 1);
    cv::line(img, {cx - half / 2, y_max}, {cx + half / 2, y_max}, kMuted, 1);
    const cv::Rect box(cv::Point(cx - half, ax.py(quantile(values, 0.75))),
                       cv::Point(cx + half + 1, ax.py(quantile(values, 0.25)) + 1));
    cv::rectangle(img, box, box_fill, cv::FILLED);
    cv::rectangle(img, box, box_edge, 1);
    const int y_median = ax.py(quantile(values, 0.5));
    cv::line(img, {cx - half, y_median}, {cx + half, y_median}, cv::Scalar(0, 0, 0), 2);
    if (k % label_every == 0) {
      cv::line(img, {cx, ax.area.br().y}, {cx, ax.area.br().y + 5}, kInk, 1);
      draw_text(img, std::to_string(index), {cx, ax.area.br().y + 22}, kLabelScale, kInk,
                Anchor::centre);
    }
    ++k;
  }
  draw_frame(img, ax);
  // The mean line, with its legend above the plot where no box can hide it.
  const cv::Scalar mean_colour = bgr(kAxisColours[0]);
  const int y_mean = ax.py(mean), right = ax.area.br().x - 1;
  dashed_line(img, {ax.area.x, y_mean}, {right, y_mean}, mean_colour, 1);
  const std::string legend = fmt::format("mean |d| {} mm", fixed(mean, 4));
  const int legend_x = right - text_width(legend, kLabelScale);
  dashed_line(img, {legend_x - 36, ax.area.y - 17}, {legend_x - 8, ax.area.y - 17}, mean_colour, 1);
  draw_text(img, legend, {right, ax.area.y - 12}, kLabelScale, mean_colour, Anchor::right);
  draw_text(img, "pose (scan index)", {ax.area.x + ax.area.width / 2, ax.area.br().y + 48},
            kLabelScale, kInk, Anchor::centre);
  draw_text(
      img,
      fmt::format("|Deviation| per pose (mm): {} points in {} poses", deviations_mm.size(), poses),
      {width / 2, 28}, kTitleScale, kInk, Anchor::centre);
  return write_png(file, img);
}

Result<std::vector<fs::path>> write_calibration_report(const fs::path& dir,
                                                       const CalibrationReport& report) {
  if (Status s = validate(report); !s) return s.error();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    return make_error(ErrorCode::io,
                      fmt::format("cannot create the report directory: {}", ec.message()),
                      dir.string());

  std::vector<fs::path> written;
  for (int a = 0; a < 3; ++a) {
    const fs::path file = dir / kHistogramFiles[a];
    if (Status s = write_histogram_png(file, axis_values(report.residuals_mm, a), kAxisNames[a],
                                       kAxisColours[a]);
        !s)
      return s.error();
    written.push_back(file);
  }
  const fs::path poses = dir / kPoseFile;
  if (Status s = write_pose_deviation_png(poses, report.residuals_mm, report.residual_pose); !s)
    return s.error();
  written.push_back(poses);

  // Last, so that the page never refers to a figure that is not there.
  const fs::path html = dir / kHtmlFile;
  if (Status s =
          write_file_atomically(html, render_html(report, axis_statistics(report.residuals_mm)));
      !s)
    return s.error();
  written.push_back(html);
  return written;
}

}  // namespace seamtrack::report
