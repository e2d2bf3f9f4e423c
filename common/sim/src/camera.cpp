#include "svr/sim/camera.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "random.h"

namespace svr::sim {
namespace {

// Newton's iteration for the undistorted ray stops below this residual in normalised image
// coordinates (1e-13 * fx ~ 3e-11 px for fx ~ 300): far below the millipixel the ray table
// must round-trip to, and still above double rounding of coordinates of order 1.
constexpr double kUndistortResidual = 1e-13;
constexpr int kUndistortIterations = 50;
// A pixel whose inversion ends farther from its target than this (px) has no ray.
constexpr double kUndistortAcceptPx = 1e-6;

// Shadow rays start this far off the surface, along its normal: above the float rounding of a
// hit point (~1e-7 relative, 1e-5 m at 100 m) and below the 1-2 mm between painted layers.
constexpr float kShadowBiasM = 5e-4F;

// Pixels are traced in 4 x 4 tiles (one 16-ray packet each) and handed to threads in chunks
// of this many rays.
constexpr int kTile = 4;
constexpr std::size_t kChunkRays = 1024;

constexpr double kRotationTolerance = 1e-6;  // as in LidarConfig::Validate

// Buffers of one chunk of rays.
struct Scratch {
  std::vector<Ray> rays;
  std::vector<RayHit> hits;
  std::vector<float> lambert;
  std::vector<Ray> shadow_rays;
  std::vector<std::uint32_t> shadowed_pixel;  // chunk index of each shadow ray's pixel
  std::vector<std::uint8_t> occluded;

