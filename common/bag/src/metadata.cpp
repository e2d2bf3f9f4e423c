// metadata.yaml and the `metadata` table rows (rosbag2 metadata version 5), and Reindex.

#include <fcntl.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include "metadata_text.h"
#include "sqlite_util.h"
#include "svr/bag/bag_reader.h"

namespace svr::bag {

namespace fs = std::filesystem;

namespace {

void EmitDuration(YAML::Emitter& out, std::int64_t ns) {
  out << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value << ns << YAML::EndMap;
}
void EmitTime(YAML::Emitter& out, std::int64_t ns) {
  out << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch" << YAML::Value << ns << YAML::EndMap;
}

[[noreturn]] void FailErrno(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}

/// The BagMetadata map (rosbag2's YAML::convert<BagMetadata>::encode, version 5 fields).
void EmitBagMetadata(YAML::Emitter& out, const BagInfo& info) {
  out << YAML::BeginMap;
  out << YAML::Key << "version" << YAML::Value << detail::kMetadataVersion;
  out << YAML::Key << "storage_identifier" << YAML::Value << info.storage_identifier;
  out << YAML::Key << "duration" << YAML::Value;
  EmitDuration(out, info.duration_ns);
  out << YAML::Key << "starting_time" << YAML::Value;
  EmitTime(out, info.starting_time_ns);
  out << YAML::Key << "message_count" << YAML::Value << info.message_count;
  out << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
  for (const auto& [topic, count] : info.topics) {
    out << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << topic.name;
    out << YAML::Key << "type" << YAML::Value << topic.type;
    out << YAML::Key << "serialization_format" << YAML::Value << topic.serialization_format;
    out << YAML::Key << "offered_qos_profiles" << YAML::Value << topic.offered_qos_profiles;
    out << YAML::EndMap;
    out << YAML::Key << "message_count" << YAML::Value << count << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "compression_format" << YAML::Value << "";
  out << YAML::Key << "compression_mode" << YAML::Value << "";
  out << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : info.files) out << f.relative_path;
  out << YAML::EndSeq;
  out << YAML::Key << "files" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : info.files) {
    out << YAML::BeginMap;
    out << YAML::Key << "path" << YAML::Value << f.relative_path;
    out << YAML::Key << "starting_time" << YAML::Value;
    EmitTime(out, f.starting_time_ns);
    out << YAML::Key << "duration" << YAML::Value;
    EmitDuration(out, f.duration_ns);
    out << YAML::Key << "message_count" << YAML::Value << f.message_count;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
}

bool HasTable(const detail::Db& db, const std::string& table) {
  detail::Stmt s(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?;");
  s.BindText(1, table);
  return s.Step();
}

/// The `schema` table's version; -1 if the file has none (written before rosbag2 0.15.4).
int SchemaVersion(const detail::Db& db) {
  if (!HasTable(db, "schema")) return -1;
  detail::Stmt s(db, "SELECT schema_version FROM schema;");
  return s.Step() ? static_cast<int>(s.Int64(0)) : -1;
}

}  // namespace

namespace detail {

std::string BagMetadataYaml(const BagInfo& info) {
  YAML::Emitter out;
  EmitBagMetadata(out, info);
  if (!out.good()) throw std::runtime_error("BagMetadataYaml: YAML emitter failed: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

void InsertMetadataRow(const Db& db, const BagInfo& info) {
  const std::string text = BagMetadataYaml(info);
  Stmt insert(db, "INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?);");
  insert.BindInt64(1, kMetadataVersion);
  insert.BindText(2, text);
  insert.Step();
}

}  // namespace detail

void WriteMetadata(const std::string& bag_directory, const BagInfo& info) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value;
  EmitBagMetadata(out, info);
  out << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("WriteMetadata: YAML emitter failed: " + out.GetLastError());

  // Atomic replace: a reader sees the old metadata.yaml or the new one, never half a file.
  const std::string path = (fs::path(bag_directory) / "metadata.yaml").string();
  const std::string tmp = path + ".tmp";
  std::string text = out.c_str();
  text += '\n';
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) FailErrno("WriteMetadata: cannot create", tmp);
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      ::close(fd);
      FailErrno("WriteMetadata: cannot write", tmp);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) FailErrno("WriteMetadata: cannot flush", tmp);
  if (::rename(tmp.c_str(), path.c_str()) != 0) FailErrno("WriteMetadata: cannot rename to", path);
}

BagInfo Reindex(const std::string& bag_directory) {
  std::error_code ec;
  if (!fs::is_directory(bag_directory, ec)) {
    throw std::runtime_error("Reindex: '" + bag_directory + "' is not a folder");
  }
  const auto files = detail::ListDbFiles(bag_directory);
  if (files.empty()) throw std::runtime_error("Reindex: no .db3 file in '" + bag_directory + "'");
  const BagInfo info = BagReader(bag_directory).Info();  // reads a crashed writer's -wal too
  // Fold the -wal files into the .db3 files, so that the .db3 files alone hold every committed
  // message and can be copied without their -wal. Done after the read-only reader is gone: the
  // last connection, if read-write, removes the emptied -wal and -shm files when it closes.
  // Each file of our schema also gets the rebuilt metadata as its newest `metadata` row, as a
  // closed writer leaves it; a file of another schema (a Jazzy bag: schema 4, its QoS text
  // possibly of a later metadata version) is left as it is.
  for (const auto& f : files) {
    detail::Db db(f.string(), SQLITE_OPEN_READWRITE);
    if (SchemaVersion(db) == detail::kSchemaVersion && HasTable(db, "metadata")) {
      db.Exec("BEGIN;");
      detail::InsertMetadataRow(db, info);
      db.Exec("COMMIT;");
    }
    db.Exec("PRAGMA wal_checkpoint(TRUNCATE);");
  }
  WriteMetadata(bag_directory, info);
  return info;
}

}  // namespace svr::bag
