// `zipfab slice` with the STL files real exporters write (issue 11): each defect the slicers
// repair is repaired and said, the part extrudes what the clean part does; what cannot be
// repaired exits 2 with one line and writes nothing; --strict refuses every defect.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/integration/cli_runner.hpp"
#include "tests/integration/defective_parts.hpp"

using namespace zipfab::test;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string profiles =
    "--printer generic-marlin --material pla --set infill_density=100 --set center_part=true";

// Beside the test's own files, never beside a file of the source tree.
fs::path output_dir(const fs::path& part) {
  return fs::temp_directory_path() / "zipfab-it" / "repair-out" /
         (part.parent_path().filename().string() + "-" + part.stem().string());
}

struct Sliced {
  CliResult result;
  json manifest;
  double filament_mm = 0;
};

Sliced slice(const fs::path& part, const std::string& extra = "") {
  const auto out = output_dir(part);
  fs::remove_all(out);
  Sliced sliced;
  sliced.result =
      run_zipfab("slice " + part.string() + " " + profiles + " " + extra + " -o " + out.string());
  const auto manifest = out / (part.stem().string() + ".manifest.json");
  if (sliced.result.exit_code == 0 && fs::exists(manifest)) {
    sliced.manifest = json::parse(read_text(manifest));
    sliced.filament_mm = sliced.manifest["filament_mm"].get<double>();
  }
  return sliced;
}

// Exit 2, one line naming the file and containing `expected`, and no output directory.
void expect_refused(const fs::path& part, const std::string& expected,
                    const std::string& extra = "") {
  const auto out = output_dir(part);
  fs::remove_all(out);
  const auto result =
      run_zipfab("slice " + part.string() + " " + profiles + " " + extra + " -o " + out.string());
  EXPECT_EQ(result.exit_code, 2) << part << ": " << result.err;
  EXPECT_NE(result.err.find(part.string()), std::string::npos) << result.err;
  EXPECT_NE(result.err.find(expected), std::string::npos) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  EXPECT_FALSE(fs::exists(out)) << part << ": output left behind";
}

double filament_volume_mm3(double filament_mm) {
  return filament_mm * M_PI * 1.75 * 1.75 / 4;
}

}  // namespace

TEST(MeshRepairCli, EveryRepairableDefectSlicesLikeTheCleanPart) {
  const auto dir = fresh_dir("repair-defects");
  const auto clean = ring_soup(true);
  write_stl(clean, dir / "clean.stl");
  const auto reference = slice(dir / "clean.stl");
  ASSERT_EQ(reference.result.exit_code, 0) << reference.result.err;
  // The clean ring needs no repair and says so by saying nothing.
  EXPECT_EQ(reference.result.out.find("repaired"), std::string::npos) << reference.result.out;
  EXPECT_FALSE(reference.manifest["mesh_repair"]["summary"].get<std::string>().size());
  EXPECT_NEAR(filament_volume_mm3(reference.filament_mm) / ring_volume_mm3(), 1.0, 0.05);

  struct Case {
    const char* name;
    zipfab::geometry::TriangleMesh soup;
    const char* said;       // in the CLI's line
    const char* count_key;  // in the manifest's mesh_repair
    std::size_t count;      // 0: at least one
  };
  const std::vector<Case> cases = {
      {"seam", ring_soup(false), "welded", "welded_vertices", 4},
      {"jitter", jittered(clean, 4e-5), "welded", "welded_vertices", 768 * 3 - 96 * 4},
      {"reversed", reversed(clean, 3, 50, 4), "re-oriented 4 facets", "reoriented_facets", 4},
      {"duplicates", duplicated(clean, 10), "removed 10 duplicate facets",
       "duplicate_facets_removed", 10},
      {"degenerate", with_degenerate(clean), "removed 2 degenerate facets",
       "degenerate_facets_removed", 2},
      {"small-hole", without(clean, 4, 1), "filled 1 hole", "holes_filled", 1},
  };
  for (const auto& c : cases) {
    const auto part = dir / (std::string(c.name) + ".stl");
    write_stl(c.soup, part);
    const auto strict = run_zipfab("slice " + part.string() + " " + profiles + " --strict -o " +
                                   (dir / "strict-out").string());
    EXPECT_EQ(strict.exit_code, 2) << c.name << " --strict: " << strict.err;
    EXPECT_FALSE(fs::exists(dir / "strict-out")) << c.name;

    const auto sliced = slice(part);
    ASSERT_EQ(sliced.result.exit_code, 0) << c.name << ": " << sliced.result.err;
    const std::string line = part.filename().string() + ": repaired: ";
    EXPECT_EQ(sliced.result.out.rfind(line, 0), 0u) << c.name << ": " << sliced.result.out;
    EXPECT_NE(sliced.result.out.find(c.said), std::string::npos) << c.name << sliced.result.out;
    const auto& report = sliced.manifest["mesh_repair"];
    if (c.count > 0)
      EXPECT_EQ(report[c.count_key].get<std::size_t>(), c.count) << c.name << report.dump();
    else
      EXPECT_GT(report[c.count_key].get<std::size_t>(), 0u) << c.name << report.dump();
    EXPECT_NEAR(sliced.filament_mm / reference.filament_mm, 1.0, 0.01) << c.name;
  }
}

