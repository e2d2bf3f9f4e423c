#pragma once

// The drift-aware lidar-inertial filter of SVR's LIS (paper section IV-A): an iterated
// error-state Kalman filter on NavState whose scan update also estimates the virtual<-real
// transform T = X_virtual_odom by the paper's penalty alternating minimization (PAM).
//
// With the prior x0 (propagated to the scan time) and its covariance P (information
// L = P^-1), the update minimizes over dx, the transform T and a copy dy of dx
//
//   |dx|^2_L + sum_i w_i r_i(x0 [+] dx)^2                       real points vs the real map
//   + sum_j u_j d_j(T, x0 [+] dy)^2 + |T [-] T0|^2_W            real points, mapped into V by
//   + rho |dx - dy|^2_L                                          T, vs the virtual map
//
// by alternating (A) the Kalman correction for dx with (dy, T) fixed, a linear solve in
// information form: [(1 + rho) L + H'WH] dx = H'W(H dx_k - r) + rho L dy, and (B) one
// Gauss-Newton step on (dy, T) with dx fixed; points are re-associated every iteration, until
// the steps fall below the convergence thresholds or the iteration cap; rho grows each
// iteration (penalty continuation) so dy and dx agree at the end. r_i and d_j are
// point-to-plane distances to planes fitted to the k nearest map points; w, u are
// 1 / sigma^2 times a Huber weight. The cost of a solve grows with the state size (18 + 6),
// not with the number of points: points only add into 6x6 and 6x12 blocks.
//
// The posterior covariance of the state and of T are the blocks of the inverse of the joint
// information at the solution; their cross-covariance is not kept (T then evolves as a
// random walk on its own). Without a virtual map the update is plain LIO (rho = 0) and T is
// only propagated.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "svr/colocation/nav_state.h"
#include "svr/colocation/voxel_map.h"

namespace svr::colocation {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Association and weighting of point-to-plane residuals against one map.
struct PlaneMatching {
  int neighbours = 5;                ///< k of the k-NN plane fit, in [3, 8]
  double max_neighbour_m = 0.5;      ///< neighbours farther than this are not used
  double max_thickness_m = 0.05;     ///< a fitted plane thicker than this is rejected
  double max_residual_m = 0.3;       ///< |point-to-plane distance| above this: no association
  double sigma_m = 0.02;             ///< std dev of a residual
  double huber_m = 0.05;             ///< residuals beyond this are down-weighted (Huber)
  NeighbourSearch search = NeighbourSearch::kBlock8;  ///< the map voxels a k-NN query looks at

  /// @throws std::invalid_argument naming the first bad field.
  void Validate(const char* name) const;
};

struct LisFilterConfig {
  PlaneMatching real;     ///< real points against the filter's own map
  PlaneMatching virtual_; ///< real points mapped into V against the virtual map
  int max_iterations = 6;                 ///< PAM iterations per scan, >= 1
  double converged_position_m = 5e-4;     ///< stop when every step's translation is below
  double converged_rotation_rad = 2e-4;   ///< and every step's rotation too
  /// Points are re-associated when the pose moved more than this since the last
  /// association; otherwise the planes are kept and only the residuals recomputed.
  double reassociate_position_m = 0.005;
  double reassociate_rotation_rad = 0.002;
  double rho = 1.0;                       ///< penalty weight of |dx - dy| at the first iteration, > 0
  /// The penalty grows by this factor per iteration (up to rho_max), as penalty methods do:
  /// the copies dx and dy are driven together, so the real state keeps what the real map
  /// says and the transform takes what only the virtual map explains.
  double rho_growth = 2.0;
  double rho_max = 1e4;
  int min_effective_points = 30;          ///< fewer associated real points: no update
  /// The drift term uses every n-th point: a few hundred points pin T down, and associating
  /// against the virtual map costs as much as against the real one.
  int drift_point_stride = 3;
  /// Random walk of T per sqrt(s): translation (x, y, z) m and rotation (roll, pitch, yaw) rad.
  /// Roll and pitch of the transform between two gravity-aligned frames should stay ~0.
  Eigen::Vector3d transform_walk_translation = Eigen::Vector3d(0.01, 0.01, 0.002);
  Eigen::Vector3d transform_walk_rotation = Eigen::Vector3d(1e-4, 1e-4, 3e-3);
  /// Smallest eigenvalue of the pose information (1 / m^2 units) below which the scan is
  /// flagged degenerate (relative to the largest: min / max < this).
  double degenerate_ratio = 1e-3;

