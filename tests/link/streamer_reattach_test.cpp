// A host killed while the printer sits parked at a pause: a new Streamer on the same port
// continues the pause (restore_pause) without resetting the printer, or notices that it was
// reset. Checked in the simulated printer's trace; plus the per-ack progress hook.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "printer/gcode_format.hpp"
#include "tests/link/streamer_test_support.hpp"

namespace zipfab::test {
namespace {

using printer::JobState;
using printer::PauseReason;
using printer::sim::TraceEntry;

struct Ack {
  std::uint64_t file_line = 0;
  int layer = -1;
  std::uint64_t commands_acked = 0;
};

// Records pauses, states and acks; the main thread waits on them.
class ReattachObserver : public RecordingObserver {
 public:
  void on_acked(std::uint64_t file_line, int layer, std::uint64_t commands_acked) override {
    std::lock_guard lock(mutex_);
    acks_.push_back({file_line, layer, commands_acked});
  }
  void on_state(const printer::PrintJobState& state) override {
    {
      std::lock_guard lock(mutex_);
      states_.push_back(state.state);
    }
    changed_.notify_all();
  }
  std::vector<Ack> acks() const {
    std::lock_guard lock(mutex_);
    return acks_;
  }
  std::vector<JobState> states() const {
    std::lock_guard lock(mutex_);
    return states_;
  }
  // Waits (generously) until the last state reported is `state`.
  bool wait_for(JobState state, double timeout_s = 20) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                             [&] { return !states_.empty() && states_.back() == state; });
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Ack> acks_;
  std::vector<JobState> states_;
};

// Removes a test's directory at the end of the test.
struct DirCleanup {
  std::filesystem::path dir;
  ~DirCleanup() {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
};

// The value of the E word of a file command ("G1 X1 Y2 E3.25 F1800" -> 3.25).
std::optional<double> e_word(const std::string& command) {
  auto at = command.find(" E");
  if (at == std::string::npos) return std::nullopt;
  return std::strtod(command.c_str() + at + 2, nullptr);
}

std::vector<FileCommand> commands_between(const TestGcode& gcode, std::uint64_t after,
                                          std::uint64_t before) {
  std::vector<FileCommand> out;
  for (const auto& command : gcode.commands) {
    if (command.file_line > after && command.file_line < before) out.push_back(command);
  }
  return out;
}

TestGcode pause_gcode(const std::filesystem::path& dir, bool relative_e) {
  GcodeShape shape;
  shape.commands = 900;
  shape.layers = 6;
  shape.pause_after_layer = 2;  // "@pause mesh layer=2 z=0.900"
  shape.relative_e = relative_e;
  return make_gcode(dir / "part.gcode", shape);
}

// Host A: streams until the mesh pause, then stops like a killed host (nothing more is sent)
// and closes the port.
struct HostA {
  printer::PauseEvent pause;
  printer::PrintJobState job;
  std::vector<Ack> acks;
};

HostA run_host_a(const std::string& port, const profiles::Settings& settings,
                 const TestGcode& gcode) {
  HostA result;
  auto link = printer::Link::open(port, 115200);
  ReattachObserver observer;
  printer::Streamer streamer(*link, settings, fast_options(settings), &observer);
  observer.on_pause = [&](const printer::PauseEvent&) { streamer.detach(); };
  streamer.prepare(gcode.path);
  streamer.connect();
  result.job = streamer.run();
  EXPECT_EQ(observer.pauses().size(), 1u);
  if (!observer.pauses().empty()) result.pause = observer.pauses().front();
  result.acks = observer.acks();
  return result;
}

// Host B: a new streamer on the same port continues the journalled pause.
struct HostB {
  printer::PrintJobState job;
  printer::PrintJobState while_paused;
  std::vector<printer::PauseEvent> pauses;
  std::vector<Ack> acks;
  std::vector<JobState> states;
  bool saw_start = false;
  bool reached_paused = false;
};

HostB run_host_b(const std::string& port, const profiles::Settings& settings,
                 const TestGcode& gcode, const HostA& a, bool resume) {
  HostB result;
  auto link = printer::Link::open(port, 115200);
  ReattachObserver observer;
  printer::Streamer streamer(*link, settings, fast_options(settings), &observer);
  streamer.prepare(gcode.path);
  streamer.restore_pause(printer::ResumePoint{a.pause, a.job.commands_acked});
  EXPECT_EQ(streamer.snapshot().state, JobState::paused);
  streamer.connect();
  result.saw_start = streamer.firmware_announced_start();
  std::thread runner([&] { result.job = streamer.run(); });
  if (resume) {
    result.reached_paused = observer.wait_for(JobState::paused);
    result.while_paused = streamer.snapshot();
    if (result.reached_paused) streamer.resume();
  }
  runner.join();
  result.pauses = observer.pauses();
  result.acks = observer.acks();
  result.states = observer.states();
  return result;
}

void check_acks(const std::vector<Ack>& acks, const std::vector<FileCommand>& expected,
                std::uint64_t first_count) {
  ASSERT_EQ(acks.size(), expected.size());
  for (std::size_t i = 0; i < acks.size(); ++i) {
    ASSERT_EQ(acks[i].file_line, expected[i].file_line) << i;
    ASSERT_EQ(acks[i].layer, expected[i].layer) << i;
    ASSERT_EQ(acks[i].commands_acked, first_count + i) << i;
  }
}

void reattach_and_finish(bool relative_e) {
  auto dir = test_dir(std::string("reattach-") + (relative_e ? "rel" : "abs"));
  DirCleanup cleanup{dir};
  auto gcode = pause_gcode(dir, relative_e);
  ASSERT_GT(gcode.pause_file_line, 0u);
  printer::sim::SimOptions sim_options;
  sim_options.baud = 0;
  sim_options.advanced_ok = relative_e;  // one test per window mode
  printer::sim::SimPrinter sim(sim_options);
  sim.start();
  auto settings = profiles::Settings::defaults();

  HostA a = run_host_a(sim.slave_path(), settings, gcode);
  ASSERT_EQ(a.job.state, JobState::paused) << a.job.message;
  const std::size_t a_entries = sim.executed().size();
  const auto before = commands_between(gcode, 0, gcode.pause_file_line);
  const auto after = commands_between(gcode, gcode.pause_file_line, ~std::uint64_t{0});
  ASSERT_FALSE(before.empty());
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(a.pause.reason, PauseReason::mesh);
  EXPECT_EQ(a.pause.marker_file_line, gcode.pause_file_line);
  EXPECT_EQ(a.pause.last_acked_file_line, before.back().file_line);
  EXPECT_DOUBLE_EQ(a.pause.reheat_c, 210.0);
  EXPECT_FALSE(a.pause.relative_xyz);
  EXPECT_EQ(a.job.commands_acked, before.size());
  check_acks(a.acks, before, 1);

  HostB b = run_host_b(sim.slave_path(), settings, gcode, a, true);
  sim.stop();
  ASSERT_TRUE(b.reached_paused);
  ASSERT_EQ(b.job.state, JobState::done) << b.job.message;
  EXPECT_FALSE(b.saw_start);
  // The daemon sees a pause, as if it had just happened: paused, then resuming, printing, done.
  ASSERT_EQ(b.pauses.size(), 1u);
  EXPECT_EQ(b.pauses[0].reason, PauseReason::mesh);
  EXPECT_EQ(b.pauses[0].marker_file_line, gcode.pause_file_line);
  EXPECT_EQ(b.while_paused.pause_reason, PauseReason::mesh);
  EXPECT_EQ(b.while_paused.last_acked_file_line, a.pause.last_acked_file_line);
  EXPECT_EQ(b.while_paused.last_acked_layer, 2);
  EXPECT_EQ(b.while_paused.commands_acked, before.size());
  EXPECT_EQ(b.states, (std::vector<JobState>{JobState::paused, JobState::resuming,
                                             JobState::printing, JobState::done}));
  check_acks(b.acks, after, before.size() + 1);
  EXPECT_EQ(b.acks.back().file_line, b.job.last_acked_file_line);
  EXPECT_EQ(b.job.commands_acked, gcode.commands.size());

  // One boot, no reset: the printer kept its state across the two hosts.
  auto events = sim.events();
  EXPECT_EQ(
      std::count_if(events.begin(), events.end(), [](const auto& e) { return e.event == "boot"; }),
      1);
  EXPECT_EQ(sim.stats().resets, 0);
  for (const auto& event : events) EXPECT_NE(event.event, "reset");

  // The trace, command by command: the file before the pause (host A), the record and park
  // (host A), host B's M114, the resume sequence, the rest of the file (host B).
  const auto trace = sim.executed();
  std::vector<std::size_t> numbered;  // indices of the numbered, non-handshake commands
  for (std::size_t i = 0; i < trace.size(); ++i) {
    if (trace[i].line_number && !is_handshake_command(trace[i].command)) numbered.push_back(i);
  }
  std::size_t k = 0;
  auto next = [&]() -> const TraceEntry& {
    EXPECT_LT(k, numbered.size());
    return trace[numbered[std::min(k++, numbered.size() - 1)]];
  };
  for (const auto& command : before) ASSERT_EQ(next().command, command.text);
  const TraceEntry last_before = trace[numbered[k - 1]];
  EXPECT_EQ(next().command, "M400");
  EXPECT_EQ(next().command, "M114");
  for (const char* park :
       {"M83", "G1 E-2 F2100", "G1 Z20.9 F600", "G0 X0 Y200 F9000", "M104 S170", "M84 S0"}) {
    EXPECT_EQ(next().command, park);
  }
  EXPECT_EQ(next().command.rfind("M117 ", 0), 0u);
  const TraceEntry& beep = next();
  EXPECT_EQ(beep.command.rfind("M300", 0), 0u);
  EXPECT_LT(numbered[k - 1], a_entries);  // host A's last command
  const TraceEntry& verify = next();
  EXPECT_EQ(verify.command, "M114");
  EXPECT_GE(numbered[k - 1], a_entries);  // host B's first command
  EXPECT_EQ(next().command, "M114");      // the resume's own check of the park position
  const TraceEntry& reheat = next();
  EXPECT_EQ(reheat.command, "M109 S210");
  EXPECT_GE(reheat.hotend_c, 209.0);
  const TraceEntry& back_xy = next();
  EXPECT_EQ(back_xy.command.rfind("G0 X", 0), 0u);
  EXPECT_NEAR(back_xy.x, last_before.x, 0.006);
  EXPECT_NEAR(back_xy.y, last_before.y, 0.006);
  EXPECT_NEAR(back_xy.z, 20.9, 1e-6);  // XY first, still lifted
  const TraceEntry& down = next();
  EXPECT_EQ(down.command, "G1 Z0.9 F600");
  const TraceEntry& unretract = next();
  EXPECT_EQ(unretract.command, "G1 E2 F2100");
  EXPECT_TRUE(unretract.relative_e);
  const TraceEntry* restored = &unretract;
  auto last_e = e_word(before.back().text);
  ASSERT_TRUE(last_e);
  if (!relative_e) {
    const TraceEntry& g92 = next();
    // The recorded E, to the digits of the file's last extrusion.
    EXPECT_EQ(g92.command, "G92 E" + printer::format_e(*last_e));
    EXPECT_DOUBLE_EQ(a.pause.recorded.e, *last_e);
    EXPECT_NEAR(g92.e, *last_e, 1e-9);
    const TraceEntry& m82 = next();
    EXPECT_EQ(m82.command, "M82");
    EXPECT_FALSE(m82.relative_e);
    restored = &m82;
  }
  const TraceEntry& feed = next();
  EXPECT_EQ(feed.command, "G1 F1800");
  const std::size_t first_after_k = k;
  for (const auto& command : after) ASSERT_EQ(next().command, command.text);
  EXPECT_EQ(k, numbered.size());

  // E continues: the first extrusion after the pause pushes exactly its own amount.
  const TraceEntry& first_after = trace[numbered[first_after_k + 1]];  // after the Z move
  auto first_e = e_word(after[1].text);
  ASSERT_TRUE(first_e);
  EXPECT_EQ(first_after.relative_e, relative_e);
  EXPECT_EQ(restored->relative_e, relative_e);
  double pushed = first_after.e_total - feed.e_total;
  EXPECT_NEAR(pushed, relative_e ? *first_e : *first_e - *last_e, 1e-6);
  // And over the whole print: the file's filament, once (retract and unretract cancel out).
  double file_total = 0;
  for (const auto& command : gcode.commands) {
    if (command.text.rfind("G1 X", 0) != 0) continue;
    auto e = e_word(command.text);
    if (e) file_total = relative_e ? file_total + *e : *e;
  }
  EXPECT_NEAR(trace.back().e_total, file_total, 1e-6);
}

TEST(StreamerReattach, ResumesAfterHostRestartAbsoluteE) {
  reattach_and_finish(false);
}

TEST(StreamerReattach, ResumesAfterHostRestartRelativeE) {
  reattach_and_finish(true);
}

// The printer reset between the hosts (the simulator restarted on the same port): host B must
// not continue the print.
void reset_between_hosts(bool banner) {
  auto dir = test_dir(std::string("reattach-reset-") + (banner ? "start" : "silent"));
  DirCleanup cleanup{dir};
  auto gcode = pause_gcode(dir, false);
  auto settings = profiles::Settings::defaults();
  printer::sim::SimOptions sim_options;
  sim_options.baud = 0;
  sim_options.link_path = (dir / "printer").string();
  HostA a;
  {
    printer::sim::SimPrinter sim(sim_options);
    sim.start();
    a = run_host_a(sim_options.link_path, settings, gcode);
    sim.stop();
  }
  ASSERT_EQ(a.job.state, JobState::paused) << a.job.message;
  // Powered off and on: the new firmware knows nothing of the print (and, without a banner,
  // does not say so).
  sim_options.banner = banner;
  printer::sim::SimPrinter sim(sim_options);
  sim.start();
  HostB b = run_host_b(sim_options.link_path, settings, gcode, a, false);
  sim.stop();

  EXPECT_EQ(b.saw_start, banner);
  ASSERT_EQ(b.job.state, JobState::interrupted) << b.job.message;
  EXPECT_TRUE(b.pauses.empty());
  const std::string& message = b.job.message;
  if (banner) {
    EXPECT_NE(message.find("the printer was reset while paused (it announced a restart)"),
              std::string::npos)
        << message;
  } else {
    EXPECT_NE(message.find("is at X0.00 Y0.00 Z0.00, not at the park position X0.00 Y200.00 "
                           "Z20.90"),
              std::string::npos)
        << message;
  }
  EXPECT_NE(message.find("last acknowledged line " + std::to_string(a.pause.last_acked_file_line) +
                         " (layer 2)"),
            std::string::npos)
      << message;
  EXPECT_EQ(b.job.last_acked_file_line, a.pause.last_acked_file_line);
  // The new firmware got the handshake (and the position query), nothing else.
  std::vector<std::string> commands;
  for (const auto& entry : sim.executed()) {
    if (!is_handshake_command(entry.command)) commands.push_back(entry.command);
  }
  EXPECT_EQ(commands, banner ? std::vector<std::string>{} : std::vector<std::string>{"M114"});
}

TEST(StreamerReattach, ResetAnnouncedByStartInterrupts) {
  reset_between_hosts(true);
}

TEST(StreamerReattach, ResetWithoutBannerCaughtByPosition) {
  reset_between_hosts(false);
}

// A journal that does not fit the file is refused before anything is sent.
TEST(StreamerReattach, RestoreRefusesAPauseThatDoesNotFitTheFile) {
  auto dir = test_dir("reattach-mismatch");
  DirCleanup cleanup{dir};
  auto gcode = pause_gcode(dir, false);
  auto settings = profiles::Settings::defaults();
  printer::sim::SimPrinter sim(printer::sim::SimOptions{});
  auto link = printer::Link::open(sim.slave_path(), 115200);
  const auto before = commands_between(gcode, 0, gcode.pause_file_line);
  auto attempt = [&](const printer::PauseEvent& pause) -> std::string {
    printer::Streamer streamer(*link, settings, fast_options(settings));
    streamer.prepare(gcode.path);
    try {
      streamer.restore_pause(printer::ResumePoint{pause, 0});
    } catch (const InputError& error) {
      return error.what();
    }
    return "accepted";
  };
  printer::PauseEvent pause;
  pause.reason = PauseReason::mesh;
  pause.marker_file_line = gcode.pause_file_line - 1;  // a command line, not the marker
  pause.last_acked_file_line = before.back().file_line - 1;
  std::string line = gcode.path.string() + ":" + std::to_string(before.back().file_line) + ":";
  EXPECT_EQ(attempt(pause).rfind(line, 0), 0u) << attempt(pause);

  pause.marker_file_line = 1;  // the comment at the top, not an @pause line
  pause.last_acked_file_line = 0;
  EXPECT_EQ(attempt(pause).find(gcode.path.string() + ":1: not an '@pause mesh' line"), 0u)
      << attempt(pause);

  pause.marker_file_line = 100000;
  EXPECT_NE(attempt(pause).find(":100000: the pause's line is past the end"), std::string::npos)
      << attempt(pause);

  pause.reason = PauseReason::not_responding;
  EXPECT_NE(attempt(pause).find("only mesh, operator and stray-command pauses"), std::string::npos);

  pause.reason = PauseReason::mesh;
  pause.marker_file_line = gcode.pause_file_line;
  pause.last_acked_file_line = before.back().file_line;
  EXPECT_EQ(attempt(pause), "accepted");
}

// The progress hook: once per acknowledged line of the file, in order, also when the link
// corrupts lines and the firmware asks for them again.
TEST(StreamerReattach, OnAckedOncePerFileLineInOrder) {
  auto dir = test_dir("on-acked");
  DirCleanup cleanup{dir};
  GcodeShape shape;
  shape.commands = 1500;
  auto gcode = make_gcode(dir / "part.gcode", shape);
  printer::sim::SimOptions sim;
  sim.baud = 0;
  sim.advanced_ok = true;
  sim.corrupt_rate = 0.02;
  auto settings = profiles::Settings::defaults();
  ReattachObserver observer;
  auto run = stream_to_sim(sim, settings, fast_options(settings), gcode, &observer);
  ASSERT_EQ(run.job.state, JobState::done) << run.job.message;
  EXPECT_GT(run.job.resend_requests, 0u);
  EXPECT_GT(run.job.lines_resent, 0u);
  auto acks = observer.acks();
  check_acks(acks, gcode.commands, 1);
  ASSERT_FALSE(acks.empty());
  EXPECT_EQ(acks.back().file_line, run.job.last_acked_file_line);
  EXPECT_EQ(acks.back().commands_acked, run.job.commands_acked);
}

}  // namespace
}  // namespace zipfab::test
