#include "svr/sim/scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "svr/sim/agent_mesh.h"
#include "triangulate.h"

namespace svr::sim {
namespace {

constexpr unsigned kInvalidId = RTC_INVALID_GEOMETRY_ID;
constexpr int kPacket = 16;  // rays per Embree packet: AVX-512 width, one lidar column

// Embree reports errors through a callback; the first one is kept and thrown by Check().
struct ErrorSink {
  std::mutex mutex;
  std::string first;
};

void OnEmbreeError(void* user, RTCError code, const char* message) {
  auto* sink = static_cast<ErrorSink*>(user);
  std::lock_guard<std::mutex> lock(sink->mutex);
  if (sink->first.empty()) {
    sink->first = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                  (message != nullptr ? message : "");
  }
}

void CheckDirection(const Eigen::Vector3d& direction, double max_range, const char* where) {
  const double norm = direction.norm();
  if (!std::isfinite(norm) || norm == 0) {
    std::ostringstream message;
    message << "Scene::" << where << ": direction must be finite and non-zero, got ("
            << direction.transpose() << ")";
    throw std::invalid_argument(message.str());
  }
  if (!(max_range >= 0)) {
    throw std::invalid_argument(std::string("Scene::") + where + ": max_range must be >= 0, got " +
                                std::to_string(max_range));
  }
}

// Embree asserts on a ray it cannot trace (a coordinate beyond about 1.8e18 or not a number,
// a NaN interval); such a ray, from a pose gone wild outside, is a miss instead.
bool Traceable(const Ray& ray) {
  constexpr float kLargest = 1e18F;
  return (ray.origin.array().abs() <= kLargest).all() && (ray.direction.array().abs() <= kLargest).all() &&
         !std::isnan(ray.t_near) && !std::isnan(ray.t_far);
}

void CheckPatternScale(const world::Material& material) {
  if (!(material.pattern_scale_m > 0) || !std::isfinite(material.pattern_scale_m)) {
    throw std::invalid_argument("Scene::AddAgent: material '" + material.name +
                                "': pattern_scale_m must be finite and > 0, got " +
                                std::to_string(material.pattern_scale_m));
  }
}

}  // namespace

void SceneOptions::Validate() const {
  if (cylinder_sides < 3) {
    throw std::invalid_argument("SceneOptions: cylinder_sides must be >= 3, got " +
                                std::to_string(cylinder_sides));
  }
}

struct Scene::Impl {
  // A shape shared by every agent of that kind and size (liveries only change materials):
  // its own committed Embree scene.
  struct Shape {
    std::optional<world::AgentKind> kind;  // nullopt: a plain box
    Eigen::Vector3d size;
    RTCScene scene = nullptr;
    std::vector<Eigen::Vector3f> normals;    // per triangle, agent frame
    std::vector<std::uint8_t> texture_axis;  // per triangle
    std::vector<AgentPart> part;             // per triangle; all kBody for a box
  };
  struct Agent {
    unsigned geom_id = kInvalidId;
    std::size_t shape = 0;
    std::array<const world::Material*, kAgentPartCount> part_material{};
    world::InstanceId instance = world::kNoInstance;
    Eigen::Isometry3d X_world_agent = Eigen::Isometry3d::Identity();
    Eigen::Matrix3f R_world_agent = Eigen::Matrix3f::Identity();
    Eigen::Isometry3f X_agent_world = Eigen::Isometry3f::Identity();
    bool posed = false;
    bool hidden = false;
  };

  ErrorSink errors;
  RTCDevice device = nullptr;
  RTCScene static_scene = nullptr;
  RTCScene top = nullptr;
  unsigned static_geom_id = kInvalidId;  // the static scene's instance in `top`

  std::deque<world::Material> materials;  // stable addresses for Hit::material
  std::vector<const world::Material*> triangle_material;
  std::vector<world::InstanceId> triangle_instance;
  std::vector<Eigen::Vector3f> triangle_normal;
  std::vector<std::uint32_t> triangle_frame;
  std::vector<std::uint8_t> triangle_texture_axis;
  std::vector<Eigen::Isometry3f> X_frame_world;  // texture frames
  detail::TrafficLamps lamps;

