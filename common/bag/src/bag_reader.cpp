#include "svr/bag/bag_reader.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <queue>
#include <set>
#include <stdexcept>
#include <system_error>
#include <tuple>
#include <utility>

#include "sqlite_util.h"

namespace svr::bag {

namespace fs = std::filesystem;
using detail::Db;
using detail::Stmt;

namespace {

bool TableExists(const Db& db, const std::string& table) {
  Stmt s(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?;");
  s.BindText(1, table);
  return s.Step();
}

bool ColumnExists(const Db& db, const std::string& table, const std::string& column) {
  Stmt s(db, "PRAGMA table_info(" + table + ");");
  while (s.Step()) {
    if (s.Text(1) == column) return true;
  }
  return false;
}

}  // namespace

struct BagReader::Impl {
  struct File {
    std::string path;
    std::unique_ptr<Db> db;
    std::unique_ptr<Stmt> cursor;              // on the row at the heap's head for this file
    std::map<std::int64_t, std::string> topic_names;  // topics.id -> name
  };
  // (timestamp, file index, messages.id): the merge key; ties go to the earlier file.
  using Head = std::tuple<std::int64_t, std::size_t, std::int64_t>;

  void Open(const fs::path& p) {
    File f;
    f.path = p.string();
    f.db = std::make_unique<Db>(f.path, SQLITE_OPEN_READONLY);
    // The first query also detects files that are not SQLite databases at all.
    if (!TableExists(*f.db, "messages") || !TableExists(*f.db, "topics")) {
      throw std::runtime_error("BagReader: '" + f.path +
                               "' is not a rosbag2 sqlite3 file (no 'messages'/'topics' table)");
    }
    const bool has_qos = ColumnExists(*f.db, "topics", "offered_qos_profiles");
    Stmt t(*f.db, std::string("SELECT id, name, type, serialization_format") +
                      (has_qos ? ", offered_qos_profiles" : "") + " FROM topics ORDER BY id;");
    while (t.Step()) {
      TopicInfo info{t.Text(1), t.Text(2), t.Text(3), has_qos ? t.Text(4) : std::string()};
      f.topic_names[t.Int64(0)] = info.name;
      if (topic_index.count(info.name) == 0) {
        topic_index[info.name] = topics.size();
        topics.push_back(std::move(info));
      }
    }
    f.cursor = std::make_unique<Stmt>(
        *f.db, "SELECT timestamp, id, topic_id, data FROM messages ORDER BY timestamp, id;");
    const std::size_t index = files.size();
    files.push_back(std::move(f));
    Advance(index);
  }

  void Advance(std::size_t index) {
    Stmt& c = *files[index].cursor;
    if (c.Step()) heads.emplace(c.Int64(0), index, c.Int64(1));
  }

  std::vector<File> files;
  std::vector<TopicInfo> topics;
  std::map<std::string, std::size_t> topic_index;
  std::set<std::string> filter;
  std::priority_queue<Head, std::vector<Head>, std::greater<Head>> heads;
};

BagReader::BagReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  const fs::path p(path);
  if (!fs::exists(p, ec)) throw std::runtime_error("BagReader: '" + path + "' does not exist");
  std::vector<fs::path> files;
  if (fs::is_directory(p, ec)) {
    try {
      files = detail::ListDbFiles(p);
    } catch (const fs::filesystem_error& e) {
      throw std::runtime_error("BagReader: cannot list '" + path + "': " + e.what());
    }
    if (files.empty()) throw std::runtime_error("BagReader: no .db3 file in '" + path + "'");
  } else {
    files.push_back(p);
  }
  for (const auto& f : files) impl_->Open(f);
}

BagReader::~BagReader() = default;
BagReader::BagReader(BagReader&&) noexcept = default;

BagInfo BagReader::Info() const {
  BagInfo info;
  std::vector<std::uint64_t> counts(impl_->topics.size(), 0);
  bool any = false;
  std::int64_t first = 0;
  std::int64_t last = 0;
  for (const auto& f : impl_->files) {
    BagFileInfo fi;
    fi.relative_path = fs::path(f.path).filename().string();
    Stmt s(*f.db, "SELECT COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages;");
    s.Step();
    fi.message_count = static_cast<std::uint64_t>(s.Int64(0));
    if (fi.message_count > 0) {
      fi.starting_time_ns = s.Int64(1);
      fi.duration_ns = s.Int64(2) - s.Int64(1);
      first = any ? std::min(first, s.Int64(1)) : s.Int64(1);
      last = any ? std::max(last, s.Int64(2)) : s.Int64(2);
      any = true;
    }
    Stmt per_topic(*f.db, "SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id;");
    while (per_topic.Step()) {
      const auto name = f.topic_names.find(per_topic.Int64(0));
      if (name == f.topic_names.end()) continue;  // a message without a topic row: not counted
      counts[impl_->topic_index.at(name->second)] += static_cast<std::uint64_t>(per_topic.Int64(1));
    }
    info.message_count += fi.message_count;
    std::error_code ec;
    const auto size = fs::file_size(f.path, ec);
    if (!ec) info.size_bytes += size;
    info.files.push_back(std::move(fi));
  }
  info.starting_time_ns = first;
  info.duration_ns = last - first;
  for (std::size_t i = 0; i < impl_->topics.size(); ++i) info.topics.emplace_back(impl_->topics[i], counts[i]);
  return info;
}

std::map<std::string, std::uint64_t> BagReader::LargestMessageBytes() const {
  std::map<std::string, std::uint64_t> largest;
  for (const auto& f : impl_->files) {
    // length() of a BLOB comes from the record header: the payload is not loaded.
    Stmt s(*f.db, "SELECT topic_id, MAX(length(data)) FROM messages GROUP BY topic_id;");
    while (s.Step()) {
      const auto name = f.topic_names.find(s.Int64(0));
      if (name == f.topic_names.end()) continue;
      std::uint64_t& bytes = largest[name->second];
      bytes = std::max(bytes, static_cast<std::uint64_t>(s.Int64(1)));
    }
  }
  return largest;
}

void BagReader::SetTopicFilter(std::vector<std::string> topics) {
  impl_->filter = std::set<std::string>(std::make_move_iterator(topics.begin()),
                                        std::make_move_iterator(topics.end()));
}

std::optional<BagMessage> BagReader::ReadNext() {
  Impl& d = *impl_;
  while (!d.heads.empty()) {
    const auto [t_ns, index, id] = d.heads.top();
    (void)id;
    d.heads.pop();
    Impl::File& f = d.files[index];
    Stmt& c = *f.cursor;
    const auto name = f.topic_names.find(c.Int64(2));
    const bool wanted = name != f.topic_names.end() && (d.filter.empty() || d.filter.count(name->second) > 0);
    std::optional<BagMessage> out;
    if (wanted) out = BagMessage{name->second, t_ns, c.Blob(3)};
    d.Advance(index);
    if (out) return out;
  }
  return std::nullopt;
}

}  // namespace svr::bag
