// SynthesisNodeConfig::FromConfig: every key of a good file read into the struct, the defaults
// of an empty one (and the shipped file equal to them), unknown keys, out-of-range and unknown
// values rejected with file, key and line; the forward-looking camera mount.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "svr/base/config.h"
#include "svr/synthesis/synthesis_node_config.h"

namespace svr::synthesis {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

SynthesisNodeConfig FromYaml(const std::string& yaml) {
  return SynthesisNodeConfig::FromConfig(ConfigNode::FromString(yaml, "synthesis.yaml"));
}

TEST(SynthesisNodeConfigFromConfig, ReadsEveryKeyOfAGoodFile) {
  const SynthesisNodeConfig config = FromYaml(R"(
node:
  speed_source: wheel_odom
  max_steer_rad: 0.5
  action_max_age_s: 0.25
  objects: min_instance
  min_instance: 3
  use_camera_info: false
  camera_mount: {x: 0.2, y: 0.01, z: 0.3, pitch_down_deg: 0}
  progress_period_s: 2
pairing: {max_offset_s: 0.02, max_pending: 4}
synthesis:
  matcher: sift_bf
  use_motion_filter: false
  exclude_object_matches: false
  object_match_margin_px: 10
  depth_warp: true
  camera_motion: {reprojection_threshold_px: 3.0, min_inliers: 20, max_depth_m: 40.0, max_translation_m: 0.5,
                  max_rotation_rad: 0.1, max_fallback_age_frames: 5}
  camera: {width: 640, height: 480, fx: 500.0, fy: 501.0, cx: 319.5, cy: 239.5}
  motion_filter: {horizon_steps: 12, step_s: 0.1, min_lookahead_m: 2.0, start_ahead_m: 0.5, wheelbase_m: 0.3,
                  roi_area_fraction: 0.5, roi_aspect: 1.5, max_shear_rad: 0.5}
  transform: {model: similarity, roi_model: homography, reprojection_threshold_px: 2.5, min_inliers: 12,
              max_fallback_age_frames: 7}
  compositor: {feather_px: 2.0, match_exposure: true}
)");
  EXPECT_EQ(config.speed_source, SpeedSource::kWheelOdom);
  EXPECT_DOUBLE_EQ(config.max_steer_rad, 0.5);
  EXPECT_DOUBLE_EQ(config.action_max_age_s, 0.25);
  EXPECT_EQ(config.objects, ObjectSource::kMinInstance);
  EXPECT_EQ(config.min_instance, 3);
  EXPECT_FALSE(config.use_camera_info);
  EXPECT_DOUBLE_EQ(config.progress_period_s, 2);
  // pitch_down_deg 0: the optical axis (z) is the base's x, optical x is the base's -y.
  const Eigen::Isometry3d& X_base_camera = config.synthesis.camera.X_base_camera;
  EXPECT_TRUE(X_base_camera.translation().isApprox(Eigen::Vector3d(0.2, 0.01, 0.3)));
  EXPECT_TRUE(X_base_camera.linear().col(2).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(X_base_camera.linear().col(0).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_DOUBLE_EQ(config.pairing.max_offset_s, 0.02);
  EXPECT_EQ(config.pairing.max_pending, 4U);
  const SynthesisConfig& s = config.synthesis;
  EXPECT_EQ(s.matcher.kind, MatcherKind::kSiftBf);
  EXPECT_FALSE(s.use_motion_filter);
  EXPECT_FALSE(s.exclude_object_matches);
  EXPECT_EQ(s.object_match_margin_px, 10);
  EXPECT_TRUE(s.depth_warp);
  EXPECT_DOUBLE_EQ(s.camera_motion.reprojection_threshold_px, 3.0);
  EXPECT_EQ(s.camera_motion.min_inliers, 20);
  EXPECT_DOUBLE_EQ(s.camera_motion.max_depth_m, 40.0);
  EXPECT_DOUBLE_EQ(s.camera_motion.max_translation_m, 0.5);
  EXPECT_DOUBLE_EQ(s.camera_motion.max_rotation_rad, 0.1);
  EXPECT_EQ(s.camera_motion.max_fallback_age_frames, 5);
  EXPECT_EQ(s.camera.width, 640);
  EXPECT_EQ(s.camera.height, 480);
  EXPECT_DOUBLE_EQ(s.camera.fx, 500.0);
  EXPECT_DOUBLE_EQ(s.camera.fy, 501.0);
  EXPECT_DOUBLE_EQ(s.camera.cx, 319.5);
  EXPECT_DOUBLE_EQ(s.camera.cy, 239.5);
  EXPECT_EQ(s.motion_filter.horizon_steps, 12);
  EXPECT_DOUBLE_EQ(s.motion_filter.step_s, 0.1);
  EXPECT_DOUBLE_EQ(s.motion_filter.min_lookahead_m, 2.0);
  EXPECT_DOUBLE_EQ(s.motion_filter.start_ahead_m, 0.5);
  EXPECT_DOUBLE_EQ(s.motion_filter.wheelbase_m, 0.3);
  EXPECT_DOUBLE_EQ(s.motion_filter.roi_area_fraction, 0.5);
  EXPECT_DOUBLE_EQ(s.motion_filter.roi_aspect, 1.5);
  EXPECT_DOUBLE_EQ(s.motion_filter.max_shear_rad, 0.5);
  EXPECT_EQ(s.transform.model, TransformModel::kSimilarity);
  EXPECT_EQ(s.transform.roi_model, TransformModel::kHomography);
  EXPECT_DOUBLE_EQ(s.transform.reprojection_threshold_px, 2.5);
  EXPECT_EQ(s.transform.min_inliers, 12);
  EXPECT_EQ(s.transform.max_fallback_age_frames, 7);
  EXPECT_DOUBLE_EQ(s.compositor.feather_px, 2.0);
  EXPECT_TRUE(s.compositor.match_exposure);
}

TEST(SynthesisNodeConfigFromConfig, AnEmptyFileGivesTheDefaultsWithTheLimoMount) {
  const SynthesisNodeConfig config = FromYaml("{}");
  const SynthesisNodeConfig code;  // the struct's own defaults
  EXPECT_EQ(config.speed_source, code.speed_source);
  EXPECT_DOUBLE_EQ(config.max_steer_rad, code.max_steer_rad);
  EXPECT_EQ(config.objects, code.objects);
  EXPECT_EQ(config.min_instance, code.min_instance);
  EXPECT_TRUE(config.use_camera_info);
  EXPECT_DOUBLE_EQ(config.pairing.max_offset_s, kDefaultMaxPairingOffsetS);  // not PairingConfig's 0.05
  EXPECT_EQ(config.pairing.max_pending, code.pairing.max_pending);
  EXPECT_EQ(config.synthesis.matcher.kind, MatcherKind::kNc);
  EXPECT_TRUE(config.synthesis.camera.X_base_camera.isApprox(DefaultCameraMount()));
  // A `node` section without camera_mount keeps that mount too.
  EXPECT_TRUE(FromYaml("node: {min_instance: 2}").synthesis.camera.X_base_camera.isApprox(DefaultCameraMount()));
}

TEST(SynthesisNodeConfigFromConfig, TheShippedFileSaysWhatTheCodeDoes) {
  const SynthesisNodeConfig shipped =
      SynthesisNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/synthesis.yaml");
  const SynthesisNodeConfig defaults = FromYaml("{}");
  EXPECT_EQ(shipped.speed_source, defaults.speed_source);
  EXPECT_DOUBLE_EQ(shipped.max_steer_rad, defaults.max_steer_rad);
  EXPECT_DOUBLE_EQ(shipped.action_max_age_s, defaults.action_max_age_s);
  EXPECT_EQ(shipped.objects, defaults.objects);
  EXPECT_DOUBLE_EQ(shipped.pairing.max_offset_s, defaults.pairing.max_offset_s);
  EXPECT_EQ(shipped.synthesis.matcher.kind, defaults.synthesis.matcher.kind);
  EXPECT_EQ(shipped.synthesis.transform.model, defaults.synthesis.transform.model);
  EXPECT_EQ(shipped.synthesis.transform.roi_model, defaults.synthesis.transform.roi_model);
  EXPECT_DOUBLE_EQ(shipped.synthesis.motion_filter.roi_area_fraction,
                   defaults.synthesis.motion_filter.roi_area_fraction);
  EXPECT_EQ(shipped.synthesis.exclude_object_matches, defaults.synthesis.exclude_object_matches);
  EXPECT_EQ(shipped.synthesis.object_match_margin_px, defaults.synthesis.object_match_margin_px);
  // pitch_down_deg 8.594 is 0.15 rad to within the degrees' three decimals.
  EXPECT_TRUE(shipped.synthesis.camera.X_base_camera.isApprox(defaults.synthesis.camera.X_base_camera, 1e-5));
}

TEST(SynthesisNodeConfigFromConfig, RejectsAnUnknownKeyNamingFileKeyLineAndTheNearMiss) {
  EXPECT_THAT([] { FromYaml("pairing:\n  max_offset_s: 0.02\nnode:\n  speed_sorce: wheel_odom\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "synthesis.yaml: unknown key 'node.speed_sorce' (line 4); known keys here: ")));
  EXPECT_THAT([] { FromYaml("node:\n  speed_sorce: wheel_odom\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("did you mean 'speed_source'?")));
  EXPECT_THAT([] { FromYaml("synthesis:\n  matchr: nc\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("unknown key 'synthesis.matchr' (line 2)")));
}

TEST(SynthesisNodeConfigFromConfig, RejectsAnOutOfRangeValueWithTheRangeAndTheValue) {
  EXPECT_THAT([] { FromYaml("node:\n  min_instance: 0\n"); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("synthesis.yaml: key 'node.min_instance' (line 2): expected a value in [1, 65535], got 0")));
  EXPECT_THAT([] { FromYaml("pairing:\n  max_pending: 1001\n"); },
              ThrowsMessage<ConfigError>(
                  HasSubstr("key 'pairing.max_pending' (line 2): expected a value in [1, 1000], got 1001")));
  EXPECT_THAT([] { FromYaml("synthesis:\n  object_match_margin_px: 100\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "key 'synthesis.object_match_margin_px' (line 2): expected a value in [0, 64], got 100")));
  EXPECT_THAT([] { FromYaml("node:\n  camera_mount: {pitch_down_deg: 90.5}\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "key 'node.camera_mount.pitch_down_deg' (line 2): expected a value in [-89, 89], got 90.5")));
}

TEST(SynthesisNodeConfigFromConfig, RejectsUnknownNamesSayingWhatIsAllowed) {
  EXPECT_THAT([] { FromYaml("node:\n  speed_source: gps\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "key 'node.speed_source' (line 2): 'gps': use virtual_odom or wheel_odom")));
  EXPECT_THAT([] { FromYaml("node:\n  objects: all\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'node.objects' (line 2): 'all': use obstacles or min_instance")));
  EXPECT_THAT([] { FromYaml("synthesis:\n  matcher: orb\n"); },
              ThrowsMessage<ConfigError>(HasSubstr("key 'synthesis.matcher' (line 2): unknown matcher 'orb'")));
  EXPECT_THAT([] { FromYaml("synthesis:\n  transform:\n    roi_model: affine\n"); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "key 'synthesis.transform.roi_model' (line 3): transform model must be homography or similarity, "
                  "got 'affine'")));
}

TEST(SynthesisNodeConfigFromConfig, ReportsWhatAValidateRefusesWithTheFile) {
  EXPECT_THAT([] { FromYaml("synthesis:\n  motion_filter:\n    roi_area_fraction: 2.0\n"); },
              ThrowsMessage<ConfigError>(AllOf(StartsWith("synthesis.yaml: "),
                                               HasSubstr("roi_area_fraction must be in (0, 1], got 2.0"))));
  EXPECT_THAT([] { FromYaml("pairing:\n  max_offset_s: 0.01\nsynthesis:\n  camera: {fx: -1.0}\n"); },
              ThrowsMessage<ConfigError>(AllOf(StartsWith("synthesis.yaml: "), HasSubstr("fx"))));
}

TEST(SynthesisNodeConfig, RejectsUnknownKeysAndBadValuesNamingThem) {
  EXPECT_THAT([] { SynthesisNodeConfig::FromConfig(ConfigNode::FromString("synthesis:\n  matchr: nc\n", "test")); },
              ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("matchr")));
  EXPECT_THAT([] { SynthesisNodeConfig::FromConfig(ConfigNode::FromString("synthesis:\n  matcher: orb\n", "test")); },
              ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("unknown matcher 'orb'")));
  EXPECT_THAT(
      [] { SynthesisNodeConfig::FromConfig(ConfigNode::FromString("node:\n  speed_source: gps\n", "test")); },
      ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("'gps': use virtual_odom or wheel_odom")));
  EXPECT_THAT([] {
    SynthesisNodeConfig::FromConfig(
        ConfigNode::FromString("synthesis:\n  motion_filter:\n    roi_area_fraction: 2\n", "test"));
  },
              ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("roi_area_fraction must be in (0, 1]")));
  EXPECT_THAT([] {
    SynthesisNodeConfig::FromConfig(ConfigNode::FromString("synthesis:\n  transform:\n    roi_model: affine\n", "test"));
  },
              ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("must be homography or similarity, got 'affine'")));
  const SynthesisNodeConfig swapped = SynthesisNodeConfig::FromConfig(ConfigNode::FromString(
      "synthesis:\n  transform:\n    model: similarity\n    roi_model: homography\n", "test"));
  EXPECT_EQ(swapped.synthesis.transform.model, TransformModel::kSimilarity);
  EXPECT_EQ(swapped.synthesis.transform.roi_model, TransformModel::kHomography);
  const SynthesisNodeConfig defaults = SynthesisNodeConfig::FromConfig(ConfigNode::FromString("{}", "test"));
  EXPECT_EQ(defaults.synthesis.matcher.kind, MatcherKind::kNc);
  EXPECT_DOUBLE_EQ(defaults.pairing.max_offset_s, 0.033);
  EXPECT_EQ(defaults.synthesis.transform.model, TransformModel::kHomography);
  EXPECT_EQ(defaults.synthesis.transform.roi_model, TransformModel::kSimilarity);
  // The shipped file says what the code does.
  const SynthesisNodeConfig shipped =
      SynthesisNodeConfig::LoadFile(std::string(SVR_SOURCE_DIR) + "/deploy/config/synthesis.yaml");
  EXPECT_EQ(shipped.synthesis.transform.model, defaults.synthesis.transform.model);
  EXPECT_EQ(shipped.synthesis.transform.roi_model, defaults.synthesis.transform.roi_model);
  EXPECT_DOUBLE_EQ(shipped.synthesis.motion_filter.roi_area_fraction,
                   defaults.synthesis.motion_filter.roi_area_fraction);
  EXPECT_EQ(shipped.synthesis.exclude_object_matches, defaults.synthesis.exclude_object_matches);
  EXPECT_EQ(shipped.synthesis.object_match_margin_px, defaults.synthesis.object_match_margin_px);
  EXPECT_THAT([] {
    SynthesisNodeConfig::FromConfig(ConfigNode::FromString("synthesis:\n  object_match_margin_px: 100\n", "test"));
  },
              ::testing::ThrowsMessage<ConfigError>(::testing::HasSubstr("object_match_margin_px")));
}

TEST(ForwardLookingCameraMount, TiltsTheOpticalAxisDownByThePitch) {
  constexpr double kPitchRad = 0.15;
  const Eigen::Isometry3d X_base_camera = ForwardLookingCameraMount(0.12, 0.0, 0.16, kPitchRad);
  const Eigen::Matrix3d R = X_base_camera.linear();
  EXPECT_TRUE(R.isUnitary(1e-12));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);  // a rotation, not a reflection
  // Optical z: forward and down by the pitch; optical y: down (and a little forward).
  EXPECT_TRUE(R.col(2).isApprox(Eigen::Vector3d(std::cos(kPitchRad), 0, -std::sin(kPitchRad))));
  EXPECT_LT(R.col(1).z(), -0.9);
  EXPECT_TRUE(X_base_camera.translation().isApprox(Eigen::Vector3d(0.12, 0.0, 0.16)));
  EXPECT_TRUE(DefaultCameraMount().isApprox(X_base_camera));
}

TEST(DescribeConfig, NamesTheMatcherItsOptionsThePairingWindowAndTheObjects) {
  SynthesisNodeConfig config;
  config.synthesis.matcher.kind = MatcherKind::kNc;
  config.pairing.max_offset_s = 0.033;
  EXPECT_EQ(DescribeConfig(config),
            "synthesis: matcher nc + MAAF, pairing within 33 ms, objects from /svr/virtual/obstacles");
  config.synthesis.use_motion_filter = false;
  config.synthesis.depth_warp = true;
  config.objects = ObjectSource::kMinInstance;
  config.min_instance = 7;
  EXPECT_EQ(DescribeConfig(config),
            "synthesis: matcher nc + depth warp (waits for /svr/virtual/camera/depth), pairing within 33 ms, "
            "objects from instances >= 7");
}

TEST(ObjectIdsFor, TakesTheObstacleListOrEveryInstanceFromMinInstanceUp) {
  cv::Mat instances = cv::Mat::zeros(4, 4, CV_16UC1);
  instances.at<std::uint16_t>(0, 0) = 3;
  instances.at<std::uint16_t>(1, 1) = 9;
  instances.at<std::uint16_t>(2, 2) = 12;
  SynthesisNodeConfig config;
  config.objects = ObjectSource::kObstacles;
  EXPECT_EQ(ObjectIdsFor(config, instances, {12, 40}), (std::vector<std::uint16_t>{12, 40}));
  config.objects = ObjectSource::kMinInstance;
  config.min_instance = 9;
  EXPECT_EQ(ObjectIdsFor(config, instances, {12, 40}), (std::vector<std::uint16_t>{9, 12}));
}

}  // namespace
}  // namespace svr::synthesis