  void Reserve(std::size_t n) {
    if (rays.size() >= n) return;
    rays.resize(n);
    hits.resize(n);
    lambert.resize(n);
    shadow_rays.resize(n);
    shadowed_pixel.resize(n);
    occluded.resize(n);
  }
};

[[noreturn]] void Invalid(const std::string& field, const std::string& requirement, double value) {
  std::ostringstream message;
  message << "CameraConfig: " << field << " must be " << requirement << ", got " << value;
  throw std::invalid_argument(message.str());
}

// The undistorted normalised (x, y) whose distortion is @p target, by Newton's method from the
// target itself; nullopt if it does not converge or lands where the mapping folds (det J <= 0).
std::optional<Eigen::Vector2d> Undistort(const geometry::CameraIntrinsics& camera, const Eigen::Vector2d& target) {
  Eigen::Vector2d p = target;
  Eigen::Matrix2d J;
  for (int i = 0; i < kUndistortIterations; ++i) {
    const Eigen::Vector2d residual = camera.DistortNormalised(p, &J) - target;
    if (residual.norm() < kUndistortResidual) break;
    const double det = J.determinant();
    if (!(det > 0)) return std::nullopt;
    p -= J.inverse() * residual;
    if (!p.allFinite()) return std::nullopt;
  }
  camera.DistortNormalised(p, &J);
  if (!(J.determinant() > 0)) return std::nullopt;
  return p;
}

// Periodic patterns on surface coordinates (m). Period = pattern_scale_m.
float Hash(std::int64_t x, std::int64_t y) {
  std::uint32_t h =
      static_cast<std::uint32_t>(x) * 0x8DA6B343U ^ static_cast<std::uint32_t>(y) * 0xD8163841U;
  h = (h ^ (h >> 13)) * 0x85EBCA6BU;
  h ^= h >> 16;
  return static_cast<float>(h & 0xFFFFFFU) * (1.0F / 16777216.0F);
}

// Value noise in [0, 1]: lattice values at integer points, smoothly interpolated.
float ValueNoise(double u, double v) {
  const double fu = std::floor(u);
  const double fv = std::floor(v);
  const auto iu = static_cast<std::int64_t>(fu);
  const auto iv = static_cast<std::int64_t>(fv);
  const auto smooth = [](double t) { return static_cast<float>(t * t * (3 - 2 * t)); };
  const float a = smooth(u - fu);
  const float b = smooth(v - fv);
  const float v00 = Hash(iu, iv);
  const float v10 = Hash(iu + 1, iv);
  const float v01 = Hash(iu, iv + 1);
  const float v11 = Hash(iu + 1, iv + 1);
  return (v00 * (1 - a) + v10 * a) * (1 - b) + (v01 * (1 - a) + v11 * a) * b;
}

Eigen::Vector3f Albedo(const world::Material& m, const Eigen::Vector2f& uv) {
  if (m.pattern == world::Pattern::kSolid || m.pattern_contrast == 0) return m.base_color;
  const double u = uv.x() / m.pattern_scale_m;
  const double v = uv.y() / m.pattern_scale_m;
  float weight = 0;
  switch (m.pattern) {
    case world::Pattern::kChecker:  // squares of half a period
    {
      const auto cell = static_cast<std::int64_t>(std::floor(2 * u)) +
                        static_cast<std::int64_t>(std::floor(2 * v));
      weight = (cell & 1) != 0 ? 1.0F : 0.0F;
    }
      break;
    case world::Pattern::kStripes:  // bands across the first surface coordinate
      weight = u - std::floor(u) < 0.5 ? 1.0F : 0.0F;
      break;
    case world::Pattern::kNoise:
      weight = ValueNoise(u, v);
      break;
    case world::Pattern::kSolid:
      break;
  }
  const auto w = static_cast<float>(m.pattern_contrast) * weight;
  return m.base_color + w * (m.pattern_color - m.base_color);
}

std::uint8_t ToByte(float c) {
  return static_cast<std::uint8_t>(std::clamp(c, 0.0F, 1.0F) * 255.0F + 0.5F);
}

}  // namespace

CameraConfig WithOverscan(CameraConfig config, int margin_px) {
  static_cast<geometry::CameraIntrinsics&>(config) = config.WithOverscan(margin_px);
  return config;
}

Eigen::Isometry3d CameraMountLookingForward(const Eigen::Vector3d& p_base_camera,
                                            double pitch_down_rad) {
  // Columns: the optical axes x (right), y (down), z (forward) in the base frame, level.
  Eigen::Matrix3d R_base_level;
  R_base_level << 0, 0, 1,  //
      -1, 0, 0,             //
      0, -1, 0;
  // Pitching down turns forward (z) towards down (y): a rotation about the optical x axis.
  const Eigen::Matrix3d R_level_camera =
      Eigen::AngleAxisd(-pitch_down_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R_base_level * R_level_camera;
  X.translation() = p_base_camera;
  return X;
}

void CameraConfig::Validate() const {
  if (width < 1 || width > 16384) Invalid("width", "in [1, 16384]", width);
  if (height < 1 || height > 16384) Invalid("height", "in [1, 16384]", height);
  if (!(fx > 0) || !std::isfinite(fx)) Invalid("fx", "finite and > 0", fx);
  if (!(fy > 0) || !std::isfinite(fy)) Invalid("fy", "finite and > 0", fy);
  if (!std::isfinite(cx)) Invalid("cx", "finite", cx);
  if (!std::isfinite(cy)) Invalid("cy", "finite", cy);
  const double d[5] = {k1, k2, p1, p2, k3};
  const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i) {
    if (!std::isfinite(d[i])) Invalid(names[i], "finite", d[i]);
  }
  if (!(near_m > 0) || !std::isfinite(near_m)) Invalid("near_m", "finite and > 0", near_m);
  if (!(far_m > near_m) || !std::isfinite(far_m)) {
    Invalid("far_m", "finite and > near_m (" + std::to_string(near_m) + ")", far_m);
  }
  if (threads < 0) Invalid("threads", ">= 0 (0 = all cores)", threads);
  const Eigen::Matrix3d R = X_base_camera.linear();
  if (!X_base_camera.matrix().allFinite() ||
      !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), kRotationTolerance) ||
      R.determinant() < 0) {
    std::ostringstream message;
    message << "CameraConfig: X_base_camera must be a finite rigid transform (orthonormal "
               "rotation), got\n"
            << X_base_camera.matrix();
    throw std::invalid_argument(message.str());
  }
}

struct CameraModel::Impl {
  CameraConfig config;
  std::vector<Eigen::Vector3d> ray_d;  // per pixel (v * width + u), unit, in C
  std::vector<Eigen::Vector3f> ray_f;
  std::vector<std::uint8_t> valid;
  std::vector<std::uint32_t> order;  // valid pixels in 4 x 4 tile order
  int invalid = 0;
  mutable tbb::task_arena arena;

  explicit Impl(CameraConfig c)
      : config(std::move(c)),
        arena(config.threads > 0 ? config.threads : tbb::task_arena::automatic) {}
};

