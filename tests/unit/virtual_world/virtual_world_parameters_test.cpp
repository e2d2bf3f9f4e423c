#include "svr/virtual_world/virtual_world_parameters.h"

#include <gtest/gtest.h>

#include <string>

#include "generated_block.h"

namespace svr::virtual_world {
namespace {

// The README's parameter table is for operators; this keeps it equal to what the code reads.
TEST(VirtualWorldParameters, ReadmeHoldsTheGeneratedTable) {
  const std::string source = SVR_SOURCE_DIR;
  EXPECT_EQ(svr::testing::GeneratedBlock(source + "/services/virtual_world/README.md", "svr docs parameters virtual_world"),
            RenderParameterTables(VirtualWorldParameterTable(), source))
      << "services/virtual_world/README.md is out of date: put the output of "
         "`build/tools/svr/svr docs parameters virtual_world` (run in the source tree) between its markers";
}

}  // namespace
}  // namespace svr::virtual_world
