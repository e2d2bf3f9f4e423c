#include "test_images.h"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "svr/sim/camera.h"
#include "svr/sim/robot_sensors.h"
#include "svr/sim/scene.h"
#include "svr/world/world_loader.h"

namespace svr::synthesis::test {

RenderedView RenderMocamViewWithInstances() {
  const world::World twin = world::LoadWorld(std::string(SVR_SOURCE_DIR) + "/deploy/worlds/mocam_city.yaml");
  const sim::Scene scene(twin);
  sim::CameraConfig config = sim::RobotCamera();
  config.threads = 1;
  const sim::CameraModel camera(config);
  Eigen::Isometry3d X_world_base = Eigen::Isometry3d::Identity();
  X_world_base.translation() = Eigen::Vector3d(-5.0, -0.675, 0);
  const sim::CameraFrame frame = camera.Render(scene, X_world_base);
  return {frame.rgb, frame.instances};
}

cv::Mat RenderMocamView() { return RenderMocamViewWithInstances().rgb; }

BoxViews RenderBoxViews(const cv::Vec3d& virtual_base, const cv::Vec3d& real_base, double box_x, double box_y,
                        int overscan_px) {
  const world::World twin = world::LoadWorld(std::string(SVR_SOURCE_DIR) + "/deploy/worlds/mocam_city.yaml");
  sim::Scene scene(twin);
  BoxViews views;
  views.box_instance = 60000;  // above the world's ids
  const auto box = scene.AddAgent(Eigen::Vector3d(0.32, 0.22, 0.25), twin.MaterialNamed("agent_vehicle"),
                                  views.box_instance);
  Eigen::Isometry3d X_world_box = Eigen::Isometry3d::Identity();
  X_world_box.translation() = Eigen::Vector3d(box_x, box_y, 0);
  scene.SetAgentPose(box, X_world_box);
  const auto pose = [](const cv::Vec3d& base) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(base[0], base[1], 0);
    X.linear() = Eigen::AngleAxisd(base[2], Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return X;
  };
  sim::CameraConfig config = sim::RobotCamera();
  config.threads = 1;
  const sim::CameraModel real_camera(config);
  const sim::CameraModel virtual_camera(sim::WithOverscan(config, overscan_px));
  const sim::CameraFrame virtual_frame = virtual_camera.Render(scene, pose(virtual_base));
  views.virtual_rgb = virtual_frame.rgb;
  views.virtual_depth = virtual_frame.depth;
  views.virtual_instances = virtual_frame.instances;
  const sim::CameraFrame truth = real_camera.Render(scene, pose(real_base));
  views.truth_mask = truth.instances == views.box_instance;
  scene.SetAgentVisible(box, false);
  views.real_rgb = real_camera.Render(scene, pose(real_base)).rgb;
  return views;
}

MountedCamera RobotCameraIntrinsics() {
  const sim::CameraConfig c = sim::RobotCamera();
  MountedCamera out;
  static_cast<geometry::CameraIntrinsics&>(out) = c;
  out.X_base_camera = c.X_base_camera;
  return out;
}

cv::Mat Warp(const cv::Mat& image, const cv::Matx33d& H) {
  cv::Mat out;
  cv::warpPerspective(image, out, H, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

double RmsReprojectionError(const cv::Matx33d& H_estimated, const cv::Matx33d& H_true,
                            cv::Size size) {
  double sum = 0;
  int n = 0;
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) {
      const cv::Vec3d p((size.width - 1) * i / 8.0, (size.height - 1) * j / 8.0, 1);
      const cv::Vec3d a = H_estimated * p;
      const cv::Vec3d b = H_true * p;
      sum += std::pow(a[0] / a[2] - b[0] / b[2], 2) + std::pow(a[1] / a[2] - b[1] / b[2], 2);
      ++n;
    }
  }
  return std::sqrt(sum / n);
}

}  // namespace svr::synthesis::test
