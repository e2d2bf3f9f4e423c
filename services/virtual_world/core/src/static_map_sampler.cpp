#include "svr/virtual_world/static_map_sampler.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>

#include "svr/world/road_geometry.h"

namespace svr::virtual_world {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;
/// Rays start this far from the viewpoint so a viewpoint that happens to sit on a surface
/// (a low lane marking under a very low viewpoint) does not sample itself.
constexpr float kRayStartM = 1e-3F;

[[noreturn]] void Invalid(const std::string& field, const std::string& requirement, double value) {
  throw std::invalid_argument("StaticMapConfig: " + field + " must be " + requirement + ", got " +
                              std::to_string(value));
}

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

std::uint64_t HashCell(const CellKey& k) {
  return SplitMix64(SplitMix64(SplitMix64(static_cast<std::uint64_t>(k.x)) ^ static_cast<std::uint64_t>(k.y)) ^
                    static_cast<std::uint64_t>(k.z));
}

struct CellHasher {
  std::size_t operator()(const CellKey& k) const { return static_cast<std::size_t>(HashCell(k)); }
};

}  // namespace

void StaticMapConfig::Validate() const {
  if (!(density_m > 0) || !std::isfinite(density_m)) Invalid("density_m", "> 0", density_m);
  if (max_points < 1) Invalid("max_points", ">= 1", static_cast<double>(max_points));
  if (!(viewpoint_spacing_m > 0) || !std::isfinite(viewpoint_spacing_m)) {
    Invalid("viewpoint_spacing_m", "> 0", viewpoint_spacing_m);
  }
  if (!(viewpoint_height_m > 0) || !std::isfinite(viewpoint_height_m)) {
    Invalid("viewpoint_height_m", "> 0", viewpoint_height_m);
  }
  if (!(nominal_range_m > 0) || !std::isfinite(nominal_range_m)) Invalid("nominal_range_m", "> 0", nominal_range_m);
  if (!(max_range_m > 0) || !std::isfinite(max_range_m)) Invalid("max_range_m", "> 0", max_range_m);
  if (!(min_elevation_deg >= -90 && min_elevation_deg < 90)) Invalid("min_elevation_deg", "in [-90, 90)", min_elevation_deg);
  if (!(max_elevation_deg > min_elevation_deg && max_elevation_deg <= 90)) {
    Invalid("max_elevation_deg", "in (min_elevation_deg, 90]", max_elevation_deg);
  }
  if (max_rays_per_viewpoint < 1) Invalid("max_rays_per_viewpoint", ">= 1", static_cast<double>(max_rays_per_viewpoint));
  if (threads < 0) Invalid("threads", ">= 0 (0 = all cores)", threads);
}

StaticMapSampler::StaticMapSampler(StaticMapConfig config) : config_(config) { config_.Validate(); }

std::vector<Eigen::Vector3d> StaticMapSampler::Viewpoints(const world::World& world) const {
  std::vector<Eigen::Vector3d> viewpoints;
  for (const world::Road& road : world.roads) {
    for (int lane = 0; lane < road.lanes; ++lane) {
      const world::LanePath path = world::LaneTravelPath(road, lane);
      const int count = std::max(1, static_cast<int>(std::floor(path.Length() / config_.viewpoint_spacing_m)) + 1);
      for (int i = 0; i < count; ++i) {
        const double s = std::min(path.Length(), i * config_.viewpoint_spacing_m);
        const Eigen::Vector2d p = path.PointAt(s);
        viewpoints.emplace_back(p.x(), p.y(), config_.viewpoint_height_m);
      }
    }
  }
  return viewpoints;
}