  std::vector<Shape> shapes;
  std::vector<Agent> agents;
  std::vector<int> agent_of_geom;  // top-level geomID -> agent index, -1 for the static scene

  world::Lighting lighting;
  world::CameraEffects camera_effects;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  ~Impl() {
    for (auto& shape : shapes) rtcReleaseScene(shape.scene);
    if (top != nullptr) rtcReleaseScene(top);
    if (static_scene != nullptr) rtcReleaseScene(static_scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }

  void Check(const char* what) {
    std::lock_guard<std::mutex> lock(errors.mutex);
    if (!errors.first.empty()) {
      const std::string message = std::string("Scene: ") + what + ": " + errors.first;
      errors.first.clear();
      throw std::runtime_error(message);
    }
  }

  // A committed triangle-mesh scene from a soup.
  RTCScene MakeMeshScene(const detail::TriangleSoup& soup, RTCBuildQuality quality) {
    RTCScene scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(scene, quality);
    if (!soup.triangles.empty()) {
      RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      rtcSetGeometryBuildQuality(geometry, quality);
      auto* vertices = static_cast<float*>(
          rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                  3 * sizeof(float), soup.vertices.size()));
      auto* indices = static_cast<unsigned*>(
          rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                  3 * sizeof(unsigned), soup.triangles.size()));
      Check("allocating geometry buffers");
      for (std::size_t i = 0; i < soup.vertices.size(); ++i) {
        vertices[3 * i + 0] = soup.vertices[i].x();
        vertices[3 * i + 1] = soup.vertices[i].y();
        vertices[3 * i + 2] = soup.vertices[i].z();
      }
      for (std::size_t i = 0; i < soup.triangles.size(); ++i) {
        for (int k = 0; k < 3; ++k) indices[3 * i + k] = soup.triangles[i][k];
      }
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(scene, geometry);
      rtcReleaseGeometry(geometry);
    }
    rtcCommitScene(scene);
    Check("building a triangle hierarchy");
    return scene;
  }

