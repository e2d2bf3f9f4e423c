// metadata.yaml (rosbag2 metadata version 5) and Reindex.

#include <fcntl.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include "sqlite_util.h"
#include "svr/recorder/bag_reader.h"

namespace svr::recorder {

namespace fs = std::filesystem;

namespace {

// Version 5 is the newest layout both Humble (reads <= 5) and Jazzy read. It adds `files`
// to version 4; `custom_data` (6), `type_description_hash` (7) and `ros_distro` (8) are later.
constexpr int kMetadataVersion = 5;

void EmitDuration(YAML::Emitter& out, std::int64_t ns) {
  out << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value << ns << YAML::EndMap;
}
void EmitTime(YAML::Emitter& out, std::int64_t ns) {
  out << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch" << YAML::Value << ns << YAML::EndMap;
}

[[noreturn]] void FailErrno(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}

}  // namespace

void WriteMetadata(const std::string& bag_directory, const BagInfo& info) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "version" << YAML::Value << kMetadataVersion;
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
  out << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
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
  for (const auto& f : files) {
    detail::Db db(f.string(), SQLITE_OPEN_READWRITE);
    db.Exec("PRAGMA wal_checkpoint(TRUNCATE);");
  }
  WriteMetadata(bag_directory, info);
  return info;
}

}  // namespace svr::recorder
