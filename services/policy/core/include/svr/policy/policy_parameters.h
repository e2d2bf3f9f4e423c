#pragma once

// The policy service's parameters for people: what each key of its configuration file means,
// and which files `svr docs parameters policy` renders the README table from.

#include <vector>

#include "svr/base/parameter_docs.h"

namespace svr::policy {

/// One description (meaning and unit) per key PolicyNodeConfig::FromConfig reads.
const std::vector<ParameterDoc>& PolicyParameterDocs();

/// deploy/config/policy.yaml, then the teleop driver's file (the teleop mapping's keys) and the
/// cil driver's (model and camera); read
/// by PolicyNodeConfig::FromConfig, described by PolicyParameterDocs().
ParameterTableSpec PolicyParameterTable();

}  // namespace svr::policy
