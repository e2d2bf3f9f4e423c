#include "svr/base/time.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <ctime>
#include <limits>
#include <stdexcept>

namespace svr {
namespace {

using ::testing::HasSubstr;

TEST(SecondsToNs, ConvertsExactValues) {
  EXPECT_EQ(SecondsToNs(0.0), 0);
  EXPECT_EQ(SecondsToNs(1.5), 1'500'000'000);
  EXPECT_EQ(SecondsToNs(-2.0), -2'000'000'000);
  EXPECT_EQ(SecondsToNs(0.1), 100'000'000);  // 0.1 * 1e9 = 100000000.00000001 in double
}

TEST(SecondsToNs, RoundsToNearestNanosecond) {
  EXPECT_EQ(SecondsToNs(1.4e-9), 1);
  EXPECT_EQ(SecondsToNs(1.6e-9), 2);
  EXPECT_EQ(SecondsToNs(-1.6e-9), -2);
  EXPECT_EQ(SecondsToNs(2.5e-9), 3);  // halves away from zero
}

TEST(SecondsToNs, RejectsNonFiniteValues) {
  try {
    static_cast<void>(SecondsToNs(std::numeric_limits<double>::quiet_NaN()));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("SecondsToNs: seconds must be finite"));
  }
  EXPECT_THROW(SecondsToNs(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(SecondsToNs(-std::numeric_limits<double>::infinity()), std::invalid_argument);
}

TEST(SecondsToNs, RejectsValuesBeyondInt64) {
  // int64 nanoseconds end at 9.22e18 ns = 9.22e9 s (about 292 years).
  EXPECT_EQ(SecondsToNs(9.2e9), 9'200'000'000'000'000'000);
  EXPECT_THROW(SecondsToNs(9.3e9), std::out_of_range);
  EXPECT_THROW(SecondsToNs(-9.3e9), std::out_of_range);
}

TEST(NsToSeconds, ConvertsAndRoundTrips) {
  EXPECT_EQ(NsToSeconds(1'500'000'000), 1.5);
  EXPECT_EQ(NsToSeconds(-250'000'000), -0.25);
  const Nanoseconds stamp = 1'700'000'000'123'456'789;  // a 2023 Unix time stamp
  // A double holds ~15.9 significant digits: 1.7e9 s keeps about 0.2 us of resolution.
  EXPECT_NEAR(static_cast<double>(SecondsToNs(NsToSeconds(stamp)) - stamp), 0.0, 1000.0);
  const Nanoseconds short_span = 123'456'789;
  EXPECT_EQ(SecondsToNs(NsToSeconds(short_span)), short_span);
}

// One IMU sample stamped 2^31-1 s kept colocation initialising for good, one far-future scan
// made every later scan "out of order": such stamps are judged against the receiver's clock.
TEST(StampFromTheFuture, JudgesAgainstTheReceiversClockWithAMargin) {
  const Nanoseconds now = 1'700'000'000 * kNanosecondsPerSecond;
  EXPECT_FALSE(StampFromTheFuture(now, now));
  EXPECT_FALSE(StampFromTheFuture(now - 3600 * kNanosecondsPerSecond, now));  // old is for the receiver to judge
  EXPECT_FALSE(StampFromTheFuture(now + kMaxStampAheadNs, now));               // within the margin
  EXPECT_TRUE(StampFromTheFuture(now + kMaxStampAheadNs + 1, now));
  EXPECT_TRUE(StampFromTheFuture(Nanoseconds{2147483647} * kNanosecondsPerSecond, now));
  EXPECT_TRUE(StampFromTheFuture(std::numeric_limits<Nanoseconds>::max(), now));
  // Sim time: 5 s on /clock, a sample stamped 5.02 s is fine, one at 100 s is not.
  EXPECT_FALSE(StampFromTheFuture(5'020'000'000, 5'000'000'000));
  EXPECT_TRUE(StampFromTheFuture(100 * kNanosecondsPerSecond, 5'000'000'000));
  // Before the receiver's clock runs (no /clock yet) nothing is judged.
  EXPECT_FALSE(StampFromTheFuture(100 * kNanosecondsPerSecond, 0));
  EXPECT_FALSE(StampFromTheFuture(std::numeric_limits<Nanoseconds>::max(), std::numeric_limits<Nanoseconds>::min()));
}

TEST(NowNs, SteadyClockDoesNotGoBackwards) {
  const Nanoseconds first = SteadyNowNs();
  const Nanoseconds second = SteadyNowNs();
  EXPECT_GE(second, first);
}

TEST(NowNs, SystemClockCountsFromTheUnixEpoch) {
  const double now_s = NsToSeconds(SystemNowNs());
  EXPECT_NEAR(now_s, static_cast<double>(std::time(nullptr)), 2.0);
}

}  // namespace
}  // namespace svr
