#include "svr/bag/bag_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <sqlite3.h>

#include "metadata_test_util.h"
#include "bag_test_util.h"

namespace svr::bag {
namespace {

using test::CheckPayload;
using test::MakePayload;
using test::MetadataRows;
using test::YamlDifference;
using test::ScratchDir;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000;

/// Three topics, 30 messages each, 90 messages at 1 ms steps, split every 25 ms -> 4 files.
std::string WriteSplitBag(const ScratchDir& scratch) {
  BagWriterConfig c;
  c.directory = scratch.Path("bag");
  c.flush_interval = std::chrono::milliseconds(10);
  c.max_file_duration = std::chrono::milliseconds(25);
  BagWriter writer(c);
  for (const char* t : {"/a", "/b", "/c"}) writer.AddTopic(TopicInfo{t, "sensor_msgs/msg/Imu", "cdr", ""});
  for (int i = 0; i < 90; ++i) {
    const char* topic = i % 3 == 0 ? "/a" : (i % 3 == 1 ? "/b" : "/c");
    EXPECT_TRUE(writer.Write(topic, kT0 + i * 1'000'000LL, MakePayload(static_cast<std::uint64_t>(i), 50)));
  }
  writer.Close();
  return c.directory;
}

std::string ErrorOf(const std::string& path) {
  try {
    BagReader reader(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(BagReaderOpen, NamesAMissingPath) {
  EXPECT_THAT(ErrorOf("/nonexistent/svr_bag"), HasSubstr("'/nonexistent/svr_bag' does not exist"));
}

TEST(BagReaderOpen, NamesAFolderWithoutDatabases) {
  ScratchDir scratch("empty");
  const std::string dir = scratch.Path("empty_bag");
  fs::create_directory(dir);
  EXPECT_THAT(ErrorOf(dir), HasSubstr("no .db3 file in '" + dir + "'"));
  EXPECT_THROW(Reindex(dir), std::runtime_error);
}

TEST(BagReaderOpen, NamesAForeignFile) {
  ScratchDir scratch("foreign");
  const std::string dir = scratch.Path("f");
  fs::create_directory(dir);
  std::ofstream(dir + "/notes_0.db3") << "this is not a database, but long enough to have a header.......................................................";
  const std::string err = ErrorOf(dir);
  EXPECT_THAT(err, HasSubstr(dir + "/notes_0.db3"));
  EXPECT_THAT(err, HasSubstr("not a database"));  // sqlite3_errmsg
}

TEST(BagReaderRead, ReadsOneDatabaseFileOnItsOwn) {
  ScratchDir scratch("single");
  const std::string dir = WriteSplitBag(scratch);
  BagReader reader(dir + "/bag_1.db3");
  const BagInfo info = reader.Info();
  ASSERT_EQ(info.files.size(), 1U);
  EXPECT_EQ(info.files[0].relative_path, "bag_1.db3");
  EXPECT_EQ(info.message_count, info.files[0].message_count);
  std::uint64_t n = 0;
  while (auto m = reader.ReadNext()) {
    EXPECT_TRUE(CheckPayload(m->serialized).has_value());
    ++n;
  }
  EXPECT_EQ(n, info.message_count);
}

TEST(BagReaderRead, FiltersTopicsAcrossSplitFiles) {
  ScratchDir scratch("filter");
  const std::string dir = WriteSplitBag(scratch);
  BagReader reader(dir);
  ASSERT_EQ(reader.Info().files.size(), 4U);  // 0-24, 25-49, 50-74, 75-89 ms
  reader.SetTopicFilter({"/b", "/c"});
  std::uint64_t expected = 1;
  while (auto m = reader.ReadNext()) {
    ASSERT_NE(m->topic, "/a");
    EXPECT_EQ(CheckPayload(m->serialized), expected);
    expected += expected % 3 == 1 ? 1 : 2;  // 1, 2, 4, 5, 7, ...
  }
  EXPECT_EQ(expected, 91U);
}

TEST(BagReaderInfo, CountsPerTopicFromTheDatabases) {
  ScratchDir scratch("info");
  const std::string dir = WriteSplitBag(scratch);
  fs::remove(dir + "/metadata.yaml");  // Info() must not need it
  const BagInfo info = BagReader(dir).Info();
  EXPECT_EQ(info.message_count, 90U);
  ASSERT_EQ(info.topics.size(), 3U);
  for (const auto& [topic, count] : info.topics) {
    EXPECT_EQ(count, 30U) << topic.name;
    EXPECT_EQ(topic.type, "sensor_msgs/msg/Imu");
  }
  EXPECT_EQ(info.starting_time_ns, kT0);
  EXPECT_EQ(info.duration_ns, 89'000'000);
  EXPECT_GT(info.size_bytes, 0U);
}

TEST(Reindex, RebuildsTheMetadataTheWriterWrote) {
  ScratchDir scratch("reindex");
  const std::string dir = WriteSplitBag(scratch);
  const std::string written = YAML::Dump(YAML::LoadFile(dir + "/metadata.yaml"));
  fs::remove(dir + "/metadata.yaml");
  const BagInfo info = Reindex(dir);
  EXPECT_EQ(info.message_count, 90U);
  EXPECT_EQ(YAML::Dump(YAML::LoadFile(dir + "/metadata.yaml")), written);
}

/// Runs @p sql on @p db3 (read-write), failing the test with SQLite's message.
void Exec(const std::string& db3, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db3.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr), SQLITE_OK) << db3;
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  EXPECT_EQ(rc, SQLITE_OK) << sql << ": " << (error != nullptr ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

TEST(Reindex, GivesEveryFileTheRebuiltMetadataAsItsNewestRow) {
  ScratchDir scratch("reindex_rows");
  const std::string dir = WriteSplitBag(scratch);
  // As a killed writer leaves a bag: no metadata.yaml, no closing rows (here: none at all).
  fs::remove(dir + "/metadata.yaml");
  const auto files = BagReader(dir).Info().files;
  ASSERT_EQ(files.size(), 4U);
  for (const auto& f : files) {
    Exec(dir + "/" + f.relative_path, "DELETE FROM metadata;");
    ASSERT_TRUE(MetadataRows(dir + "/" + f.relative_path).empty());
  }
  Reindex(dir);
  const YAML::Node rebuilt = YAML::LoadFile(dir + "/metadata.yaml")["rosbag2_bagfile_information"];
  ASSERT_TRUE(rebuilt.IsMap());
  for (const auto& f : files) {
    SCOPED_TRACE(f.relative_path);
    const auto rows = MetadataRows(dir + "/" + f.relative_path);
    ASSERT_EQ(rows.size(), 1U);
    EXPECT_EQ(rows.back().first, 5);
    EXPECT_EQ(YamlDifference(YAML::Load(rows.back().second), rebuilt), "");
  }
  // Reindexing again appends another row; the newest one still equals metadata.yaml.
  Reindex(dir);
  const auto rows = MetadataRows(dir + "/" + files.back().relative_path);
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(YamlDifference(YAML::Load(rows.back().second), rebuilt), "");
}

TEST(Reindex, LeavesTheMetadataTableOfAnotherSchemaVersionAlone) {
  // A Jazzy bag (schema 4): its topics' QoS text follows metadata version 9, which a version 5
  // row would make rosbag2 misread. Reindex rebuilds metadata.yaml but adds no row.
  ScratchDir scratch("reindex_schema4");
  const std::string dir = scratch.Path("jazzy");
  fs::create_directories(dir);
  const std::string db3 = dir + "/jazzy_0.db3";
  Exec(db3,
       "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
       "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL, metadata TEXT NOT NULL);"
       "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
       " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL, type_description_hash TEXT NOT NULL);"
       "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, encoding TEXT NOT NULL,"
       " encoded_message_definition TEXT NOT NULL, type_description_hash TEXT NOT NULL);"
       "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL,"
       " data BLOB NOT NULL);"
       "INSERT INTO schema VALUES (4, 'jazzy');"
       "INSERT INTO metadata (metadata_version, metadata) VALUES (9, 'written by rosbag2');"
       "INSERT INTO topics VALUES (1, '/imu', 'sensor_msgs/msg/Imu', 'cdr', '- reliability: reliable', '');"
       "INSERT INTO messages (topic_id, timestamp, data) VALUES (1, 1700000000000000000, x'00010000');");
  const BagInfo info = Reindex(dir);
  EXPECT_EQ(info.message_count, 1U);
  EXPECT_TRUE(fs::exists(dir + "/metadata.yaml"));
  const auto rows = MetadataRows(db3);
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_EQ(rows[0], (std::pair<int, std::string>{9, "written by rosbag2"}));
}

}  // namespace
}  // namespace svr::bag