StaticMap StaticMapSampler::Sample(const world::World& world, const sim::Scene& scene) const {
  StaticMap map;
  const std::vector<Eigen::Vector3d> viewpoints = Viewpoints(world);
  map.viewpoints = viewpoints.size();

  // Angular grid: step = density / nominal range, widened until the grid fits the ray budget.
  const double elevation_span = (config_.max_elevation_deg - config_.min_elevation_deg) * kDeg;
  double step = config_.density_m / config_.nominal_range_m;
  auto grid_size = [&](double s) {
    const auto azimuths = static_cast<std::size_t>(std::ceil(2 * kPi / s));
    const auto elevations = static_cast<std::size_t>(std::floor(elevation_span / s)) + 1;
    return std::pair<std::size_t, std::size_t>(azimuths, elevations);
  };
  while (grid_size(step).first * grid_size(step).second > config_.max_rays_per_viewpoint) step *= 1.05;
  const auto [azimuths, elevations] = grid_size(step);

  std::vector<Eigen::Vector3f> directions;
  directions.reserve(azimuths * elevations);
  for (std::size_t e = 0; e < elevations; ++e) {
    const double elevation = config_.min_elevation_deg * kDeg + static_cast<double>(e) * step;
    for (std::size_t a = 0; a < azimuths; ++a) {
      const double azimuth = 2 * kPi * static_cast<double>(a) / static_cast<double>(azimuths);
      directions.emplace_back(static_cast<float>(std::cos(elevation) * std::cos(azimuth)),
                              static_cast<float>(std::cos(elevation) * std::sin(azimuth)),
                              static_cast<float>(std::sin(elevation)));
    }
  }

  std::unordered_map<CellKey, std::size_t, CellHasher> cell_of;  // cell -> index in map.points
  std::vector<CellKey> cells;
  const double inv_density = 1.0 / config_.density_m;
  const std::size_t workers = std::max<std::size_t>(
      1, config_.threads > 0 ? static_cast<std::size_t>(config_.threads) : std::thread::hardware_concurrency());
  // One ray and hit buffer per worker; each batch traces `workers` viewpoints in parallel,
  // then merges their hits in viewpoint order on this thread.
  std::vector<std::vector<sim::Ray>> rays(workers, std::vector<sim::Ray>(directions.size()));
  std::vector<std::vector<sim::RayHit>> hits(workers, std::vector<sim::RayHit>(directions.size()));
  auto trace = [&](std::size_t worker, const Eigen::Vector3d& viewpoint) {
    std::vector<sim::Ray>& r = rays[worker];
    for (std::size_t i = 0; i < directions.size(); ++i) {
      r[i].origin = viewpoint.cast<float>();
      r[i].direction = directions[i];
      r[i].t_near = kRayStartM;
      r[i].t_far = static_cast<float>(config_.max_range_m);
    }
    scene.IntersectBatch(r.data(), r.size(), hits[worker].data());
  };
  for (std::size_t first = 0; first < viewpoints.size(); first += workers) {
    const std::size_t batch = std::min(workers, viewpoints.size() - first);
    std::vector<std::thread> threads;
    for (std::size_t w = 1; w < batch; ++w) threads.emplace_back(trace, w, viewpoints[first + w]);
    trace(0, viewpoints[first]);
    for (std::thread& t : threads) t.join();
    for (std::size_t w = 0; w < batch; ++w) {
      map.rays_cast += directions.size();
      for (std::size_t i = 0; i < directions.size(); ++i) {
        const sim::RayHit& hit = hits[w][i];
        if (!hit.IsHit()) continue;
        const Eigen::Vector3f p = rays[w][i].origin + hit.distance * rays[w][i].direction;
        const CellKey key{static_cast<std::int64_t>(std::floor(p.x() * inv_density)),
                          static_cast<std::int64_t>(std::floor(p.y() * inv_density)),
                          static_cast<std::int64_t>(std::floor(p.z() * inv_density))};
        if (cell_of.emplace(key, map.points.size()).second) {
          map.points.push_back(p);
          map.normals.push_back(hit.normal);
          map.instances.push_back(hit.instance);
          cells.push_back(key);
        }
      }
    }
  }
  map.occupied_cells = map.points.size();
  if (map.points.size() > config_.max_points) {
    map.capped = true;
    // Keep the max_points cells of smallest hash (ties, which need a 64-bit collision, by
    // index), then restore the cast order.
    std::vector<std::size_t> order(map.points.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::vector<std::uint64_t> hash(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) hash[i] = HashCell(cells[i]);
    std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(config_.max_points), order.end(),
                     [&](std::size_t a, std::size_t b) { return hash[a] != hash[b] ? hash[a] < hash[b] : a < b; });
    order.resize(config_.max_points);
    std::sort(order.begin(), order.end());
    StaticMap kept;
    kept.viewpoints = map.viewpoints;
    kept.rays_cast = map.rays_cast;
    kept.occupied_cells = map.occupied_cells;
    kept.capped = true;
    for (std::size_t i : order) {
      kept.points.push_back(map.points[i]);
      kept.normals.push_back(map.normals[i]);
      kept.instances.push_back(map.instances[i]);
    }
    return kept;
  }
  return map;
}

}  // namespace svr::virtual_world
