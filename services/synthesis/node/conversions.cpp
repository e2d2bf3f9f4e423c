#include "conversions.h"

#include <array>
#include <cstddef>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "svr/msgs/image.h"
#include "svr/msgs/sensor_info.h"

namespace svr::synthesis {
namespace {

constexpr double kMsPerS = 1e3;
constexpr std::size_t kHomographyEntries = 9;  // a 3x3 matrix, row-major

void CopyRowMajor(const cv::Matx33d& H, std::array<double, kHomographyEntries>& out) {
  for (std::size_t i = 0; i < kHomographyEntries; ++i) out[i] = H.val[i];
}

}  // namespace

cv::Mat VirtualPartFromImageMsg(const sensor_msgs::msg::Image& image, VirtualPart part) {
  switch (part) {
    case VirtualPart::kRgb: return msgs::RgbFromImage(image, NameOf(part));
    case VirtualPart::kInstances: return msgs::InstancesFromImage(image, NameOf(part));
    case VirtualPart::kDepth: return msgs::DepthFromImage(image, NameOf(part));
  }
  throw std::invalid_argument("VirtualPartFromImageMsg: unknown part " + std::to_string(static_cast<int>(part)));
}

double ForwardSpeedOf(const nav_msgs::msg::Odometry& odom) { return odom.twist().twist().linear().x(); }

std::vector<std::uint16_t> InstanceIdsOf(const svr_msgs::msg::ObstacleArray& obstacles) {
  std::vector<std::uint16_t> ids;
  ids.reserve(obstacles.obstacles().size());
  for (const auto& obstacle : obstacles.obstacles()) ids.push_back(obstacle.instance());
  return ids;
}

MountedCamera IntrinsicsFromCameraInfo(const sensor_msgs::msg::CameraInfo& info, const MountedCamera& base) {
  // K (and the size) from the CameraInfo; distortion and mount as configured.
  const geometry::CameraIntrinsics k = msgs::FromCameraInfo(info);
  MountedCamera camera = base;
  camera.width = k.width;
  camera.height = k.height;
  camera.fx = k.fx;
  camera.fy = k.fy;
  camera.cx = k.cx;
  camera.cy = k.cy;
  return camera;
}

std::uint8_t ToTransformSourceCode(TransformSource source) {
  namespace C = svr_msgs::msg::SynthesisReport_Constants;
  switch (source) {
    case TransformSource::kEstimated: return C::SOURCE_ESTIMATED;
    case TransformSource::kPreviousTransform: return C::SOURCE_PREVIOUS_TRANSFORM;
    case TransformSource::kIdentity: return C::SOURCE_IDENTITY;
    case TransformSource::kNotRequested: return C::SOURCE_NOT_REQUESTED;
  }
  return C::SOURCE_IDENTITY;
}

svr_msgs::msg::SynthesisReport ToSynthesisReportMsg(const SynthesisReport& report,
                                                    const std_msgs::msg::Header& real_header,
                                                    double virtual_stamp_offset_s, const SynthesisRunStats& counts) {
  svr_msgs::msg::SynthesisReport message;
  message.header(real_header);
  message.virtual_stamp_offset_ms(virtual_stamp_offset_s * kMsPerS);
  message.matcher(report.matcher);
  message.motion_filter_applied(report.motion_filter_applied);
  message.matches_before_filter(static_cast<std::uint32_t>(report.matches_before_filter));
  message.matches_on_objects(static_cast<std::uint32_t>(report.matches_on_objects));
  message.matches_after_filter(static_cast<std::uint32_t>(report.matches_after_filter));
  message.inliers(static_cast<std::uint32_t>(report.inliers));
  message.transform_model(ToString(report.transform_model));
  CopyRowMajor(report.H_real_virtual, message.H_real_virtual());
  message.overscan_px(static_cast<std::uint16_t>(report.overscan_px));
  message.depth_warp_applied(report.depth_warp_applied);
  for (const ObjectWarp& warp : report.object_warps) {
    svr_msgs::msg::ObjectWarp w;
    w.instance(warp.instance_id);
    CopyRowMajor(warp.H_real_virtual, w.H_real_virtual());
    message.object_warps().push_back(w);
  }
  message.transform_source(ToTransformSourceCode(report.transform_source));
  message.fallback_used(IsFallback(report.transform_source));
  message.rejection(ToString(report.rejection));
  if (report.roi) {
    message.roi_center_x(report.roi->center.x);
    message.roi_center_y(report.roi->center.y);
    message.roi_width(static_cast<float>(report.roi->width_px));
    message.roi_height(static_cast<float>(report.roi->height_px));
    message.roi_shear_rad(static_cast<float>(report.roi->shear_rad));
  }
  message.match_ms(static_cast<float>(report.times.match_ms));
  message.filter_ms(static_cast<float>(report.times.filter_ms));
  message.transform_ms(static_cast<float>(report.times.transform_ms));
  message.segment_ms(static_cast<float>(report.times.segment_ms));
  message.composite_ms(static_cast<float>(report.times.composite_ms));
  message.total_ms(static_cast<float>(report.times.total_ms));
  message.paired(counts.pairing.paired);
  message.unpaired_real(counts.pairing.unpaired_real);
  message.unpaired_virtual(counts.pairing.unpaired_virtual);
  message.out_of_order(counts.pairing.out_of_order);
  message.skipped_busy(counts.skipped_busy);
  message.rejected_input(counts.rejected_input);
  message.failed(counts.failed);
  return message;
}

}  // namespace svr::synthesis
