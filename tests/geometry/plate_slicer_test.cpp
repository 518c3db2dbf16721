// PlateSlicer: a plate's parts sliced one by one and merged per layer; parts of different heights
// (a scaffold's connectors) share a plate when it has no mesh pause.
#include "geometry/plate_slicer.hpp"

#include <gtest/gtest.h>

#include "geometry/mesh_check.hpp"
#include "profiles/profile_loader.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry {
namespace {

profiles::Settings plain_settings(bool embed) {
  profiles::Settings settings = profiles::ProfileLoader().load({"prusa-mk4", "pla", "", {}});
  settings.set("center_part", false, "test");
  settings.set("mesh_embed", embed, "test");
  return settings;
}

TEST(PlateSlicer, PartsOfDifferentHeightsShareTheirCommonLayers) {
  const std::vector<TriangleMesh> parts = {test::box(10, 10, 0, 20, 20, 3),
                                           test::box(50, 10, 0, 20, 20, 6)};
  const auto settings = plain_settings(false);
  const LayerStack alone = PlateSlicer::slice({parts[1]}, settings);
  const LayerStack low = PlateSlicer::slice({parts[0]}, settings);
  const LayerStack both = PlateSlicer::slice(parts, settings);
  ASSERT_EQ(both.layers.size(), alone.layers.size());
  ASSERT_LT(low.layers.size(), alone.layers.size());
  for (std::size_t k = 0; k < both.layers.size(); ++k) {
    EXPECT_DOUBLE_EQ(both.layers[k].z, alone.layers[k].z) << k;
    const std::size_t expected =
        alone.layers[k].paths.size() + (k < low.layers.size() ? low.layers[k].paths.size() : 0);
    EXPECT_EQ(both.layers[k].paths.size(), expected) << k;
  }
  EXPECT_NEAR(both.part_box.max_z, 6, 1e-9);
  EXPECT_FALSE(both.mesh_pause.has_value());
  // With a mesh pause the parts must pause together: their heights must match.
  EXPECT_THROW(PlateSlicer::slice(parts, plain_settings(true)), MeshError);
}

}  // namespace
}  // namespace zipfab::geometry
