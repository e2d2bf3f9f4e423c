#include "svr/synthesis/synthesis_parameters.h"

#include <gtest/gtest.h>

#include <string>

#include "generated_block.h"

namespace svr::synthesis {
namespace {

// The README's parameter table is for operators; this keeps it equal to what the code reads.
TEST(SynthesisParameters, ReadmeHoldsTheGeneratedTable) {
  const std::string source = SVR_SOURCE_DIR;
  EXPECT_EQ(svr::testing::GeneratedBlock(source + "/services/synthesis/README.md", "svr docs parameters synthesis"),
            RenderParameterTables(SynthesisParameterTable(), source))
      << "services/synthesis/README.md is out of date: put the output of "
         "`build/tools/svr/svr docs parameters synthesis` (run in the source tree) between its markers";
}

}  // namespace
}  // namespace svr::synthesis
