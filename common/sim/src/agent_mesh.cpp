#include "svr/sim/agent_mesh.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace svr::sim {
namespace {

using Eigen::Vector3d;

constexpr int kWheelSides = 12;  // a 12-gon reads as round at the sizes the camera sees agents
constexpr int kLimbSides = 10;
constexpr int kHeadMeridians = 12;
constexpr int kHeadParallels = 8;

// Collects convex solids into an AgentMesh. Each triangle is turned to face away from the
// current solid's interior point, so callers may list corners either way round.
class MeshBuilder {
 public:
  explicit MeshBuilder(AgentMesh& mesh) : mesh_(mesh) {}

  // Starts a new solid; @p interior must lie strictly inside it.
  void BeginSolid(const Vector3d& interior) {
    interior_ = interior;
    solid_ = static_cast<std::uint16_t>(solid_count_++);
  }

  void Triangle(const Vector3d& a, const Vector3d& b, const Vector3d& c, AgentPart part) {
    const Vector3d normal = (b - a).cross(c - a);
    const bool outward = normal.dot((a + b + c) / 3 - interior_) >= 0;
    const auto base = static_cast<unsigned>(mesh_.vertices.size());
    mesh_.vertices.push_back(a.cast<float>());
    mesh_.vertices.push_back((outward ? b : c).cast<float>());
    mesh_.vertices.push_back((outward ? c : b).cast<float>());
    mesh_.triangles.push_back({base, base + 1, base + 2});
    mesh_.part.push_back(part);
    mesh_.solid.push_back(solid_);
  }

  // a, b, c, d in order around a planar quad.
  void Quad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d,
            AgentPart part) {
    Triangle(a, b, c, part);
    Triangle(a, c, d, part);
  }

