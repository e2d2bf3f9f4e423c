#include "svr/colocation/lis_filter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "svr/geometry/so3.h"

namespace svr::colocation {

using geometry::ExpSO3;
using geometry::Hat;
using JointMatrix = Eigen::Matrix<double, kStateDim + 6, kStateDim + 6>;
using JointVector = Eigen::Matrix<double, kStateDim + 6, 1>;

namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("colocation filter: " + what);
}

double HuberWeight(double residual, double huber) {
  const double a = std::abs(residual);
  return a <= huber ? 1.0 : huber / a;
}

StateMatrix SymmetricInverse(const StateMatrix& M) {
  StateMatrix inverse = M.ldlt().solve(StateMatrix::Identity());
  return 0.5 * (inverse + inverse.transpose());
}

// A point's residual depends only on a few 3-blocks of the error state: the sums over points
// are taken in that compact space (6 or 12 columns instead of 18 or 24, 9x fewer products
// for the real points) and scattered into the full matrices once.
using RealCompact = Eigen::Matrix<double, 1, 6>;    // [dp, dtheta]
using DriftCompact = Eigen::Matrix<double, 1, 12>;  // [dp, dtheta, tau, phi]
constexpr std::array<int, 2> kRealBlocks = {kPos, kRot};
constexpr std::array<int, 4> kDriftBlocks = {kPos, kRot, kStateDim, kStateDim + 3};

RealCompact RealCompactJacobian(const Eigen::Matrix3d& R, const PlaneResidual& residual) {
  RealCompact J;
  const Eigen::RowVector3d n = residual.plane.normal.transpose();
  J << n, -n * R * Hat(residual.point_imu);
  return J;
}

DriftCompact DriftCompactJacobian(const Eigen::Matrix3d& R, const Eigen::Vector3d& p, const Eigen::Isometry3d& X_virtual_odom,
                                  const PlaneResidual& residual) {
  DriftCompact J;
  const Eigen::RowVector3d n = residual.plane.normal.transpose();
  const Eigen::Matrix3d& R_T = X_virtual_odom.linear();
  const Eigen::Vector3d p_odom = R * residual.point_imu + p;
  J << n * R_T, -n * R_T * R * Hat(residual.point_imu), n, -n * Hat(R_T * p_odom);
  return J;
}

/// Adds the compact 3B x 3B matrix @p h and vector @p g into @p H and @p G at the blocks'
/// positions @p starts.
template <std::size_t B, int N>
void Scatter(const Eigen::Matrix<double, 3 * B, 3 * B>& h, const Eigen::Matrix<double, 3 * B, 1>& g,
             const std::array<int, B>& starts, Eigen::Matrix<double, N, N>& H, Eigen::Matrix<double, N, 1>& G) {
  for (std::size_t i = 0; i < B; ++i) {
    G.template segment<3>(starts[i]) += g.template segment<3>(3 * i);
    for (std::size_t j = 0; j < B; ++j) H.template block<3, 3>(starts[i], starts[j]) += h.template block<3, 3>(3 * i, 3 * j);
  }
}

template <std::size_t B, int N>
Eigen::Matrix<double, 3 * B, 1> Gather(const Eigen::Matrix<double, N, 1>& v, const std::array<int, B>& starts) {
  Eigen::Matrix<double, 3 * B, 1> out;
  for (std::size_t i = 0; i < B; ++i) out.template segment<3>(3 * i) = v.template segment<3>(starts[i]);
  return out;
}

std::vector<Eigen::Vector3d> Transform(const Eigen::Isometry3d& X, const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points) out.push_back(X * p);
  return out;
}

}  // namespace

void PlaneMatching::Validate(const char* name) const {
  const std::string prefix = std::string(name) + ".";
  Require(neighbours >= 3 && neighbours <= VoxelHashMap::kMaxNeighbours,
          prefix + "neighbours must be in [3, 8], got " + std::to_string(neighbours));
  Require(std::isfinite(max_neighbour_m) && max_neighbour_m > 0, prefix + "max_neighbour_m must be > 0");
  Require(std::isfinite(max_thickness_m) && max_thickness_m > 0, prefix + "max_thickness_m must be > 0");
  Require(std::isfinite(max_residual_m) && max_residual_m > 0, prefix + "max_residual_m must be > 0");
  Require(std::isfinite(sigma_m) && sigma_m > 0, prefix + "sigma_m must be > 0");
  Require(std::isfinite(huber_m) && huber_m > 0, prefix + "huber_m must be > 0");
}

