#include "svr/msgs/pointcloud2.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/msgs/conversion_error.h"

namespace svr::msgs {
namespace {

namespace field_type = sensor_msgs::msg::PointField_Constants;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr bool kHostIsBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct FieldSpec {
  std::string name;
  std::uint32_t offset;
  std::uint8_t datatype;
  std::uint32_t count = 1;
};

// A cloud with consistent sizes (row_step = width * point_step) and zeroed data.
sensor_msgs::msg::PointCloud2 MakeCloud(const std::vector<FieldSpec>& fields, std::uint32_t point_step,
                                        std::uint32_t width, std::uint32_t height = 1,
                                        bool is_bigendian = false) {
  sensor_msgs::msg::PointCloud2 cloud;
  cloud.header().frame_id("lidar");
  cloud.header().stamp().sec(1'700'000'000);
  cloud.header().stamp().nanosec(500'000'000);
  for (const FieldSpec& spec : fields) {
    sensor_msgs::msg::PointField field;
    field.name(spec.name);
    field.offset(spec.offset);
    field.datatype(spec.datatype);
    field.count(spec.count);
    cloud.fields().push_back(field);
  }
  cloud.point_step(point_step);
  cloud.width(width);
  cloud.height(height);
  cloud.row_step(width * point_step);
  cloud.is_bigendian(is_bigendian);
  cloud.data().assign(static_cast<std::size_t>(cloud.row_step()) * height, 0);
  return cloud;
}

// Writes `value` at byte `offset` of point `index` (row-major), in the cloud's byte order.
template <typename T>
void Put(sensor_msgs::msg::PointCloud2& cloud, std::size_t index, std::uint32_t offset, T value) {
  const std::size_t row = index / cloud.width();
  const std::size_t column = index % cloud.width();
  std::uint8_t* bytes = cloud.data().data() + row * cloud.row_step() + column * cloud.point_step() + offset;
  std::memcpy(bytes, &value, sizeof(T));
  if (cloud.is_bigendian() != kHostIsBigEndian) std::reverse(bytes, bytes + sizeof(T));
}

std::vector<FieldSpec> XyzFloat32() {
  return {{"x", 0, field_type::FLOAT32}, {"y", 4, field_type::FLOAT32}, {"z", 8, field_type::FLOAT32}};
}

std_msgs::msg::Header MakeHeader() {
  std_msgs::msg::Header header;
  header.frame_id("velodyne");
  header.stamp().sec(100);
  header.stamp().nanosec(25);
  return header;
}

TEST(ToPointCloud2, WritesVelodyneLayout) {
  const auto cloud = ToPointCloud2({{{1, 2, 3}, 4, 5, 0.25f}, {{6, 7, 8}, 9, 10, 0.5f}}, MakeHeader());
  EXPECT_EQ(cloud.header().frame_id(), "velodyne");
  EXPECT_EQ(cloud.header().stamp().sec(), 100);
  EXPECT_EQ(cloud.header().stamp().nanosec(), 25u);
  EXPECT_EQ(cloud.height(), 1u);
  EXPECT_EQ(cloud.width(), 2u);
  EXPECT_EQ(cloud.point_step(), 22u);
  EXPECT_EQ(cloud.row_step(), 44u);
  EXPECT_FALSE(cloud.is_bigendian());
  EXPECT_TRUE(cloud.is_dense());
  ASSERT_EQ(cloud.fields().size(), 6u);
  const std::vector<std::string> names = {"x", "y", "z", "intensity", "ring", "time"};
  const std::vector<std::uint32_t> offsets = {0, 4, 8, 12, 16, 18};
  const std::vector<std::uint8_t> types = {field_type::FLOAT32, field_type::FLOAT32, field_type::FLOAT32,
                                           field_type::FLOAT32, field_type::UINT16, field_type::FLOAT32};
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(cloud.fields()[i].name(), names[i]);
    EXPECT_EQ(cloud.fields()[i].offset(), offsets[i]) << names[i];
    EXPECT_EQ(cloud.fields()[i].datatype(), types[i]) << names[i];
    EXPECT_EQ(cloud.fields()[i].count(), 1u) << names[i];
  }
  ASSERT_EQ(cloud.data().size(), 44u);
  // Little-endian: 1.0f = 0x3F800000, ring 5 = 0x0005, 0.25f = 0x3E800000.
  const std::vector<std::uint8_t> first(cloud.data().begin(), cloud.data().begin() + 22);
  EXPECT_THAT(std::vector<std::uint8_t>(first.begin(), first.begin() + 4), ElementsAre(0, 0, 0x80, 0x3F));
  EXPECT_THAT(std::vector<std::uint8_t>(first.begin() + 16, first.end()),
              ElementsAre(5, 0, 0, 0, 0x80, 0x3E));
}

TEST(ToPointCloud2, MarksCloudWithNonFinitePointNotDense) {
  EXPECT_FALSE(ToPointCloud2({{{kNaN, 0, 0}, 0, 0, 0}}, MakeHeader()).is_dense());
  EXPECT_FALSE(ToPointCloud2({{{0, 0, 0}, 0, 0, kNaN}}, MakeHeader()).is_dense());
}

TEST(FromPointCloud2, RoundTripsToPointCloud2) {
  const std::vector<LidarPoint> points = {{{1.5f, -2, 3}, 40, 15, 0.0999f}, {{-0.5f, 8, 1e3f}, 0, 0, 0}};
  const LidarScan scan = FromPointCloud2(ToPointCloud2(points, MakeHeader()));
  EXPECT_TRUE(scan.has_intensity);
  EXPECT_TRUE(scan.has_ring);
  EXPECT_TRUE(scan.has_time);
  EXPECT_EQ(scan.skipped_non_finite, 0u);
  ASSERT_EQ(scan.points.size(), 2u);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(scan.points[i].position, points[i].position);
    EXPECT_EQ(scan.points[i].intensity, points[i].intensity);
    EXPECT_EQ(scan.points[i].ring, points[i].ring);
    EXPECT_EQ(scan.points[i].time_offset_s, points[i].time_offset_s);
  }
}

TEST(FromPointCloud2, RoundTripsEmptyCloud) {
  const auto cloud = ToPointCloud2({}, MakeHeader());
  EXPECT_EQ(cloud.width(), 0u);
  EXPECT_TRUE(FromPointCloud2(cloud).points.empty());
}

TEST(FromPointCloud2, ReadsFloat64XyzWithoutOptionalFields) {
  auto cloud = MakeCloud({{"x", 0, field_type::FLOAT64}, {"y", 8, field_type::FLOAT64},
                          {"z", 16, field_type::FLOAT64}}, 24, 1);
  Put(cloud, 0, 0, 1.5);
  Put(cloud, 0, 8, -2.25);
  Put(cloud, 0, 16, 1000.0);
  const LidarScan scan = FromPointCloud2(cloud);
  EXPECT_FALSE(scan.has_intensity);
  EXPECT_FALSE(scan.has_ring);
  EXPECT_FALSE(scan.has_time);
  ASSERT_EQ(scan.points.size(), 1u);
  EXPECT_EQ(scan.points[0].position, Eigen::Vector3f(1.5f, -2.25f, 1000.0f));
  EXPECT_EQ(scan.points[0].intensity, 0);
  EXPECT_EQ(scan.points[0].ring, 0);
  EXPECT_EQ(scan.points[0].time_offset_s, 0);
}

TEST(FromPointCloud2, ReadsOusterLayoutWithNanosecondT) {
  // ouster-ros PointXYZIRT-like: x y z at 0 4 8, intensity 16, t (uint32 ns) 20,
  // reflectivity 24, ring 26, ambient 28, range 32; point_step 48.
  auto cloud = MakeCloud({{"x", 0, field_type::FLOAT32}, {"y", 4, field_type::FLOAT32},
                          {"z", 8, field_type::FLOAT32}, {"intensity", 16, field_type::FLOAT32},
                          {"t", 20, field_type::UINT32}, {"reflectivity", 24, field_type::UINT16},
                          {"ring", 26, field_type::UINT16}, {"ambient", 28, field_type::UINT16},
                          {"range", 32, field_type::UINT32}}, 48, 2);
  Put(cloud, 0, 0, 1.0f);
  Put(cloud, 0, 16, 300.0f);
  Put(cloud, 0, 20, std::uint32_t{50'000'000});  // 0.05 s
  Put(cloud, 0, 26, std::uint16_t{63});
  Put(cloud, 1, 4, 2.0f);
  Put(cloud, 1, 20, std::uint32_t{99'999'000});  // 0.099999 s
  Put(cloud, 1, 26, std::uint16_t{127});
  const LidarScan scan = FromPointCloud2(cloud);
  EXPECT_TRUE(scan.has_intensity && scan.has_ring && scan.has_time);
  ASSERT_EQ(scan.points.size(), 2u);
  EXPECT_EQ(scan.points[0].position, Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(scan.points[0].intensity, 300.0f);
  EXPECT_EQ(scan.points[0].ring, 63);
  EXPECT_FLOAT_EQ(scan.points[0].time_offset_s, 0.05f);
  EXPECT_EQ(scan.points[1].position, Eigen::Vector3f(0, 2, 0));
  EXPECT_EQ(scan.points[1].ring, 127);
  EXPECT_FLOAT_EQ(scan.points[1].time_offset_s, 0.099999f);
}

TEST(FromPointCloud2, SwapsHandBuiltBigEndianCloud) {
  // x y z FLOAT32 at 0 4 8, intensity UINT16 at 12, ring UINT8 at 14, time FLOAT64 at 15.
  auto cloud = MakeCloud({{"x", 0, field_type::FLOAT32}, {"y", 4, field_type::FLOAT32},
                          {"z", 8, field_type::FLOAT32}, {"intensity", 12, field_type::UINT16},
                          {"ring", 14, field_type::UINT8}, {"time", 15, field_type::FLOAT64}},
                         23, 1, 1, /*is_bigendian=*/true);
  // Big-endian bytes, written by hand: 1.0f = 3F800000, -2.0f = C0000000, 0.5f = 3F000000,
  // intensity 0x0102 = 258, ring 7, time 0.125 = 3FC0000000000000.
  cloud.data() = {0x3F, 0x80, 0x00, 0x00, 0xC0, 0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x00,
                  0x01, 0x02, 0x07, 0x3F, 0xC0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00};
  const LidarScan scan = FromPointCloud2(cloud);
  ASSERT_EQ(scan.points.size(), 1u);
  EXPECT_EQ(scan.points[0].position, Eigen::Vector3f(1, -2, 0.5f));
  EXPECT_EQ(scan.points[0].intensity, 258);
  EXPECT_EQ(scan.points[0].ring, 7);
  EXPECT_EQ(scan.points[0].time_offset_s, 0.125f);
  EXPECT_EQ(PositionsFromPointCloud2(cloud), std::vector<Eigen::Vector3f>{Eigen::Vector3f(1, -2, 0.5f)});
}

TEST(FromPointCloud2, ConvertsAbsoluteTimestampToOffsetFromStamp) {
  // Stamp 1'700'000'000.5 s (MakeCloud); timestamps 0.05 s before and 0.099 s after.
  auto cloud = MakeCloud({{"x", 0, field_type::FLOAT32}, {"y", 4, field_type::FLOAT32},
                          {"z", 8, field_type::FLOAT32}, {"timestamp", 12, field_type::FLOAT64}}, 20, 2);
  Put(cloud, 0, 12, 1'700'000'000.45);
  Put(cloud, 1, 12, 1'700'000'000.599);
  const LidarScan scan = FromPointCloud2(cloud);
  ASSERT_TRUE(scan.has_time);
  ASSERT_EQ(scan.points.size(), 2u);
  // A double near 1.7e9 resolves 2.4e-7 s.
  EXPECT_NEAR(scan.points[0].time_offset_s, -0.05, 1e-6);
  EXPECT_NEAR(scan.points[1].time_offset_s, 0.099, 1e-6);
}

TEST(FromPointCloud2, PrefersRelativeTimeOverOtherTimeFields) {
  auto cloud = MakeCloud({{"x", 0, field_type::FLOAT32}, {"y", 4, field_type::FLOAT32},
                          {"z", 8, field_type::FLOAT32}, {"t", 12, field_type::UINT32},
                          {"time", 16, field_type::FLOAT32}}, 20, 1);
  Put(cloud, 0, 12, std::uint32_t{70'000'000});
  Put(cloud, 0, 16, 0.03f);
  EXPECT_EQ(FromPointCloud2(cloud).points.at(0).time_offset_s, 0.03f);
}

TEST(FromPointCloud2, SkipsAndCountsNonFinitePoints) {
  auto cloud = MakeCloud({{"x", 0, field_type::FLOAT32}, {"y", 4, field_type::FLOAT32},
                          {"z", 8, field_type::FLOAT32}, {"intensity", 12, field_type::FLOAT32}}, 16, 4);
  Put(cloud, 0, 0, kNaN);                                        // NaN x
  Put(cloud, 1, 8, std::numeric_limits<float>::infinity());      // infinite z
  Put(cloud, 2, 12, kNaN);                                       // NaN intensity
  Put(cloud, 3, 0, 5.0f);                                        // the valid one
  const LidarScan scan = FromPointCloud2(cloud);
  EXPECT_EQ(scan.skipped_non_finite, 3u);
  ASSERT_EQ(scan.points.size(), 1u);
  EXPECT_EQ(scan.points[0].position, Eigen::Vector3f(5, 0, 0));
}

TEST(FromPointCloud2, FlattensOrganizedCloudWithRowPadding) {
  // 2 rows x 2 columns of 12-byte points; rows padded from 24 to 28 bytes.
  auto cloud = MakeCloud(XyzFloat32(), 12, 2, 2);
  cloud.row_step(28);
  cloud.data().assign(56, 0xFF);  // padding bytes stay 0xFF (a NaN pattern if misread)
  for (std::size_t i = 0; i < 4; ++i) {
    Put(cloud, i, 0, static_cast<float>(i));
    Put(cloud, i, 4, 0.0f);
    Put(cloud, i, 8, 0.0f);
  }
  const auto positions = PositionsFromPointCloud2(cloud);
  ASSERT_EQ(positions.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(positions[i].x(), static_cast<float>(i));
}

TEST(FromPointCloud2, IgnoresBytesBeyondRowStepTimesHeight) {
  auto cloud = MakeCloud(XyzFloat32(), 12, 1);
  cloud.data().resize(20, 0xAB);
  EXPECT_EQ(FromPointCloud2(cloud).points.size(), 1u);
}

TEST(FromPointCloud2, RejectsRowStepShorterThanARow) {
  auto cloud = MakeCloud(XyzFloat32(), 22, 10);
  cloud.row_step(100);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: row_step 100 < width 10 * point_step 22")));
}

TEST(FromPointCloud2, RejectsTruncatedData) {
  auto cloud = MakeCloud(XyzFloat32(), 12, 2, 3);  // needs 24 * 3 = 72 bytes
  cloud.data().resize(71);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: data size 71 < row_step 24 * height 3")));
  EXPECT_THAT([&] { PositionsFromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("data size 71 < row_step 24 * height 3")));
}

TEST(FromPointCloud2, RejectsZeroPointStepWithPoints) {
  auto cloud = MakeCloud(XyzFloat32(), 0, 5);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: point_step 0 with width 5")));
}

TEST(FromPointCloud2, RejectsFieldEndingBeyondPointStep) {
  auto cloud = MakeCloud(XyzFloat32(), 10, 1);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr(
                  "PointCloud2: field 'z' ends at byte 12 (offset 8 + 4 * count 1) beyond point_step 10")));
}

TEST(FromPointCloud2, RejectsArrayFieldEndingBeyondPointStep) {
  auto fields = XyzFloat32();
  fields.push_back({"normals", 12, field_type::FLOAT32, 3});  // ends at 24
  auto cloud = MakeCloud(fields, 20, 1);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("field 'normals' ends at byte 24 (offset 12 + 4 * count 3)")));
}

TEST(FromPointCloud2, RejectsCountOtherThanOneForReadFields) {
  auto fields = XyzFloat32();
  fields.push_back({"intensity", 12, field_type::FLOAT32, 2});
  auto cloud = MakeCloud(fields, 20, 1);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: field 'intensity' count 2 != 1")));
  auto zero_count = MakeCloud({{"x", 0, field_type::FLOAT32, 0}, {"y", 4, field_type::FLOAT32},
                               {"z", 8, field_type::FLOAT32}}, 12, 1);
  EXPECT_THAT([&] { PositionsFromPointCloud2(zero_count); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: field 'x' count 0 != 1")));
}

TEST(FromPointCloud2, RejectsUnknownDatatype) {
  auto fields = XyzFloat32();
  fields.push_back({"label", 12, 9});
  auto cloud = MakeCloud(fields, 16, 1);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: field 'label' has unknown datatype 9")));
  auto unset = MakeCloud({{"x", 0, 0}, {"y", 4, field_type::FLOAT32}, {"z", 8, field_type::FLOAT32}}, 12, 1);
  EXPECT_THAT([&] { FromPointCloud2(unset); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: field 'x' has unknown datatype 0")));
}

TEST(FromPointCloud2, RejectsUnsupportedDatatypeOfReadFields) {
  auto int_x = MakeCloud({{"x", 0, field_type::INT32}, {"y", 4, field_type::FLOAT32},
                          {"z", 8, field_type::FLOAT32}}, 12, 1);
  EXPECT_THAT([&] { FromPointCloud2(int_x); },
              ThrowsMessage<ConversionError>(HasSubstr(
                  "PointCloud2: field 'x' datatype 5 (INT32) is not FLOAT32 or FLOAT64")));

  auto fields = XyzFloat32();
  fields.push_back({"ring", 12, field_type::FLOAT32});
  auto float_ring = MakeCloud(fields, 16, 1);
  EXPECT_THAT([&] { FromPointCloud2(float_ring); },
              ThrowsMessage<ConversionError>(HasSubstr(
                  "PointCloud2: field 'ring' datatype 7 (FLOAT32) is not UINT8 or UINT16")));

  fields.back() = {"t", 12, field_type::FLOAT32};
  auto float_t = MakeCloud(fields, 16, 1);
  EXPECT_THAT([&] { FromPointCloud2(float_t); },
              ThrowsMessage<ConversionError>(HasSubstr("field 't' datatype 7 (FLOAT32) is not UINT32")));

  fields.back() = {"intensity", 12, field_type::INT32};
  auto int_intensity = MakeCloud(fields, 16, 1);
  EXPECT_THAT([&] { FromPointCloud2(int_intensity); },
              ThrowsMessage<ConversionError>(HasSubstr(
                  "field 'intensity' datatype 5 (INT32) is not FLOAT32 or FLOAT64 or UINT8 or UINT16")));
}

TEST(FromPointCloud2, RejectsMissingCoordinate) {
  auto cloud = MakeCloud({{"x", 0, field_type::FLOAT32}, {"z", 8, field_type::FLOAT32}}, 12, 1);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: missing field 'y' (fields: x, z)")));
  EXPECT_THAT([&] { PositionsFromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("missing field 'y'")));
}

TEST(FromPointCloud2, RejectsDuplicateFieldNames) {
  auto fields = XyzFloat32();
  fields.push_back({"x", 12, field_type::FLOAT32});
  auto cloud = MakeCloud(fields, 16, 1);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr("PointCloud2: duplicate field name 'x'")));
}

TEST(FromPointCloud2, RejectsAbsoluteTimestampWithInvalidStamp) {
  auto fields = XyzFloat32();
  fields.push_back({"timestamp", 12, field_type::FLOAT64});
  auto cloud = MakeCloud(fields, 20, 1);
  cloud.header().stamp().nanosec(1'000'000'000);
  EXPECT_THAT([&] { FromPointCloud2(cloud); },
              ThrowsMessage<ConversionError>(HasSubstr(
                  "PointCloud2: header.stamp for field 'timestamp': Time: nanosec 1000000000")));
}

TEST(PositionsFromPointCloud2, ReadsOnlyXyzAndSkipsNaN) {
  // A ring of an unsupported datatype does not matter when only positions are read.
  auto fields = XyzFloat32();
  fields.push_back({"ring", 12, field_type::FLOAT32});
  auto cloud = MakeCloud(fields, 16, 3);
  Put(cloud, 0, 0, 1.0f);
  Put(cloud, 1, 4, kNaN);
  Put(cloud, 2, 8, -3.0f);
  EXPECT_THAT(PositionsFromPointCloud2(cloud),
              ElementsAre(Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, 0, -3)));
}

TEST(PositionsToPointCloud2, WritesXyzFloat32AndRoundTrips) {
  const std::vector<Eigen::Vector3f> positions = {{1, 2, 3}, {-4.5f, 0, 1e-3f}};
  const auto cloud = PositionsToPointCloud2(positions, MakeHeader());
  EXPECT_EQ(cloud.point_step(), 12u);
  EXPECT_EQ(cloud.row_step(), 24u);
  EXPECT_EQ(cloud.width(), 2u);
  EXPECT_EQ(cloud.height(), 1u);
  EXPECT_TRUE(cloud.is_dense());
  ASSERT_EQ(cloud.fields().size(), 3u);
  EXPECT_EQ(cloud.fields()[2].name(), "z");
  EXPECT_EQ(cloud.fields()[2].offset(), 8u);
  EXPECT_EQ(cloud.fields()[2].datatype(), field_type::FLOAT32);
  EXPECT_EQ(PositionsFromPointCloud2(cloud), positions);
  const LidarScan scan = FromPointCloud2(cloud);
  EXPECT_FALSE(scan.has_intensity || scan.has_ring || scan.has_time);
  EXPECT_EQ(scan.points.size(), 2u);
}

TEST(PositionsToPointCloud2, MarksCloudWithNaNNotDense) {
  EXPECT_FALSE(PositionsToPointCloud2({{kNaN, 0, 0}}, MakeHeader()).is_dense());
}

}  // namespace
}  // namespace svr::msgs
