#include "svr/bag/bag_writer.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>

#include "metadata_text.h"
#include "sqlite_util.h"
#include "svr/bag/bag_reader.h"

namespace svr::bag {

namespace fs = std::filesystem;

std::string OfferedQosYaml(bool reliable, bool transient_local) {
  // rmw's "infinite" durations, as `ros2 bag record` writes them.
  constexpr const char* kInfinite = "\n    sec: 2147483647\n    nsec: 4294967295";
  std::ostringstream yaml;
  yaml << "- history: 1\n  depth: 0\n  reliability: " << (reliable ? 1 : 2)
       << "\n  durability: " << (transient_local ? 1 : 2) << "\n  deadline:" << kInfinite << "\n  lifespan:" << kInfinite
       << "\n  liveliness: 1\n  liveliness_lease_duration:" << kInfinite
       << "\n  avoid_ros_namespace_conventions: false";
  return yaml.str();
}
using detail::Db;
using detail::Stmt;

namespace {

using detail::kSchemaVersion;  // rosbag2 sqlite3 schema 3: Humble writes it, Jazzy reads it
constexpr const char* kUnknownTopic = "<unknown topic>";

// The rosbag2 sqlite3 schema version 3 (rosbag2_storage_sqlite3 on Humble), column for column.
constexpr const char* kCreateSchema =
    "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
    "CREATE TABLE metadata(id INTEGER PRIMARY KEY, metadata_version INTEGER NOT NULL,"
    " metadata TEXT NOT NULL);"
    "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL,"
    " serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
    "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL,"
    " timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
    "CREATE INDEX timestamp_idx ON messages (timestamp ASC);";

std::string DefaultStem(const std::string& directory) {
  fs::path p(directory);
  if (p.filename().empty()) p = p.parent_path();  // "bag/" -> "bag"
  return p.filename().string();
}

void MergeStats(TopicStats& into, const TopicStats& from) {
  if (from.messages == 0) return;
  if (into.messages == 0) {
    into.first_ns = from.first_ns;
    into.last_ns = from.last_ns;
  } else {
    into.first_ns = std::min(into.first_ns, from.first_ns);
    into.last_ns = std::max(into.last_ns, from.last_ns);
  }
  into.messages += from.messages;
  into.bytes += from.bytes;
}

void Count(TopicStats& s, std::int64_t t_ns, std::size_t bytes) {
  MergeStats(s, TopicStats{1, bytes, t_ns, t_ns});
}

}  // namespace

void BagWriterConfig::Validate() const {
  auto fail = [](const std::string& msg) { throw std::invalid_argument("BagWriterConfig." + msg); };
  if (directory.empty()) fail("directory must not be empty");
  if (file_stem.find('/') != std::string::npos) {
    fail("file_stem must be a file name without '/' (got '" + file_stem + "')");
  }
  if (file_stem.empty() && DefaultStem(directory).empty()) {
    fail("file_stem is empty and directory '" + directory + "' has no name to default to");
  }
  if (flush_interval.count() <= 0) {
    fail("flush_interval must be > 0 ms (got " + std::to_string(flush_interval.count()) + " ms)");
  }
  if (queue_capacity_messages == 0) fail("queue_capacity_messages must be > 0 (got 0)");
  if (queue_capacity_bytes == 0) fail("queue_capacity_bytes must be > 0 (got 0)");
  if (max_file_duration.count() < 0) {
    fail("max_file_duration must be >= 0 ns (got " + std::to_string(max_file_duration.count()) + " ns)");
  }
  if (ros_distro.empty()) fail("ros_distro must not be empty");
}

struct BagWriter::Impl {
  struct Pending {
    std::size_t topic = 0;  // index into topics (topics.id - 1)
    std::int64_t t_ns = 0;
    std::vector<std::uint8_t> data;
  };

