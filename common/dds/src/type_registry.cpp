#include "svr/dds/type_registry.h"

#include <stdexcept>

#include <fastrtps/types/DynamicType.h>
#include <fastrtps/types/TypeObjectFactory.h>

#include "generated_type_table.h"

namespace svr::dds {

namespace types = eprosima::fastrtps::types;

namespace {

const svr::idl::CompiledType& Compiled(const RegisteredType& type) {
  for (const auto& compiled : svr::idl::CompiledTypes()) {
    if (type.dds_name == compiled.dds_name) return compiled;
  }
  throw std::logic_error("type '" + type.dds_name + "' is not compiled in");
}

}  // namespace

const TypeRegistry& TypeRegistry::Instance() {
  static const TypeRegistry kRegistry;
  return kRegistry;
}

TypeRegistry::TypeRegistry() {
  auto* factory = types::TypeObjectFactory::get_instance();
  for (const auto& compiled : svr::idl::CompiledTypes()) {
    compiled.register_type_objects();
    for (const bool complete : {true, false}) {
      const types::TypeIdentifier* identifier = factory->get_type_identifier(compiled.idl_name, complete);
      const types::TypeObject* object = factory->get_type_object(compiled.idl_name, complete);
      if (identifier == nullptr || object == nullptr) {
        throw std::logic_error(std::string("no type object registered for ") + compiled.idl_name);
      }
      factory->add_type_object(compiled.dds_name, identifier, object);
    }
    types_.push_back({compiled.ros_name, compiled.dds_name, compiled.idl_name});
    cpp_types_.emplace_back(*compiled.cpp_type);
  }
}

const RegisteredType* TypeRegistry::FindByDdsName(const std::string& dds_name) const {
  for (const auto& type : types_) {
    if (type.dds_name == dds_name) return &type;
  }
  return nullptr;
}

const RegisteredType* TypeRegistry::FindByRosName(const std::string& ros_name) const {
  for (const auto& type : types_) {
    if (type.ros_name == ros_name) return &type;
  }
  return nullptr;
}

const RegisteredType* TypeRegistry::FindByCppType(std::type_index cpp_type) const {
  for (std::size_t i = 0; i < cpp_types_.size(); ++i) {
    if (cpp_types_[i] == cpp_type) return &types_[i];
  }
  return nullptr;
}

std::unique_ptr<eprosima::fastdds::dds::TopicDataType> TypeRegistry::MakeTypeSupport(const RegisteredType& type) const {
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> support = Compiled(type).make_type_support();
  // Type information yes, type object no: a Fast DDS 2.9 participant that has not registered
  // our types (any plain application, the `fastdds discovery` server) builds a dynamic type
  // from an announced type object and dies of SIGSEGV in TypeObjectFactory on its sequence
  // members (tests/integration/discovery_server_test.cpp). rmw_fastrtps announces none either.
  support->auto_fill_type_object(false);
  support->auto_fill_type_information(true);
  return support;
}

types::DynamicType_ptr TypeRegistry::MakeDynamicType(const RegisteredType& type) const {
  auto* factory = types::TypeObjectFactory::get_instance();
  const types::TypeIdentifier* identifier = factory->get_type_identifier(type.dds_name, true);
  const types::TypeObject* object = factory->get_type_object(type.dds_name, true);
  types::DynamicType_ptr dynamic = factory->build_dynamic_type(type.dds_name, identifier, object);
  if (!dynamic) throw std::runtime_error("Fast DDS could not build a dynamic type for " + type.dds_name);
  return dynamic;
}

}  // namespace svr::dds