  // A planar quad a b c d (u runs a -> b, v runs a -> d) with a panel of @p inset_part inset
  // by the given fractions of its sides, framed by @p frame_part: four frame quads and the
  // panel, sharing edges, so the face stays watertight.
  void InsetQuad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d,
                 AgentPart frame_part, AgentPart inset_part, double u0, double u1, double v0,
                 double v1) {
    const auto at = [&](double u, double v) {
      return (1 - u) * (1 - v) * a + u * (1 - v) * b + u * v * c + (1 - u) * v * d;
    };
    const Vector3d ia = at(u0, v0);
    const Vector3d ib = at(1 - u1, v0);
    const Vector3d ic = at(1 - u1, 1 - v1);
    const Vector3d id = at(u0, 1 - v1);
    Quad(a, b, ib, ia, frame_part);
    Quad(b, c, ic, ib, frame_part);
    Quad(c, d, id, ic, frame_part);
    Quad(d, a, ia, id, frame_part);
    Quad(ia, ib, ic, id, inset_part);
  }

  void Box(const Vector3d& lo, const Vector3d& hi, AgentPart part) {
    BeginSolid((lo + hi) / 2);
    const auto v = [&](int x, int y, int z) {
      return Vector3d(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z());
    };
    Quad(v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1), part);  // +x
    Quad(v(0, 0, 0), v(0, 1, 0), v(0, 1, 1), v(0, 0, 1), part);  // -x
    Quad(v(0, 1, 0), v(1, 1, 0), v(1, 1, 1), v(0, 1, 1), part);  // +y
    Quad(v(0, 0, 0), v(1, 0, 0), v(1, 0, 1), v(0, 0, 1), part);  // -y
    Quad(v(0, 0, 1), v(1, 0, 1), v(1, 1, 1), v(0, 1, 1), part);  // top
    Quad(v(0, 0, 0), v(1, 0, 0), v(1, 1, 0), v(0, 1, 0), part);  // bottom
  }

  // A prism between two rings of equal size whose corresponding edges are parallel (so the
  // side quads are planar): caps are fans. @p cap1_rim > 0 insets a hub of that fraction of
  // the ring's size in the second cap, painted @p rim_part.
  void RingSolid(const std::vector<Vector3d>& ring0, const std::vector<Vector3d>& ring1,
                 AgentPart side_part, AgentPart cap_part, double cap1_rim = 0,
                 AgentPart rim_part = AgentPart::kRim) {
    const std::size_t n = ring0.size();
    Vector3d centre0 = Vector3d::Zero();
    Vector3d centre1 = Vector3d::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      centre0 += ring0[k] / static_cast<double>(n);
      centre1 += ring1[k] / static_cast<double>(n);
    }
    BeginSolid((centre0 + centre1) / 2);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t next = (k + 1) % n;
      Quad(ring0[k], ring0[next], ring1[next], ring1[k], side_part);
    }
    for (std::size_t k = 1; k + 1 < n; ++k) Triangle(ring0[0], ring0[k], ring0[k + 1], cap_part);
    if (cap1_rim <= 0) {
      for (std::size_t k = 1; k + 1 < n; ++k) Triangle(ring1[0], ring1[k], ring1[k + 1], cap_part);
      return;
    }
    std::vector<Vector3d> hub(n);
    for (std::size_t k = 0; k < n; ++k) hub[k] = centre1 + cap1_rim * (ring1[k] - centre1);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t next = (k + 1) % n;
      Quad(ring1[k], ring1[next], hub[next], hub[k], cap_part);
    }
    for (std::size_t k = 1; k + 1 < n; ++k) Triangle(hub[0], hub[k], hub[k + 1], rim_part);
  }

  // An upright prism of elliptic section centred on (x, y): semi-axes (rx, ry) at z0, scaled by
  // @p top_scale at z1.
  void UprightLimb(double x, double y, double z0, double z1, double rx, double ry,
                   double top_scale, AgentPart part) {
    std::vector<Vector3d> bottom(kLimbSides);
    std::vector<Vector3d> top(kLimbSides);
    for (int k = 0; k < kLimbSides; ++k) {
      // Half a step off the x axis puts corners at ±y: the limb is exactly 2 ry wide.
      const double angle = 2 * M_PI * (k + 0.5) / kLimbSides;
      const double cx = rx * std::cos(angle);
      const double cy = ry * std::sin(angle);
      bottom[static_cast<std::size_t>(k)] = Vector3d(x + cx, y + cy, z0);
      top[static_cast<std::size_t>(k)] = Vector3d(x + top_scale * cx, y + top_scale * cy, z1);
    }
    RingSolid(bottom, top, part, part);
  }

  // A UV ellipsoid; a triangle is hair if its centre is in the top part or at the back
  // (-x) above the ears, skin otherwise.
  void Head(const Vector3d& centre, const Vector3d& radii) {
    BeginSolid(centre);
    const auto point = [&](int parallel, int meridian) {
      const double polar = M_PI * parallel / kHeadParallels;  // 0 at the top
      const double azimuth = 2 * M_PI * meridian / kHeadMeridians;
      return Vector3d(centre.x() + radii.x() * std::sin(polar) * std::cos(azimuth),
                      centre.y() + radii.y() * std::sin(polar) * std::sin(azimuth),
                      centre.z() + radii.z() * std::cos(polar));
    };
    const auto part_of = [&](const Vector3d& a, const Vector3d& b, const Vector3d& c) {
      const Vector3d m = (a + b + c) / 3 - centre;
      const bool top = m.z() > 0.35 * radii.z();
      const bool back = m.x() < -0.3 * radii.x() && m.z() > -0.2 * radii.z();
      return top || back ? AgentPart::kHair : AgentPart::kSkin;
    };
    for (int p = 0; p < kHeadParallels; ++p) {
      for (int m = 0; m < kHeadMeridians; ++m) {
        const Vector3d a = point(p, m);
        const Vector3d b = point(p, m + 1);
        const Vector3d c = point(p + 1, m + 1);
        const Vector3d d = point(p + 1, m);
        if (p > 0) Triangle(a, b, c, part_of(a, b, c));                   // none at the top pole
        if (p + 1 < kHeadParallels) Triangle(a, c, d, part_of(a, c, d));  // nor at the bottom
      }
    }
  }

 private:
  AgentMesh& mesh_;
  Vector3d interior_ = Vector3d::Zero();
  std::uint16_t solid_ = 0;
  int solid_count_ = 0;
};

