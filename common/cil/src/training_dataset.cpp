#include "svr/cil/training_dataset.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "svr/base/hash.h"
#include "svr/cil/input.h"

namespace svr::cil {

namespace {

namespace fs = std::filesystem;

constexpr const char* kIndexFile = "index.csv";
constexpr const char* kDatasetFile = "dataset.yaml";
bool ReadBytes(const fs::path& path, std::string& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  bytes = buffer.str();
  return !in.bad();
}

/// The fields of one CSV line (RFC 4180 quoting: "a,b" and "" for a quote; no line breaks
/// inside a field, which the exporter never writes).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

/// Where a row's field came from, for messages: "<folder>/index.csv: line 7, column 'steer'".
std::string Where(const fs::path& index, std::size_t line, const std::string& column) {
  return index.string() + ": line " + std::to_string(line) + ", column '" + column + "'";
}

double ParseNumber(const std::string& text, double lo, double hi, const fs::path& index, std::size_t line,
                   const std::string& column) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size() || errno == ERANGE) {
    throw DatasetError(Where(index, line, column) + ": '" + text + "' is not a number");
  }
  if (!std::isfinite(value) || value < lo || value > hi) {
    std::ostringstream range;
    range << "[" << lo << ", " << hi << "]";
    throw DatasetError(Where(index, line, column) + ": " + text + " is not a finite number in " + range.str());
  }
  return value;
}

Command ParseCommand(const std::string& text, const fs::path& index, std::size_t line) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(begin, &end, 10);
  if (text.empty() || end != begin + text.size() || errno == ERANGE) {
    throw DatasetError(Where(index, line, "command") + ": '" + text + "' is not an integer");
  }
  if (value < 0 || value > static_cast<long>(scenario::HighLevelCommand::kStraight)) {
    throw DatasetError(Where(index, line, "command") + ": " + text +
                       " is not a route command (0 follow lane, 1 left, 2 right, 3 straight)");
  }
  return FromRouteCommandValue(static_cast<int>(value));
}

cv::Mat LoadImage(const fs::path& folder, const std::string& relative, const fs::path& index, std::size_t line) {
  const std::string where = Where(index, line, "image_file");
  if (relative.empty()) throw DatasetError(where + ": empty");
  const fs::path file = folder / relative;
  std::error_code error;
  if (!fs::is_regular_file(file, error)) {
    throw DatasetError(where + ": image " + file.string() + " does not exist or is not a file");
  }
  // IMREAD_COLOR: 3 channels BGR whatever the file holds (a mono8 export becomes grey RGB).
  const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw DatasetError(where + ": image " + file.string() + " cannot be read or decoded");
  if (bgr.cols != kCameraWidth || bgr.rows != kCameraHeight) {
    throw DatasetError(where + ": image " + file.string() + " is " + std::to_string(bgr.cols) + " x " +
                       std::to_string(bgr.rows) + ", the camera's is " + std::to_string(kCameraWidth) + " x " +
                       std::to_string(kCameraHeight));
  }
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return CropAndResize(rgb);
}

}  // namespace

std::array<std::size_t, kCommandCount> TrainingDataset::PerCommand() const {
  std::array<std::size_t, kCommandCount> counts{};
  for (const DatasetFolder& folder : folders) {
    for (std::size_t b = 0; b < counts.size(); ++b) counts[b] += folder.per_command[b];
  }
  return counts;
}

std::size_t TrainingDataset::ImageBytes() const {
  std::size_t bytes = 0;
  for (const TrainingSample& sample : samples) bytes += sample.image.total() * sample.image.elemSize();
  return bytes;
}

std::string DatasetContentHash(const std::string& folder) {
  const fs::path index = fs::path(folder) / kIndexFile;
  std::string bytes;
  if (!ReadBytes(index, bytes)) throw DatasetError(index.string() + ": cannot be read");
  std::uint64_t hash = Fnv1a64(bytes.data(), bytes.size());
  if (ReadBytes(fs::path(folder) / kDatasetFile, bytes)) hash = Fnv1a64(bytes.data(), bytes.size(), hash);
  return "fnv1a64:" + HashHex(hash);
}

