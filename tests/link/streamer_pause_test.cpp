// The host mesh pause, manual pause, cancel and the emergency parser, checked in the
// simulated printer's trace command by command.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/link/streamer_test_support.hpp"

namespace zipfab::test {
namespace {

using printer::JobState;
using printer::PauseReason;
using printer::sim::TraceEntry;

// Index in the trace of the first entry at or after `from` whose command is `command`.
std::size_t find_command(const std::vector<TraceEntry>& trace, const std::string& command,
                         std::size_t from = 0) {
  for (std::size_t i = from; i < trace.size(); ++i) {
    if (trace[i].command == command) return i;
  }
  return trace.size();
}

struct PauseRun {
  TestGcode gcode;
  SimRun run;
  std::vector<printer::PauseEvent> pauses;
};

PauseRun run_mesh_pause(bool relative_e, bool advanced_ok) {
  auto dir = test_dir(std::string("pause-") + (relative_e ? "rel" : "abs") +
                      (advanced_ok ? "-credit" : "-pp"));
  GcodeShape shape;
  shape.commands = 1200;
  shape.layers = 8;
  shape.pause_after_layer = 2;
  shape.relative_e = relative_e;
  PauseRun result;
  result.gcode = make_gcode(dir / "part.gcode", shape);
  printer::sim::SimOptions sim;
  sim.baud = 0;  // no byte pacing: these tests are about the sequences
  sim.advanced_ok = advanced_ok;
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  RecordingObserver observer;
  printer::Streamer* active = nullptr;
  observer.on_pause = [&](const printer::PauseEvent&) { active->resume(); };
  result.run = stream_to_sim(sim, settings, options, result.gcode, &observer,
                             [&](printer::Streamer& streamer) { active = &streamer; });
  // `during` runs on another thread: the pause comes long after it stored the pointer, but
  // make the dependency explicit for the reader.
  result.pauses = observer.pauses();
  return result;
}

void check_mesh_pause(const PauseRun& result, bool relative_e) {
  const auto& run = result.run;
  const auto& trace = run.trace;
  ASSERT_EQ(run.job.state, JobState::done) << run.job.message;
  ASSERT_EQ(result.pauses.size(), 1u);
  const auto& event = result.pauses.front();
  EXPECT_EQ(event.reason, PauseReason::mesh);
  EXPECT_EQ(event.layer, 2);
  EXPECT_DOUBLE_EQ(event.marker_z, 0.9);

  // The last file command before the marker, and where it left the machine.
  const FileCommand* last_before = nullptr;
  for (const auto& command : result.gcode.commands) {
    if (command.file_line < result.gcode.pause_file_line) last_before = &command;
  }
  ASSERT_NE(last_before, nullptr);
  // The test files have no M400 of their own: the first one is the pause's.
  std::size_t m400 = find_command(trace, "M400");
  ASSERT_LT(m400, trace.size());
  ASSERT_GT(m400, 0u);
  std::size_t p = m400 - 1;
  EXPECT_EQ(trace[p].command, last_before->text);
  const TraceEntry before = trace[p];
  EXPECT_NEAR(event.recorded.x, before.x, 0.006);
  EXPECT_NEAR(event.recorded.y, before.y, 0.006);
  EXPECT_NEAR(event.recorded.z, before.z, 0.006);
  EXPECT_EQ(event.recorded.relative_e, relative_e);
  EXPECT_DOUBLE_EQ(event.recorded.feed_mm_s, 1800.0 / 60.0);
  EXPECT_GE(event.recorded.z, 0.9 - 1e-9);

  // The pause, as the printer executed it.
  std::vector<std::string> expected_park = {"M400",         "M114",          "M83",
                                            "G1 E-2 F2100", "G1 Z20.9 F600", "G0 X0 Y200 F9000",
                                            "M104 S170",    "M84 S0"};
  for (std::size_t k = 0; k < expected_park.size(); ++k) {
    ASSERT_LT(p + 1 + k, trace.size());
    EXPECT_EQ(trace[p + 1 + k].command, expected_park[k]) << "park step " << k;
  }
  const TraceEntry& retract = trace[p + 4];
  EXPECT_NEAR(retract.e, before.e - 2.0, 1e-6);
  EXPECT_DOUBLE_EQ(retract.x, before.x);
  const TraceEntry& lift = trace[p + 5];
  EXPECT_NEAR(lift.z, before.z + 20.0, 1e-6);
  EXPECT_DOUBLE_EQ(lift.x, before.x);
  EXPECT_DOUBLE_EQ(lift.y, before.y);
  const TraceEntry& park = trace[p + 6];
  EXPECT_DOUBLE_EQ(park.x, 0.0);    // park_x
  EXPECT_DOUBLE_EQ(park.y, 200.0);  // park_y
  EXPECT_NEAR(park.z, before.z + 20.0, 1e-6);
  const TraceEntry& standby = trace[p + 7];
  EXPECT_DOUBLE_EQ(standby.hotend_target_c, 170.0);  // standby_temperature_c
  EXPECT_DOUBLE_EQ(standby.bed_target_c, before.bed_target_c);
  EXPECT_DOUBLE_EQ(standby.bed_target_c, 60.0);
  EXPECT_EQ(trace[p + 9].command.rfind("M117 ", 0), 0u);
  EXPECT_EQ(trace[p + 10].command.rfind("M300", 0), 0u);

  // The resume: reheat and wait, back over the part at the lifted Z, down, unretract, E.
  std::size_t r = find_command(trace, "M109 S210", p);
  ASSERT_LT(r + 6, trace.size());
  for (std::size_t i = p + 1; i < r; ++i) {
    EXPECT_DOUBLE_EQ(trace[i].bed_target_c, 60.0) << trace[i].command;  // bed kept hot
    EXPECT_FALSE(trace[i].line_number && *trace[i].line_number <= *before.line_number);
  }
  EXPECT_GE(trace[r].hotend_c, 209.0);
  const TraceEntry& back_xy = trace[r + 1];
  EXPECT_EQ(back_xy.command.rfind("G0 X", 0), 0u);
  EXPECT_NEAR(back_xy.x, before.x, 0.006);
  EXPECT_NEAR(back_xy.y, before.y, 0.006);
  EXPECT_NEAR(back_xy.z, before.z + 20.0, 1e-6);  // XY first, still lifted
  const TraceEntry& down = trace[r + 2];
  EXPECT_NEAR(down.z, before.z, 0.006);
  const TraceEntry& unretract = trace[r + 3];
  EXPECT_EQ(unretract.command, "G1 E2 F2100");
  EXPECT_NEAR(unretract.e, before.e, 0.006);
  std::size_t resume_end = r + 4;
  if (!relative_e) {
    EXPECT_EQ(trace[r + 4].command.rfind("G92 E", 0), 0u);
    EXPECT_NEAR(trace[r + 4].e, before.e, 0.006);
    EXPECT_EQ(trace[r + 5].command, "M82");
    EXPECT_FALSE(trace[r + 5].relative_e);
    resume_end = r + 6;
  } else {
    EXPECT_TRUE(trace[r + 3].relative_e);
  }
  EXPECT_EQ(trace[resume_end].command, "G1 F1800");
  EXPECT_DOUBLE_EQ(trace[resume_end].feed_mm_min, 1800.0);

  // The next file command continues with the same E bookkeeping.
  const TraceEntry& next = trace[resume_end + 1];
  const FileCommand* first_after = nullptr;
  for (const auto& command : result.gcode.commands) {
    if (command.file_line > result.gcode.pause_file_line) {
      first_after = &command;
      break;
    }
  }
  ASSERT_NE(first_after, nullptr);
  EXPECT_EQ(next.command, first_after->text);

  // Apart from the pause sequences, exactly the file's commands.
  std::vector<std::string> file_commands;
  for (const auto& entry : numbered_file_commands(trace)) file_commands.push_back(entry.command);
  // The park (with M117 and the beep), the M114 that checks the park before the resume, the
  // resume.
  std::size_t pause_commands = expected_park.size() + 2 + 1 + (resume_end - r + 1);
  ASSERT_EQ(file_commands.size(), result.gcode.commands.size() + pause_commands);
  std::vector<std::string> without_pause;
  for (std::size_t i = 0; i < trace.size(); ++i) {
    if (i > p && i <= resume_end) continue;
    if (trace[i].line_number && !is_handshake_command(trace[i].command)) {
      without_pause.push_back(trace[i].command);
    }
  }
  ASSERT_EQ(without_pause.size(), result.gcode.commands.size());
  for (std::size_t i = 0; i < without_pause.size(); ++i) {
    ASSERT_EQ(without_pause[i], result.gcode.commands[i].text) << i;
  }
}

TEST(StreamerPause, MeshPauseParksAndRestoresAbsoluteE) {
  auto result = run_mesh_pause(false, false);
  check_mesh_pause(result, false);
}

TEST(StreamerPause, MeshPauseParksAndRestoresRelativeE) {
  auto result = run_mesh_pause(true, true);
  check_mesh_pause(result, true);
}

TEST(StreamerPause, CancelWhilePausedRunsTheCancelSequence) {
  auto dir = test_dir("pause-cancel");
  GcodeShape shape;
  shape.commands = 600;
  shape.layers = 6;
  shape.pause_after_layer = 1;
  auto gcode = make_gcode(dir / "part.gcode", shape);
  printer::sim::SimOptions sim;
  sim.baud = 0;  // no byte pacing: these tests are about the sequences
  auto settings = profiles::Settings::defaults();
  RecordingObserver observer;
  printer::Streamer* active = nullptr;
  observer.on_pause = [&](const printer::PauseEvent&) { active->cancel(); };
  auto run = stream_to_sim(sim, settings, fast_options(settings), gcode, &observer,
                           [&](printer::Streamer& streamer) { active = &streamer; });
  EXPECT_EQ(run.job.state, JobState::cancelled) << run.job.message;
  std::vector<std::string> tail;
  for (std::size_t i = run.trace.size() - 8; i < run.trace.size(); ++i) {
    tail.push_back(run.trace[i].command);
  }
  // The profile's cancel_gcode with {park_x} {park_y} expanded.
  std::vector<std::string> expected = {"M104 S0", "M140 S0",          "M107", "G91", "G1 Z10 F600",
                                       "G90",     "G1 X0 Y200 F6000", "M84"};
  EXPECT_EQ(tail, expected);
  EXPECT_DOUBLE_EQ(run.trace.back().hotend_target_c, 0.0);
  EXPECT_DOUBLE_EQ(run.trace.back().bed_target_c, 0.0);
  // Nothing of the file after the pause was executed.
  const FileCommand* first_after = nullptr;
  for (const auto& command : gcode.commands) {
    if (command.file_line > gcode.pause_file_line) {
      first_after = &command;
      break;
    }
  }
  ASSERT_NE(first_after, nullptr);
  EXPECT_EQ(find_command(run.trace, first_after->text), run.trace.size());
  EXPECT_LT(run.job.last_acked_file_line, gcode.pause_file_line);
}

TEST(StreamerPause, ManualPauseAndResumeLoseNothing) {
  auto dir = test_dir("pause-manual");
  GcodeShape shape;
  shape.commands = 6000;
  auto gcode = make_gcode(dir / "part.gcode", shape);
  printer::sim::SimOptions sim;
  sim.baud = 0;  // no byte pacing: these tests are about the sequences
  sim.advanced_ok = true;
  auto settings = profiles::Settings::defaults();
  RecordingObserver observer;
  printer::Streamer* active = nullptr;
  observer.on_pause = [&](const printer::PauseEvent&) { active->resume(); };
  auto run = stream_to_sim(sim, settings, fast_options(settings), gcode, &observer,
                           [&](printer::Streamer& streamer) {
                             active = &streamer;
                             while (streamer.snapshot().commands_acked < 500) {
                               std::this_thread::sleep_for(std::chrono::milliseconds(2));
                             }
                             streamer.pause();
                           });
  ASSERT_EQ(run.job.state, JobState::done) << run.job.message;
  ASSERT_EQ(observer.pauses().size(), 1u);
  EXPECT_EQ(observer.pauses()[0].reason, PauseReason::operator_request);
  std::size_t m114 = find_command(run.trace, "M114");
  ASSERT_LT(m114, run.trace.size());
  EXPECT_EQ(run.trace[m114 - 1].command, "M400");
  std::size_t park = find_command(run.trace, "G0 X0 Y200 F9000", m114);
  ASSERT_LT(park, run.trace.size());
  // Every file command once, in order, around the pause.
  std::vector<std::string> file_commands;
  std::size_t resume_end = find_command(run.trace, "G1 F1800", park);
  for (std::size_t i = 0; i < run.trace.size(); ++i) {
    if (i >= m114 - 1 && i <= resume_end) continue;
    if (run.trace[i].line_number && !is_handshake_command(run.trace[i].command)) {
      file_commands.push_back(run.trace[i].command);
    }
  }
  ASSERT_EQ(file_commands.size(), gcode.commands.size());
  for (std::size_t i = 0; i < file_commands.size(); ++i) {
    ASSERT_EQ(file_commands[i], gcode.commands[i].text) << i;
  }
}

// A cancel during a heat wait: M108 breaks the wait only where the firmware has an emergency
// parser; otherwise it is never sent.
TEST(StreamerPause, CancelDuringHeatWaitSendsM108OnlyWithEmergencyParser) {
  for (bool emergency : {true, false}) {
    auto dir = test_dir(std::string("cancel-heat-") + (emergency ? "ep" : "noep"));
    GcodeShape shape;
    shape.commands = 400;
    auto gcode = make_gcode(dir / "part.gcode", shape);
    printer::sim::SimOptions sim;
    sim.baud = 0;  // no byte pacing: these tests are about the sequences
    sim.emergency_parser = emergency;
    sim.heat_time_scale = emergency ? 0.3 : 0.01;  // M190 from 25 °C: ~27 s vs. ~1 s
    auto settings = profiles::Settings::defaults();
    auto options = fast_options(settings);
    auto run =
        stream_to_sim(sim, settings, options, gcode, nullptr, [&](printer::Streamer& streamer) {
          while (streamer.snapshot().commands_acked < 3) {  // M190 next
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
          }
          // Let M190 go out; with the emergency parser it waits ~27 s.
          std::this_thread::sleep_for(std::chrono::milliseconds(200));
          streamer.cancel();
        });
    EXPECT_EQ(run.job.state, JobState::cancelled) << run.job.message;
    bool m108 = std::any_of(run.trace.begin(), run.trace.end(),
                            [](const TraceEntry& e) { return e.command == "M108"; });
    EXPECT_EQ(m108, emergency);
    EXPECT_EQ(run.trace.back().command, "M84");
    EXPECT_TRUE(run.firmware.capability("EMERGENCY_PARSER") == emergency);
  }
}

}  // namespace
}  // namespace zipfab::test

