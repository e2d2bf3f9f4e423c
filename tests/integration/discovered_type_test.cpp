// `svr topic echo` on a type that is not compiled in: it decodes with the type object the
// writer announced. The writer is a plain Fast DDS participant with a runtime-built type in
// a separate process, so nothing about the type is known to svr beforehand.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/types/DynamicDataFactory.h>
#include <fastrtps/types/DynamicPubSubType.h>
#include <fastrtps/types/DynamicTypeBuilderFactory.h>
#include <fastrtps/types/DynamicTypeBuilderPtr.h>

#include "svr/dds/domain.h"
#include "test_domain.h"
#include "test_process.h"

namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;
namespace fdds = eprosima::fastdds::dds;
namespace types = eprosima::fastrtps::types;

constexpr const char* kTypeName = "test_msgs::msg::dds_::Custom_";

volatile std::sig_atomic_t g_stop_writer = 0;

/// Publishes test_msgs/Custom {int32 count; string label; double gain} at 10 Hz for up to
/// 60 s, until SIGTERM; it then deletes its participant, so no shared memory is left behind.
int RunForeignWriter() {
  std::signal(SIGTERM, [](int) { g_stop_writer = 1; });
  auto* builders = types::DynamicTypeBuilderFactory::get_instance();
  types::DynamicTypeBuilder_ptr builder = builders->create_struct_builder();
  builder->add_member(0, "count", builders->create_int32_type());
  builder->add_member(1, "label", builders->create_string_type());
  builder->add_member(2, "gain", builders->create_float64_type());
  builder->set_name(kTypeName);
  types::DynamicType_ptr type = builder->build();

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name("foreign_writer");
  fdds::DomainParticipant* participant = factory->create_participant(svr::dds::DomainIdFromEnvironment(), qos);
  if (participant == nullptr) return 10;
  fdds::TypeSupport support(new types::DynamicPubSubType(type));
  support->auto_fill_type_object(true);
  support->auto_fill_type_information(true);
  if (support.register_type(participant) != ReturnCode_t::RETCODE_OK) return 11;
  fdds::Topic* topic = participant->create_topic("rt/test/custom", kTypeName, fdds::TOPIC_QOS_DEFAULT);
  fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriter* writer = publisher->create_datawriter(topic, fdds::DATAWRITER_QOS_DEFAULT);
  if (writer == nullptr) return 12;
  types::DynamicData_ptr data(types::DynamicDataFactory::get_instance()->create_data(type));
  data->set_int32_value(7, 0);
  data->set_string_value("hello", 1);
  data->set_float64_value(2.5, 2);
  for (int i = 0; i < 600 && g_stop_writer == 0; ++i) {
    writer->write(data.get());
    std::this_thread::sleep_for(100ms);
  }
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return 0;
}

std::string RunCommand(const std::string& command) { return svr::testing::RunCommand(command).output; }

TEST(DiscoveredTypes, EchoDecodesATypeKnownOnlyFromTheWritersTypeObject) {
  svr::testing::UsePrivateDomain();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(RunForeignWriter());

  const std::string svr = std::string(SVR_BINARY_DIR) + "/tools/svr/svr";
  // A loaded machine may take a while to start the writer: list until it shows up (bounded).
  std::string list;
  for (int attempt = 0; attempt < 10 && list.find("/test/custom") == std::string::npos; ++attempt) {
    list = RunCommand(svr + " topic list --wait 2");
  }
  const std::string echo = RunCommand(svr + " topic echo /test/custom --count 1 --timeout 20");
  ::kill(child, SIGTERM);
  ::waitpid(child, nullptr, 0);

  EXPECT_THAT(list, HasSubstr("/test/custom"));
  EXPECT_THAT(list, HasSubstr("test_msgs/msg/Custom"));
  EXPECT_THAT(echo, HasSubstr("count: 7\nlabel: hello\ngain: 2.5\n---"));
}

}  // namespace