void BuildVehicle(MeshBuilder& builder, const Vector3d& size) {
  const double l = size.x();
  const double w = size.y();
  const double h = size.z();
  const double hl = l / 2;
  const double hw = w / 2;
  const double r = std::min({0.17 * l, 0.24 * h, 0.3 * w});  // wheel radius
  const double tyre_width = 0.18 * w;
  const double end_depth = 0.03 * l;    // bumpers and lamps stand this proud of the body
  const double clearance = 0.45 * r;    // underside of the body
  const double belt = 0.58 * h;         // where the cabin starts
  const double body_hw = hw - 0.035 * w;

  for (const double x : {-0.3 * l, 0.3 * l}) {
    for (const double side : {-1.0, 1.0}) {
      std::vector<Vector3d> inner(kWheelSides);
      std::vector<Vector3d> outer(kWheelSides);
      for (int k = 0; k < kWheelSides; ++k) {
        const double angle = 2 * M_PI * k / kWheelSides;
        const double dx = r * std::cos(angle);
        const double dz = r + r * std::sin(angle);
        inner[static_cast<std::size_t>(k)] = Vector3d(x + dx, side * (hw - tyre_width), dz);
        outer[static_cast<std::size_t>(k)] = Vector3d(x + dx, side * hw, dz);
      }
      builder.RingSolid(inner, outer, AgentPart::kTyre, AgentPart::kTyre, 0.6, AgentPart::kRim);
    }
  }

  builder.Box({-hl + end_depth, -body_hw, clearance}, {hl - end_depth, body_hw, belt},
              AgentPart::kBody);

  // Cabin: a frustum set back from the bonnet, glass inset in its front, back and sides.
  const double bottom_x0 = -0.44 * l;
  const double bottom_x1 = 0.18 * l;
  const double top_x0 = -0.37 * l;
  const double top_x1 = -0.02 * l;
  const double bottom_hw = hw - 0.05 * w;
  const double top_hw = 0.38 * w;
  // Corners: b at the belt line, t at the roof; first digit back (0) or front (1), second
  // right (0) or left (1).
  const Vector3d b00(bottom_x0, -bottom_hw, belt);
  const Vector3d b10(bottom_x1, -bottom_hw, belt);
  const Vector3d b11(bottom_x1, bottom_hw, belt);
  const Vector3d b01(bottom_x0, bottom_hw, belt);
  const Vector3d t00(top_x0, -top_hw, h);
  const Vector3d t10(top_x1, -top_hw, h);
  const Vector3d t11(top_x1, top_hw, h);
  const Vector3d t01(top_x0, top_hw, h);
  builder.BeginSolid((b00 + b11 + t00 + t11) / 4);
  constexpr AgentPart kFrame = AgentPart::kBody;
  constexpr AgentPart kGlass = AgentPart::kWindow;
  builder.InsetQuad(b10, b11, t11, t10, kFrame, kGlass, 0.08, 0.08, 0.12, 0.1);  // windscreen
  builder.InsetQuad(b01, b00, t00, t01, kFrame, kGlass, 0.1, 0.1, 0.15, 0.12);   // rear window
  builder.InsetQuad(b00, b10, t10, t00, kFrame, kGlass, 0.06, 0.1, 0.15, 0.12);  // right side
  builder.InsetQuad(b11, b01, t01, t11, kFrame, kGlass, 0.1, 0.06, 0.15, 0.12);  // left side
  builder.Quad(t00, t10, t11, t01, kFrame);  // roof
  builder.Quad(b00, b10, b11, b01, kFrame);  // floor, inside the lower body

  const double lower = belt - clearance;
  const double lamp_z0 = belt - 0.4 * lower;
  const double lamp_z1 = belt - 0.12 * lower;
  const double bumper_z1 = clearance + 0.3 * lower;
  for (const double end : {-1.0, 1.0}) {  // back, front
    // A piece on this end standing out of the body by @p proud x end_depth (1: to the box's
    // end face); it reaches into the body by 1 % of the length so no gap shows behind it.
    const double x_in = end * (hl - end_depth - 0.01 * l);
    const auto box = [&](double y0, double y1, double z0, double z1, double proud, AgentPart part) {
      const double x_face = end * (hl - end_depth * (1 - proud));
      builder.Box({std::min(x_in, x_face), y0, z0}, {std::max(x_in, x_face), y1, z1}, part);
    };
    box(-(hw - 0.05 * w), hw - 0.05 * w, clearance, bumper_z1, 1.0, AgentPart::kTrim);  // bumper
    const AgentPart lamp = end > 0 ? AgentPart::kHeadLight : AgentPart::kTailLight;
    const double lamp_y0 = end > 0 ? 0.2 * w : 0.24 * w;
    const double lamp_y1 = end > 0 ? 0.4 * w : 0.42 * w;
    box(lamp_y0, lamp_y1, lamp_z0, lamp_z1, 0.6, lamp);
    box(-lamp_y1, -lamp_y0, lamp_z0, lamp_z1, 0.6, lamp);
    if (end > 0) box(-0.15 * w, 0.15 * w, bumper_z1 + 0.05 * lower, lamp_z1, 0.4, AgentPart::kTrim);  // grille
  }
}

