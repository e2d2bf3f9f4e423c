// The depth warp's parts on exact geometry: the camera motion from matches with a virtual
// depth (PnP, outliers, depth edges, bounds), the homography it induces on one object, and
// the overscan intrinsics.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "svr/synthesis/camera_motion.h"

namespace svr::synthesis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr int kOverscan = 16;

MountedCamera RealCamera() {
  MountedCamera c;  // 320 x 240, f 228.5
  return c;
}

// Depth of a scene seen by the virtual camera: the ground 0.16 m below the optical centre
// (camera y is down) up to a wall 6 m ahead, the wall above the horizon.
cv::Mat SceneDepth(const MountedCamera& c) {
  cv::Mat depth(c.height, c.width, CV_32FC1);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const double ray_y = (v - c.cy) / c.fy;  // y / z of the ray
      const double ground_z = ray_y > 0 ? 0.16 / ray_y : HUGE_VAL;
      depth.at<float>(v, u) = static_cast<float>(std::min(ground_z, 6.0));
    }
  }
  return depth;
}

cv::Vec3d BackProject(const MountedCamera& c, double u, double v, double z) {
  return {(u - c.cx) / c.fx * z, (v - c.cy) / c.fy * z, z};
}

cv::Point2f Project(const MountedCamera& c, const cv::Vec3d& p) {
  return {static_cast<float>(c.fx * p[0] / p[2] + c.cx), static_cast<float>(c.fy * p[1] / p[2] + c.cy)};
}

CameraMotion Motion(double tx, double ty, double tz, double yaw_rad) {
  CameraMotion m;
  cv::Rodrigues(cv::Vec3d(0, yaw_rad, 0), m.R_real_virtual);  // about camera y (down): a yaw
  m.t_real_virtual = cv::Vec3d(tx, ty, tz);
  return m;
}

// Matches on a grid of the virtual image, moved exactly by @p motion, with pixel noise, and
// @p outlier_share of them moved anywhere.
Correspondences GridMatches(const CameraMotion& motion, const cv::Mat& depth, const MountedCamera& virtual_camera,
                            const MountedCamera& real_camera, double outlier_share, std::mt19937& rng) {
  std::normal_distribution<double> noise(0, 0.3);
  std::uniform_real_distribution<double> unit(0, 1);
  Correspondences matches;
  for (int v = kOverscan + 8; v < virtual_camera.height - kOverscan; v += 12) {
    for (int u = kOverscan + 8; u < virtual_camera.width - kOverscan; u += 12) {
      const cv::Vec3d p = BackProject(virtual_camera, u, v, depth.at<float>(v, u));
      cv::Point2f q = Project(real_camera, motion.R_real_virtual * p + motion.t_real_virtual);
      if (unit(rng) < outlier_share) {
        q = {static_cast<float>(unit(rng) * real_camera.width), static_cast<float>(unit(rng) * real_camera.height)};
      } else {
        q += cv::Point2f(static_cast<float>(noise(rng)), static_cast<float>(noise(rng)));
      }
      matches.push_back({cv::Point2f(static_cast<float>(u), static_cast<float>(v)), q, 1.0F});
    }
  }
  return matches;
}

