#include "svr/world/agent_appearance.h"

#include <cstdint>

namespace svr::world {
namespace {

Livery Make(const char* name, Eigen::Vector3f body, Eigen::Vector3f trim,
            Eigen::Vector3f skin = {0.8F, 0.6F, 0.45F}, Eigen::Vector3f hair = {0.1F, 0.07F, 0.05F}) {
  Livery livery;
  livery.name = name;
  livery.body = body;
  livery.trim = trim;
  livery.skin = skin;
  livery.hair = hair;
  return livery;
}

using V = Eigen::Vector3f;

const std::vector<Livery>& VehicleLiveries() {
  // Livery 0 is agent_vehicle's red (world_loader.cpp DefaultMaterials).
  static const std::vector<Livery> liveries = {
      Make("red", V(0.8F, 0.15F, 0.1F), V(0.15F, 0.15F, 0.15F)),
      Make("white", V(0.88F, 0.88F, 0.86F), V(0.3F, 0.3F, 0.3F)),
      Make("silver", V(0.6F, 0.62F, 0.65F), V(0.2F, 0.2F, 0.2F)),
      Make("black", V(0.08F, 0.08F, 0.09F), V(0.3F, 0.3F, 0.3F)),
      Make("blue", V(0.1F, 0.25F, 0.7F), V(0.15F, 0.15F, 0.15F)),
      Make("taxi", V(0.95F, 0.75F, 0.1F), V(0.1F, 0.1F, 0.1F)),
      Make("green", V(0.12F, 0.45F, 0.2F), V(0.15F, 0.15F, 0.15F)),
  };
  return liveries;
}

const std::vector<Livery>& PedestrianLiveries() {
  // Livery 0 is agent_pedestrian's high-visibility yellow.
  static const std::vector<Livery> liveries = {
      Make("hi_vis", V(0.95F, 0.75F, 0.1F), V(0.15F, 0.18F, 0.3F), V(0.85F, 0.65F, 0.5F), V(0.35F, 0.22F, 0.1F)),
      Make("red_coat", V(0.7F, 0.1F, 0.12F), V(0.12F, 0.12F, 0.12F), V(0.55F, 0.38F, 0.26F), V(0.05F, 0.04F, 0.04F)),
      Make("blue_jeans", V(0.85F, 0.85F, 0.82F), V(0.15F, 0.25F, 0.5F), V(0.9F, 0.72F, 0.6F), V(0.75F, 0.6F, 0.3F)),
      Make("business", V(0.2F, 0.2F, 0.22F), V(0.18F, 0.18F, 0.2F), V(0.35F, 0.22F, 0.15F), V(0.04F, 0.03F, 0.03F)),
      Make("green_jacket", V(0.2F, 0.45F, 0.25F), V(0.35F, 0.3F, 0.22F), V(0.75F, 0.55F, 0.4F), V(0.55F, 0.55F, 0.55F)),
      Make("purple_top", V(0.45F, 0.2F, 0.55F), V(0.1F, 0.1F, 0.12F), V(0.65F, 0.45F, 0.32F), V(0.2F, 0.1F, 0.05F)),
  };
  return liveries;
}

}  // namespace

const char* ToString(AgentKind kind) {
  return kind == AgentKind::kPedestrian ? "pedestrian" : "vehicle";
}

const std::vector<Livery>& Liveries(AgentKind kind) {
  return kind == AgentKind::kPedestrian ? PedestrianLiveries() : VehicleLiveries();
}

std::optional<int> FindLivery(AgentKind kind, const std::string& name) {
  const std::vector<Livery>& liveries = Liveries(kind);
  for (std::size_t i = 0; i < liveries.size(); ++i) {
    if (liveries[i].name == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

int DefaultLivery(AgentKind kind, const std::string& agent_id) {
  // FNV-1a, 32 bit: std::hash is not specified, so it could differ between standard libraries.
  std::uint32_t hash = 2166136261U;
  for (const char c : agent_id) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 16777619U;
  }
  return static_cast<int>(hash % Liveries(kind).size());
}

std::string LiveryNames(AgentKind kind) {
  std::string names;
  for (const Livery& livery : Liveries(kind)) {
    if (!names.empty()) names += ", ";
    names += livery.name;
  }
  return names;
}

}  // namespace svr::world