void LoadTrainingFolder(const std::string& folder, TrainingDataset& dataset) {
  const fs::path root(folder);
  const fs::path index = root / kIndexFile;
  std::error_code error;
  if (!fs::is_directory(root, error)) throw DatasetError(folder + ": not a dataset folder (does not exist or is not a folder)");
  if (!fs::is_regular_file(index, error)) {
    throw DatasetError(index.string() + ": missing (a dataset folder as `svr bag export` writes it holds index.csv)");
  }
  std::ifstream in(index);
  if (!in) throw DatasetError(index.string() + ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) throw DatasetError(index.string() + ": empty, not even a header row");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = SplitCsv(line);
  std::map<std::string, std::size_t> column_of;
  for (std::size_t i = 0; i < header.size(); ++i) column_of.emplace(header[i], i);
  const auto column = [&](const char* name) {
    const auto found = column_of.find(name);
    if (found == column_of.end()) {
      throw DatasetError(index.string() + ": line 1 (header): no column '" + name + "' (columns: " + line + ")");
    }
    return found->second;
  };
  const std::size_t image_column = column("image_file");
  const std::size_t steer_column = column("steer");
  const std::size_t throttle_column = column("throttle");
  const std::size_t brake_column = column("brake");
  const std::size_t command_column = column("command");
  const std::size_t speed_column = column("speed_mps");

  DatasetFolder info;
  info.path = folder;
  info.content_hash = DatasetContentHash(folder);
  const auto folder_index = static_cast<std::uint32_t>(dataset.folders.size());
  std::vector<TrainingSample> samples;
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;  // a trailing blank line
    const std::vector<std::string> fields = SplitCsv(line);
    if (fields.size() != header.size()) {
      throw DatasetError(index.string() + ": line " + std::to_string(line_number) + ": " +
                         std::to_string(fields.size()) + " fields, the header has " + std::to_string(header.size()));
    }
    TrainingSample sample;
    sample.steer = static_cast<float>(ParseNumber(fields[steer_column], -1.0, 1.0, index, line_number, "steer"));
    sample.throttle = static_cast<float>(ParseNumber(fields[throttle_column], 0.0, 1.0, index, line_number, "throttle"));
    sample.brake = static_cast<float>(ParseNumber(fields[brake_column], 0.0, 1.0, index, line_number, "brake"));
    sample.speed_mps =
        ParseNumber(fields[speed_column], -kMaxDatasetSpeedMps, kMaxDatasetSpeedMps, index, line_number, "speed_mps");
    sample.command = ParseCommand(fields[command_column], index, line_number);
    sample.image = LoadImage(root, fields[image_column], index, line_number);
    sample.folder = folder_index;
    sample.row = static_cast<std::uint32_t>(samples.size());
    ++info.per_command[static_cast<std::size_t>(BranchIndex(sample.command))];
    samples.push_back(std::move(sample));
  }
  if (in.bad()) throw DatasetError(index.string() + ": read error after line " + std::to_string(line_number));
  if (samples.empty()) throw DatasetError(index.string() + ": no rows after the header: the dataset is empty");
  info.samples = samples.size();
  dataset.folders.push_back(info);
  dataset.samples.insert(dataset.samples.end(), std::make_move_iterator(samples.begin()),
                         std::make_move_iterator(samples.end()));
}

TrainingDataset LoadTrainingDatasets(const std::vector<std::string>& folders,
                                     const std::function<void(const DatasetFolder&)>& loaded) {
  if (folders.empty()) throw DatasetError("LoadTrainingDatasets: no dataset folder given");
  std::set<std::string> seen;
  for (const std::string& folder : folders) {
    std::error_code error;
    const fs::path canonical = fs::weakly_canonical(fs::path(folder), error);
    if (!seen.insert(error ? folder : canonical.string()).second) {
      throw DatasetError(folder + ": given twice: each folder would count double");
    }
  }
  TrainingDataset dataset;
  for (const std::string& folder : folders) {
    LoadTrainingFolder(folder, dataset);
    if (loaded) loaded(dataset.folders.back());
  }
  const auto counts = dataset.PerCommand();
  for (int b = 0; b < kCommandCount; ++b) {
    if (counts[static_cast<std::size_t>(b)] > 0) continue;
    dataset.warnings.push_back(std::string("no sample has command '") + ToString(CommandOfBranch(b)) +
                               "': its branch will not be trained");
  }
  return dataset;
}

DatasetSplit SplitByBlocks(const TrainingDataset& dataset, double validation_fraction, int block_frames) {
  if (!(validation_fraction >= 0.0 && validation_fraction < 1.0)) {
    throw std::invalid_argument("SplitByBlocks: validation_fraction = " + std::to_string(validation_fraction) +
                                " is not in [0, 1)");
  }
  if (block_frames < 1) {
    throw std::invalid_argument("SplitByBlocks: block_frames = " + std::to_string(block_frames) + " is not >= 1");
  }
  DatasetSplit split;
  std::size_t begin = 0;
  std::string sizes;
  for (const DatasetFolder& folder : dataset.folders) {
    const std::size_t blocks = (folder.samples + static_cast<std::size_t>(block_frames) - 1) / static_cast<std::size_t>(block_frames);
    std::size_t held_out = 0;
    if (validation_fraction > 0.0 && blocks >= 2) {
      held_out = static_cast<std::size_t>(std::lround(validation_fraction * static_cast<double>(blocks)));
      held_out = std::clamp<std::size_t>(held_out, 1, blocks - 1);
    }
    for (std::size_t i = 0; i < folder.samples; ++i) {
      const std::size_t block = i / static_cast<std::size_t>(block_frames);
      const bool validate = held_out > 0 && (block + 1) * held_out / blocks > block * held_out / blocks;
      (validate ? split.validation : split.train).push_back(begin + i);
    }
    begin += folder.samples;
    sizes += (sizes.empty() ? "" : ", ") + folder.path + " " + std::to_string(folder.samples);
  }
  if (validation_fraction > 0.0 && split.validation.empty()) {
    throw std::invalid_argument("SplitByBlocks: validation_fraction " + std::to_string(validation_fraction) +
                                " but no folder has two blocks of " + std::to_string(block_frames) +
                                " frames to hold one out (rows: " + sizes +
                                "); lower validation_block_frames or set validation_fraction to 0");
  }
  return split;
}

}  // namespace svr::cil
