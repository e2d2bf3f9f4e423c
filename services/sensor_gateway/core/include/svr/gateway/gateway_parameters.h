#pragma once

// The sensor gateway's parameters for people: what each key of its configuration file means,
// and which files `svr docs parameters sensor_gateway` renders the README table from.

#include <vector>

#include "svr/base/parameter_docs.h"

namespace svr::gateway {

/// One description (meaning and unit) per key GatewayConfig::FromConfig reads.
const std::vector<ParameterDoc>& GatewayParameterDocs();

/// deploy/config/sensor_gateway.yaml, then the file that runs the sim on a world file (the
/// keys a scenario replaces); read by GatewayConfig::FromConfig, described by
/// GatewayParameterDocs().
ParameterTableSpec GatewayParameterTable();

}  // namespace svr::gateway
