// Printing on a firmware without Cap:AUTOREPORT_TEMP: the streamer asks M105 every
// printing_poll_s as an ordinary numbered line, so the temperatures shown stay live; with
// auto-report (M155) it asks nothing.
#include <gtest/gtest.h>

#include "tests/link/streamer_test_support.hpp"

namespace zipfab::test {
namespace {

struct PollRun {
  SimRun run;
  int m105_while_printing = 0;  // between the first and the last move of the file
};

PollRun poll_run(const std::string& name, bool autoreport, double poll_s) {
  GcodeShape shape;
  shape.commands = 160;
  shape.layers = 1;
  shape.feed_mm_min = 1800;  // 1 mm segments, 33 ms each: about 5 s of printing
  const auto gcode = make_gcode(test_dir("temperature-poll-" + name) / "part.gcode", shape);
  printer::sim::SimOptions sim;
  sim.autoreport_temp = autoreport;
  sim.baud = 115200;
  sim.time_scale = 1;
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  options.reply_timeout_s = 6;  // no silence probes: every M105 is a poll
  options.printing_poll_s = poll_s;
  PollRun out;
  out.run = stream_to_sim(sim, settings, options, gcode);
  std::size_t first = 0, last = 0;
  for (std::size_t i = 0; i < out.run.trace.size(); ++i)
    if (out.run.trace[i].command.rfind("G1 X", 0) == 0) {
      if (first == 0) first = i;
      last = i;
    }
  for (std::size_t i = first; i < last; ++i)
    if (out.run.trace[i].command == "M105") ++out.m105_while_printing;
  return out;
}

TEST(StreamerTemperaturePoll, WithoutAutoReportM105ComesEveryPollInterval) {
  const auto polled = poll_run("polled", false, 0.5);
  ASSERT_EQ(polled.run.job.state, printer::JobState::done) << polled.run.job.message;
  // About 5 s of moves at one M105 every 0.5 s.
  EXPECT_GE(polled.m105_while_printing, 7);
  EXPECT_LE(polled.m105_while_printing, 13);
  const auto silent = poll_run("never", false, 0);
  ASSERT_EQ(silent.run.job.state, printer::JobState::done) << silent.run.job.message;
  EXPECT_EQ(silent.m105_while_printing, 0);
}

TEST(StreamerTemperaturePoll, AutoReportNeedsNoPolls) {
  const auto reported = poll_run("auto-report", true, 0.5);
  ASSERT_EQ(reported.run.job.state, printer::JobState::done) << reported.run.job.message;
  EXPECT_EQ(reported.m105_while_printing, 0);
  bool m155 = false;
  for (const auto& entry : reported.run.trace) m155 |= entry.command.rfind("M155 S", 0) == 0;
  EXPECT_TRUE(m155);
}

}  // namespace
}  // namespace zipfab::test
