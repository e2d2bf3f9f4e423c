#include "svr/gateway/rejection_log.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace svr::gateway {
namespace {

TEST(ShouldLogRejection, LogsTheFirstFiveThenEveryHundredth) {
  std::vector<std::uint64_t> logged;
  for (std::uint64_t count = 1; count <= 300; ++count) {
    if (ShouldLogRejection(count)) logged.push_back(count);
  }
  EXPECT_EQ(logged, (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 100, 200, 300}));
}

}  // namespace
}  // namespace svr::gateway
