#pragma once

// The synthesis service's parameters for people: what each key of its configuration file
// means, and which file `svr docs parameters synthesis` renders the README table from.

#include <vector>

#include "svr/base/parameter_docs.h"

namespace svr::synthesis {

/// One description (meaning and unit) per key SynthesisNodeConfig::FromConfig reads.
const std::vector<ParameterDoc>& SynthesisParameterDocs();

/// deploy/config/synthesis.yaml (it reaches every key), read by SynthesisNodeConfig::FromConfig
/// and described by SynthesisParameterDocs().
ParameterTableSpec SynthesisParameterTable();

}  // namespace svr::synthesis
