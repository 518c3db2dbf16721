// A mesh pause of an hour of simulated time on a printer whose firmware has its own idle timers:
// disarmed, it resumes exactly in place with the temperatures held; with the disarming left
// out, the timer fires, the streamer says so and refuses to resume blindly.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "tests/link/streamer_test_support.hpp"

namespace zipfab::test {
namespace {

using printer::JobState;
using printer::ResumeMode;
using printer::sim::TraceEntry;

constexpr double kTimeScale = 0.001;  // an hour of simulated time: 3.6 real seconds
constexpr double kPause_s = 3600;
constexpr double kBedC = 60, kStandbyC = 190, kPrintC = 240;  // PETG: its standby is hot

enum class Firmware { marlin, klipper };

profiles::Settings printer_settings(Firmware firmware, bool disarm) {
  auto settings = profiles::Settings::defaults();
  settings.set_from_text("standby_temperature_c", "190", "test");
  if (firmware == Firmware::marlin) {
    settings.set_from_text("idle_timeout_s", "300", "test");
    if (disarm) {
      settings.set_from_text("pause_disarm_gcode", "M86 S0\nM85 S0", "test");
      settings.set_from_text("pause_restore_gcode", "M86 S{idle_timeout_s}", "test");
    }
  } else {
    settings.set_from_text("gcode_flavour", "klipper", "test");
    settings.set_from_text("idle_timeout_s", "600", "test");
    settings.set_from_text("idle_timeout_stops_motors", "true", "test");
    settings.set_from_text("pause_rehome_gcode", "G28 X Y\nSET_KINEMATIC_POSITION Z={park_z}",
                           "test");
    // Left out, the disarm takes the keep-awake with it (a dwell would keep Klipper awake).
    settings.set_from_text("pause_keepalive_gcode", disarm ? "G4 P1" : "M105", "test");
    if (disarm) {
      settings.set_from_text("pause_disarm_gcode", "SET_IDLE_TIMEOUT TIMEOUT=86400", "test");
      settings.set_from_text("pause_restore_gcode", "SET_IDLE_TIMEOUT TIMEOUT={idle_timeout_s}",
                             "test");
    }
  }
  return settings;
}

printer::sim::SimOptions printer_sim(Firmware firmware) {
  printer::sim::SimOptions sim;
  sim.baud = 0;
  sim.time_scale = kTimeScale;
  sim.heat_time_scale = kTimeScale;
  // Marlin's default stepper timeout, which the pause's M84 S0 disarms; Klipper has none of its
  // own (its idle timeout turns the motors off).
  if (firmware == Firmware::marlin) sim.stepper_timeout_s = 120;
  sim.idle_timeout_s = firmware == Firmware::marlin ? 300 : 600;
  sim.idle_timeout_style = firmware == Firmware::marlin ? "marlin" : "klipper";
  return sim;
}

struct LongPause {
  TestGcode gcode;
  SimRun run;
  std::vector<printer::PauseEvent> pauses;
  std::vector<std::string> messages;
  std::string attention;        // snapshot().attention after the hour
  bool refused_plain = false;   // a plain resume left it paused
  bool refused_reheat = false;  // so did --reheat (position lost)
};

// The operator: waits out the hour at the pause, then resumes: plainly when nothing happened;
// else tries a plain resume (which must be refused), then the recovery `mode`.
LongPause run_long_pause(const std::string& name, Firmware firmware, bool disarm,
                         ResumeMode recovery) {
  LongPause result;
  GcodeShape shape;
  shape.commands = 600;
  shape.layers = 6;
  shape.pause_after_layer = 2;
  shape.heat_c = static_cast<int>(kPrintC);
  result.gcode = make_gcode(test_dir("long-pause-" + name) / "part.gcode", shape);
  auto settings = printer_settings(firmware, disarm);
  auto options = fast_options(settings);
  RecordingObserver observer;
  auto wait_for = [](printer::Streamer& streamer, auto done) {
    for (int i = 0; i < 6000 && !done(streamer.snapshot()); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  };
  auto paused_again = [](const printer::PrintJobState& s) {
    return s.state == JobState::paused || is_final(s.state);
  };
  result.run = stream_to_sim(
      printer_sim(firmware), settings, options, result.gcode, &observer,
      [&](printer::Streamer& streamer) {
        wait_for(streamer, paused_again);
        std::this_thread::sleep_for(std::chrono::duration<double>(kPause_s * kTimeScale));
        result.attention = streamer.snapshot().attention;
        if (result.attention.empty()) {
          streamer.resume();
          return;
        }
        streamer.resume(ResumeMode::normal);
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        result.refused_plain = streamer.snapshot().state == JobState::paused;
        if (recovery == ResumeMode::rehome) {
          streamer.resume(ResumeMode::reheat);
          std::this_thread::sleep_for(std::chrono::milliseconds(300));
          result.refused_reheat = streamer.snapshot().state == JobState::paused;
        }
        streamer.resume(recovery);
      });
  result.pauses = observer.pauses();
  result.messages = observer.messages();
  return result;
}

std::size_t index_of(const std::vector<TraceEntry>& trace, const std::string& command,
                     std::size_t from = 0) {
  for (std::size_t i = from; i < trace.size(); ++i)
    if (trace[i].command == command) return i;
  return trace.size();
}

// The print after the pause is where it would have been without it: position, E and the
// filament pushed, to the digits of the G-code.
void check_resumed_in_place(const LongPause& result, const std::string& resume_end) {
  const auto& trace = result.run.trace;
  const std::size_t m400 = index_of(trace, "M400");
  ASSERT_LT(m400, trace.size());
  const TraceEntry before = trace[m400 - 1];
  const std::size_t end = index_of(trace, resume_end, m400);
  ASSERT_LT(end + 1, trace.size()) << resume_end;
  const TraceEntry& back = trace[end];
  EXPECT_DOUBLE_EQ(back.x, before.x);
  EXPECT_DOUBLE_EQ(back.y, before.y);
  EXPECT_DOUBLE_EQ(back.z, before.z);
  EXPECT_NEAR(back.e, before.e, 1e-9);
  EXPECT_NEAR(back.e_total, before.e_total, 1e-9);  // retract and unretract cancel exactly
  EXPECT_GE(back.hotend_c, kPrintC - 1);            // reheated before the first extrusion
  EXPECT_GE(back.bed_c, kBedC - 1);
  // The next command is the file's, at the file's line.
  const auto& file = result.gcode.commands;
  auto next = std::find_if(file.begin(), file.end(), [&](const FileCommand& c) {
    return c.file_line > result.gcode.pause_file_line;
  });
  ASSERT_NE(next, file.end());
  EXPECT_EQ(trace[end + 1].command, next->text);
}

class LongPauseTest : public ::testing::TestWithParam<Firmware> {};

TEST_P(LongPauseTest, DisarmedTheTimersHoldAnHourAndThePrintResumesInPlace) {
  const Firmware firmware = GetParam();
  const bool marlin = firmware == Firmware::marlin;
  auto result = run_long_pause(marlin ? "marlin" : "klipper", firmware, true, ResumeMode::normal);
  const auto& trace = result.run.trace;
  ASSERT_EQ(result.run.job.state, JobState::done) << result.run.job.message;
  EXPECT_TRUE(result.attention.empty()) << result.attention;
  ASSERT_EQ(result.pauses.size(), 1u);
  const std::vector<std::string> disarm =
      marlin ? std::vector<std::string>{"M86 S0", "M85 S0"}
             : std::vector<std::string>{"SET_IDLE_TIMEOUT TIMEOUT=86400"};
  EXPECT_EQ(result.pauses[0].timers_disarmed, disarm);
  for (const auto& event : result.run.events) EXPECT_NE(event.event, "idle_timeout");
  for (const auto& event : result.run.events) EXPECT_NE(event.event, "steppers_off");

  // Disarmed once parked, after M84 S0 (Marlin) and before the LCD message.
  const std::size_t m400 = index_of(trace, "M400");
  const std::size_t disarmed = index_of(trace, disarm.front(), m400);
  ASSERT_LT(disarmed, trace.size());
  EXPECT_EQ(trace[disarmed - 1].command, marlin ? "M84 S0" : "M104 S190");
  // Restored as the resume's last step, after the reheat.
  const std::string restore = marlin ? "M86 S300" : "SET_IDLE_TIMEOUT TIMEOUT=600";
  const std::size_t reheat = index_of(trace, "M109 S240", disarmed);
  const std::size_t restored = index_of(trace, restore, reheat);
  ASSERT_LT(restored, trace.size());
  check_resumed_in_place(result, restore);

  // The hour, held: every command the firmware ran while parked (the keep-awake ones) found the
  // bed at its target and the hotend at standby.
  const double parked_s = trace[disarmed].t_s;
  const double resumed_s = trace[reheat].t_s;
  EXPECT_GE((resumed_s - parked_s) / kTimeScale, kPause_s * 0.99);
  int keepalives = 0;
  for (std::size_t i = disarmed; i < reheat; ++i) {
    EXPECT_DOUBLE_EQ(trace[i].bed_target_c, kBedC) << trace[i].command;
    EXPECT_GE(trace[i].bed_c, kBedC - 10) << trace[i].command;  // bed_tolerance_c
    EXPECT_DOUBLE_EQ(trace[i].hotend_target_c, kStandbyC) << trace[i].command;
    EXPECT_GE(trace[i].hotend_c, kStandbyC - 10) << trace[i].command;
    keepalives += trace[i].command == (marlin ? "M105" : "G4 P1");
  }
  // Every 0.5 real s (fast_options), whatever the auto-report: 7 in 3.6 s, with slack.
  EXPECT_GE(keepalives, 4);
}

TEST_P(LongPauseTest, WithoutTheDisarmingTheTimerFiresAndAPlainResumeIsRefused) {
  const Firmware firmware = GetParam();
  const bool marlin = firmware == Firmware::marlin;
  const ResumeMode recovery = marlin ? ResumeMode::reheat : ResumeMode::rehome;
  auto result = run_long_pause(marlin ? "marlin-bare" : "klipper-bare", firmware, false, recovery);
  const auto& trace = result.run.trace;
  // The timer fired on the simulated printer...
  EXPECT_EQ(std::count_if(result.run.events.begin(), result.run.events.end(),
                          [](const auto& e) { return e.event == "idle_timeout"; }),
            1);
  // ... and the streamer said what happened and what to do.
  ASSERT_FALSE(result.attention.empty());
  EXPECT_NE(result.attention.find(marlin ? "it said \"Hotend Idle Timeout\""
                                         : "the head's position is lost"),
            std::string::npos)
      << result.attention;
  EXPECT_NE(result.attention.find(marlin ? "--reheat" : "--rehome"), std::string::npos);
  ASSERT_EQ(result.pauses.size(), 2u);  // the pause, then the same pause needing attention
  ASSERT_TRUE(result.pauses[1].attention);
  EXPECT_TRUE(result.pauses[1].attention->heaters_off);
  EXPECT_EQ(result.pauses[1].attention->position_lost, !marlin);
  EXPECT_TRUE(result.refused_plain);
  EXPECT_TRUE(std::any_of(result.messages.begin(), result.messages.end(),
                          [](const auto& m) { return m.rfind("not resuming", 0) == 0; }));
  if (!marlin) {
    EXPECT_TRUE(result.refused_reheat);
  }

  // Nothing moved between the refusals: the first command after the park's last is the
  // recovery (or the M114 that checks the park position), never the return over the part.
  ASSERT_EQ(result.run.job.state, JobState::done) << result.run.job.message;
  const std::size_t m400 = index_of(trace, "M400");
  const std::size_t bed_reheat = index_of(trace, "M190 S60", m400);
  ASSERT_LT(bed_reheat, trace.size());
  const std::size_t reheat = index_of(trace, "M109 S240", bed_reheat);
  EXPECT_EQ(reheat, bed_reheat + 1);
  if (!marlin) {
    const std::size_t homed = index_of(trace, "G28 X Y", m400);
    EXPECT_LT(homed, bed_reheat);
    EXPECT_EQ(trace[homed + 1].command, "SET_KINEMATIC_POSITION Z=20.9");
    EXPECT_EQ(trace[homed + 2].command, "G0 X0 Y200 F9000");
    EXPECT_EQ(trace[homed + 3].command, "M114");
  }
  // The bed had gone cold (the failure is real), and was reheated before the head came back.
  double coldest = kBedC;
  for (std::size_t i = m400; i < bed_reheat; ++i) coldest = std::min(coldest, trace[i].bed_c);
  EXPECT_LT(coldest, kBedC - 10);
  EXPECT_GE(trace[reheat].bed_c, kBedC - 1);
  // After the recovery the print still continues exactly in place.
  check_resumed_in_place(result, "G1 F1800");
}

INSTANTIATE_TEST_SUITE_P(Firmwares, LongPauseTest,
                         ::testing::Values(Firmware::marlin, Firmware::klipper),
                         [](const auto& param_info) {
                           return param_info.param == Firmware::marlin ? std::string("Marlin")
                                                                       : std::string("Klipper");
                         });

}  // namespace
}  // namespace zipfab::test
