#pragma once

// `svr docs parameters <service>`: a service's parameter table, rendered from its core's
// description table and shipped configuration files (svr/base/parameter_docs.h).

#include <string>
#include <vector>

namespace svr::cli {

/// The services this build of svr can render, as `svr docs parameters` names them.
std::vector<std::string> ParameterServices();

/// The markdown of @p service's README `## Parameters` block, reading the configuration files
/// under @p source_dir (the source tree).
/// @throws std::invalid_argument for an unknown service or a folder without deploy/config;
///   what RenderParameterTables throws.
std::string RenderServiceParameters(const std::string& service, const std::string& source_dir);

}  // namespace svr::cli
