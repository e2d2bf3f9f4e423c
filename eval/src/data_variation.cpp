#include "svr/eval/data_variation.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

namespace svr::eval {
namespace {

void Require(bool ok, const std::string& what, const std::string& field, const std::string& rule, double value) {
  if (ok) return;
  std::ostringstream os;
  os << what << "." << field << " must be " << rule << " (got " << value << ")";
  throw std::invalid_argument(os.str());
}

bool InRange(double value, double low, double high) { return std::isfinite(value) && value >= low && value <= high; }

// A seeded uniform source; std::mt19937_64 and libstdc++'s distributions are deterministic
// on one platform, which is what a dataset's seed promises.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : random_(seed) {}
  double Uniform(double low, double high) { return std::uniform_real_distribution<double>(low, high)(random_); }
  double Scale(double jitter) { return jitter > 0 ? Uniform(1 - jitter, 1 + jitter) : 1.0; }
  double Normal() { return std::normal_distribution<double>(0, 1)(random_); }

 private:
  std::mt19937_64 random_;
};

}  // namespace

std::uint64_t DeriveSeed(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a + 0x9E3779B97F4A7C15ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

void ScenarioVariation::Validate() const {
  const char* what = "ScenarioVariation";
  Require(InRange(speed_jitter, 0, 0.9), what, "speed_jitter", "in [0, 0.9]", speed_jitter);
  Require(InRange(trigger_jitter, 0, 0.9), what, "trigger_jitter", "in [0, 0.9]", trigger_jitter);
  Require(InRange(target_speed_jitter, 0, 0.9), what, "target_speed_jitter", "in [0, 0.9]", target_speed_jitter);
  Require(InRange(ego_start_max_m, 0, 10), what, "ego_start_max_m", "in [0, 10] m", ego_start_max_m);
  Require(InRange(agent_start_max_m, 0, 10), what, "agent_start_max_m", "in [0, 10] m", agent_start_max_m);
}

void VaryScenario(scenario::Scenario& scenario, const ScenarioVariation& variation, std::uint64_t seed) {
  variation.Validate();
  Draw draw(seed);
  scenario.ego.target_speed_mps *= draw.Scale(variation.target_speed_jitter);
  scenario.ego.start.s_m += draw.Uniform(0, variation.ego_start_max_m);
  for (scenario::AgentSpec& agent : scenario.agents) {
    agent.speed_mps *= draw.Scale(variation.speed_jitter);
    if (agent.start) agent.start->s_m += draw.Uniform(0, variation.agent_start_max_m);
    for (scenario::Event& event : agent.events) {
      // A light-state trigger has no value to vary; every other one is a time, a distance or a
      // TTC, all positive, and stays so.
      if (event.when.kind != scenario::Trigger::Kind::kLightState) event.when.value *= draw.Scale(variation.trigger_jitter);
      if (event.action.kind == scenario::Action::Kind::kSetSpeed) {
        event.action.speed_mps *= draw.Scale(variation.speed_jitter);
      }
    }
  }
}

void AppearanceVariation::Validate() const {
  const char* what = "AppearanceVariation";
  Require(InRange(color_gain_jitter, 0, 1), what, "color_gain_jitter", "in [0, 1]", color_gain_jitter);
  Require(InRange(min_texture_contrast, 0, 10), what, "min_texture_contrast", "in [0, 10]", min_texture_contrast);
  Require(InRange(max_texture_contrast, min_texture_contrast, 10), what, "max_texture_contrast",
          "in [min_texture_contrast, 10]", max_texture_contrast);
  Require(std::isfinite(min_sun_elevation_deg) && min_sun_elevation_deg > 0 && min_sun_elevation_deg <= 90, what,
          "min_sun_elevation_deg", "in (0, 90]", min_sun_elevation_deg);
  Require(InRange(max_sun_elevation_deg, min_sun_elevation_deg, 90), what, "max_sun_elevation_deg",
          "in [min_sun_elevation_deg, 90]", max_sun_elevation_deg);
  Require(InRange(min_ambient, 0, 1), what, "min_ambient", "in [0, 1]", min_ambient);
  Require(InRange(max_ambient, min_ambient, 1), what, "max_ambient", "in [min_ambient, 1]", max_ambient);
}

void VaryAppearance(world::Perturbation& perturbation, const world::World& twin, const AppearanceVariation& variation,
                    std::uint64_t seed) {
  variation.Validate();
  Draw draw(seed);
  perturbation.texture_contrast = draw.Uniform(variation.min_texture_contrast, variation.max_texture_contrast);
  perturbation.lighting.sun_azimuth_deg = draw.Uniform(0, 360);
  perturbation.lighting.sun_elevation_deg = draw.Uniform(variation.min_sun_elevation_deg, variation.max_sun_elevation_deg);
  perturbation.lighting.ambient = draw.Uniform(variation.min_ambient, variation.max_ambient);
  for (const auto& [name, material] : twin.materials) {  // std::map: a fixed order for the draws
    if (name.rfind("agent_", 0) == 0) continue;
    const auto existing = std::find_if(perturbation.material_overrides.begin(), perturbation.material_overrides.end(),
                                       [&](const world::MaterialOverride& o) { return o.name == name; });
    world::MaterialOverride& override_ =
        existing != perturbation.material_overrides.end() ? *existing : perturbation.material_overrides.emplace_back();
    override_.name = name;
    const Eigen::Vector3f base = override_.base_color.value_or(material.base_color);
    const Eigen::Vector3f pattern = override_.pattern_color.value_or(material.pattern_color);
    Eigen::Vector3f gain;
    for (int c = 0; c < 3; ++c) gain[c] = static_cast<float>(draw.Scale(variation.color_gain_jitter));
    override_.base_color = base.cwiseProduct(gain).cwiseMax(0.0F).cwiseMin(1.0F);
    override_.pattern_color = pattern.cwiseProduct(gain).cwiseMax(0.0F).cwiseMin(1.0F);
  }
}

void TwinPoseErrorConfig::Validate() const {
  const char* what = "TwinPoseErrorConfig";
  Require(InRange(position_std_m, 0, 10), what, "position_std_m", "in [0, 10] m", position_std_m);
  Require(InRange(yaw_std_deg, 0, 90), what, "yaw_std_deg", "in [0, 90] deg", yaw_std_deg);
  Require(std::isfinite(correlation_s) && correlation_s > 0 && correlation_s <= 1e6, what, "correlation_s",
          "in (0, 1e6] s", correlation_s);
}

struct TwinPoseError::Impl {
  Impl(const TwinPoseErrorConfig& c, std::uint64_t seed) : config((c.Validate(), c)), draw(seed) {}

  TwinPoseErrorConfig config;
  Draw draw;
  bool started = false;
  Nanoseconds last_ns = 0;
  Eigen::Vector3d error = Eigen::Vector3d::Zero();  // x, y (m), yaw (rad) in the base frame
};

TwinPoseError::TwinPoseError(const TwinPoseErrorConfig& config, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(config, seed)) {}
TwinPoseError::~TwinPoseError() = default;
TwinPoseError::TwinPoseError(TwinPoseError&&) noexcept = default;
TwinPoseError& TwinPoseError::operator=(TwinPoseError&&) noexcept = default;

Eigen::Isometry3d TwinPoseError::Apply(Nanoseconds stamp_ns, const Eigen::Isometry3d& X_virtual_base_true) {
  Impl& s = *impl_;
  const Eigen::Vector3d std_dev(s.config.position_std_m, s.config.position_std_m, s.config.yaw_std_deg * M_PI / 180);
  if (!s.started) {
    for (int i = 0; i < 3; ++i) s.error[i] = std_dev[i] * s.draw.Normal();
    s.started = true;
  } else if (stamp_ns < s.last_ns) {
    throw std::invalid_argument("TwinPoseError: stamp " + std::to_string(stamp_ns) + " ns is before the previous " +
                                std::to_string(s.last_ns) + " ns");
  } else if (stamp_ns > s.last_ns) {
    // Exact discretisation of dx = -x / tau dt + sigma sqrt(2 / tau) dW: stationary std sigma.
    const double dt = static_cast<double>(stamp_ns - s.last_ns) * 1e-9;
    const double decay = std::exp(-dt / s.config.correlation_s);
    const double spread = std::sqrt(std::max(0.0, 1 - decay * decay));
    for (int i = 0; i < 3; ++i) s.error[i] = decay * s.error[i] + std_dev[i] * spread * s.draw.Normal();
  }
  s.last_ns = stamp_ns;
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  E.translation() = Eigen::Vector3d(s.error.x(), s.error.y(), 0);
  E.linear() = Eigen::AngleAxisd(s.error.z(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X_virtual_base_true * E;
}

}  // namespace svr::eval
