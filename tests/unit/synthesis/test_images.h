#pragma once

// Images for the synthesis tests: a view of the shipped MoCAM twin rendered with the robot's
// camera (realistic structure and texture), and a known homography applied to an image.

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

/// The robot camera as CameraIntrinsics (svr::sim::RobotCamera()).
CameraIntrinsics RobotCameraIntrinsics();

/// @p image warped by @p H (p_out ~ H p_in), bilinear, replicated border.
cv::Mat Warp(const cv::Mat& image, const cv::Matx33d& H);

/// Root-mean-square distance between H_estimated p and H_true p over a 9 x 9 grid of the
/// image's pixels, px.
double RmsReprojectionError(const cv::Matx33d& H_estimated, const cv::Matx33d& H_true,
                            cv::Size size);

}  // namespace svr::synthesis::test
