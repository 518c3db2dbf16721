// MeshReader: OBJ, OFF and PLY (ASCII and binary) read alike, the format told by the extension,
// and hostile counts refused before anything is allocated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "geometry/mesh_check.hpp"
#include "geometry/mesh_reader.hpp"
#include "geometry/mesh_repair.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry {
namespace {

TEST(MeshReader, ObjOffAndPlyReadTheSameBox) {
  const auto dir = test::temp_dir("mesh-reader");
  // A 20 × 10 × 3 box with quads, as exporters write it.
  const char* v = "0 0 0\n20 0 0\n20 10 0\n0 10 0\n0 0 3\n20 0 3\n20 10 3\n0 10 3\n";
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                           {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  {
    std::ofstream obj(dir / "box.obj");
    obj << "# exported\no box\n";
    std::istringstream lines(v);
    for (std::string line; std::getline(lines, line);) obj << "v " << line << "\n";
    obj << "vn 0 0 1\n";
    for (const auto& q : quads)
      obj << "f " << q[0] + 1 << "//1 " << q[1] + 1 << "//1 " << q[2] + 1 << "//1 " << q[3] + 1
          << "//1\n";
  }
  {
    std::ofstream off(dir / "box.off");
    off << "OFF\n8 6 0\n" << v;
    for (const auto& q : quads)
      off << "4 " << q[0] << " " << q[1] << " " << q[2] << " " << q[3] << "\n";
  }
  {
    std::ofstream ply(dir / "box.PLY");
    ply << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
           "property float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n"
        << v;
    for (const auto& q : quads)
      ply << "4 " << q[0] << " " << q[1] << " " << q[2] << " " << q[3] << "\n";
  }
  for (const char* name : {"box.obj", "box.off", "box.PLY"}) {
    const auto mesh = MeshReader::read((dir / name).string());
    EXPECT_EQ(mesh.triangle_count(), 12u) << name;
    EXPECT_TRUE(MeshRepair::sound(mesh)) << name;
    EXPECT_NEAR(mesh.signed_volume(), 600, 1e-9) << name;
    EXPECT_EQ(mesh.source(), (dir / name).string());
  }
  std::filesystem::remove_all(dir);
}

// Binary PLY of the 20 × 10 × 3 box in either byte order: double coordinates, an extra
// property, uchar lengths and int indices, an element the reader skips and one of no bytes.
void write_binary_ply(const std::filesystem::path& path, bool big_endian) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat " << (big_endian ? "binary_big_endian" : "binary_little_endian")
      << " 1.0\ncomment made by the test\nelement vertex 8\nproperty double x\n"
         "property double y\nproperty double z\nproperty uchar red\nelement face 6\n"
         "property list uchar int vertex_indices\nelement edge 1\nproperty int vertex1\n"
         "property int vertex2\nelement bare 1000000000\nend_header\n";
  auto put = [&](auto value) {
    char bytes[sizeof value];
    std::memcpy(bytes, &value, sizeof value);
    if (big_endian) std::reverse(bytes, bytes + sizeof value);
    out.write(bytes, sizeof value);
  };
  for (int i = 0; i < 8; ++i) {
    put(double(((i + 1) & 2) ? 20 : 0));  // 0 20 20 0 0 20 20 0: the OBJ's order
    put(double((i & 2) ? 10 : 0));
    put(double(i >= 4 ? 3 : 0));
    put(std::uint8_t{200});
  }
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                           {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  for (const auto& q : quads) {
    put(std::uint8_t{4});
    for (int k : q) put(std::int32_t{k});
  }
  put(std::int32_t{0});
  put(std::int32_t{1});
}

TEST(MeshReader, BinaryPlyInBothByteOrders) {
  const auto dir = test::temp_dir("mesh-reader-ply");
  for (bool big : {false, true}) {
    const auto path = dir / (big ? "big.ply" : "little.ply");
    write_binary_ply(path, big);
    const auto mesh = MeshReader::read(path.string());
    EXPECT_EQ(mesh.triangle_count(), 12u) << path;
    EXPECT_TRUE(MeshRepair::sound(mesh)) << path;
    EXPECT_NEAR(mesh.signed_volume(), 600, 1e-9) << path;
  }
  std::filesystem::remove_all(dir);
}

// Files whose headers promise what they do not hold: CGAL's readers allocated gigabytes or
// looped for minutes on these; each is refused at once, naming the line or byte.
TEST(MeshReader, HostileCountsAreRefusedBeforeAnythingIsAllocated) {
  const auto dir = test::temp_dir("mesh-reader-hostile");
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const std::vector<std::pair<std::string, std::string>> files = {
      {"many-faces.off", "OFF\n3 1000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"long-face.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n200000000 0 1 2\n"},
      {"binary.off", "OFF BINARY\n"},
      {"nan.off", "OFF\n3 1 0\nnan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"many-vertices.ply",
       "ply\nformat ascii 1.0\nelement vertex 4000000000\n" + xyz + "end_header\n0 0 0\n"},
      {"long-list.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + xyz +
                            "element face 1\nproperty list int int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n"},
      {"no-end.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"},
      {"zero-index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n"},
      // Found by fuzz_mesh_reader in CI: vertices of no bytes, 4e8 of them, took 9.6 GB.
      {"bare-vertices.ply", "ply\nformat ascii 1.0\nelement vertex 400000000\nend_header\n0 0 0\n"},
      {"no-z.ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
       "property float y\nend_header\n0 0\n1 0\n0 1\n"},
  };
  const std::vector<std::string> said = {
      "many-faces.off:2: the header says 3 points and 1000000000 facets, the file has 5 lines left",
      "long-face.off:6: facet 1 says 200000000 corners and gives 3",
      "binary.off:1: binary OFF is not read",
      "nan.off: point 1 is not a finite number",
      "the header says 4000000000 vertex elements; 6 bytes cannot hold them",
      "2000000000 is not a count or index the file can hold",
      "no-end.ply:4: the header has no end_header",
      "zero-index.obj: facet 1 names point 4, the file has 3 points",
      "bare-vertices.ply: the vertex element has no scalar property 'x'",
      "no-z.ply: the vertex element has no scalar property 'z'",
  };
  for (std::size_t i = 0; i < files.size(); ++i) {
    const auto path = dir / files[i].first;
    std::ofstream(path, std::ios::binary) << files[i].second;
    try {
      MeshReader::read(path.string());
      ADD_FAILURE() << files[i].first << " was read";
    } catch (const MeshError& error) {
      EXPECT_NE(std::string(error.what()).find(said[i]), std::string::npos) << error.what();
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(MeshReader, TellsTheFormatByTheExtension) {
  EXPECT_EQ(MeshReader::format_of("a/b/Part.STL"), "stl");
  EXPECT_EQ(MeshReader::format_of("part.3mf"), "3mf");
  EXPECT_EQ(MeshReader::format_of("part.step"), "");
  EXPECT_EQ(MeshReader::format_of("part"), "");
  try {
    MeshReader::read("part.step");
    FAIL() << "read a STEP file";
  } catch (const MeshError& error) {
    EXPECT_STREQ(error.what(),
                 "part.step: not a mesh file zipfab reads (the name must end in .stl, .obj, "
                 ".off, .ply, .3mf)");
  }
}

}  // namespace
}  // namespace zipfab::geometry
