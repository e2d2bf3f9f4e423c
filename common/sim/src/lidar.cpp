#include "svr/sim/lidar.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include "random.h"

namespace svr::sim {
namespace {

// Columns per work item and per noise stream. Fixed, so the noise a column gets does not
// depend on how many threads share the work; 32 columns = 512 rays for the 16-beam preset
// (two 16-ray packets per beam), large enough that seeding a generator (~1 us) is negligible.
constexpr int kColumnsPerBlock = 32;

// A rotation's columns are orthonormal to well within this in double precision; a mount pose
// off by more was not built as a rotation.
constexpr double kRotationTolerance = 1e-6;

constexpr double kDegToRad = M_PI / 180.0;

[[noreturn]] void Invalid(const std::string& field, const std::string& requirement, double value) {
  std::ostringstream message;
  message << "LidarConfig: " << field << " must be " << requirement << ", got " << value;
  throw std::invalid_argument(message.str());
}

// Where the rays of one column come from: the lidar's pose at the column's firing time.
struct Column {
  Eigen::Matrix3f R_world_lidar;
  Eigen::Vector3f p_world_lidar;
};

}  // namespace

LidarConfig LidarConfig::Spinning16() {
  LidarConfig c;
  c.elevations_deg.clear();
  c.beams = 16;
  c.min_elevation_deg = -15;
  c.max_elevation_deg = 15;
  c.horizontal_samples = 1800;
  c.rate_hz = 10;
  c.min_range_m = 0.5;
  c.max_range_m = 100;
  c.range_noise_sigma_m = 0.015;
  return c;
}

LidarConfig LidarConfig::Planar2D() {
  LidarConfig c;
  c.elevations_deg = {0.0};
  c.horizontal_samples = 720;
  c.rate_hz = 10;
  c.min_range_m = 0.1;
  c.max_range_m = 8;
  c.range_noise_sigma_m = 0.01;
  return c;
}

std::vector<double> LidarConfig::Elevations() const {
  if (!elevations_deg.empty()) return elevations_deg;
  std::vector<double> out(static_cast<std::size_t>(std::max(beams, 0)));
  for (int k = 0; k < beams; ++k) {
    out[static_cast<std::size_t>(k)] =
        beams == 1 ? min_elevation_deg
                   : min_elevation_deg + (max_elevation_deg - min_elevation_deg) * k / (beams - 1);
  }
  return out;
}

void LidarConfig::Validate() const {
  for (std::size_t k = 0; k < elevations_deg.size(); ++k) {
    const double e = elevations_deg[k];
    if (!(e >= -90 && e <= 90)) {
      Invalid("elevations_deg[" + std::to_string(k) + "]", "in [-90, 90]", e);
    }
  }
  if (elevations_deg.empty()) {
    if (beams < 1) Invalid("beams", ">= 1 (or elevations_deg given)", beams);
    if (!(min_elevation_deg >= -90 && min_elevation_deg <= 90)) {
      Invalid("min_elevation_deg", "in [-90, 90]", min_elevation_deg);
    }
    if (!(max_elevation_deg >= min_elevation_deg && max_elevation_deg <= 90)) {
      Invalid("max_elevation_deg", "in [min_elevation_deg, 90]", max_elevation_deg);
    }
  }
  if (elevations_deg.size() > 0xFFFF) {
    Invalid("elevations_deg.size()", "<= 65535 (ring is 16 bits)",
            static_cast<double>(elevations_deg.size()));
  }
  if (beams > 0xFFFF) Invalid("beams", "<= 65535 (ring is 16 bits)", beams);
  if (horizontal_samples < 1) Invalid("horizontal_samples", ">= 1", horizontal_samples);
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) Invalid("rate_hz", "finite and > 0", rate_hz);
  if (!(min_range_m >= 0) || !std::isfinite(min_range_m)) {
    Invalid("min_range_m", "finite and >= 0", min_range_m);
  }
  if (!(max_range_m > min_range_m) || !std::isfinite(max_range_m)) {
    Invalid("max_range_m", "finite and > min_range_m (" + std::to_string(min_range_m) + ")",
            max_range_m);
  }
  if (!(range_noise_sigma_m >= 0) || !std::isfinite(range_noise_sigma_m)) {
    Invalid("range_noise_sigma_m", "finite and >= 0", range_noise_sigma_m);
  }
  if (!(dropout_probability >= 0 && dropout_probability < 1)) {
    Invalid("dropout_probability", "in [0, 1)", dropout_probability);
  }
  if (threads < 0) Invalid("threads", ">= 0 (0 = all cores)", threads);
  const Eigen::Matrix3d R = X_base_lidar.linear();
  if (!X_base_lidar.matrix().allFinite() ||
      !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), kRotationTolerance) ||
      R.determinant() < 0) {
    std::ostringstream message;
    message << "LidarConfig: X_base_lidar must be a finite rigid transform (orthonormal "
               "rotation), got\n"
            << X_base_lidar.matrix();
    throw std::invalid_argument(message.str());
  }
}

