// Writes a small bag of standard ROS 2 messages with SVR's BagWriter, padded as they come off
// the wire, plus expected.json: what an independent reader must decode from it.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "geometry_msgs/msg/TransformStamped.h"
#include "sensor_msgs/msg/Image.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "svr/dds/type_registry.h"
#include "svr/msgs/pointcloud2.h"
#include "svr/msgs/time.h"
#include "svr/bag/bag_writer.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace {

template <class Msg>
std::vector<std::uint8_t> Serialize(Msg& message) {
  const auto& registry = svr::dds::TypeRegistry::Instance();
  auto type = registry.MakeTypeSupport(*registry.FindByCppType(typeid(Msg)));
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type->getSerializedSizeProvider(&message)());
  type->serialize(&message, &payload);
  std::vector<std::uint8_t> bytes(payload.data, payload.data + payload.length);
  bytes.resize((bytes.size() + 3) / 4 * 4, 0);  // as RTPS carries it
  return bytes;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <bag folder (new)> <expected.json>\n", argv[0]);
    return 2;
  }
  svr::bag::BagWriterConfig config;
  config.directory = argv[1];
  svr::bag::BagWriter writer(config);
  writer.AddTopic({"/svr/real/imu", "sensor_msgs/msg/Imu", "cdr", svr::bag::OfferedQosYaml(true, false)});
  writer.AddTopic({"/svr/real/lidar/points", "sensor_msgs/msg/PointCloud2", "cdr", svr::bag::OfferedQosYaml(false, false)});
  writer.AddTopic({"/svr/real/camera/image", "sensor_msgs/msg/Image", "cdr", svr::bag::OfferedQosYaml(false, false)});
  writer.AddTopic({"/tf", "tf2_msgs/msg/TFMessage", "cdr", svr::bag::OfferedQosYaml(false, false)});

  const std::int64_t t0 = 1'700'000'000'000'000'000LL;
  std::ostringstream imu_expect, cloud_expect, image_expect, tf_expect;
  for (int i = 0; i < 50; ++i) {
    sensor_msgs::msg::Imu imu;
    const std::int64_t t = t0 + i * 5'000'000LL;
    imu.header().stamp(svr::msgs::ToTimeMsg(t));
    imu.header().frame_id("imu_link");
    imu.angular_velocity().z(0.25 * i);
    imu.linear_acceleration().z(9.80665);
    writer.Write("/svr/real/imu", t, Serialize(imu));
    imu_expect << (i ? "," : "") << "{\"header.frame_id\":\"imu_link\",\"header.stamp.sec\":" << imu.header().stamp().sec()
               << ",\"header.stamp.nanosec\":" << imu.header().stamp().nanosec() << ",\"angular_velocity.z\":" << 0.25 * i
               << ",\"linear_acceleration.z\":9.80665,\"orientation_covariance\":9}";
  }
  for (int i = 0; i < 5; ++i) {
    std::vector<svr::msgs::LidarPoint> points(100);
    for (std::size_t k = 0; k < points.size(); ++k) points[k].position = Eigen::Vector3f(0.1F * k, 1.0F, -0.5F);
    std_msgs::msg::Header header;
    header.frame_id("lidar");
    header.stamp(svr::msgs::ToTimeMsg(t0 + i * 100'000'000LL));
    sensor_msgs::msg::PointCloud2 cloud = svr::msgs::ToPointCloud2(points, header);
    writer.Write("/svr/real/lidar/points", t0 + i * 100'000'000LL + 1, Serialize(cloud));
    cloud_expect << (i ? "," : "") << "{\"header.frame_id\":\"lidar\",\"width\":100,\"height\":1,\"point_step\":"
                 << cloud.point_step() << ",\"fields\":6,\"fields.5.name\":\"time\",\"data\":" << cloud.data().size()
                 << ",\"is_bigendian\":false,\"is_dense\":true}";

    sensor_msgs::msg::Image image;
    image.header().frame_id("camera");
    image.height(24);
    image.width(32);
    image.encoding("rgb8");
    image.step(96);
    image.data().assign(24 * 96, static_cast<std::uint8_t>(i));
    writer.Write("/svr/real/camera/image", t0 + i * 100'000'000LL + 2, Serialize(image));
    image_expect << (i ? "," : "") << "{\"encoding\":\"rgb8\",\"width\":32,\"height\":24,\"step\":96,\"data\":2304,\"data.0\":" << i
                 << ",\"is_bigendian\":0}";

    tf2_msgs::msg::TFMessage tf;
    for (const char* child : {"base_link", "lidar"}) {
      geometry_msgs::msg::TransformStamped transform;
      transform.header().frame_id("odom");
      transform.child_frame_id(child);
      transform.transform().translation().x(0.5 * i);
      transform.transform().rotation().w(1.0);
      tf.transforms().push_back(transform);
    }
    writer.Write("/tf", t0 + i * 100'000'000LL + 3, Serialize(tf));
    tf_expect << (i ? "," : "") << "{\"transforms\":2,\"transforms.1.child_frame_id\":\"lidar\",\"transforms.0.transform.translation.x\":"
              << 0.5 * i << ",\"transforms.0.transform.rotation.w\":1}";
  }
  writer.Close();

  std::ofstream(argv[2]) << "{\"topics\":[{\"name\":\"/svr/real/imu\",\"type\":\"sensor_msgs/msg/Imu\",\"count\":50,\"reliability\":1},"
                            "{\"name\":\"/svr/real/lidar/points\",\"type\":\"sensor_msgs/msg/PointCloud2\",\"count\":5,\"reliability\":2},"
                            "{\"name\":\"/svr/real/camera/image\",\"type\":\"sensor_msgs/msg/Image\",\"count\":5,\"reliability\":2},"
                            "{\"name\":\"/tf\",\"type\":\"tf2_msgs/msg/TFMessage\",\"count\":5,\"reliability\":2}],"
                         << "\"messages\":{\"/svr/real/imu\":[" << imu_expect.str() << "],\"/svr/real/lidar/points\":["
                         << cloud_expect.str() << "],\"/svr/real/camera/image\":[" << image_expect.str() << "],\"/tf\":["
                         << tf_expect.str() << "]}}\n";
  return 0;
}
