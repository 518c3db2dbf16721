// Printrun's printcore prints a file through the simulator: the simulator answers as hosts expect.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "printer/line_protocol.hpp"
#include "printer/sim/sim_printer.hpp"

namespace zipfab::printer::sim {
namespace {

// A small print: start sequence, five layers of short segments, end sequence, with comments
// and blank lines as slicers write them.
std::vector<std::string> test_gcode() {
  std::vector<std::string> g = {"; zipfab printcore test",
                                "G28 ; home",
                                "G90",
                                "M82",
                                "M104 S200",
                                "M140 S60",
                                "M190 S60",
                                "M109 S200",
                                "G92 E0",
                                ""};
  double e = 0;
  for (int layer = 0; layer < 5; ++layer) {
    g.push_back(";LAYER:" + std::to_string(layer));
    char buf[96];
    std::snprintf(buf, sizeof buf, "G1 Z%.2f F1200", 0.3 + 0.2 * layer);
    g.emplace_back(buf);
    for (int i = 0; i < 60; ++i) {
      const double a = i * 2 * std::numbers::pi / 60;
      const double x = 100 + 20 * std::cos(a), y = 100 + 20 * std::sin(a);
      e += 0.07;
      std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f E%.5f F1800", x, y, e);
      g.emplace_back(buf);
      if (i % 20 == 0) g.push_back("");
    }
  }
  for (const char* s : {"M107", "M104 S0", "M140 S0", "G1 Z10 F600 ; lift", "M84"}) g.push_back(s);
  return g;
}

struct Run {
  int status = -1;
  std::string output;
};

Run run_printcore(const std::string& port, const std::string& file) {
  const std::string cmd = "/usr/bin/python3 " ZIPFAB_SOURCE_DIR "/tests/link/printcore_print.py " +
                          port + " " + file + " 120 2>&1";
  Run r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) r.output += buf;
  const int status = ::pclose(p);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

SimStats print_and_compare(SimOptions o) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("zipfab-printcore-" + std::to_string(::getpid()) + "-" +
                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir);
  const auto file = (dir / "print.gcode").string();
  const auto gcode = test_gcode();
  {
    std::ofstream out(file);
    for (const auto& l : gcode) out << l << '\n';
  }
  std::vector<std::string> expected;
  for (const auto& l : gcode) {
    const auto p = LineProtocol::prepare(l);
    if (p.kind == LineKind::command) expected.push_back(p.text);
  }

  SimPrinter sim(o);
  sim.start();
  const Run r = run_printcore(sim.slave_path(), file);
  sim.stop();
  EXPECT_NE(r.status, 4) << "printrun is not importable by /usr/bin/python3:\n" << r.output;
  EXPECT_EQ(r.status, 0) << r.output;
  if (r.status != 0) return sim.stats();

  // printcore numbers the file's lines from 0 (after "N-1 M110"); its own M105 probes and
  // M110 resets are unnumbered or N-1. Every file line ran once, in order.
  std::vector<std::string> executed;
  std::int64_t next = 0;
  for (const auto& e : sim.executed()) {
    if (!e.line_number || *e.line_number < 0) continue;
    EXPECT_EQ(*e.line_number, next) << e.command;
    next = *e.line_number + 1;
    executed.push_back(e.command);
  }
  EXPECT_EQ(executed, expected);
  const auto ran = sim.executed();  // a copy: back() of the temporary would dangle
  EXPECT_FALSE(ran.empty());
  if (!ran.empty()) {
    EXPECT_DOUBLE_EQ(ran.back().z, 10);
    EXPECT_NEAR(ran.back().e_total, 5 * 60 * 0.07, 1e-6);
  }
  EXPECT_EQ(sim.stats().rx_overflows, 0);
  std::filesystem::remove_all(dir);
  return sim.stats();
}

TEST(SimPrintcore, PrintsAFileToTheEnd) {
  SimOptions o;
  o.baud = 115200;
  print_and_compare(o);
}

TEST(SimPrintcore, PrintsAFileToTheEndThroughCorruptedLines) {
  SimOptions o;
  o.baud = 115200;
  o.corrupt_rate = 0.05;
  o.seed = 3;
  const SimStats s = print_and_compare(o);
  EXPECT_GT(s.checksum_errors, 0);
  // Every corrupted line is refused (a corrupted "N-1 M110" loses its M110 and fails the
  // sequence check instead). Lines printcore had in flight beside it, such as its own M105
  // polls, come back as line-number errors too, so there can be more errors, never fewer.
  EXPECT_GE(s.checksum_errors + s.line_number_errors, s.corrupted_lines);
}

}  // namespace
}  // namespace zipfab::printer::sim
