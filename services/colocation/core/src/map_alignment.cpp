#include "svr/colocation/map_alignment.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/ndt.h>

#include "svr/colocation/voxel_map.h"

namespace svr::colocation {

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToCloud(const std::vector<Eigen::Vector3d>& points) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  return cloud;
}

}  // namespace

void MapAlignmentConfig::Validate() const {
  const auto require = [](bool ok, const std::string& field, const std::string& rule, double value) {
    if (!ok) throw std::invalid_argument("map_alignment: " + field + " must be " + rule + " (got " + std::to_string(value) + ")");
  };
  if (method != "none" && method != "gicp" && method != "ndt") {
    throw std::invalid_argument("map_alignment: method must be none, gicp or ndt, got '" + method + "'");
  }
  require(std::isfinite(rate_hz) && rate_hz > 0, "rate_hz", "> 0", rate_hz);
  require(std::isfinite(max_correspondence_m) && max_correspondence_m > 0, "max_correspondence_m", "> 0",
          max_correspondence_m);
  require(std::isfinite(ndt_resolution_m) && ndt_resolution_m > 0, "ndt_resolution_m", "> 0", ndt_resolution_m);
  require(max_iterations >= 1, "max_iterations", ">= 1", max_iterations);
  require(std::isfinite(target_voxel_m) && target_voxel_m > 0, "target_voxel_m", "> 0", target_voxel_m);
  require(std::isfinite(max_fitness_m2) && max_fitness_m2 > 0, "max_fitness_m2", "> 0", max_fitness_m2);
}

struct MapAlignment::Impl {
  pcl::PointCloud<pcl::PointXYZ>::Ptr target;
  // Built once per target: GICP's target covariances and NDT's cells are the expensive part.
  mutable pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
  mutable pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
};

MapAlignment::MapAlignment(const MapAlignmentConfig& config) : config_(config), impl_(std::make_unique<Impl>()) {
  config_.Validate();
  if (!config_.enabled()) throw std::invalid_argument("map_alignment: method 'none' has nothing to align");
  impl_->gicp.setMaxCorrespondenceDistance(config_.max_correspondence_m);
  impl_->gicp.setMaximumIterations(config_.max_iterations);
  impl_->gicp.setTransformationEpsilon(1e-6);
  impl_->ndt.setResolution(static_cast<float>(config_.ndt_resolution_m));
  impl_->ndt.setStepSize(0.1);
  impl_->ndt.setMaximumIterations(config_.max_iterations);
  impl_->ndt.setTransformationEpsilon(1e-4);
}

MapAlignment::~MapAlignment() = default;
MapAlignment::MapAlignment(MapAlignment&&) noexcept = default;
MapAlignment& MapAlignment::operator=(MapAlignment&&) noexcept = default;

void MapAlignment::SetTarget(const std::vector<Eigen::Vector3d>& points_virtual) {
  impl_->target = ToCloud(VoxelDownsample(points_virtual, config_.target_voxel_m));
  if (config_.method == "gicp") {
    impl_->gicp.setInputTarget(impl_->target);
  } else {
    impl_->ndt.setInputTarget(impl_->target);
  }
}

bool MapAlignment::has_target() const { return impl_->target && !impl_->target->empty(); }

MapAlignmentResult MapAlignment::Align(const std::vector<Eigen::Vector3d>& points_odom,
                                       const Eigen::Isometry3d& X_virtual_odom_guess) const {
  if (!has_target()) throw std::logic_error("map_alignment: Align before SetTarget");
  const auto start = std::chrono::steady_clock::now();
  MapAlignmentResult result;
  result.X_virtual_odom = X_virtual_odom_guess;
  const auto source = ToCloud(points_odom);
  if (source->size() < 10) return result;
  pcl::PointCloud<pcl::PointXYZ> aligned;
  const Eigen::Matrix4f guess = X_virtual_odom_guess.matrix().cast<float>();
  pcl::Registration<pcl::PointXYZ, pcl::PointXYZ>* registration =
      config_.method == "gicp" ? static_cast<pcl::Registration<pcl::PointXYZ, pcl::PointXYZ>*>(&impl_->gicp)
                               : static_cast<pcl::Registration<pcl::PointXYZ, pcl::PointXYZ>*>(&impl_->ndt);
  registration->setInputSource(source);
  registration->align(aligned, guess);
  result.fitness_m2 = registration->getFitnessScore(config_.max_correspondence_m);
  if (registration->hasConverged() && std::isfinite(result.fitness_m2) && result.fitness_m2 <= config_.max_fitness_m2) {
    Eigen::Isometry3d X(registration->getFinalTransformation().cast<double>());
    // Re-orthonormalise the float result.
    X.linear() = Eigen::Quaterniond(X.linear()).normalized().toRotationMatrix();
    result.X_virtual_odom = X;
    result.accepted = true;
  }
  result.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace svr::colocation
