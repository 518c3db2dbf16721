// Arcs on the simulated printer: a firmware with arcs (Cap:ARCS:1) plans each G2/G3 as Marlin
// cuts it; one without (Cap:ARCS:0, G2/G3 unknown) gets every arc from the streamer as those
// same G1 segments, and ends where the other does, to the micrometre and the filament.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "tests/link/streamer_test_support.hpp"

namespace zipfab::test {
namespace {

constexpr int arc_count = 48;

// Quarter circles round (100, 100), R 20, counter-clockwise on even layers and clockwise on odd
// ones, joined by a straight line; absolute E, then relative E from layer 3.
TestGcode arc_gcode(const std::filesystem::path& path) {
  TestGcode gcode;
  gcode.path = path;
  std::ofstream out(path);
  std::uint64_t line = 0;
  int layer = -1;
  auto emit = [&](const std::string& text) {
    out << text << "\n";
    gcode.commands.push_back({++line, layer, text});
  };
  for (const char* head : {"G28", "G90", "M82", "G92 E0", "G1 X120 Y100 Z0.3 F3000"}) emit(head);
  double e = 0;
  char text[128];
  for (layer = 0; layer < 6; ++layer) {
    out << ";LAYER:" << layer << "\n";
    ++line;
    if (layer == 3) emit("M83");
    std::snprintf(text, sizeof text, "G1 Z%.3f F600", 0.3 * (layer + 1));
    emit(text);
    const bool clockwise = layer % 2 == 1;
    for (int q = 0; q < arc_count / 6; ++q) {
      // From angle a0 to a1 on the circle; the start is where the last move ended.
      const double step = (clockwise ? -1 : 1) * std::numbers::pi / 2;
      const double a0 = (clockwise ? -1 : 1) * q * std::numbers::pi / 2, a1 = a0 + step;
      const double de = 20 * std::numbers::pi / 2 * 0.05;
      e += de;
      std::snprintf(text, sizeof text, "G%d X%.3f Y%.3f I%.3f J%.3f E%.5f F1800", clockwise ? 2 : 3,
                    100 + 20 * std::cos(a1), 100 + 20 * std::sin(a1), -20 * std::cos(a0),
                    -20 * std::sin(a0), layer >= 3 ? de : e);
      emit(text);
    }
  }
  emit("G1 X10 Y10 F6000");
  return gcode;
}

SimRun arc_run(const std::string& name, bool arcs) {
  const auto gcode = arc_gcode(test_dir("streamer-arcs-" + name) / "arcs.gcode");
  printer::sim::SimOptions sim;
  sim.arcs = arcs;
  auto settings = profiles::Settings::defaults();
  return stream_to_sim(sim, settings, fast_options(settings), gcode);
}

bool is_arc(const std::string& command) {
  return command.rfind("G2 ", 0) == 0 || command.rfind("G3 ", 0) == 0;
}

TEST(StreamerArcs, AFirmwareWithArcsPlansThemAsMarlinCutsThem) {
  const SimRun run = arc_run("with", true);
  ASSERT_EQ(run.job.state, printer::JobState::done) << run.job.message;
  EXPECT_TRUE(run.firmware.capability("ARCS"));
  EXPECT_EQ(run.job.arcs_as_lines, 0U);
  int arcs = 0;
  for (const auto& entry : run.trace) arcs += is_arc(entry.command);
  EXPECT_EQ(arcs, arc_count);
  EXPECT_EQ(run.stats.arcs, arc_count);
  // A quarter of R 20 is 31.4 mm: 31 segments of Marlin's 1 mm (more than 72 / 4 = 18).
  EXPECT_EQ(run.stats.arc_segments, arc_count * 31);
  // Each arc ends on its target.
  for (const auto& entry : run.trace)
    if (is_arc(entry.command)) {
      EXPECT_NEAR(std::hypot(entry.x - 100, entry.y - 100), 20, 1e-3);
    }
}

TEST(StreamerArcs, AFirmwareWithoutArcsGetsTheSameSegmentsAsLines) {
  const SimRun with = arc_run("with-reference", true);
  const SimRun without = arc_run("without", false);
  ASSERT_EQ(without.job.state, printer::JobState::done) << without.job.message;
  EXPECT_FALSE(without.firmware.capability("ARCS"));
  EXPECT_EQ(without.job.arcs_as_lines, static_cast<std::uint64_t>(arc_count));
  EXPECT_EQ(without.job.commands_acked, with.job.commands_acked);
  int arcs = 0, on_circle = 0;
  for (const auto& entry : without.trace) {
    arcs += is_arc(entry.command);
    if (entry.command.rfind("G1 X", 0) == 0 && entry.command.find(" E") != std::string::npos) {
      EXPECT_NEAR(std::hypot(entry.x - 100, entry.y - 100), 20, 1e-3) << entry.command;
      ++on_circle;
    }
  }
  EXPECT_EQ(arcs, 0);
  EXPECT_EQ(on_circle, arc_count * 31);
  EXPECT_EQ(without.stats.arcs, 0);
  ASSERT_FALSE(with.trace.empty());
  ASSERT_FALSE(without.trace.empty());
  const auto &a = with.trace.back(), &b = without.trace.back();
  EXPECT_NEAR(a.x, b.x, 1e-9);
  EXPECT_NEAR(a.y, b.y, 1e-9);
  EXPECT_NEAR(a.z, b.z, 1e-9);
  EXPECT_NEAR(a.e_total, b.e_total, 1e-4);
  EXPECT_NEAR(with.stats.sim_motion_s, without.stats.sim_motion_s, 1e-3);
}

}  // namespace
}  // namespace zipfab::test
