// How jobs end when the printer resets, disconnects, stalls, halts or keeps rejecting a line:
// the documented state (docs/protocol.md) and the exact last acknowledged line.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>

#include "printer/line_protocol.hpp"
#include "tests/link/streamer_test_support.hpp"

namespace zipfab::test {
namespace {

using printer::JobState;
using printer::PauseReason;
using printer::sim::TraceEntry;

// The last numbered file command the printer executed before event `name` (by trace time).
const TraceEntry* last_executed_before(const SimRun& run, const std::string& name) {
  auto event = std::find_if(run.events.begin(), run.events.end(),
                            [&](const auto& e) { return e.event == name; });
  if (event == run.events.end()) return nullptr;
  const TraceEntry* last = nullptr;
  for (const auto& entry : run.trace) {
    if (entry.t_s > event->t_s) break;
    if (entry.line_number && !is_handshake_command(entry.command)) last = &entry;
  }
  return last;
}

const FileCommand& file_command_for(const TestGcode& gcode, const TraceEntry& entry,
                                    const SimRun& run) {
  // The k-th numbered file command of the trace is the k-th command of the file (no resends
  // executed twice: checked by the window tests).
  std::size_t k = 0;
  for (const auto& e : run.trace) {
    if (!e.line_number || is_handshake_command(e.command)) continue;
    if (&e == &entry) break;
    ++k;
  }
  return gcode.commands.at(k);
}

struct FaultCase {
  const char* name;
  bool advanced_ok;
};

class StreamerFaultTest : public ::testing::TestWithParam<FaultCase> {
 protected:
  printer::sim::SimOptions sim_options() const {
    printer::sim::SimOptions sim;
    sim.advanced_ok = GetParam().advanced_ok;
    sim.baud = 0;
    return sim;
  }
  TestGcode gcode(const std::string& name, int commands = 3000) {
    GcodeShape shape;
    shape.commands = commands;
    return make_gcode(test_dir(name + "-" + GetParam().name) / "part.gcode", shape);
  }
};

TEST_P(StreamerFaultTest, ResetMidPrintInterruptsWithLastAcknowledgedLine) {
  auto file = gcode("reset");
  auto sim = sim_options();
  sim.reset_at_line = 1000;
  auto settings = profiles::Settings::defaults();
  auto run = stream_to_sim(sim, settings, fast_options(settings), file);
  EXPECT_EQ(run.job.state, JobState::interrupted);
  EXPECT_NE(run.job.message.find("restarted"), std::string::npos) << run.job.message;
  const auto* last = last_executed_before(run, "reset");
  ASSERT_NE(last, nullptr);
  // Line 1000 reset the printer; lines queued behind it were lost with the queue.
  EXPECT_LE(*last->line_number, 999);
  EXPECT_GE(*last->line_number, 999 - 4);
  const auto& expected = file_command_for(file, *last, run);
  EXPECT_EQ(run.job.last_acked_file_line, expected.file_line);
  EXPECT_EQ(run.job.last_acked_layer, expected.layer);
  EXPECT_EQ(run.job.last_acked_command, expected.text);
  EXPECT_NE(run.job.message.find("last acknowledged line " + std::to_string(expected.file_line)),
            std::string::npos)
      << run.job.message;
}

TEST_P(StreamerFaultTest, DisconnectInterruptsWithLastAcknowledgedLine) {
  auto file = gcode("disconnect");
  auto sim = sim_options();
  sim.disconnect_at_line = 1200;
  auto settings = profiles::Settings::defaults();
  auto run = stream_to_sim(sim, settings, fast_options(settings), file);
  EXPECT_EQ(run.job.state, JobState::interrupted);
  EXPECT_NE(run.job.message.find("disconnected"), std::string::npos) << run.job.message;
  const auto* last = last_executed_before(run, "disconnect");
  ASSERT_NE(last, nullptr);
  EXPECT_LE(*last->line_number, 1199);
  EXPECT_GE(*last->line_number, 1199 - 4);
  // A pulled cable loses the replies still in flight (seen in CI: the "ok" of the last
  // executed line never reached the host). So the host's last acknowledged line is one the
  // printer executed, among the last few before the disconnect, never one it did not execute.
  // The k-th numbered command the printer executed is the k-th command of the file.
  std::size_t executed = 0;
  for (const auto& entry : run.trace) {
    if (entry.line_number && !is_handshake_command(entry.command)) ++executed;
    if (&entry == last) break;
  }
  std::optional<std::size_t> acked;
  for (std::size_t k = 0; k < executed; ++k) {
    if (file.commands.at(k).file_line == run.job.last_acked_file_line) acked = k;
  }
  ASSERT_TRUE(acked.has_value()) << "last acknowledged file line " << run.job.last_acked_file_line
                                 << " was not executed before the disconnect";
  EXPECT_LE(executed - 1 - *acked, 4U);
  const auto& expected = file.commands.at(*acked);
  EXPECT_EQ(run.job.last_acked_command, expected.text);
  EXPECT_EQ(run.job.last_acked_layer, expected.layer);
}

TEST_P(StreamerFaultTest, StallPausesAsNotRespondingThenResumesWithNothingLost) {
  auto file = gcode("stall");
  auto sim = sim_options();
  sim.stall_at_line = 800;
  sim.stall_s = 2.5;
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  options.probe_attempts = 2;
  options.resume_when_responding = false;  // the operator resumes
  RecordingObserver observer;
  printer::Streamer* active = nullptr;
  printer::PrintJobState paused_state;
  std::mutex mutex;
  std::condition_variable paused;
  bool was_paused = false;
  observer.on_pause = [&](const printer::PauseEvent&) {
    std::lock_guard lock(mutex);
    if (was_paused) return;
    paused_state = active->snapshot();
    was_paused = true;
    paused.notify_all();
  };
  auto run =
      stream_to_sim(sim, settings, options, file, &observer, [&](printer::Streamer& streamer) {
        {
          std::lock_guard lock(mutex);
          active = &streamer;
        }
        std::unique_lock lock(mutex);
        paused.wait(lock, [&] { return was_paused; });
        lock.unlock();
        // Wait out the stall, then resume; on a slow machine the resume may come early and
        // the printer be declared silent again: resume again.
        std::this_thread::sleep_for(std::chrono::milliseconds(3000));
        streamer.resume();
        while (!printer::is_final(streamer.snapshot().state)) {
          if (streamer.snapshot().pause_reason == PauseReason::not_responding) {
            std::this_thread::sleep_for(std::chrono::milliseconds(500));
            streamer.resume();
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
      });
  ASSERT_TRUE(was_paused);
  ASSERT_FALSE(observer.pauses().empty());
  EXPECT_EQ(observer.pauses().front().reason, PauseReason::not_responding);
  EXPECT_EQ(paused_state.state, JobState::paused);
  EXPECT_EQ(paused_state.pause_reason, PauseReason::not_responding);
  EXPECT_NE(paused_state.message.find("not responding"), std::string::npos);
  // Line 800 was received and is held by the stalled firmware with what was queued before it.
  const auto* last = last_executed_before(run, "stall_begin");
  ASSERT_NE(last, nullptr);
  EXPECT_LE(*last->line_number, 799);
  EXPECT_GE(*last->line_number, 799 - 4);
  const auto& expected = file_command_for(file, *last, run);
  EXPECT_EQ(paused_state.last_acked_file_line, expected.file_line);
  EXPECT_EQ(paused_state.last_acked_command, expected.text);
  // After the resume: every command once, in order.
  EXPECT_EQ(run.job.state, JobState::done) << run.job.message;
  auto executed = numbered_file_commands(run.trace);
  ASSERT_EQ(executed.size(), file.commands.size());
  for (std::size_t i = 0; i < executed.size(); ++i) {
    ASSERT_EQ(executed[i].command, file.commands[i].text) << i;
  }
}

TEST_P(StreamerFaultTest, ThermalRunawayFailsWithLastAcknowledgedLine) {
  auto file = gcode("runaway", 20000);
  auto sim = sim_options();
  sim.thermal_runaway_at_s = 1.5;
  sim.baud = 250000;  // the file takes longer than 1.5 s
  auto settings = profiles::Settings::defaults();
  auto run = stream_to_sim(sim, settings, fast_options(settings), file);
  EXPECT_EQ(run.job.state, JobState::failed);
  EXPECT_NE(run.job.message.find("Thermal Runaway"), std::string::npos) << run.job.message;
  EXPECT_TRUE(run.stats.halted);
  const auto* last = last_executed_before(run, "thermal_runaway");
  ASSERT_NE(last, nullptr);
  const auto& expected = file_command_for(file, *last, run);
  EXPECT_EQ(run.job.last_acked_file_line, expected.file_line);
  EXPECT_EQ(run.job.last_acked_command, expected.text);
}

// Found by fuzz_streamer_replies: a firmware that offered ADVANCED_OK and then sent plain oks
// had every ok ignored, and every probe answered: the streamer probed for ever. Now three oks
// that no line in flight can own switch it to plain oks and one line at a time.
TEST(StreamerPlainOks, AFirmwareThatStopsNamingItsLinesFinishesThePrintInPingPong) {
  GcodeShape shape;
  shape.commands = 1500;
  auto file = make_gcode(test_dir("plain-oks") / "part.gcode", shape);
  printer::sim::SimOptions sim;
  sim.advanced_ok = true;
  sim.baud = 0;
  sim.plain_oks_from_line = 600;
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  options.window = printer::WindowMode::automatic;
  RecordingObserver observer;
  auto run = stream_to_sim(sim, settings, options, file, &observer);
  EXPECT_EQ(run.job.state, JobState::done) << run.job.message;
  EXPECT_FALSE(run.credit) << "the window fell back to ping-pong";
  const auto messages = observer.messages();
  EXPECT_EQ(std::count_if(messages.begin(), messages.end(),
                          [](const std::string& m) {
                            return m.find("oks stopped naming their lines") != std::string::npos;
                          }),
            1);
  EXPECT_EQ(run.job.commands_acked, file.commands.size());
  auto executed = numbered_file_commands(run.trace);
  ASSERT_EQ(executed.size(), file.commands.size());
  for (std::size_t i = 0; i < executed.size(); ++i)
    ASSERT_EQ(executed[i].command, file.commands[i].text) << i;
}

// Found by fuzz_streamer_replies: with oks lost and a firmware whose M105 ok carries no
// temperatures (Repetier's layout), each probe's ok acknowledged the one before it and the file
// never went on. Three such rounds and the lines in flight are taken as acknowledged: the line
// numbers make it safe (a line the firmware lacks, it asks for again).
TEST(StreamerLostOks, PlainOkProbesResyncAndEveryCommandRunsOnceInOrder) {
  for (const auto window : {printer::WindowMode::ping_pong, printer::WindowMode::credit}) {
    SCOPED_TRACE(window == printer::WindowMode::credit ? "credit" : "ping-pong");
    // Credit windows with plain oks stay one line behind after a lost ok, and each idle moment
    // costs a probe until three answered rounds resync them: fewer lines keep the test short.
    GcodeShape shape;
    shape.commands = window == printer::WindowMode::credit ? 300 : 1500;
    auto file = make_gcode(test_dir("lost-oks") / "part.gcode", shape);
    printer::sim::SimOptions sim;
    sim.baud = 0;
    sim.m105_separate_ok = true;
    sim.drop_ok_rate = 0.01;
    sim.seed = 11;
    auto settings = profiles::Settings::defaults();
    auto options = fast_options(settings);
    options.window = window;
    RecordingObserver observer;
    auto run = stream_to_sim(sim, settings, options, file, &observer);
    EXPECT_EQ(run.job.state, JobState::done) << run.job.message;
    EXPECT_GE(run.stats.dropped_oks, 2);
    const auto messages = observer.messages();
    EXPECT_GE(std::count_if(messages.begin(), messages.end(),
                            [](const std::string& m) {
                              return m.find("taken as acknowledged") != std::string::npos;
                            }),
              1);
    auto executed = numbered_file_commands(run.trace);
    ASSERT_EQ(executed.size(), file.commands.size());
    for (std::size_t i = 0; i < executed.size(); ++i)
      ASSERT_EQ(executed[i].command, file.commands[i].text) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, StreamerFaultTest,
                         ::testing::Values(FaultCase{"ping_pong", false},
                                           FaultCase{"credit", true}),
                         [](const ::testing::TestParamInfo<FaultCase>& p) {
                           return std::string(p.param.name);
                         });

TEST(StreamerFaults, LineRejectedTooOftenFailsWithClearMessage) {
  GcodeShape shape;
  shape.commands = 400;
  auto file = make_gcode(test_dir("repeat") / "part.gcode", shape);
  printer::sim::SimOptions sim;
  sim.baud = 0;
  sim.corrupt_rate = 0.6;
  sim.seed = 3;
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  options.max_resend_repeats = 4;
  auto run = stream_to_sim(sim, settings, options, file);
  EXPECT_EQ(run.job.state, JobState::failed);
  EXPECT_NE(run.job.message.find("times in a row"), std::string::npos) << run.job.message;
  EXPECT_NE(run.job.message.find("serial_baud"), std::string::npos) << run.job.message;
  // Nothing was executed twice or out of order before it gave up.
  auto executed = numbered_file_commands(run.trace);
  ASSERT_LE(executed.size(), file.commands.size());
  for (std::size_t i = 0; i < executed.size(); ++i) {
    ASSERT_EQ(executed[i].command, file.commands[i].text) << i;
  }
}

TEST(StreamerFaults, OverlongLineIsAnErrorBeforeAnythingIsSent) {
  auto dir = test_dir("overlong");
  {
    std::ofstream out(dir / "long.gcode");
    out << "G28\nG1 X1 Y1\n;LAYER:0\nM117 " << std::string(100, 'A') << "\nG1 X2\n";
  }
  printer::LineProtocol protocol(96);
  try {
    printer::GcodeSource::scan(dir / "long.gcode", protocol);
    FAIL() << "no error";
  } catch (const printer::LineTooLongError& error) {
    EXPECT_EQ(error.source_line(), 4u);
    std::string message = error.what();
    EXPECT_NE(message.find("long.gcode:4"), std::string::npos) << message;
    EXPECT_NE(message.find("max_line_bytes"), std::string::npos) << message;
  }
}

TEST(StreamerFaults, UnknownHostCommandIsAnErrorBeforeStreaming) {
  auto dir = test_dir("host-unknown");
  {
    std::ofstream out(dir / "host.gcode");
    out << "G28\n@wiggle now\nG1 X2\n";
  }
  printer::LineProtocol protocol(96);
  try {
    printer::GcodeSource::scan(dir / "host.gcode", protocol);
    FAIL() << "no error";
  } catch (const InputError& error) {
    std::string message = error.what();
    EXPECT_NE(message.find("host.gcode:2"), std::string::npos) << message;
    EXPECT_NE(message.find("@wiggle"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace zipfab::test