  void Validate() const;
};

/// A measured velocity of the IMU in its own frame (a car's wheel speed forward and the
/// non-holonomic constraint: no sideways or vertical motion), used in the scan update.
struct BodyVelocity {
  Eigen::Vector3d v_imu = Eigen::Vector3d::Zero();            ///< m/s, in I
  Eigen::Vector3d sigma = Eigen::Vector3d(0.03, 0.02, 0.02);  ///< m/s, per axis of I
};

/// d (R^T v) / d dx: the Jacobian of the body velocity (velocity and angle blocks).
Eigen::Matrix<double, 3, kStateDim> BodyVelocityJacobian(const NavState& x);

/// What one scan update did.
struct LisUpdateReport {
  bool updated = false;           ///< false: too few effective points, the prior is kept
  int iterations = 0;
  bool converged = false;
  int real_effective_points = 0;
  int virtual_effective_points = 0;
  double real_mean_residual_m = 0;     ///< mean |r| of associated real residuals
  double virtual_mean_residual_m = 0;  ///< mean |d| of the drift term's residuals
  bool degenerate = false;
};

class LisFilter {
 public:
  /// @throws std::invalid_argument from config.Validate().
  explicit LisFilter(const LisFilterConfig& config, const ImuNoiseDensities& imu_noise);

  /// Starts at @p state, time @p t_ns, covariance @p P, with the transform prior.
  void Initialize(std::int64_t t_ns, const NavState& state, const StateMatrix& P,
                  const Eigen::Isometry3d& X_virtual_odom, const Matrix6d& transform_covariance);
  bool initialized() const { return initialized_; }

  /// Integrates the IMU from time() to @p reading.t_ns with the mean of the previous and this
  /// reading (the previous one alone for the first). @throws std::invalid_argument if the
  /// reading is not after time() or not finite.
  void Propagate(const ImuReading& reading);
  /// Extrapolates to @p t_ns >= time() with the last reading (for a scan end between IMU
  /// samples). No-op if t_ns == time().
  void PropagateTo(std::int64_t t_ns);

  /// The scan update at time(): @p points_imu are the scan's points (de-skewed to time())
  /// in I. @p real_map is the filter's own map in O; @p virtual_map (nullable) the virtual
  /// map in V: without it the update is plain LIO.
  /// @p max_iterations > 0 overrides the config's cap (e.g. for the first alignment).
  /// @p velocity, if given, adds the body-velocity residual R^T v - v_imu to (A).
  LisUpdateReport Update(const std::vector<Eigen::Vector3d>& points_imu, const VoxelHashMap& real_map,
                         const VoxelHashMap* virtual_map, int max_iterations = 0,
                         const std::optional<BodyVelocity>& velocity = std::nullopt);

  /// Replaces T (e.g. by an external registration); its covariance is kept.
  void SetTransform(const Eigen::Isometry3d& X_virtual_odom) { X_virtual_odom_ = X_virtual_odom; }

  std::int64_t time() const { return t_ns_; }
  const NavState& state() const { return state_; }
  const StateMatrix& covariance() const { return P_; }
  const Eigen::Isometry3d& X_virtual_odom() const { return X_virtual_odom_; }
  const Matrix6d& transform_covariance() const { return transform_covariance_; }
  const LisFilterConfig& config() const { return config_; }

