#include "svr/msgs/laser_scan.h"

#include <cmath>
#include <string>

#include "svr/msgs/conversion_error.h"

namespace svr::msgs {

namespace {

void RequireFinite(float value, const char* field) {
  if (!std::isfinite(value)) {
    throw ConversionError(std::string("LaserScan.") + field + " is not finite (" + std::to_string(value) + ")");
  }
}

}  // namespace

PlanarScanPoints FromLaserScan(const sensor_msgs::msg::LaserScan& scan) {
  RequireFinite(scan.angle_min(), "angle_min");
  RequireFinite(scan.angle_increment(), "angle_increment");
  RequireFinite(scan.time_increment(), "time_increment");
  RequireFinite(scan.range_min(), "range_min");
  RequireFinite(scan.range_max(), "range_max");
  if (scan.angle_increment() == 0.0F) throw ConversionError("LaserScan.angle_increment is 0");
  if (scan.range_max() < scan.range_min()) {
    throw ConversionError("LaserScan.range_max (" + std::to_string(scan.range_max()) + ") < range_min (" +
                          std::to_string(scan.range_min()) + ")");
  }
  const auto& ranges = scan.ranges();
  const auto& intensities = scan.intensities();
  if (!intensities.empty() && intensities.size() != ranges.size()) {
    throw ConversionError("LaserScan has " + std::to_string(ranges.size()) + " ranges but " +
                          std::to_string(intensities.size()) + " intensities");
  }
  PlanarScanPoints out;
  out.scan.has_intensity = !intensities.empty();
  out.scan.has_time = scan.time_increment() != 0.0F;
  out.scan.points.reserve(ranges.size());
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const float range = ranges[i];
    if (!std::isfinite(range) || range < scan.range_min() || range > scan.range_max()) {
      ++out.skipped_no_return;
      continue;
    }
    // Angles accumulate in double: float steps drift over a 1000-ray scan.
    const double angle = static_cast<double>(scan.angle_min()) + static_cast<double>(i) * scan.angle_increment();
    LidarPoint point;
    point.position = Eigen::Vector3f(static_cast<float>(range * std::cos(angle)),
                                     static_cast<float>(range * std::sin(angle)), 0.0F);
    point.intensity = intensities.empty() ? 0.0F : intensities[i];
    point.time_offset_s = static_cast<float>(static_cast<double>(i) * scan.time_increment());
    out.scan.points.push_back(point);
  }
  return out;
}

}  // namespace svr::msgs
