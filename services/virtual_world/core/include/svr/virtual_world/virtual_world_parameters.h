#pragma once

// The virtual world service's parameters for people: what each key of its configuration file
// means, and which files `svr docs parameters virtual_world` renders the README table from.

#include <vector>

#include "svr/base/parameter_docs.h"

namespace svr::virtual_world {

/// One description (meaning and unit) per key VirtualWorldNodeConfig::FromConfig reads.
const std::vector<ParameterDoc>& VirtualWorldParameterDocs();

/// deploy/config/virtual_world.yaml, then the files with a configured passthrough
/// calibration (planar, then as a matrix) and the ego and sensor mounts written out; read by
/// VirtualWorldNodeConfig::FromConfig, described by VirtualWorldParameterDocs().
ParameterTableSpec VirtualWorldParameterTable();

}  // namespace svr::virtual_world