void LisFilterConfig::Validate() const {
  real.Validate("real");
  virtual_.Validate("virtual");
  Require(max_iterations >= 1, "max_iterations must be >= 1, got " + std::to_string(max_iterations));
  Require(std::isfinite(converged_position_m) && converged_position_m > 0, "converged_position_m must be > 0");
  Require(std::isfinite(converged_rotation_rad) && converged_rotation_rad > 0, "converged_rotation_rad must be > 0");
  Require(std::isfinite(rho) && rho > 0, "rho must be > 0, got " + std::to_string(rho));
  Require(std::isfinite(rho_growth) && rho_growth >= 1, "rho_growth must be >= 1, got " + std::to_string(rho_growth));
  Require(std::isfinite(rho_max) && rho_max >= rho, "rho_max must be >= rho");
  Require(drift_point_stride >= 1, "drift_point_stride must be >= 1");
  Require(min_effective_points >= 6, "min_effective_points must be >= 6 (a pose has 6 degrees of freedom)");
  Require(transform_walk_translation.allFinite() && (transform_walk_translation.array() >= 0).all(),
          "transform_walk_translation must be finite and >= 0");
  Require(transform_walk_rotation.allFinite() && (transform_walk_rotation.array() >= 0).all(),
          "transform_walk_rotation must be finite and >= 0");
  Require(std::isfinite(degenerate_ratio) && degenerate_ratio >= 0, "degenerate_ratio must be >= 0");
}

Eigen::Isometry3d PerturbTransform(const Eigen::Isometry3d& X, const Vector6d& xi) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = ExpSO3(xi.tail<3>()) * X.linear();
  out.translation() = X.translation() + xi.head<3>();
  return out;
}

Vector6d TransformDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  Vector6d xi;
  xi.head<3>() = a.translation() - b.translation();
  xi.tail<3>() = geometry::LogSO3(a.linear() * b.linear().transpose());
  return xi;
}

std::vector<PlaneResidual> AssociatePlanes(const std::vector<Eigen::Vector3d>& points_imu,
                                           const std::vector<Eigen::Vector3d>& points_map, const VoxelHashMap& map,
                                           const PlaneMatching& matching) {
  std::vector<PlaneResidual> residuals;
  residuals.reserve(points_imu.size());
  VoxelHashMap::Neighbours neighbours;
  const double sigma2 = matching.sigma_m * matching.sigma_m;
  for (std::size_t i = 0; i < points_imu.size(); ++i) {
    const int found =
        map.Nearest(points_map[i], matching.neighbours, matching.max_neighbour_m, neighbours, matching.search);
    if (found < matching.neighbours) continue;
    const std::optional<Plane> plane = FitPlane(neighbours.data(), found, matching.max_thickness_m);
    if (!plane) continue;
    const double r = plane->SignedDistance(points_map[i]);
    if (std::abs(r) > matching.max_residual_m) continue;
    residuals.push_back({points_imu[i], points_map[i], *plane, r, HuberWeight(r, matching.huber_m) / sigma2});
  }
  return residuals;
}

std::vector<PlaneResidual> Reevaluate(const std::vector<PlaneResidual>& associations, const Eigen::Isometry3d& X_map_imu,
                                      const PlaneMatching& matching) {
  std::vector<PlaneResidual> out;
  out.reserve(associations.size());
  const double sigma2 = matching.sigma_m * matching.sigma_m;
  for (PlaneResidual r : associations) {
    r.point_map = X_map_imu * r.point_imu;
    r.residual = r.plane.SignedDistance(r.point_map);
    if (std::abs(r.residual) > matching.max_residual_m) continue;
    r.weight = HuberWeight(r.residual, matching.huber_m) / sigma2;
    out.push_back(r);
  }
  return out;
}

