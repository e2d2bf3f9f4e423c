#include "svr/msgs/time.h"

#include <cstdint>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/msgs/conversion_error.h"

namespace svr::msgs {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

builtin_interfaces::msg::Time MakeTime(std::int32_t sec, std::uint32_t nanosec) {
  builtin_interfaces::msg::Time time;
  time.sec(sec);
  time.nanosec(nanosec);
  return time;
}

builtin_interfaces::msg::Duration MakeDuration(std::int32_t sec, std::uint32_t nanosec) {
  builtin_interfaces::msg::Duration duration;
  duration.sec(sec);
  duration.nanosec(nanosec);
  return duration;
}

TEST(TimeToNanoseconds, CombinesSecondsAndNanoseconds) {
  // 1'700'000'000 s * 1e9 + 123'456'789 ns
  EXPECT_EQ(ToNanoseconds(MakeTime(1'700'000'000, 123'456'789)), 1'700'000'000'123'456'789);
}

TEST(TimeToNanoseconds, RejectsNanosecOfAWholeSecond) {
  EXPECT_THAT([] { ToNanoseconds(MakeTime(1, 1'000'000'000)); },
              ThrowsMessage<ConversionError>(HasSubstr("Time: nanosec 1000000000 >= 1000000000")));
}

TEST(TimeToNanoseconds, RejectsNegativeSeconds) {
  EXPECT_THAT([] { ToNanoseconds(MakeTime(-1, 0)); },
              ThrowsMessage<ConversionError>(HasSubstr("Time: sec -1 is negative")));
}

TEST(ToTimeMsg, SplitsNanosecondsIntoSecAndNanosec) {
  const auto time = ToTimeMsg(1'700'000'000'123'456'789);
  EXPECT_EQ(time.sec(), 1'700'000'000);
  EXPECT_EQ(time.nanosec(), 123'456'789u);
}

TEST(ToTimeMsg, RoundTripsTheLargestRepresentableTime) {
  // INT32_MAX s and 999'999'999 ns: 2'147'483'647'999'999'999 ns.
  constexpr std::int64_t kLast = 2'147'483'647'999'999'999;
  const auto time = ToTimeMsg(kLast);
  EXPECT_EQ(time.sec(), 2'147'483'647);
  EXPECT_EQ(time.nanosec(), 999'999'999u);
  EXPECT_EQ(ToNanoseconds(time), kLast);
}

TEST(ToTimeMsg, RejectsNegativeNanoseconds) {
  EXPECT_THAT([] { ToTimeMsg(-5); },
              ThrowsMessage<ConversionError>(HasSubstr("Time: -5 ns is negative")));
}

TEST(ToTimeMsg, RejectsSecondsBeyondInt32) {
  // 2^31 s = 2'147'483'648'000'000'000 ns, one second past INT32_MAX.
  EXPECT_THAT([] { ToTimeMsg(2'147'483'648'000'000'000); },
              ThrowsMessage<ConversionError>(HasSubstr("sec 2147483648 > INT32_MAX")));
}

TEST(DurationToNanoseconds, AddsNonNegativeFractionToNegativeSeconds) {
  // ROS: -0.5 s is {sec -1, nanosec 500'000'000}: -1e9 + 5e8 = -5e8.
  EXPECT_EQ(ToNanoseconds(MakeDuration(-1, 500'000'000)), -500'000'000);
}

TEST(DurationToNanoseconds, RejectsNanosecOfAWholeSecond) {
  EXPECT_THAT([] { ToNanoseconds(MakeDuration(0, 1'500'000'000)); },
              ThrowsMessage<ConversionError>(
                  HasSubstr("Duration: nanosec 1500000000 >= 1000000000")));
}

TEST(ToDurationMsg, FloorsNegativeDurationsToKeepNanosecNonNegative) {
  // -1.25 s = {-2, 750'000'000}: -2e9 + 7.5e8 = -1.25e9.
  const auto duration = ToDurationMsg(-1'250'000'000);
  EXPECT_EQ(duration.sec(), -2);
  EXPECT_EQ(duration.nanosec(), 750'000'000u);
  EXPECT_EQ(ToNanoseconds(duration), -1'250'000'000);
}

TEST(ToDurationMsg, WholeNegativeSecondsHaveZeroNanosec) {
  const auto duration = ToDurationMsg(-3'000'000'000);
  EXPECT_EQ(duration.sec(), -3);
  EXPECT_EQ(duration.nanosec(), 0u);
}

TEST(ToDurationMsg, RoundTripsTheInt32Extremes) {
  constexpr std::int64_t kMin = -2'147'483'648'000'000'000;  // INT32_MIN s
  constexpr std::int64_t kMax = 2'147'483'647'999'999'999;   // INT32_MAX s + 999'999'999 ns
  EXPECT_EQ(ToNanoseconds(ToDurationMsg(kMin)), kMin);
  EXPECT_EQ(ToNanoseconds(ToDurationMsg(kMax)), kMax);
}

TEST(ToDurationMsg, RejectsSecondsBelowInt32) {
  // One nanosecond before INT32_MIN s floors to sec -2147483649.
  EXPECT_THAT([] { ToDurationMsg(-2'147'483'648'000'000'001); },
              ThrowsMessage<ConversionError>(HasSubstr("sec -2147483649 outside int32")));
}

TEST(ToDurationMsg, RejectsSecondsAboveInt32) {
  EXPECT_THAT([] { ToDurationMsg(2'147'483'648'000'000'000); },
              ThrowsMessage<ConversionError>(HasSubstr("sec 2147483648 outside int32")));
}

}  // namespace
}  // namespace svr::msgs
