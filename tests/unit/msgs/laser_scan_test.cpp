#include "svr/msgs/laser_scan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "svr/msgs/conversion_error.h"

namespace svr::msgs {
namespace {

sensor_msgs::msg::LaserScan QuarterScan() {
  sensor_msgs::msg::LaserScan scan;
  scan.angle_min(0.0F);
  scan.angle_increment(static_cast<float>(M_PI / 2));
  scan.angle_max(static_cast<float>(M_PI * 1.5));
  scan.time_increment(0.001F);
  scan.range_min(0.1F);
  scan.range_max(8.0F);
  scan.ranges({1.0F, 2.0F, std::numeric_limits<float>::infinity(), 0.05F});
  scan.intensities({10.0F, 20.0F, 30.0F, 40.0F});
  return scan;
}

TEST(FromLaserScan, PlacesRaysByAngleAndTimeAndSkipsRaysWithoutReturn) {
  const PlanarScanPoints points = FromLaserScan(QuarterScan());
  ASSERT_EQ(points.scan.points.size(), 2U);
  EXPECT_EQ(points.skipped_no_return, 2U);  // inf, and 0.05 m < range_min
  EXPECT_NEAR(points.scan.points[0].position.x(), 1.0F, 1e-6);
  EXPECT_NEAR(points.scan.points[0].position.y(), 0.0F, 1e-6);
  EXPECT_NEAR(points.scan.points[1].position.x(), 0.0F, 1e-6);
  EXPECT_NEAR(points.scan.points[1].position.y(), 2.0F, 1e-6);
  EXPECT_FLOAT_EQ(points.scan.points[1].intensity, 20.0F);
  EXPECT_FLOAT_EQ(points.scan.points[1].time_offset_s, 0.001F);
  EXPECT_TRUE(points.scan.has_intensity);
  EXPECT_TRUE(points.scan.has_time);
}

TEST(FromLaserScan, RejectsInconsistentScansWithTheFieldInTheMessage) {
  sensor_msgs::msg::LaserScan scan = QuarterScan();
  scan.intensities({1.0F});
  EXPECT_THROW(
      {
        try {
          FromLaserScan(scan);
        } catch (const ConversionError& error) {
          EXPECT_NE(std::string(error.what()).find("intensities"), std::string::npos) << error.what();
          throw;
        }
      },
      ConversionError);
  scan = QuarterScan();
  scan.angle_increment(0.0F);
  EXPECT_THROW(FromLaserScan(scan), ConversionError);
  scan = QuarterScan();
  scan.range_max(std::numeric_limits<float>::quiet_NaN());
  EXPECT_THROW(FromLaserScan(scan), ConversionError);
  scan = QuarterScan();
  scan.range_max(0.01F);
  EXPECT_THROW(FromLaserScan(scan), ConversionError);
}

}  // namespace
}  // namespace svr::msgs
