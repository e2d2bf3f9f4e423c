#include "svr/gateway/gateway_parameters.h"

#include <gtest/gtest.h>

#include <string>

#include "generated_block.h"

namespace svr::gateway {
namespace {

// The README's parameter table is for operators; this keeps it equal to what the code reads.
TEST(GatewayParameters, ReadmeHoldsTheGeneratedTable) {
  const std::string source = SVR_SOURCE_DIR;
  EXPECT_EQ(svr::testing::GeneratedBlock(source + "/services/sensor_gateway/README.md", "svr docs parameters sensor_gateway"),
            RenderParameterTables(GatewayParameterTable(), source))
      << "services/sensor_gateway/README.md is out of date: put the output of "
         "`build/tools/svr/svr docs parameters sensor_gateway` (run in the source tree) between its markers";
}

}  // namespace
}  // namespace svr::gateway
