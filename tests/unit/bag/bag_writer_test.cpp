#include "svr/bag/bag_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "metadata_test_util.h"
#include "bag_test_util.h"
#include "svr/bag/bag_reader.h"

namespace svr::bag {
namespace {

using test::CheckPayload;
using test::MakePayload;
using test::MetadataRows;
using test::YamlDifference;
using test::ScratchDir;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;  // ns since epoch, an arbitrary 2023 date

TopicInfo Imu(const std::string& name) { return TopicInfo{name, "sensor_msgs/msg/Imu", "cdr", ""}; }

BagWriterConfig Config(const std::string& dir) {
  BagWriterConfig c;
  c.directory = dir;
  c.flush_interval = std::chrono::milliseconds(10);
  return c;
}

std::vector<BagMessage> ReadAll(const std::string& path) {
  BagReader reader(path);
  std::vector<BagMessage> out;
  while (auto m = reader.ReadNext()) out.push_back(std::move(*m));
  return out;
}

// ---- small sqlite3 helpers for looking at the file as ROS 2 would --------------------------

struct Sqlite {
  explicit Sqlite(const std::string& path) {
    EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK) << path;
  }
  ~Sqlite() { sqlite3_close(db); }
  /// Every row of @p sql as text columns.
  std::vector<std::vector<std::string>> Rows(const std::string& sql) const {
    sqlite3_stmt* s = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sql << ": " << sqlite3_errmsg(db);
    std::vector<std::vector<std::string>> rows;
    while (s != nullptr && sqlite3_step(s) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int i = 0; i < sqlite3_column_count(s); ++i) {
        const auto* t = sqlite3_column_text(s, i);
        row.emplace_back(t != nullptr ? reinterpret_cast<const char*>(t) : "<null>");
      }
      rows.push_back(std::move(row));
    }
    sqlite3_finalize(s);
    return rows;
  }
  sqlite3* db = nullptr;
};

using Rows = std::vector<std::vector<std::string>>;

// ---- round trip ------------------------------------------------------------------------------