  // The index of the shape of (kind, size), made from make_mesh() -> (soup, part per
  // triangle) the first time.
  template <class MakeMesh>
  std::size_t FindOrMakeShape(std::optional<world::AgentKind> kind, const Eigen::Vector3d& size,
                              MakeMesh&& make_mesh) {
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      if (shapes[i].kind == kind && shapes[i].size == size) return i;
    }
    auto [soup, part] = make_mesh();
    Shape shape;
    shape.kind = kind;
    shape.size = size;
    shape.normals = detail::FaceNormals(soup);
    shape.texture_axis = detail::TextureAxes(soup, shape.normals);
    shape.part = std::move(part);
    // A few hundred triangles at most: the best hierarchy costs next to nothing to build.
    shape.scene = MakeMeshScene(soup, RTC_BUILD_QUALITY_HIGH);
    shapes.push_back(std::move(shape));
    return shapes.size() - 1;
  }

  // Adds an instance of shapes[shape] to the top level, hidden until posed.
  AgentHandle AttachAgent(std::size_t shape,
                          const std::array<const world::Material*, kAgentPartCount>& part_material,
                          world::InstanceId instance) {
    Agent agent;
    agent.shape = shape;
    agent.part_material = part_material;
    agent.instance = instance;

    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(geometry, shapes[shape].scene);
    float identity[12];
    ToColumnMajor3x4(Eigen::Isometry3d::Identity(), identity);
    rtcSetGeometryTransform(geometry, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
    rtcDisableGeometry(geometry);  // invisible until posed
    rtcCommitGeometry(geometry);
    agent.geom_id = rtcAttachGeometry(top, geometry);
    rtcReleaseGeometry(geometry);
    Check("adding an agent");

    const auto handle = static_cast<AgentHandle>(agents.size());
    if (agent_of_geom.size() <= agent.geom_id) agent_of_geom.resize(agent.geom_id + 1, -1);
    agent_of_geom[agent.geom_id] = static_cast<int>(handle);
    agents.push_back(agent);
    rtcCommitScene(top);
    Check("committing the top level");
    return handle;
  }

  static void ToColumnMajor3x4(const Eigen::Isometry3d& X, float* m) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 3; ++r) m[3 * c + r] = static_cast<float>(X.matrix()(r, c));
    }
  }

  void ApplyPose(Agent& agent, const Eigen::Isometry3d& X_world_agent) {
    agent.X_world_agent = X_world_agent;
    agent.R_world_agent = X_world_agent.linear().cast<float>();
    agent.X_agent_world = X_world_agent.inverse(Eigen::Isometry).cast<float>();
    agent.posed = true;
    RTCGeometry geometry = rtcGetGeometry(top, agent.geom_id);
    float m[12];
    ToColumnMajor3x4(X_world_agent, m);
    rtcSetGeometryTransform(geometry, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, m);
    if (!agent.hidden) rtcEnableGeometry(geometry);
    rtcCommitGeometry(geometry);
  }

  Agent& AgentAt(AgentHandle handle, const char* where) {
    if (handle >= agents.size()) {
      throw std::out_of_range(std::string("Scene::") + where + ": unknown agent handle " +
                              std::to_string(handle) + " (" + std::to_string(agents.size()) +
                              " agents)");
    }
    return agents[handle];
  }

  static Eigen::Vector2f DropAxis(const Eigen::Vector3f& p, std::uint8_t axis) {
    switch (axis) {
      case 0:
        return {p.y(), p.z()};
      case 1:
        return {p.x(), p.z()};
      default:
        return {p.x(), p.y()};
    }
  }

  // Fills a RayHit from Embree's answer for a ray that hit.
  void Resolve(unsigned inst_id, unsigned prim_id, float t, const Eigen::Vector3f& origin,
               const Eigen::Vector3f& direction, RayHit& out) const {
    const Eigen::Vector3f point = origin + t * direction;
    const int agent_index = inst_id < agent_of_geom.size() ? agent_of_geom[inst_id] : -1;
    Eigen::Vector3f normal;
    if (agent_index < 0) {
      normal = triangle_normal[prim_id];
      out.texture_uv =
          DropAxis(X_frame_world[triangle_frame[prim_id]] * point, triangle_texture_axis[prim_id]);
      out.instance = triangle_instance[prim_id];
      out.material = triangle_material[prim_id];
    } else {
      const Agent& agent = agents[static_cast<std::size_t>(agent_index)];
      const Shape& shape = shapes[agent.shape];
      normal = agent.R_world_agent * shape.normals[prim_id];
      out.texture_uv = DropAxis(agent.X_agent_world * point, shape.texture_axis[prim_id]);
      out.instance = agent.instance;
      out.material = agent.part_material[static_cast<std::size_t>(shape.part[prim_id])];
    }
    if (normal.dot(direction) > 0) normal = -normal;
    out.normal = normal;
    out.distance = t;
  }
};

