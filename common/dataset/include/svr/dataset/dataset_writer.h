#pragma once

// The on-disk layout of a CIL training dataset, written in one place for every producer
// (`svr bag export` from a recorded bag, `svr dataset build` from the loop harness):
//
//   <dir>/images/<frame 000000>.png   one per row (OpenCV's channel order: BGR, or grey)
//   <dir>/index.csv                   header row (DatasetColumns()) + one row per frame
//   <dir>/dataset.yaml                the producer's summary (source, options, counts)
//
// index.csv and dataset.yaml are written to "<name>.tmp" and renamed once everything else is
// on disk: a crashed or failed run leaves images/ without index.csv, so it cannot be mistaken
// for a complete dataset. services/recorder/README.md ("Dataset export") documents the columns.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace svr::dataset {

/// The column names of index.csv, in order, with units as suffixes (_ns, _s, _mps, _m, _rad).
const std::vector<std::string>& DatasetColumns();

/// The scenario tags of a row (columns scenario, scenario_phase, scenario_outcome).
struct ScenarioTags {
  std::string name;
  std::string phase;    ///< WAITING_FOR_EGO | RUNNING | FINISHED
  std::string outcome;  ///< PENDING | PASSED | FAILED
};

/// One row of index.csv; the writer fills frame and image_file.
struct DatasetRow {
  std::int64_t time_ns = 0;         ///< bag_time_ns: the pairing clock (bag receive time, or loop time)
  std::int64_t image_stamp_ns = 0;  ///< capture time of the image
  double steer = 0;                 ///< [-1, 1], positive turns left
  double throttle = 0;              ///< [0, 1]
  double brake = 0;                 ///< [0, 1]
  std::uint8_t command = 0;         ///< DriveCommand.command: 0 follow lane, 1 left, 2 right, 3 straight
  std::uint8_t drive_source = 0;    ///< DriveCommand.source: 1 human, 2 expert, 3 policy, 4 safety
  double drive_age_s = 0;           ///< image time - drive command time
  double speed_mps = 0;             ///< measured forward speed (negative reversing)
  double speed_age_s = 0;
  double pose_x_m = 0;              ///< X_virtual_base of the twin
  double pose_y_m = 0;
  double pose_yaw_rad = 0;
  double pose_age_s = 0;
  std::optional<std::uint8_t> route_command;     ///< the route planner's, when known
  std::optional<double> distance_to_junction_m;  ///< with route_command; inf if none ahead
  std::optional<ScenarioTags> scenario;
  bool collided = false;  ///< the ego touched something earlier in this scenario
};

/// "FOLLOW_LANE", "LEFT", "RIGHT", "STRAIGHT" (DriveCommand COMMAND_*), else "UNKNOWN".
const char* CommandName(std::uint8_t command);
/// "HUMAN", "EXPERT", "POLICY", "SAFETY" (DriveCommand SOURCE_*), else "UNKNOWN".
const char* DriveSourceName(std::uint8_t source);

/// Writes one dataset folder (the layout above). Not thread-safe.
class DatasetWriter {
 public:
  /// Creates @p dir and dir/images. @p png_compression: zlib level 0-9.
  /// @throws std::invalid_argument if @p dir exists and is not an empty folder (a dataset is
  ///   never overwritten) or png_compression is outside 0-9;
  /// @throws std::runtime_error naming the path if it cannot be created.
  DatasetWriter(std::string dir, int png_compression = 1);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  /// Writes @p image (CV_8UC3 in BGR order, or CV_8UC1) as images/<frame>.png and its row.
  /// @returns the frame number (0, 1, ... without gaps).
  /// @throws std::invalid_argument for another image type; std::runtime_error naming the
  ///   file if it cannot be written (disk full, permissions).
  std::uint64_t Write(const cv::Mat& image, const DatasetRow& row);

  /// Renames index.csv into place and writes dataset.yaml with @p summary_yaml (a YAML
  /// document without its trailing newline). Nothing can be written after it.
  /// @throws std::runtime_error naming the file that cannot be written.
  void Commit(const std::string& summary_yaml);

  std::uint64_t frames() const;
  const std::string& dir() const;
  /// The FNV-1a 64 hashes of index.csv's bytes and of every image file's bytes in frame order,
  /// combined, as 16 hex digits: two datasets with one hash hold the same rows and the same
  /// pixels. Identity, not security (FNV is not a cryptographic hash).
  std::string ContentHash() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svr::dataset
