#pragma once

// A minimal Wavefront OBJ reader for the world's static meshes: vertex positions and faces
// only. Polygons are triangulated as fans from their first vertex (exact for the convex
// faces modelling tools export). Everything else (vt, vn, o, g, s, usemtl, mtllib,
// comments) is skipped.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace svr::sim {

/// A triangle soup: vertices in the mesh's own frame, triangles indexing them (0-based).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// Parses OBJ text; @p origin names the source in errors ("file.obj:12: ...").
/// Accepts "v x y z [w]" and "f a b c ..." with a, b, c as i, i/t, i//n or i/t/n, 1-based or
/// negative (relative to the end) indices. Throws std::runtime_error "<origin>:<line>: <what>"
/// for a malformed number, a face with fewer than 3 vertices or an index out of range.
TriangleMesh ParseObj(const std::string& text, const std::string& origin);

/// Reads and parses the OBJ file at @p path. Throws std::runtime_error naming the file if it
/// cannot be read, and as ParseObj for bad content.
TriangleMesh ReadObj(const std::string& path);

}  // namespace svr::sim
