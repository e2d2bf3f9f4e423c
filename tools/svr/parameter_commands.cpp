#include "parameter_commands.h"

#include <filesystem>
#include <stdexcept>

#include "svr/base/parameter_docs.h"
// The cores this build has (tools/svr/CMakeLists.txt defines SVR_HAS_<CORE>_CORE for each).
#ifdef SVR_HAS_COLOCATION_CORE
#include "svr/colocation/colocation_parameters.h"
#endif
#ifdef SVR_HAS_GATEWAY_CORE
#include "svr/gateway/gateway_parameters.h"
#endif
#ifdef SVR_HAS_POLICY_CORE
#include "svr/policy/policy_parameters.h"
#endif
#ifdef SVR_HAS_RECORDER_CORE
#include "svr/recorder/recorder_parameters.h"
#endif
#ifdef SVR_HAS_SYNTHESIS_CORE
#include "svr/synthesis/synthesis_parameters.h"
#endif
#ifdef SVR_HAS_VIRTUAL_WORLD_CORE
#include "svr/virtual_world/virtual_world_parameters.h"
#endif

namespace svr::cli {
namespace {

std::vector<ParameterTableSpec> Tables() {
  std::vector<ParameterTableSpec> tables;
#ifdef SVR_HAS_GATEWAY_CORE
  tables.push_back(gateway::GatewayParameterTable());
#endif
#ifdef SVR_HAS_COLOCATION_CORE
  tables.push_back(colocation::ColocationParameterTable());
#endif
#ifdef SVR_HAS_VIRTUAL_WORLD_CORE
  tables.push_back(virtual_world::VirtualWorldParameterTable());
#endif
#ifdef SVR_HAS_SYNTHESIS_CORE
  tables.push_back(synthesis::SynthesisParameterTable());
#endif
#ifdef SVR_HAS_POLICY_CORE
  tables.push_back(policy::PolicyParameterTable());
#endif
#ifdef SVR_HAS_RECORDER_CORE
  tables.push_back(recorder::RecorderParameterTable());
#endif
  return tables;
}

}  // namespace

std::vector<std::string> ParameterServices() {
  std::vector<std::string> names;
  for (const ParameterTableSpec& table : Tables()) names.push_back(table.service);
  return names;
}

std::string RenderServiceParameters(const std::string& service, const std::string& source_dir) {
  if (!std::filesystem::is_directory(std::filesystem::path(source_dir) / "deploy" / "config")) {
    throw std::invalid_argument(source_dir + " has no deploy/config: run in the source tree or give --source-dir");
  }
  for (const ParameterTableSpec& table : Tables()) {
    if (table.service == service) return RenderParameterTables(table, source_dir);
  }
  throw std::invalid_argument("no parameter table for service '" + service + "' in this build");
}

}  // namespace svr::cli
