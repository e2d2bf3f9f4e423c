#pragma once

// How a scenario's agents look: their kind, the size of the box their mesh fills, the body
// material and a livery (the colours of the other parts). Plain data and the livery
// catalogue; the meshes themselves are built by svr_sim (svr/sim/agent_mesh.h).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "svr/world/world.h"

namespace svr::world {

enum class AgentKind { kVehicle, kPedestrian };

/// "vehicle" or "pedestrian", as scenario files spell the kind.
const char* ToString(AgentKind kind);

/// The colours of one agent's parts (linear RGB in [0, 1]). Which fields a kind uses:
///   vehicle     body (paint), trim (bumpers)
///   pedestrian  body (shirt and sleeves), trim (trousers), skin (face, neck, hands), hair
struct Livery {
  std::string name;
  Eigen::Vector3f body{0.5F, 0.5F, 0.5F};
  Eigen::Vector3f trim{0.2F, 0.2F, 0.2F};
  Eigen::Vector3f skin{0.8F, 0.6F, 0.45F};
  Eigen::Vector3f hair{0.1F, 0.07F, 0.05F};
};

/// The liveries of @p kind, at least two, names unique within the kind. Livery 0 of each kind
/// has the body colour of the kind's built-in material (agent_vehicle, agent_pedestrian).
const std::vector<Livery>& Liveries(AgentKind kind);

/// Index into Liveries(@p kind) of the livery called @p name; nullopt if there is none.
std::optional<int> FindLivery(AgentKind kind, const std::string& name);

/// The livery an agent gets when its scenario names none: a fixed hash (FNV-1a, the same on
/// every platform and run) of @p agent_id modulo the number of liveries, so agents differ
/// from one another while a scenario renders the same every time.
int DefaultLivery(AgentKind kind, const std::string& agent_id);

/// The names of Liveries(@p kind), comma-separated (for error messages).
std::string LiveryNames(AgentKind kind);

/// Everything a renderer needs to build and paint one agent.
struct AgentAppearance {
  AgentKind kind = AgentKind::kVehicle;
  /// m, > 0: length (x, forward), width (y), height (z) of the box the mesh fills; the agent's
  /// frame sits at the centre of its bottom face.
  Eigen::Vector3d size{0.32, 0.22, 0.25};
  Material body;   ///< vehicle paint (lower body, pillars, roof); pedestrian shirt and sleeves
  int livery = 0;  ///< index into Liveries(kind)
};

}  // namespace svr::world
