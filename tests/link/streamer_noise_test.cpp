// A noisy line on a paced link, with Marlin 2's rule that an unnumbered line runs unchecked:
// the tail of a line its receive ring flushed can run as a command, out of order. The auto
// window falls back to ping-pong at the first line error, every stray acknowledgement is
// caught (and pauses the print when stray_command says so), and every file command runs once,
// in order, through its line number (docs/protocol.md, "Flushes and tails").
#include <gtest/gtest.h>

#include <atomic>
#include <future>

#include "tests/link/streamer_test_support.hpp"

namespace zipfab::test {
namespace {

using printer::JobState;
using printer::PauseReason;
using printer::StrayPolicy;
using printer::WindowMode;

struct NoiseCase {
  std::uint64_t seed = 7;
  WindowMode window = WindowMode::automatic;
  double corrupt_rate = 0.02;
  double drop_ok_rate = 0.002;
  int commands = 4000;
  StrayPolicy stray = StrayPolicy::pause;
  bool marlin1 = false;
  std::uint64_t clean_lines = 1000;
};

struct NoiseRun {
  TestGcode gcode;
  SimRun run;
  std::vector<printer::PauseEvent> pauses;
  std::vector<printer::StrayCommand> strays;
  std::vector<printer::WindowChange> windows;
};

// 115200 baud, 4 ms until a reply reaches the host, Marlin's 128-byte ring, 4 slots and 16
// planner blocks.
NoiseRun noisy_run(const std::string& name, const NoiseCase& c) {
  NoiseRun result;
  GcodeShape shape;
  shape.commands = c.commands;
  shape.layers = 8;
  shape.feed_mm_min = 300;  // 1 mm segments at 5 mm/s: 200 ms each on the printer
  result.gcode = make_gcode(test_dir("noise-" + name) / "part.gcode", shape);
  auto sim = printer::sim::SimOptions::usb_board();
  // ... here 10 ms, three times what the host needs to send one: the planner and the queue
  // fill as on a printing printer, and lines wait in the ring, where a flush cuts one at any
  // byte.
  sim.time_scale = 0.05;
  sim.corrupt_rate = c.corrupt_rate;
  sim.drop_ok_rate = c.drop_ok_rate;
  sim.seed = c.seed;
  sim.refuse_unnumbered_checksum = c.marlin1;
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  options.reply_timeout_s = 0.3;  // a lost ok in ping-pong costs this much
  options.window = c.window;
  options.stray_command = c.stray;
  options.credit_clean_lines = c.clean_lines;
  RecordingObserver observer;
  std::atomic<printer::Streamer*> active{nullptr};
  observer.on_pause = [&](const printer::PauseEvent&) {
    while (!active.load()) std::this_thread::yield();
    active.load()->resume();  // the operator looked at the part
  };
  result.run = stream_to_sim(sim, settings, options, result.gcode, &observer,
                             [&](printer::Streamer& streamer) { active = &streamer; });
  result.pauses = observer.pauses();
  result.strays = observer.strays();
  result.windows = observer.windows();
  return result;
}

struct Unnumbered {
  std::size_t lines = 0;     // executed without a line number (every one gets an ok)
  std::size_t commands = 0;  // of those, G/M/T commands: they moved, heated, extruded...
  std::size_t extruding_moves = 0;
  std::size_t oks_dropped = 0;  // the simulator's lost oks among them
};

Unnumbered unnumbered_of(const SimRun& run) {
  Unnumbered u;
  for (const auto& entry : run.trace) {
    if (entry.line_number || is_handshake_command(entry.command)) continue;
    ++u.lines;
    if (is_real_command(entry.command)) ++u.commands;
    if (entry.command.rfind("G1 ", 0) == 0 && entry.command.find('E') != std::string::npos)
      ++u.extruding_moves;
  }
  for (const auto& event : run.events) {
    if (event.event == "dropped_ok" && !event.line) ++u.oks_dropped;
  }
  return u;
}

// Every file command ran once, in order: the numbered commands hold the file's in order (with
// the park and resume sequences of pauses between them), and no number ran twice.
void expect_every_command_once_in_order(const TestGcode& gcode, const SimRun& run) {
  auto executed = numbered_file_commands(run.trace);
  std::size_t next = 0;
  for (std::size_t i = 0; i < executed.size(); ++i) {
    if (next < gcode.commands.size() && executed[i].command == gcode.commands[next].text) ++next;
    if (i > 0) {
      ASSERT_LT(*executed[i - 1].line_number, *executed[i].line_number) << executed[i].command;
    }
  }
  EXPECT_EQ(next, gcode.commands.size());
  EXPECT_EQ(run.job.commands_acked, gcode.commands.size());
}

void expect_every_command_once_in_order(const NoiseRun& r) {
  expect_every_command_once_in_order(r.gcode, r.run);
}

// Every ok of an unnumbered line that reached the host was reported, and the ones that ran a
// command are told from the ones the firmware answered "Unknown command".
void expect_every_stray_detected(const NoiseRun& r) {
  const auto u = unnumbered_of(r.run);
  EXPECT_EQ(r.strays.size() + u.oks_dropped, u.lines);
  EXPECT_EQ(r.run.job.stray_acks, r.strays.size());
  std::size_t ran = 0;
  for (const auto& stray : r.strays) ran += stray.ran_command ? 1 : 0;
  EXPECT_EQ(r.run.job.stray_commands, ran);
  EXPECT_LE(ran, u.commands);
  EXPECT_GE(ran + u.oks_dropped, u.commands);
}

TEST(StreamerNoise, AutoFallsBackToPingPongAtTheFirstErrorAndCatchesEveryStray) {
  // Three seeds at once: the link is paced, so the runs wait far more than they compute.
  std::vector<std::future<NoiseRun>> runs;
  for (std::uint64_t seed : {7, 8, 9}) {
    NoiseCase c;
    c.seed = seed;
    runs.push_back(std::async(std::launch::async,
                              [c, seed] { return noisy_run("auto-" + std::to_string(seed), c); }));
  }
  for (auto& future : runs) {
    const NoiseRun r = future.get();
    SCOPED_TRACE(r.gcode.path.string());
    EXPECT_EQ(r.run.job.state, JobState::done) << r.run.job.message;
    EXPECT_GT(r.run.stats.corrupted_lines, 40);
    EXPECT_EQ(r.run.stats.rx_overflows, 0);
    expect_every_command_once_in_order(r);
    expect_every_stray_detected(r);
    // One switch, at the first error: 1,000 clean lines never come at 2 % noise.
    ASSERT_EQ(r.windows.size(), 1u);
    EXPECT_FALSE(r.windows[0].credit);
    EXPECT_FALSE(r.run.job.credit_window);
    // Only the first error found several lines in flight: at most one tail of it ran.
    const auto u = unnumbered_of(r.run);
    EXPECT_LE(u.commands, 1u);
    EXPECT_LE(r.strays.size(), 1u);
    // A stray that ran a command parked the print (the observer resumed it).
    std::size_t stray_pauses = 0;
    for (const auto& pause : r.pauses) stray_pauses += pause.reason == PauseReason::stray_command;
    std::size_t pausing = 0;
    for (const auto& stray : r.strays) pausing += stray.pausing ? 1 : 0;
    EXPECT_EQ(stray_pauses, pausing);
    for (const auto& stray : r.strays) EXPECT_EQ(stray.pausing, stray.ran_command);
  }
}

TEST(StreamerNoise, ForcedCreditShowsTheHazardAndEveryStrayIsCaught) {
  // What the policy prevents: the credit window kept through the noise lets tails of flushed
  // lines run as commands. Each is caught (stray_command: warn, so the print goes on).
  NoiseCase c;
  c.window = WindowMode::credit;
  c.stray = StrayPolicy::warn;
  c.corrupt_rate = 0.04;
  const NoiseRun r = noisy_run("credit", c);
  EXPECT_EQ(r.run.job.state, JobState::done) << r.run.job.message;
  expect_every_command_once_in_order(r);
  expect_every_stray_detected(r);
  const auto u = unnumbered_of(r.run);
  EXPECT_GE(u.lines, 5u) << "the noise should have cut lines in the ring";
  EXPECT_TRUE(r.windows.empty());
  EXPECT_TRUE(r.pauses.empty());
  for (const auto& stray : r.strays) EXPECT_FALSE(stray.pausing);
}

TEST(StreamerNoise, PingPongAndMarlin1RunNoTail) {
  NoiseCase pong;
  pong.window = WindowMode::ping_pong;
  NoiseCase marlin1;
  marlin1.window = WindowMode::credit;
  marlin1.marlin1 = true;
  marlin1.stray = StrayPolicy::warn;
  auto a = std::async(std::launch::async, [&] { return noisy_run("ping-pong", pong); });
  auto b = std::async(std::launch::async, [&] { return noisy_run("marlin1", marlin1); });
  for (const NoiseRun& r : {a.get(), b.get()}) {
    SCOPED_TRACE(r.gcode.path.string());
    EXPECT_EQ(r.run.job.state, JobState::done) << r.run.job.message;
    expect_every_command_once_in_order(r);
    // Ping-pong never has a line behind a refused one; Marlin 1 refuses a tail's checksum.
    EXPECT_EQ(unnumbered_of(r.run).commands, 0u);
    expect_every_stray_detected(r);
  }
}

TEST(StreamerNoise, RareNoiseKeepsMostLinesInCredit) {
  // One bad line in 1,000: after each, 300 clean lines bring the credit window back.
  NoiseCase c;
  c.corrupt_rate = 0.001;
  c.drop_ok_rate = 0.0005;
  c.commands = 6000;
  c.clean_lines = 300;
  const NoiseRun r = noisy_run("rare", c);
  EXPECT_EQ(r.run.job.state, JobState::done) << r.run.job.message;
  expect_every_command_once_in_order(r);
  expect_every_stray_detected(r);
  ASSERT_GT(r.run.stats.corrupted_lines, 0);
  // Back and forth: a fall-back for every error met in credit, a return after each clean run.
  ASSERT_GE(r.windows.size(), 2u);
  for (std::size_t i = 0; i < r.windows.size(); ++i) {
    EXPECT_EQ(r.windows[i].credit, i % 2 == 1) << r.windows[i].reason;
  }
  EXPECT_GT(r.run.job.lines_sent_credit * 2, r.run.job.lines_sent)
      << r.run.job.lines_sent_credit << " of " << r.run.job.lines_sent;
}

struct StrayRun {
  TestGcode gcode;
  SimRun run;
  RecordingObserver observer;
};

// The hazard on cue: line 600's command runs once unnumbered (a flushed line's tail), then again
// as line 600.
void stray_on_cue(StrayRun& r, const std::string& name, StrayPolicy policy, bool marlin1) {
  GcodeShape shape;
  shape.commands = 3000;
  r.gcode = make_gcode(test_dir("stray-" + name) / "part.gcode", shape);
  printer::sim::SimOptions sim;
  sim.advanced_ok = true;
  sim.baud = 0;
  sim.stray_tail_at_line = 600;
  sim.refuse_unnumbered_checksum = marlin1;
  auto settings = profiles::Settings::defaults();
  auto options = fast_options(settings);
  options.stray_command = policy;
  std::atomic<printer::Streamer*> active{nullptr};
  r.observer.on_pause = [&](const printer::PauseEvent&) {
    while (!active.load()) std::this_thread::yield();
    active.load()->resume();
  };
  r.run = stream_to_sim(sim, settings, options, r.gcode, &r.observer,
                        [&](printer::Streamer& streamer) { active = &streamer; });
}

TEST(StreamerNoise, AStrayThatRanACommandParksThePrintUntilTheOperatorResumes) {
  StrayRun r;
  stray_on_cue(r, "pause", StrayPolicy::pause, false);
  EXPECT_EQ(r.run.job.state, JobState::done) << r.run.job.message;
  const auto strays = r.observer.strays();
  ASSERT_EQ(strays.size(), 1u);
  EXPECT_TRUE(strays[0].ran_command);
  EXPECT_TRUE(strays[0].pausing);
  EXPECT_EQ(strays[0].count, 1u);
  EXPECT_TRUE(strays[0].firmware_said.empty());
  EXPECT_EQ(strays[0].ok.rfind("ok P", 0), 0u) << strays[0].ok;
  EXPECT_FALSE(strays[0].lines_in_flight.empty());
  EXPECT_NE(strays[0].message.find("pausing"), std::string::npos) << strays[0].message;
  EXPECT_EQ(r.run.job.stray_acks, 1u);
  EXPECT_EQ(r.run.job.stray_commands, 1u);
  // One pause, for the stray, parked at the position the file had reached.
  const auto pauses = r.observer.pauses();
  ASSERT_EQ(pauses.size(), 1u);
  EXPECT_EQ(pauses[0].reason, PauseReason::stray_command);
  EXPECT_EQ(pauses[0].message, "Stray move: check part");
  // Ping-pong from the stray, credit again 1,000 clean lines later.
  const auto windows = r.observer.windows();
  ASSERT_EQ(windows.size(), 2u);
  EXPECT_FALSE(windows[0].credit);
  EXPECT_NE(windows[0].reason.find("stray"), std::string::npos) << windows[0].reason;
  EXPECT_TRUE(windows[1].credit);
  // The file ran once, in order, by number; the tail was line 600's command, unnumbered.
  expect_every_command_once_in_order(r.gcode, r.run);
  std::vector<std::string> tails;
  for (const auto& entry : r.run.trace)
    if (!entry.line_number) tails.push_back(entry.command);
  ASSERT_EQ(tails.size(), 1u);
  bool from_600 = false;
  for (const auto& entry : r.run.trace)
    if (entry.line_number == 600) from_600 = entry.command == tails[0];
  EXPECT_TRUE(from_600) << tails[0];
}

TEST(StreamerNoise, WarnReportsTheStrayAndPrintsOn) {
  StrayRun r;
  stray_on_cue(r, "warn", StrayPolicy::warn, false);
  EXPECT_EQ(r.run.job.state, JobState::done) << r.run.job.message;
  ASSERT_EQ(r.observer.strays().size(), 1u);
  EXPECT_FALSE(r.observer.strays()[0].pausing);
  EXPECT_TRUE(r.observer.pauses().empty());
  EXPECT_EQ(r.run.job.stray_commands, 1u);
}

TEST(StreamerNoise, Marlin1RefusesTheTailAndNothingRunsTwice) {
  StrayRun r;
  stray_on_cue(r, "marlin1", StrayPolicy::pause, true);
  EXPECT_EQ(r.run.job.state, JobState::done) << r.run.job.message;
  EXPECT_TRUE(r.observer.strays().empty());
  EXPECT_TRUE(r.observer.pauses().empty());
  EXPECT_EQ(r.run.stats.other_line_errors, 1);  // "No Line Number with checksum"
  EXPECT_GE(r.run.job.resend_requests, 1u);
  for (const auto& entry : r.run.trace) EXPECT_TRUE(entry.line_number) << entry.command;
  expect_every_command_once_in_order(r.gcode, r.run);
}

}  // namespace
}  // namespace zipfab::test
