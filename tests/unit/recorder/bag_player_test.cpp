#include "svr/recorder/bag_player.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "recorder_test_util.h"
#include "svr/recorder/bag_writer.h"

namespace svr::recorder {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using test::CheckPayload;
using test::MakePayload;

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000LL;
constexpr std::int64_t kStepNs = 20'000'000;  // 50 Hz: 10 messages span 180 ms

/// A bag of 10 messages alternating between /a and /b, 20 ms apart.
std::string MakeBag(const std::string& name) {
  const std::string directory = ::testing::TempDir() + name;
  std::filesystem::remove_all(directory);
  BagWriterConfig config;
  config.directory = directory;
  BagWriter writer(config);
  writer.AddTopic({"/a", "std_msgs/msg/Header", "cdr", ""});
  writer.AddTopic({"/b", "std_msgs/msg/Header", "cdr", ""});
  for (int i = 0; i < 10; ++i) writer.Write(i % 2 == 0 ? "/a" : "/b", kT0 + i * kStepNs, MakePayload(i, 64));
  writer.Close();
  return directory;
}

std::vector<std::uint64_t> Indices(const std::vector<BagMessage>& messages) {
  std::vector<std::uint64_t> indices;
  for (const auto& message : messages) indices.push_back(CheckPayload(message.serialized).value());
  return indices;
}

TEST(BagPlayer, PlaysEveryMessageInOrderNeverEarly) {
  BagPlayer player(MakeBag("player_order"), PlayOptions{});
  std::vector<BagMessage> played;
  const auto start = std::chrono::steady_clock::now();
  const PlayStats stats = player.Play([&](const BagMessage& m) { played.push_back(m); }, [] { return false; });
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_THAT(Indices(played), ElementsAre(0, 1, 2, 3, 4, 5, 6, 7, 8, 9));
  EXPECT_EQ(stats.messages, 10U);
  ASSERT_EQ(stats.lateness_ns.size(), 10U);
  for (std::int64_t late : stats.lateness_ns) EXPECT_GE(late, 0);
  // The last message is due 9 steps after the first: the player may be late, never early.
  EXPECT_GE(elapsed, std::chrono::nanoseconds(9 * kStepNs));
}

TEST(BagPlayer, RateScalesTheScheduleAndStartOffsetSkips) {
  PlayOptions options;
  options.rate = 4.0;
  options.start_offset_s = 0.1;  // skips the messages at 0, 20, ..., 80 ms
  BagPlayer player(MakeBag("player_rate"), options);
  std::vector<BagMessage> played;
  const auto start = std::chrono::steady_clock::now();
  player.Play([&](const BagMessage& m) { played.push_back(m); }, [] { return false; });
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_THAT(Indices(played), ElementsAre(5, 6, 7, 8, 9));
  EXPECT_GE(elapsed, std::chrono::nanoseconds(4 * kStepNs / 4));
}

TEST(BagPlayer, FiltersTopicsAndLoopsUntilStopped) {
  PlayOptions options;
  options.loop = true;
  options.rate = 100;
  options.topics = {"/b"};
  BagPlayer player(MakeBag("player_loop"), options);
  std::vector<BagMessage> played;
  const PlayStats stats = player.Play([&](const BagMessage& m) { played.push_back(m); },
                                      [&] { return played.size() >= 12; });
  EXPECT_EQ(played.size(), 12U);
  for (const auto& message : played) EXPECT_EQ(message.topic, "/b");
  EXPECT_EQ(stats.loops, 2U);  // 5 per pass: passes 1 and 2 completed, the third stopped
  EXPECT_THAT(Indices(played), ElementsAre(1, 3, 5, 7, 9, 1, 3, 5, 7, 9, 1, 3));
}

TEST(PlayOptions, RejectsNonPositiveRateAndNegativeOffset) {
  PlayOptions options;
  options.rate = 0;
  EXPECT_THAT([&] { options.Validate(); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("rate must be > 0")));
  options.rate = 1;
  options.start_offset_s = -1;
  EXPECT_THAT([&] { options.Validate(); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("start offset must be >= 0")));
  options.start_offset_s = 0;
  options.spin_s = 0.5;
  EXPECT_THAT([&] { options.Validate(); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("spin must be")));
}

TEST(BagPlayer, SleepOnlyAndSpinningPlayTheSameScheduleNeverEarly) {
  for (double spin : {0.0, 0.002}) {
    PlayOptions options;
    options.spin_s = spin;
    BagPlayer player(MakeBag(spin == 0 ? "player_sleep" : "player_spin"), options);
    const PlayStats stats = player.Play([](const BagMessage&) {}, [] { return false; });
    ASSERT_EQ(stats.lateness_ns.size(), 10U);
    for (std::int64_t late : stats.lateness_ns) EXPECT_GE(late, 0) << "spin " << spin;
  }
}

}  // namespace
}  // namespace svr::recorder
