// The plate loop on a real design: every file, what design.manifest.json says of them, and that
// the plate STL, the G-code and the manifests agree.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "geometry/cgal/mesh_solid.hpp"
#include "geometry/mesh_check.hpp"
#include "geometry/mesh_topology.hpp"
#include "geometry/prism_builder.hpp"
#include "geometry/stl_reader.hpp"
#include "output/plate_loop.hpp"
#include "printer/print_hash.hpp"
#include "profiles/profile_loader.hpp"

namespace zipfab::output {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "zipfab-output-tests" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in);
}

TEST(PlateLoop, WritesEveryPrintArtifactAndTheDesignManifest) {
  const auto design =
      geometry::DesignFile::load(std::string(ZIPFAB_SOURCE_DIR) + "/examples/table-leg.yaml");
  const profiles::ProfileLoader loader;
  const auto build = design.build(loader);
  ASSERT_EQ(build.prints.size(), 1u);
  const fs::path dir = fresh_dir("table-leg") / "out";
  AtomicOutput out(dir);
  const WrittenDesign written = PlateLoop::write(design, build, out);
  // Nothing under its own name before the commit.
  for (const char* name : {"plate-1.gcode", "plate-1.manifest.json", "design.manifest.json"})
    EXPECT_FALSE(fs::exists(dir / name)) << name;
  out.commit();

  for (const char* name : {"plate-1.stl", "plate-1.gcode", "plate-1.manifest.json", "assembled.stl",
                           "layout.svg", "design.manifest.json"})
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  const json m = read_json(dir / "design.manifest.json");
  EXPECT_EQ(m, written.manifest);
  // The common part.
  EXPECT_EQ(m["generator"], "zipfab design");
  EXPECT_EQ(m["design"], "table-leg");
  EXPECT_EQ(m["kind"], "structcurve");
  EXPECT_EQ(m["profiles"]["mesh"], "fiberglass-screen-0.3");
  ASSERT_EQ(m["artifacts"].size(), 2u);
  EXPECT_EQ(m["artifacts"][0]["file"], "assembled.stl");
  EXPECT_EQ(m["artifacts"][0]["role"], "model");
  EXPECT_EQ(m["artifacts"][1]["file"], "layout.svg");
  EXPECT_EQ(m["artifacts"][1]["role"], "layout");
  std::vector<std::string> stages;
  for (const auto& t : m["timings"]) stages.push_back(t["stage"]);
  EXPECT_THAT(stages,
              ::testing::ElementsAre("spline and frames", "template", "template check",
                                     "curvature limit", "chain", "flattening", "clearance",
                                     "segments", "plates", "manifest", "plate-1", "artifacts"));
  // The plate: the kind's fields and the loop's, which agree with the plate's own manifest.
  const json& plate = m["plates"][0];
  EXPECT_EQ(plate["number"], 1);
  EXPECT_EQ(plate["segments"].size(), m["segments"].size());
  EXPECT_EQ(plate["stl"], "plate-1.stl");
  EXPECT_EQ(plate["gcode"], "plate-1.gcode");
  const json plate_manifest = read_json(dir / plate["manifest"].get<std::string>());
  EXPECT_EQ(plate["layers"], plate_manifest["layer_count"]);
  EXPECT_EQ(plate["mesh_pause_after_layer"], plate_manifest["pauses"][0]["after_layer"]);
  EXPECT_EQ(plate_manifest["input_sha256"], printer::Sha256::file_hex(dir / "plate-1.stl"));
  EXPECT_NEAR(plate["filament_g"].get<double>(), plate_manifest["filament_g"].get<double>(), 0.005);
  EXPECT_EQ(plate_manifest["settings"]["center_part"], "false");
  // The kind's part.
  EXPECT_EQ(m["teeth"].get<std::size_t>(), m["frames"].size());
  EXPECT_TRUE(m["template"]["check"]["ok"].get<bool>());
  EXPECT_GT(m["curvature"]["limit_in_plane"].get<double>(),
            m["curvature"]["in_plane_max"].get<double>());

  // The plate STL: a valid print, one closed solid per tooth (CGAL's reading of it).
  const auto stl = geometry::StlReader::read((dir / "plate-1.stl").string());
  EXPECT_NO_THROW(
      geometry::MeshCheck::check(stl, geometry::BuildVolume::from(design.settings(loader))));
  const auto solid = geometry::MeshSolid::inspect(stl);
  EXPECT_TRUE(solid.closed);
  EXPECT_GE(solid.components, m["teeth"].get<std::size_t>());
  EXPECT_NEAR(solid.volume_mm3, stl.signed_volume(), 1e-6 * stl.signed_volume());
  const auto assembled = geometry::StlReader::read((dir / "assembled.stl").string());
  EXPECT_EQ(geometry::MeshTopology(assembled).boundary_edges(), 0u);
  std::ifstream svg(dir / "layout.svg");
  const std::string layout((std::istreambuf_iterator<char>(svg)), {});
  EXPECT_THAT(layout, HasSubstr("plate 1"));
  EXPECT_THAT(layout, HasSubstr("S1 · chain A"));
}

