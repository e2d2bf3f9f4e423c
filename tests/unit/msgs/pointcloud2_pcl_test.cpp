#include "svr/msgs/pointcloud2_pcl.h"

#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pcl/common/io.h>

#include "svr/msgs/conversion_error.h"
#include "svr/msgs/pointcloud2.h"

namespace svr::msgs {
namespace {

namespace field_type = sensor_msgs::msg::PointField_Constants;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std_msgs::msg::Header MakeHeader() {
  std_msgs::msg::Header header;
  header.frame_id("velodyne");
  header.stamp().sec(100);
  header.stamp().nanosec(2'500'900);  // 100.0025009 s
  return header;
}

sensor_msgs::msg::PointField MakeField(const char* name, std::uint32_t offset, std::uint8_t type) {
  sensor_msgs::msg::PointField field;
  field.name(name);
  field.offset(offset);
  field.datatype(type);
  field.count(1);
  return field;
}

PointXYZIRT MakePoint(float x, float y, float z, float intensity, std::uint16_t ring, float time) {
  PointXYZIRT point;
  point.x = x;
  point.y = y;
  point.z = z;
  point.intensity = intensity;
  point.ring = ring;
  point.time = time;
  return point;
}

TEST(PointXYZIRT, IsRegisteredWithPclFieldNames) {
  EXPECT_EQ(pcl::getFieldsList(pcl::PointCloud<PointXYZIRT>()), "x y z intensity ring time");
  EXPECT_EQ(alignof(PointXYZIRT), 16u);
}

TEST(ToPcl, ConvertsVelodyneCloudWithHeader) {
  const auto cloud = ToPointCloud2({{{1, 2, 3}, 4, 5, 0.25f}, {{-1, 0, 2}, 7, 31, 0.5f}}, MakeHeader());
  const pcl::PointCloud<PointXYZIRT> pcl_cloud = ToPcl(cloud);
  EXPECT_EQ(pcl_cloud.header.frame_id, "velodyne");
  EXPECT_EQ(pcl_cloud.header.stamp, 100'002'500u);  // microseconds, truncated from 100'002'500.9
  EXPECT_EQ(pcl_cloud.width, 2u);
  EXPECT_EQ(pcl_cloud.height, 1u);
  EXPECT_TRUE(pcl_cloud.is_dense);
  ASSERT_EQ(pcl_cloud.size(), 2u);
  EXPECT_EQ(pcl_cloud[1].getVector3fMap(), Eigen::Vector3f(-1, 0, 2));
  EXPECT_EQ(pcl_cloud[1].intensity, 7);
  EXPECT_EQ(pcl_cloud[1].ring, 31);
  EXPECT_EQ(pcl_cloud[1].time, 0.5f);
}

TEST(ToPcl, ReadsOusterTimeAndDropsNonFinitePoints) {
  // x y z FLOAT32, t UINT32 ns at 12; point_step 16; second point has NaN y.
  sensor_msgs::msg::PointCloud2 cloud;
  cloud.header(MakeHeader());
  cloud.fields() = {MakeField("x", 0, field_type::FLOAT32), MakeField("y", 4, field_type::FLOAT32),
                    MakeField("z", 8, field_type::FLOAT32), MakeField("t", 12, field_type::UINT32)};
  cloud.height(1);
  cloud.width(2);
  cloud.point_step(16);
  cloud.row_step(32);
  cloud.data().assign(32, 0);
  const float x = 3.0f;
  const std::uint32_t t = 25'000'000;  // 0.025 s
  std::memcpy(cloud.data().data() + 0, &x, sizeof(x));  // little-endian host
  std::memcpy(cloud.data().data() + 12, &t, sizeof(t));
  std::memcpy(cloud.data().data() + 16 + 4, &kNaN, sizeof(kNaN));
  const auto pcl_cloud = ToPcl(cloud);
  ASSERT_EQ(pcl_cloud.size(), 1u);
  EXPECT_EQ(pcl_cloud.width, 1u);
  EXPECT_EQ(pcl_cloud[0].x, 3.0f);
  EXPECT_EQ(pcl_cloud[0].ring, 0);
  EXPECT_FLOAT_EQ(pcl_cloud[0].time, 0.025f);
}

TEST(ToPcl, RejectsWhatFromPointCloud2Rejects) {
  auto cloud = ToPointCloud2({{{1, 2, 3}, 4, 5, 0.25f}}, MakeHeader());
  cloud.data().resize(21);
  EXPECT_THAT([&] { ToPcl(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: data size 21 < row_step 22 * height 1")));
  EXPECT_THAT([&] { ToPclXYZI(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: data size 21 < row_step 22 * height 1")));
}

TEST(ToPcl, RejectsInvalidHeaderStamp) {
  auto cloud = ToPointCloud2({}, MakeHeader());
  cloud.header().stamp().sec(-3);
  EXPECT_THAT([&] { ToPcl(cloud); }, ThrowsMessage<ConversionError>(HasSubstr("Time: sec -3 is negative")));
}

TEST(ToPclXYZI, KeepsPositionAndIntensity) {
  const auto cloud = ToPointCloud2({{{1, 2, 3}, 4, 5, 0.25f}}, MakeHeader());
  const pcl::PointCloud<pcl::PointXYZI> pcl_cloud = ToPclXYZI(cloud);
  ASSERT_EQ(pcl_cloud.size(), 1u);
  EXPECT_EQ(pcl_cloud[0].getVector3fMap(), Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(pcl_cloud[0].intensity, 4);
  EXPECT_EQ(pcl_cloud.header.frame_id, "velodyne");
}

TEST(FromPcl, WritesVelodyneLayoutThatRoundTrips) {
  pcl::PointCloud<PointXYZIRT> pcl_cloud;
  pcl_cloud.push_back(MakePoint(1, 2, 3, 4, 5, 0.0625f));
  pcl_cloud.push_back(MakePoint(-8, 0.5f, 9, 100, 15, 0.1f));
  const auto cloud = FromPcl(pcl_cloud, MakeHeader());
  EXPECT_EQ(cloud.point_step(), 22u);
  EXPECT_EQ(cloud.width(), 2u);
  EXPECT_EQ(cloud.header().frame_id(), "velodyne");
  const auto back = ToPcl(cloud);
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].getVector3fMap(), pcl_cloud[i].getVector3fMap());
    EXPECT_EQ(back[i].intensity, pcl_cloud[i].intensity);
    EXPECT_EQ(back[i].ring, pcl_cloud[i].ring);
    EXPECT_EQ(back[i].time, pcl_cloud[i].time);
  }
}

TEST(FromPcl, WritesZeroRingAndTimeForPointXYZI) {
  pcl::PointCloud<pcl::PointXYZI> pcl_cloud;
  pcl::PointXYZI point;
  point.x = 1;
  point.y = -2;
  point.z = 3;
  point.intensity = 12;
  pcl_cloud.push_back(point);
  const LidarScan scan = FromPointCloud2(FromPcl(pcl_cloud, MakeHeader()));
  ASSERT_EQ(scan.points.size(), 1u);
  EXPECT_EQ(scan.points[0].position, Eigen::Vector3f(1, -2, 3));
  EXPECT_EQ(scan.points[0].intensity, 12);
  EXPECT_EQ(scan.points[0].ring, 0);
  EXPECT_EQ(scan.points[0].time_offset_s, 0);
}

}  // namespace
}  // namespace svr::msgs