Eigen::Matrix<double, 1, kStateDim> RealResidualJacobian(const NavState& x, const PlaneResidual& residual) {
  Eigen::Matrix<double, 1, kStateDim> J = Eigen::Matrix<double, 1, kStateDim>::Zero();
  const RealCompact compact = RealCompactJacobian(x.q.toRotationMatrix(), residual);
  for (std::size_t b = 0; b < kRealBlocks.size(); ++b) J.segment<3>(kRealBlocks[b]) = compact.segment<3>(3 * b);
  return J;
}

Eigen::Matrix<double, 3, kStateDim> BodyVelocityJacobian(const NavState& x) {
  Eigen::Matrix<double, 3, kStateDim> J = Eigen::Matrix<double, 3, kStateDim>::Zero();
  const Eigen::Matrix3d R = x.q.toRotationMatrix();
  J.block<3, 3>(0, kVel) = R.transpose();
  J.block<3, 3>(0, kRot) = Hat(R.transpose() * x.v);
  return J;
}

Eigen::Matrix<double, 1, kStateDim + 6> DriftResidualJacobian(const NavState& x, const Eigen::Isometry3d& X_virtual_odom,
                                                              const PlaneResidual& residual) {
  Eigen::Matrix<double, 1, kStateDim + 6> J = Eigen::Matrix<double, 1, kStateDim + 6>::Zero();
  const DriftCompact compact = DriftCompactJacobian(x.q.toRotationMatrix(), x.p, X_virtual_odom, residual);
  for (std::size_t b = 0; b < kDriftBlocks.size(); ++b) J.segment<3>(kDriftBlocks[b]) = compact.segment<3>(3 * b);
  return J;
}

DriftStep SolveDriftStep(const DriftProblem& problem, const ErrorVector& dy, const Eigen::Isometry3d& X_virtual_odom,
                         const std::vector<Eigen::Vector3d>& points_imu, const VoxelHashMap& virtual_map,
                         const PlaneMatching& matching, const std::vector<PlaneResidual>* reuse) {
  const NavState x = BoxPlus(problem.prior, dy);
  const Eigen::Isometry3d X_virtual_imu = X_virtual_odom * x.X_odom_imu();
  DriftStep step;
  step.associations = reuse ? Reevaluate(*reuse, X_virtual_imu, matching)
                            : AssociatePlanes(points_imu, Transform(X_virtual_imu, points_imu), virtual_map, matching);
  const std::vector<PlaneResidual>& residuals = step.associations;

  JointVector gradient = JointVector::Zero();
  double sum_abs = 0;
  {
    const Eigen::Matrix3d R = x.q.toRotationMatrix();
    Eigen::Matrix<double, 12, 12> h = Eigen::Matrix<double, 12, 12>::Zero();
    Eigen::Matrix<double, 12, 1> g = Eigen::Matrix<double, 12, 1>::Zero();
    for (const PlaneResidual& r : residuals) {
      const DriftCompact J = DriftCompactJacobian(R, x.p, X_virtual_odom, r);
      h.noalias() += r.weight * J.transpose() * J;
      g.noalias() += r.weight * r.residual * J.transpose();
      sum_abs += std::abs(r.residual);
    }
    Scatter(h, g, kDriftBlocks, step.information, gradient);
  }
  step.effective_points = static_cast<int>(residuals.size());
  step.mean_abs_residual_m = residuals.empty() ? 0 : sum_abs / static_cast<double>(residuals.size());

  JointMatrix H = step.information;
  H.topLeftCorner<kStateDim, kStateDim>() += problem.rho * problem.prior_information;
  gradient.head<kStateDim>() += problem.rho * problem.prior_information * (dy - problem.dx);
  H.bottomRightCorner<6, 6>() += problem.transform_information;
  gradient.tail<6>() += problem.transform_information * TransformDifference(X_virtual_odom, problem.transform_prior);
  const JointVector z = -H.ldlt().solve(gradient);

  step.dy = dy + z.head<kStateDim>();
  step.X_virtual_odom = PerturbTransform(X_virtual_odom, z.tail<6>());
  step.step_translation_m = std::max(z.segment<3>(kPos).norm(), z.segment<3>(kStateDim).norm());
  step.step_rotation_rad = std::max(z.segment<3>(kRot).norm(), z.segment<3>(kStateDim + 3).norm());
  return step;
}

