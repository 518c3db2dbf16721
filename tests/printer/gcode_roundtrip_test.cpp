// Property tests: what the writer writes, read back through GcodeReader.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "printer/gcode_reader.hpp"
#include "printer/gcode_writer.hpp"
#include "tests/printer/printer_test_support.hpp"

namespace zipfab::printer {
namespace {

using profiles::Feature;
using profiles::Region;

const double filament_area = std::numbers::pi * 1.75 * 1.75 / 4;

struct ReadBack {
  std::vector<GcodeMove> moves;  // copies: their feature/region views are stale, use the vectors

  std::vector<std::string> feature_of_move;
  std::vector<std::string> region_of_move;
  std::map<int, double> layer_z;            // from ;Z:
  std::map<int, std::string> layer_region;  // ;REGION: in force at the layer
  std::vector<int> layer_order;
  double filament = 0;
};

ReadBack read_back(const std::string& gcode) {
  ReadBack result;
  GcodeReader reader;
  std::istringstream in(gcode);
  std::string line;
  while (std::getline(in, line)) {
    const GcodeMove* move = reader.read_line(line);
    if (reader.layer_started()) result.layer_order.push_back(reader.layer());
    if (reader.layer_z_known()) result.layer_z[reader.layer()] = reader.layer_z();
    if (reader.layer() >= 0) result.layer_region[reader.layer()] = reader.region();
    if (move) {
      result.moves.push_back(*move);
      result.feature_of_move.emplace_back(move->feature);
      result.region_of_move.emplace_back(move->region);
      if (move->kind == MoveKind::extrusion) result.filament += move->delta_e;
    }
  }
  return result;
}

double width_of(Feature feature) {
  switch (feature) {
    case Feature::outer_wall:
      return 0.45;
    case Feature::infill:
      return 0.42;
    default:
      return 0.4;
  }
}

class RoundTrip : public ::testing::TestWithParam<bool> {};

TEST_P(RoundTrip, EveryExtrudedMillimetreLayerZRegionAndType) {
  const bool relative = GetParam();
  auto settings = test::plain_settings();
  settings.set_from_text("relative_e", relative ? "true" : "false", "test");
  settings.set_from_text("extrusion_multiplier", "0.95", "test");
  const auto stack = test::mesh_stack(2.2);
  GcodeSummary summary;
  const std::string gcode = test::write(settings, stack, &summary);
  const ReadBack back = read_back(gcode);

  EXPECT_EQ(back.layer_order, (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  for (const auto& layer : stack.layers) {
    EXPECT_DOUBLE_EQ(back.layer_z.at(layer.index), layer.z) << layer.index;
    EXPECT_EQ(back.layer_region.at(layer.index), profiles::to_string(layer.region)) << layer.index;
  }
  std::map<int, std::map<std::string, int>> extrusions;  // layer -> feature -> moves
  for (std::size_t i = 0; i < back.moves.size(); ++i) {
    const GcodeMove& move = back.moves[i];
    if (move.kind != MoveKind::extrusion) continue;
    const auto& layer = stack.layers.at(static_cast<std::size_t>(move.layer));
    EXPECT_DOUBLE_EQ(move.to.z, layer.z) << "line " << move.line;
    EXPECT_EQ(back.region_of_move[i], profiles::to_string(layer.region));
    auto feature = profiles::feature_from_string(back.feature_of_move[i]);
    ASSERT_TRUE(feature) << back.feature_of_move[i];
    const bool bond =
        layer.region == Region::upper && layer.region_layer == 0 && *feature != Feature::outer_wall;
    const double flow = bond ? 2.2 : 1.0;
    const double expected = flow * 0.95 * width_of(*feature) * layer.height / filament_area;
    const double e_per_mm = move.delta_e / move.length;
    EXPECT_NEAR(e_per_mm, expected, 1e-4 * expected) << "line " << move.line;
    // Sharper: each move's E is the exact value rounded to the E step.
    EXPECT_NEAR(move.delta_e, expected * move.length, 0.5e-5 + 1e-12) << "line " << move.line;
    ++extrusions[move.layer][back.feature_of_move[i]];
  }
  EXPECT_EQ(extrusions.count(3), 0u) << "nothing is extruded in the placeholder";
  for (int index : {0, 1, 2, 4, 5, 6}) {
    EXPECT_EQ(extrusions[index]["outer_wall"], 4) << "closed: back to the first point";
    EXPECT_EQ(extrusions[index]["inner_wall"], 4);
    EXPECT_EQ(extrusions[index]["skin"], 1);
    EXPECT_EQ(extrusions[index]["infill"], 3);
  }
  EXPECT_NEAR(back.filament, summary.filament_mm, 1e-9);
  // Closed outer wall ends where it began.
  for (std::size_t i = 0; i + 1 < back.moves.size(); ++i)
    if (back.feature_of_move[i] == "outer_wall" && back.feature_of_move[i + 1] != "outer_wall" &&
        back.moves[i].kind == MoveKind::extrusion) {
      EXPECT_DOUBLE_EQ(back.moves[i].to.x, 50);
      EXPECT_DOUBLE_EQ(back.moves[i].to.y, 50);
    }
}

TEST_P(RoundTrip, RandomPathsEveryMoveWithinHalfAnEStep) {
  const bool relative = GetParam();
  auto settings = test::plain_settings();
  settings.set_from_text("relative_e", relative ? "true" : "false", "test");
  std::mt19937 random(20240601);
  std::uniform_real_distribution<double> coordinate(5, 195), step(-3, 3), flow(0.5, 2.5),
      width(0.3, 0.6);
  geometry::LayerStack stack;
  std::map<std::pair<int, std::size_t>, double> expected_of;  // (layer, path) -> E per mm
  for (int index = 0; index < 20; ++index) {
    std::vector<geometry::ExtrusionPath> paths;
    for (int p = 0; p < 15; ++p) {
      std::vector<geometry::Point2> points{{coordinate(random), coordinate(random)}};
      for (int k = 0; k < 30; ++k)
        points.push_back({std::clamp(points.back().x + step(random), 1.0, 199.0),
                          std::clamp(points.back().y + step(random), 1.0, 199.0)});
      paths.push_back(
          test::path(static_cast<Feature>(p % 4), points, p % 2 == 0, width(random), flow(random)));
    }
    const double height = index == 0 ? 0.3 : 0.2;
    stack.layers.push_back(
        test::layer(index, 0.3 + 0.2 * index, height, Region::plain, index, paths));
  }
  GcodeSummary summary;
  const std::string gcode = test::write(settings, stack, &summary);
  const ReadBack back = read_back(gcode);
  // Walk the paths in print order; each segment that survives rounding is the next extrusion.
  std::vector<std::size_t> extrusions;  // indices into back.moves
  for (std::size_t i = 0; i < back.moves.size(); ++i)
    if (back.moves[i].kind == MoveKind::extrusion) extrusions.push_back(i);
  auto rounded = [](double v) { return std::round(v * 1000) / 1000; };
  std::size_t next = 0;
  for (const auto& layer : stack.layers)
    for (const auto& path : layer.paths) {
      const double expected = path.flow * path.width * layer.height / filament_area;
      auto points = path.points;
      if (path.closed) points.push_back(points.front());
      for (std::size_t i = 1; i < points.size(); ++i) {
        const double x = rounded(points[i].x), y = rounded(points[i].y);
        if (x == rounded(points[i - 1].x) && y == rounded(points[i - 1].y)) continue;
        ASSERT_LT(next, extrusions.size());
        const std::size_t index = extrusions[next++];
        const GcodeMove& move = back.moves[index];
        EXPECT_NEAR(move.to.x, x, 1e-9);
        EXPECT_NEAR(move.to.y, y, 1e-9);
        EXPECT_EQ(move.layer, layer.index);
        EXPECT_EQ(back.feature_of_move[index], profiles::to_string(path.feature));
        EXPECT_NEAR(move.delta_e, expected * move.length, 0.5e-5 + 1e-12) << "line " << move.line;
      }
    }
  EXPECT_EQ(next, extrusions.size());
  EXPECT_GT(next, 20u * 15u * 25u);
  EXPECT_NEAR(back.filament, summary.filament_mm, 1e-9);
  // Every retraction is undone before the next extrusion.
  double pending = 0;
  for (const auto& move : back.moves) {
    if (move.kind == MoveKind::retraction || move.kind == MoveKind::unretraction)
      pending += move.delta_e;
    if (move.kind == MoveKind::extrusion) {
      EXPECT_NEAR(pending, 0, 1e-9) << "line " << move.line;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EModes, RoundTrip, ::testing::Values(false, true),
                         [](const auto& param_info) {
                           return param_info.param ? "RelativeE" : "AbsoluteE";
                         });

}  // namespace
}  // namespace zipfab::printer
