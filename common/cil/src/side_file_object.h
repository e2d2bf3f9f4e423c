#pragma once

// The side file's content as a JSON object, shared by SideFileJson and ExportNpy's index.

#include "json_writer.h"
#include "svr/cil/network_config.h"
#include "svr/cil/side_file.h"

namespace svr::cil::detail {

/// With a `training` member when @p training is not null.
JsonObject SideFileObject(const NetworkConfig& config, const TrainingInfo* training = nullptr);

}  // namespace svr::cil::detail
