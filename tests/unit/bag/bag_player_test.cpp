#include "svr/bag/bag_player.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "bag_test_util.h"
#include "svr/bag/bag_writer.h"

namespace svr::bag {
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

/// /a and /b: 64 B; /big: 100 kB; 12 messages 5 ms apart, /a, /b, /big in turn.
std::string MakeSizeClassBag(const std::string& name) {
  const std::string directory = ::testing::TempDir() + name;
  std::filesystem::remove_all(directory);
  BagWriterConfig config;
  config.directory = directory;
  BagWriter writer(config);
  for (const char* topic : {"/a", "/b", "/big"}) writer.AddTopic({topic, "std_msgs/msg/Header", "cdr", ""});
  for (int i = 0; i < 12; ++i) {
    const char* topic = i % 3 == 0 ? "/a" : (i % 3 == 1 ? "/b" : "/big");
    writer.Write(topic, kT0 + i * 5'000'000LL, MakePayload(i, i % 3 == 2 ? 100'000 : 64));
  }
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
  options.spin_s = 0.001;
  for (double lead : {-0.1, 11.0}) {
    options.lead_s = lead;
    EXPECT_THAT([&] { options.Validate(); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("lead must be in [0, 10] s")));
  }
  options.lead_s = 0;
  for (int priority : {-1, 100}) {
    options.realtime_priority = priority;
    EXPECT_THAT([&] { options.Validate(); },
                ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("realtime priority must be in [0, 99]")));
  }
}

TEST(BagPlayerRealtime, AppliesSchedFifoOrSaysWhyNotAndRestoresTheCallersPolicy) {
  // Whether the priority is granted depends on the machine (CAP_SYS_NICE, RLIMIT_RTPRIO); either
  // way every message is played, the outcome is reported, and the caller's policy comes back.
  const int policy_before = sched_getscheduler(0);
  PlayOptions options = PlayOptions{};
  options.realtime_priority = 1;
  options.own_thread_min_bytes = 1;  // threads of their own too
  BagPlayer player(MakeBag("player_realtime"), options);
  std::atomic<int> fifo_calls{0};
  const PlayStats stats = player.Play(
      [&](const BagMessage&) {
        if (sched_getscheduler(0) == SCHED_FIFO) ++fifo_calls;
      },
      [] { return false; });
  EXPECT_EQ(stats.messages, 10U);
  if (stats.realtime) {
    EXPECT_EQ(stats.realtime_error, "");
    EXPECT_EQ(fifo_calls.load(), 10);
  } else {
    EXPECT_THAT(stats.realtime_error, HasSubstr("SCHED_FIFO priority 1: "));
  }
  EXPECT_EQ(sched_getscheduler(0), policy_before);
}

TEST(BagPlayerRealtime, TheSmallTopicsThreadRunsOneAboveTheLargeTopicsThreads) {
  PlayOptions options;
  options.realtime_priority = 5;
  options.own_thread_min_bytes = 50'000;
  BagPlayer player(MakeSizeClassBag("player_realtime_lanes"), options);
  std::mutex mutex;
  std::map<std::string, std::set<int>> priorities;  // topic -> SCHED_FIFO priorities seen
  const PlayStats stats = player.Play(
      [&](const BagMessage& m) {
        int policy = 0;
        sched_param param{};
        ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
        std::lock_guard<std::mutex> lock(mutex);
        priorities[m.topic].insert(policy == SCHED_FIFO ? param.sched_priority : 0);
      },
      [] { return false; });
  EXPECT_EQ(stats.messages, 12U);
  if (!stats.realtime) GTEST_SKIP() << "SCHED_FIFO refused here: " << stats.realtime_error;
  EXPECT_THAT(priorities["/a"], ElementsAre(5));
  EXPECT_THAT(priorities["/b"], ElementsAre(5));
  EXPECT_THAT(priorities["/big"], ElementsAre(4));
}

TEST(BagPlayerRealtime, TheRefusalProbeAgreesWithPlayAndLeavesTheCallerAlone) {
  EXPECT_EQ(RealtimePriorityRefusal(0), "");
  const int policy_before = sched_getscheduler(0);
  const std::string refusal = RealtimePriorityRefusal(1);
  EXPECT_EQ(sched_getscheduler(0), policy_before);
  PlayOptions options;
  options.realtime_priority = 1;
  BagPlayer player(MakeBag("player_realtime_probe"), options);
  const PlayStats stats = player.Play([](const BagMessage&) {}, [] { return false; });
  EXPECT_EQ(stats.realtime, refusal.empty()) << refusal;
  EXPECT_EQ(stats.realtime_error, refusal);
}

TEST(BagPlayerRealtime, OffByDefault) {
  BagPlayer player(MakeBag("player_realtime_off"), PlayOptions{});
  std::atomic<int> fifo_calls{0};
  const PlayStats stats = player.Play(
      [&](const BagMessage&) {
        if (sched_getscheduler(0) == SCHED_FIFO) ++fifo_calls;
      },
      [] { return false; });
  EXPECT_FALSE(stats.realtime);
  EXPECT_EQ(stats.realtime_error, "");
  EXPECT_EQ(fifo_calls.load(), 0);
}

TEST(BagPlayer, TheScheduleStartsAfterTheLead) {
  PlayOptions options;
  options.lead_s = 0.3;
  BagPlayer player(MakeBag("player_lead"), options);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::chrono::steady_clock::time_point> handed;
  const PlayStats stats = player.Play([&](const BagMessage&) { handed.push_back(std::chrono::steady_clock::now()); },
                                      [] { return false; });
  ASSERT_EQ(handed.size(), 10U);
  EXPECT_GE(handed.front() - start, std::chrono::duration<double>(0.3));
  // The recorded gaps are kept after the lead: the last is due 9 steps after the first.
  EXPECT_GE(handed.back() - start, std::chrono::duration<double>(0.3) + std::chrono::nanoseconds(9 * kStepNs));
  for (std::int64_t late : stats.lateness_ns) EXPECT_GE(late, 0);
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


// ---- threads of their own for large topics ---------------------------------------------------

/// Every topic of MakeBag() (64-byte messages) on a thread of its own.
PlayOptions PerTopic() {
  PlayOptions options;
  options.own_thread_min_bytes = 1;
  return options;
}

TEST(BagPlayerOwnThreads, HandsOverAnotherTopicWhileOneTopicsSinkCallIsStillRunning) {
  // /a's first sink call (at 0 ms) returns only once /b's first message (due at 20 ms) was
  // handed over. One thread for both topics could not do that: the call would wait out its
  // 10 s guard and the test would fail.
  {
    BagPlayer player(MakeBag("player_per_topic_block"), PerTopic());
    std::mutex mutex;
    std::condition_variable changed;
    std::map<std::string, std::vector<std::uint64_t>> played;
    bool b_while_a_blocked = false;
    player.Play(
        [&](const BagMessage& m) {
          std::unique_lock<std::mutex> lock(mutex);
          played[m.topic].push_back(CheckPayload(m.serialized).value());
          changed.notify_all();
          if (m.topic == "/a" && played["/a"].size() == 1) {
            b_while_a_blocked = changed.wait_for(lock, std::chrono::seconds(10), [&] { return !played["/b"].empty(); });
          }
        },
        [] { return false; });
    EXPECT_TRUE(b_while_a_blocked);
    EXPECT_THAT(played["/a"], ElementsAre(0, 2, 4, 6, 8));  // each topic in the bag's order
    EXPECT_THAT(played["/b"], ElementsAre(1, 3, 5, 7, 9));
  }
}

TEST(BagPlayerOwnThreads, OneSinkCallPerTopicAtATimeAndOnTimeSerializedNonDecreasing) {
  PlayOptions options = PerTopic();
  options.rate = 4;
  BagPlayer player(MakeBag("player_per_topic_overlap"), options);
  std::mutex mutex;
  std::map<std::string, int> in_flight;
  std::map<std::string, int> most_in_flight;
  std::atomic<int> on_time_in_flight{0};
  int most_on_time_in_flight = 0;
  std::vector<std::int64_t> times;
  const PlayStats stats = player.Play(
      [&](const BagMessage& m) {
        {
          std::lock_guard<std::mutex> lock(mutex);
          most_in_flight[m.topic] = std::max(most_in_flight[m.topic], ++in_flight[m.topic]);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));  // gives overlapping calls a chance
        std::lock_guard<std::mutex> lock(mutex);
        --in_flight[m.topic];
      },
      [] { return false; },
      [&](std::int64_t t) {
        const int now_in = ++on_time_in_flight;
        std::this_thread::sleep_for(std::chrono::microseconds(500));
        {
          std::lock_guard<std::mutex> lock(mutex);
          most_on_time_in_flight = std::max(most_on_time_in_flight, now_in);
          times.push_back(t);
        }
        --on_time_in_flight;
      });
  EXPECT_EQ(stats.messages, 10U);
  ASSERT_EQ(stats.lateness_ns.size(), 10U);
  for (std::int64_t late : stats.lateness_ns) EXPECT_GE(late, 0);
  EXPECT_EQ(most_in_flight["/a"], 1);
  EXPECT_EQ(most_in_flight["/b"], 1);
  EXPECT_EQ(most_on_time_in_flight, 1);
  EXPECT_TRUE(std::is_sorted(times.begin(), times.end()));
  EXPECT_FALSE(times.empty());
}

TEST(BagPlayerOwnThreads, RethrowsASinkErrorOnceEveryThreadStopped) {
  BagPlayer player(MakeBag("player_per_topic_throw"), PerTopic());
  std::atomic<int> calls_after_throw{0};
  std::atomic<bool> thrown{false};
  EXPECT_THAT(
      [&] {
        player.Play(
            [&](const BagMessage& m) {
              if (thrown) ++calls_after_throw;
              if (m.topic == "/b") {
                thrown = true;
                throw std::runtime_error("publish failed on /b");
              }
            },
            [] { return false; });
      },
      ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("publish failed on /b")));
  // /b's first message is at 20 ms; /a's next one at 40 ms is not handed over after the throw.
  EXPECT_EQ(calls_after_throw.load(), 0);
}

TEST(BagPlayerOwnThreads, StopEndsEveryThreadAndTheLoop) {
  PlayOptions options = PerTopic();
  options.loop = true;
  options.rate = 100;
  BagPlayer player(MakeBag("player_per_topic_stop"), options);
  std::atomic<std::uint64_t> played{0};
  const PlayStats stats = player.Play([&](const BagMessage&) { ++played; }, [&] { return played.load() >= 23; });
  // stop() is asked before every message: once it said yes, each of the two threads hands
  // over at most the one message it had already passed the check for.
  EXPECT_GE(played.load(), 23U);
  EXPECT_LE(played.load(), 24U);
  EXPECT_EQ(stats.messages, played.load());
  EXPECT_EQ(stats.loops, 2U);  // 10 per pass: passes 1 and 2 completed, the third stopped
}

TEST(BagPlayerOwnThreads, LatenessIsInTheBagsOrderNotTheHandOverOrder) {
  // /a's first sink call takes 100 ms, so /a's messages due at 40 and 80 ms go out at >= 100 ms,
  // after /b's at 20 and 60 ms. lateness_ns follows the bag (0, 20, 40, ... ms), so its entry 2
  // is /a's 40 ms message (>= 60 ms late) and entry 4 /a's 80 ms one (>= 20 ms late).
  BagPlayer player(MakeBag("player_per_topic_order"), PerTopic());
  std::atomic<bool> first_a{true};
  const PlayStats stats = player.Play(
      [&](const BagMessage& m) {
        if (m.topic == "/a" && first_a.exchange(false)) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      },
      [] { return false; });
  ASSERT_EQ(stats.lateness_ns.size(), 10U);
  EXPECT_GE(stats.lateness_ns[2], 60'000'000);
  EXPECT_GE(stats.lateness_ns[4], 20'000'000);
  EXPECT_EQ(stats.loops, 1U);
}

TEST(BagPlayerOwnThreads, SmallTopicsShareTheCallersThreadInBagOrderALargeOneHasItsOwn) {
  PlayOptions options;
  options.own_thread_min_bytes = 50'000;
  BagPlayer player(MakeSizeClassBag("player_size_classes"), options);
  EXPECT_EQ(player.own_thread_topics(), std::vector<std::string>{"/big"});
  std::mutex mutex;
  std::vector<std::uint64_t> on_caller;  // in hand-over order
  std::vector<std::uint64_t> elsewhere;
  std::set<std::thread::id> big_threads;
  const std::thread::id caller = std::this_thread::get_id();
  player.Play(
      [&](const BagMessage& m) {
        std::lock_guard<std::mutex> lock(mutex);
        const bool here = std::this_thread::get_id() == caller;
        (here ? on_caller : elsewhere).push_back(CheckPayload(m.serialized).value());
        if (m.topic == "/big") big_threads.insert(std::this_thread::get_id());
      },
      [] { return false; });
  EXPECT_THAT(on_caller, ElementsAre(0, 1, 3, 4, 6, 7, 9, 10));  // /a and /b interleaved as in the bag
  EXPECT_THAT(elsewhere, ElementsAre(2, 5, 8, 11));                // /big, in order, on one other thread
  EXPECT_EQ(big_threads.size(), 1U);
}

TEST(BagPlayerOwnThreads, OneThreadForEveryTopicByDefault) {
  BagPlayer player(MakeBag("player_default_one_thread"), PlayOptions{});
  EXPECT_TRUE(player.own_thread_topics().empty());
  const std::thread::id caller = std::this_thread::get_id();
  std::size_t elsewhere = 0;
  player.Play([&](const BagMessage&) { elsewhere += std::this_thread::get_id() == caller ? 0 : 1; }, [] { return false; });
  EXPECT_EQ(elsewhere, 0U);
}

}  // namespace
}  // namespace svr::bag