TEST(MeshRepairCli, OverlappingBodiesExtrudeTheirUnion) {
  const auto dir = fresh_dir("repair-union");
  // Two 20 × 20 × 10 boxes overlapping by 10 × 20 × 10: the union is 6000 mm³, the sum 8000.
  auto soup = box_soup(0, 0, 0, 20, 20, 10);
  soup.append(box_soup(10, 0, 0, 20, 20, 10));
  write_stl(soup, dir / "two-boxes.stl");
  const auto sliced = slice(dir / "two-boxes.stl");
  ASSERT_EQ(sliced.result.exit_code, 0) << sliced.result.err;
  EXPECT_NEAR(filament_volume_mm3(sliced.filament_mm) / 6000.0, 1.0, 0.05);

  // The same with the second body inside out and one facet of the first reversed: the
  // repair turns both out and finds them intersecting; still the union.
  auto broken = reversed(box_soup(0, 0, 0, 20, 20, 10), 0, 1, 1);
  broken.append(box_soup(10, 0, 0, 20, 20, 10, true));
  write_stl(broken, dir / "two-boxes-broken.stl");
  const auto repaired = slice(dir / "two-boxes-broken.stl");
  ASSERT_EQ(repaired.result.exit_code, 0) << repaired.result.err;
  EXPECT_EQ(repaired.manifest["mesh_repair"]["reoriented_facets"].get<int>(), 13);
  EXPECT_TRUE(repaired.manifest["mesh_repair"]["self_intersecting"].get<bool>());
  EXPECT_NE(repaired.result.out.find("intersects itself"), std::string::npos);
  EXPECT_NEAR(repaired.filament_mm / sliced.filament_mm, 1.0, 0.01);
}

TEST(MeshRepairCli, AHollowPartKeepsItsCavityWhenTurnedOut) {
  const auto dir = fresh_dir("repair-cavity");
  // A 30 mm cube with a 10 mm cavity, written entirely inside out.
  auto soup = box_soup(0, 0, 0, 30, 30, 30, true);
  soup.append(box_soup(10, 10, 10, 10, 10, 10));
  write_stl(soup, dir / "hollow.stl");
  const auto sliced = slice(dir / "hollow.stl");
  ASSERT_EQ(sliced.result.exit_code, 0) << sliced.result.err;
  EXPECT_EQ(sliced.manifest["mesh_repair"]["reoriented_facets"].get<int>(), 24);
  EXPECT_NEAR(filament_volume_mm3(sliced.filament_mm) / (27000.0 - 1000.0), 1.0, 0.05);
}

