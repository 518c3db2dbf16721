// The writer's slow-downs (cooling below min_layer_time_s, the serial link's line rate) and the
// layer loads it counts for the link budget, read back from the G-code.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "printer/gcode_reader.hpp"
#include "printer/gcode_writer.hpp"
#include "printer/link_budget.hpp"
#include "tests/printer/printer_test_support.hpp"

namespace zipfab::printer {
namespace {

using profiles::Feature;
using profiles::Region;
using test::layer;
using test::path;

// Layer 1 (not the first layer, so the features' own speeds apply): one closed square of
// side_mm as an outer wall (40 mm/s).
geometry::LayerStack square_layer(double side_mm) {
  geometry::LayerStack stack;
  stack.layers.push_back(layer(0, 0.3, 0.3, Region::plain, 0, {}));
  stack.layers.push_back(
      layer(1, 0.6, 0.3, Region::plain, 1,
            {path(Feature::outer_wall,
                  {{50, 50}, {50 + side_mm, 50}, {50 + side_mm, 50 + side_mm}, {50, 50 + side_mm}},
                  true)}));
  return stack;
}

// The feed rates (mm/s) of the extrusions of `gcode`.
std::vector<double> extrusion_speeds(const std::string& gcode) {
  std::vector<double> out;
  std::istringstream in(gcode);
  GcodeReader reader;
  reader.read(in, [&](const GcodeMove& move) {
    if (move.kind == MoveKind::extrusion) out.push_back(move.feed_mm_min / 60);
  });
  return out;
}

profiles::Settings settings_with(const std::string& min_layer_time_s,
                                 const std::string& link_percent) {
  auto settings = test::plain_settings();
  settings.set_from_text("min_layer_time_s", min_layer_time_s, "test");
  settings.set_from_text("link_line_rate_percent", link_percent, "test");
  return settings;
}

TEST(GcodeSlowdown, AShortLayerIsSlowedToTheMinimumLayerTime) {
  // 4 × 40 mm = 160 mm at 40 mm/s: 4 s; to take 5 s, 32 mm/s (F1920).
  const auto speeds = extrusion_speeds(test::write(settings_with("5", "0"), square_layer(40)));
  ASSERT_EQ(speeds.size(), 4u);
  for (double speed : speeds) EXPECT_DOUBLE_EQ(speed, 32);
  // 8 s of printing: no slow-down.
  for (double speed : extrusion_speeds(test::write(settings_with("5", "0"), square_layer(80))))
    EXPECT_DOUBLE_EQ(speed, 40);
}

TEST(GcodeSlowdown, CoolingStopsAtTheMinimumPrintSpeed) {
  // 40 mm at 40 mm/s: 1 s; 5 s would need 8 mm/s, min_print_speed_mm_s is 10.
  for (double speed : extrusion_speeds(test::write(settings_with("5", "0"), square_layer(10))))
    EXPECT_DOUBLE_EQ(speed, 10);
}

TEST(GcodeSlowdown, ALayerOfManyTinySegmentsIsSlowedToWhatTheLinkCarries) {
  // A 2 mm circle in 200 pieces (0.031 mm): 6.3 mm at 40 mm/s would send 1270 lines a second.
  geometry::LayerStack stack;
  stack.layers.push_back(layer(0, 0.3, 0.3, Region::plain, 0, {}));
  std::vector<geometry::Point2> circle;
  for (int i = 0; i < 200; ++i) {
    const double a = 2 * std::numbers::pi * i / 200;
    circle.push_back({50 + std::cos(a), 50 + std::sin(a)});
  }
  stack.layers.push_back(
      layer(1, 0.6, 0.3, Region::plain, 1, {path(Feature::outer_wall, circle, true)}));
  auto settings = settings_with("0", "60");
  GcodeSummary summary;
  const auto speeds = extrusion_speeds(test::write(settings, stack, &summary));
  ASSERT_EQ(speeds.size(), 200u);
  // 60 % of 115200 baud with 4 ms replies for 30-byte lines; the writer counts 200 points,
  // 3 lines for the path and 3 for the layer: 206 lines take 206 / capacity seconds.
  const double capacity = 0.6 * LinkBudget::ping_pong_lines_s(115200, 30, 4);
  const double length = 200 * 2 * std::sin(std::numbers::pi / 200);
  const double expected = length / (206 / capacity);
  EXPECT_NEAR(speeds.front(), expected, 0.01);  // F is written in whole mm/min
  EXPECT_LT(speeds.front(), 10);                // below min_print_speed_mm_s: the link wins
  const LinkBudget budget(summary.layer_loads, 115200, 4);
  ASSERT_TRUE(budget.busiest());
  EXPECT_LE(budget.busiest()->share(), 0.6);
  EXPECT_FALSE(budget.over_capacity());
}

TEST(GcodeSlowdown, LayerLoadsCountTheCommandsAHostSends) {
  GcodeSummary summary;
  const std::string gcode = test::write(settings_with("0", "0"), square_layer(40), &summary);
  ASSERT_EQ(summary.layer_loads.size(), 2u);
  // Count the command lines of each layer's section of the file on its own.
  const auto lines = test::lines_of(gcode);
  for (std::size_t k = 0; k < 2; ++k) {
    const std::size_t from = summary.layer_lines[k] - 1;
    const std::size_t to = k + 1 < 2 ? summary.layer_lines[k + 1] - 1 : lines.size();
    std::size_t commands = 0, bytes = 0;
    for (std::size_t i = from; i < to && lines[i] != "M107"; ++i)
      if (!lines[i].empty() && lines[i][0] != ';' && lines[i][0] != '@')
        ++commands, bytes += lines[i].size() + 1;
    EXPECT_EQ(summary.layer_loads[k].commands, commands) << "layer " << k;
    EXPECT_EQ(summary.layer_loads[k].bytes, bytes) << "layer " << k;
    EXPECT_EQ(summary.layer_loads[k].index, static_cast<int>(k));
  }
  // Layer 1: M106 (the fan's first layer), the Z move, the travel and four sides; 160 mm at
  // 40 mm/s, 70.7 mm of travel at 150 mm/s and 0.3 mm of Z at 10 mm/s: 4.50 s, plus
  // acceleration.
  EXPECT_EQ(summary.layer_loads[1].commands, 7u);
  EXPECT_GT(summary.layer_loads[1].time_s, 4.5);
  EXPECT_LT(summary.layer_loads[1].time_s, 5.2);
}

}  // namespace
}  // namespace zipfab::printer
