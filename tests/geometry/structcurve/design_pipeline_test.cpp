#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "geometry/mesh_check.hpp"
#include "geometry/plate_slicer.hpp"
#include "geometry/stl_reader.hpp"
#include "geometry/structcurve/design_pipeline.hpp"
#include "profiles/profile_loader.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry::structcurve {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string example(const std::string& name) {
  return std::string(ZIPFAB_SOURCE_DIR) + "/examples/" + name + ".yaml";
}

DesignPipeline::Options quick() {
  DesignPipeline::Options o;
  o.check_template = false;  // proven in template_test; here the stages after it
  return o;
}

TEST(DesignPipeline, EveryExampleMakesPlatesInsideTheBed) {
  const profiles::ProfileLoader loader;
  for (const char* name : {"table-leg", "boat-arch", "spine", "twist"}) {
    const DesignPipeline p(Design::load(example(name)), loader, quick());
    ASSERT_FALSE(p.plates().empty()) << name;
    std::size_t teeth = 0;
    for (const auto& s : p.segments()) teeth += s.teeth.size();
    EXPECT_EQ(teeth, p.chain().size()) << name;
    const double margin = p.bed_margin();
    for (const auto& plate : p.plates()) {
      const auto box = p.plate_mesh(plate).bounding_box();
      EXPECT_GE(box.min_x, margin - 1e-6) << name;
      EXPECT_GE(box.min_y, margin - 1e-6) << name;
      EXPECT_LE(box.max_x, margin + p.bed().width + 1e-6) << name;
      EXPECT_LE(box.max_y, margin + p.bed().depth + 1e-6) << name;
      EXPECT_DOUBLE_EQ(box.min_z, 0);
      EXPECT_DOUBLE_EQ(box.max_z, p.tooth_template().params().height);
    }
  }
}

TEST(DesignPipeline, BoatArchIsAStiffInPlaneArch) {
  const profiles::ProfileLoader loader;
  const DesignPipeline p(Design::load(example("boat-arch")), loader, quick());
  EXPECT_NEAR(p.spline().length(), 1535, 10);  // a 1.5 m arch
  const auto cs = p.chain().curvature_summary();
  EXPECT_NEAR(cs.max_out_of_plane, 0, 1e-9);  // θ 0°: it bends only in its own plane
  EXPECT_GT(cs.max_in_plane, 0);
  EXPECT_LT(cs.max_in_plane, p.limits().in_plane);
}

TEST(DesignPipeline, WritesEveryOutputAndAValidPlateMesh) {
  const profiles::ProfileLoader loader;
  const DesignPipeline p(Design::load(example("table-leg")), loader);
  ASSERT_TRUE(p.template_check().has_value());
  EXPECT_TRUE(p.template_check()->ok());
  const fs::path dir = test::temp_dir("design_pipeline") / "out";
  {
    DesignOutput out(dir);
    p.write_geometry(out);
    out.write_text("design.manifest.json", p.manifest().dump(2));
    EXPECT_FALSE(fs::exists(dir));  // nothing visible before commit
    out.commit();
  }
  for (const char* name : {"plate-1.stl", "assembled.stl", "layout.svg", "design.manifest.json"})
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  const TriangleMesh plate = StlReader::read((dir / "plate-1.stl").string());
  EXPECT_NO_THROW(MeshCheck::check(plate, BuildVolume::from(p.settings())));
  const TriangleMesh assembled = StlReader::read((dir / "assembled.stl").string());
  const MeshTopology topology(assembled);
  EXPECT_EQ(topology.boundary_edges(), 0u);

  std::ifstream in(dir / "design.manifest.json");
  const auto m = nlohmann::json::parse(in);
  EXPECT_EQ(m["design"], "table-leg");
  EXPECT_EQ(m["teeth"].get<std::size_t>(), p.chain().size());
  EXPECT_EQ(m["frames"].size(), p.chain().size());
  EXPECT_EQ(m["segments"].size(), p.segments().size());
  EXPECT_TRUE(m["template"]["check"]["ok"].get<bool>());
  EXPECT_GT(m["curvature"]["limit_in_plane"].get<double>(),
            m["curvature"]["in_plane_max"].get<double>());
  const std::string svg = p.layout_svg();
  EXPECT_THAT(svg, HasSubstr("plate 1"));
  EXPECT_THAT(svg, HasSubstr("S1 · chain A"));

  // A second run into the same directory replaces the files and drops stale plates.
  std::ofstream(dir / "plate-9.stl") << "stale";
  std::ofstream(dir / "notes.txt") << "mine";
  {
    DesignOutput out(dir);
    p.write_geometry(out);
    out.commit();
  }
  EXPECT_FALSE(fs::exists(dir / "plate-9.stl"));
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  // Without commit nothing is left behind.
  const fs::path other = dir.parent_path() / "never";
  {
    DesignOutput out(other);
    out.write_text("layout.svg", "x");
  }
  EXPECT_FALSE(fs::exists(other));
  for (const auto& item : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(item.path().filename().string().find(".never.tmp"), std::string::npos);
}

TEST(DesignPipeline, PlateSlicesAsOnePrintWithOneMeshPause) {
  const profiles::ProfileLoader loader;
  const DesignPipeline p(Design::load(example("table-leg")), loader, quick());
  profiles::Settings settings = p.settings();
  settings.set("center_part", false, "test");
  const LayerStack stack = PlateSlicer::slice(p.plate_parts(p.plates().front()), settings);
  ASSERT_TRUE(stack.mesh_pause.has_value());
  EXPECT_EQ(stack.mesh_pause->after_layer, 2);  // three lower layers
  std::size_t paths = 0;
  for (const auto& layer : stack.layers) paths += layer.paths.size();
  EXPECT_GT(paths, p.chain().size() * 10);
  EXPECT_GE(stack.part_box.min_x, p.bed_margin() - 1e-6);
}

TEST(DesignPipeline, OverTheCurvatureLimitFailsNamingTheArcLength) {
  std::ifstream in(example("table-leg"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Pull the bend tight: radius about 15 mm.
  text.replace(text.find("[60, 0, 0]"), 10, "[20, 0, 0]");
  text.replace(text.find("[120, 0, 60]"), 12, "[40, 0, 20]");
  text.replace(text.find("[120, 0, 120]"), 13, "[40, 0, 160]");
  const profiles::ProfileLoader loader;
  try {
    DesignPipeline p(Design::parse(text, "tight.yaml"), loader, quick());
    FAIL() << "accepted a tight bend";
  } catch (const DesignError& error) {
    EXPECT_THAT(error.what(), HasSubstr("tight.yaml:"));
    EXPECT_THAT(error.what(), HasSubstr("spline.control_points["));
    EXPECT_THAT(error.what(), HasSubstr("at arc length"));
    EXPECT_THAT(error.what(), HasSubstr("exceeds the limit"));
    // The template and its sizes, each value after its own name.
    EXPECT_THAT(error.what(),
                ::testing::ContainsRegex(
                    "^tight\\.yaml:[0-9]+: spline\\.control_points\\[[0-9]\\]: bending in the "
                    "zipper plane [0-9.]+ /mm \\(radius [0-9.]+ mm\\) at arc length [0-9.]+ mm of "
                    "[0-9.]+ mm exceeds the limit of [0-9.]+ /mm \\(radius [0-9.]+ mm\\) "
                    "\\(revolute-a: pitch 10 mm, width 24 mm, height 6 mm, tolerance 0\\.8 mm\\); "
                    "teeth would penetrate"));
  }
}

}  // namespace
}  // namespace zipfab::geometry::structcurve