TEST(BagWriterRoundTrip, ReadsBackEveryMessageByteForByteInTimeOrderPerTopic) {
  ScratchDir scratch("roundtrip");
  const std::string dir = scratch.Path("bag");
  std::map<std::string, std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>>> sent;
  {
    BagWriter writer(Config(dir));
    writer.AddTopic(Imu("/svr/real/imu"));
    writer.AddTopic(Imu("/svr/virtual/imu"));
    writer.AddTopic(TopicInfo{"/svr/real/points", "sensor_msgs/msg/PointCloud2", "cdr", ""});
    constexpr int kPerThread = 500;
    // Two producer threads, interleaved receive times (even / odd milliseconds).
    auto produce = [&](const std::string& topic, std::int64_t offset_ns, std::uint64_t base,
                       std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>>* log) {
      for (int i = 0; i < kPerThread; ++i) {
        const std::int64_t t = kT0 + offset_ns + i * 2'000'000;
        auto data = MakePayload(base + static_cast<std::uint64_t>(i), 40 + static_cast<std::size_t>(i % 300));
        log->emplace_back(t, data);
        ASSERT_TRUE(writer.Write(topic, t, std::move(data)));
        if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    };
    auto& a = sent["/svr/real/imu"];
    auto& b = sent["/svr/virtual/imu"];
    std::thread ta(produce, "/svr/real/imu", 0, 0, &a);
    std::thread tb(produce, "/svr/virtual/imu", 1'000'000, 10'000, &b);
    for (int i = 0; i < 3; ++i) {  // 1 MB messages (a point cloud's size)
      const std::int64_t t = kT0 + 100'000'000 + i * 250'000'000LL;
      auto data = MakePayload(90'000 + static_cast<std::uint64_t>(i), 1U << 20);
      sent["/svr/real/points"].emplace_back(t, data);
      ASSERT_TRUE(writer.Write("/svr/real/points", t, std::move(data)));
    }
    ta.join();
    tb.join();
    writer.Close();
    const WriterStats s = writer.stats();
    EXPECT_EQ(s.messages_written, 2U * kPerThread + 3U);
    EXPECT_EQ(s.dropped_queue_full, 0U);
    EXPECT_EQ(s.files, 1U);
    EXPECT_GE(s.transactions, 1U);
    EXPECT_EQ(s.topics.at("/svr/real/points").messages, 3U);
    EXPECT_EQ(s.topics.at("/svr/real/points").bytes, 3U << 20);
  }

  const auto all = ReadAll(dir);
  ASSERT_EQ(all.size(), 1003U);
  std::map<std::string, std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>>> got;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (i > 0) {
      EXPECT_LE(all[i - 1].receive_time_ns, all[i].receive_time_ns) << "at " << i;
    }
    got[all[i].topic].emplace_back(all[i].receive_time_ns, all[i].serialized);
  }
  ASSERT_EQ(got.size(), 3U);
  for (const auto& [topic, msgs] : sent) {
    ASSERT_EQ(got[topic].size(), msgs.size()) << topic;
    for (std::size_t i = 0; i < msgs.size(); ++i) {
      EXPECT_EQ(got[topic][i].first, msgs[i].first) << topic << " #" << i;
      ASSERT_TRUE(got[topic][i].second == msgs[i].second) << topic << " #" << i << " differs";
    }
  }
  const BagInfo info = BagReader(dir).Info();
  EXPECT_EQ(info.message_count, 1003U);
  EXPECT_EQ(info.starting_time_ns, kT0);
  EXPECT_EQ(info.duration_ns, 999'000'000);  // last /svr/virtual/imu: 1 ms + 499 * 2 ms
}

// Waits for the writer thread to commit @p messages (a few flush intervals, much longer on a
// loaded machine), at most 10 s.
void WaitUntilWritten(const BagWriter& writer, std::uint64_t messages) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (writer.stats().messages_written < messages && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

TEST(BagWriterTopics, TopicAddedAfterMessagesWereCommittedIsStoredAndRead) {
  ScratchDir scratch("late");
  const std::string dir = scratch.Path("late_bag");
  {
    BagWriter writer(Config(dir));
    writer.AddTopic(Imu("/a"));
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(writer.Write("/a", kT0 + i, MakePayload(static_cast<std::uint64_t>(i), 32)));
    WaitUntilWritten(writer, 10);
    ASSERT_GE(writer.stats().messages_written, 10U);
    writer.AddTopic(Imu("/b"));
    writer.AddTopic(Imu("/b"));  // identical again: no-op
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(writer.Write("/b", kT0 + 100 + i, MakePayload(static_cast<std::uint64_t>(i), 32)));
    try {
      writer.AddTopic(TopicInfo{"/b", "std_msgs/msg/String", "cdr", ""});
      FAIL() << "a second type for /b was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("'/b'"));
      EXPECT_THAT(e.what(), HasSubstr("sensor_msgs/msg/Imu"));
      EXPECT_THAT(e.what(), HasSubstr("std_msgs/msg/String"));
    }
  }
  Sqlite db(dir + "/late_bag_0.db3");
  EXPECT_EQ(db.Rows("SELECT id, name FROM topics ORDER BY id"), (Rows{{"1", "/a"}, {"2", "/b"}}));
  BagReader reader(dir);
  reader.SetTopicFilter({"/b"});
  int n = 0;
  while (auto m = reader.ReadNext()) {
    EXPECT_EQ(m->topic, "/b");
    EXPECT_EQ(CheckPayload(m->serialized), static_cast<std::uint64_t>(n));
    ++n;
  }
  EXPECT_EQ(n, 10);
}

// ---- the file format, as ROS 2 Humble / Jazzy read it --------------------------------------

TEST(BagWriterFormat, WritesRosbag2SqliteSchema3AndMetadataVersion5) {
  ScratchDir scratch("format");
  const std::string dir = scratch.Path("fmt");
  const std::string qos = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n";
  {
    BagWriter writer(Config(dir));
    writer.AddTopic(TopicInfo{"/svr/real/imu", "sensor_msgs/msg/Imu", "cdr", qos});
    writer.AddTopic(Imu("/svr/virtual/imu"));
    ASSERT_TRUE(writer.Write("/svr/real/imu", kT0, MakePayload(0, 64)));
    ASSERT_TRUE(writer.Write("/svr/real/imu", kT0 + 5'000'000, MakePayload(1, 64)));
    ASSERT_TRUE(writer.Write("/svr/virtual/imu", kT0 + 2'000'000, MakePayload(2, 64)));
    WaitUntilWritten(writer, 3);
    {  // while the writer is open: WAL journal
      Sqlite live(dir + "/fmt_0.db3");
      EXPECT_EQ(live.Rows("PRAGMA journal_mode"), (Rows{{"wal"}}));
      EXPECT_TRUE(fs::exists(dir + "/fmt_0.db3-wal"));
    }
  }
  EXPECT_FALSE(fs::exists(dir + "/fmt_0.db3-wal")) << "Close() must fold the WAL into the .db3";
  Sqlite db(dir + "/fmt_0.db3");
  EXPECT_EQ(db.Rows("PRAGMA journal_mode"), (Rows{{"wal"}}));
  EXPECT_EQ(db.Rows("SELECT schema_version, ros_distro FROM schema"), (Rows{{"3", "humble"}}));
  EXPECT_EQ(db.Rows("SELECT name FROM sqlite_master WHERE type='table' ORDER BY name"),
            (Rows{{"messages"}, {"metadata"}, {"schema"}, {"topics"}}));
  // PRAGMA table_info: cid, name, type, notnull, dflt_value, pk
  EXPECT_EQ(db.Rows("PRAGMA table_info(schema)"),
            (Rows{{"0", "schema_version", "INTEGER", "0", "<null>", "1"},
                  {"1", "ros_distro", "TEXT", "1", "<null>", "0"}}));
  EXPECT_EQ(db.Rows("PRAGMA table_info(metadata)"),
            (Rows{{"0", "id", "INTEGER", "0", "<null>", "1"},
                  {"1", "metadata_version", "INTEGER", "1", "<null>", "0"},
                  {"2", "metadata", "TEXT", "1", "<null>", "0"}}));
  EXPECT_EQ(db.Rows("PRAGMA table_info(topics)"),
            (Rows{{"0", "id", "INTEGER", "0", "<null>", "1"},
                  {"1", "name", "TEXT", "1", "<null>", "0"},
                  {"2", "type", "TEXT", "1", "<null>", "0"},
                  {"3", "serialization_format", "TEXT", "1", "<null>", "0"},
                  {"4", "offered_qos_profiles", "TEXT", "1", "<null>", "0"}}));
  EXPECT_EQ(db.Rows("PRAGMA table_info(messages)"),
            (Rows{{"0", "id", "INTEGER", "0", "<null>", "1"},
                  {"1", "topic_id", "INTEGER", "1", "<null>", "0"},
                  {"2", "timestamp", "INTEGER", "1", "<null>", "0"},
                  {"3", "data", "BLOB", "1", "<null>", "0"}}));
  EXPECT_EQ(db.Rows("SELECT name, tbl_name FROM sqlite_master WHERE type='index'"),
            (Rows{{"timestamp_idx", "messages"}}));
  EXPECT_EQ(db.Rows("PRAGMA index_info(timestamp_idx)"), (Rows{{"0", "2", "timestamp"}}));
  EXPECT_EQ(db.Rows("SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics ORDER BY id"),
            (Rows{{"1", "/svr/real/imu", "sensor_msgs/msg/Imu", "cdr", qos},
                  {"2", "/svr/virtual/imu", "sensor_msgs/msg/Imu", "cdr", ""}}));
  EXPECT_EQ(db.Rows("SELECT topic_id, timestamp, length(data), hex(substr(data, 1, 4)) FROM messages ORDER BY id"),
            (Rows{{"1", std::to_string(kT0), "64", "00010000"},
                  {"1", std::to_string(kT0 + 5'000'000), "64", "00010000"},
                  {"2", std::to_string(kT0 + 2'000'000), "64", "00010000"}}));

  const YAML::Node root = YAML::LoadFile(dir + "/metadata.yaml");
  ASSERT_TRUE(root.IsMap());
  ASSERT_EQ(root.size(), 1U);
  const YAML::Node m = root["rosbag2_bagfile_information"];
  std::set<std::string> keys;
  for (const auto& kv : m) keys.insert(kv.first.as<std::string>());
  // Exactly version 5: no custom_data (6), ros_distro (8).
  EXPECT_EQ(keys, (std::set<std::string>{"version", "storage_identifier", "duration", "starting_time",
                                         "message_count", "topics_with_message_count", "compression_format",
                                         "compression_mode", "relative_file_paths", "files"}));
  EXPECT_EQ(m["version"].as<int>(), 5);
  EXPECT_EQ(m["storage_identifier"].as<std::string>(), "sqlite3");
  EXPECT_EQ(m["duration"]["nanoseconds"].as<std::int64_t>(), 5'000'000);
  EXPECT_EQ(m["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), kT0);
  EXPECT_EQ(m["message_count"].as<std::uint64_t>(), 3U);
  EXPECT_EQ(m["compression_format"].as<std::string>(), "");
  EXPECT_EQ(m["compression_mode"].as<std::string>(), "");
  ASSERT_EQ(m["topics_with_message_count"].size(), 2U);
  const YAML::Node t0 = m["topics_with_message_count"][0];
  std::set<std::string> tkeys;
  for (const auto& kv : t0["topic_metadata"]) tkeys.insert(kv.first.as<std::string>());
  EXPECT_EQ(tkeys, (std::set<std::string>{"name", "type", "serialization_format", "offered_qos_profiles"}));
  EXPECT_EQ(t0["topic_metadata"]["name"].as<std::string>(), "/svr/real/imu");
  EXPECT_EQ(t0["topic_metadata"]["type"].as<std::string>(), "sensor_msgs/msg/Imu");
  EXPECT_EQ(t0["topic_metadata"]["serialization_format"].as<std::string>(), "cdr");
  EXPECT_EQ(t0["topic_metadata"]["offered_qos_profiles"].as<std::string>(), qos);
  EXPECT_EQ(t0["message_count"].as<std::uint64_t>(), 2U);
  EXPECT_EQ(m["topics_with_message_count"][1]["message_count"].as<std::uint64_t>(), 1U);
  EXPECT_EQ(m["relative_file_paths"].as<std::vector<std::string>>(), std::vector<std::string>{"fmt_0.db3"});
  ASSERT_EQ(m["files"].size(), 1U);
  const YAML::Node f0 = m["files"][0];
  std::set<std::string> fkeys;
  for (const auto& kv : f0) fkeys.insert(kv.first.as<std::string>());
  EXPECT_EQ(fkeys, (std::set<std::string>{"path", "starting_time", "duration", "message_count"}));
  EXPECT_EQ(f0["path"].as<std::string>(), "fmt_0.db3");
  EXPECT_EQ(f0["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), kT0);
  EXPECT_EQ(f0["duration"]["nanoseconds"].as<std::int64_t>(), 5'000'000);
  EXPECT_EQ(f0["message_count"].as<std::uint64_t>(), 3U);
  EXPECT_FALSE(fs::exists(dir + "/metadata.yaml.tmp"));
}

TEST(BagWriterFormat, RosDistroGoesToTheSchemaTable) {
  ScratchDir scratch("distro");
  const std::string dir = scratch.Path("d");
  BagWriterConfig c = Config(dir);
  c.ros_distro = "jazzy";
  c.file_stem = "run";
  { BagWriter writer(c); }
  Sqlite db(dir + "/run_0.db3");
  EXPECT_EQ(db.Rows("SELECT schema_version, ros_distro FROM schema"), (Rows{{"3", "jazzy"}}));
}

// ---- splitting ------------------------------------------------------------------------------

TEST(BagWriterSplit, SplitsBySizeAndListsTheFilesInOrder) {
  ScratchDir scratch("splitsize");
  const std::string dir = scratch.Path("s");
  BagWriterConfig c = Config(dir);
  c.max_file_bytes = 64 * 1024;
  constexpr int kCount = 200;
  {
    BagWriter writer(c);
    writer.AddTopic(Imu("/imu"));
    for (int i = 0; i < kCount; ++i) {
      ASSERT_TRUE(writer.Write("/imu", kT0 + i * 1'000'000LL, MakePayload(static_cast<std::uint64_t>(i), 2000)));
    }
    writer.Close();
    EXPECT_GE(writer.stats().files, 4U);  // 200 x 2 kB = 400 kB in files of ~64 kB
  }
  const YAML::Node m = YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  const auto paths = m["relative_file_paths"].as<std::vector<std::string>>();
  ASSERT_GE(paths.size(), 4U);
  ASSERT_EQ(m["files"].size(), paths.size());
  std::uint64_t total = 0;
  std::int64_t expected_start = kT0;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    EXPECT_EQ(paths[i], "s_" + std::to_string(i) + ".db3");
    EXPECT_EQ(m["files"][i]["path"].as<std::string>(), paths[i]);
    const auto count = m["files"][i]["message_count"].as<std::uint64_t>();
    Sqlite db(dir + "/" + paths[i]);
    EXPECT_EQ(db.Rows("SELECT COUNT(*) FROM messages"), (Rows{{std::to_string(count)}})) << paths[i];
    EXPECT_EQ(db.Rows("SELECT id, name FROM topics"), (Rows{{"1", "/imu"}})) << paths[i];
    EXPECT_EQ(m["files"][i]["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), expected_start);
    expected_start += static_cast<std::int64_t>(count) * 1'000'000;
    total += count;
    // "Split when a file exceeds max_file_bytes": at most one message (one page) beyond it.
    EXPECT_LE(fs::file_size(dir + "/" + paths[i]), c.max_file_bytes + 2 * 4096U) << paths[i];
  }
  EXPECT_EQ(total, static_cast<std::uint64_t>(kCount));
  const auto all = ReadAll(dir);
  ASSERT_EQ(all.size(), static_cast<std::size_t>(kCount));
  for (int i = 0; i < kCount; ++i) {
    EXPECT_EQ(CheckPayload(all[static_cast<std::size_t>(i)].serialized), static_cast<std::uint64_t>(i));
  }
}

TEST(BagWriterSplit, SplitsByDurationAndTheReaderMergesFilesByTime) {
  ScratchDir scratch("splitdur");
  const std::string dir = scratch.Path("d");
  BagWriterConfig c = Config(dir);
  c.max_file_duration = std::chrono::milliseconds(100);
  {
    BagWriter writer(c);
    writer.AddTopic(Imu("/imu"));
    // 0, 10, ..., 340 ms: files start at 0, 100, 200, 300 ms -> 10, 10, 10, 5 messages.
    for (int i = 0; i < 35; ++i) {
      ASSERT_TRUE(writer.Write("/imu", kT0 + i * 10'000'000LL, MakePayload(static_cast<std::uint64_t>(i), 100)));
    }
    // A late arrival (received out of order, 5 ms): goes into the open file (the last one).
    ASSERT_TRUE(writer.Write("/imu", kT0 + 5'000'000, MakePayload(1000, 100)));
  }
  const BagInfo info = BagReader(dir).Info();
  ASSERT_EQ(info.files.size(), 4U);
  const std::vector<std::uint64_t> counts{10, 10, 10, 6};
  const std::vector<std::int64_t> starts{kT0, kT0 + 100'000'000, kT0 + 200'000'000, kT0 + 5'000'000};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(info.files[i].relative_path, "d_" + std::to_string(i) + ".db3");
    EXPECT_EQ(info.files[i].message_count, counts[i]);
    EXPECT_EQ(info.files[i].starting_time_ns, starts[i]);
  }
  EXPECT_EQ(info.files[3].duration_ns, 335'000'000);  // 5 ms .. 340 ms
  const auto all = ReadAll(dir);
  ASSERT_EQ(all.size(), 36U);
  EXPECT_EQ(CheckPayload(all[0].serialized), 0U);
  EXPECT_EQ(CheckPayload(all[1].serialized), 1000U);  // 5 ms, from the last file
  for (std::size_t i = 2; i < all.size(); ++i) {
    EXPECT_EQ(CheckPayload(all[i].serialized), i - 1);
    EXPECT_LE(all[i - 1].receive_time_ns, all[i].receive_time_ns);
  }
  // metadata.yaml agrees with the databases.
  const YAML::Node m = YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  EXPECT_EQ(m["message_count"].as<std::uint64_t>(), 36U);
  EXPECT_EQ(m["files"][3]["starting_time"]["nanoseconds_since_epoch"].as<std::int64_t>(), kT0 + 5'000'000);
  EXPECT_EQ(m["duration"]["nanoseconds"].as<std::int64_t>(), 340'000'000);
}

// ---- the metadata table ---------------------------------------------------------------------

TEST(BagWriterMetadataTable, NewestRowIsMetadataYamlWithoutItsRootKey) {
  ScratchDir scratch("mdtable");
  const std::string dir = scratch.Path("md");
  const std::string qos = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n";
  {
    BagWriter writer(Config(dir));
    writer.AddTopic(TopicInfo{"/svr/real/imu", "sensor_msgs/msg/Imu", "cdr", qos});
    writer.AddTopic(Imu("/svr/virtual/imu"));
    ASSERT_TRUE(writer.Write("/svr/real/imu", kT0, MakePayload(0, 64)));
    ASSERT_TRUE(writer.Write("/svr/virtual/imu", kT0 + 2'000'000, MakePayload(1, 64)));
    ASSERT_TRUE(writer.Write("/svr/real/imu", kT0 + 5'000'000, MakePayload(2, 64)));
    writer.Close();
  }
  const auto rows = MetadataRows(dir + "/md_0.db3");
  // One row when the file was opened, one at Close() (as rosbag2's writer does).
  ASSERT_EQ(rows.size(), 2U);
  for (const auto& [version, text] : rows) EXPECT_EQ(version, 5);
  const YAML::Node newest = YAML::Load(rows.back().second);
  const YAML::Node file = YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  ASSERT_TRUE(file.IsMap());
  EXPECT_EQ(YamlDifference(newest, file), "");
  // rosbag2 decodes the row as a BagMetadata map itself: version at the top, no root key.
  EXPECT_FALSE(newest["rosbag2_bagfile_information"]);
  EXPECT_EQ(newest["version"].as<int>(), 5);
  EXPECT_EQ(newest["message_count"].as<std::uint64_t>(), 3U);
  EXPECT_EQ(newest["topics_with_message_count"][0]["topic_metadata"]["offered_qos_profiles"].as<std::string>(), qos);

  // The row written when the file was opened: the bag before any topic or message.
  const YAML::Node opening = YAML::Load(rows.front().second);
  EXPECT_EQ(opening["version"].as<int>(), 5);
  EXPECT_EQ(opening["message_count"].as<std::uint64_t>(), 0U);
  EXPECT_EQ(opening["topics_with_message_count"].size(), 0U);
  EXPECT_EQ(opening["relative_file_paths"].as<std::vector<std::string>>(), std::vector<std::string>{"md_0.db3"});
  EXPECT_EQ(opening["files"][0]["message_count"].as<std::uint64_t>(), 0U);
}

TEST(BagWriterMetadataTable, EachSplitFileEndsWithTheBagAsItWasWhenTheFileWasClosed) {
  ScratchDir scratch("mdsplit");
  const std::string dir = scratch.Path("d");
  BagWriterConfig c = Config(dir);
  c.max_file_duration = std::chrono::milliseconds(100);
  {
    BagWriter writer(c);
    writer.AddTopic(Imu("/imu"));
    // 0, 10, ..., 340 ms: files of 10, 10, 10, 5 messages (as in SplitsByDuration...).
    for (int i = 0; i < 35; ++i) {
      ASSERT_TRUE(writer.Write("/imu", kT0 + i * 10'000'000LL, MakePayload(static_cast<std::uint64_t>(i), 100)));
    }
    writer.Close();
  }
  const YAML::Node final_md = YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  ASSERT_EQ(final_md["files"].size(), 4U);
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE("file " + std::to_string(i));
    const auto rows = MetadataRows(dir + "/d_" + std::to_string(i) + ".db3");
    ASSERT_EQ(rows.size(), 2U);  // opened, closed (split off, or Close() for the last)
    const YAML::Node opened = YAML::Load(rows.front().second);
    const YAML::Node closed = YAML::Load(rows.back().second);
    // Opened: files 0..i, this one still empty; closed: files 0..i as final, counts summed.
    ASSERT_EQ(opened["files"].size(), i + 1);
    EXPECT_EQ(opened["files"][i]["message_count"].as<std::uint64_t>(), 0U);
    EXPECT_EQ(opened["message_count"].as<std::uint64_t>(), 10U * i);
    ASSERT_EQ(closed["files"].size(), i + 1);
    std::uint64_t sum = 0;
    for (std::size_t j = 0; j <= i; ++j) {
      EXPECT_EQ(YamlDifference(closed["files"][j], final_md["files"][j]), "") << "entry " << j;
      sum += final_md["files"][j]["message_count"].as<std::uint64_t>();
    }
    EXPECT_EQ(closed["message_count"].as<std::uint64_t>(), sum);
    EXPECT_EQ(closed["topics_with_message_count"][0]["message_count"].as<std::uint64_t>(), sum);
    if (i == 3) EXPECT_EQ(YamlDifference(closed, final_md), "");
  }
}

// ---- refusals are counted -------------------------------------------------------------------

TEST(BagWriterQueue, RefusesAndCountsWritesBeyondTheMessageCapacity) {
  ScratchDir scratch("qfull");
  BagWriterConfig c = Config(scratch.Path("q"));
  c.flush_interval = std::chrono::seconds(30);  // the writer thread will not drain before Close()
  c.queue_capacity_messages = 4;
  BagWriter writer(c);
  writer.AddTopic(Imu("/imu"));
  std::vector<bool> accepted;
  for (int i = 0; i < 10; ++i) accepted.push_back(writer.Write("/imu", kT0 + i, MakePayload(static_cast<std::uint64_t>(i), 64)));
  EXPECT_EQ(accepted, (std::vector<bool>{true, true, true, true, false, false, false, false, false, false}));
  WriterStats s = writer.stats();
  EXPECT_EQ(s.dropped_queue_full, 6U);
  EXPECT_EQ(s.queue_depth, 4U);
  EXPECT_EQ(s.queue_high_water, 4U);
  EXPECT_EQ(s.messages_written, 0U);
  const auto t = std::chrono::steady_clock::now();
  writer.Close();  // wakes the writer thread at once
  EXPECT_LT(std::chrono::steady_clock::now() - t, std::chrono::seconds(5));
  s = writer.stats();
  EXPECT_EQ(s.messages_written, 4U);
  EXPECT_EQ(s.queue_depth, 0U);
  EXPECT_FALSE(writer.Write("/imu", kT0, MakePayload(99, 64))) << "Write after Close";
  EXPECT_EQ(writer.stats().dropped_queue_full, 7U);
}

TEST(BagWriterQueue, RefusesAndCountsWritesBeyondTheByteCapacity) {
  ScratchDir scratch("qbytes");
  BagWriterConfig c = Config(scratch.Path("q"));
  c.flush_interval = std::chrono::seconds(30);
  c.queue_capacity_bytes = 1000;
  BagWriter writer(c);
  writer.AddTopic(Imu("/imu"));
  EXPECT_TRUE(writer.Write("/imu", kT0, MakePayload(0, 400)));
  EXPECT_TRUE(writer.Write("/imu", kT0 + 1, MakePayload(1, 400)));
  EXPECT_FALSE(writer.Write("/imu", kT0 + 2, MakePayload(2, 400)));  // 1200 > 1000 bytes
  EXPECT_TRUE(writer.Write("/imu", kT0 + 3, MakePayload(3, 200)));   // exactly 1000
  EXPECT_EQ(writer.stats().dropped_queue_full, 1U);
  writer.Close();
  EXPECT_EQ(writer.stats().messages_written, 3U);
}

TEST(BagWriterQueue, RefusesAndCountsAnUnknownTopic) {
  ScratchDir scratch("unknown");
  const std::string dir = scratch.Path("u");
  {
    BagWriter writer(Config(dir));
    writer.AddTopic(Imu("/imu"));
    EXPECT_FALSE(writer.Write("/not/added", kT0, MakePayload(0, 64)));
    EXPECT_FALSE(writer.Write("/not/added", kT0 + 1, MakePayload(1, 64)));
    EXPECT_TRUE(writer.Write("/imu", kT0, MakePayload(2, 64)));
    writer.Close();
    const WriterStats s = writer.stats();
    ASSERT_EQ(s.topics.count("<unknown topic>"), 1U);
    EXPECT_EQ(s.topics.at("<unknown topic>").messages, 2U);
    EXPECT_EQ(s.topics.at("<unknown topic>").bytes, 128U);
    EXPECT_EQ(s.dropped_queue_full, 0U);
    EXPECT_EQ(s.messages_written, 1U);
  }
  EXPECT_EQ(BagReader(dir).Info().message_count, 1U);
}

// ---- configuration and construction errors --------------------------------------------------

TEST(BagWriterConfigValidate, NamesTheOffendingField) {
  auto error_of = [](auto mutate) {
    BagWriterConfig c;
    c.directory = "/tmp/x";
    mutate(c);
    try {
      c.Validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of([](BagWriterConfig&) {}), "no error");
  EXPECT_THAT(error_of([](BagWriterConfig& c) { c.directory.clear(); }), HasSubstr("BagWriterConfig.directory"));
  EXPECT_THAT(error_of([](BagWriterConfig& c) { c.file_stem = "a/b"; }), HasSubstr("BagWriterConfig.file_stem"));
  EXPECT_THAT(error_of([](BagWriterConfig& c) { c.flush_interval = std::chrono::milliseconds(0); }),
              HasSubstr("BagWriterConfig.flush_interval must be > 0 ms (got 0 ms)"));
  EXPECT_THAT(error_of([](BagWriterConfig& c) { c.queue_capacity_messages = 0; }),
              HasSubstr("BagWriterConfig.queue_capacity_messages"));
  EXPECT_THAT(error_of([](BagWriterConfig& c) { c.queue_capacity_bytes = 0; }),
              HasSubstr("BagWriterConfig.queue_capacity_bytes"));
  EXPECT_THAT(error_of([](BagWriterConfig& c) { c.max_file_duration = std::chrono::nanoseconds(-1); }),
              HasSubstr("BagWriterConfig.max_file_duration must be >= 0 ns (got -1 ns)"));
  EXPECT_THAT(error_of([](BagWriterConfig& c) { c.ros_distro.clear(); }), HasSubstr("BagWriterConfig.ros_distro"));
}

TEST(BagWriterConstruction, ThrowsOnInvalidConfig) {
  BagWriterConfig c;
  c.directory = "/tmp/never_created_svr_bag";
  c.queue_capacity_messages = 0;
  EXPECT_THROW(BagWriter{c}, std::invalid_argument);
  EXPECT_FALSE(fs::exists(c.directory));
}

TEST(BagWriterConstruction, RefusesAnExistingFolderNamingIt) {
  ScratchDir scratch("exists");
  const std::string dir = scratch.Path("already_here");
  fs::create_directory(dir);
  try {
    BagWriter writer(Config(dir));
    FAIL() << "an existing folder was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'" + dir + "'"));
    EXPECT_THAT(e.what(), HasSubstr("already exists"));
  }
  EXPECT_TRUE(fs::is_empty(dir)) << "nothing may be written into someone else's folder";
}

TEST(BagWriterConstruction, DefaultsTheFileStemToTheFolderName) {
  ScratchDir scratch("stem");
  const std::string dir = scratch.Path("my_run");
  { BagWriter writer(Config(dir + "/")); }
  EXPECT_TRUE(fs::exists(dir + "/my_run_0.db3"));
  EXPECT_TRUE(fs::exists(dir + "/metadata.yaml"));
}

}  // namespace
}  // namespace svr::bag