TEST(MeshRepairCli, WhatCannotBeRepairedIsRefusedWithOneLine) {
  const auto dir = fresh_dir("repair-refused");
  const auto clean = ring_soup(true);
  // Three neighbouring quads of the top: a hole of about 22 mm around, over the 20 mm limit.
  write_stl(without(clean, 4, 1), dir / "small-hole.stl");
  write_stl(without(without(without(clean, 4, 2), 10, 2), 16, 2), dir / "large-hole.stl");
  expect_refused(dir / "large-hole.stl", "open mesh: a hole of");
  // The limit is a setting: the small hole is refused under 5 mm.
  expect_refused(dir / "small-hole.stl", "larger than repair_max_hole_perimeter (5 mm)",
                 "--set repair_max_hole_perimeter=5");

  // A fin on an edge of a box: three facets at one edge, and the fin's open border.
  auto fin = box_soup(0, 0, 0, 20, 10, 3);
  const auto& v = fin.vertices();
  const auto a = fin.add_vertex(v[fin.triangles()[0][0]]);
  const auto b = fin.add_vertex(v[fin.triangles()[0][2]]);
  const auto c = fin.add_vertex({10, 5, -20});
  fin.add_triangle(a, b, c);
  write_stl(fin, dir / "fin.stl");
  expect_refused(dir / "fin.stl", "non-manifold mesh");

  write_stl(zipfab::geometry::TriangleMesh{}, dir / "empty.stl");
  expect_refused(dir / "empty.stl", "empty mesh");
  std::ofstream(dir / "text.stl") << "this is not an STL file\n";
  expect_refused(dir / "text.stl", "text.stl");
  std::ofstream(dir / "text.obj") << "this is not an OBJ file\n";
  expect_refused(dir / "text.obj", "not a readable OBJ mesh");
  std::ofstream(dir / "bad-index.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n";
  expect_refused(dir / "bad-index.obj", "facet 1 names point 4, the file has 3 points");
  std::ofstream(dir / "text.3mf") << "this is not a 3MF file\n";
  expect_refused(dir / "text.3mf", "not a readable 3MF file");
  std::ofstream(dir / "part.step") << "ISO-10303-21;\n";
  expect_refused(dir / "part.step", "not a mesh file zipfab reads");
}

TEST(MeshRepairCli, ThreeMfAndObjFromPrusaSlicerSliceAsTheStlDoes) {
  const auto dir = fresh_dir("repair-formats");
  const fs::path source_dir = ZIPFAB_SOURCE_DIR;
  const auto stl = source_dir / "examples/parts/tooth-arc-12.stl";
  const auto reference = slice(stl);
  ASSERT_EQ(reference.result.exit_code, 0) << reference.result.err;
  // The files a user saves from PrusaSlicer (its 3MF places the part by a build transform).
  for (const char* format : {"3mf", "obj"}) {
    const auto file = dir / (std::string("arc.") + format);
    const auto exported = run_shell("prusa-slicer --export-" + std::string(format) + " -o " +
                                    file.string() + " " + stl.string());
    ASSERT_EQ(exported.exit_code, 0) << exported.err;
    const auto sliced = slice(file);
    ASSERT_EQ(sliced.result.exit_code, 0) << format << ": " << sliced.result.err;
    // PrusaSlicer's command line links a thumbnail it does not write; lib3mf refuses that
    // package, zipfab mends it and says so.
    if (std::string(format) == "3mf") {
      EXPECT_NE(sliced.result.out.find("dropped the package's link to a missing "
                                       "/Metadata/thumbnail.png"),
                std::string::npos)
          << sliced.result.out;
    }
    EXPECT_NEAR(sliced.filament_mm / reference.filament_mm, 1.0, 0.005) << format;
    EXPECT_EQ(sliced.manifest["layers"].size(), reference.manifest["layers"].size()) << format;
  }
}

// A 3MF written in inches (the format allows µm, mm, cm, in, ft and m): sliced in millimetres.
TEST(MeshRepairCli, AThreeMfInInchesIsSlicedInMillimetres) {
  const auto dir = fresh_dir("repair-3mf-inch");
  const auto file = dir / "inch-box.3mf";
  const auto script = dir / "make_3mf.py";
  std::ofstream(script)
      << "import sys, zipfile\n"
         "v = [(x, y, z) for z in (0, 0.2) for y in (0, 0.5) for x in (0, 1)]\n"
         "f = [(0,2,3),(0,3,1),(4,5,7),(4,7,6),(0,1,5),(0,5,4),(2,6,7),(2,7,3),(0,4,6),(0,6,2),"
         "(1,3,7),(1,7,5)]\n"
         "model = ('<?xml version=\"1.0\" encoding=\"UTF-8\"?><model unit=\"inch\" "
         "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\"><resources><object "
         "id=\"1\" type=\"model\"><mesh><vertices>' + ''.join('<vertex x=\"%g\" y=\"%g\" "
         "z=\"%g\"/>' "
         "% p for p in v) + '</vertices><triangles>' + ''.join('<triangle v1=\"%d\" v2=\"%d\" "
         "v3=\"%d\"/>' % t for t in f) + '</triangles></mesh></object></resources><build><item "
         "objectid=\"1\"/></build></model>')\n"
         "z = zipfile.ZipFile(sys.argv[1], 'w')\n"
         "z.writestr('[Content_Types].xml', '<?xml version=\"1.0\" encoding=\"UTF-8\"?><Types "
         "xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\"><Default "
         "Extension=\"rels\" "
         "ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>"
         "<Default Extension=\"model\" "
         "ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/></Types>')\n"
         "z.writestr('_rels/.rels', '<?xml version=\"1.0\" encoding=\"UTF-8\"?><Relationships "
         "xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\"><Relationship "
         "Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
         "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/></"
         "Relationships>')\n"
         "z.writestr('3D/3dmodel.model', model)\n"
         "z.close()\n";
  const auto made = run_shell("/usr/bin/python3 " + script.string() + " " + file.string());
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto sliced = slice(file);
  ASSERT_EQ(sliced.result.exit_code, 0) << sliced.result.err;
  EXPECT_NE(sliced.result.out.find("part 25.4 × 12.7 × 5.08 mm"), std::string::npos)
      << sliced.result.out;
  EXPECT_NEAR(filament_volume_mm3(sliced.filament_mm) / (25.4 * 12.7 * 5.08), 1.0, 0.05);
}
