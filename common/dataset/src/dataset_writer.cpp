#include "svr/dataset/dataset_writer.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "svr/base/hash.h"
#include "svr_msgs/msg/DriveCommand.h"

namespace svr::dataset {
namespace {

namespace fs = std::filesystem;
namespace dc = svr_msgs::msg::DriveCommand_Constants;

/// RFC 4180: quoted only when it has to be, inner quotes doubled.
std::string CsvText(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

/// 9 significant digits: round-trips a float exactly, and a double to ~1e-9 relative (10 um
/// at 10 km), which is finer than any pose or speed we record.
std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

[[noreturn]] void FailErrno(const std::string& what, const std::string& path) {
  throw std::runtime_error("dataset: " + what + " '" + path + "': " + std::strerror(errno));
}

/// A file written under "<path>.tmp" and renamed onto @p path by Commit(), after fsync: the
/// final name appears only with the whole content. Removed if never committed.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp") {
    file_ = std::fopen(tmp_.c_str(), "wbe");
    if (file_ == nullptr) FailErrno("cannot create", tmp_);
  }
  ~AtomicFile() {
    if (file_ != nullptr) {
      std::fclose(file_);
      std::remove(tmp_.c_str());
    }
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void Write(const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) FailErrno("cannot write", tmp_);
  }
  void Commit() {
    if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) FailErrno("cannot flush", tmp_);
    const int closed = std::fclose(file_);
    file_ = nullptr;
    if (closed != 0) FailErrno("cannot close", tmp_);
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) FailErrno("cannot rename to", path_);
  }

 private:
  std::string path_;
  std::string tmp_;
  std::FILE* file_ = nullptr;
};

/// Creates @p dir (and images/), refusing anything that already holds files.
void PrepareOutput(const std::string& dir) {
  std::error_code ec;
  const fs::file_status status = fs::status(dir, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status)) {
      throw std::invalid_argument("dataset: output '" + dir + "' exists and is not a folder");
    }
    if (!fs::is_empty(dir, ec)) {
      throw std::invalid_argument("dataset: output folder '" + dir +
                                  "' already exists and is not empty; a dataset is never overwritten");
    }
  }
  fs::create_directories(fs::path(dir) / "images", ec);
  if (ec) throw std::runtime_error("dataset: cannot create '" + dir + "/images': " + ec.message());
}

std::string IndexRow(std::uint64_t frame, const std::string& image_file, const DatasetRow& r) {
  std::string row;
  row.reserve(256);
  row += std::to_string(frame) + "," + std::to_string(r.time_ns) + "," + std::to_string(r.image_stamp_ns) + "," +
         image_file + ",";
  row += Number(r.steer) + "," + Number(r.throttle) + "," + Number(r.brake) + ",";
  row += std::to_string(r.command) + "," + CommandName(r.command) + ",";
  row += std::to_string(r.drive_source) + "," + DriveSourceName(r.drive_source) + "," + Number(r.drive_age_s) + ",";
  row += Number(r.speed_mps) + "," + Number(r.speed_age_s) + ",";
  row += Number(r.pose_x_m) + "," + Number(r.pose_y_m) + "," + Number(r.pose_yaw_rad) + "," + Number(r.pose_age_s) + ",";
  if (r.route_command) {
    row += std::to_string(*r.route_command) + "," +
           (r.distance_to_junction_m ? Number(*r.distance_to_junction_m) : std::string()) + ",";
  } else {
    row += ",,";
  }
  if (r.scenario) {
    row += CsvText(r.scenario->name) + "," + CsvText(r.scenario->phase) + "," + CsvText(r.scenario->outcome) + ",";
  } else {
    row += ",,,";
  }
  row += r.collided ? "1\n" : "0\n";
  return row;
}

}  // namespace

const std::vector<std::string>& DatasetColumns() {
  static const std::vector<std::string> columns = {
      "frame",                     // 0, 1, ... = images/<frame>.png
      "bag_time_ns",               // receive time of the image (the pairing clock)
      "image_stamp_ns",            // header.stamp of the image (capture time)
      "image_file",                // relative to the dataset folder
      "steer",                     // [-1, 1], positive turns left
      "throttle",                  // [0, 1]
      "brake",                     // [0, 1]
      "command",                   // DriveCommand.command: 0 follow lane, 1 left, 2 right, 3 straight
      "command_name",
      "drive_source",              // DriveCommand.source: 1 human, 2 expert, 3 policy, 4 safety
      "drive_source_name",
      "drive_age_s",               // image receive time - drive command receive time
      "speed_mps",                 // wheel odometry twist.linear.x (negative reversing)
      "speed_age_s",
      "pose_x_m",                  // virtual-world pose of the twin (X_virtual_base)
      "pose_y_m",
      "pose_yaw_rad",
      "pose_age_s",
      "route_command",             // latest RouteCommand.command, "" if none yet
      "distance_to_junction_m",    // "" if none yet; inf if no junction ahead
      "scenario",                  // "" until the first ScenarioState
      "scenario_phase",
      "scenario_outcome",
      "collided",                  // 1 once the ego touched anything in the current scenario
  };
  return columns;
}

