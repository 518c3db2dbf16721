#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "geometry/stl_reader.hpp"
#include "geometry/stl_writer.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry {
namespace {

void expect_same_mesh(const TriangleMesh& a, const TriangleMesh& b) {
  ASSERT_EQ(a.triangle_count(), b.triangle_count());
  ASSERT_EQ(a.vertex_count(), b.vertex_count());
  for (std::size_t t = 0; t < a.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = a.vertices()[a.triangles()[t][k]];
      const Vec3& q = b.vertices()[b.triangles()[t][k]];
      EXPECT_EQ(static_cast<float>(p.x), q.x);
      EXPECT_EQ(static_cast<float>(p.y), q.y);
      EXPECT_EQ(static_cast<float>(p.z), q.z);
    }
  }
}

void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(StlIo, BinaryRoundTripWeldsVertices) {
  const auto dir = test::temp_dir("stl-binary");
  const auto mesh = test::tessellated_box(20, 10, 3, 4, 3, 2);
  const auto path = (dir / "box.stl").string();
  StlWriter::write_binary(mesh, path);
  EXPECT_EQ(std::filesystem::file_size(path), 84 + 50 * mesh.triangle_count());
  const auto read = StlReader::read(path);
  EXPECT_EQ(read.source(), path);
  expect_same_mesh(mesh, read);
  EXPECT_NEAR(read.signed_volume(), 600.0, 1e-3);
  std::filesystem::remove_all(dir);
}

TEST(StlIo, AsciiRoundTripIsExact) {
  const auto dir = test::temp_dir("stl-ascii");
  auto mesh = test::box(0.1, -2.7, 1.0 / 3.0, 20.3, 10.7, 3.1);
  const auto path = (dir / "box.stl").string();
  StlWriter::write_ascii(mesh, path, "my part");
  const auto read = StlReader::read(path);
  expect_same_mesh(mesh, read);
  EXPECT_EQ(read.vertex_count(), 8u);
  std::filesystem::remove_all(dir);
}

TEST(StlIo, BinaryStartingWithSolidIsReadAsBinary) {
  const auto dir = test::temp_dir("stl-solid-binary");
  const auto mesh = test::box(20, 10, 3);
  const auto path = (dir / "solid.stl").string();
  StlWriter::write_binary(mesh, path);
  {
    std::fstream file(path, std::ios::binary | std::ios::in | std::ios::out);
    file.write("solid exported by some CAD tool", 31);  // a header many exporters write
  }
  const auto read = StlReader::read(path);
  expect_same_mesh(mesh, read);
  std::filesystem::remove_all(dir);
}

TEST(StlIo, WeldsNegativeAndPositiveZero) {
  const auto dir = test::temp_dir("stl-zero");
  const auto path = (dir / "zero.stl").string();
  write_bytes(
      path,
      "solid t\n"
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n "
      "endloop\nendfacet\n"
      "facet normal 0 0 1\n outer loop\n  vertex -0 -0.0 0\n  vertex 0 1 0\n  vertex +1 0 0\n "
      "endloop\nendfacet\nendsolid t\n");
  const auto read = StlReader::read(path);
  EXPECT_EQ(read.triangle_count(), 2u);
  EXPECT_EQ(read.vertex_count(), 3u);
  std::filesystem::remove_all(dir);
}

TEST(StlIo, ErrorsNameFileAndLine) {
  const auto dir = test::temp_dir("stl-errors");
  const auto bad_ascii = (dir / "bad.stl").string();
  write_bytes(bad_ascii, "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 zero\n");
  try {
    StlReader::read(bad_ascii);
    FAIL() << "no error";
  } catch (const StlError& e) {
    EXPECT_NE(std::string(e.what()).find(bad_ascii + ":4: bad number 'zero'"), std::string::npos)
        << e.what();
  }

  const auto truncated = (dir / "truncated.stl").string();
  StlWriter::write_binary(test::box(1, 1, 1), truncated);
  std::filesystem::resize_file(truncated, 84 + 50 * 11);
  try {
    StlReader::read(truncated);
    FAIL() << "no error";
  } catch (const StlError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(truncated), std::string::npos) << message;
    EXPECT_NE(message.find("not an STL file"), std::string::npos) << message;
    EXPECT_NE(message.find("12 triangles"), std::string::npos) << message;
  }

  const auto missing = (dir / "missing.stl").string();
  try {
    StlReader::read(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing + ": cannot open"), std::string::npos) << e.what();
  }

  const auto quad = (dir / "quad.stl").string();
  write_bytes(quad,
              "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
              "vertex 0 1 0\nendloop\nendfacet\nendsolid\n");
  EXPECT_THROW(
      {
        try {
          StlReader::read(quad);
        } catch (const StlError& e) {
          EXPECT_NE(std::string(e.what()).find(quad + ":7: facet with more than 3 vertices"),
                    std::string::npos)
              << e.what();
          throw;
        }
      },
      StlError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace zipfab::geometry
