// The firmware pause sequences, read back through GcodeReader.
#include <gtest/gtest.h>

#include <sstream>

#include "printer/firmware_pause.hpp"
#include "printer/gcode_format.hpp"
#include "printer/gcode_reader.hpp"
#include "tests/printer/printer_test_support.hpp"

namespace zipfab::printer {
namespace {

struct PauseReadBack {
  std::vector<std::string> commands;  // command lines of the sequence, comments stripped
  GcodePoint before, after;           // reader position before and after the sequence
  double e_before = 0, e_after = 0;
  bool relative_e_after = false;
  GcodePoint park;  // position when the pause command runs
  double e_at_pause = 0;
  double z_at_unretract = -1;
  GcodePoint at_unretract;
  bool bed_touched = false;
  double hotend_at_pause = -1;  // last hotend target set before the pause command
};

std::string strip(const std::string& line) {
  auto text = line.substr(0, line.find(';'));
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

PauseReadBack read_pause(const std::string& gcode, const std::string& pause_word) {
  PauseReadBack result;
  GcodeReader reader;
  std::istringstream in(gcode);
  std::string line;
  bool inside = false, paused = false;
  while (std::getline(in, line)) {
    if (line.rfind(";PAUSE:", 0) == 0) {
      inside = true;
      result.before = reader.position();
      result.e_before = reader.e();
      continue;
    }
    if (inside && line.rfind(";LAYER:", 0) == 0) break;
    const GcodeMove* move = reader.read_line(line);
    if (!inside) continue;
    const std::string command = strip(line);
    if (command.empty()) continue;
    result.commands.push_back(command);
    const auto& name = reader.command().name;
    if (name == "M140" || name == "M190") result.bed_touched = true;
    if (!paused && (name == "M104" || name == "M568"))
      result.hotend_at_pause = reader.command().get('S');
    if (command.rfind(pause_word, 0) == 0) {
      paused = true;
      result.park = reader.position();
      result.e_at_pause = reader.e();
    }
    if (move && move->kind == MoveKind::unretraction) result.at_unretract = move->to;
  }
  result.after = reader.position();
  result.e_after = reader.e();
  result.relative_e_after = reader.relative_e();
  return result;
}

void expect_round_trip(const PauseReadBack& back, bool relative) {
  // Parked at the profile's XY, lifted 20 mm above the print Z (0.9), standby hotend.
  EXPECT_DOUBLE_EQ(back.park.x, 0);
  EXPECT_DOUBLE_EQ(back.park.y, 200);
  EXPECT_DOUBLE_EQ(back.park.z, 20.9);
  EXPECT_DOUBLE_EQ(back.hotend_at_pause, 170);
  EXPECT_FALSE(back.bed_touched) << "the bed keeps its temperature";
  // Back at the print position; lowered before unretracting.
  EXPECT_DOUBLE_EQ(back.after.x, back.before.x);
  EXPECT_DOUBLE_EQ(back.after.y, back.before.y);
  EXPECT_DOUBLE_EQ(back.after.z, 0.9);
  EXPECT_DOUBLE_EQ(back.at_unretract.z, 0.9);
  EXPECT_DOUBLE_EQ(back.at_unretract.x, back.before.x);
  EXPECT_EQ(back.relative_e_after, relative);
  if (!relative) {
    EXPECT_DOUBLE_EQ(back.e_after, back.e_before);
  }
}

class FirmwarePauseModes : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

TEST_P(FirmwarePauseModes, SequenceReadBack) {
  const auto& [mode, relative] = GetParam();
  auto settings = test::plain_settings();
  settings.set_from_text("pause_mode", mode, "test");
  settings.set_from_text("relative_e", relative ? "true" : "false", "test");
  const std::string gcode = test::write(settings, test::mesh_stack());
  EXPECT_EQ(gcode.find("\n@"), std::string::npos) << "no host line in firmware mode";
  const std::string word = mode == "m0" ? "M0 " : mode == "m600" ? "M600" : "M25";
  const auto back = read_pause(gcode, word);
  const std::string x = format_xyz(back.before.x), y = format_xyz(back.before.y);
  std::vector<std::string> expected = {"M400",
                                       "M83",
                                       "G1 E-2 F2100",
                                       "G1 Z20.9 F600",
                                       "G0 X0 Y200 F9000",
                                       "M104 S170",
                                       "M84 S0",
                                       "M117 Lay mesh, then resume",
                                       mode == "m0" ? "M0 Lay mesh, then resume" : word,
                                       "M109 S210",
                                       "G0 X" + x + " Y" + y + " F9000",
                                       "G1 Z0.9 F600",
                                       "G1 E2 F2100"};
  if (!relative) {
    expected.push_back("G92 E" + format_e(back.e_before));
    expected.push_back("M82");
  }
  EXPECT_EQ(back.commands, expected);
  expect_round_trip(back, relative);
  // The pause comes after the last extrusion of layer 2 and before ;LAYER:3.
  const auto pause_at = gcode.find(";PAUSE:mesh after_layer=2 z=0.9 mode=" + mode + "\n");
  ASSERT_NE(pause_at, std::string::npos);
  EXPECT_LT(gcode.find(";LAYER:2"), pause_at);
  EXPECT_GT(gcode.find(";LAYER:3"), pause_at);
}

INSTANTIATE_TEST_SUITE_P(Modes, FirmwarePauseModes,
                         ::testing::Combine(::testing::Values("m0", "m600", "m25"),
                                            ::testing::Bool()),
                         [](const auto& param_info) {
                           return std::get<0>(param_info.param) +
                                  (std::get<1>(param_info.param) ? "_relative" : "_absolute");
                         });

// The profile's idle timers are disarmed once parked (before the LCD message) and restored as the
// very last step of the resume, in every flavour and pause mode.
TEST(FirmwarePause, DisarmsAndRestoresTheFirmwaresIdleTimers) {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text("idle_timeout_s", "600", "test");
  settings.set_from_text("pause_disarm_gcode", "SET_IDLE_TIMEOUT TIMEOUT=86400 ; keep it all on\n",
                         "test");
  settings.set_from_text("pause_restore_gcode", "SET_IDLE_TIMEOUT TIMEOUT={idle_timeout_s}",
                         "test");
  settings.set_from_text("gcode_flavour", "klipper", "test");
  auto options = FirmwarePauseOptions::from_settings(settings);
  EXPECT_EQ(options.disarm_timers, (std::vector<std::string>{"SET_IDLE_TIMEOUT TIMEOUT=86400"}));
  EXPECT_EQ(options.restore_timers, (std::vector<std::string>{"SET_IDLE_TIMEOUT TIMEOUT=600"}));
  options.mode = PauseMode::m0;
  PauseState state{30, 40, 1.5, 12.34567, false, 40};
  auto sequence = firmware_pause_sequence(options, state);
  ASSERT_GE(sequence.park.size(), 2u);
  EXPECT_EQ(sequence.park[sequence.park.size() - 2], "SET_IDLE_TIMEOUT TIMEOUT=86400");
  EXPECT_EQ(sequence.park.back().rfind("M117 ", 0), 0u);
  EXPECT_EQ(sequence.resume.back(), "SET_IDLE_TIMEOUT TIMEOUT=600");
}

TEST(FirmwarePause, FlavoursDifferInTheirCommands) {
  FirmwarePauseOptions options;
  options.mode = PauseMode::m0;
  PauseState state{30, 40, 1.5, 12.34567, false, 40};
  options.flavour = GcodeFlavour::klipper;
  auto klipper = firmware_pause_sequence(options, state);
  EXPECT_EQ(klipper.pause, (std::vector<std::string>{"PAUSE"}));
  EXPECT_EQ(klipper.park[6], "M117 Lay mesh, then resume");  // nothing keeps motors on by itself
  options.flavour = GcodeFlavour::reprap;
  auto reprap = firmware_pause_sequence(options, state);
  EXPECT_EQ(reprap.pause, (std::vector<std::string>{"M226"}));
  EXPECT_EQ(reprap.park[5], "M568 P0 S170 A2");
  EXPECT_EQ(reprap.resume[0], "M568 P0 S210 A2");
  EXPECT_EQ(reprap.resume[1], "M116 P0");
  options.mode = PauseMode::m25;
  EXPECT_EQ(firmware_pause_sequence(options, state).pause, (std::vector<std::string>{"M226"}));
  options.flavour = GcodeFlavour::marlin;
  auto marlin = firmware_pause_sequence(options, state);
  EXPECT_EQ(marlin.resume.back(), "G1 F2400");  // the feed rate is restored
  EXPECT_EQ(marlin.resume[marlin.resume.size() - 3], "G92 E12.34567");
  options.mode = PauseMode::host;
  EXPECT_TRUE(firmware_pause_sequence(options, state).pause.empty());
}

TEST(FirmwarePause, LiftStopsAtTheTopOfTheMachine) {
  FirmwarePauseOptions options;
  options.mode = PauseMode::m0;
  options.max_height = 25;
  PauseState state{30, 40, 10, 0, true, 0};
  auto sequence = firmware_pause_sequence(options, state);
  EXPECT_EQ(sequence.park[3], "G1 Z25 F600");
  options.retract_length = 0;
  options.max_height = 10;
  sequence = firmware_pause_sequence(options, state);
  // No retraction and no lift possible: neither is written.
  EXPECT_EQ(sequence.park[2], "G0 X0 Y200 F9000");
  EXPECT_EQ(sequence.resume.back(), "G0 X30 Y40 F9000");
}

TEST(FirmwarePause, OptionsComeFromTheSettings) {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text("park_x", "10", "test");
  settings.set_from_text("pause_lift", "5", "test");
  settings.set_from_text("pause_mode", "m600", "test");
  settings.set_from_text("gcode_flavour", "klipper", "test");
  const auto options = FirmwarePauseOptions::from_settings(settings);
  EXPECT_EQ(options.mode, PauseMode::m600);
  EXPECT_EQ(options.flavour, GcodeFlavour::klipper);
  EXPECT_DOUBLE_EQ(options.park_x, 10);
  EXPECT_DOUBLE_EQ(options.lift, 5);
  EXPECT_DOUBLE_EQ(options.standby_temperature_c, 170);
}

}  // namespace
}  // namespace zipfab::printer
