// SimPrinter through a real pseudo terminal, talked to by a minimal raw-termios host.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "printer/line_protocol.hpp"
#include "printer/reply_parser.hpp"
#include "printer/sim/sim_printer.hpp"
#include "tests/link/sim_test_host.hpp"

namespace zipfab::printer::sim {
namespace {

using simtest::SimTestHost;
using Lines = std::vector<std::string>;

std::string framed(std::int64_t n, const std::string& cmd) {
  return LineProtocol::frame(n, cmd) + "\n";
}

std::filesystem::path temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("zipfab-sim-" + std::to_string(::getpid()) + "-" + info->name());
  std::filesystem::create_directories(dir);
  return dir;
}

// Waits (bounded) for a condition on the simulator's stats.
template <typename Pred>
bool wait_for(Pred pred, double timeout_s = 20) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

bool is_ok(const std::string& l) {
  return l.rfind("ok", 0) == 0;
}

TEST(SimPty, BannerAndACorrectLine) {
  SimPrinter sim(SimOptions{});
  sim.start();
  SimTestHost host(sim.slave_path());
  const auto banner = host.read_until_line("echo:Marlin 2.1.2");
  EXPECT_EQ(banner.front(), "start");
  host.write(framed(1, "G28"));
  const auto reply = host.read_until(is_ok);
  EXPECT_EQ(reply.back(), "ok");
  for (const auto& l : reply) EXPECT_TRUE(l == "ok" || l.rfind("echo:", 0) == 0) << l;
  sim.stop();
  ASSERT_EQ(sim.executed().size(), 1u);
  EXPECT_EQ(sim.executed()[0].command, "G28");
  EXPECT_FALSE(sim.running());
}

TEST(SimPty, BadChecksumErrorResendOkAndTheFlushOfLinesInFlight) {
  SimOptions o;
  o.baud = 0;  // all written bytes arrive together: the flush takes the lines behind the bad one
  SimPrinter sim(o);
  sim.start();
  SimTestHost host(sim.slave_path());
  host.read_until_line("start");
  host.drain(0.2);
  host.write("N1 G28*19\n" + framed(2, "G1 X2") + framed(3, "G1 X3"));
  EXPECT_EQ(host.read_until(is_ok),
            (Lines{"Error:checksum mismatch, Last Line: 0", "Resend: 1", "ok"}));
  // Whatever of N2/N3 was not flushed comes back as line-number errors, never as an ok alone.
  const auto more = host.drain(0.3);
  for (std::size_t i = 0; i < more.size(); i += 3) {
    ASSERT_LT(i + 2, more.size());
    EXPECT_EQ(more[i], "Error:Line Number is not Last Line Number+1, Last Line: 0");
    EXPECT_EQ(more[i + 1], "Resend: 1");
    EXPECT_EQ(more[i + 2], "ok");
  }
  EXPECT_TRUE(sim.executed().empty());
  const auto s = sim.stats();
  EXPECT_EQ(s.checksum_errors, 1);
  // Each of N2 and N3 was either flushed with the buffer or received whole and refused.
  EXPECT_EQ(s.lines_received, 1 + s.line_number_errors);
  EXPECT_EQ(s.unnumbered_lines, 0);
  // The host resends from 1; everything runs once, in order.
  host.write(framed(1, "G28") + framed(2, "G1 X2") + framed(3, "G1 X3"));
  host.read_until(is_ok);
  host.read_until(is_ok);
  host.read_until(is_ok);
  sim.stop();
  const auto done = sim.executed();
  ASSERT_EQ(done.size(), 3u);
  EXPECT_EQ(done[0].command, "G28");
  EXPECT_EQ(done[1].command, "G1 X2");
  EXPECT_EQ(done[2].command, "G1 X3");
  EXPECT_DOUBLE_EQ(done[2].x, 3);
}

TEST(SimPty, LineNumberGap) {
  SimPrinter sim(SimOptions{});
  sim.start();
  SimTestHost host(sim.slave_path());
  host.read_until_line("start");
  host.write(framed(1, "G28"));
  host.read_until(is_ok);
  host.write(framed(3, "G28"));
  EXPECT_EQ(
      host.read_until(is_ok),
      (Lines{"Error:Line Number is not Last Line Number+1, Last Line: 1", "Resend: 2", "ok"}));
  sim.stop();
  EXPECT_EQ(sim.stats().line_number_errors, 1);
}

TEST(SimPty, OverfillingTheReceiveBufferDropsBytesAndCountsThem) {
  SimOptions o;
  o.time_scale = 1;  // the dwell really takes its time: nothing is read while the queue is full
  o.rx_buffer_bytes = 128;
  o.bufsize = 4;
  SimPrinter sim(o);
  sim.start();
  SimTestHost host(sim.slave_path());
  host.read_until_line("start");
  host.write(framed(1, "G4 S30"));
  ASSERT_TRUE(wait_for([&] { return sim.stats().lines_received == 1; }));
  std::string burst;
  for (int n = 2; burst.size() < 300; ++n) burst += framed(n, "G1 X" + std::to_string(n));
  burst.resize(300);
  host.write(burst);
  ASSERT_TRUE(wait_for([&] {
    return sim.stats().bytes_received + sim.stats().rx_overflow_bytes >=
           static_cast<std::int64_t>(framed(1, "G4 S30").size() + 300);
  }));
  const auto s = sim.stats();
  EXPECT_GT(s.rx_overflow_bytes, 0);
  EXPECT_GE(s.rx_overflows, 1);
  // At most the ring (127) plus the three free queue slots' worth of lines got in.
  EXPECT_GE(s.rx_overflow_bytes, 300 - 127 - 3 * 20);
  sim.stop();
}

TEST(SimPty, M115Capabilities) {
  SimOptions o;
  o.advanced_ok = true;
  SimPrinter sim(o);
  sim.start();
  SimTestHost host(sim.slave_path());
  host.read_until_line("start");
  host.write(framed(1, "M115"));
  const auto lines = host.read_until(is_ok);
  sim.stop();
  std::map<std::string, bool> caps;
  bool firmware = false;
  for (const auto& l : lines) {
    const auto r = ReplyParser::parse(l);
    if (r.kind == ReplyKind::capability) caps[r.capability] = r.capability_enabled;
    if (r.kind == ReplyKind::firmware_info)
      firmware = r.firmware.at("FIRMWARE_NAME").find("Marlin") == 0;
  }
  EXPECT_TRUE(firmware);
  EXPECT_TRUE(caps.at("EMERGENCY_PARSER"));
  EXPECT_TRUE(caps.at("AUTOREPORT_TEMP"));
  EXPECT_TRUE(caps.at("HOST_ACTION_COMMANDS"));
  EXPECT_TRUE(caps.at("PROMPT_SUPPORT"));
  EXPECT_TRUE(caps.at("ADVANCED_OK"));
  EXPECT_EQ(caps.count("EXTENDED_M20"), 1u);
  EXPECT_EQ(ReplyParser::parse(lines.back()).ok_line, 1);
}

TEST(SimPty, M109WaitsWithBusyKeepalives) {
  SimOptions o;
  o.heat_time_scale = 0.01;
  o.hotend_tau_s = 12;
  SimPrinter sim(o);
  sim.start();
  SimTestHost host(sim.slave_path());
  host.read_until_line("start");
  host.write(framed(1, "M109 S210"));
  const auto lines = host.read_until(is_ok);
  sim.stop();
  int busy = 0, temps = 0;
  for (const auto& l : lines) {
    const auto r = ReplyParser::parse(l);
    busy += r.kind == ReplyKind::busy && r.busy == BusyKind::processing;
    temps += r.kind == ReplyKind::temperature;
  }
  const double wait_sim_s = 12 * std::log(185.0);
  EXPECT_EQ(busy, static_cast<int>(std::floor(wait_sim_s / 2)));
  EXPECT_EQ(temps, static_cast<int>(std::floor(wait_sim_s)) + 1);
  ASSERT_EQ(sim.executed().size(), 1u);
  EXPECT_GE(sim.executed()[0].hotend_c, 209.0);
}

TEST(SimPty, M0WaitsForM108) {
  SimPrinter sim(SimOptions{});
  sim.start();
  SimTestHost host(sim.slave_path());
  host.read_until_line("start");
  host.write(framed(1, "M0"));
  const auto waiting = host.read_until_line("echo:busy: paused for user");
  for (const auto& l : waiting) EXPECT_FALSE(is_ok(l)) << l;
  EXPECT_TRUE(sim.executed().empty());
  host.write(framed(2, "M108"));
  host.read_until(is_ok);
  host.read_until(is_ok);
  sim.stop();
  const auto done = sim.executed();
  ASSERT_EQ(done.size(), 2u);
  EXPECT_EQ(done[0].command, "M0");
  EXPECT_EQ(done[1].command, "M108");
}

TEST(SimPty, ResetAtLinePrintsStart) {
  SimOptions o;
  o.reset_at_line = 2;
  SimPrinter sim(o);
  sim.start();
  SimTestHost host(sim.slave_path());
  host.read_until_line("start");
  host.write(framed(1, "G1 X5"));
  host.read_until(is_ok);
  host.write(framed(2, "G1 X6"));
  const auto lines = host.read_until_line("start");
  EXPECT_EQ(lines.size(), 1u);  // no ok for line 2: the reset swallowed it
  host.write(framed(1, "M114"));
  const auto pos = host.read_until([](const std::string& l) { return l.rfind("X:", 0) == 0; });
  EXPECT_EQ(pos.back(), "X:0.00 Y:0.00 Z:0.00 E:0.00 Count X:0 Y:0 Z:0");
  sim.stop();
  EXPECT_EQ(sim.stats().resets, 1);
}

TEST(SimPty, DisconnectAtLineClosesThePty) {
  SimOptions o;
  o.disconnect_at_line = 2;
  SimPrinter sim(o);
  sim.start();
  SimTestHost host(sim.slave_path());
  host.read_until_line("start");
  host.write(framed(1, "G28"));
  host.read_until(is_ok);
  host.write(framed(2, "G28"));
  ASSERT_TRUE(wait_for([&] { return !sim.running(); }));
  host.drain(0.2);
  EXPECT_TRUE(host.at_eof());
  EXPECT_TRUE(sim.stats().disconnected);
}

TEST(SimPty, TraceFileAndLink) {
  const auto dir = temp_dir();
  SimOptions o;
  o.trace_path = (dir / "trace.jsonl").string();
  o.link_path = (dir / "printer").string();
  {
    SimPrinter sim(o);
    ASSERT_TRUE(std::filesystem::is_symlink(o.link_path));
    EXPECT_EQ(std::filesystem::read_symlink(o.link_path).string(), sim.slave_path());
    sim.start();
    SimTestHost host(o.link_path);  // through the link
    host.read_until_line("start");
    const char* cmds[] = {"G28",           "M140 S60",       "M104 S210",   "G92 E0",
                          "G1 Z0.3 F1200", "G1 X10 Y5 E0.5", "G1 X20 E1.0", "M107"};
    int n = 1;
    for (const char* c : cmds) {
      host.write(framed(n++, c));
      host.read_until(is_ok);
    }
    sim.stop();
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(o.link_path)));
  }
  const SimTrace trace = SimTrace::read(o.trace_path);
  ASSERT_EQ(trace.commands.size(), 8u);
  EXPECT_EQ(trace.commands[5].command, "G1 X10 Y5 E0.5");
  EXPECT_EQ(trace.commands[5].line_number, 6);
  EXPECT_DOUBLE_EQ(trace.commands[5].x, 10);
  EXPECT_DOUBLE_EQ(trace.commands[5].y, 5);
  EXPECT_DOUBLE_EQ(trace.commands[5].z, 0.3);
  EXPECT_DOUBLE_EQ(trace.commands[6].e, 1.0);
  EXPECT_DOUBLE_EQ(trace.commands[6].e_total, 1.0);
  EXPECT_DOUBLE_EQ(trace.commands[6].hotend_target_c, 210);
  EXPECT_DOUBLE_EQ(trace.commands[6].bed_target_c, 60);
  EXPECT_DOUBLE_EQ(trace.commands[6].feed_mm_min, 1200);
  for (std::size_t i = 0; i < trace.commands.size(); ++i)
    EXPECT_EQ(trace.commands[i].index, static_cast<std::int64_t>(i + 1));
  ASSERT_TRUE(trace.stats.has_value());
  EXPECT_EQ(trace.stats->lines_executed, 8);
  EXPECT_EQ(trace.stats->rx_overflows, 0);
  EXPECT_EQ(trace.stats->checksum_errors, 0);
  ASSERT_FALSE(trace.events.empty());
  EXPECT_EQ(trace.events.front().event, "boot");
  std::filesystem::remove_all(dir);
}

TEST(SimPty, LinkRefusesToReplaceARegularFile) {
  const auto dir = temp_dir();
  SimOptions o;
  o.link_path = (dir / "file").string();
  { std::ofstream(o.link_path) << "keep me"; }
  EXPECT_THROW(SimPrinter{o}, std::runtime_error);
  EXPECT_TRUE(std::filesystem::is_regular_file(o.link_path));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace zipfab::printer::sim
