#include "svr/dds/qos.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace svr::dds {
namespace {

using namespace std::chrono_literals;

TEST(TopicQos, ClassesMatchTheDesign) {
  const TopicQos sensor = TopicQos::Sensor();
  EXPECT_FALSE(sensor.reliable);
  EXPECT_FALSE(sensor.transient_local);
  EXPECT_EQ(sensor.depth, 5);

  const TopicQos state = TopicQos::State(200ms);
  EXPECT_TRUE(state.reliable);
  EXPECT_FALSE(state.transient_local);
  EXPECT_EQ(state.deadline, 200ms);

  const TopicQos statics = TopicQos::Static();
  EXPECT_TRUE(statics.reliable);
  EXPECT_TRUE(statics.transient_local);
  EXPECT_EQ(statics.depth, 1);
}

TEST(TopicQos, ModifiersKeepTheClassForProfileLookup) {
  const TopicQos qos = TopicQos::Sensor().WithReliable().WithDepth(3);
  EXPECT_TRUE(qos.reliable);
  EXPECT_EQ(qos.depth, 3);
  EXPECT_EQ(qos.ClassName(), "sensor");
  EXPECT_EQ(qos.Describe(), "reliable volatile keep_last(3)");
  EXPECT_EQ(TopicQos::State(200ms).Describe(), "reliable volatile keep_last(10) deadline 200ms");
}

TEST(TopicQos, RejectsNonPositiveDepthAndNegativeDeadline) {
  EXPECT_THROW(TopicQos::Sensor(0), std::invalid_argument);
  EXPECT_THROW(TopicQos::Sensor().WithDeadline(-1ms), std::invalid_argument);
}

}  // namespace
}  // namespace svr::dds