Scene::Scene(const world::World& world, const SceneOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Validate();
  Impl& s = *impl_;
  s.lighting = world.lighting;
  s.camera_effects = world.camera_effects;
  const world::CameraEffects& e = world.camera_effects;
  if (!(e.noise_sigma >= 0) || !(e.blur_sigma_px >= 0) || !(e.exposure_gain > 0) ||
      !(e.gamma > 0)) {
    std::ostringstream message;
    message << "Scene: world camera_effects out of range (need noise_sigma >= 0, "
               "blur_sigma_px >= 0, exposure_gain > 0, gamma > 0), got noise_sigma "
            << e.noise_sigma << ", blur_sigma_px " << e.blur_sigma_px << ", exposure_gain "
            << e.exposure_gain << ", gamma " << e.gamma;
    throw std::invalid_argument(message.str());
  }

  detail::TriangleSoup soup = detail::Triangulate(world, options, s.materials, s.lamps);
  s.triangle_material = std::move(soup.material);
  s.triangle_instance = std::move(soup.instance);
  s.triangle_normal = detail::FaceNormals(soup);
  s.triangle_texture_axis = detail::TextureAxes(soup, s.triangle_normal);
  s.triangle_frame = soup.frame;
  s.X_frame_world = soup.X_frame_world;

  s.device = rtcNewDevice(nullptr);
  if (s.device == nullptr) throw std::runtime_error("Scene: cannot create an Embree device");
  rtcSetDeviceErrorFunction(s.device, OnEmbreeError, &s.errors);

  // MEDIUM: HIGH (spatial splits) built 2-4x slower and traced no faster on track-like scenes.
  s.static_scene = s.MakeMeshScene(soup, RTC_BUILD_QUALITY_MEDIUM);

  // The top level holds only instances: the static scene (identity) and the agents. Moving an
  // agent recommits this small hierarchy; the static one is never touched again. (With the
  // static triangles attached here directly, Embree rebuilt them on every agent move.)
  s.top = rtcNewScene(s.device);
  rtcSetSceneFlags(s.top, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(s.top, RTC_BUILD_QUALITY_LOW);
  RTCGeometry instance = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(instance, s.static_scene);
  float identity[12];
  Impl::ToColumnMajor3x4(Eigen::Isometry3d::Identity(), identity);
  rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, identity);
  rtcCommitGeometry(instance);
  s.static_geom_id = rtcAttachGeometry(s.top, instance);
  rtcReleaseGeometry(instance);
  s.agent_of_geom.assign(s.static_geom_id + 1, -1);
  rtcCommitScene(s.top);
  s.Check("building the top-level hierarchy");
}

Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

AgentHandle Scene::AddAgent(const Eigen::Vector3d& box_size, const world::Material& material,
                            world::InstanceId instance) {
  if (!box_size.allFinite() || (box_size.array() <= 0).any()) {
    std::ostringstream message;
    message << "Scene::AddAgent: box_size must be finite and > 0 in every axis, got ("
            << box_size.transpose() << ")";
    throw std::invalid_argument(message.str());
  }
  CheckPatternScale(material);
  Impl& s = *impl_;
  const std::size_t shape = s.FindOrMakeShape(std::nullopt, box_size, [&] {
    detail::TriangleSoup soup;
    detail::AddBox(soup, Eigen::Isometry3d::Identity(), box_size, nullptr, world::kNoInstance);
    std::vector<AgentPart> part(soup.triangles.size(), AgentPart::kBody);
    return std::make_pair(std::move(soup), std::move(part));
  });
  s.materials.push_back(material);
  std::array<const world::Material*, kAgentPartCount> part_material;
  part_material.fill(&s.materials.back());
  return s.AttachAgent(shape, part_material, instance);
}

AgentHandle Scene::AddAgent(const world::AgentAppearance& appearance, world::InstanceId instance) {
  if (!appearance.size.allFinite() || (appearance.size.array() <= 0).any()) {
    std::ostringstream message;
    message << "Scene::AddAgent: size must be finite and > 0 in every axis, got ("
            << appearance.size.transpose() << ")";
    throw std::invalid_argument(message.str());
  }
  CheckPatternScale(appearance.body);
  std::array<world::Material, kAgentPartCount> materials;
  try {
    materials = AgentPartMaterials(appearance);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("Scene::AddAgent: ") + e.what());
  }
  Impl& s = *impl_;
  const std::size_t shape = s.FindOrMakeShape(appearance.kind, appearance.size, [&] {
    const AgentMesh mesh = BuildAgentMesh(appearance.kind, appearance.size);
    detail::TriangleSoup soup;
    soup.vertices = mesh.vertices;
    soup.triangles = mesh.triangles;
    soup.material.assign(mesh.triangles.size(), nullptr);
    soup.instance.assign(mesh.triangles.size(), world::kNoInstance);
    soup.frame.assign(mesh.triangles.size(), 0);
    return std::make_pair(std::move(soup), mesh.part);
  });
  std::array<const world::Material*, kAgentPartCount> part_material;
  for (std::size_t i = 0; i < kAgentPartCount; ++i) {
    s.materials.push_back(materials[i]);
    part_material[i] = &s.materials.back();
  }
  return s.AttachAgent(shape, part_material, instance);
}

