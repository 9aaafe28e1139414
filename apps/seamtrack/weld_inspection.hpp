// The weld's inspection from its cross-section (docs/welding.md, "Inspection"): the final surface
// against the target geometry, and a subset of ISO 5817 (arc-welded joints in steel) at a quality
// level. Pure functions: the job runner measures, these judge.
//
// The limits are those of EN ISO 5817:2014, table 1, for t > 3 mm, as reproduced in
// shared/reference/seam.md §4 (the 2023 edition is not yet checked against them):
//   502  excess weld metal (butt):    h <= 1 mm + k b, k = 0.1 (B), 0.15 (C), 0.25 (D); max 5, 7,
//   10 5011 continuous undercut:         h <= f t, f = 0.05 (B), 0.1 (C), 0.2 (D); max 0.5, 0.5, 1
//   511  incompletely filled groove:  not permitted (B); h <= 0.05 t max 1 (C), 0.1 t max 2 (D)
//   507  linear misalignment, circumferential welds: h <= 0.5 t, max 2 (B), 3 (C), 4 (D)
// "Not permitted" is judged against the scanner's resolution: a depth below 0.1 mm is no finding.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace seamtrack::cli {

enum class QualityLevel { B, C, D };
std::optional<QualityLevel> parse_quality_level(const std::string& text);  // "B", "C", "D"
const char* to_string(QualityLevel level);

// What the cross-section of one section shows, in mm: against the plate line (the top surfaces'
// line, joined across the weld), heights positive outward.
struct SectionMeasure {
  int section = 0;
  double angle_deg = 0;
  double cap_height_mm = 0;    // the highest point of the weld above the plate line (502: h)
  double cap_width_mm = 0;     // where the weld stands above the plate line (502: b)
  double underfill_mm = 0;     // the deepest point below the line within the groove (511)
  double undercut_mm = 0;      // the deepest point below the line beside the weld's toes (5011)
  double misalignment_mm = 0;  // hi-lo of the two top surfaces (507)
  double deviation_mm = 0;     // the largest distance from the target surface
};

struct Finding {
  int section = 0;
  double angle_deg = 0;
  std::string imperfection;  // "502 excess weld metal", ...
  double measured_mm = 0;
  double limit_mm = 0;
  bool passed = true;
};

// The limit of each imperfection at `level` for wall thickness `t_mm` and weld width `b_mm`.
double excess_weld_metal_limit(QualityLevel level, double b_mm);
double undercut_limit(QualityLevel level, double t_mm);
double underfill_limit(QualityLevel level, double t_mm);  // 0: not permitted
double misalignment_limit(QualityLevel level, double t_mm);
constexpr double kResolutionMm = 0.1;  // shallower than this is within the scanner's noise

// Every section judged on all four imperfections and on the target tolerance.
std::vector<Finding> inspect(const std::vector<SectionMeasure>& sections, QualityLevel level,
                             double wall_mm, double tolerance_mm);

nlohmann::json to_json(const Finding& finding);

}  // namespace seamtrack::cli
