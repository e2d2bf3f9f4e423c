#pragma once

// The recorder's parameters for people: what each key of its configuration file means, and
// which file `svr docs parameters recorder` renders the README table from.

#include <vector>

#include "svr/base/parameter_docs.h"

namespace svr::recorder {

/// One description (meaning and unit) per key RecorderConfig::FromConfig reads.
const std::vector<ParameterDoc>& RecorderParameterDocs();

/// deploy/config/recorder.yaml (it reaches every key), read by RecorderConfig::FromConfig and
/// described by RecorderParameterDocs().
ParameterTableSpec RecorderParameterTable();

}  // namespace svr::recorder
