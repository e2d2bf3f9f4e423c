// ApproximateTimePairer: nearest partner within the bound, unpaired frames counted and never
// paired with a stale partner, waiting and its limit, out-of-order frames, bad stamps.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

#include "svr/synthesis/frame_pairer.h"

namespace svr::synthesis {
namespace {

using Pairer = ApproximateTimePairer<int, int>;

PairingConfig Bound(double max_offset_s, std::size_t max_pending = 8) {
  PairingConfig config;
  config.max_offset_s = max_offset_s;
  config.max_pending = max_pending;
  return config;
}

TEST(ApproximateTimePairer, PairsEachRealFrameWithTheNearestVirtualFrame) {
  Pairer pairer(Bound(0.03));
  EXPECT_TRUE(pairer.AddReal(1.00, 10).empty());  // nothing virtual yet: waits
  EXPECT_TRUE(pairer.AddVirtual(0.98, 20).empty());  // older than the real frame: may improve
  const auto pairs = pairer.AddVirtual(1.01, 21);     // 10 ms away beats 20 ms: decided
  ASSERT_EQ(pairs.size(), 1U);
  EXPECT_EQ(pairs[0].real, 10);
  EXPECT_EQ(pairs[0].virtual_frame, 21);
  EXPECT_DOUBLE_EQ(pairs[0].real_stamp_s, 1.00);
  EXPECT_DOUBLE_EQ(pairs[0].virtual_stamp_s, 1.01);
  // The 0.98 frame was passed over: it can never be nearer to a later real frame.
  EXPECT_EQ(pairer.counts().paired, 1U);
  EXPECT_EQ(pairer.counts().unpaired_virtual, 1U);
  EXPECT_EQ(pairer.pending_virtual(), 0U);
}

TEST(ApproximateTimePairer, NeverPairsBeyondTheBound) {
  Pairer pairer(Bound(0.02));
  pairer.AddReal(1.00, 1);
  // The only virtual frame is 50 ms late: the real frame is dropped, not paired with it.
  EXPECT_TRUE(pairer.AddVirtual(1.05, 2).empty());
  EXPECT_EQ(pairer.counts().unpaired_real, 1U);
  EXPECT_EQ(pairer.counts().paired, 0U);
  // The virtual frame stays for a later real frame it is near to; that one waits until a
  // virtual frame stamped after it shows that none nearer will come.
  EXPECT_TRUE(pairer.AddReal(1.06, 3).empty());
  const auto pairs = pairer.AddVirtual(1.10, 4);
  ASSERT_EQ(pairs.size(), 1U);
  EXPECT_EQ(pairs[0].real, 3);
  EXPECT_EQ(pairs[0].virtual_frame, 2);
}

TEST(ApproximateTimePairer, DropsVirtualFramesTooOldForAnyRealFrame) {
  Pairer pairer(Bound(0.01));
  pairer.AddVirtual(0.90, 1);
  pairer.AddVirtual(0.95, 2);
  const auto pairs = pairer.AddReal(1.00, 3);
  EXPECT_TRUE(pairs.empty());
  EXPECT_EQ(pairer.counts().unpaired_virtual, 2U);
  EXPECT_EQ(pairer.pending_real(), 1U);  // waits for its own virtual frame
  EXPECT_EQ(pairer.AddVirtual(1.0, 4).size(), 1U);
}

TEST(ApproximateTimePairer, ExactBoundIsStillAPair) {
  Pairer pairer(Bound(0.25));
  pairer.AddReal(1.0, 1);
  EXPECT_EQ(pairer.AddVirtual(1.25, 2).size(), 1U);
}

TEST(ApproximateTimePairer, GivesUpOnRealFramesBeyondMaxPending) {
  Pairer pairer(Bound(0.01, 2));
  pairer.AddReal(1.0, 1);
  pairer.AddReal(1.1, 2);
  EXPECT_EQ(pairer.counts().unpaired_real, 0U);
  pairer.AddReal(1.2, 3);  // the virtual stream has stalled: the oldest goes
  EXPECT_EQ(pairer.counts().unpaired_real, 1U);
  EXPECT_EQ(pairer.pending_real(), 2U);
  // A virtual frame for 1.1 still pairs with its real frame.
  const auto pairs = pairer.AddVirtual(1.1, 4);
  ASSERT_EQ(pairs.size(), 1U);
  EXPECT_EQ(pairs[0].real, 2);
}

TEST(ApproximateTimePairer, CountsAndDropsOutOfOrderFrames) {
  Pairer pairer(Bound(0.01));
  pairer.AddReal(2.0, 1);
  pairer.AddReal(1.0, 2);
  pairer.AddVirtual(2.0, 3);
  pairer.AddVirtual(1.5, 4);
  EXPECT_EQ(pairer.counts().out_of_order, 2U);
  EXPECT_EQ(pairer.counts().paired, 1U);
}

TEST(ApproximateTimePairer, PairsAStreamWithJitteredRenderingDelay) {
  // 10 Hz real frames; the virtual world renders each within +-15 ms of its stamp and one
  // frame is lost: 9 pairs, the orphan counted.
  Pairer pairer(Bound(0.02));
  std::size_t pairs = 0;
  const double jitter[10] = {0.01, -0.012, 0.0, 0.015, -0.005, 0.002, 0.0, -0.014, 0.011, 0.003};
  for (int i = 0; i < 10; ++i) {
    pairs += pairer.AddReal(0.1 * i, i).size();
    if (i != 4) pairs += pairer.AddVirtual(0.1 * i + jitter[i], 100 + i).size();
  }
  pairs += pairer.AddVirtual(1.05, 200).size();  // flushes the last real frame
  EXPECT_EQ(pairs, 9U);
  EXPECT_EQ(pairer.counts().paired, 9U);
  EXPECT_EQ(pairer.counts().unpaired_real, 1U);
}

TEST(ApproximateTimePairer, RejectsBadStampsAndConfigs) {
  Pairer pairer(Bound(0.01));
  EXPECT_THAT([&] { pairer.AddReal(std::nan(""), 1); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("real frame stamp must be finite")));
  EXPECT_THAT([] { Pairer p(Bound(-0.1)); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("max_offset_s must be finite and >= 0, got -0.1")));
  EXPECT_THAT([] { Pairer p(Bound(0.1, 0)); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("max_pending must be >= 1")));
}

}  // namespace
}  // namespace svr::synthesis
