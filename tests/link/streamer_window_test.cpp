// The streamer against the simulated printer with corrupted lines and lost oks, on a link paced
// at 115200 baud with Marlin 2's rule (an unnumbered line runs unchecked): every command of the
// file executed once, in order, by its number; every tail of a flushed line the firmware ran is
// reported as a stray; and the receive buffer never overflows.
#include <gtest/gtest.h>

#include "tests/link/streamer_test_support.hpp"

namespace zipfab::test {
namespace {

using printer::JobState;

struct WindowCase {
  const char* name;
  bool advanced_ok;
  printer::WindowMode window;
  long baud;
};

class StreamerWindowTest : public ::testing::TestWithParam<WindowCase> {};

TEST_P(StreamerWindowTest, TenThousandLinesWithFaultsExecuteExactlyOnceInOrder) {
  const auto& param = GetParam();
  auto dir = test_dir(std::string("window-") + param.name);
  GcodeShape shape;
  shape.commands = 10000;
  shape.layers = 20;
  auto gcode = make_gcode(dir / "part.gcode", shape);
  ASSERT_GE(gcode.commands.size(), 9900u);

  printer::sim::SimOptions sim;
  sim.advanced_ok = param.advanced_ok;
  sim.corrupt_rate = 0.02;
  sim.drop_ok_rate = 0.01;
  sim.seed = 7;
  sim.baud = param.baud;
  sim.serial_poll_s = 0.002;  // a main loop of 1-3 ms: a flush cuts the next line at any byte
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  options.window = param.window;
  options.stray_command = printer::StrayPolicy::warn;  // counted and checked below
  options.baud = param.baud > 0 ? param.baud : 115200;

  RecordingObserver observer;
  auto run = stream_to_sim(sim, settings, options, gcode, &observer);

  EXPECT_EQ(run.job.state, JobState::done) << run.job.message;
  EXPECT_EQ(run.credit, param.advanced_ok);
  // The faults really happened...
  EXPECT_GT(run.stats.corrupted_lines, 100);
  EXPECT_GT(run.stats.dropped_oks, 50);
  EXPECT_GT(run.job.resend_requests, 50u);
  // ... and the buffer never overflowed.
  EXPECT_EQ(run.stats.rx_overflows, 0);
  EXPECT_EQ(run.stats.rx_overflow_bytes, 0);

  // Exactly the file's commands, in order: none lost, none twice.
  auto executed = numbered_file_commands(run.trace);
  ASSERT_EQ(executed.size(), gcode.commands.size());
  for (std::size_t i = 0; i < executed.size(); ++i) {
    ASSERT_EQ(executed[i].command, gcode.commands[i].text) << "command " << i;
  }
  // Line numbers strictly increase: no line was executed twice under another number.
  for (std::size_t i = 1; i < executed.size(); ++i) {
    ASSERT_LT(*executed[i - 1].line_number, *executed[i].line_number);
  }
  // What a flush cut in half may reach the firmware unnumbered: in ping-pong never, in the
  // credit window rarely, and then the host says so (the ok of each, unless it was lost).
  std::size_t tails = 0, tail_commands = 0, lost = 0;
  for (const auto& entry : run.trace) {
    if (entry.line_number) continue;
    ++tails;
    if (is_real_command(entry.command)) ++tail_commands;
  }
  for (const auto& event : run.events) lost += event.event == "dropped_ok" && !event.line;
  const auto strays = observer.strays();
  EXPECT_EQ(strays.size() + lost, tails);
  std::size_t ran = 0;
  for (const auto& stray : strays) ran += stray.ran_command;
  EXPECT_LE(ran, tail_commands);
  EXPECT_GE(ran + lost, tail_commands);
  if (!param.advanced_ok) {
    EXPECT_EQ(tails, 0u);
  }
  EXPECT_EQ(run.job.commands_acked, gcode.commands.size());
  EXPECT_EQ(run.job.last_acked_file_line, gcode.commands.back().file_line);
  EXPECT_EQ(run.job.last_acked_command, "M84");
}

INSTANTIATE_TEST_SUITE_P(
    Modes, StreamerWindowTest,
    ::testing::Values(WindowCase{"ping_pong", false, printer::WindowMode::automatic, 115200},
                      // Forced: auto would fall back to ping-pong at the first error.
                      WindowCase{"credit", true, printer::WindowMode::credit, 115200}),
    [](const ::testing::TestParamInfo<WindowCase>& p) { return std::string(p.param.name); });

TEST(StreamerWindow, CreditWindowStaysWithinBufferAtLinkSpeed) {
  // No faults, a paced link and a slow firmware (motion takes time): the window must hold
  // the queue and the receive ring, never more.
  auto dir = test_dir("window-paced");
  GcodeShape shape;
  shape.commands = 3000;
  auto gcode = make_gcode(dir / "part.gcode", shape);
  printer::sim::SimOptions sim;
  sim.advanced_ok = true;
  sim.baud = 250000;
  sim.time_scale = 0.02;
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  options.reply_timeout_s = 2;
  options.baud = 250000;
  auto run = stream_to_sim(sim, settings, options, gcode);
  EXPECT_EQ(run.job.state, JobState::done) << run.job.message;
  EXPECT_TRUE(run.credit);
  EXPECT_EQ(run.stats.rx_overflows, 0);
  EXPECT_EQ(numbered_file_commands(run.trace).size(), gcode.commands.size());
  EXPECT_EQ(run.job.lines_resent, 0u);
}

}  // namespace
}  // namespace zipfab::test
