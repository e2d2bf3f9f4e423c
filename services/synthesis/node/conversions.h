#pragma once

// Messages <-> the synthesis core's types, for the synthesis node. Pixels go through
// svr::msgs (image.h), intrinsics through svr::msgs::FromCameraInfo (sensor_info.h); what is
// here is the synthesis service's own choice of encodings and its report message.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "nav_msgs/msg/Odometry.h"
#include "sensor_msgs/msg/CameraInfo.h"
#include "sensor_msgs/msg/Image.h"
#include "std_msgs/msg/Header.h"
#include "svr/synthesis/fallback_tracker.h"
#include "svr/synthesis/motion_filter.h"
#include "svr/synthesis/run_stats.h"
#include "svr/synthesis/synthesizer.h"
#include "svr/synthesis/virtual_frame_joiner.h"
#include "svr_msgs/msg/ObstacleArray.h"
#include "svr_msgs/msg/SynthesisReport.h"

namespace svr::synthesis {

/// @p image as the virtual frame's @p part, named NameOf(part): msgs::RgbFromImage,
/// msgs::InstancesFromImage or msgs::DepthFromImage. @throws as those.
cv::Mat VirtualPartFromImageMsg(const sensor_msgs::msg::Image& image, VirtualPart part);

/// The forward speed of @p odom: twist.linear.x, m/s in the child (base) frame.
double ForwardSpeedOf(const nav_msgs::msg::Odometry& odom);

/// The instance ids of the obstacles, in the message's order.
std::vector<std::uint16_t> InstanceIdsOf(const svr_msgs::msg::ObstacleArray& obstacles);

/// @p base with the size, focal lengths and principal point of @p info's K (distortion and
/// mount stay @p base's). @throws svr::msgs::ConversionError as msgs::FromCameraInfo.
MountedCamera IntrinsicsFromCameraInfo(const sensor_msgs::msg::CameraInfo& info, const MountedCamera& base);

/// SynthesisReport_Constants::SOURCE_* of @p source.
std::uint8_t ToTransformSourceCode(TransformSource source);

/// The report message of one AR frame: @p report, the real frame's @p real_header,
/// t_virtual - t_real of the pair (@p virtual_stamp_offset_s) and the run's counters
/// @p counts (pairing, skipped_busy, rejected_input, failed).
svr_msgs::msg::SynthesisReport ToSynthesisReportMsg(const SynthesisReport& report,
                                                    const std_msgs::msg::Header& real_header,
                                                    double virtual_stamp_offset_s, const SynthesisRunStats& counts);

}  // namespace svr::synthesis
