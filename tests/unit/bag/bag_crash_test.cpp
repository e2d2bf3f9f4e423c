// A recorder killed with SIGKILL loses at most its last flush interval: Reindex() turns the
// folder back into a readable bag whose metadata matches its databases.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "metadata_test_util.h"
#include "bag_test_util.h"
#include "svr/bag/bag_reader.h"
#include "svr/bag/bag_writer.h"

namespace svr::bag {
namespace {

using test::CheckPayload;
using test::MakePayload;
using test::ScratchDir;
namespace fs = std::filesystem;

constexpr auto kFlush = std::chrono::milliseconds(100);

std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);  // shared by parent and child
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// One log record per queued message: its index and the monotonic time Write() returned true.
struct Queued {
  std::uint64_t index;
  std::int64_t queued_ns;
};

/// The child: records until killed. Never returns.
[[noreturn]] void RecordForever(const std::string& dir, const std::string& log_path, unsigned seed) {
  try {
    const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND, 0644);
    if (log < 0) _exit(3);
    BagWriterConfig c;
    c.directory = dir;
    c.flush_interval = kFlush;
    BagWriter writer(c);
    writer.AddTopic(TopicInfo{"/svr/real/imu", "sensor_msgs/msg/Imu", "cdr", ""});
    writer.AddTopic(TopicInfo{"/svr/real/points", "sensor_msgs/msg/PointCloud2", "cdr", ""});
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::size_t> size(24, 8192);
    for (std::uint64_t i = 0;; ++i) {
      const char* topic = i % 4 == 0 ? "/svr/real/points" : "/svr/real/imu";
      if (writer.Write(topic, MonotonicNs(), MakePayload(i, i % 4 == 0 ? 64 * 1024 : size(rng)))) {
        const Queued q{i, MonotonicNs()};
        if (::write(log, &q, sizeof q) != static_cast<ssize_t>(sizeof q)) _exit(4);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  } catch (...) {
    _exit(2);
  }
}

TEST(BagCrash, ReindexAfterSigkillKeepsEveryMessageOlderThanTwoFlushIntervals) {
  std::mt19937 rng(20240611);  // fixed seed: the same kill times every run
  std::uniform_int_distribution<int> kill_after_ms(300, 1500);
  for (int run = 0; run < 4; ++run) {
    SCOPED_TRACE("run " + std::to_string(run));
    ScratchDir scratch("crash");
    const std::string dir = scratch.Path("crashed_bag");
    const std::string log_path = scratch.Path("queued.log");
    const int delay_ms = kill_after_ms(rng);

    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) RecordForever(dir, log_path, static_cast<unsigned>(run));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    const std::int64_t kill_ns = MonotonicNs();
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status)) << "child exited early with status " << WEXITSTATUS(status);
    EXPECT_FALSE(fs::exists(dir + "/metadata.yaml")) << "a killed writer cannot have written it";

    // The killed writer left only the row written when it opened the file (no messages yet).
    const auto rows_before = test::MetadataRows(dir + "/crashed_bag_0.db3");
    ASSERT_EQ(rows_before.size(), 1U);
    EXPECT_EQ(YAML::Load(rows_before[0].second)["message_count"].as<std::uint64_t>(), 0U);

    const BagInfo info = Reindex(dir);
    EXPECT_FALSE(fs::exists(dir + "/crashed_bag_0.db3-wal")) << "Reindex folds the WAL into the .db3";
    // ... and Reindex adds the rebuilt metadata as the newest row.
    const auto rows_after = test::MetadataRows(dir + "/crashed_bag_0.db3");
    ASSERT_EQ(rows_after.size(), 2U);
    EXPECT_EQ(test::YamlDifference(YAML::Load(rows_after.back().second),
                                   YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"]),
              "");

    // metadata.yaml exists and its counts equal the databases'.
    const YAML::Node m = YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"];
    std::uint64_t db_total = 0;
    for (const auto& f : fs::directory_iterator(dir)) {
      if (f.path().extension() != ".db3") continue;
      sqlite3* db = nullptr;
      ASSERT_EQ(sqlite3_open_v2(f.path().c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
      sqlite3_stmt* s = nullptr;
      ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT COUNT(*) FROM messages", -1, &s, nullptr), SQLITE_OK);
      ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
      db_total += static_cast<std::uint64_t>(sqlite3_column_int64(s, 0));
      sqlite3_finalize(s);
      sqlite3_close(db);
    }
    EXPECT_EQ(m["message_count"].as<std::uint64_t>(), db_total);
    EXPECT_EQ(info.message_count, db_total);
    std::uint64_t per_topic = 0;
    for (const auto& t : m["topics_with_message_count"]) per_topic += t["message_count"].as<std::uint64_t>();
    EXPECT_EQ(per_topic, db_total);

    // Every message in the bag is intact; collect their indices.
    std::set<std::uint64_t> stored;
    BagReader reader(dir);
    while (auto msg = reader.ReadNext()) {
      const auto index = CheckPayload(msg->serialized);
      ASSERT_TRUE(index.has_value()) << "damaged message at " << msg->receive_time_ns;
      stored.insert(*index);
    }
    EXPECT_EQ(stored.size(), db_total);

    // Every message queued before kill - 2 x flush_interval is there.
    std::ifstream log(log_path, std::ios::binary);
    std::vector<Queued> queued;
    Queued q{};
    while (log.read(reinterpret_cast<char*>(&q), sizeof q)) queued.push_back(q);  // a torn last record is dropped
    const std::int64_t deadline = kill_ns - 2 * std::chrono::nanoseconds(kFlush).count();
    std::size_t must_have = 0;
    for (const Queued& e : queued) {
      if (e.queued_ns >= deadline) continue;
      ++must_have;
      EXPECT_EQ(stored.count(e.index), 1U) << "message " << e.index << " queued "
                                           << (kill_ns - e.queued_ns) / 1'000'000 << " ms before the kill is lost";
    }
    EXPECT_GT(must_have, 50U) << "the child barely wrote anything; the test proves nothing";
  }
}

}  // namespace
}  // namespace svr::bag