namespace zipfab::test {
namespace {

// An M0 of the file: the firmware says "busy: paused for user" (and opens a prompt where it
// has prompt support); resume() answers with M876 S0 for a prompt, M108 otherwise (both only
// because the firmware has the emergency parser), and the rest of the file follows.
TEST(StreamerPause, FileM0WaitsForResume) {
  for (bool prompts : {true, false}) {
    auto dir = test_dir(std::string("file-m0-") + (prompts ? "prompt" : "plain"));
    {
      std::ofstream out(dir / "m0.gcode");
      out << "G28\nG1 X10 Y10 F3000\nM0 Check the first line\nG1 X20 Y20\nG1 X30 Y30\n";
    }
    TestGcode gcode;
    gcode.path = dir / "m0.gcode";
    printer::sim::SimOptions sim;
    sim.baud = 0;
    sim.prompt_support = prompts;
    auto settings = profiles::Settings::defaults();
    RecordingObserver observer;
    auto run = stream_to_sim(
        sim, settings, fast_options(settings), gcode, &observer, [&](printer::Streamer& streamer) {
          for (int i = 0; i < 2000; ++i) {
            auto messages = observer.messages();
            bool waiting = std::any_of(messages.begin(), messages.end(), [](const std::string& m) {
              return m.find("waits for the user") != std::string::npos ||
                     m.find("printer asks") != std::string::npos;
            });
            if (waiting) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
          }
          streamer.resume();
        });
    ASSERT_EQ(run.job.state, printer::JobState::done) << run.job.message;
    std::vector<std::string> commands;
    for (const auto& entry : run.trace) {
      if (!is_handshake_command(entry.command)) commands.push_back(entry.command);
    }
    std::string answer = prompts ? "M876 S0" : "M108";
    EXPECT_EQ(std::count(commands.begin(), commands.end(), answer), 1)
        << ::testing::PrintToString(commands);
    EXPECT_EQ(commands.size(), 6u) << ::testing::PrintToString(commands);
    EXPECT_EQ(commands.back(), "G1 X30 Y30");
    const auto& trace = run.trace;
    auto unnumbered = std::find_if(trace.begin(), trace.end(),
                                   [](const TraceEntry& e) { return !e.line_number; });
    ASSERT_NE(unnumbered, trace.end());
    EXPECT_EQ(unnumbered->command, answer);  // sent without a line number
  }
}

// Waits (up to 20 s) until `ready` holds; false on timeout.
bool wait_until(const std::function<bool()>& ready) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!ready()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

TEST(StreamerPause, APrinterSilentWhileParkedKeepsTheMeshPauseAndItsResume) {
  auto dir = test_dir("pause-silent");
  GcodeShape shape;
  shape.commands = 600;
  shape.layers = 6;
  shape.pause_after_layer = 1;
  auto gcode = make_gcode(dir / "part.gcode", shape);
  auto settings = profiles::Settings::defaults();
  printer::sim::SimOptions sim;
  sim.baud = 0;
  sim.autoreport_temp = false;  // the paused streamer polls M105: a line that can go unanswered
  auto options = fast_options(settings);
  options.probe_attempts = 2;
  options.paused_poll_s = 0.2;
  options.resume_when_responding = false;  // as in zipfabd: only the operator resumes

  // A first print finds the line number of the first poll while parked.
  RecordingObserver first_observer;
  auto first = stream_to_sim(sim, settings, options, gcode, &first_observer,
                             [&](printer::Streamer& streamer) {
                               if (!wait_until([&] { return !first_observer.pauses().empty(); })) {
                                 ADD_FAILURE() << "no mesh pause";
                                 streamer.cancel();  // end the print so that the test ends
                                 return;
                               }
                               std::this_thread::sleep_for(std::chrono::milliseconds(600));
                               streamer.resume();
                             });
  ASSERT_EQ(first.job.state, JobState::done) << first.job.message;
  std::int64_t poll_line = -1;
  bool parked = false;
  for (const auto& entry : first.trace) {
    if (entry.command.rfind("M117", 0) == 0) parked = true;  // the park's LCD message
    if (parked && entry.command == "M105" && entry.line_number) {
      poll_line = *entry.line_number;
      break;
    }
  }
  ASSERT_GT(poll_line, 0);

  // The same print; the printer goes silent for 1.5 s at that poll.
  sim.stall_at_line = poll_line;
  sim.stall_s = 1.5;
  RecordingObserver observer;
  auto has_message = [&](const std::string& text) {
    for (const auto& message : observer.messages())
      if (message.find(text) != std::string::npos) return true;
    return false;
  };
  auto run =
      stream_to_sim(sim, settings, options, gcode, &observer, [&](printer::Streamer& streamer) {
        if (!wait_until([&] { return has_message("while paused"); }) ||
            !wait_until([&] { return has_message("still paused"); })) {
          ADD_FAILURE() << "the silence while parked was not reported as such";
          streamer.cancel();  // end the print so that the test ends
          return;
        }
        EXPECT_EQ(streamer.snapshot().state, JobState::paused);
        EXPECT_EQ(streamer.snapshot().pause_reason, PauseReason::mesh);
        streamer.resume();  // the operator's answer to the mesh pause
      });
  EXPECT_EQ(run.job.state, JobState::done) << run.job.message;
  // One pause for the operator: the mesh; the silence was only reported.
  ASSERT_EQ(observer.pauses().size(), 1u);
  EXPECT_EQ(observer.pauses()[0].reason, PauseReason::mesh);
  // Every file command ran, in order.
  std::size_t next = 0;
  for (const auto& entry : run.trace)
    if (next < gcode.commands.size() && entry.command == gcode.commands[next].text) ++next;
  EXPECT_EQ(next, gcode.commands.size());
}

}  // namespace
}  // namespace zipfab::test