TEST(PlateLoop, WithoutGcodeOnlyThePlateStlsAndArtifacts) {
  const auto design =
      geometry::DesignFile::load(std::string(ZIPFAB_SOURCE_DIR) + "/examples/table-leg.yaml");
  const auto build = design.build(profiles::ProfileLoader());
  const fs::path dir = fresh_dir("table-leg-stl") / "out";
  AtomicOutput out(dir);
  const auto written = PlateLoop::write(design, build, out, {false});
  out.commit();
  EXPECT_TRUE(fs::exists(dir / "plate-1.stl"));
  EXPECT_FALSE(fs::exists(dir / "plate-1.gcode"));
  EXPECT_TRUE(written.plates[0].gcode.empty());
  EXPECT_FALSE(written.manifest["plates"][0].contains("gcode"));
  EXPECT_EQ(written.manifest["artifacts"].size(), 2u);
}

TEST(PlateLoop, ARunIntoTheSameDirectoryRemovesWhatTheLastOneWroteAndThisOneDoesNot) {
  const auto design =
      geometry::DesignFile::load(std::string(ZIPFAB_SOURCE_DIR) + "/examples/table-leg.yaml");
  const fs::path dir = fresh_dir("superseded") / "out";
  // A build of the same design with one artifact more, as if an earlier version cut two sheets.
  geometry::DesignBuild first;
  first.artifacts.push_back(
      geometry::DesignArtifact::text("sheet-2.dxf", geometry::ArtifactRole::cut_sheet,
                                     "the second sheet", [] { return "0\nEOF\n"; }));
  first.artifacts.push_back(
      geometry::DesignArtifact::text("sheet-1.dxf", geometry::ArtifactRole::cut_sheet,
                                     "the first sheet", [] { return "0\nEOF\n"; }));
  {
    AtomicOutput out(dir);
    PlateLoop::write(design, first, out);
    out.commit();
  }
  std::ofstream(dir / "notes.txt") << "mine";
  geometry::DesignBuild second;
  second.artifacts.push_back(first.artifacts[1]);
  {
    AtomicOutput out(dir);
    PlateLoop::write(design, second, out);
    out.commit();
  }
  EXPECT_TRUE(fs::exists(dir / "sheet-1.dxf"));
  EXPECT_FALSE(fs::exists(dir / "sheet-2.dxf"));  // no longer made: it must not be cut
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));     // not ours
  EXPECT_EQ(read_json(dir / "design.manifest.json")["artifacts"].size(), 1u);
}

TEST(PlateLoop, AFailingPlateFailsTheWriteWithItsErrorAndNothingIsCommitted) {
  const auto design =
      geometry::DesignFile::load(std::string(ZIPFAB_SOURCE_DIR) + "/examples/table-leg.yaml");
  const profiles::ProfileLoader loader;
  profiles::Settings settings = design.settings(loader);
  settings.set("center_part", false, "test");
  geometry::DesignBuild build;
  for (int number = 1; number <= 3; ++number) {
    geometry::DesignPrint print;
    print.number = number;
    print.settings = settings;
    print.parts = [number] {
      if (number == 2) throw geometry::DesignError("plate 2: its parts cannot be made");
      geometry::TriangleMesh box("box");
      geometry::PrismBuilder::add_flat(box, {geometry::poly::rectangle(20, 20, 40, 30)}, 0, 2);
      return std::vector<geometry::TriangleMesh>{box};
    };
    build.prints.push_back(std::move(print));
  }
  const fs::path dir = fresh_dir("failing") / "out";
  for (unsigned threads : {1u, 3u}) {
    AtomicOutput out(dir);
    try {
      PlateLoop::write(design, build, out, {true, threads});
      FAIL() << "a plate that cannot be made was written";
    } catch (const geometry::DesignError& error) {
      EXPECT_STREQ(error.what(), "plate 2: its parts cannot be made");
    }
  }
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace zipfab::output
