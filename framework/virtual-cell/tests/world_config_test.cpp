// The manifest's world section: values, presets, overrides, and every mistake at its line.
#include "seamtrack/virtual/world_config.hpp"

#include <gtest/gtest.h>

namespace seamtrack::virtual_cell {
namespace {

std::vector<host::Diagnostic> problems(const std::string& yaml) {
  std::vector<host::Diagnostic> d;
  EXPECT_FALSE(parse_world_config(YAML::Load(yaml), d).has_value()) << yaml;
  return d;
}

TEST(WorldConfig, ReadsEveryKey) {
  std::vector<host::Diagnostic> d;
  const auto config = parse_world_config(YAML::Load(R"(
scene: lap-joint
seed: 42
noise: paper
noise_overrides: { image_noise_dn: 3.5, time_offset_ms: -2 }
scene_pose: [600, 10, 5, 0, 0, 90]
sensor_truth: nominal
)"),
                                         d);
  ASSERT_TRUE(config.has_value()) << (d.empty() ? "" : d[0].message);
  EXPECT_EQ(config->scene, "lap-joint");
  EXPECT_EQ(config->seed, 42u);
  EXPECT_EQ(config->noise.image_noise_dn, 3.5);
  EXPECT_EQ(config->noise.time_offset_ms, -2);
  EXPECT_EQ(config->noise.speckle_intensity, NoiseModel::paper().speckle_intensity);
  EXPECT_EQ(config->noise_name, "paper+overrides");
  EXPECT_FALSE(config->perturbed_sensor);
  EXPECT_NEAR(config->scene_pose.translation().y(), 10, 1e-12);
  EXPECT_NEAR(config->scene_pose.linear()(1, 0), 1, 1e-12);  // Rz = 90: X_scene along base +Y
}

TEST(WorldConfig, NoneTurnsEveryNoiseSourceOff) {
  std::vector<host::Diagnostic> d;
  const auto config = parse_world_config(YAML::Load("noise: none"), d);
  ASSERT_TRUE(config.has_value());
  const NoiseModel& n = config->noise;
  for (double v : {n.image_noise_dn, n.speckle_intensity, n.speckle_centre_px, n.robot_pose_mm,
                   n.robot_pose_deg, n.robot_report_mm, n.robot_report_deg, n.time_offset_ms,
                   n.time_jitter_ms, n.profile_mode_centre_px})
    EXPECT_EQ(v, 0);
}

TEST(WorldConfig, ReportsEveryMistakeAtItsLineWithSuggestions) {
  const auto d = problems(R"(scene: ""
seed: -3
noise: loud
sceen_pose: [1, 2]
scene_pose: [1, 2, 3]
noise_overrides: { image_noise: 2, speckle_intensity: -1 }
)");
  ASSERT_EQ(d.size(), 7u);
  EXPECT_EQ(d[0].path, "world.scene");
  EXPECT_EQ(d[0].mark.line, 1);
  EXPECT_EQ(d[1].path, "world.seed");
  EXPECT_NE(d[2].message.find("none | paper"), std::string::npos);
  EXPECT_EQ(d[3].path, "world.sceen_pose");
  EXPECT_NE(d[3].message.find("did you mean 'scene_pose'"), std::string::npos);
  EXPECT_EQ(d[3].mark.line, 4);
  EXPECT_EQ(d[4].path, "world.scene_pose");
  EXPECT_NE(d[5].message.find("did you mean 'image_noise_dn'"), std::string::npos);
  EXPECT_EQ(d[6].path, "world.noise_overrides.speckle_intensity");
}

TEST(WorldConfig, AnEmptySectionIsTheDefaultWorld) {
  std::vector<host::Diagnostic> d;
  const auto config = parse_world_config(YAML::Load("{}"), d);
  ASSERT_TRUE(config.has_value());
  EXPECT_EQ(config->scene, "cone-plate-small");
  EXPECT_EQ(config->noise_name, "paper");
}

}  // namespace
}  // namespace seamtrack::virtual_cell
