#include "svr/colocation/lis_filter.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "svr/geometry/so3.h"
#include "synthetic_room.h"

namespace svr::colocation {
namespace {

using testing::PlanarPose;
using testing::RoomPoints;
using testing::SeenFrom;

constexpr double kDeg = M_PI / 180.0;

NavState StateAt(const Eigen::Isometry3d& X_odom_imu) {
  NavState x;
  x.p = X_odom_imu.translation();
  x.q = Eigen::Quaterniond(X_odom_imu.linear());
  return x;
}

PlaneResidual SomeResidual() {
  PlaneResidual r;
  r.point_imu = Eigen::Vector3d(1.2, -0.7, 0.4);
  r.plane.normal = Eigen::Vector3d(0.3, 0.9, -0.2).normalized();
  r.plane.offset = 0.35;
  return r;
}

TEST(ResidualJacobians, RealResidualMatchesNumericalDifferentiation) {
  NavState x = StateAt(PlanarPose(0.4, -0.2, 0.7, 0.1));
  x.q = x.q * geometry::ExpQuaternion(Eigen::Vector3d(0.05, -0.03, 0));
  const PlaneResidual r = SomeResidual();
  const auto f = [&](const NavState& s) { return r.plane.SignedDistance(s.X_odom_imu() * r.point_imu); };
  const auto J = RealResidualJacobian(x, r);
  const double h = 1e-6;
  for (int j = 0; j < kStateDim; ++j) {
    ErrorVector e = ErrorVector::Zero();
    e(j) = h;
    const double numeric = (f(BoxPlus(x, e)) - f(BoxPlus(x, -e))) / (2 * h);
    EXPECT_NEAR(J(j), numeric, 1e-8) << "column " << j;
  }
}

TEST(ResidualJacobians, DriftResidualMatchesNumericalDifferentiation) {
  const NavState x = StateAt(PlanarPose(0.4, -0.2, 0.7, 0.1));
  const Eigen::Isometry3d T = PlanarPose(0.18, 0.24, 2 * kDeg);
  const PlaneResidual r = SomeResidual();
  const auto f = [&](const NavState& s, const Eigen::Isometry3d& X) {
    return r.plane.SignedDistance(X * (s.X_odom_imu() * r.point_imu));
  };
  const auto J = DriftResidualJacobian(x, T, r);
  const double h = 1e-6;
  for (int j = 0; j < kStateDim + 6; ++j) {
    double numeric;
    if (j < kStateDim) {
      ErrorVector e = ErrorVector::Zero();
      e(j) = h;
      numeric = (f(BoxPlus(x, e), T) - f(BoxPlus(x, -e), T)) / (2 * h);
    } else {
      Vector6d xi = Vector6d::Zero();
      xi(j - kStateDim) = h;
      numeric = (f(x, PerturbTransform(T, xi)) - f(x, PerturbTransform(T, -xi))) / (2 * h);
    }
    EXPECT_NEAR(J(j), numeric, 1e-8) << "column " << j;
  }
}

TEST(TransformDifference, InvertsPerturbTransform) {
  const Eigen::Isometry3d T = PlanarPose(0.18, 0.24, 2 * kDeg);
  Vector6d xi;
  xi << 0.01, -0.02, 0.003, 0.001, -0.002, 0.03;
  EXPECT_LT((TransformDifference(PerturbTransform(T, xi), T) - xi).norm(), 1e-12);
}

// The paper's drift term alone: the robot's real state is known, the virtual map is the
// room in V, the real points see the room through the true transform; starting from the
// identity the drift solver must find T_true = (0.3 m, 2 deg).
struct DriftFixture : ::testing::Test {
  const Eigen::Isometry3d T_true = PlanarPose(0.18, 0.24, 2 * kDeg);
  const Eigen::Isometry3d X_odom_imu = PlanarPose(0.3, -0.4, 0.5, 0.2);
  const std::vector<Eigen::Vector3d> room = RoomPoints();
  VoxelHashMap virtual_map{0.25, 20};
  std::vector<Eigen::Vector3d> points_imu;

