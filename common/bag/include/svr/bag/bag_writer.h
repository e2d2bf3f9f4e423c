#pragma once

// Writes rosbag2 bags (SQLite3 storage, schema version 3, metadata version 5) that ROS 2
// Humble and Jazzy read. No DDS here: the recorder node hands it serialized messages.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace svr::bag {

/// A topic as rosbag2 stores it (`topics` table and metadata.yaml).
struct TopicInfo {
  std::string name;                        ///< ROS 2 name, "/svr/real/imu"
  std::string type;                        ///< ROS 2 type, "sensor_msgs/msg/Imu"
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;        ///< rosbag2's YAML list of the writers' QoS ("" = none known)
};

/// rosbag2's `offered_qos_profiles` YAML for one writer with these properties (Humble
/// layout; the enum values are rmw's: reliability 1 reliable / 2 best effort, durability
/// 1 transient local / 2 volatile, history 1 keep last).
std::string OfferedQosYaml(bool reliable, bool transient_local);

struct BagWriterConfig {
  std::string directory;  ///< the bag folder; must not exist yet (it is created; a trailing '/' is dropped)
  std::string file_stem;  ///< "<stem>_<n>.db3"; default: the folder's name
  /// Messages are committed in one transaction at least this often; a crash loses at most
  /// the messages of the last interval.
  std::chrono::milliseconds flush_interval{100};
  /// Messages waiting for the writer thread; beyond this Write() refuses and counts a drop.
  std::size_t queue_capacity_messages = 20000;
  /// Bytes waiting for the writer thread (the other bound of the queue).
  std::size_t queue_capacity_bytes = 512U * 1024U * 1024U;
  /// Split when a file exceeds this (checked before each message, so a file ends at most one
  /// message beyond it); 0 = never.
  std::uint64_t max_file_bytes = 0;
  /// Split before a message received this long after the file's earliest message; 0 = never.
  std::chrono::nanoseconds max_file_duration{0};
  std::string ros_distro = "humble";               ///< written to the `schema` table

  /// @throws std::invalid_argument naming the field.
  void Validate() const;
};

struct TopicStats {
  std::uint64_t messages = 0;
  std::uint64_t bytes = 0;
  std::int64_t first_ns = 0;  ///< smallest receive time
  std::int64_t last_ns = 0;   ///< largest receive time
};

struct WriterStats {
  std::uint64_t messages_written = 0;   ///< committed to a file
  std::uint64_t bytes_written = 0;      ///< message payload bytes committed
  std::uint64_t dropped_queue_full = 0; ///< refused by Write() (queue full, or after Close()): never silent
  std::uint64_t transactions = 0;
  std::size_t files = 0;
  std::size_t queue_depth = 0;          ///< messages waiting now
  std::size_t queue_high_water = 0;     ///< most messages ever waiting
  /// Committed, per topic name; the entry "<unknown topic>" counts Write()s refused because their
  /// topic was never added.
  std::map<std::string, TopicStats> topics;
};

/// Thread-safe: AddTopic and Write may be called from any thread (DDS callbacks); one writer
/// thread owns the database and commits a transaction every flush_interval (WAL journal).
/// metadata.yaml is written at Close() (and by Reindex() after a crash). Like rosbag2 (Iron and
/// later), each .db3 file's `metadata` table gets a row (metadata_version 5, the metadata.yaml
/// map without its `rosbag2_bagfile_information` key) when the file is opened, when it is split
/// off and at Close(); the newest row of the last file equals metadata.yaml.
class BagWriter {
 public:
  /// Creates the folder and the first .db3 file.
  /// @throws std::invalid_argument from BagWriterConfig::Validate().
  /// @throws std::runtime_error naming the path if either cannot be created (or the folder exists).
  explicit BagWriter(BagWriterConfig config);
  ~BagWriter();  ///< Close()s, swallowing its error: call Close() to see it
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Registers a topic (idempotent for an identical TopicInfo; a topic seen again with another
  /// type throws std::invalid_argument; with the same type but other QoS the first TopicInfo
  /// stays). Topics may be added at any time; they go into every file from the next flush on.
  void AddTopic(const TopicInfo& topic);

  /// Queues one message: @p serialized is the CDR payload with its 4-byte encapsulation
  /// header, exactly as received. Never blocks.
  /// @return false if the queue is full (the message is dropped and counted) or the topic
  ///         was not added (counted as well, under the name "<unknown topic>" in stats().topics).
  bool Write(const std::string& topic, std::int64_t receive_time_ns, std::vector<std::uint8_t> serialized);

  /// Commits everything queued, writes the last metadata row and metadata.yaml, closes the
  /// files. Idempotent.
  /// @throws std::runtime_error if the writer thread failed (e.g. disk full): the message
  ///         names the file and sqlite3_errmsg(); metadata.yaml is then not written (Reindex).
  void Close();

  WriterStats stats() const;
  const std::string& directory() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::bag
