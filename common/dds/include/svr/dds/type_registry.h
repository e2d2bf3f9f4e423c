#pragma once

#include <memory>
#include <string>
#include <typeindex>
#include <vector>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastrtps/types/DynamicTypePtr.h>

namespace svr::dds {

/// One IDL type compiled into this build (see idl/CMakeLists.txt).
struct RegisteredType {
  std::string ros_name;  ///< "sensor_msgs/msg/Imu"
  std::string dds_name;  ///< "sensor_msgs::msg::dds_::Imu_"
  std::string idl_name;  ///< "sensor_msgs::msg::Imu"
};

/// Every compiled-in type, by ROS 2 name, DDS name or C++ type. Constructing the registry
/// registers all type objects and works around fastddsgen 2.3's `-typeros2` defect: the
/// generated code registers type objects under the IDL name ("sensor_msgs::msg::Imu") while
/// discovery looks them up by the topic's type name ("sensor_msgs::msg::dds_::Imu_"), so the
/// registry also adds each object under the ROS 2 DDS name. Without that, no type
/// information is announced and type-object-based tools cannot decode our topics.
class TypeRegistry {
 public:
  /// The process-wide registry; thread-safe, built on first use.
  static const TypeRegistry& Instance();

  const std::vector<RegisteredType>& types() const { return types_; }

  /// nullptr if not compiled in.
  const RegisteredType* FindByDdsName(const std::string& dds_name) const;
  const RegisteredType* FindByRosName(const std::string& ros_name) const;
  const RegisteredType* FindByCppType(std::type_index cpp_type) const;

  /// A fresh fastddsgen type support (named with the ROS 2 DDS name) for @p type. Its
  /// endpoints announce XTypes type information but no type object (see the .cpp).
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> MakeTypeSupport(const RegisteredType& type) const;

  /// The dynamic type built from the compiled-in type object, named with the DDS name, for
  /// decoding samples generically (`svr topic echo`).
  /// @throws std::runtime_error if Fast DDS cannot build it.
  eprosima::fastrtps::types::DynamicType_ptr MakeDynamicType(const RegisteredType& type) const;

 private:
  TypeRegistry();
  std::vector<RegisteredType> types_;
  std::vector<std::type_index> cpp_types_;
};

}  // namespace svr::dds