  /// One open .db3 file; owned by the writer thread once it runs.
  struct OpenFile {
    explicit OpenFile(const std::string& path) : db(path, SQLITE_OPEN_READWRITE) {
      // WAL: a commit appends to the -wal file and readers never block the writer. With WAL,
      // synchronous=NORMAL skips the fsync per commit but stays consistent: a committed
      // transaction survives a crash or SIGKILL of this process (it is in the OS page cache);
      // only a power loss / OS crash may lose the last transactions, never corrupt the file.
      db.Exec("PRAGMA journal_mode=WAL;");
      db.Exec("PRAGMA synchronous=NORMAL;");
      insert_message = std::make_unique<Stmt>(
          db, "INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?);");
      insert_topic = std::make_unique<Stmt>(
          db, "INSERT INTO topics (id, name, type, serialization_format, offered_qos_profiles) "
              "VALUES (?, ?, ?, ?, ?);");
      page_count = std::make_unique<Stmt>(db, "PRAGMA page_count;");
      Stmt ps(db, "PRAGMA page_size;");
      ps.Step();
      page_size = static_cast<std::uint64_t>(ps.Int64(0));
    }
    std::uint64_t SizeBytes() {
      page_count->Step();
      const auto pages = static_cast<std::uint64_t>(page_count->Int64(0));
      page_count->Reset();
      return pages * page_size;
    }
    void InsertTopic(std::size_t index, const TopicInfo& t) {
      insert_topic->BindInt64(1, static_cast<std::int64_t>(index + 1));
      insert_topic->BindText(2, t.name);
      insert_topic->BindText(3, t.type);
      insert_topic->BindText(4, t.serialization_format);
      insert_topic->BindText(5, t.offered_qos_profiles);
      insert_topic->Step();
      insert_topic->Reset();
    }

    Db db;  // declared first: destroyed after the statements
    std::unique_ptr<Stmt> insert_message;
    std::unique_ptr<Stmt> insert_topic;
    std::unique_ptr<Stmt> page_count;
    std::uint64_t page_size = 4096;
  };

  explicit Impl(BagWriterConfig c) : config(std::move(c)) {
    config.Validate();
    while (config.directory.size() > 1 && config.directory.back() == '/') config.directory.pop_back();
    stem = config.file_stem.empty() ? DefaultStem(config.directory) : config.file_stem;
    std::error_code ec;
    if (fs::exists(config.directory, ec)) {
      throw std::runtime_error("BagWriter: bag folder '" + config.directory + "' already exists");
    }
    const fs::path parent = fs::path(config.directory).parent_path();
    if (!parent.empty()) fs::create_directories(parent, ec);
    if (!fs::create_directory(config.directory, ec)) {
      throw std::runtime_error("BagWriter: cannot create bag folder '" + config.directory +
                               "': " + (ec ? ec.message() : std::string("already exists")));
    }
    OpenNextFile();
  }

  // ---- writer thread side -------------------------------------------------------------

  std::string FilePath(std::size_t n) const {
    return (fs::path(config.directory) / (stem + "_" + std::to_string(n) + ".db3")).string();
  }