TEST(OverscanIntrinsics, GrowsTheImageAndMovesThePrincipalPoint) {
  const MountedCamera c = OverscanIntrinsics(RealCamera(), kOverscan);
  EXPECT_EQ(c.width, 320 + 2 * kOverscan);
  EXPECT_EQ(c.height, 240 + 2 * kOverscan);
  EXPECT_DOUBLE_EQ(c.cx, 159.5 + kOverscan);
  EXPECT_DOUBLE_EQ(c.cy, 119.5 + kOverscan);
  EXPECT_DOUBLE_EQ(c.fx, 228.5);
  EXPECT_THAT([] { OverscanIntrinsics(RealCamera(), -1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("overscan_px must be >= 0, got -1")));
}

TEST(EstimateCameraMotion, RecoversAColocationErrorDespiteAThirdOfOutliers) {
  const MountedCamera real = RealCamera();
  const MountedCamera virtual_camera = OverscanIntrinsics(real, kOverscan);
  const cv::Mat depth = SceneDepth(virtual_camera);
  const CameraMotion truth = Motion(0.04, -0.005, 0.02, 0.3 * M_PI / 180);
  std::mt19937 rng(7);
  const Correspondences matches = GridMatches(truth, depth, virtual_camera, real, 0.33, rng);
  ASSERT_GT(matches.size(), 300U);
  const CameraMotionEstimate e = EstimateCameraMotion(matches, depth, virtual_camera, real, CameraMotionConfig{});
  ASSERT_TRUE(e.accepted) << ToString(e.rejection);
  EXPECT_EQ(e.rejection, TransformRejection::kAccepted);
  EXPECT_LT(cv::norm(e.motion.t_real_virtual - truth.t_real_virtual), 0.004) << e.motion.t_real_virtual;
  cv::Vec3d rotation_error;
  cv::Rodrigues(e.motion.R_real_virtual * truth.R_real_virtual.t(), rotation_error);
  EXPECT_LT(cv::norm(rotation_error), 0.05 * M_PI / 180);
  // The outliers are not inliers (a third of the grid), the rest nearly all are.
  EXPECT_LT(e.inliers, static_cast<int>(0.75 * static_cast<double>(matches.size())));
  EXPECT_GT(e.inliers, static_cast<int>(0.55 * static_cast<double>(matches.size())));
}

TEST(EstimateCameraMotion, LeavesOutMatchesWithoutDepthOrOnDepthEdges) {
  const MountedCamera real = RealCamera();
  const MountedCamera virtual_camera = OverscanIntrinsics(real, kOverscan);
  // A wall 6 m ahead with a box face 0.8 m ahead in front of it.
  cv::Mat depth(virtual_camera.height, virtual_camera.width, CV_32FC1, cv::Scalar(6.0F));
  const cv::Rect face(97, 85, 120, 90);  // edges on the match grid (u, v = 24 + 12 k)
  depth(face).setTo(0.8F);
  std::mt19937 rng(3);
  const Correspondences matches = GridMatches(Motion(0.02, 0, 0, 0), depth, virtual_camera, real, 0.0, rng);
  const CameraMotionEstimate all = EstimateCameraMotion(matches, depth, virtual_camera, real, CameraMotionConfig{});
  ASSERT_TRUE(all.accepted) << ToString(all.rejection);
  EXPECT_LT(cv::norm(all.motion.t_real_virtual - cv::Vec3d(0.02, 0, 0)), 0.003);
  // A match with a 4-neighbour of the other depth sits on the box's outline.
  int on_the_outline = 0;
  for (const Correspondence& m : matches) {
    const cv::Point p(static_cast<int>(m.virtual_px.x), static_cast<int>(m.virtual_px.y));
    const bool inside = face.contains(p);
    bool edge = false;
    for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
      edge = edge || face.contains(p + d) != inside;
    }
    on_the_outline += edge;
  }
  ASSERT_GT(on_the_outline, 0);
  EXPECT_EQ(all.usable_matches, static_cast<int>(matches.size()) - on_the_outline);
  // No depth (the sky): nothing to estimate from.
  depth.setTo(0);
  const CameraMotionEstimate sky = EstimateCameraMotion(matches, depth, virtual_camera, real, CameraMotionConfig{});
  EXPECT_FALSE(sky.accepted);
  EXPECT_EQ(sky.rejection, TransformRejection::kTooFewMatches);
  EXPECT_EQ(sky.usable_matches, 0);
}