struct LidarModel::Impl {
  LidarConfig config;
  int rings = 0;
  std::vector<Eigen::Vector3d> directions;  // [column * rings + ring], lidar frame
  std::mt19937_64 engine;
  tbb::task_arena arena;
  // Scratch reused between scans.
  std::vector<Ray> rays;                // [column * rings + ring]
  std::vector<RayHit> hits;             // [column * rings + ring]
  std::vector<std::uint8_t> state;      // 0 no return, 1 return, 2 dropped
  std::vector<svr::LidarPoint> points;  // [column * rings + ring]
  std::vector<Column> columns;

  explicit Impl(LidarConfig c)
      : config(std::move(c)),
        engine(config.seed),
        arena(config.threads > 0 ? config.threads : tbb::task_arena::automatic) {}
};

LidarModel::LidarModel(LidarConfig config) {
  config.Validate();
  impl_ = std::make_unique<Impl>(std::move(config));
  Impl& m = *impl_;
  const std::vector<double> elevations = m.config.Elevations();
  m.rings = static_cast<int>(elevations.size());
  const int columns = m.config.horizontal_samples;
  m.directions.resize(static_cast<std::size_t>(columns) * static_cast<std::size_t>(m.rings));
  for (int j = 0; j < columns; ++j) {
    const double azimuth = 2 * M_PI * j / columns;
    for (int k = 0; k < m.rings; ++k) {
      const double e = elevations[static_cast<std::size_t>(k)] * kDegToRad;
      m.directions[static_cast<std::size_t>(j * m.rings + k)] = Eigen::Vector3d(
          std::cos(e) * std::cos(azimuth), std::cos(e) * std::sin(azimuth), std::sin(e));
    }
  }
  const std::size_t n = m.directions.size();
  m.rays.resize(n);
  m.hits.resize(n);
  m.state.resize(n);
  m.points.resize(n);
  m.columns.resize(static_cast<std::size_t>(columns));
}

LidarModel::~LidarModel() = default;
LidarModel::LidarModel(LidarModel&&) noexcept = default;
LidarModel& LidarModel::operator=(LidarModel&&) noexcept = default;

const LidarConfig& LidarModel::config() const { return impl_->config; }

Eigen::Vector3d LidarModel::BeamDirection(int ring, int column) const {
  assert(ring >= 0 && ring < impl_->rings);
  assert(column >= 0 && column < impl_->config.horizontal_samples);
  return impl_->directions[static_cast<std::size_t>(column * impl_->rings + ring)];
}

double LidarModel::ColumnTimeOffset(int column) const {
  return column / (impl_->config.horizontal_samples * impl_->config.rate_hz);
}

LidarScanResult LidarModel::Scan(const Scene& scene, const Eigen::Isometry3d& X_world_base,
                                 double scan_start_time_s) {
  return Scan(
      scene, [&](double) { return X_world_base; }, scan_start_time_s);
}

