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
// Everything but `network` is what this build derives or hard-codes; reading checks it, since
// a model fed another crop, command numbering or layer layout than it was trained with would
// drive on garbage without any error. No torch here.

#include <string>

#include "svr/cil/network_config.h"

namespace svr::cil {

inline constexpr const char* kModelFormat = "svr_cil_model";
inline constexpr int kModelFormatVersion = 1;

/// @p model_path + ".json".
std::string SideFilePath(const std::string& model_path);

/// The side file of a network of @p config, as written (config must be valid).
std::string SideFileJson(const NetworkConfig& config);

/// The NetworkConfig the side file at @p side_file_path describes.
/// @throws svr::ConfigError, naming file, key and line, for a file that is missing or not
///   JSON, another format or version, a missing or unknown key, or an architecture, input or
///   command entry that differs from this build's (with the file's value and this build's).
NetworkConfig ReadSideFile(const std::string& side_file_path);

}  // namespace svr::cil
