#pragma once

// Images for the synthesis tests: a view of the shipped MoCAM twin rendered with the robot's
// camera (realistic structure and texture), and a known homography applied to an image.

#include <cstdint>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "svr/synthesis/motion_filter.h"

namespace svr::synthesis::test {

/// The robot camera's view (RGB, 320 x 240) down the MoCAM avenue from its eastbound lane.
cv::Mat RenderMocamView();

/// The same view with its instance buffer (CV_16UC1) and the ids of the world's buildings.
struct RenderedView {
  cv::Mat rgb;
  cv::Mat instances;
};
RenderedView RenderMocamViewWithInstances();

/// A vehicle-sized box (0.32 x 0.22 x 0.25 m) on the ground of the MoCAM twin, rendered from
/// a base pose with the robot's camera: the virtual view (overscan_px margin, with depth) and
/// the real views from another base pose (without the box, and with it: the ground truth).
struct BoxViews {
  cv::Mat virtual_rgb;
  cv::Mat virtual_depth;
  cv::Mat virtual_instances;
  cv::Mat real_rgb;
  cv::Mat truth_mask;  ///< CV_8UC1, the box in the real view
  std::uint16_t box_instance = 0;
};
/// Bases at (x, y, yaw) in the MoCAM world; the box's bottom centre at (box_x, box_y).
BoxViews RenderBoxViews(const cv::Vec3d& virtual_base, const cv::Vec3d& real_base, double box_x, double box_y,
                        int overscan_px);

/// The robot camera as MountedCamera (svr::sim::RobotCamera()).
MountedCamera RobotCameraIntrinsics();

/// @p image warped by @p H (p_out ~ H p_in), bilinear, replicated border.
cv::Mat Warp(const cv::Mat& image, const cv::Matx33d& H);

/// Root-mean-square distance between H_estimated p and H_true p over a 9 x 9 grid of the
/// image's pixels, px.
double RmsReprojectionError(const cv::Matx33d& H_estimated, const cv::Matx33d& H_true,
                            cv::Size size);

}  // namespace svr::synthesis::test