  void SetUp() override {
    virtual_map.Insert(room);
    // The real robot sees the room at X_virtual_imu = T_true * X_odom_imu.
    points_imu = SeenFrom(T_true * X_odom_imu, room, 6.0, 7);
    ASSERT_GT(points_imu.size(), 1000u);
  }
};

TEST_F(DriftFixture, DriftSolverRecoversAKnownTransform) {
  DriftProblem problem;
  problem.prior = StateAt(X_odom_imu);
  problem.prior_information = StateMatrix::Identity() * 1e6;  // the state is known to 1 mm
  problem.transform_prior = Eigen::Isometry3d::Identity();
  problem.transform_information = Matrix6d::Identity();  // a loose calibration prior (1 m, 1 rad)
  ErrorVector dy = ErrorVector::Zero();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 30; ++i) {
    const DriftStep step = SolveDriftStep(problem, dy, T, points_imu, virtual_map, PlaneMatching{});
    dy = step.dy;
    T = step.X_virtual_odom;
    if (step.step_translation_m < 1e-5 && step.step_rotation_rad < 1e-6) break;
  }
  const Vector6d error = TransformDifference(T, T_true);
  EXPECT_LT(error.head<3>().norm(), 0.01) << "translation error " << error.head<3>().transpose();
  EXPECT_LT(error.tail<3>().norm(), 0.1 * kDeg) << "rotation error " << error.tail<3>().transpose();
  EXPECT_LT(dy.head<9>().norm(), 1e-3);  // the known state stayed put: T took the correction
}

TEST_F(DriftFixture, FilterUpdateWithOnlyTheVirtualMapAlignsTheTransform) {
  LisFilterConfig config;
  config.max_iterations = 30;
  LisFilter filter(config, ImuNoiseDensities{});
  StateMatrix P = StateMatrix::Identity() * 1e-6;
  Matrix6d transform_covariance = Matrix6d::Zero();
  transform_covariance.diagonal() << 0.25, 0.25, 0.0025, 1e-4, 1e-4, 0.01;
  filter.Initialize(0, StateAt(X_odom_imu), P, Eigen::Isometry3d::Identity(), transform_covariance);
  const VoxelHashMap empty_real_map(0.1, 10);
  const LisUpdateReport report = filter.Update(points_imu, empty_real_map, &virtual_map);
  ASSERT_TRUE(report.updated);
  EXPECT_GT(report.virtual_effective_points, 500);
  const Vector6d error = TransformDifference(filter.X_virtual_odom(), T_true);
  EXPECT_LT(error.head<3>().norm(), 0.01);
  EXPECT_LT(error.tail<3>().norm(), 0.1 * kDeg);
  // The transform's covariance shrank from the calibration prior.
  EXPECT_LT(filter.transform_covariance()(0, 0), 0.01 * transform_covariance(0, 0));
}

// The full PAM update: the real map is the room in O, the prior state is 3 cm and 1 deg off,
// T starts 0.3 m / 2 deg off. Both must come back.
TEST_F(DriftFixture, PamUpdateCorrectsStateAndTransformTogether) {
  VoxelHashMap real_map(0.1, 10);
  real_map.Insert(room);  // O coincides with the room frame for the real map
  const std::vector<Eigen::Vector3d> seen_real = SeenFrom(X_odom_imu, room, 6.0, 7);
  // Real points of the real room and the virtual room agree when T_true holds: re-use
  // the real view (the virtual map is the room moved by T_true).
  std::vector<Eigen::Vector3d> virtual_room;
  for (const auto& p : room) virtual_room.push_back(T_true * p);
  VoxelHashMap moved_virtual_map(0.25, 20);
  moved_virtual_map.Insert(virtual_room);

  LisFilterConfig config;
  config.max_iterations = 30;
  LisFilter filter(config, ImuNoiseDensities{});
  StateMatrix P = StateMatrix::Identity() * 1e-4;
  P.block<3, 3>(kPos, kPos) = Eigen::Matrix3d::Identity() * 0.05 * 0.05;
  P.block<3, 3>(kRot, kRot) = Eigen::Matrix3d::Identity() * std::pow(2 * kDeg, 2);
  Matrix6d transform_covariance = Matrix6d::Zero();
  transform_covariance.diagonal() << 0.25, 0.25, 0.0025, 1e-4, 1e-4, 0.01;
  const Eigen::Isometry3d X_prior = X_odom_imu * PlanarPose(0.03, -0.02, 1 * kDeg);
  filter.Initialize(0, StateAt(X_prior), P, Eigen::Isometry3d::Identity(), transform_covariance);
  const LisUpdateReport report = filter.Update(seen_real, real_map, &moved_virtual_map);
  ASSERT_TRUE(report.updated);
  EXPECT_GT(report.real_effective_points, 500);
  const Eigen::Isometry3d X_est = filter.state().X_odom_imu();
  EXPECT_LT((X_est.translation() - X_odom_imu.translation()).norm(), 0.005);
  EXPECT_LT(geometry::LogSO3(X_est.linear().transpose() * X_odom_imu.linear()).norm(), 0.1 * kDeg);
  const Vector6d error = TransformDifference(filter.X_virtual_odom(), T_true);
  EXPECT_LT(error.head<3>().norm(), 0.01);
  EXPECT_LT(error.tail<3>().norm(), 0.1 * kDeg);
}

// Subproblem A with residuals that are already zero: the planes pull nothing, so dx is the
// penalty's average of the prior (0) and the copy dy: with L = I, dx = rho dy / (1 + rho) in
// every block the planes do not constrain (here the accelerometer bias: 0.2 * 1 / 2 = 0.1).
TEST(SolveRealStep, WithZeroResidualsDxIsThePenaltyAverageOfPriorAndCopy) {
  RealProblem problem;
  problem.rho = 1.0;
  problem.dy = ErrorVector::Zero();
  problem.dy(kAccelBias) = 0.2;
  std::vector<PlaneResidual> residuals;
  const std::vector<Eigen::Vector3d> normals = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  for (const Eigen::Vector3d& n : normals) {
    PlaneResidual r;
    r.point_imu = 2.0 * n;
    r.point_map = r.point_imu;
    r.plane.normal = n;
    r.plane.offset = -2.0;  // the point lies on the plane: residual 0
    r.weight = 100;
    residuals.push_back(r);
  }
  const RealStep step = SolveRealStep(problem, ErrorVector::Zero(), residuals);
  EXPECT_EQ(step.effective_points, 3);
  EXPECT_EQ(step.mean_abs_residual_m, 0.0);
  EXPECT_NEAR(step.dx(kAccelBias), 0.1, 1e-12);
  EXPECT_NEAR(step.dx.segment<3>(kPos).norm(), 0.0, 1e-12);
  // The planes' normals x, y, z constrain position along each axis with weight 100.
  EXPECT_NEAR(step.information(kPos, kPos), 100.0, 1e-9);
  EXPECT_NEAR(step.information(kPos + 2, kPos + 2), 100.0, 1e-9);
  EXPECT_THROW(SolveRealStep(problem, ErrorVector::Zero(), {}), std::invalid_argument);
}

TEST(IsDegenerate, AnUnconstrainedPoseDirectionIsDegenerate) {
  const StateMatrix even = 5.0 * StateMatrix::Identity();
  EXPECT_FALSE(IsDegenerate(even, 1e-3));
  StateMatrix corridor = even;
  corridor(kPos, kPos) = 1e-6;  // nothing along x: a long featureless corridor
  EXPECT_TRUE(IsDegenerate(corridor, 1e-3));
  EXPECT_TRUE(IsDegenerate(StateMatrix::Zero(), 1e-3));
  // Blocks outside position and angle do not count.
  StateMatrix biases_free = even;
  biases_free(kAccelBias, kAccelBias) = 0;
  EXPECT_FALSE(IsDegenerate(biases_free, 1e-3));
}

TEST(LisFilter, WithoutMapsTheUpdateKeepsThePrior) {
  LisFilter filter(LisFilterConfig{}, ImuNoiseDensities{});
  filter.Initialize(0, NavState{}, StateMatrix::Identity(), Eigen::Isometry3d::Identity(), Matrix6d::Identity());
  const VoxelHashMap empty(0.1, 10);
  EXPECT_FALSE(filter.Update({{1, 0, 0}}, empty, nullptr).updated);
}

TEST(LisFilterConfig, RejectsBadValues) {
  LisFilterConfig config;
  config.rho = 0;
  EXPECT_THROW(config.Validate(), std::invalid_argument);
  config = LisFilterConfig{};
  config.real.neighbours = 2;
  EXPECT_THROW(config.Validate(), std::invalid_argument);
  config = LisFilterConfig{};
  config.max_iterations = 0;
  EXPECT_THROW(LisFilter(config, ImuNoiseDensities{}), std::invalid_argument);
}

}  // namespace
}  // namespace svr::colocation
