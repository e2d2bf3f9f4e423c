#pragma once

// The side file of a saved model (svr/cil/model_io.h writes it beside the torch archive):
// JSON, format "svr_cil_model", version 1, with
//   network       the NetworkConfig keys (svr/cil/network_config.h): width multiplier,
//                 dropout rates, speed scale
//   architecture  conv channels, kernels and strides, FC widths, parameter count, action
//                 order and output activations (derived from `network`; checked, not read)
//   input         camera size and encoding, crop, resize and interpolation, layout, image
//                 normalisation (svr/cil/input.h)
//   commands      per command name its CIL number and branch (svr/cil/command.h)
//   training      optional (the trainer writes it, svr/cil/trainer.h): the dataset folders
//                 with their content hashes and sample counts, iterations, seed, batch size,
//                 validation fraction and final validation loss, the git commit of the build.
//                 Informational: reading does not check it against anything; a file without
//                 it (a model saved by SaveModel without TrainingInfo) reads the same.
// Everything but `network` is what this build derives or hard-codes; reading checks it, since
// a model fed another crop, command numbering or layer layout than it was trained with would
// drive on garbage without any error. No torch here.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "svr/cil/network_config.h"

namespace svr::cil {

inline constexpr const char* kModelFormat = "svr_cil_model";
inline constexpr int kModelFormatVersion = 1;

/// One dataset folder a model was trained on.
struct TrainedDataset {
  std::string folder;        ///< as given to the trainer
  std::string content_hash;  ///< DatasetContentHash (svr/cil/training_dataset.h)
  std::int64_t samples = 0;  ///< rows of its index.csv
};

/// How a model was trained: the side file's optional `training` section.
struct TrainingInfo {
  std::vector<TrainedDataset> datasets;
  std::int64_t iterations = 0;  ///< optimisation steps taken
  std::int64_t seed = 0;
  std::int64_t batch_size = 0;
  double validation_fraction = 0;
  std::optional<double> validation_loss;  ///< at the last iteration; none without a validation split
  std::string git_commit;                 ///< of the source tree CMake configured the build at; "" if unknown
};

/// @p model_path + ".json".
std::string SideFilePath(const std::string& model_path);

/// The side file of a network of @p config, as written (config must be valid), with a
/// `training` section when @p training is given.
std::string SideFileJson(const NetworkConfig& config, const TrainingInfo* training = nullptr);

/// The NetworkConfig the side file at @p side_file_path describes.
/// @throws svr::ConfigError, naming file, key and line, for a file that is missing or not
///   JSON, another format or version, a missing or unknown key, or an architecture, input or
///   command entry that differs from this build's (with the file's value and this build's).
NetworkConfig ReadSideFile(const std::string& side_file_path);

/// The `training` section of the side file at @p side_file_path; nullopt when it has none.
/// @throws svr::ConfigError as ReadSideFile, and for a `training` section with a missing key or
///   a value of the wrong type.
std::optional<TrainingInfo> ReadTrainingInfo(const std::string& side_file_path);

}  // namespace svr::cil
