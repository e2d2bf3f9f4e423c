#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "svr/bag/bag_writer.h"

namespace svr::bag {

struct BagMessage {
  std::string topic;
  std::int64_t receive_time_ns = 0;
  std::vector<std::uint8_t> serialized;  ///< CDR with encapsulation header
};

/// Per-file and whole-bag facts, as metadata.yaml states them.
struct BagFileInfo {
  std::string relative_path;  ///< "<stem>_0.db3"
  std::int64_t starting_time_ns = 0;
  std::int64_t duration_ns = 0;
  std::uint64_t message_count = 0;
};

struct BagInfo {
  std::string storage_identifier = "sqlite3";
  std::int64_t starting_time_ns = 0;
  std::int64_t duration_ns = 0;
  std::uint64_t message_count = 0;
  std::vector<std::pair<TopicInfo, std::uint64_t>> topics;  ///< with message counts
  std::vector<BagFileInfo> files;
  std::uint64_t size_bytes = 0;  ///< of the .db3 files on disk
};

/// Reads a bag folder (metadata.yaml + .db3 files) or a single .db3 file, in receive-time
/// order across split files. Works on bags written by ROS 2's `ros2 bag record` too.
class BagReader {
 public:
  /// @throws std::runtime_error naming the path for a missing, unreadable or foreign file.
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(BagReader&&) noexcept;

  /// From the databases (not metadata.yaml, which a crash may have left absent or stale).
  BagInfo Info() const;
  /// The size of each topic's largest message, bytes, by topic name (topics without messages
  /// are absent). Scans the messages tables without reading the payloads.
  std::map<std::string, std::uint64_t> LargestMessageBytes() const;
  /// Restricts ReadNext() to these topic names (empty = all).
  void SetTopicFilter(std::vector<std::string> topics);
  /// The next message in time order, or nullopt at the end.
  std::optional<BagMessage> ReadNext();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes metadata.yaml (rosbag2 metadata version 5) for @p info into @p bag_directory.
void WriteMetadata(const std::string& bag_directory, const BagInfo& info);

/// Rebuilds metadata.yaml from the .db3 files in @p bag_directory (`svr bag reindex`), e.g.
/// after the recorder was killed, and appends the same metadata as the newest row of the
/// `metadata` table of every file of schema version 3 (ours and Humble's; a file of another
/// schema keeps its table as it is). Folds each file's -wal into it. Returns what it wrote.
/// @throws std::runtime_error if the folder holds no readable .db3 file.
BagInfo Reindex(const std::string& bag_directory);

}  // namespace svr::bag
