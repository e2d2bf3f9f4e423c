#pragma once

// `svr bag export`: turns a recorded closed-loop bag into a training dataset for the
// conditional-imitation-learning (CIL) policy: one PNG per camera frame plus index.csv, a row
// per frame with the drive command, high-level command, speed, pose and scenario tags in force
// when the frame arrived. services/recorder/README.md ("Dataset export") documents the layout,
// why PNG + CSV rather than HDF5, and how the columns map onto CIL's HDF5 `targets`.
//
// No DDS here either: messages are decoded from the bag's CDR bytes with the generated types.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "svr/dataset/label_tracker.h"

namespace svr::dataset {

/// Image topics tried, in this order, when ExportOptions::image_topic is empty: the AR image
/// (real camera with the virtual objects composited, what the policy sees) when the bag has
/// it, else the plain real camera.
inline constexpr std::array<const char*, 2> kDefaultImageTopics = {"/svr/ar/camera/image", "/svr/real/camera/image"};

struct ExportOptions {
  std::string bag;         ///< bag folder or .db3 file
  std::string output_dir;  ///< must not exist, or be an empty folder: an export never overwrites
  /// sensor_msgs/msg/Image topic, one row per message; "" = the first of kDefaultImageTopics
  /// the bag has.
  std::string image_topic;
  /// Resize every image to resize_width x resize_height px (CIL: 200 x 88); 0 x 0 = as recorded.
  int resize_width = 0;
  int resize_height = 0;
  /// s; a frame whose latest drive command, speed or pose was received longer than this before
  /// the image (or never) is skipped and counted, never paired with stale data. 0.2 s is four
  /// periods of the 20 Hz drive command and ten of the 50 Hz odometry: one or two lost
  /// samples pass, a stopped driver does not.
  double max_age_s = 0.2;
  std::optional<double> start_s;  ///< export frames received at or after this offset from the bag start (s)
  std::optional<double> end_s;    ///< ... and before this offset (s)
  ExportTopics topics;
  /// PNG zlib level 0-9. 1, zlib's fastest: a full-size export spends most of its time in
  /// zlib and libpng, and higher levels shrink camera frames little.
  int png_compression = 1;
  /// Call the progress callback every this many image messages (0 = never).
  std::uint64_t progress_every = 500;

  /// @throws std::invalid_argument naming the field and the offending value.
  void Validate() const;
};

struct ExportTopicStats {
  std::uint64_t messages = 0;        ///< read from the bag's start (state before start_s counts) up to end_s
  std::uint64_t decode_failures = 0; ///< CDR that did not decode into the topic's type (or an invalid quaternion)
};

struct ExportStats {
  std::string image_topic;                ///< the one exported (after the default was resolved)
  std::uint64_t images_in_range = 0;      ///< image messages inside [start_s, end_s)
  std::uint64_t frames_written = 0;       ///< rows of index.csv = PNG files
  std::array<std::uint64_t, kSkipReasonCount> skipped{};  ///< by SkipReason
  std::map<std::string, ExportTopicStats> topics;         ///< the image topic and the side topics
  double elapsed_s = 0;                   ///< wall time of the export

  std::uint64_t Skipped(SkipReason reason) const { return skipped[static_cast<std::size_t>(reason)]; }
  std::uint64_t SkippedTotal() const;
};

/// Called every ExportOptions::progress_every image messages with the stats so far, and
/// @p fraction, the share of the bag's messages read (0-1).
using ExportProgress = std::function<void(const ExportStats& stats, double fraction)>;

/// Writes the dataset of @p options into options.output_dir (svr/dataset/dataset_writer.h):
///   images/<frame 000000>.png   one per row, RGB as recorded (OpenCV writes it BGR-ordered)
///   index.csv                   header row + one row per frame (README: "Dataset export")
///   dataset.yaml                source bag, options, counts, skip reasons
/// Frames are numbered 0, 1, ... in receive-time order without gaps (skipped frames get no
/// number). Side topics are read from the start of the bag, so frames right after start_s
/// still see the state recorded before it. index.csv and dataset.yaml are written to a
/// temporary file and renamed when everything else is on disk: a crashed or failed export
/// leaves images/ but no index.csv, so it cannot be mistaken for a complete dataset.
/// Messages that do not decode are counted (ExportStats::topics) and skipped, never fatal.
/// @throws std::invalid_argument from Validate(), for an image topic the bag does not have
///         (naming the image topics it has) or that is not a sensor_msgs/msg/Image, for a side
///         topic recorded with another type than ExportTopics says, and for an output_dir that
///         exists and is not an empty folder. Nothing is written before these checks.
/// @throws std::runtime_error naming the path if the bag cannot be read or a file cannot
///         be written.
ExportStats ExportDataset(const ExportOptions& options, const ExportProgress& progress = {});

}  // namespace svr::dataset
