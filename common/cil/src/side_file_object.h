#pragma once

// The side file's content as a JSON object, shared by SideFileJson and ExportNpy's index.

#include "json_writer.h"
#include "svr/cil/network_config.h"

namespace svr::cil::detail {

JsonObject SideFileObject(const NetworkConfig& config);

}  // namespace svr::cil::detail
