#include "svr/sim/obj_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace svr::sim {
namespace {

using ::testing::HasSubstr;

std::string RuntimeErrorOf(const std::string& text) {
  try {
    ParseObj(text, "panel.obj");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected std::runtime_error";
  return "";
}

TEST(ParseObj, ReadsVerticesAndTriangulatesPolygonsAsFans) {
  const TriangleMesh mesh = ParseObj(
      "# a quad and a triangle\n"
      "mtllib panel.mtl\n"
      "o panel\n"
      "v 0 0 0\n"
      "v 1 0 0\n"
      "v 1 1 0 1.0\n"
      "v 0 1 0\n"
      "vt 0 0\n"
      "vn 0 0 1\n"
      "usemtl grey\n"
      "s off\n"
      "f 1/1/1 2/1/1 3/1/1 4/1/1\n"
      "f -1//1 -2//1 -3//1\n",
      "panel.obj");
  ASSERT_EQ(mesh.vertices.size(), 4U);
  EXPECT_TRUE(mesh.vertices[2].isApprox(Eigen::Vector3d(1, 1, 0)));
  ASSERT_EQ(mesh.triangles.size(), 3U);
  EXPECT_EQ(mesh.triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(mesh.triangles[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(mesh.triangles[2], Eigen::Vector3i(3, 2, 1));  // negative: counted from the end
}

TEST(ParseObj, ErrorsNameTheFileAndLine) {
  EXPECT_THAT(RuntimeErrorOf("v 0 0 0\nv 1 x 0\n"), HasSubstr("panel.obj:2: 'x' is not a number"));
  EXPECT_THAT(RuntimeErrorOf("v 0 0\n"), HasSubstr("panel.obj:1: a vertex needs 3 coordinates"));
  EXPECT_THAT(RuntimeErrorOf("v 0 0 0\nv 1 0 0\nf 1 2\n"),
              HasSubstr("panel.obj:3: a face needs at least 3 vertices, got 2"));
  EXPECT_THAT(RuntimeErrorOf("v 0 0 0\nv 1 0 0\n\nf 1 2 3\n"),
              HasSubstr("panel.obj:4: face vertex index 3 is out of range (2 vertices"));
  EXPECT_THAT(RuntimeErrorOf("v 0 0 0\nf 0 1 1\n"), HasSubstr("panel.obj:2: face vertex index 0"));
  EXPECT_THAT(RuntimeErrorOf("v 0 0 0\nf a 1 1\n"), HasSubstr("panel.obj:2: face vertex 'a'"));
}

TEST(ReadObj, MissingFileIsNamed) {
  try {
    ReadObj("/nonexistent/panel.obj");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/panel.obj: cannot open OBJ file"));
  }
}

}  // namespace
}  // namespace svr::sim
