// The extraction in two passes (README.md: Algorithm). Pass 1 reads the image once, row-major,
// keeping per column its maximum and the blocks of rows holding it (column_maxima.cpp). Pass 2
// measures each column's stripe only in a window of rows around that maximum, 32 columns at a time
// (stripe_lanes.cpp): the columns of a smooth stripe are "straightened" into their windows one
// vector per row, the others gathered row by row. Where a window cannot decide, the column takes
// the exact whole-column scan (column_scan.cpp).
#include "line_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "column_maxima.hpp"
#include "column_scan.hpp"
#include "seamtrack/options.hpp"
#include "stripe_lanes.hpp"

namespace seamtrack::sensors {
namespace {

constexpr int kLanes = StripeLanes::kLanes;
// Straightening costs the same for one lane as for 32; below this many, gathering is cheaper.
constexpr int kMinStraightened = 4;

// Per thread and reused from frame to frame, so that a warm extract() allocates nothing.
struct Scratch {
  ColumnMaxima maxima;
  StripeLanes straightened, gathered;
};
thread_local Scratch scratch;

class FrameExtraction {
 public:
  FrameExtraction(const LineExtractionOptions& options, const ImageView& image, Scratch& s)
      : options_(options),
        image_(image),
        s_(s),
        least_peak_(static_cast<int>(std::min(std::floor(options.min_contrast_dn) + 1, 256.0))) {}

  void run(std::vector<ProfilePoint>& out) {
    find_column_maxima(image_, s_.maxima);
    for (int u0 = 0; u0 < image_.width; u0 += kLanes)
      take_group(u0, std::min(kLanes, image_.width - u0), out);
  }

 private:
  // Columns u0 .. u0 + n - 1, their points appended to `out` in column order.
  void take_group(int u0, int n, std::vector<ProfilePoint>& out) {
    const ColumnMaxima& maxima = s_.maxima;
    std::uint32_t candidates = 0;  // a stripe must rise min_contrast_dn above a background >= 0
    for (int l = 0; l < n; ++l)
      candidates |= static_cast<std::uint32_t>(maxima.peak[u0 + l] >= least_peak_) << l;
    if (candidates == 0) return;
    int rows[kLanes] = {};
    if (n == kLanes) {
      find_peak_rows(image_, maxima, u0, candidates, rows);
    } else {
      for (int l = 0; l < n; ++l)
        if (candidates >> l & 1) rows[l] = maxima.peak_row(image_, u0 + l);
    }
    const std::uint32_t straight = n == kLanes ? straightenable(u0, candidates, rows) : 0;
    if (straight != 0) {
      StripeLanes& lanes = s_.straightened;
      lanes.clear(maxima);
      straighten(lanes, straight, image_, u0, maxima, rows);
      measure(lanes, options_);
    }
    const std::uint32_t gathered = candidates & ~straight;
    std::uint32_t too_short = 0;  // for the window: the exact scan
    if (gathered != 0) {
      StripeLanes& lanes = s_.gathered;
      lanes.clear(maxima);
      for (int l = 0; l < n; ++l)
        if ((gathered >> l & 1) && !gather(lanes, l, image_, u0 + l, maxima, rows[l]))
          too_short |= 1u << l;
      measure(lanes, options_);
    }
    for (int l = 0; l < n; ++l) {
      if (!(candidates >> l & 1)) continue;
      const StripeLanes& lanes = (straight >> l & 1) ? s_.straightened : s_.gathered;
      if ((too_short >> l & 1) || lanes.outcome[l] == StripeLanes::Outcome::exact) {
        ProfilePoint p;
        if (scan_column(options_, image_, u0 + l, p)) out.push_back(p);
      } else if (lanes.outcome[l] == StripeLanes::Outcome::point) {
        out.push_back(lanes.point(l));
      }
    }
  }

  // The lanes to straighten: those within 15 rows of the brightest lane's peak row (a blank
  // column's maximum is noise, dimmer than a stripe), their windows inside the image. The others
  // (blank columns, a steep stripe's far end) are gathered.
  std::uint32_t straightenable(int u0, std::uint32_t candidates, const int* rows) const {
    const std::uint8_t* peak = s_.maxima.peak.data() + u0;
    int brightest = 0;
    std::uint8_t best = 0;
    for (int l = 0; l < kLanes; ++l) {  // branch-free: the comparisons are unpredictable
      const bool brighter = (candidates >> l & 1) && peak[l] > best;
      best = brighter ? peak[l] : best;
      brightest = brighter ? l : brightest;
    }
    const int reference = rows[brightest];
    std::uint32_t straight = 0;
    for (int l = 0; l < kLanes; ++l) {
      const bool near = std::abs(rows[l] - reference) <= 15 && rows[l] >= StripeLanes::kPeak &&
                        rows[l] + StripeLanes::kRows - StripeLanes::kPeak <= image_.height;
      straight |= static_cast<std::uint32_t>(near) << l;
    }
    straight &= candidates;
    return __builtin_popcount(straight) >= kMinStraightened ? straight : 0;
  }

  const LineExtractionOptions& options_;
  const ImageView& image_;
  Scratch& s_;
  const int least_peak_;  // a peak above min_contrast_dn
};

bool usable(const ImageView& image) {
  return image.data != nullptr && image.width > 0 && image.height >= 3;
}

}  // namespace

Status LineExtractionOptions::validate() const {
  OptionChecker check("LineExtractionOptions");
  check.non_negative("min_contrast_dn", min_contrast_dn);
  check.non_negative("noise_factor", noise_factor);
  check.at_least("min_width_px", min_width_px, 1);
  check.in_range("saturation_dn", saturation_dn, 1, 255);
  check.at_least("window_sigmas", window_sigmas, 1);
  return check.status();
}

LineExtractor::LineExtractor(LineExtractionOptions options) : options_(options) {}

std::vector<ProfilePoint> LineExtractor::extract(const ImageView& image) const {
  std::vector<ProfilePoint> points;
  points.reserve(static_cast<std::size_t>(std::max(image.width, 0)));
  extract(image, points);
  return points;
}

void LineExtractor::extract(const ImageView& image, std::vector<ProfilePoint>& out) const {
  out.clear();
  if (usable(image)) FrameExtraction(options_, image, scratch).run(out);
}

bool LineExtractor::extract_column(const ImageView& image, int u, ProfilePoint& out) const {
  if (!usable(image) || u < 0 || u >= image.width) return false;
  // The same steps as extract() on a one-column image, so both give the same point.
  thread_local std::vector<ProfilePoint> points;
  extract({image.data + u, 1, image.height, image.stride}, points);
  if (points.empty()) return false;
  out = points.front();
  out.u = u;
  return true;
}

}  // namespace seamtrack::sensors
