#pragma once

// The colocation service's parameters for people: what each key of its configuration file
// means, and which files `svr docs parameters colocation` renders the README table from.

#include <vector>

#include "svr/base/parameter_docs.h"

namespace svr::colocation {

/// One description (meaning and unit) per key ColocationNodeConfig::FromConfig reads.
const std::vector<ParameterDoc>& ColocationParameterDocs();

/// deploy/config/colocation.yaml, then the file that reaches the lio_gicp baseline's and the
/// configured initial pose's keys; read by ColocationNodeConfig::FromConfig and described by
/// ColocationParameterDocs().
ParameterTableSpec ColocationParameterTable();

}  // namespace svr::colocation