  /// Creates "<stem>_<n>.db3" complete (schema, schema row, a first metadata row, all known
  /// topics) under a temporary name and renames it, so a crash never leaves a half-initialised
  /// .db3 behind. The first metadata row is the bag as known now, with this file still empty
  /// (what rosbag2 writes when it opens a file): a crashed file then still says which
  /// metadata version its QoS text follows.
  void OpenNextFile() {
    const std::string path = FilePath(files.size());
    const std::string tmp = path + ".tmp";
    BagInfo opening = WrittenInfo();
    opening.files.push_back(BagFileInfo{fs::path(path).filename().string(), 0, 0, 0});
    {
      Db db(tmp, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
      db.Exec("PRAGMA journal_mode=WAL;");  // persistent in the file header
      db.Exec("BEGIN;");
      db.Exec(kCreateSchema);
      Stmt schema(db, "INSERT INTO schema (schema_version, ros_distro) VALUES (?, ?);");
      schema.BindInt64(1, kSchemaVersion);
      schema.BindText(2, config.ros_distro);
      schema.Step();
      detail::InsertMetadataRow(db, opening);
      db.Exec("COMMIT;");
    }  // closing the last connection checkpoints and removes tmp-wal
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw std::runtime_error("BagWriter: cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
    file = std::make_unique<OpenFile>(path);
    if (!db_topics.empty()) {
      file->db.Exec("BEGIN;");
      for (std::size_t i = 0; i < db_topics.size(); ++i) file->InsertTopic(i, db_topics[i]);
      file->db.Exec("COMMIT;");
    }
    files.push_back(BagFileInfo{fs::path(path).filename().string(), 0, 0, 0});
    file_bytes = file->SizeBytes();
    std::lock_guard<std::mutex> lock(mu);
    stats.files = files.size();
  }

  bool SplitDue(std::int64_t t_ns) const {
    const BagFileInfo& f = files.back();
    if (f.message_count == 0) return false;  // never leave an empty file behind
    if (config.max_file_bytes > 0 && file_bytes >= config.max_file_bytes) return true;
    return config.max_file_duration.count() > 0 &&
           t_ns - f.starting_time_ns >= config.max_file_duration.count();
  }

  /// The last metadata row of the open file, when the writer closes (in its own transaction).
  void FinishFile() {
    file->db.Exec("BEGIN;");
    detail::InsertMetadataRow(file->db, WrittenInfo());
    Commit();
  }

  void Commit() {
    file->db.Exec("COMMIT;");
    std::lock_guard<std::mutex> lock(mu);
    ++stats.transactions;
  }

  /// One transaction for the whole batch (several if a split falls inside it).
  void Flush(std::deque<Pending>& batch, std::vector<TopicInfo>& new_topics) {
    if (batch.empty() && new_topics.empty()) return;
    std::map<std::size_t, TopicStats> committed;
    file->db.Exec("BEGIN;");
    for (auto& t : new_topics) {
      file->InsertTopic(db_topics.size(), t);
      db_topics.push_back(std::move(t));
      db_topic_messages.push_back(0);
    }
    for (const Pending& m : batch) {
      if (SplitDue(m.t_ns)) {
        detail::InsertMetadataRow(file->db, WrittenInfo());  // the closing file's final row
        Commit();
        file.reset();
        OpenNextFile();
        file->db.Exec("BEGIN;");
      }
      Stmt& ins = *file->insert_message;
      ins.BindInt64(1, static_cast<std::int64_t>(m.topic + 1));
      ins.BindInt64(2, m.t_ns);
      ins.BindBlob(3, m.data);
      ins.Step();
      ins.Reset();
      file_bytes = file->SizeBytes();

      BagFileInfo& f = files.back();
      if (f.message_count == 0) {
        f.starting_time_ns = m.t_ns;
        f.duration_ns = 0;
      } else {
        const std::int64_t first = std::min(f.starting_time_ns, m.t_ns);
        const std::int64_t last = std::max(f.starting_time_ns + f.duration_ns, m.t_ns);
        f.starting_time_ns = first;
        f.duration_ns = last - first;
      }
      ++f.message_count;
      ++db_topic_messages[m.topic];
      Count(committed[m.topic], m.t_ns, m.data.size());
    }
    Commit();
    std::lock_guard<std::mutex> lock(mu);
    for (const auto& [index, s] : committed) {
      MergeStats(stats.topics[db_topics[index].name], s);
      stats.messages_written += s.messages;
      stats.bytes_written += s.bytes;
    }
  }

  void Run() {
    auto next = std::chrono::steady_clock::now() + config.flush_interval;
    std::unique_lock<std::mutex> lock(mu);
    for (;;) {
      cv.wait_until(lock, next, [this] { return stop; });
      const bool last = stop;
      std::deque<Pending> batch;
      batch.swap(queue);
      queued_bytes = 0;
      std::vector<TopicInfo> new_topics(topics.begin() + static_cast<std::ptrdiff_t>(topics_handed),
                                        topics.end());
      topics_handed = topics.size();
      const bool skip = failed;
      lock.unlock();
      if (!skip) {
        try {
          Flush(batch, new_topics);
          if (last) FinishFile();
        } catch (const std::exception& e) {
          lock.lock();
          failed = true;
          error = e.what();
          lock.unlock();
        }
      }
      next = std::max(next + config.flush_interval, std::chrono::steady_clock::now());
      lock.lock();
      if (last) return;
    }
  }

  /// The bag as written so far (files, topics in the files, messages inserted, including those
  /// of a transaction still open): what the metadata rows and metadata.yaml state. Writer
  /// thread only. size_bytes is left 0 (metadata.yaml does not state it).
  BagInfo WrittenInfo() const {
    BagInfo info;
    info.files = files;
    bool any = false;
    std::int64_t first = 0;
    std::int64_t last = 0;
    for (const BagFileInfo& f : files) {
      info.message_count += f.message_count;
      if (f.message_count == 0) continue;
      first = any ? std::min(first, f.starting_time_ns) : f.starting_time_ns;
      last = any ? std::max(last, f.starting_time_ns + f.duration_ns) : f.starting_time_ns + f.duration_ns;
      any = true;
    }
    info.starting_time_ns = first;
    info.duration_ns = last - first;
    for (std::size_t i = 0; i < db_topics.size(); ++i) info.topics.emplace_back(db_topics[i], db_topic_messages[i]);
    return info;
  }

  BagWriterConfig config;
  std::string stem;

  // Guarded by mu.
  mutable std::mutex mu;
  std::condition_variable cv;
  std::deque<Pending> queue;
  std::size_t queued_bytes = 0;
  std::vector<TopicInfo> topics;                  // index = topics.id - 1
  std::map<std::string, std::size_t> topic_index;
  std::size_t topics_handed = 0;                  // topics already given to the writer thread
  WriterStats stats;
  bool stop = false;
  bool closed = false;
  bool failed = false;
  std::string error;

  // Writer thread only (the constructor before it starts, Close() after it joined).
  std::unique_ptr<OpenFile> file;
  std::vector<TopicInfo> db_topics;  // in every open file's topics table
  std::vector<std::uint64_t> db_topic_messages;  // per db_topics entry: messages inserted into any file
  std::vector<BagFileInfo> files;
  std::uint64_t file_bytes = 0;

  std::thread thread;
};

BagWriter::BagWriter(BagWriterConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {
  impl_->thread = std::thread([this] { impl_->Run(); });
}

BagWriter::~BagWriter() {
  try {
    Close();
  } catch (...) {
    // A destructor cannot report; call Close() explicitly to see write errors.
  }
}

void BagWriter::AddTopic(const TopicInfo& topic) {
  if (topic.name.empty()) throw std::invalid_argument("BagWriter::AddTopic: topic name is empty");
  if (topic.type.empty()) {
    throw std::invalid_argument("BagWriter::AddTopic: topic '" + topic.name + "' has an empty type");
  }
  std::lock_guard<std::mutex> lock(impl_->mu);
  const auto it = impl_->topic_index.find(topic.name);
  if (it != impl_->topic_index.end()) {
    const TopicInfo& known = impl_->topics[it->second];
    if (known.type != topic.type || known.serialization_format != topic.serialization_format) {
      throw std::invalid_argument("BagWriter::AddTopic: topic '" + topic.name + "' was added as '" +
                                  known.type + "' (" + known.serialization_format + "), now as '" +
                                  topic.type + "' (" + topic.serialization_format + ")");
    }
    return;  // same topic again: the first TopicInfo (and its QoS) stays
  }
  impl_->topic_index.emplace(topic.name, impl_->topics.size());
  impl_->topics.push_back(topic);
}

bool BagWriter::Write(const std::string& topic, std::int64_t receive_time_ns,
                      std::vector<std::uint8_t> serialized) {
  Impl& d = *impl_;
  std::lock_guard<std::mutex> lock(d.mu);
  const auto it = d.topic_index.find(topic);
  if (it == d.topic_index.end()) {
    Count(d.stats.topics[kUnknownTopic], receive_time_ns, serialized.size());
    return false;
  }
  if (d.closed || d.failed || d.queue.size() >= d.config.queue_capacity_messages ||
      serialized.size() > d.config.queue_capacity_bytes - d.queued_bytes) {
    ++d.stats.dropped_queue_full;
    return false;
  }
  d.queued_bytes += serialized.size();
  d.queue.push_back(Impl::Pending{it->second, receive_time_ns, std::move(serialized)});
  d.stats.queue_high_water = std::max(d.stats.queue_high_water, d.queue.size());
  return true;
}

void BagWriter::Close() {
  Impl& d = *impl_;
  {
    std::lock_guard<std::mutex> lock(d.mu);
    if (d.closed) return;
    d.closed = true;
    d.stop = true;
  }
  d.cv.notify_all();
  if (d.thread.joinable()) d.thread.join();
  d.file.reset();  // the last connection checkpoints the WAL into the .db3 and removes it
  if (d.failed) {
    throw std::runtime_error("BagWriter: writing '" + d.config.directory + "' failed: " + d.error +
                             " (metadata.yaml not written; run Reindex)");
  }
  WriteMetadata(d.config.directory, d.WrittenInfo());  // the same info as the last file's last metadata row
}

WriterStats BagWriter::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mu);
  WriterStats s = impl_->stats;
  s.queue_depth = impl_->queue.size();
  return s;
}

const std::string& BagWriter::directory() const { return impl_->config.directory; }

}  // namespace svr::bag
