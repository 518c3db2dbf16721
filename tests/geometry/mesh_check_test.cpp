#include <gtest/gtest.h>

#include "geometry/mesh_check.hpp"
#include "geometry/stl_reader.hpp"
#include "geometry/stl_writer.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry {
namespace {

// Writes the mesh to an STL file, reads it back and returns the check's message ("" if none).
std::string problem_of(const TriangleMesh& mesh, const std::string& name, BuildVolume volume = {}) {
  const auto dir = test::temp_dir("check-" + name);
  const auto path = (dir / (name + ".stl")).string();
  StlWriter::write_binary(mesh, path);
  std::string message;
  try {
    MeshCheck::check(StlReader::read(path), volume);
  } catch (const MeshError& e) {
    message = e.what();
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u)
        << "message does not start with the file: " << message;
  }
  std::filesystem::remove_all(dir);
  return message;
}

TEST(MeshCheck, GoodBoxPasses) {
  EXPECT_EQ(problem_of(test::box(20, 10, 3), "good"), "");
}

TEST(MeshCheck, TessellatedBoxPasses) {
  const auto mesh = test::tessellated_box(20, 10, 3, 7, 5, 3);
  const MeshTopology topology(mesh);
  EXPECT_EQ(topology.boundary_edges(), 0u);
  EXPECT_EQ(topology.non_manifold_edges(), 0u);
  EXPECT_EQ(topology.inconsistent_edges(), 0u);
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) EXPECT_NE(topology.neighbour(t, k), MeshTopology::none);
  EXPECT_EQ(problem_of(mesh, "tessellated"), "");
}

TEST(MeshCheck, Empty) {
  EXPECT_NE(problem_of(TriangleMesh{}, "empty").find("empty mesh: it has no triangles"),
            std::string::npos);
}

TEST(MeshCheck, Degenerate) {
  auto mesh = test::box(20, 10, 3);
  const auto a = mesh.add_vertex({0, 0, 0.5});
  const auto b = mesh.add_vertex({1, 0, 0.5});
  const auto c = mesh.add_vertex({2, 0, 0.5});  // collinear with a and b
  mesh.add_triangle(a, b, c);
  const auto message = problem_of(mesh, "degenerate");
  EXPECT_NE(message.find("degenerate mesh: 1 zero-area triangle (first: triangle 12)"),
            std::string::npos)
      << message;
}

TEST(MeshCheck, OpenBoxMissingAFace) {
  const auto full = test::box(20, 10, 3);
  TriangleMesh mesh;
  for (const auto& v : full.vertices()) mesh.add_vertex(v);
  for (std::size_t t = 0; t < full.triangle_count(); ++t)
    if (t != 2 && t != 3)
      mesh.add_triangle(full.triangles()[t][0], full.triangles()[t][1], full.triangles()[t][2]);
  const auto message = problem_of(mesh, "open");
  EXPECT_NE(message.find("open mesh: 4 boundary edges"), std::string::npos) << message;
}

TEST(MeshCheck, NonManifoldEdgeSharedByFourTriangles) {
  auto mesh = test::box(0, 0, 0, 10, 10, 3);
  mesh.append(test::box(10, 10, 0, 10, 10, 3));  // touches the first box along one vertical edge
  const auto message = problem_of(mesh, "non-manifold");
  EXPECT_NE(message.find("non-manifold mesh: 1 edge shared by more than two triangles"),
            std::string::npos)
      << message;
}

TEST(MeshCheck, InconsistentOrientation) {
  auto mesh = test::box(20, 10, 3);
  TriangleMesh one_flipped;
  for (const auto& v : mesh.vertices()) one_flipped.add_vertex(v);
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const auto& tri = mesh.triangles()[t];
    if (t == 5)
      one_flipped.add_triangle(tri[0], tri[2], tri[1]);
    else
      one_flipped.add_triangle(tri[0], tri[1], tri[2]);
  }
  const auto message = problem_of(one_flipped, "inconsistent");
  EXPECT_NE(
      message.find(
          "non-manifold mesh: inconsistent orientation between neighbouring triangles at 3 edges"),
      std::string::npos)
      << message;
}

TEST(MeshCheck, InsideOut) {
  auto mesh = test::box(20, 10, 3);
  mesh.flip();
  const auto message = problem_of(mesh, "inside-out");
  EXPECT_NE(message.find("inside-out mesh: signed volume -600.000 mm³ is negative"),
            std::string::npos)
      << message;
}

TEST(MeshCheck, LargerThanTheBed) {
  const auto message = problem_of(test::box(195, 10, 3), "large");  // 200 - 2 × 5 = 190 usable
  EXPECT_NE(
      message.find("part larger than the bed: 195.00 × 10.00 × 3.00 mm does not fit the usable "
                   "190.00 × 190.00 × 200.00 mm"),
      std::string::npos)
      << message;
  EXPECT_EQ(problem_of(test::box(190, 190, 3), "fits"), "");
  BuildVolume low;
  low.max_height = 2.5;
  EXPECT_NE(problem_of(test::box(20, 10, 3), "tall", low).find("part larger than the bed"),
            std::string::npos);
}

TEST(MeshCheck, ReportCountsEverything) {
  auto mesh = test::box(20, 10, 3);
  const MeshTopology topology(mesh);
  const auto report = MeshCheck::inspect(mesh, topology);
  EXPECT_EQ(report.triangles, 12u);
  EXPECT_EQ(report.degenerate_triangles, 0u);
  EXPECT_NEAR(report.volume, 600, 1e-9);
  EXPECT_DOUBLE_EQ(report.size_x, 20);
  EXPECT_DOUBLE_EQ(report.size_y, 10);
  EXPECT_DOUBLE_EQ(report.size_z, 3);
}

}  // namespace
}  // namespace zipfab::geometry