RealStep SolveRealStep(const RealProblem& problem, const ErrorVector& dx, const std::vector<PlaneResidual>& residuals) {
  RealStep step;
  if (residuals.empty()) throw std::invalid_argument("SolveRealStep: no residuals");
  const NavState x = BoxPlus(problem.prior, dx);
  ErrorVector rhs = ErrorVector::Zero();
  double sum_abs = 0;
  {
    // Gauss-Newton normal equations of the point-to-plane terms, in the pose blocks only.
    const Eigen::Matrix3d R = x.q.toRotationMatrix();
    const Eigen::Matrix<double, 6, 1> dx_pose = Gather(dx, kRealBlocks);
    Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (const PlaneResidual& r : residuals) {
      const RealCompact J = RealCompactJacobian(R, r);
      h.noalias() += r.weight * J.transpose() * J;
      g.noalias() += r.weight * (J.dot(dx_pose) - r.residual) * J.transpose();
      sum_abs += std::abs(r.residual);
    }
    Scatter(h, g, kRealBlocks, step.information, rhs);
  }
  step.effective_points = static_cast<int>(residuals.size());
  step.mean_abs_residual_m = sum_abs / static_cast<double>(residuals.size());
  if (problem.velocity) {
    const Eigen::Matrix<double, 3, kStateDim> Jv = BodyVelocityJacobian(x);
    const Eigen::Vector3d e = x.q.conjugate() * x.v - problem.velocity->v_imu;
    const Eigen::Matrix3d Wv = problem.velocity->sigma.cwiseAbs2().cwiseInverse().asDiagonal();
    step.information.noalias() += Jv.transpose() * Wv * Jv;
    rhs.noalias() += Jv.transpose() * Wv * (Jv * dx - e);
  }
  // The penalty rho ||dx - dy||_L of subproblem (A) pulls dx towards the drift step's copy.
  rhs += problem.rho * problem.prior_information * problem.dy;
  const StateMatrix A = (1 + problem.rho) * problem.prior_information + step.information;
  step.dx = A.ldlt().solve(rhs);
  step.step_translation_m = (step.dx - dx).segment<3>(kPos).norm();
  step.step_rotation_rad = (step.dx - dx).segment<3>(kRot).norm();
  return step;
}

bool IsDegenerate(const StateMatrix& information, double min_eigenvalue_ratio) {
  Matrix6d pose_information;
  pose_information << information.block<3, 3>(kPos, kPos), information.block<3, 3>(kPos, kRot),
      information.block<3, 3>(kRot, kPos), information.block<3, 3>(kRot, kRot);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(pose_information, Eigen::EigenvaluesOnly);
  const double largest = eigen.eigenvalues()(5);
  return largest <= 0 || eigen.eigenvalues()(0) / largest < min_eigenvalue_ratio;
}

LisFilter::LisFilter(const LisFilterConfig& config, const ImuNoiseDensities& imu_noise)
    : config_(config), imu_noise_(imu_noise) {
  config_.Validate();
  imu_noise_.Validate();
}

void LisFilter::Initialize(std::int64_t t_ns, const NavState& state, const StateMatrix& P,
                           const Eigen::Isometry3d& X_virtual_odom, const Matrix6d& transform_covariance) {
  t_ns_ = t_ns;
  state_ = state;
  P_ = P;
  X_virtual_odom_ = X_virtual_odom;
  transform_covariance_ = transform_covariance;
  last_reading_.reset();
  initialized_ = true;
}

