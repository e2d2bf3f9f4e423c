// NewestSlot: the worker gets the newest pair only, and every pair it supersedes is counted.

#include <gtest/gtest.h>

#include <vector>

#include "svr/synthesis/newest_slot.h"

namespace svr::synthesis {
namespace {

TEST(NewestSlot, KeepsTheLastOfferedAndCountsWhatItSupersedes) {
  NewestSlot<int> slot;
  EXPECT_FALSE(slot.has_value());
  EXPECT_EQ(slot.Offer({}), 0U);  // nothing offered: nothing held, nothing superseded
  EXPECT_FALSE(slot.has_value());
  EXPECT_EQ(slot.Offer({1, 2, 3}), 2U);  // 1 and 2
  EXPECT_EQ(slot.Offer({4}), 1U);        // 3, never taken
  ASSERT_TRUE(slot.has_value());
  EXPECT_EQ(slot.Take(), 4);
  EXPECT_FALSE(slot.has_value());
  EXPECT_EQ(slot.Take(), std::nullopt);
  EXPECT_EQ(slot.Offer({5}), 0U);  // the slot was empty
  EXPECT_EQ(slot.Take(), 5);
}

}  // namespace
}  // namespace svr::synthesis
