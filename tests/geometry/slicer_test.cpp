#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/mesh_check.hpp"
#include "geometry/slicer.hpp"
#include "profiles/settings.hpp"
#include "tests/geometry/test_meshes.hpp"

namespace zipfab::geometry {
namespace {

using profiles::Feature;
using profiles::Region;

double path_length(const ExtrusionPath& path) {
  double length = 0;
  for (std::size_t i = 1; i < path.points.size(); ++i)
    length += std::hypot(path.points[i].x - path.points[i - 1].x,
                         path.points[i].y - path.points[i - 1].y);
  if (path.closed && path.points.size() > 1)
    length += std::hypot(path.points.front().x - path.points.back().x,
                         path.points.front().y - path.points.back().y);
  return length;
}

double extruded_volume(const LayerStack& stack) {
  double volume = 0;
  for (const auto& layer : stack.layers)
    for (const auto& path : layer.paths)
      volume += path.width * layer.height * path_length(path) * path.flow;
  return volume;
}

double distance_to_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * dx), p.y - (a.y + t * dy));
}

// True when p lies inside the extruded band of some path (rectangular cross-section model),
// widened by slack_mm.
bool covered(const LayerToolpaths& layer, const Point2& p, double slack_mm = 1e-3) {
  for (const auto& path : layer.paths) {
    const std::size_t n = path.points.size();
    for (std::size_t i = 0; i + 1 < n + (path.closed ? 1 : 0); ++i)
      if (distance_to_segment(p, path.points[i], path.points[(i + 1) % n]) <=
          path.width / 2 + slack_mm)
        return true;
  }
  return false;
}

void expect_inside_bed(const LayerStack& stack, const profiles::Settings& settings) {
  const double w = settings.get(profiles::key::bed_width),
               d = settings.get(profiles::key::bed_depth);
  for (const auto& layer : stack.layers)
    for (const auto& path : layer.paths)
      for (const auto& p : path.points) {
        ASSERT_GE(p.x, 0);
        ASSERT_LE(p.x, w);
        ASSERT_GE(p.y, 0);
        ASSERT_LE(p.y, d);
      }
}

bool has(const LayerToolpaths& layer, Feature feature) {
  for (const auto& path : layer.paths)
    if (path.feature == feature) return true;
  return false;
}

const double tenths[] = {0.3, 0.6, 0.9, 1.2, 1.5, 1.8, 2.1, 2.4, 2.7, 3.0};

TEST(Slicer, PlainBoxLayersAndFeatures) {
  const auto settings = profiles::Settings::defaults();
  const auto stack = Slicer::slice(test::box(20, 10, 3), settings, false);
  ASSERT_EQ(stack.layers.size(), 10u);
  EXPECT_FALSE(stack.mesh_pause);
  EXPECT_EQ(stack.bonding_flow, 0);
  for (int i = 0; i < 10; ++i) {
    const auto& layer = stack.layers[i];
    EXPECT_EQ(layer.index, i);
    EXPECT_EQ(layer.z, tenths[i]);
    EXPECT_EQ(layer.region, Region::plain);
    EXPECT_TRUE(has(layer, Feature::outer_wall)) << i;
    EXPECT_TRUE(has(layer, Feature::inner_wall)) << i;
    // 3 bottom and 3 top layers are solid, the middle ones sparse.
    const bool solid = i < 3 || i > 6;
    EXPECT_EQ(has(layer, Feature::skin), solid) << i;
    EXPECT_EQ(has(layer, Feature::infill), !solid) << i;
    for (const auto& path : layer.paths) {
      EXPECT_DOUBLE_EQ(path.flow, 1.0);
      EXPECT_DOUBLE_EQ(path.width, 0.4);
    }
  }
  // Centred on the 200 × 200 bed.
  EXPECT_DOUBLE_EQ(stack.part_box.min_x, 90);
  EXPECT_DOUBLE_EQ(stack.part_box.max_x, 110);
  EXPECT_DOUBLE_EQ(stack.part_box.min_y, 95);
  EXPECT_DOUBLE_EQ(stack.part_box.max_y, 105);
  EXPECT_DOUBLE_EQ(stack.part_box.max_z, 3);
  expect_inside_bed(stack, settings);
}