void LisFilter::Propagate(const ImuReading& reading) {
  if (!reading.accel.allFinite() || !reading.gyro.allFinite()) {
    throw std::invalid_argument("colocation filter: IMU reading at " + std::to_string(reading.t_ns) + " ns is not finite");
  }
  if (reading.t_ns <= t_ns_) {
    throw std::invalid_argument("colocation filter: IMU reading at " + std::to_string(reading.t_ns) +
                                " ns is not after the filter time " + std::to_string(t_ns_) + " ns");
  }
  const double dt = static_cast<double>(reading.t_ns - t_ns_) * 1e-9;
  const Eigen::Vector3d accel = last_reading_ ? 0.5 * (last_reading_->accel + reading.accel) : reading.accel;
  const Eigen::Vector3d gyro = last_reading_ ? 0.5 * (last_reading_->gyro + reading.gyro) : reading.gyro;
  StateMatrix F, Q;
  ErrorStateTransition(state_, accel, gyro, dt, imu_noise_, F, Q);
  PropagateNominal(state_, accel, gyro, dt);
  P_ = F * P_ * F.transpose() + Q;
  P_ = 0.5 * (P_ + P_.transpose());
  Vector6d walk;
  walk << config_.transform_walk_translation, config_.transform_walk_rotation;
  transform_covariance_.diagonal() += walk.cwiseAbs2() * dt;
  last_reading_ = reading;
  t_ns_ = reading.t_ns;
}

void LisFilter::PropagateTo(std::int64_t t_ns) {
  if (t_ns < t_ns_) {
    throw std::invalid_argument("colocation filter: cannot propagate back from " + std::to_string(t_ns_) + " to " +
                                std::to_string(t_ns) + " ns");
  }
  if (t_ns == t_ns_) return;
  ImuReading hold;
  if (last_reading_) {
    hold = *last_reading_;
  } else {
    // No reading yet: assume rest (the IMU feels the support force, no rotation).
    hold.accel = state_.q.conjugate() * (-state_.gravity) + state_.accel_bias;
    hold.gyro = state_.gyro_bias;
  }
  hold.t_ns = t_ns;
  const std::optional<ImuReading> previous = last_reading_;
  last_reading_ = hold;  // so the mean of "previous and this" is the held reading
  Propagate(hold);
  last_reading_ = previous ? previous : std::optional<ImuReading>(hold);
}