LidarScanResult LidarModel::Scan(const Scene& scene, const PoseAt& X_world_base_at,
                                 double scan_start_time_s) {
  if (!X_world_base_at) throw std::invalid_argument("LidarModel::Scan: X_world_base_at is empty");
  Impl& m = *impl_;
  const LidarConfig& c = m.config;
  const int rings = m.rings;
  const int columns = c.horizontal_samples;

  LidarScanResult result;
  result.stamp_s = scan_start_time_s;
  result.rays_cast = m.directions.size();

  // Poses first, on this thread: the callback need not be thread-safe.
  for (int j = 0; j < columns; ++j) {
    const Eigen::Isometry3d X_world_lidar =
        X_world_base_at(scan_start_time_s + ColumnTimeOffset(j)) * c.X_base_lidar;
    if (j == 0) result.X_world_lidar = X_world_lidar;
    Column& column = m.columns[static_cast<std::size_t>(j)];
    column.R_world_lidar = X_world_lidar.linear().cast<float>();
    column.p_world_lidar = X_world_lidar.translation().cast<float>();
  }

  const std::uint64_t scan_key = m.engine();
  const int blocks = (columns + kColumnsPerBlock - 1) / kColumnsPerBlock;
  const auto run_block = [&](int block) {
    const int j0 = block * kColumnsPerBlock;
    const int j1 = std::min(columns, j0 + kColumnsPerBlock);
    const std::size_t i0 = static_cast<std::size_t>(j0 * rings);
    const std::size_t i1 = static_cast<std::size_t>(j1 * rings);
    // Packets of 16 consecutive rays: one column of the 16-beam preset. (Packing 16 columns of
    // one beam instead, nearly parallel rays, measured no faster.)
    for (int j = j0; j < j1; ++j) {
      const Column& column = m.columns[static_cast<std::size_t>(j)];
      for (int k = 0; k < rings; ++k) {
        const std::size_t i = static_cast<std::size_t>(j * rings + k);
        Ray& ray = m.rays[i];
        ray.origin = column.p_world_lidar;
        ray.direction = column.R_world_lidar * m.directions[i].cast<float>();
        ray.t_near = 0;
        ray.t_far = static_cast<float>(c.max_range_m);
      }
    }
    scene.IntersectBatch(&m.rays[i0], i1 - i0, &m.hits[i0]);

    detail::Random random(detail::MixSeed(scan_key, static_cast<std::uint64_t>(block)));
    for (int j = j0; j < j1; ++j) {
      const auto time_offset = static_cast<float>(ColumnTimeOffset(j));
      for (int k = 0; k < rings; ++k) {
        const std::size_t i = static_cast<std::size_t>(j * rings + k);
        const RayHit& hit = m.hits[i];
        m.state[i] = 0;
        if (!hit.IsHit() || hit.distance < c.min_range_m) continue;
        // Random draws only for returns, in ray order: the same scene and poses give the same
        // stream. Dropout first, then noise, each only when configured.
        if (c.dropout_probability > 0 && random.Uniform() < c.dropout_probability) {
          m.state[i] = 2;
          continue;
        }
        double range = hit.distance;
        if (c.range_noise_sigma_m > 0) range += c.range_noise_sigma_m * random.Normal();
        range = std::max(range, 0.0);
        // As measured: range along the beam in the lidar frame at firing time, which the
        // driver's cloud presents as the frame at the stamp (no motion compensation).
        const Eigen::Vector3d p_lidar = range * m.directions[i];
        const double cos_incidence = std::abs(hit.normal.dot(m.rays[i].direction));
        const double reflectivity = std::clamp(hit.material->reflectivity, 0.0, 1.0);
        svr::LidarPoint& point = m.points[i];
        point.position = p_lidar.cast<float>();
        point.intensity =
            static_cast<float>(std::clamp(255.0 * reflectivity * cos_incidence, 0.0, 255.0));
        point.ring = static_cast<std::uint16_t>(k);
        point.time_offset_s = time_offset;
        m.state[i] = 1;
      }
    }
  };
  m.arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, blocks, 1), [&](const tbb::blocked_range<int>& r) {
      for (int b = r.begin(); b != r.end(); ++b) run_block(b);
    });
  });

  std::size_t returns = 0;
  for (const std::uint8_t s : m.state) {
    returns += s == 1 ? 1 : 0;
    result.dropped += s == 2 ? 1 : 0;
  }
  result.points.reserve(returns);
  result.instances.reserve(returns);
  for (std::size_t i = 0; i < m.state.size(); ++i) {
    if (m.state[i] != 1) continue;
    result.points.push_back(m.points[i]);
    result.instances.push_back(m.hits[i].instance);
  }
  return result;
}

}  // namespace svr::sim