void BuildPedestrian(MeshBuilder& builder, const Vector3d& size) {
  const double h = size.z();
  const double half_width = std::min(size.y(), 0.27 * h) / 2;  // shoulders with the arms
  const double half_depth = std::min(size.x(), 0.16 * h) / 2;

  const double arm_r = std::min(0.16 * half_width, half_depth);
  const double torso_top_hw = half_width - 2 * arm_r;
  const double torso_bottom_hw = 0.85 * torso_top_hw;
  const double torso_hd = std::min(half_depth, 0.6 * torso_top_hw);
  const double leg_r = 0.5 * torso_bottom_hw;
  const double leg_rx = std::min(leg_r, 0.8 * torso_hd);
  const double leg_y = 0.48 * torso_bottom_hw;
  const double shoe_z = 0.045 * h;
  const double hip_z = 0.49 * h;
  const double waist_z = 0.47 * h;
  const double shoulder_z = 0.82 * h;

  for (const double side : {-1.0, 1.0}) {
    const double y = side * leg_y;
    builder.Box({-0.8 * leg_rx, y - 0.75 * leg_r, 0},
                {std::min(1.9 * leg_rx, half_depth), y + 0.75 * leg_r, shoe_z}, AgentPart::kShoe);
    builder.UprightLimb(0, y, shoe_z, hip_z, 0.7 * leg_rx, 0.7 * leg_r, 1 / 0.7, AgentPart::kTrim);
  }
  builder.UprightLimb(0, 0, waist_z, shoulder_z, 0.85 * torso_hd, torso_bottom_hw, 1 / 0.85,
                      AgentPart::kBody);
  for (const double side : {-1.0, 1.0}) {
    const double y = side * (half_width - arm_r);
    const double hand_z = 0.39 * h;
    const double wrist_z = 0.455 * h;
    builder.UprightLimb(0, y, hand_z, wrist_z + 0.005 * h, 0.8 * arm_r, 0.8 * arm_r, 1.0,
                        AgentPart::kSkin);
    builder.UprightLimb(0, y, wrist_z, shoulder_z - 0.01 * h, 0.85 * arm_r, 0.85 * arm_r,
                        1 / 0.85, AgentPart::kBody);
  }
  const double head_rz = 0.065 * h;
  const Vector3d head_radii(std::min(0.78 * head_rz, half_depth), std::min(0.7 * head_rz, half_width),
                            head_rz);
  const double neck_r = 0.45 * std::min(head_radii.x(), head_radii.y());
  builder.UprightLimb(0, 0, shoulder_z - 0.01 * h, h - 1.6 * head_rz, neck_r, neck_r, 1.0,
                      AgentPart::kSkin);
  builder.Head({0, 0, h - head_rz}, head_radii);
}

}  // namespace