void Scene::SetAgentPose(AgentHandle agent, const Eigen::Isometry3d& X_world_agent) {
  Impl& s = *impl_;
  s.ApplyPose(s.AgentAt(agent, "SetAgentPose"), X_world_agent);
  rtcCommitScene(s.top);
  s.Check("committing the top level");
}

void Scene::SetAgentPoses(const std::vector<std::pair<AgentHandle, Eigen::Isometry3d>>& poses) {
  Impl& s = *impl_;
  for (const auto& [agent, X_world_agent] : poses) s.AgentAt(agent, "SetAgentPoses");
  for (const auto& [agent, X_world_agent] : poses) s.ApplyPose(s.agents[agent], X_world_agent);
  rtcCommitScene(s.top);
  s.Check("committing the top level");
}

void Scene::SetAgentVisible(AgentHandle agent, bool visible) {
  Impl& s = *impl_;
  Impl::Agent& a = s.AgentAt(agent, "SetAgentVisible");
  a.hidden = !visible;
  RTCGeometry geometry = rtcGetGeometry(s.top, a.geom_id);
  if (visible && a.posed) {
    rtcEnableGeometry(geometry);
  } else {
    rtcDisableGeometry(geometry);
  }
  rtcCommitGeometry(geometry);
  rtcCommitScene(s.top);
  s.Check("committing the top level");
}

const Eigen::Isometry3d& Scene::AgentPose(AgentHandle agent) const {
  if (agent >= impl_->agents.size()) {
    throw std::out_of_range("Scene::AgentPose: unknown agent handle " + std::to_string(agent));
  }
  return impl_->agents[agent].X_world_agent;
}

void Scene::SetTime(double t_s) { detail::LightLamps(impl_->lamps, t_s); }

std::optional<Hit> Scene::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                    double max_range) const {
  CheckDirection(direction, max_range, "Intersect");
  Ray ray;
  ray.origin = origin.cast<float>();
  ray.direction = direction.normalized().cast<float>();
  ray.t_far = static_cast<float>(max_range);
  RayHit hit;
  IntersectBatch(&ray, 1, &hit);
  if (!hit.IsHit()) return std::nullopt;
  Hit out;
  out.distance = hit.distance;
  out.point = origin + out.distance * direction.normalized();
  out.normal = hit.normal.cast<double>();
  out.instance = hit.instance;
  out.material = hit.material;
  return out;
}

bool Scene::Occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                     double max_range) const {
  CheckDirection(direction, max_range, "Occluded");
  Ray ray;
  ray.origin = origin.cast<float>();
  ray.direction = direction.normalized().cast<float>();
  ray.t_far = static_cast<float>(max_range);
  std::uint8_t occluded = 0;
  OccludedBatch(&ray, 1, &occluded);
  return occluded != 0;
}

