// Fast DDS XML profiles replace QoS classes without a rebuild. Fast DDS reads the profiles
// file once per process, so this test has its own executable.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "sensor_msgs/msg/Imu.h"
#include "svr/dds/node.h"
#include "test_domain.h"

namespace svr::dds {
namespace {

using namespace std::chrono_literals;

TEST(XmlProfiles, ClassProfileReplacesTheCodeDefaultAndParticipantProfileLoads) {
  svr::testing::UsePrivateDomain();
  const std::string path = ::testing::TempDir() + "/svr_profiles_test.xml";
  std::ifstream shipped(std::string(SVR_SOURCE_DIR) + "/deploy/fastdds/single_host.xml");
  ASSERT_TRUE(shipped);
  std::string xml((std::istreambuf_iterator<char>(shipped)), std::istreambuf_iterator<char>());
  // Make the sensor class reliable, which the code default is not.
  const std::string writer_profile = R"(<data_writer profile_name="svr_sensor_writer">
      <qos><reliability><kind>RELIABLE</kind></reliability></qos>
    </data_writer>
  </profiles>)";
  xml.replace(xml.find("</profiles>"), std::string("</profiles>").size(), writer_profile);
  std::ofstream(path) << xml;
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", path.c_str(), 1);

  NodeOptions options;
  options.heartbeat_period = 0ms;
  options.name = "profiled";
  Node profiled(options);
  options.name = "observer";
  Node observer(options);
  auto publisher = profiled.CreatePublisher<sensor_msgs::msg::Imu>("/test/profiled", TopicQos::Sensor());
  bool reliable = false;
  ASSERT_TRUE(svr::testing::WaitUntil([&] {
    for (const auto& endpoint : observer.Graph().endpoints) {
      if (endpoint.is_writer && endpoint.dds_topic == "rt/test/profiled") {
        reliable = endpoint.reliable;
        return true;
      }
    }
    return false;
  }));
  EXPECT_TRUE(reliable) << "the svr_sensor_writer profile was not applied";
}

}  // namespace
}  // namespace svr::dds
