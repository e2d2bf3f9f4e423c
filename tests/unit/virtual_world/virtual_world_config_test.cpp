#include <cmath>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/sim/robot_sensors.h"

#include "svr/virtual_world/virtual_world_config.h"

namespace svr::virtual_world {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

VirtualWorldConfig Parse(const std::string& yaml) {
  return VirtualWorldConfig::FromConfig(ConfigNode::FromString(yaml, "/etc/svr/virtual_world.yaml"));
}

/// The ConfigError message of parsing @p yaml ("" if it parsed).
std::string ErrorOf(const std::string& yaml) {
  try {
    Parse(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(VirtualWorldConfig, DefaultsNeedOnlyTheScenario) {
  const VirtualWorldConfig c = Parse("scenario: ../scenarios/cut_in.yaml\n");
  EXPECT_EQ(c.scenario_path, "/etc/scenarios/cut_in.yaml");  // relative to the file
  EXPECT_DOUBLE_EQ(c.tick_rate_hz, 50);
  EXPECT_TRUE(c.lidar_enabled);
  EXPECT_TRUE(c.camera_enabled);
  EXPECT_EQ(c.lidar.beams, 16);  // Spinning16
  EXPECT_EQ(c.lidar.horizontal_samples, 1800);
  const sim::CameraConfig real = sim::RobotCamera();  // the real camera's intrinsics and mount
  EXPECT_EQ(c.camera.width, real.width);
  EXPECT_DOUBLE_EQ(c.camera.fx, real.fx);
  EXPECT_TRUE(c.camera.X_base_camera.isApprox(real.X_base_camera));
  // The virtual camera renders 32 px beyond the real image on every side.
  EXPECT_EQ(c.camera_overscan_px, 32);
  const sim::CameraConfig rendered = c.VirtualCamera();
  EXPECT_EQ(rendered.width, real.width + 64);
  EXPECT_EQ(rendered.height, real.height + 64);
  EXPECT_DOUBLE_EQ(rendered.cx, real.cx + 32);
  EXPECT_DOUBLE_EQ(rendered.cy, real.cy + 32);
  EXPECT_DOUBLE_EQ(rendered.fx, real.fx);
  EXPECT_DOUBLE_EQ(c.lidar.rate_hz, sim::RobotLidar().rate_hz);
  EXPECT_TRUE(c.lidar.X_base_lidar.isApprox(sim::RobotLidar().X_base_lidar));
  EXPECT_DOUBLE_EQ(c.static_map.density_m, 0.02);
  EXPECT_EQ(c.pose_buffer.extrapolation_horizon_ns, 100'000'000);
}

TEST(VirtualWorldConfig, ReadsEverySection) {
  const VirtualWorldConfig c = Parse(R"(
scenario: /data/s.yaml
tick_rate_hz: 25
ego: {length_m: 0.4}
lidar: {enabled: true, preset: planar2d, mount: {x_m: 0.1, z_m: 0.3, yaw_deg: 90}, horizontal_samples: 360,
        rate_hz: 5, max_range_m: 12, threads: 1}
camera: {enabled: false, width: 640, height: 480, fx: 500, fy: 501, cx: 319.5, cy: 239.5,
         mount: {x_m: 0.2, z_m: 0.1, pitch_down_deg: 10}, shadows: false, overscan_px: 8}
static_map: {density_m: 0.05, max_points: 1000}
pose_buffer: {extrapolation_horizon_s: 0.25, history_s: 5, max_samples: 50}
passthrough: {rate_hz: 5, position_noise_m: 0.02, yaw_noise_deg: 1, latency_s: 0.1, seed: 3,
              X_virtual_physical: {x_m: 1, y_m: -2, yaw_deg: 90}}
)");
  EXPECT_EQ(c.scenario_path, "/data/s.yaml");
  EXPECT_DOUBLE_EQ(c.tick_rate_hz, 25);
  EXPECT_DOUBLE_EQ(c.ego.length_m, 0.4);
  EXPECT_EQ(c.lidar.Elevations().size(), 1U);  // planar2d
  EXPECT_EQ(c.lidar.horizontal_samples, 360);
  EXPECT_DOUBLE_EQ(c.lidar.max_range_m, 12);
  EXPECT_NEAR(c.lidar.X_base_lidar.translation().z(), 0.3, 1e-12);
  EXPECT_NEAR((c.lidar.X_base_lidar.linear() * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-12);
  EXPECT_FALSE(c.camera_enabled);
  EXPECT_EQ(c.camera.width, 640);
  EXPECT_EQ(c.camera_overscan_px, 8);
  EXPECT_EQ(c.VirtualCamera().width, 656);
  EXPECT_DOUBLE_EQ(c.camera.fy, 501);
  EXPECT_FALSE(c.camera.shadows);
  EXPECT_EQ(c.static_map.max_points, 1000U);
  EXPECT_EQ(c.pose_buffer.extrapolation_horizon_ns, 250'000'000);
  EXPECT_EQ(c.pose_buffer.max_samples, 50U);
  EXPECT_DOUBLE_EQ(c.passthrough.output_rate_hz, 5);
  EXPECT_NEAR(c.passthrough.yaw_noise_sigma_rad, kPi / 180, 1e-15);
  EXPECT_EQ(c.passthrough.latency_ns, 100'000'000);
  // p_V = X_virtual_physical * p_P: the physical origin is at (1, -2) in V.
  EXPECT_TRUE(c.passthrough.X_virtual_physical.translation().isApprox(Eigen::Vector3d(1, -2, 0)));
  EXPECT_NEAR((c.passthrough.X_virtual_physical.linear() * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-12);
}

TEST(VirtualWorldConfig, ReadsTheCalibrationAsAMatrix) {
  const VirtualWorldConfig c = Parse(
      "scenario: s.yaml\npassthrough:\n  X_virtual_physical_matrix: [0, -1, 0, 1,  1, 0, 0, 2,  0, 0, 1, 0,  0, 0, 0, 1]\n");
  EXPECT_TRUE(c.passthrough.X_virtual_physical.isApprox(PlanarTransform(1, 2, kPi / 2), 1e-12));
}

TEST(VirtualWorldConfig, ErrorsNameTheKeyAndTheProblem) {
  EXPECT_THAT(ErrorOf("tick_rate_hz: 50\n"), HasSubstr("scenario"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\ntick_rate_hz: 0\n"), HasSubstr("tick_rate_hz"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\ntick_rate: 50\n"), HasSubstr("tick_rate"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\nlidar: {preset: velodyne}\n"),
              HasSubstr("must be 'spinning16' or 'planar2d', got 'velodyne'"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\nlidar: {min_range_m: 5, max_range_m: 2}\n"),
              HasSubstr("must exceed min_range_m"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\ncamera: {widht: 640}\n"), HasSubstr("camera.widht"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\ncamera: {near_m: 2, far_m: 1}\n"), HasSubstr("must exceed near_m"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\ncamera: {overscan_px: -4}\n"), HasSubstr("overscan_px"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\nstatic_map: {density_m: -1}\n"), HasSubstr("static_map.density_m"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\nstatic_map: {min_elevation_deg: 30, max_elevation_deg: 10}\n"),
              HasSubstr("max_elevation_deg must be in (min_elevation_deg, 90]"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\npose_buffer: {extrapolation_horizon_s: -0.1}\n"),
              HasSubstr("pose_buffer.extrapolation_horizon_s"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\npassthrough:\n  X_virtual_physical: {x_m: 1}\n"
                      "  X_virtual_physical_matrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"),
              HasSubstr("not both"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\npassthrough: {X_virtual_physical_matrix: [1, 0, 0]}\n"),
              HasSubstr("must have 16 numbers"));
  EXPECT_THAT(ErrorOf("scenario: s.yaml\npassthrough:\n  X_virtual_physical_matrix: [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, "
                      "0, 0, 0, 1]\n"),
              HasSubstr("not a proper rotation"));
  // Every message starts with the file.
  EXPECT_THAT(ErrorOf("scenario: s.yaml\ntick_rate_hz: -3\n"), ::testing::StartsWith("/etc/svr/virtual_world.yaml"));
}

TEST(VirtualWorldConfig, ValidateCatchesHandBuiltMistakes) {
  VirtualWorldConfig c;
  c.scenario_path = "s.yaml";
  EXPECT_NO_THROW(c.Validate());
  c.camera.fx = -1;
  try {
    c.Validate();
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("VirtualWorldConfig.camera"));
    EXPECT_THAT(e.what(), HasSubstr("fx"));
  }
  c.camera_enabled = false;  // a disabled camera's settings do not matter
  EXPECT_NO_THROW(c.Validate());
}

}  // namespace
}  // namespace svr::virtual_world
