#include "svr/msgs/sensor_info.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "svr/msgs/conversion_error.h"
#include "svr/msgs/geometry.h"

namespace svr::msgs {

namespace {

constexpr const char* kPlumbBob = "plumb_bob";

void CheckIntrinsics(const geometry::CameraIntrinsics& in) {
  if (in.width <= 0 || in.height <= 0) {
    throw ConversionError("camera size " + std::to_string(in.width) + "x" + std::to_string(in.height) +
                          " must be positive");
  }
  if (!(in.fx > 0) || !(in.fy > 0) || !std::isfinite(in.fx) || !std::isfinite(in.fy) || !std::isfinite(in.cx) ||
      !std::isfinite(in.cy)) {
    throw ConversionError("camera intrinsics fx=" + std::to_string(in.fx) + " fy=" + std::to_string(in.fy) +
                          " cx=" + std::to_string(in.cx) + " cy=" + std::to_string(in.cy) +
                          ": focal lengths must be > 0 and all finite");
  }
  for (const double d : {in.k1, in.k2, in.p1, in.p2, in.k3}) {
    if (!std::isfinite(d)) {
      throw ConversionError("camera distortion coefficient " + std::to_string(d) + " must be finite");
    }
  }
}

}  // namespace

sensor_msgs::msg::CameraInfo ToCameraInfoMsg(const geometry::CameraIntrinsics& in, const std_msgs::msg::Header& header) {
  CheckIntrinsics(in);
  sensor_msgs::msg::CameraInfo info;
  info.header(header);
  info.width(static_cast<std::uint32_t>(in.width));
  info.height(static_cast<std::uint32_t>(in.height));
  info.distortion_model(kPlumbBob);
  info.d({in.k1, in.k2, in.p1, in.p2, in.k3});
  info.k({in.fx, 0.0, in.cx, 0.0, in.fy, in.cy, 0.0, 0.0, 1.0});
  info.r({1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0});
  info.p({in.fx, 0.0, in.cx, 0.0, 0.0, in.fy, in.cy, 0.0, 0.0, 0.0, 1.0, 0.0});
  return info;
}

geometry::CameraIntrinsics FromCameraInfo(const sensor_msgs::msg::CameraInfo& info) {
  geometry::CameraIntrinsics in;
  in.width = static_cast<int>(info.width());
  in.height = static_cast<int>(info.height());
  in.fx = info.k()[0];
  in.cx = info.k()[2];
  in.fy = info.k()[4];
  in.cy = info.k()[5];
  const std::vector<double>& d = info.d();
  if (info.distortion_model() == kPlumbBob && d.size() == 5) {
    in.k1 = d[0];
    in.k2 = d[1];
    in.p1 = d[2];
    in.p2 = d[3];
    in.k3 = d[4];
  } else if (std::any_of(d.begin(), d.end(), [](double c) { return c != 0; })) {
    throw ConversionError("camera distortion model '" + info.distortion_model() + "' with " + std::to_string(d.size()) +
                          " coefficients is not plumb_bob with 5: it cannot be represented");
  }
  CheckIntrinsics(in);
  return in;
}

nav_msgs::msg::Odometry ToOdometryMsg(const std_msgs::msg::Header& header, const std::string& child_frame,
                                      const Eigen::Isometry3d& X_parent_child, const Eigen::Vector3d& linear_child,
                                      const Eigen::Vector3d& angular_child) {
  nav_msgs::msg::Odometry odom;
  odom.header(header);
  odom.child_frame_id(child_frame);
  odom.pose().pose(ToPoseMsg(X_parent_child));
  odom.twist().twist().linear(ToVector3Msg(linear_child));
  odom.twist().twist().angular(ToVector3Msg(angular_child));
  return odom;
}

}  // namespace svr::msgs
