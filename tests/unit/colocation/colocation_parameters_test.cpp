#include "svr/colocation/colocation_parameters.h"

#include <gtest/gtest.h>

#include <string>

#include "generated_block.h"

namespace svr::colocation {
namespace {

// The README's parameter table is for operators; this keeps it equal to what the code reads.
TEST(ColocationParameters, ReadmeHoldsTheGeneratedTable) {
  const std::string source = SVR_SOURCE_DIR;
  EXPECT_EQ(svr::testing::GeneratedBlock(source + "/services/colocation/README.md", "svr docs parameters colocation"),
            RenderParameterTables(ColocationParameterTable(), source))
      << "services/colocation/README.md is out of date: put the output of "
         "`build/tools/svr/svr docs parameters colocation` (run in the source tree) between its markers";
}

}  // namespace
}  // namespace svr::colocation
