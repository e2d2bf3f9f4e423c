#pragma once

// A training dataset for the CIL network, in memory: the frames of one or more dataset
// folders as `svr bag export` writes them (services/recorder/README.md, "Dataset export"),
// each image already cropped and resized by CropAndResize (svr/cil/input.h), the same
// function inference uses. No torch here.
//
// A folder holds index.csv (a header row, then one row per frame in time order) and the
// images it names. Only these columns are read, by header name, in any position; others
// (and other files, e.g. manifest.yaml) are ignored:
//   image_file  path relative to the folder; a PNG (or any image cv::imread reads) of the
//               robot camera, 320 x 240, stored BGR as OpenCV writes it (converted to RGB)
//   steer       [-1, 1]     throttle [0, 1]     brake [0, 1]
//   command     0 follow lane, 1 left, 2 right, 3 straight (scenario::HighLevelCommand)
//   speed_mps   finite, |v| <= kMaxDatasetSpeedMps
// dataset.yaml is not read, only hashed with index.csv (DatasetContentHash).
//
// Memory: each sample holds its 88 x 200 x 3 uint8 crop, 52 800 bytes; 7000 frames (about
// 8 min of the 15 Hz camera) take 370 MB.

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "svr/cil/command.h"

namespace svr::cil {

/// A dataset folder that cannot be read or holds a malformed row. what() names the file, the
/// line (1-based, the header is line 1) and the column or field at fault, and the value.
class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// m/s; a speed beyond this is not a LIMO's (top speed 1 m/s) nor a passenger car's: a unit
/// or column mix-up.
inline constexpr double kMaxDatasetSpeedMps = 100.0;

/// One frame.
struct TrainingSample {
  cv::Mat image;           ///< 88 x 200 CV_8UC3 RGB: CropAndResize of the camera image
  float steer = 0;         ///< [-1, 1], positive left
  float throttle = 0;      ///< [0, 1]
  float brake = 0;         ///< [0, 1]
  double speed_mps = 0;
  Command command = Command::kFollowLane;
  std::uint32_t folder = 0;  ///< index into TrainingDataset::folders
  std::uint32_t row = 0;     ///< 0-based data row of that folder's index.csv (time order)
};

/// What was loaded from one folder.
struct DatasetFolder {
  std::string path;          ///< as given
  std::string content_hash;  ///< DatasetContentHash(path)
  std::size_t samples = 0;
  std::array<std::size_t, kCommandCount> per_command{};  ///< in branch order
};

struct TrainingDataset {
  std::vector<TrainingSample> samples;  ///< folder by folder, each in row order
  std::vector<DatasetFolder> folders;
  /// Problems that do not stop training, for the caller to print: a command without samples.
  std::vector<std::string> warnings;

  /// Samples per command over all folders, in branch order.
  std::array<std::size_t, kCommandCount> PerCommand() const;
  /// Bytes of pixel data held.
  std::size_t ImageBytes() const;
};

/// "fnv1a64:<16 hex digits>" of index.csv's bytes followed by dataset.yaml's (none if absent):
/// says whether a model was trained on the folder as it is now. FNV-1a (64 bit) because it is
/// fixed by its definition, unlike std::hash; it detects changes, it is no defence against
/// someone forging a collision.
/// @throws DatasetError naming index.csv when it cannot be read.
std::string DatasetContentHash(const std::string& folder);

/// Loads one folder (see the file comment) and appends it to @p dataset.
/// @throws DatasetError for a missing or unreadable index.csv, a missing column, a row with a
///   wrong field count, a value that is not a number, not finite or out of range, a command
///   outside 0..3, an image that is missing, does not decode or is not 320 x 240, and for a
///   folder without rows. Nothing is appended then.
void LoadTrainingFolder(const std::string& folder, TrainingDataset& dataset);

/// Loads every folder of @p folders in order and checks the whole: warns (warnings) for each
/// command no folder has a sample of. Calls @p loaded (if given) after each folder.
/// @throws DatasetError as LoadTrainingFolder, for an empty @p folders, and when one folder is
///   given twice (checked before any is loaded).
TrainingDataset LoadTrainingDatasets(const std::vector<std::string>& folders,
                                     const std::function<void(const DatasetFolder&)>& loaded = {});

/// Which samples train and which validate.
struct DatasetSplit {
  std::vector<std::size_t> train;       ///< indices into TrainingDataset::samples
  std::vector<std::size_t> validation;
};

/// Splits each folder into blocks of @p block_frames consecutive rows and holds out
/// round(validation_fraction x blocks) of them, evenly spaced through the folder (block i is
/// held out when floor((i + 1) n / B) > floor(i n / B), n held-out of B blocks): neighbouring
/// frames are near-duplicates, so a random per-frame split would put the twin of nearly every
/// validation frame into training and the validation loss would measure memorising.
/// Even spacing rather than random blocks covers the whole recording (early and late,
/// every scenario) without a seed. A folder of one block gives no validation frames; at
/// least one block of each folder of two or more is held out when the fraction is > 0, and
/// at least one trains.
/// @throws std::invalid_argument when validation_fraction is not in [0, 1) or block_frames < 1,
///   or when validation_fraction > 0 and no folder has two blocks (naming the sizes).
DatasetSplit SplitByBlocks(const TrainingDataset& dataset, double validation_fraction, int block_frames);

}  // namespace svr::cil
