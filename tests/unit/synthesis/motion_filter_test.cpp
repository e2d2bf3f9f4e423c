// MAAF: the Ackermann path prediction in closed form, the RoI (centre = the minimiser of the
// paper's (RoI), constant area, lean with the steering) and the filter itself: it keeps the
// matches on the projected path and drops a planted cluster of outliers outside it, which
// without it would capture the robust fit.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "svr/synthesis/motion_filter.h"
#include "svr/synthesis/robust_transform.h"

namespace svr::synthesis {
namespace {

constexpr double kTolM = 1e-9;

// The robot camera of svr::sim::RobotCamera(): 320 x 240, 70 deg horizontal field of view,
// 12 cm ahead of and 16 cm above the rear axle, pitched down 0.15 rad (optical z forward,
// x right, y down).
MountedCamera RobotCamera() {
  MountedCamera c;
  c.fx = c.fy = 160.0 / std::tan(35.0 * M_PI / 180.0);
  c.cx = 159.5;
  c.cy = 119.5;
  Eigen::Matrix3d R_base_camera;
  R_base_camera << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // optical axes in base: z->x, x->-y, y->-z
  const Eigen::AngleAxisd pitch_down(0.15, Eigen::Vector3d::UnitY());
  c.X_base_camera = Eigen::Isometry3d::Identity();
  c.X_base_camera.linear() = pitch_down.toRotationMatrix() * R_base_camera;
  c.X_base_camera.translation() = Eigen::Vector3d(0.12, 0, 0.16);
  return c;
}

TEST(PredictPath, DrivesStraightAtTheActionsSpeed) {
  MotionFilterConfig config;  // H = 10 steps of 0.2 s, starting 0.4 m ahead
  const auto states = PredictPath({{0.5, 0.0}}, config);
  ASSERT_EQ(states.size(), 10U);
  for (int h = 0; h < 10; ++h) {
    EXPECT_NEAR(states[static_cast<std::size_t>(h)].x(), 0.4 + 0.5 * 0.2 * h, kTolM);  // 0.1 m a step
    EXPECT_NEAR(states[static_cast<std::size_t>(h)].y(), 0.0, kTolM);
  }
}

TEST(PredictPath, FollowsTheAckermannCircleOfAConstantSteer) {
  MotionFilterConfig config;
  const double steer = 0.3;
  const double radius = config.wheelbase_m / std::tan(steer);  // 0.647 m
  const auto states = PredictPath({{0.8, steer}}, config);
  // Starting at (0.4, 0) heading +x, turning left: the circle's centre is at (0.4, R).
  for (const auto& s : states) {
    EXPECT_NEAR(std::hypot(s.x() - 0.4, s.y() - radius), radius, 1e-9);
  }
  // Yaw grows by v dt tan(steer) / L per step.
  EXPECT_NEAR(states[5].z(), 5 * 0.8 * 0.2 * std::tan(steer) / config.wheelbase_m, 1e-9);
}

TEST(PredictPath, UsesEachPlannedActionThenHoldsTheLast) {
  MotionFilterConfig config;
  config.horizon_steps = 4;
  config.step_s = 1.0;
  config.start_ahead_m = 0;
  const auto states = PredictPath({{0.5, 0.0}, {0.25, 0.0}}, config);  // 0.5 + 0.25 * 2 = 1 m
  EXPECT_NEAR(states[1].x(), 0.5, kTolM);
  EXPECT_NEAR(states[2].x(), 0.75, kTolM);
  EXPECT_NEAR(states[3].x(), 1.0, kTolM);
}

TEST(PredictPath, LooksAheadAMinimumDistanceWhenStopped) {
  MotionFilterConfig config;  // min_lookahead_m 1.0 over 10 steps: 0.1 m each
  const auto states = PredictPath({{0.0, 0.0}}, config);
  EXPECT_NEAR(states.back().x(), 0.4 + 9 * 0.1, kTolM);
}

TEST(PredictPath, RejectsMissingOrNonFiniteActions) {
  EXPECT_THAT([] { PredictPath({}, MotionFilterConfig{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("PredictPath: needs at least one action")));
  EXPECT_THAT([] { PredictPath({{0.5, NAN}}, MotionFilterConfig{}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("action 0 must have a finite speed and |steer| < pi/2")));
  MotionFilterConfig bad;
  bad.roi_area_fraction = 0;
  EXPECT_THAT([&] { PredictPath({{0.5, 0}}, bad); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("roi_area_fraction must be in (0, 1], got 0")));
}

TEST(MotionRoi, IsCentredOnTheMeanOfTheProjectedPath) {
  const auto roi = ComputeMotionRoi({{0.5, 0.0}}, RobotCamera(), MotionFilterConfig{});
  ASSERT_TRUE(roi.has_value());
  ASSERT_EQ(roi->projected_path.size(), 10U);
  cv::Point2f mean(0, 0);
  for (const auto& p : roi->projected_path) mean += p * 0.1F;
  EXPECT_NEAR(roi->center.x, mean.x, 1e-3);
  EXPECT_NEAR(roi->center.y, mean.y, 1e-3);
  // Straight ahead: on the image's vertical centre line, below the horizon, not leaning.
  EXPECT_NEAR(roi->center.x, 159.5, 1e-3);
  EXPECT_GT(roi->center.y, 119.5);
  EXPECT_DOUBLE_EQ(roi->shear_rad, 0.0);
}

TEST(MotionRoi, KeepsItsAreaAndLeansIntoTheTurn) {
  const MotionFilterConfig config;
  const double image_area = 320.0 * 240.0;
  for (double steer : {-0.35, -0.1, 0.0, 0.1, 0.35}) {
    const auto roi = ComputeMotionRoi({{0.5, steer}}, RobotCamera(), config);
    ASSERT_TRUE(roi.has_value());
    // Shoelace area of the four corners.
    double area = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      const auto& p = roi->corners[i];
      const auto& q = roi->corners[(i + 1) % 4];
      area += p.x * q.y - q.x * p.y;
    }
    EXPECT_NEAR(std::abs(area) / 2, config.roi_area_fraction * image_area, 1.0) << steer;
    // A left turn (steer > 0) runs up and to the left in the image: the top leans left.
    if (steer > 0) {
      EXPECT_LT(roi->shear_rad, -0.05) << steer;
      EXPECT_LT(roi->center.x, 159.5) << steer;
    }
    if (steer < 0) {
      EXPECT_GT(roi->shear_rad, 0.05) << steer;
      EXPECT_GT(roi->center.x, 159.5) << steer;
    }
  }
}

TEST(MotionRoi, ContainsExactlyTheParallelogram) {
  MotionRoi roi;
  roi.center = {100, 100};
  roi.width_px = 40;
  roi.height_px = 20;
  roi.shear_rad = std::atan(1.0);  // 45 degrees: the top edge's centre is 10 px to the right
  EXPECT_TRUE(roi.Contains({100, 100}));
  EXPECT_TRUE(roi.Contains({129, 90}));   // top edge spans x in [90, 130]
  EXPECT_FALSE(roi.Contains({89, 90}));
  EXPECT_TRUE(roi.Contains({71, 110}));   // bottom edge spans x in [70, 110]
  EXPECT_FALSE(roi.Contains({111, 110}));
  EXPECT_FALSE(roi.Contains({100, 111}));
}

TEST(MotionRoi, IsAbsentWhenNoPredictedPointIsInFront) {
  MountedCamera backwards = RobotCamera();
  backwards.X_base_camera.linear() =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      backwards.X_base_camera.linear();
  backwards.X_base_camera.translation() = Eigen::Vector3d(-0.5, 0, 0.16);
  EXPECT_FALSE(ComputeMotionRoi({{0.5, 0.0}}, backwards, MotionFilterConfig{}).has_value());
}

// A scene drifted by a small known homography: matches along the projected path and on a
// grid over the lower image; and a planted cluster of 80 mutually consistent wrong matches in
// the top-left corner (say, a repeated facade), displaced by 25 px.
struct PlantedScene {
  cv::Matx33d H_true = cv::Matx33d(1, 0, 3.0, 0, 1, -2.0, 0, 0, 1);
  Correspondences on_path;
  Correspondences outliers;
};

PlantedScene MakePlantedScene(const MotionRoi& roi) {
  PlantedScene scene;
  const auto add = [&](cv::Point2f v, Correspondences& to, const cv::Matx33d& H) {
    const cv::Vec3d r = H * cv::Vec3d(v.x, v.y, 1);
    to.push_back({v, cv::Point2f(static_cast<float>(r[0] / r[2]), static_cast<float>(r[1] / r[2])), 1});
  };
  for (const auto& p : roi.projected_path) {
    // Only path points the camera sees can carry matches.
    if (p.x < 15 || p.x > 305 || p.y < 5 || p.y > 235) continue;
    for (float dx : {-12.0F, 0.0F, 12.0F}) add(p + cv::Point2f(dx, 0), scene.on_path, scene.H_true);
  }
  const cv::Matx33d H_wrong(1, 0, 25.0, 0, 1, 10.0, 0, 0, 1);
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 8; ++j) {
      // In the image's top-left corner, above the RoI (which reaches y ~ 50 at 45 % area).
      add(cv::Point2f(2.0F + 4 * i, 2.0F + 4 * j), scene.outliers, H_wrong);
    }
  }
  return scene;
}

TEST(MotionAwareFilter, KeepsThePathMatchesAndDropsAPlantedOutlierCluster) {
  const auto roi = ComputeMotionRoi({{0.5, 0.1}}, RobotCamera(), MotionFilterConfig{});
  ASSERT_TRUE(roi.has_value());
  const PlantedScene scene = MakePlantedScene(*roi);
  Correspondences all = scene.on_path;
  all.insert(all.end(), scene.outliers.begin(), scene.outliers.end());
  const Correspondences kept = KeepInsideRoi(all, *roi);
  // Every path match kept (the real points are within 15 px of the visible path, which the
  // 186 px square around its mean covers), every outlier dropped.
  ASSERT_GE(scene.on_path.size(), 18U);
  int path_kept = 0;
  int outliers_kept = 0;
  for (const auto& m : kept) {
    (m.virtual_px.y < 60 && m.virtual_px.x < 70 ? outliers_kept : path_kept)++;
  }
  EXPECT_EQ(outliers_kept, 0);
  EXPECT_EQ(path_kept, static_cast<int>(scene.on_path.size()));

  // Without the filter the larger cluster wins the robust fit; with it the truth does.
  TransformConfig config;
  config.max_corner_shift_fraction = 0.2;
  const TransformEstimate unfiltered = EstimatePerspectiveTransform(all, {320, 240}, config);
  const TransformEstimate filtered = EstimatePerspectiveTransform(kept, {320, 240}, config);
  ASSERT_TRUE(filtered.accepted) << ToString(filtered.rejection);
  EXPECT_NEAR(filtered.H_real_virtual(0, 2) / filtered.H_real_virtual(2, 2), 3.0, 0.05);
  EXPECT_NEAR(filtered.H_real_virtual(1, 2) / filtered.H_real_virtual(2, 2), -2.0, 0.05);
  EXPECT_GT(std::abs(unfiltered.H_real_virtual(0, 2) / unfiltered.H_real_virtual(2, 2) - 3.0), 5.0);
}

TEST(MountedCamera, ProjectsThePrincipalRayToThePrincipalPoint) {
  const MountedCamera c = RobotCamera();
  const auto p = c.Project({0, 0, 2});
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, 159.5, 1e-4);
  EXPECT_NEAR(p->y, 119.5, 1e-4);
  EXPECT_FALSE(c.Project({0, 0, -1}).has_value());
  MountedCamera bad = c;
  bad.fx = 0;
  EXPECT_THAT([&] { bad.Validate(); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("MountedCamera: fx must be finite and > 0, got 0")));
}

}  // namespace
}  // namespace svr::synthesis