const char* ToString(AgentPart part) {
  switch (part) {
    case AgentPart::kBody: return "body";
    case AgentPart::kTrim: return "trim";
    case AgentPart::kWindow: return "window";
    case AgentPart::kTyre: return "tyre";
    case AgentPart::kRim: return "rim";
    case AgentPart::kHeadLight: return "head_light";
    case AgentPart::kTailLight: return "tail_light";
    case AgentPart::kSkin: return "skin";
    case AgentPart::kHair: return "hair";
    case AgentPart::kShoe: return "shoe";
  }
  return "unknown";
}

const std::vector<AgentPart>& PartsOf(world::AgentKind kind) {
  static const std::vector<AgentPart> vehicle = {
      AgentPart::kBody, AgentPart::kTrim,      AgentPart::kWindow,   AgentPart::kTyre,
      AgentPart::kRim,  AgentPart::kHeadLight, AgentPart::kTailLight};
  static const std::vector<AgentPart> pedestrian = {AgentPart::kBody, AgentPart::kTrim,
                                                    AgentPart::kSkin, AgentPart::kHair,
                                                    AgentPart::kShoe};
  return kind == world::AgentKind::kPedestrian ? pedestrian : vehicle;
}

AgentMesh BuildAgentMesh(world::AgentKind kind, const Eigen::Vector3d& size) {
  if (!size.allFinite() || (size.array() <= 0).any()) {
    std::ostringstream message;
    message << "BuildAgentMesh: size must be finite and > 0 in every axis, got ("
            << size.transpose() << ")";
    throw std::invalid_argument(message.str());
  }
  AgentMesh mesh;
  MeshBuilder builder(mesh);
  if (kind == world::AgentKind::kPedestrian) {
    BuildPedestrian(builder, size);
  } else {
    BuildVehicle(builder, size);
  }
  return mesh;
}

std::array<world::Material, kAgentPartCount> AgentPartMaterials(
    const world::AgentAppearance& appearance) {
  const std::vector<world::Livery>& liveries = world::Liveries(appearance.kind);
  if (appearance.livery < 0 || appearance.livery >= static_cast<int>(liveries.size())) {
    throw std::invalid_argument(std::string("AgentPartMaterials: livery ") +
                                std::to_string(appearance.livery) + " of a " +
                                world::ToString(appearance.kind) + " is out of range [0, " +
                                std::to_string(liveries.size() - 1) + "] (" +
                                world::LiveryNames(appearance.kind) + ")");
  }
  const world::Livery& livery = liveries[static_cast<std::size_t>(appearance.livery)];
  std::array<world::Material, kAgentPartCount> materials;
  // Colour (linear RGB), lidar reflectivity and emission of the other parts. Lamps are
  // retroreflective and show kLampEmission of their colour in the shade too, so they read as lit.
  constexpr double kLampEmission = 0.8;
  const auto set = [&](AgentPart part, const Eigen::Vector3f& color, double reflectivity,
                       double emission = 0) {
    world::Material& m = materials[static_cast<std::size_t>(part)];
    m.name = appearance.body.name + "/" + ToString(part);
    m.base_color = color;
    m.reflectivity = reflectivity;
    m.emission = emission;
  };
  set(AgentPart::kTrim, livery.trim, 0.4);
  set(AgentPart::kWindow, {0.05F, 0.07F, 0.1F}, 0.1);
  set(AgentPart::kTyre, {0.04F, 0.04F, 0.045F}, 0.05);
  set(AgentPart::kRim, {0.55F, 0.56F, 0.58F}, 0.6);
  set(AgentPart::kHeadLight, {1.0F, 0.97F, 0.85F}, 0.9, kLampEmission);
  set(AgentPart::kTailLight, {0.9F, 0.04F, 0.03F}, 0.9, kLampEmission);
  set(AgentPart::kSkin, livery.skin, 0.4);
  set(AgentPart::kHair, livery.hair, 0.2);
  set(AgentPart::kShoe, {0.1F, 0.08F, 0.07F}, 0.3);
  materials[static_cast<std::size_t>(AgentPart::kBody)] = appearance.body;
  return materials;
}

}  // namespace svr::sim
