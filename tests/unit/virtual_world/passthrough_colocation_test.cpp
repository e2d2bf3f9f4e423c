#include <cmath>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "svr/virtual_world/passthrough_colocation.h"
#include "svr/world/perturbation.h"
#include "svr/world/world_loader.h"

namespace svr::virtual_world {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kMs = 1'000'000;
constexpr double kTol = 1e-12;  // a 4x4 product of order-1 values

PhysicalPoseSample Physical(std::int64_t t_ns, double x, double y, double yaw) {
  PhysicalPoseSample s;
  s.t_ns = t_ns;
  s.X_physical_base = PlanarTransform(x, y, yaw);
  return s;
}

TEST(PassthroughColocation, MapsAKnownPoseThroughAKnownCalibration) {
  PassthroughConfig config;
  config.X_virtual_physical = PlanarTransform(1.0, 2.0, kPi / 2);
  PassthroughColocation passthrough(config);
  PhysicalPoseSample sample = Physical(10 * kMs, 1.0, 0.0, 0.1);
  sample.v_physical_base = Eigen::Vector3d(0.5, 0, 0);
  sample.w_physical_base = Eigen::Vector3d(0, 0, 0.3);
  const std::vector<PoseSample> out = passthrough.Push(sample);
  ASSERT_EQ(out.size(), 1U);
  // p_V = R(90 deg) (1, 0) + (1, 2) = (1, 3); yaw 0.1 + pi/2; v turned by 90 deg: (0, 0.5).
  EXPECT_EQ(out[0].t_ns, 10 * kMs);
  EXPECT_NEAR(out[0].p_virtual_base.x(), 1.0, kTol);
  EXPECT_NEAR(out[0].p_virtual_base.y(), 3.0, kTol);
  EXPECT_NEAR(out[0].Yaw(), 0.1 + kPi / 2, kTol);
  EXPECT_NEAR(out[0].v_virtual_base.x(), 0.0, kTol);
  EXPECT_NEAR(out[0].v_virtual_base.y(), 0.5, kTol);
  EXPECT_NEAR(out[0].w_virtual_base.z(), 0.3, kTol);
}

TEST(PassthroughColocation, TheInverseOfThePerturbationsTruthUndoesIt) {
  // A point of a twin object, moved into the physical world by the true X_physical_virtual,
  // comes back to where it was in the twin.
  const world::World physical = world::LoadPhysicalWorld(SVR_SOURCE_DIR "/deploy/worlds/mocam_city.yaml",
                                                         SVR_SOURCE_DIR "/deploy/worlds/mocam_city.physical.yaml");
  ASSERT_FALSE(physical.X_physical_virtual.isApprox(Eigen::Isometry3d::Identity()));
  PassthroughConfig config;
  config.X_virtual_physical = physical.X_physical_virtual.inverse();
  const PassthroughColocation passthrough(config);
  const Eigen::Isometry3d X_virtual_base = PlanarTransform(-1.2, 0.7, 0.4);
  PhysicalPoseSample sample;
  sample.X_physical_base = physical.X_physical_virtual * X_virtual_base;
  const PoseSample mapped = passthrough.Map(sample);
  EXPECT_TRUE(mapped.X_virtual_base().isApprox(X_virtual_base, 1e-12));
}

TEST(PassthroughColocation, DecimatesToTheOutputRate) {
  PassthroughConfig config;
  config.output_rate_hz = 5;
  PassthroughColocation passthrough(config);
  std::vector<std::int64_t> stamps;
  for (int i = 0; i < 200; ++i) {  // 100 Hz for 2 s
    for (const PoseSample& s : passthrough.Push(Physical(1000 * kMs + i * 10 * kMs, i * 0.01, 0, 0))) {
      stamps.push_back(s.t_ns);
    }
  }
  // One output per 200 ms slot from the first input: 1.0, 1.2, ..., 2.8 s.
  ASSERT_EQ(stamps.size(), 10U);
  for (std::size_t k = 0; k < stamps.size(); ++k) EXPECT_EQ(stamps[k], 1000 * kMs + static_cast<std::int64_t>(k) * 200 * kMs);
}

TEST(PassthroughColocation, EveryInputPassesAtRateZero) {
  PassthroughColocation passthrough(PassthroughConfig{});
  int outputs = 0;
  for (int i = 0; i < 7; ++i) outputs += static_cast<int>(passthrough.Push(Physical(i * 3 * kMs, 0, 0, 0)).size());
  EXPECT_EQ(outputs, 7);
}

TEST(PassthroughColocation, LatencyReleasesSamplesLateWithTheirOwnStamps) {
  PassthroughConfig config;
  config.latency_ns = 50 * kMs;
  PassthroughColocation passthrough(config);
  std::vector<std::pair<std::int64_t, std::int64_t>> released;  // (input time, output stamp)
  for (int i = 0; i <= 10; ++i) {
    const std::int64_t t = i * 10 * kMs;
    for (const PoseSample& s : passthrough.Push(Physical(t, 0, 0, 0))) released.emplace_back(t, s.t_ns);
  }
  // Inputs every 10 ms; the one stamped 0 leaves with the input at 50 ms, and so on.
  ASSERT_EQ(released.size(), 6U);
  for (const auto& [input, stamp] : released) EXPECT_EQ(input - stamp, 50 * kMs);
}

TEST(PassthroughColocation, NoiseIsSeededAndHasTheConfiguredSpread) {
  PassthroughConfig config;
  config.position_noise_sigma_m = 0.05;
  config.yaw_noise_sigma_rad = 0.02;
  config.seed = 7;
  PassthroughColocation a(config);
  PassthroughColocation b(config);
  double sum_x2 = 0;
  double sum_yaw2 = 0;
  constexpr int kN = 4000;
  for (int i = 0; i < kN; ++i) {
    const PhysicalPoseSample s = Physical(i * kMs, 0, 0, 0);
    const PoseSample pa = a.Push(s).at(0);
    const PoseSample pb = b.Push(s).at(0);
    ASSERT_EQ(pa.p_virtual_base, pb.p_virtual_base);  // same seed, same draws
    sum_x2 += pa.p_virtual_base.x() * pa.p_virtual_base.x();
    sum_yaw2 += pa.Yaw() * pa.Yaw();
  }
  // The sample std dev of 4000 normals is within ~1.1 % (1 sigma) of the true one; 5 % is
  // more than 4 sigma.
  EXPECT_NEAR(std::sqrt(sum_x2 / kN), 0.05, 0.05 * 0.05);
  EXPECT_NEAR(std::sqrt(sum_yaw2 / kN), 0.02, 0.02 * 0.05);
}

TEST(PassthroughColocation, RejectsNonIncreasingTimesAndBadConfigs) {
  PassthroughColocation passthrough(PassthroughConfig{});
  passthrough.Push(Physical(10, 0, 0, 0));
  try {
    passthrough.Push(Physical(10, 0, 0, 0));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("sample time 10 ns is not after the previous sample's 10 ns"));
  }
  PassthroughConfig bad;
  bad.output_rate_hz = -1;
  EXPECT_THROW(PassthroughColocation{bad}, std::invalid_argument);
  PassthroughConfig sheared;
  sheared.X_virtual_physical.linear()(0, 1) = 0.5;
  try {
    PassthroughColocation p(sheared);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("X_virtual_physical's rotation is not a proper rotation"));
  }
}

}  // namespace
}  // namespace svr::virtual_world
