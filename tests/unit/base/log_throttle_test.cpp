#include "svr/base/log_throttle.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace svr::base {
namespace {

TEST(WorthALogLine, LogsTheFirstFiveThenEveryHundredth) {
  std::vector<std::uint64_t> logged;
  for (std::uint64_t count = 0; count <= 300; ++count) {
    if (WorthALogLine(count)) logged.push_back(count);
  }
  EXPECT_EQ(logged, (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 100, 200, 300}));
}

}  // namespace
}  // namespace svr::base