const char* CommandName(std::uint8_t command) {
  switch (command) {
    case dc::COMMAND_FOLLOW_LANE: return "FOLLOW_LANE";
    case dc::COMMAND_LEFT: return "LEFT";
    case dc::COMMAND_RIGHT: return "RIGHT";
    case dc::COMMAND_STRAIGHT: return "STRAIGHT";
    default: return "UNKNOWN";
  }
}

const char* DriveSourceName(std::uint8_t source) {
  switch (source) {
    case dc::SOURCE_HUMAN: return "HUMAN";
    case dc::SOURCE_EXPERT: return "EXPERT";
    case dc::SOURCE_POLICY: return "POLICY";
    case dc::SOURCE_SAFETY: return "SAFETY";
    default: return "UNKNOWN";
  }
}

struct DatasetWriter::Impl {
  Impl(std::string dir_in, int compression)
      : dir(std::move(dir_in)), png_params{cv::IMWRITE_PNG_COMPRESSION, compression}, csv(dir + "/index.csv") {}

  std::string dir;
  std::vector<int> png_params;
  AtomicFile csv;
  std::uint64_t frames = 0;
  // Two running hashes, combined in ContentHash(): the CSV's and the images', each in order.
  std::uint64_t csv_hash = kFnv1a64Offset;
  std::uint64_t image_hash = kFnv1a64Offset;

  void WriteCsv(const std::string& text) {
    csv.Write(text);
    csv_hash = Fnv1a64(text.data(), text.size(), csv_hash);
  }
  bool committed = false;
};

namespace {
std::string CheckedDir(std::string dir, int png_compression) {
  if (dir.empty()) throw std::invalid_argument("dataset: the output folder must be named");
  if (png_compression < 0 || png_compression > 9) {
    throw std::invalid_argument("dataset: png_compression must be 0-9 (got " + std::to_string(png_compression) + ")");
  }
  PrepareOutput(dir);
  return dir;
}
}  // namespace

DatasetWriter::DatasetWriter(std::string dir, int png_compression)
    : impl_(std::make_unique<Impl>(CheckedDir(std::move(dir), png_compression), png_compression)) {
  std::string header;
  for (const std::string& column : DatasetColumns()) header += (header.empty() ? "" : ",") + column;
  impl_->WriteCsv(header + "\n");
}

DatasetWriter::~DatasetWriter() = default;

std::uint64_t DatasetWriter::Write(const cv::Mat& image, const DatasetRow& row) {
  if (impl_->committed) throw std::logic_error("dataset: Write after Commit in '" + impl_->dir + "'");
  if (image.empty() || (image.type() != CV_8UC3 && image.type() != CV_8UC1)) {
    throw std::invalid_argument("dataset: an image must be 8-bit BGR or grey (got type " + std::to_string(image.type()) +
                                ", " + std::to_string(image.cols) + "x" + std::to_string(image.rows) + ")");
  }
  char name[32];
  std::snprintf(name, sizeof(name), "images/%06llu.png", static_cast<unsigned long long>(impl_->frames));
  const std::string file = impl_->dir + "/" + name;
  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", image, png, impl_->png_params)) throw std::runtime_error("the PNG encoder refused it");
  } catch (const cv::Exception& error) {
    throw std::runtime_error("dataset: cannot encode '" + file + "': " + error.what());
  }
  {
    std::FILE* out = std::fopen(file.c_str(), "wbe");
    if (out == nullptr) FailErrno("cannot create", file);
    const bool written = std::fwrite(png.data(), 1, png.size(), out) == png.size();
    if (std::fclose(out) != 0 || !written) FailErrno("cannot write (disk full?)", file);
  }
  impl_->image_hash = Fnv1a64(png.data(), png.size(), impl_->image_hash);
  impl_->WriteCsv(IndexRow(impl_->frames, name, row));
  return impl_->frames++;
}

void DatasetWriter::Commit(const std::string& summary_yaml) {
  if (impl_->committed) throw std::logic_error("dataset: Commit twice in '" + impl_->dir + "'");
  impl_->csv.Commit();
  AtomicFile summary(impl_->dir + "/dataset.yaml");
  summary.Write(summary_yaml + "\n");
  summary.Commit();
  impl_->committed = true;
}

std::uint64_t DatasetWriter::frames() const { return impl_->frames; }
const std::string& DatasetWriter::dir() const { return impl_->dir; }

std::string DatasetWriter::ContentHash() const {
  const std::uint64_t hashes[2] = {impl_->csv_hash, impl_->image_hash};
  return HashHex(Fnv1a64(hashes, sizeof(hashes)));
}

}  // namespace svr::dataset
