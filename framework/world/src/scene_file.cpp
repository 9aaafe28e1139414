// parse_scene: the scene file format (framework/world/README.md describes it).
#include <algorithm>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "problems.hpp"
#include "scene_reader.hpp"
#include "seamtrack/host/text.hpp"
#include "seamtrack/world/cone_plate.hpp"
#include "seamtrack/world/lap_joint.hpp"
#include "seamtrack/world/scene.hpp"
#include "seamtrack/world/v_groove_pipe.hpp"

namespace seamtrack::world {
namespace {
using detail::SceneReader;

constexpr int kFormatVersion = 1;
const std::vector<std::string> kKinds = {"cone-plate", "lap-joint", "v-groove-pipe"};

std::vector<std::string> top_keys(std::initializer_list<const char*> kind_keys) {
  std::vector<std::string> keys = {"seamtrack_scene", "kind", "name", "description", "scan"};
  keys.insert(keys.end(), kind_keys.begin(), kind_keys.end());
  return keys;
}

// The `scan` section: passes given in the file, or none (the kind's default) at `speed`.
struct ScanSection {
  double speed_mm_s = 30;
  std::vector<ScanPass> passes;
};

ScanSection read_scan(SceneReader& r, const YAML::Node& root) {
  ScanSection scan;
  const YAML::Node node = r.section(root, "", "scan", false);
  if (!node.IsDefined() || !r.map(node, "scan", {"speed_mm_s", "passes"})) return scan;
  if (r.number(node, "scan", "speed_mm_s", scan.speed_mm_s, false) && !(scan.speed_mm_s > 0))
    r.error_at("scan.speed_mm_s", fmt::format("must be > 0, got {:g}", scan.speed_mm_s));
  const YAML::Node passes = r.section(node, "scan", "passes", false);
  if (!passes.IsDefined()) return scan;
  r.remember("scan.passes", SceneReader::mark_of(passes, r.position("scan")));
  if (!passes.IsSequence()) {
    r.error_at("scan.passes", "expected a list of passes ({from: [x, y, z], to: [x, y, z]})");
    return scan;
  }
  for (std::size_t i = 0; i < passes.size(); ++i) {
    const std::string path = fmt::format("scan.passes[{}]", i);
    const YAML::Node p = passes[i];
    r.remember(path, SceneReader::mark_of(p, r.position("scan.passes")));
    if (!r.map(p, path, {"from", "to", "up", "speed_mm_s"})) continue;
    ScanPass pass;
    pass.speed_mm_s = scan.speed_mm_s;
    r.vector3(p, path, "from", pass.from, true);
    r.vector3(p, path, "to", pass.to, true);
    r.vector3(p, path, "up", pass.up, false);
    r.number(p, path, "speed_mm_s", pass.speed_mm_s, false);
    scan.passes.push_back(pass);
  }
  return scan;
}

double read_degrees(SceneReader& r, const YAML::Node& map, const std::string& parent,
                    const std::string& key, double current_rad, bool required) {
  double deg = detail::to_degrees(current_rad);
  return r.number(map, parent, key, deg, required) ? detail::to_radians(deg) : current_rad;
}

// `defects`: explicit holes, a random fraction. The rules are checked by the geometry.
ConePlate::Defects read_defects(SceneReader& r, const YAML::Node& root) {
  ConePlate::Defects defects;
  const YAML::Node node = r.section(root, "", "defects", false);
  if (!node.IsDefined() || !r.map(node, "defects", {"holes", "random"})) return defects;
  const YAML::Node holes = r.section(node, "defects", "holes", false);
  if (holes.IsDefined() && !holes.IsNull()) {  // `holes:` with nothing: none
    r.remember("defects.holes", SceneReader::mark_of(holes, r.position("defects")));
    if (!holes.IsSequence())
      r.error_at("defects.holes",
                 "expected a list of defects ({hole: [i, j], kind: plugged} or {hole: [i, j], "
                 "kind: burr, offset_mm: [x, y]})");
    for (std::size_t k = 0; holes.IsSequence() && k < holes.size(); ++k) {
      const std::string path = fmt::format("defects.holes[{}]", k);
      const YAML::Node h = holes[k];
      r.remember(path, SceneReader::mark_of(h, r.position("defects.holes")));
      if (!r.map(h, path, {"hole", "kind", "offset_mm"})) continue;
      ConePlate::HoleDefect defect;
      Eigen::Vector2i index(0, 0);
      r.integers2(h, path, "hole", index, true);
      defect.hole = {index.x(), index.y()};
      std::string kind;
      if (r.text(h, path, "kind", kind, true)) {
        if (kind == "plugged" || kind == "burr") {
          defect.kind = kind == "burr" ? ConePlate::Defect::burr : ConePlate::Defect::plugged;
        } else {
          std::string message = fmt::format("unknown kind `{}`", kind);
          if (auto guess = host::closest_match(kind, {"plugged", "burr"}))
            message += fmt::format("; did you mean `{}`?", *guess);
          r.error_at(path + ".kind", message + " (kinds: plugged, burr)");
          kind.clear();
        }
      }
      // A burr needs its offset, a plugged hole has none; an unknown kind is reported alone.
      if (r.vector2(h, path, "offset_mm", defect.offset_mm, kind == "burr") && kind == "plugged")
        r.error_at(path + ".offset_mm", "only a burr has an offset; this hole is plugged");
      defects.holes.push_back(defect);
    }
  }
  const YAML::Node random = r.section(node, "defects", "random", false);
  const std::string p = "defects.random";
  if (!random.IsDefined() || !r.map(random, p, {"fraction", "seed", "burr_offset_mm"}))
    return defects;
  ConePlate::RandomDefects& rd = defects.random.emplace();
  r.number(random, p, "fraction", rd.fraction, true);
  int seed = static_cast<int>(rd.seed);
  if (r.integer(random, p, "seed", seed, false)) {
    if (seed < 0) r.error_at(p + ".seed", fmt::format("must be >= 0, got {}", seed));
    rd.seed = static_cast<std::uint32_t>(seed);
  }
  r.number(random, p, "burr_offset_mm", rd.burr_offset_mm, false);
  return defects;
}

ConePlate::Geometry read_cone_plate(SceneReader& r, const YAML::Node& root) {
  ConePlate::Geometry g;
  r.map(root, "", top_keys({"plate", "floor", "defects"}));
  g.defects = read_defects(r, root);
  r.boolean(root, "", "floor", g.floor, false);
  const YAML::Node plate = r.section(root, "", "plate", true);
  if (!plate.IsDefined() || !r.map(plate, "plate",
                                   {"size_mm", "thickness_mm", "raster_mm", "hole_count",
                                    "cone_angle_deg", "hole_diameter_mm", "large_hole_diameter_mm",
                                    "bore_diameter_mm", "origin_hole", "x_offset", "y_offset"}))
    return g;
  const std::string p = "plate";
  r.vector2(plate, p, "size_mm", g.size_mm, true);
  r.number(plate, p, "thickness_mm", g.thickness_mm, true);
  r.number(plate, p, "raster_mm", g.raster_mm, true);
  r.integers2(plate, p, "hole_count", g.hole_count, true);
  g.included_angle_rad = read_degrees(r, plate, p, "cone_angle_deg", g.included_angle_rad, true);
  r.number(plate, p, "hole_diameter_mm", g.hole_diameter_mm, true);
  r.number(plate, p, "large_hole_diameter_mm", g.large_hole_diameter_mm, true);
  r.number(plate, p, "bore_diameter_mm", g.bore_diameter_mm, false);
  Eigen::Vector2i origin;
  if (r.integers2(plate, p, "origin_hole", origin, false))
    g.origin_hole = ConePlate::GridIndex{origin.x(), origin.y()};
  r.integer(plate, p, "x_offset", g.x_offset, false);
  r.integer(plate, p, "y_offset", g.y_offset, false);
  return g;
}

LapJoint::Geometry read_lap_joint(SceneReader& r, const YAML::Node& root) {
  LapJoint::Geometry g;
  r.map(root, "", top_keys({"sheets", "floor"}));
  r.boolean(root, "", "floor", g.floor, false);
  const YAML::Node sheets = r.section(root, "", "sheets", true);
  if (!sheets.IsDefined() ||
      !r.map(sheets, "sheets", {"size_mm", "thickness_mm", "overlap_mm", "gap_mm"}))
    return g;
  r.vector2(sheets, "sheets", "size_mm", g.sheet_size_mm, true);
  r.number(sheets, "sheets", "thickness_mm", g.thickness_mm, true);
  r.number(sheets, "sheets", "overlap_mm", g.overlap_mm, false);
  r.number(sheets, "sheets", "gap_mm", g.gap_mm, false);
  return g;
}

VGroovePipe::Geometry read_v_groove_pipe(SceneReader& r, const YAML::Node& root) {
  VGroovePipe::Geometry g;
  r.map(root, "", top_keys({"pipe", "groove"}));
  const YAML::Node pipe = r.section(root, "", "pipe", true);
  if (pipe.IsDefined() && r.map(pipe, "pipe", {"outer_diameter_mm", "wall_mm", "length_mm"})) {
    r.number(pipe, "pipe", "outer_diameter_mm", g.outer_diameter_mm, true);
    r.number(pipe, "pipe", "wall_mm", g.wall_mm, true);
    r.number(pipe, "pipe", "length_mm", g.length_mm, false);
  }
  const YAML::Node groove = r.section(root, "", "groove", false);
  if (!groove.IsDefined() ||
      !r.map(groove, "groove",
             {"included_angle_deg", "root_face_mm", "gap_mm", "harmonics", "mismatch_mm"}))
    return g;
  const std::string p = "groove";
  g.included_angle_rad =
      read_degrees(r, groove, p, "included_angle_deg", g.included_angle_rad, false);
  r.number(groove, p, "root_face_mm", g.root_face_mm, false);
  r.number(groove, p, "gap_mm", g.gap_mm, false);
  r.number(groove, p, "mismatch_mm", g.mismatch_mm, false);
  const YAML::Node harmonics = r.section(groove, p, "harmonics", false);
  if (!harmonics.IsDefined()) return g;
  r.remember("groove.harmonics", SceneReader::mark_of(harmonics, r.position(p)));
  if (harmonics.IsNull()) {  // `harmonics:` with nothing: a constant gap
    g.harmonics.clear();
    return g;
  }
  if (!harmonics.IsSequence()) {
    r.error_at("groove.harmonics",
               "expected a list of harmonics ({k: 1, amplitude_mm: 0.5, phase_deg: 0}), or []");
    return g;
  }
  g.harmonics.clear();
  for (std::size_t i = 0; i < harmonics.size(); ++i) {
    const std::string path = fmt::format("groove.harmonics[{}]", i);
    const YAML::Node h = harmonics[i];
    r.remember(path, SceneReader::mark_of(h, r.position("groove.harmonics")));
    if (!r.map(h, path, {"k", "amplitude_mm", "phase_deg"})) continue;
    VGroovePipe::Harmonic harmonic;
    r.integer(h, path, "k", harmonic.k, true);
    r.number(h, path, "amplitude_mm", harmonic.amplitude_mm, true);
    harmonic.phase_rad = read_degrees(r, h, path, "phase_deg", 0.0, false);
    g.harmonics.push_back(harmonic);
  }
  return g;
}

// Geometry and pass problems, at the line:column of the key they concern.
template <class Scene>
Result<std::shared_ptr<const world::Scene>> finish(SceneReader& r,
                                                   const typename Scene::Geometry& g,
                                                   const std::string& name, ScanSection scan) {
  if (r.failed()) return r.to_error();  // geometry checks on half-read values would mislead
  if (scan.passes.empty()) {
    scan.passes = Scene::default_scan(g);
    for (ScanPass& pass : scan.passes) pass.speed_mm_s = scan.speed_mm_s;
  }
  std::vector<GeometryProblem> problems = g.problems();
  const std::vector<GeometryProblem> pass_problems = scan_problems(scan.passes);
  problems.insert(problems.end(), pass_problems.begin(), pass_problems.end());
  for (const GeometryProblem& p : problems) r.error_at(p.key, p.message);
  if (r.failed()) return r.to_error();
  auto scene = Scene::create(g, name, std::move(scan.passes));
  if (!scene) return std::move(scene).error();
  return std::shared_ptr<const world::Scene>(std::move(scene).value());
}

}  // namespace

Result<std::shared_ptr<const Scene>> parse_scene(std::string_view yaml_text,
                                                 std::string_view source_name) {
  SceneReader r{std::string(source_name)};
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    r.error("", {e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
    return r.to_error();
  }
  if (!root.IsMap()) {
    r.error("", {1, 1},
            root.IsDefined() && !root.IsNull()
                ? "a scene file is a YAML map that starts with `seamtrack_scene: 1`"
                : "the file is empty: a scene file is a YAML map that starts with "
                  "`seamtrack_scene: 1`");
    return r.to_error();
  }
  r.remember("", SceneReader::mark_of(root, {1, 1}));

  int version = 0;
  const YAML::Node version_node = SceneReader::child(root, "seamtrack_scene");
  if (!version_node.IsDefined()) {
    r.error("seamtrack_scene", {1, 1},
            fmt::format("missing: a scene file starts with `seamtrack_scene: {}`, the version of "
                        "its format",
                        kFormatVersion));
    return r.to_error();
  }
  if (!r.integer(root, "", "seamtrack_scene", version, true)) return r.to_error();
  if (version != kFormatVersion) {
    r.error_at("seamtrack_scene",
               fmt::format("format version {} is not supported; this seamtrack reads version {}",
                           version, kFormatVersion));
    return r.to_error();
  }

  std::string kind;
  if (!r.text(root, "", "kind", kind, true)) return r.to_error();
  if (std::find(kKinds.begin(), kKinds.end(), kind) == kKinds.end()) {
    std::string message = fmt::format("unknown kind `{}`", kind);
    if (auto guess = host::closest_match(kind, kKinds))
      message += fmt::format("; did you mean `{}`?", *guess);
    message += fmt::format(" (kinds: {})", fmt::join(kKinds, ", "));
    r.error_at("kind", std::move(message));
    return r.to_error();
  }

  std::string name;
  r.text(root, "", "name", name, true);
  if (kind == "cone-plate") {
    const ConePlate::Geometry g = read_cone_plate(r, root);
    return finish<ConePlate>(r, g, name, read_scan(r, root));
  }
  if (kind == "lap-joint") {
    const LapJoint::Geometry g = read_lap_joint(r, root);
    return finish<LapJoint>(r, g, name, read_scan(r, root));
  }
  const VGroovePipe::Geometry g = read_v_groove_pipe(r, root);
  return finish<VGroovePipe>(r, g, name, read_scan(r, root));
}

}  // namespace seamtrack::world
