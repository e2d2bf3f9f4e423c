#include "svr/policy/policy_parameters.h"

#include <gtest/gtest.h>

#include <string>

#include "generated_block.h"

namespace svr::policy {
namespace {

// The README's parameter table is for operators; this keeps it equal to what the code reads.
TEST(PolicyParameters, ReadmeHoldsTheGeneratedTable) {
  const std::string source = SVR_SOURCE_DIR;
  EXPECT_EQ(svr::testing::GeneratedBlock(source + "/services/policy/README.md", "svr docs parameters policy"),
            RenderParameterTables(PolicyParameterTable(), source))
      << "services/policy/README.md is out of date: put the output of "
         "`build/tools/svr/svr docs parameters policy` (run in the source tree) between its markers";
}

}  // namespace
}  // namespace svr::policy
