// GcodeSource (constant memory, layers, host lines), MotionModes and TemperatureTracker.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>

#include "printer/gcode_source.hpp"
#include "printer/host_pause.hpp"
#include "printer/host_pause_modes.hpp"
#include "printer/reply_parser.hpp"
#include "printer/temperature_tracker.hpp"
#include "profiles/settings.hpp"
#include "tests/link/streamer_test_support.hpp"

// clang names AddressSanitizer with __has_feature, gcc with __SANITIZE_ADDRESS__.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define ZIPFAB_HAS_ASAN 1
#endif
#endif
#ifndef ZIPFAB_HAS_ASAN
#define ZIPFAB_HAS_ASAN 0
#endif

namespace zipfab::test {
namespace {

TEST(GcodeSource, YieldsCommandsWithFileLinesLayersAndOffsets) {
  auto dir = test_dir("source");
  {
    std::ofstream out(dir / "a.gcode");
    out << "; header\nG28 ; home\n\n;LAYER:0\nG1 X1 Y2\n  ;LAYER:1\n@pause mesh layer=1 z=0.6\n"
           "G1 X3";  // no newline at the end
  }
  printer::GcodeSource source(dir / "a.gcode");
  auto first = source.next();
  ASSERT_TRUE(first);
  EXPECT_EQ(first->file_line, 2u);
  EXPECT_EQ(first->text, "G28");
  EXPECT_EQ(first->layer, -1);
  EXPECT_EQ(first->end_offset, 20u);
  auto second = source.next();
  EXPECT_EQ(second->text, "G1 X1 Y2");
  EXPECT_EQ(second->layer, 0);
  auto host = source.next();
  EXPECT_EQ(host->kind, printer::LineKind::host);
  EXPECT_EQ(host->layer, 1);
  EXPECT_EQ(host->file_line, 7u);
  auto last = source.next();
  EXPECT_EQ(last->text, "G1 X3");
  EXPECT_EQ(last->end_offset, source.size_bytes());
  EXPECT_FALSE(source.next());

  auto scan = printer::GcodeSource::scan(dir / "a.gcode", printer::LineProtocol(96));
  EXPECT_EQ(scan.commands, 3u);
  EXPECT_EQ(scan.host_commands, 1u);
  EXPECT_EQ(scan.mesh_pauses, 1u);
  EXPECT_EQ(scan.layers, 2);
  EXPECT_EQ(scan.file_lines, 8u);
}

TEST(GcodeSource, HostCommandArguments) {
  auto command = printer::HostCommand::parse("@pause mesh layer=3 z=0.900 ; comment", "f:1");
  EXPECT_EQ(command.name, "pause");
  EXPECT_EQ(command.word, "mesh");
  EXPECT_EQ(command.arguments.at("layer"), "3");
  EXPECT_EQ(command.arguments.at("z"), "0.900");
  EXPECT_THROW(printer::HostCommand::parse("@pause sideways", "f:2"), InputError);
}

long peak_rss_kib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

TEST(GcodeSource, ReadsA200MegabyteFileInConstantMemory) {
  auto dir = test_dir("big");
  auto path = dir / "big.gcode";
  {
    std::ofstream out(path);
    std::string layer_block;
    for (int i = 0; i < 1000; ++i) layer_block += "G1 X100.125 Y120.250 E12.34567 ; a segment\n";
    std::uint64_t written = 0;
    int layer = 0;
    while (written < 200ull * 1024 * 1024) {
      std::string marker = ";LAYER:" + std::to_string(layer++) + "\n";
      out << marker << layer_block;
      written += marker.size() + layer_block.size();
    }
  }
  long before = peak_rss_kib();
  auto scan = printer::GcodeSource::scan(path, printer::LineProtocol(96));
  printer::GcodeSource source(path);
  std::uint64_t count = 0;
  while (auto command = source.next()) ++count;
  long after = peak_rss_kib();
  EXPECT_GE(scan.bytes, 200ull * 1024 * 1024);
  EXPECT_EQ(count, scan.commands);
  EXPECT_GT(scan.layers, 4000);
  // The whole file is 200 MiB; reading it may not grow the peak by more than a few MiB. Under
  // AddressSanitizer freed blocks wait in its quarantine (256 MiB), so the peak says nothing.
#if !defined(__SANITIZE_ADDRESS__) && !ZIPFAB_HAS_ASAN
  EXPECT_LT(after - before, 16 * 1024) << "peak RSS grew by " << (after - before) << " KiB";
#else
  (void)before;
  (void)after;
#endif
  std::filesystem::remove(path);
}

TEST(MotionModes, TracksModesAndFeed) {
  printer::MotionModes modes;
  EXPECT_FALSE(modes.relative_e());
  modes.note_command("M83");
  EXPECT_TRUE(modes.relative_e());
  modes.note_command("G1 X5 Y5 E0.2 F1800");
  EXPECT_DOUBLE_EQ(modes.feed_mm_min(), 1800);
  modes.note_command("G0 F9000");
  EXPECT_DOUBLE_EQ(modes.feed_mm_min(), 9000);
  modes.note_command("G90");  // Marlin: E absolute again
  EXPECT_FALSE(modes.relative_e());
  EXPECT_FALSE(modes.relative_xyz());
  modes.note_command("G91");
  EXPECT_TRUE(modes.relative_xyz());
  EXPECT_TRUE(modes.relative_e());
  modes.note_command("M821");  // not M82
  EXPECT_TRUE(modes.relative_e());
}

TEST(MotionModes, ReadsCommandsWithTheOneTokenizer) {
  // Packed and lower-case words, leading zeros: as GcodeReader (and Marlin) read them.
  printer::MotionModes modes;
  modes.note_command("g92 x0 y0 z0 e0");
  modes.note_command("G01X10.5Y-2E1.25F1200");
  EXPECT_DOUBLE_EQ(*modes.x(), 10.5);
  EXPECT_DOUBLE_EQ(*modes.y(), -2);
  EXPECT_DOUBLE_EQ(*modes.e(), 1.25);
  EXPECT_DOUBLE_EQ(modes.feed_mm_min(), 1200);
  modes.note_command("G28 X");  // homes X only: X unknown, the rest kept
  EXPECT_FALSE(modes.x());
  EXPECT_DOUBLE_EQ(*modes.y(), -2);
  modes.note_command("G1 X5 Yfoo");  // a malformed Y is skipped, X still read
  EXPECT_DOUBLE_EQ(*modes.x(), 5);
  EXPECT_DOUBLE_EQ(*modes.y(), -2);
}

TEST(TemperatureTracker, TargetsFromCommandsAndReports) {
  printer::TemperatureTracker temps;
  temps.note_command("M104 S210");
  temps.note_command("M190 S60");
  EXPECT_DOUBLE_EQ(temps.hotend().target_c, 210);
  EXPECT_DOUBLE_EQ(temps.bed().target_c, 60);
  EXPECT_FALSE(temps.hotend().reported);
  auto reply = printer::ReplyParser::parse("ok T:205.5 /210.0 B:45.0 /60.0 @:127 B@:127");
  ASSERT_TRUE(reply.temperatures);
  temps.update(*reply.temperatures);
  EXPECT_DOUBLE_EQ(temps.hotend().current_c, 205.5);
  EXPECT_TRUE(temps.hotend().reported);
  EXPECT_EQ(temps.summary(), "T 205.5/210 B 45.0/60");
  EXPECT_EQ(temps.below_target("B", 10).value_or(""),
            "B reads 45.0 °C, 15.0 °C below its target 60 °C");
  EXPECT_FALSE(temps.below_target("T", 10));
}

TEST(HostPause, PlanFollowsTheProfile) {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text("park_x", "10", "test");
  settings.set_from_text("park_y", "190", "test");
  settings.set_from_text("pause_lift", "5", "test");
  printer::HostPause pause(settings);
  printer::PauseState state{50, 60, 1.2, 33.5, false, 30};
  auto plan = pause.plan(state, 215, false, "Place mesh");
  std::vector<std::string> park = {
      "M83",       "G1 E-2 F2100", "G1 Z6.2 F600",    "G0 X10 Y190 F9000",
      "M104 S170", "M84 S0",       "M117 Place mesh", "M300 S880 P300"};
  EXPECT_EQ(plan.park, park);
  std::vector<std::string> resume = {"M109 S215",   "G0 X50 Y60 F9000", "G1 Z1.2 F600",
                                     "G1 E2 F2100", "G92 E33.5",        "M82",
                                     "G1 F1800"};
  EXPECT_EQ(plan.resume, resume);
  // The profile's cancel_gcode, placeholders expanded.
  EXPECT_EQ(pause.cancel_commands().at(6), "G1 X10 Y190 F6000");
}

}  // namespace
}  // namespace zipfab::test