CameraModel::CameraModel(CameraConfig config) {
  config.Validate();
  impl_ = std::make_unique<Impl>(std::move(config));
  Impl& m = *impl_;
  const CameraConfig& c = m.config;
  const std::size_t pixels = static_cast<std::size_t>(c.width) * static_cast<std::size_t>(c.height);
  m.ray_d.assign(pixels, Eigen::Vector3d::UnitZ());
  m.ray_f.assign(pixels, Eigen::Vector3f::UnitZ());
  m.valid.assign(pixels, 0);
  const double accept = kUndistortAcceptPx / std::max(c.fx, c.fy);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector2d target((u - c.cx) / c.fx, (v - c.cy) / c.fy);
      const std::optional<Eigen::Vector2d> p = Undistort(c, target);
      const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(c.width) +
                            static_cast<std::size_t>(u);
      if (!p || (c.DistortNormalised(*p) - target).norm() > accept) {
        ++m.invalid;
        continue;
      }
      m.ray_d[i] = Eigen::Vector3d(p->x(), p->y(), 1.0).normalized();
      m.ray_f[i] = m.ray_d[i].cast<float>();
      m.valid[i] = 1;
    }
  }
  for (int ty = 0; ty < c.height; ty += kTile) {
    for (int tx = 0; tx < c.width; tx += kTile) {
      for (int v = ty; v < std::min(ty + kTile, c.height); ++v) {
        for (int u = tx; u < std::min(tx + kTile, c.width); ++u) {
          const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(c.width) +
                                static_cast<std::size_t>(u);
          if (m.valid[i] != 0) m.order.push_back(static_cast<std::uint32_t>(i));
        }
      }
    }
  }
}

CameraModel::~CameraModel() = default;
CameraModel::CameraModel(CameraModel&&) noexcept = default;
CameraModel& CameraModel::operator=(CameraModel&&) noexcept = default;

const CameraConfig& CameraModel::config() const { return impl_->config; }

int CameraModel::InvalidPixelCount() const { return impl_->invalid; }

std::optional<Eigen::Vector3d> CameraModel::PixelRay(int u, int v) const {
  const CameraConfig& c = impl_->config;
  if (u < 0 || v < 0 || u >= c.width || v >= c.height) return std::nullopt;
  const std::size_t i =
      static_cast<std::size_t>(v) * static_cast<std::size_t>(c.width) + static_cast<std::size_t>(u);
  if (impl_->valid[i] == 0) return std::nullopt;
  return impl_->ray_d[i];
}

Eigen::Vector2d CameraModel::Project(const Eigen::Vector3d& p_camera_point) const {
  return impl_->config.PixelOf(p_camera_point);
}

