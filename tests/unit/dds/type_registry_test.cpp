#include "svr/dds/type_registry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fastrtps/types/DynamicData.h>
#include <fastrtps/types/DynamicDataFactory.h>
#include <fastrtps/types/DynamicPubSubType.h>
#include <fastrtps/types/DynamicType.h>
#include <fastrtps/types/TypeObjectFactory.h>

#include "sensor_msgs/msg/Imu.h"
#include "svr/dds/topic_names.h"

namespace svr::dds {
namespace {

namespace types = eprosima::fastrtps::types;

TEST(TypeRegistry, HoldsEveryTypeTheFoundationNames) {
  const auto& registry = TypeRegistry::Instance();
  for (const char* name :
       {"builtin_interfaces/msg/Time", "builtin_interfaces/msg/Duration", "std_msgs/msg/Header",
        "geometry_msgs/msg/Point", "geometry_msgs/msg/Vector3", "geometry_msgs/msg/Quaternion",
        "geometry_msgs/msg/Pose", "geometry_msgs/msg/PoseStamped", "geometry_msgs/msg/PoseWithCovariance",
        "geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistWithCovariance", "geometry_msgs/msg/Transform",
        "geometry_msgs/msg/TransformStamped", "geometry_msgs/msg/Accel", "sensor_msgs/msg/Imu",
        "sensor_msgs/msg/PointField", "sensor_msgs/msg/PointCloud2", "sensor_msgs/msg/Image",
        "sensor_msgs/msg/CompressedImage", "sensor_msgs/msg/CameraInfo", "sensor_msgs/msg/RegionOfInterest",
        "nav_msgs/msg/Odometry", "rosgraph_msgs/msg/Clock", "tf2_msgs/msg/TFMessage",
        "svr_msgs/msg/DriveCommand", "svr_msgs/msg/Heartbeat"}) {
    const RegisteredType* type = registry.FindByRosName(name);
    ASSERT_NE(type, nullptr) << name;
    EXPECT_EQ(type->dds_name, DdsTypeNameFromRos(name).value());
    EXPECT_EQ(registry.FindByDdsName(type->dds_name), type);
  }
  EXPECT_EQ(registry.FindByCppType(typeid(sensor_msgs::msg::Imu))->ros_name, "sensor_msgs/msg/Imu");
  EXPECT_EQ(registry.FindByRosName("sensor_msgs/msg/NoSuchType"), nullptr);
}

TEST(TypeRegistry, TypeSupportsCarryTheRos2DdsName) {
  const auto& registry = TypeRegistry::Instance();
  for (const RegisteredType& type : registry.types()) {
    EXPECT_EQ(registry.MakeTypeSupport(type)->getName(), type.dds_name);
  }
}

// fastddsgen 2.3 with -typeros2 registers type objects only under the IDL name; discovery
// looks them up under the DDS type name. The registry must add them there.
TEST(TypeRegistry, RegistersTypeObjectsUnderTheRos2DdsName) {
  const auto& registry = TypeRegistry::Instance();
  auto* factory = types::TypeObjectFactory::get_instance();
  for (const RegisteredType& type : registry.types()) {
    for (bool complete : {true, false}) {
      const types::TypeObject* under_idl_name = factory->get_type_object(type.idl_name, complete);
      const types::TypeObject* under_dds_name = factory->get_type_object(type.dds_name, complete);
      ASSERT_NE(under_idl_name, nullptr) << type.idl_name;
      ASSERT_NE(under_dds_name, nullptr) << type.dds_name;
      EXPECT_EQ(*factory->get_type_identifier(type.dds_name, complete),
                *factory->get_type_identifier(type.idl_name, complete));
    }
    EXPECT_NE(factory->get_type_information(type.dds_name), nullptr) << type.dds_name;
  }
}

// Every compiled-in type must be decodable generically (svr topic echo): the dynamic type
// built from its type object must deserialize what the generated code serializes.
TEST(TypeRegistry, DynamicTypesDecodeWhatGeneratedCodeEncodes) {
  const auto& registry = TypeRegistry::Instance();
  for (const RegisteredType& type : registry.types()) {
    SCOPED_TRACE(type.ros_name);
    auto generated = registry.MakeTypeSupport(type);
    void* sample = generated->createData();
    eprosima::fastrtps::rtps::SerializedPayload_t payload(generated->getSerializedSizeProvider(sample)());
    ASSERT_TRUE(generated->serialize(sample, &payload));

    types::DynamicType_ptr dynamic_type = registry.MakeDynamicType(type);
    ASSERT_TRUE(dynamic_type);
    EXPECT_EQ(dynamic_type->get_name(), type.dds_name);
    types::DynamicPubSubType dynamic(dynamic_type);
    auto* data = static_cast<types::DynamicData*>(dynamic.createData());
    EXPECT_TRUE(dynamic.deserialize(&payload, data));
    dynamic.deleteData(data);
    generated->deleteData(sample);
  }
}

}  // namespace
}  // namespace svr::dds