TEST(EstimateCameraMotion, RejectsAMotionBeyondTheBounds) {
  const MountedCamera real = RealCamera();
  const MountedCamera virtual_camera = OverscanIntrinsics(real, kOverscan);
  const cv::Mat depth = SceneDepth(virtual_camera);
  std::mt19937 rng(5);
  const Correspondences matches = GridMatches(Motion(0.12, 0, 0, 0), depth, virtual_camera, real, 0.0, rng);
  CameraMotionConfig config;
  config.max_translation_m = 0.1;
  const CameraMotionEstimate e = EstimateCameraMotion(matches, depth, virtual_camera, real, config);
  EXPECT_FALSE(e.accepted);
  EXPECT_EQ(e.rejection, TransformRejection::kExcessiveDistortion);
  EXPECT_GT(e.inliers, 100);  // the fit was fine, the motion is not believable
}

TEST(EstimateCameraMotion, RefusesBadInput) {
  const MountedCamera real = RealCamera();
  EXPECT_THAT([&] { EstimateCameraMotion({}, cv::Mat(240, 320, CV_32FC1, 1.0F), OverscanIntrinsics(real, 2), real, {}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_depth is 320x240 but the virtual camera is 324x244")));
  EXPECT_THAT([&] { EstimateCameraMotion({}, cv::Mat(240, 320, CV_8UC1), real, real, {}); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("virtual_depth must be CV_32FC1")));
  CameraMotionConfig bad;
  bad.min_inliers = 5;
  EXPECT_THAT([&] { EstimateCameraMotion({}, cv::Mat(240, 320, CV_32FC1, 1.0F), real, real, bad); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("CameraMotionConfig: min_inliers must be >= 6, got 5")));
}

TEST(ObjectHomography, MovesANearObjectByItsOwnParallax) {
  const MountedCamera real = RealCamera();
  const MountedCamera virtual_camera = OverscanIntrinsics(real, kOverscan);
  // A box face 0.8 m ahead in front of a wall at 6 m; the real camera 4 cm to the right.
  cv::Mat depth(virtual_camera.height, virtual_camera.width, CV_32FC1, cv::Scalar(6.0F));
  cv::Mat mask = cv::Mat::zeros(depth.size(), CV_8UC1);
  const cv::Rect face(150, 120, 60, 40);
  depth(face).setTo(0.8F);
  mask(face).setTo(255);
  const CameraMotion motion = Motion(-0.04, 0, 0, 0);  // x_real = x_virtual - 4 cm
  const std::optional<cv::Matx33d> H = ObjectHomography(motion, mask, depth, virtual_camera, real);
  ASSERT_TRUE(H.has_value());
  for (const cv::Point2d p : {cv::Point2d(150, 120), cv::Point2d(209, 159), cv::Point2d(180, 140)}) {
    const cv::Vec3d q = *H * cv::Vec3d(p.x, p.y, 1);
    // The face shifts by f t / z = 228.5 * 0.04 / 0.8 = 11.4 px left, and by the overscan.
    EXPECT_NEAR(q[0] / q[2], p.x - kOverscan - 11.425, 1e-4) << p;
    EXPECT_NEAR(q[1] / q[2], p.y - kOverscan, 1e-4) << p;
  }
  // The wall behind it shifts by only 1.5 px: one homography cannot do both.
  cv::Mat wall = 255 - mask;
  const std::optional<cv::Matx33d> H_wall = ObjectHomography(motion, wall, depth, virtual_camera, real);
  ASSERT_TRUE(H_wall.has_value());
  const cv::Vec3d w = *H_wall * cv::Vec3d(20, 20, 1);
  EXPECT_NEAR(w[0] / w[2], 20 - kOverscan - 228.5 * 0.04 / 6.0, 1e-4);
  // No depth under the mask: no homography.
  EXPECT_FALSE(ObjectHomography(motion, mask, cv::Mat::zeros(depth.size(), CV_32FC1), virtual_camera, real));
  EXPECT_NEAR(MedianObjectDepth(mask, depth), 0.8, 1e-6);
}

}  // namespace
}  // namespace svr::synthesis