CameraFrame CameraModel::Render(const Scene& scene, const Eigen::Isometry3d& X_world_base,
                                std::uint64_t frame_index) const {
  const Impl& m = *impl_;
  const CameraConfig& c = m.config;
  const world::Lighting& lighting = scene.lighting();
  const world::CameraEffects& effects = scene.camera_effects();
  const bool plain = effects.noise_sigma == 0 && effects.blur_sigma_px == 0 &&
                     effects.exposure_gain == 1 && effects.gamma == 1;

  // Every valid pixel is written below; only pixels without a ray need clearing.
  CameraFrame frame;
  frame.rgb.create(c.height, c.width, CV_8UC3);
  frame.depth.create(c.height, c.width, CV_32FC1);
  frame.instances.create(c.height, c.width, CV_16UC1);
  cv::Mat linear;
  if (!plain) linear.create(c.height, c.width, CV_32FC3);
  if (m.invalid > 0) {
    frame.rgb.setTo(cv::Scalar::all(0));
    frame.depth.setTo(cv::Scalar::all(0));
    frame.instances.setTo(cv::Scalar::all(0));
    if (!plain) linear.setTo(cv::Scalar::all(0));
  }

  const Eigen::Isometry3d X_world_camera = X_world_base * c.X_base_camera;
  const Eigen::Matrix3f R_world_camera = X_world_camera.linear().cast<float>();
  const Eigen::Vector3f p_world_camera = X_world_camera.translation().cast<float>();
  const double azimuth = lighting.sun_azimuth_deg * M_PI / 180;
  const double elevation = lighting.sun_elevation_deg * M_PI / 180;
  const Eigen::Vector3f to_sun =
      Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                      std::cos(elevation) * std::sin(azimuth), std::sin(elevation))
          .cast<float>();
  const auto ambient = static_cast<float>(std::clamp(lighting.ambient, 0.0, 1.0));
  const Eigen::Vector3f sky = lighting.sky_color;

  const std::size_t count = m.order.size();
  const std::size_t chunks = (count + kChunkRays - 1) / kChunkRays;
  const auto run_chunk = [&](std::size_t chunk) {
    const std::size_t begin = chunk * kChunkRays;
    const std::size_t n = std::min(kChunkRays, count - begin);
    // Per-thread scratch, kept between frames: no allocation or clearing per chunk.
    thread_local Scratch scratch;
    scratch.Reserve(n);
    Ray* rays = scratch.rays.data();
    RayHit* hits = scratch.hits.data();
    float* lambert = scratch.lambert.data();
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3f& d = m.ray_f[m.order[begin + k]];
      Ray& ray = rays[k];
      ray.origin = p_world_camera;
      ray.direction = R_world_camera * d;
      ray.t_near = static_cast<float>(c.near_m) / d.z();
      ray.t_far = static_cast<float>(c.far_m) / d.z();
    }
    scene.IntersectBatch(rays, n, hits);

    // Shadow rays for the sunlit hits, compacted so packets stay full.
    std::size_t shadows = 0;
    for (std::size_t k = 0; k < n; ++k) {
      lambert[k] = hits[k].IsHit() ? std::max(0.0F, hits[k].normal.dot(to_sun)) : 0.0F;
      if (c.shadows && lambert[k] > 0) {
        Ray& shadow = scratch.shadow_rays[shadows];
        shadow.origin =
            rays[k].origin + hits[k].distance * rays[k].direction + kShadowBiasM * hits[k].normal;
        shadow.direction = to_sun;
        shadow.t_near = 0;
        shadow.t_far = std::numeric_limits<float>::infinity();
        scratch.shadowed_pixel[shadows++] = static_cast<std::uint32_t>(k);
      }
    }
    scene.OccludedBatch(scratch.shadow_rays.data(), shadows, scratch.occluded.data());
    for (std::size_t s = 0; s < shadows; ++s) {
      if (scratch.occluded[s] != 0) lambert[scratch.shadowed_pixel[s]] = 0;
    }

    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t pixel = m.order[begin + k];
      const int v = static_cast<int>(pixel / static_cast<std::uint32_t>(c.width));
      const int u = static_cast<int>(pixel % static_cast<std::uint32_t>(c.width));
      Eigen::Vector3f color = sky;
      float depth = 0;
      world::InstanceId instance = world::kNoInstance;
      if (hits[k].IsHit()) {
        const RayHit& hit = hits[k];
        const float shade = ambient + (1 - ambient) * lambert[k];
        const auto emission = static_cast<float>(hit.material->emission);
        color = Albedo(*hit.material, hit.texture_uv) * (emission + (1 - emission) * shade);
        depth = hit.distance * m.ray_f[pixel].z();
        instance = hit.instance;
      }
      frame.depth.at<float>(v, u) = depth;
      frame.instances.at<std::uint16_t>(v, u) = instance;
      if (plain) {
        auto& out = frame.rgb.at<cv::Vec3b>(v, u);
        out[0] = ToByte(color.x());
        out[1] = ToByte(color.y());
        out[2] = ToByte(color.z());
      } else {
        linear.at<cv::Vec3f>(v, u) = cv::Vec3f(color.x(), color.y(), color.z());
      }
    }
  };
  m.arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t k = r.begin(); k != r.end(); ++k) run_chunk(k);
                      });
  });

  if (!plain) {
    if (effects.exposure_gain != 1) linear *= effects.exposure_gain;
    if (effects.blur_sigma_px > 0) {
      cv::GaussianBlur(linear, linear, cv::Size(0, 0), effects.blur_sigma_px, effects.blur_sigma_px,
                       cv::BORDER_REPLICATE);
    }
    if (effects.gamma != 1) {
      cv::max(linear, 0.0, linear);
      cv::pow(linear, 1.0 / effects.gamma, linear);
    }
    if (effects.noise_sigma > 0) {
      cv::Mat noise(linear.size(), linear.type());
      cv::RNG rng(detail::MixSeed(c.seed, frame_index));
      rng.fill(noise, cv::RNG::NORMAL, 0.0, effects.noise_sigma);
      linear += noise;
    }
    linear.convertTo(frame.rgb, CV_8UC3, 255.0);  // rounds and saturates to [0, 255]
  }
  return frame;
}

}  // namespace svr::sim
