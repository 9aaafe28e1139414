#include "weld_inspection.hpp"

#include <algorithm>

namespace seamtrack::cli {

std::optional<QualityLevel> parse_quality_level(const std::string& text) {
  if (text == "B") return QualityLevel::B;
  if (text == "C") return QualityLevel::C;
  if (text == "D") return QualityLevel::D;
  return std::nullopt;
}

const char* to_string(QualityLevel level) {
  switch (level) {
    case QualityLevel::B:
      return "B";
    case QualityLevel::C:
      return "C";
    case QualityLevel::D:
      return "D";
  }
  return "?";
}

namespace {
// Per level B, C, D.
template <class T>
T by_level(QualityLevel level, T b, T c, T d) {
  return level == QualityLevel::B ? b : level == QualityLevel::C ? c : d;
}
}  // namespace

double excess_weld_metal_limit(QualityLevel level, double b_mm) {
  return std::min(1.0 + by_level(level, 0.1, 0.15, 0.25) * b_mm, by_level(level, 5.0, 7.0, 10.0));
}

double undercut_limit(QualityLevel level, double t_mm) {
  return std::min(by_level(level, 0.05, 0.1, 0.2) * t_mm, by_level(level, 0.5, 0.5, 1.0));
}

double underfill_limit(QualityLevel level, double t_mm) {
  return by_level(level, 0.0, std::min(0.05 * t_mm, 1.0), std::min(0.1 * t_mm, 2.0));
}

double misalignment_limit(QualityLevel level, double t_mm) {
  return std::min(0.5 * t_mm, by_level(level, 2.0, 3.0, 4.0));
}

std::vector<Finding> inspect(const std::vector<SectionMeasure>& sections, QualityLevel level,
                             double wall_mm, double tolerance_mm) {
  std::vector<Finding> findings;
  for (const SectionMeasure& m : sections) {
    const auto add = [&](const char* what, double measured, double limit) {
      // Below the scanner's resolution a "not permitted" imperfection is not seen.
      const double allowed = std::max(limit, limit == 0 ? kResolutionMm : 0.0);
      findings.push_back({m.section, m.angle_deg, what, measured, limit, measured <= allowed});
    };
    add("502 excess weld metal", m.cap_height_mm, excess_weld_metal_limit(level, m.cap_width_mm));
    add("5011 continuous undercut", m.undercut_mm, undercut_limit(level, wall_mm));
    add("511 incompletely filled groove", m.underfill_mm, underfill_limit(level, wall_mm));
    add("507 linear misalignment", m.misalignment_mm, misalignment_limit(level, wall_mm));
    add("deviation from the target geometry", m.deviation_mm, tolerance_mm);
  }
  return findings;
}

nlohmann::json to_json(const Finding& f) {
  return {{"section", f.section},           {"angle_deg", f.angle_deg},
          {"imperfection", f.imperfection}, {"measured_mm", f.measured_mm},
          {"limit_mm", f.limit_mm},         {"passed", f.passed}};
}

}  // namespace seamtrack::cli