LisUpdateReport LisFilter::Update(const std::vector<Eigen::Vector3d>& points_imu, const VoxelHashMap& real_map,
                                  const VoxelHashMap* virtual_map, int max_iterations,
                                  const std::optional<BodyVelocity>& velocity) {
  LisUpdateReport report;
  if (max_iterations <= 0) max_iterations = config_.max_iterations;
  const bool have_real = !real_map.empty();
  const bool drift = virtual_map != nullptr && !virtual_map->empty();
  if (!have_real && !drift) return report;

  const NavState prior = state_;
  const StateMatrix L = SymmetricInverse(P_);
  const Matrix6d W = transform_covariance_.ldlt().solve(Matrix6d::Identity());
  double rho = drift ? config_.rho : 0.0;

  ErrorVector dx = ErrorVector::Zero();
  ErrorVector dy = ErrorVector::Zero();
  Eigen::Isometry3d T = X_virtual_odom_;
  StateMatrix real_information = StateMatrix::Zero();
  DriftStep drift_step;
  bool any_update = false;

  // Association is the expensive part: it is redone only when the pose moved enough since.
  std::vector<PlaneResidual> real_associations;
  Eigen::Isometry3d real_associated_at = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d virtual_associated_at = Eigen::Isometry3d::Identity();
  const auto moved = [&](const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    return (a.translation() - b.translation()).norm() > config_.reassociate_position_m ||
           geometry::LogSO3(a.linear().transpose() * b.linear()).norm() > config_.reassociate_rotation_rad;
  };

  std::vector<Eigen::Vector3d> drift_points;
  if (drift) {
    drift_points.reserve(points_imu.size() / static_cast<std::size_t>(config_.drift_point_stride) + 1);
    for (std::size_t i = 0; i < points_imu.size(); i += static_cast<std::size_t>(config_.drift_point_stride)) {
      drift_points.push_back(points_imu[i]);
    }
  }

  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    report.iterations = iteration + 1;
    double step_translation = 0, step_rotation = 0;
    // (A) the Kalman correction of the real state, (dy, T) fixed.
    if (have_real) {
      const NavState x = BoxPlus(prior, dx);
      const Eigen::Isometry3d X_odom_imu = x.X_odom_imu();
      std::vector<PlaneResidual> residuals;
      if (iteration == 0 || moved(X_odom_imu, real_associated_at)) {
        real_associations = AssociatePlanes(points_imu, Transform(X_odom_imu, points_imu), real_map, config_.real);
        real_associated_at = X_odom_imu;
        residuals = real_associations;
      } else {
        residuals = Reevaluate(real_associations, X_odom_imu, config_.real);
      }
      report.real_effective_points = static_cast<int>(residuals.size());
      if (report.real_effective_points < config_.min_effective_points) {
        if (!any_update) return report;  // nothing to correct with: keep the prior
        break;
      }
      RealProblem problem;
      problem.prior = prior;
      problem.dy = dy;
      problem.prior_information = L;
      problem.rho = rho;
      problem.velocity = velocity;
      const RealStep real_step = SolveRealStep(problem, dx, residuals);
      real_information = real_step.information;
      report.real_mean_residual_m = real_step.mean_abs_residual_m;
      step_translation = real_step.step_translation_m;
      step_rotation = real_step.step_rotation_rad;
      dx = real_step.dx;
    }
    // (B) the transform and the copy dy against the virtual map, dx fixed.
    if (drift) {
      DriftProblem problem;
      problem.prior = prior;
      problem.dx = dx;
      problem.prior_information = L;
      problem.rho = rho;
      problem.transform_prior = X_virtual_odom_;
      problem.transform_information = W;
      const Eigen::Isometry3d X_virtual_imu = T * BoxPlus(prior, dy).X_odom_imu();
      const bool reassociate = iteration == 0 || moved(X_virtual_imu, virtual_associated_at);
      if (reassociate) virtual_associated_at = X_virtual_imu;
      drift_step = SolveDriftStep(problem, dy, T, drift_points, *virtual_map, config_.virtual_,
                                  reassociate ? nullptr : &std::as_const(drift_step.associations));
      dy = drift_step.dy;
      T = drift_step.X_virtual_odom;
      report.virtual_effective_points = drift_step.effective_points;
      report.virtual_mean_residual_m = drift_step.mean_abs_residual_m;
      step_translation = std::max(step_translation, drift_step.step_translation_m);
      step_rotation = std::max(step_rotation, drift_step.step_rotation_rad);
    }
    any_update = true;
    rho = std::min(rho * config_.rho_growth, config_.rho_max);
    if (step_translation < config_.converged_position_m && step_rotation < config_.converged_rotation_rad) {
      report.converged = true;
      break;
    }
  }
  if (!any_update) return report;

  // Posterior: the joint information at the solution, without the penalty (it only couples
  // the copies while solving).
  JointMatrix joint = JointMatrix::Zero();
  joint.topLeftCorner<kStateDim, kStateDim>() = L + real_information;
  if (drift) {
    joint += drift_step.information;
    joint.bottomRightCorner<6, 6>() += W;
  } else {
    joint.bottomRightCorner<6, 6>() = W;
  }
  const JointMatrix joint_covariance = joint.ldlt().solve(JointMatrix::Identity());
  P_ = 0.5 * (joint_covariance.topLeftCorner<kStateDim, kStateDim>() +
              joint_covariance.topLeftCorner<kStateDim, kStateDim>().transpose());
  transform_covariance_ = 0.5 * (joint_covariance.bottomRightCorner<6, 6>() +
                                 joint_covariance.bottomRightCorner<6, 6>().transpose());
  state_ = BoxPlus(prior, have_real ? dx : dy);
  X_virtual_odom_ = T;
  report.updated = true;
  report.degenerate = IsDegenerate(have_real ? real_information
                                             : StateMatrix(drift_step.information.topLeftCorner<kStateDim, kStateDim>()),
                                   config_.degenerate_ratio);
  return report;
}

}  // namespace svr::colocation