void Scene::IntersectBatch(const Ray* rays, std::size_t count, RayHit* hits) const {
  const Impl& s = *impl_;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  alignas(64) RTCRayHit16 packet;
  alignas(64) int valid[kPacket];
  for (std::size_t begin = 0; begin < count; begin += kPacket) {
    const int n = static_cast<int>(std::min<std::size_t>(kPacket, count - begin));
    if (n == 1) {
      // A lone ray (single queries, the tail of a batch) is cheaper without the packet.
      RTCRayHit single;
      const Ray& ray = rays[begin];
      if (!Traceable(ray)) {
        hits[begin] = RayHit{};
        continue;
      }
      single.ray.org_x = ray.origin.x();
      single.ray.org_y = ray.origin.y();
      single.ray.org_z = ray.origin.z();
      single.ray.dir_x = ray.direction.x();
      single.ray.dir_y = ray.direction.y();
      single.ray.dir_z = ray.direction.z();
      single.ray.tnear = ray.t_near;
      single.ray.tfar = ray.t_far;
      single.ray.time = 0;
      single.ray.mask = 0xFFFFFFFFU;
      single.ray.id = 0;
      single.ray.flags = 0;
      single.hit.geomID = kInvalidId;
      single.hit.instID[0] = kInvalidId;
      rtcIntersect1(s.top, &context, &single);
      RayHit& out = hits[begin];
      out = RayHit{};
      if (single.hit.geomID != kInvalidId) {
        s.Resolve(single.hit.instID[0], single.hit.primID, single.ray.tfar, ray.origin,
                  ray.direction, out);
      }
      continue;
    }
    for (int i = 0; i < kPacket; ++i) {
      if (i >= n) {
        valid[i] = 0;
        continue;
      }
      const Ray& ray = rays[begin + static_cast<std::size_t>(i)];
      valid[i] = Traceable(ray) ? -1 : 0;
      packet.ray.org_x[i] = ray.origin.x();
      packet.ray.org_y[i] = ray.origin.y();
      packet.ray.org_z[i] = ray.origin.z();
      packet.ray.dir_x[i] = ray.direction.x();
      packet.ray.dir_y[i] = ray.direction.y();
      packet.ray.dir_z[i] = ray.direction.z();
      packet.ray.tnear[i] = ray.t_near;
      packet.ray.tfar[i] = ray.t_far;
      packet.ray.time[i] = 0;
      packet.ray.mask[i] = 0xFFFFFFFFU;
      packet.ray.id[i] = static_cast<unsigned>(i);
      packet.ray.flags[i] = 0;
      packet.hit.geomID[i] = kInvalidId;
      packet.hit.instID[0][i] = kInvalidId;
    }
    rtcIntersect16(valid, s.top, &context, &packet);
    for (int i = 0; i < n; ++i) {
      const std::size_t k = begin + static_cast<std::size_t>(i);
      RayHit& out = hits[k];
      out = RayHit{};
      if (packet.hit.geomID[i] == kInvalidId) continue;
      s.Resolve(packet.hit.instID[0][i], packet.hit.primID[i], packet.ray.tfar[i], rays[k].origin,
                rays[k].direction, out);
    }
  }
}

void Scene::OccludedBatch(const Ray* rays, std::size_t count, std::uint8_t* occluded) const {
  const Impl& s = *impl_;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  alignas(64) RTCRay16 packet;
  alignas(64) int valid[kPacket];
  for (std::size_t begin = 0; begin < count; begin += kPacket) {
    const int n = static_cast<int>(std::min<std::size_t>(kPacket, count - begin));
    for (int i = 0; i < kPacket; ++i) {
      if (i >= n) {
        valid[i] = 0;
        continue;
      }
      const Ray& ray = rays[begin + static_cast<std::size_t>(i)];
      valid[i] = Traceable(ray) ? -1 : 0;
      packet.org_x[i] = ray.origin.x();
      packet.org_y[i] = ray.origin.y();
      packet.org_z[i] = ray.origin.z();
      packet.dir_x[i] = ray.direction.x();
      packet.dir_y[i] = ray.direction.y();
      packet.dir_z[i] = ray.direction.z();
      packet.tnear[i] = ray.t_near;
      packet.tfar[i] = ray.t_far;
      packet.time[i] = 0;
      packet.mask[i] = 0xFFFFFFFFU;
      packet.id[i] = static_cast<unsigned>(i);
      packet.flags[i] = 0;
    }
    rtcOccluded16(valid, s.top, &context, &packet);
    for (int i = 0; i < n; ++i) {
      // Embree marks an occluded ray by setting its tfar to -inf.
      occluded[begin + static_cast<std::size_t>(i)] = valid[i] != 0 && packet.tfar[i] < 0 ? 1 : 0;
    }
  }
}

const world::Lighting& Scene::lighting() const { return impl_->lighting; }

const world::CameraEffects& Scene::camera_effects() const { return impl_->camera_effects; }

std::size_t Scene::StaticTriangleCount() const { return impl_->triangle_normal.size(); }

std::size_t Scene::AgentCount() const { return impl_->agents.size(); }

}  // namespace svr::sim