 private:
  LisFilterConfig config_;
  ImuNoiseDensities imu_noise_;
  bool initialized_ = false;
  std::int64_t t_ns_ = 0;
  NavState state_;
  StateMatrix P_ = StateMatrix::Identity();
  std::optional<ImuReading> last_reading_;
  Eigen::Isometry3d X_virtual_odom_ = Eigen::Isometry3d::Identity();
  Matrix6d transform_covariance_ = Matrix6d::Identity();
};

// ---- The pieces of the update, exposed for tests ------------------------------------------

/// One point-to-plane residual r = n . (X p) + offset and its association.
struct PlaneResidual {
  Eigen::Vector3d point_imu;   ///< the real point in I
  Eigen::Vector3d point_map;   ///< mapped into the map's frame
  Plane plane;
  double residual = 0;
  double weight = 0;           ///< 1 / sigma^2 times the Huber weight
};

/// Associates each point (already mapped into the map's frame as @p points_map) with a plane
/// of @p map; the ones without a valid plane are left out.
std::vector<PlaneResidual> AssociatePlanes(const std::vector<Eigen::Vector3d>& points_imu,
                                           const std::vector<Eigen::Vector3d>& points_map, const VoxelHashMap& map,
                                           const PlaneMatching& matching);

/// d r / d dx of a real residual at state x (nonzero only in the position and angle blocks).
Eigen::Matrix<double, 1, kStateDim> RealResidualJacobian(const NavState& x, const PlaneResidual& residual);

/// d d / d (dy, xi) of a drift residual at state x and transform T, xi = [tau, phi] the left
/// perturbation of T: T' = (Exp(phi) R_T, t_T + tau).
Eigen::Matrix<double, 1, kStateDim + 6> DriftResidualJacobian(const NavState& x, const Eigen::Isometry3d& X_virtual_odom,
                                                              const PlaneResidual& residual);

/// T' = (Exp(phi) R, t + tau) for xi = [tau, phi].
Eigen::Isometry3d PerturbTransform(const Eigen::Isometry3d& X, const Vector6d& xi);
/// [t_a - t_b, Log(R_a R_b^T)]: the xi that takes b to a.
Vector6d TransformDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

/// Subproblem A alone (the paper's subproblemA): the Kalman correction dx of the real state
/// against the real map's planes, with (dy, T) fixed and the penalty rho ||dx - dy||_L.
struct RealProblem {
  NavState prior;                         ///< x0
  ErrorVector dy = ErrorVector::Zero();   ///< subproblem B's current copy
  StateMatrix prior_information = StateMatrix::Identity();  ///< L = P^-1
  double rho = 0;                         ///< 0 without the drift term: plain IEKF
  std::optional<BodyVelocity> velocity;   ///< the wheel-odometry residual R^T v - v_imu
};

struct RealStep {
  ErrorVector dx = ErrorVector::Zero();
  int effective_points = 0;
  double mean_abs_residual_m = 0;
  double step_translation_m = 0;  ///< size of this step in dx's position
  double step_rotation_rad = 0;
  /// The information the real map (and the velocity) gave, J'WJ over dx.
  StateMatrix information = StateMatrix::Zero();
};

/// One Gauss-Newton step of subproblem A from @p dx with the planes @p residuals (associated
/// at BoxPlus(prior, dx)). @throws std::invalid_argument if @p residuals is empty.
RealStep SolveRealStep(const RealProblem& problem, const ErrorVector& dx, const std::vector<PlaneResidual>& residuals);

/// Whether @p information constrains the pose unevenly (a long featureless corridor): the
/// smallest eigenvalue of its position-and-angle block below @p min_eigenvalue_ratio times
/// the largest.
bool IsDegenerate(const StateMatrix& information, double min_eigenvalue_ratio);

/// Subproblem B alone (the paper's subproblemB): Gauss-Newton on (dy, T) against the virtual
/// map with dx fixed.
struct DriftProblem {
  NavState prior;                         ///< x0
  ErrorVector dx = ErrorVector::Zero();   ///< subproblem A's current solution
  StateMatrix prior_information = StateMatrix::Identity();  ///< L = P^-1
  double rho = 1.0;
  Eigen::Isometry3d transform_prior = Eigen::Isometry3d::Identity();  ///< T0
  Matrix6d transform_information = Matrix6d::Identity();               ///< W
};

struct DriftStep {
  ErrorVector dy = ErrorVector::Zero();
  Eigen::Isometry3d X_virtual_odom = Eigen::Isometry3d::Identity();
  int effective_points = 0;
  double mean_abs_residual_m = 0;
  double step_translation_m = 0;  ///< size of this step in T and dy's position
  double step_rotation_rad = 0;
  /// The associations used (for reuse by the next step while the pose barely moves).
  std::vector<PlaneResidual> associations;
  /// The information the virtual map gave: d'Ud blocks over (dy, xi), 24 x 24.
  Eigen::Matrix<double, kStateDim + 6, kStateDim + 6> information =
      Eigen::Matrix<double, kStateDim + 6, kStateDim + 6>::Zero();
};

/// One Gauss-Newton step of subproblem B from (dy, T): associates the points with planes of
/// the virtual map, or, with @p reuse, keeps those planes and recomputes the residuals.
DriftStep SolveDriftStep(const DriftProblem& problem, const ErrorVector& dy, const Eigen::Isometry3d& X_virtual_odom,
                         const std::vector<Eigen::Vector3d>& points_imu, const VoxelHashMap& virtual_map,
                         const PlaneMatching& matching, const std::vector<PlaneResidual>* reuse = nullptr);

/// The residuals of @p associations recomputed with their points mapped by @p X_map_imu;
/// those beyond matching.max_residual_m are dropped.
std::vector<PlaneResidual> Reevaluate(const std::vector<PlaneResidual>& associations, const Eigen::Isometry3d& X_map_imu,
                                      const PlaneMatching& matching);

}  // namespace svr::colocation
