#include "svr/recorder/recorder_parameters.h"

#include <gtest/gtest.h>

#include <string>

#include "generated_block.h"

namespace svr::recorder {
namespace {

// The README's parameter table is for operators; this keeps it equal to what the code reads.
TEST(RecorderParameters, ReadmeHoldsTheGeneratedTable) {
  const std::string source = SVR_SOURCE_DIR;
  EXPECT_EQ(svr::testing::GeneratedBlock(source + "/services/recorder/README.md", "svr docs parameters recorder"),
            RenderParameterTables(RecorderParameterTable(), source))
      << "services/recorder/README.md is out of date: put the output of "
         "`build/tools/svr/svr docs parameters recorder` (run in the source tree) between its markers";
}

}  // namespace
}  // namespace svr::recorder
