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
    const DesignPipeline p(DesignFile::load(example(name)), loader, quick());
    ASSERT_FALSE(p.plates().empty()) << name;
    std::size_t teeth = 0;
    for (const auto& s : p.segments()) teeth += s.teeth.size();
    EXPECT_EQ(teeth, p.chain().size()) << name;
    const double margin = p.bed_margin();
    for (const auto& plate : p.plates()) {
      TriangleMesh mesh;
      for (const auto& part : p.plate_parts(plate)) mesh.append(part);
      const auto box = mesh.bounding_box();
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
  const DesignPipeline p(DesignFile::load(example("boat-arch")), loader, quick());
  EXPECT_NEAR(p.spline().length(), 1535, 10);  // a 1.5 m arch
  const auto cs = p.chain().curvature_summary();
  EXPECT_NEAR(cs.max_out_of_plane, 0, 1e-9);  // θ 0°: it bends only in its own plane
  EXPECT_GT(cs.max_in_plane, 0);
  EXPECT_LT(cs.max_in_plane, p.limits().in_plane);
}

TEST(DesignPipeline, PlateSlicesAsOnePrintWithOneMeshPause) {
  const profiles::ProfileLoader loader;
  const DesignPipeline p(DesignFile::load(example("table-leg")), loader, quick());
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
    DesignPipeline p(DesignFile::parse(text, "tight.yaml"), loader, quick());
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