TEST(Slicer, WallsAreOffsetsOfTheOutline) {
  const auto stack = Slicer::slice(test::box(20, 10, 3), profiles::Settings::defaults(), false);
  const auto& layer = stack.layers[5];
  int outer = 0, inner = 0;
  for (const auto& path : layer.paths) {
    if (path.feature == Feature::outer_wall) {
      ++outer;
      EXPECT_TRUE(path.closed);
      EXPECT_NEAR(path_length(path), 2 * (19.6 + 9.6), 1e-6);
    } else if (path.feature == Feature::inner_wall) {
      ++inner;
      EXPECT_TRUE(path.closed);
      EXPECT_NEAR(path_length(path), 2 * (18.8 + 8.8), 1e-6);
    }
  }
  EXPECT_EQ(outer, 1);
  EXPECT_EQ(inner, 1);
  // Inner wall first, then the outer wall, then the fill.
  EXPECT_EQ(layer.paths[0].feature, Feature::inner_wall);
  EXPECT_EQ(layer.paths[1].feature, Feature::outer_wall);
}

TEST(Slicer, MeshBoxPlaceholderAndBondingFlow) {
  const auto settings = profiles::Settings::defaults();
  const auto stack = Slicer::slice(test::box(20, 10, 3), settings, true);
  ASSERT_EQ(stack.layers.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(stack.layers[i].z, tenths[i]);
  ASSERT_TRUE(stack.mesh_pause);
  EXPECT_EQ(stack.mesh_pause->after_layer, 2);
  EXPECT_EQ(stack.mesh_pause->z, 0.9);
  EXPECT_NEAR(stack.bonding_flow, 2.2, 1e-12);
  EXPECT_EQ(stack.layers[3].region, Region::placeholder);
  EXPECT_EQ(stack.layers[3].height, 0.3);
  EXPECT_TRUE(stack.layers[3].paths.empty());
  EXPECT_EQ(stack.layers[4].region, Region::upper);
  EXPECT_EQ(stack.layers[4].region_layer, 0);
  EXPECT_EQ(stack.layers[4].z, 1.5);
  for (const auto& layer : stack.layers) {
    if (layer.region == Region::placeholder) continue;
    EXPECT_FALSE(layer.paths.empty()) << layer.index;
    // Around the placeholder everything is skin: the lower part's top and the upper part's bottom.
    EXPECT_TRUE(has(layer, Feature::skin)) << layer.index;
    for (const auto& path : layer.paths) {
      const bool bonding = layer.index == 4 && path.feature != Feature::outer_wall;
      EXPECT_NEAR(path.flow, bonding ? 2.2 : 1.0, 0.01 * (bonding ? 2.2 : 1.0))
          << "layer " << layer.index << " feature " << profiles::to_string(path.feature);
    }
  }
  expect_inside_bed(stack, settings);
}

TEST(Slicer, FullInfillVolumeMatchesTheMesh) {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text("infill_density", "100", "test");
  for (const auto& mesh : {test::box(20, 10, 3), test::tessellated_box(31.7, 12.3, 4.5, 9, 4, 5)}) {
    const auto stack = Slicer::slice(mesh, settings, false);
    const double volume = mesh.signed_volume();
    EXPECT_NEAR(extruded_volume(stack), volume, 0.05 * volume);
  }
}

TEST(Slicer, ThinToothIsFilledNotHollow) {
  const auto settings = profiles::Settings::defaults();
  for (const double width : {1.0, 0.6, 0.3}) {
    const auto stack = Slicer::slice(test::box(width, 10, 3), settings, false);
    ASSERT_EQ(stack.layers.size(), 10u);
    const auto& box = stack.part_box;
    for (const auto& layer : stack.layers) {
      // Every point of the tooth, 0.1 mm in from its edges, lies under some extrusion.
      for (double y = box.min_y + 0.1; y <= box.max_y - 0.1 + 1e-9; y += 0.05)
        for (double x = box.min_x + 0.1; x <= box.max_x - 0.1 + 1e-9; x += 0.025)
          ASSERT_TRUE(covered(layer, {x, y}))
              << "width " << width << " layer " << layer.index << " hollow at " << x - box.min_x
              << ", " << y - box.min_y;
    }
    if (width == 1.0) {
      // 1 mm: one wall loop and a 0.2 mm gap fill line; extrusion matches the volume.
      bool gap_fill = false;
      for (const auto& path : stack.layers[5].paths)
        if (path.feature == Feature::skin && path.width < 0.4) gap_fill = true;
      EXPECT_TRUE(gap_fill);
      EXPECT_NEAR(extruded_volume(stack), 30.0, 0.05 * 30.0);
    }
  }
}

TEST(Slicer, CurvedThinToothIsFilledNotHollow) {
  const double inner = 10, width = 1.0, sweep = 90;
  const auto mesh = test::arc_strip(inner, width, sweep, 3, 90);
  ASSERT_NO_THROW(MeshCheck::check(mesh, BuildVolume{}));
  // Simplified, the strip's two edges turn into chords of their own, so the gap between the
  // wall loops is 0.2 mm give or take twice the deviation: the fill may miss that much.
  for (const double resolution_mm : {0.0, 0.5}) {
    auto settings = profiles::Settings::defaults();
    settings.set_from_text("path_resolution_mm", std::to_string(resolution_mm), "test");
    const double slack_mm =
        resolution_mm > 0 ? settings.get(profiles::key::path_deviation_mm) : 1e-3;
    const auto stack = Slicer::slice(mesh, settings, false);
    const auto box = mesh.bounding_box();
    const double ox = stack.part_box.min_x - box.min_x, oy = stack.part_box.min_y - box.min_y;
    const auto& layer = stack.layers[5];
    const double margin = 0.1;
    for (double r = inner + margin; r <= inner + width - margin + 1e-9; r += 0.05) {
      const double step = 0.05 / r;
      for (double a = margin / r; a <= sweep * std::numbers::pi / 180 - margin / r; a += step)
        ASSERT_TRUE(covered(layer, {ox + r * std::cos(a), oy + r * std::sin(a)}, slack_mm))
            << "resolution " << resolution_mm << ": hollow at r " << r << " angle "
            << a * 180 / std::numbers::pi;
    }
    EXPECT_NEAR(extruded_volume(stack), mesh.signed_volume(), 0.05 * mesh.signed_volume());
  }
}

TEST(Slicer, InfillAngleTurnsEveryLayer) {
  const auto stack = Slicer::slice(test::box(20, 10, 6), profiles::Settings::defaults(), false);
  int checked = 0;
  for (const auto& layer : stack.layers) {
    const double expected = layer.index % 2 == 0 ? 45.0 : 135.0;
    for (const auto& path : layer.paths) {
      if (path.feature != Feature::infill && path.feature != Feature::skin) continue;
      if (path.width < 0.4) continue;  // gap fill follows the gap
      const auto& a = path.points.front();
      const auto& b = path.points.back();
      double angle = std::atan2(b.y - a.y, b.x - a.x) * 180 / std::numbers::pi;
      angle = std::fmod(angle + 360.0, 180.0);
      EXPECT_NEAR(angle, expected, 1e-6) << "layer " << layer.index;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Slicer, InfillDensitySetsTheLineSpacing) {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text("top_layers", "0", "test");
  settings.set_from_text("bottom_layers", "0", "test");
  settings.set_from_text("infill_density", "25", "test");
  const auto stack = Slicer::slice(test::box(40, 40, 3), settings, false);
  // Inside the walls, lines 0.4 / 0.25 = 1.6 mm apart cover a quarter of the area.
  double line_area = 0;
  for (const auto& path : stack.layers[5].paths) {
    EXPECT_NE(path.feature, Feature::skin);
    if (path.feature == Feature::infill) line_area += path_length(path) * path.width;
  }
  const double inner = (40 - 1.6 + 0.12) * (40 - 1.6 + 0.12);
  EXPECT_NEAR(line_area, 0.25 * inner, 0.02 * inner);
}

TEST(Slicer, RegionRulesSwitchFeaturesOff) {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text(
      "region_rules",
      "[{region: plain, layer: 0, extrude: false}, {region: plain, layer: 1, infill: false, skin: "
      "false},"
      " {region: plain, layer: 4, infill: false}, {region: plain, layer: 8, skin: false},"
      " {region: plain, layer: 5, wall_count: 4}]",
      "test");
  const auto stack = Slicer::slice(test::box(20, 10, 3), settings, false);
  EXPECT_TRUE(stack.layers[0].paths.empty());
  EXPECT_FALSE(has(stack.layers[1], Feature::skin));
  EXPECT_FALSE(has(stack.layers[1], Feature::infill));
  EXPECT_TRUE(has(stack.layers[1], Feature::outer_wall));
  EXPECT_FALSE(has(stack.layers[4], Feature::infill));
  EXPECT_FALSE(has(stack.layers[8], Feature::skin));
  EXPECT_TRUE(has(stack.layers[8], Feature::infill));  // the top skin became sparse infill
  int inner_walls = 0;
  for (const auto& path : stack.layers[5].paths) inner_walls += path.feature == Feature::inner_wall;
  EXPECT_EQ(inner_walls, 3);
}

TEST(Slicer, IslandsArePrintedOneAfterTheOther) {
  auto mesh = test::box(0, 0, 0, 10, 10, 3);
  mesh.append(test::box(30, 0, 0, 10, 10, 3));
  mesh.append(test::box(60, 0, 0, 10, 10, 3));
  const auto stack = Slicer::slice(mesh, profiles::Settings::defaults(), false);
  for (const auto& layer : stack.layers) {
    // Each island's paths are contiguous: the X band of the paths changes at most twice.
    int changes = 0, band = -1;
    for (const auto& path : layer.paths) {
      const int b = static_cast<int>((path.points.front().x - stack.part_box.min_x) / 25);
      if (b != band) {
        changes += band >= 0;
        band = b;
      }
    }
    EXPECT_EQ(changes, 2) << layer.index;
  }
}

TEST(Slicer, WallsOfEachContourGoInnerToOuter) {
  // A 20 × 20 frame around a 10 × 10 hole, made of four overlapping bars.
  auto mesh = test::box(0, 0, 0, 20, 5, 3);
  mesh.append(test::box(0, 15, 0, 20, 5, 3));
  mesh.append(test::box(0, 0, 0, 5, 20, 3));
  mesh.append(test::box(15, 0, 0, 5, 20, 3));
  const auto stack = Slicer::slice(mesh, profiles::Settings::defaults(), false);
  for (const auto& layer : stack.layers) {
    ASSERT_GE(layer.paths.size(), 4u);
    const auto& p = layer.paths;
    // Each contour's inner wall, then its outer wall: the outline's 75.2 then 78.4 mm, the
    // hole's 44.8 then 41.6 mm, either contour first.
    EXPECT_EQ(p[0].feature, Feature::inner_wall);
    EXPECT_EQ(p[1].feature, Feature::outer_wall);
    EXPECT_EQ(p[2].feature, Feature::inner_wall);
    EXPECT_EQ(p[3].feature, Feature::outer_wall);
    for (int pair = 0; pair < 2; ++pair) {
      const double inner = path_length(p[2 * pair]), outer = path_length(p[2 * pair + 1]);
      EXPECT_NEAR(std::abs(inner - outer), 3.2, 1e-6) << "layer " << layer.index;
    }
  }
}

TEST(Slicer, KeepsFileXYWithoutCentring) {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text("center_part", "false", "test");
  const auto stack = Slicer::slice(test::box(20, 30, 0.5, 20, 10, 3), settings, false);
  EXPECT_DOUBLE_EQ(stack.part_box.min_x, 20);
  EXPECT_DOUBLE_EQ(stack.part_box.min_y, 30);
  EXPECT_DOUBLE_EQ(stack.part_box.min_z, 0);  // dropped onto the bed
  EXPECT_EQ(stack.layers.size(), 10u);
  try {
    Slicer::slice(test::box(-10, 0, 0, 20, 10, 3), settings, false);
    FAIL() << "no error";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("part outside the bed"), std::string::npos) << e.what();
  }
}

TEST(Slicer, RejectsTooThinForTheMesh) {
  try {
    Slicer::slice(test::box(20, 10, 1.2), profiles::Settings::defaults(), true);
    FAIL() << "no error";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("box: part is 1.200 mm tall, too thin for a mesh"),
              std::string::npos)
        << e.what();
  }
}

TEST(Slicer, LoopsStartNearTheNozzle) {
  const auto stack = Slicer::slice(test::box(20, 10, 3), profiles::Settings::defaults(), false);
  // The nozzle starts at the bed origin: the first loop starts at its corner nearest (0, 0).
  const auto& first = stack.layers[0].paths.front();
  EXPECT_NEAR(first.points.front().x, 90.6, 1e-9);
  EXPECT_NEAR(first.points.front().y, 95.6, 1e-9);
  // Fill lines are taken end to end: each starts nearer the previous end than its own far end.
  const auto& paths = stack.layers[0].paths;
  for (std::size_t i = 3; i < paths.size(); ++i) {
    const auto& prev = paths[i - 1].points.back();
    const auto& line = paths[i].points;
    EXPECT_LE(std::hypot(line.front().x - prev.x, line.front().y - prev.y),
              std::hypot(line.back().x - prev.x, line.back().y - prev.y) + 1e-9);
  }
}

}  // namespace
}  // namespace zipfab::geometry
