// SimFirmware driven directly, with a fake clock: the Marlin behaviour, exactly and repeatably.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "printer/line_protocol.hpp"
#include "printer/reply_parser.hpp"
#include "printer/sim/sim_firmware.hpp"
#include "tests/link/sim_bench.hpp"

namespace zipfab::printer::sim {
namespace {

using Lines = std::vector<std::string>;

int count(const Lines& lines, const std::string& s) {
  int n = 0;
  for (const auto& l : lines) n += l == s;
  return n;
}

TEST(SimFirmware, BootBanner) {
  Bench b;
  ASSERT_GE(b.banner.size(), 2u);
  EXPECT_EQ(b.banner[0], "start");
  EXPECT_EQ(b.banner[1], "echo:Marlin 2.1.2");
  for (const auto& l : b.banner) EXPECT_EQ(l.substr(0, 5) == "echo:" || l == "start", true) << l;
}

TEST(SimFirmware, AcceptsACorrectLine) {
  Bench b;
  EXPECT_EQ(b.send(framed(1, "G28")), Lines{"ok"});
  ASSERT_EQ(b.entries.size(), 1u);
  EXPECT_EQ(b.entries[0].command, "G28");
  EXPECT_EQ(b.entries[0].line_number, 1);
  EXPECT_EQ(b.stats().lines_executed, 1);
}

TEST(SimFirmware, ChecksumMismatchIsErrorResendOk) {
  Bench b;
  EXPECT_EQ(b.send("N1 G28*19\n"),
            (Lines{"Error:checksum mismatch, Last Line: 0", "Resend: 1", "ok"}));
  EXPECT_TRUE(b.entries.empty());
  EXPECT_EQ(b.stats().checksum_errors, 1);
  EXPECT_EQ(b.stats().resends_requested, 1);
  EXPECT_EQ(b.send(framed(1, "G28")), Lines{"ok"});
}

TEST(SimFirmware, ErrorFlushesTheReceiveBufferAndLinesInFlightComeBackAsLineNumberErrors) {
  Bench b;
  EXPECT_EQ(b.send(framed(1, "G28")), Lines{"ok"});
  // N2 is bad; N3 and N4 are already in the RX buffer: the flush throws them away unanswered.
  const std::string in_buffer = framed(3, "G1 X3") + framed(4, "G1 X4");
  EXPECT_EQ(b.send("N2 G1 X2*0\n" + in_buffer),
            (Lines{"Error:checksum mismatch, Last Line: 1", "Resend: 2", "ok"}));
  EXPECT_EQ(b.stats().flushed_bytes, static_cast<std::int64_t>(in_buffer.size()));
  // N5 was still on the wire: it arrives after the flush and gets its own error.
  EXPECT_EQ(
      b.send(framed(5, "G1 X5")),
      (Lines{"Error:Line Number is not Last Line Number+1, Last Line: 1", "Resend: 2", "ok"}));
  // The host resends from 2: all is well again, in order.
  EXPECT_EQ(
      b.send(framed(2, "G1 X2") + framed(3, "G1 X3") + framed(4, "G1 X4") + framed(5, "G1 X5")),
      (Lines{"ok", "ok", "ok", "ok"}));
  ASSERT_EQ(b.entries.size(), 5u);
  for (int i = 1; i < 5; ++i) {
    EXPECT_EQ(b.entries[i].command, "G1 X" + std::to_string(i + 1));
    EXPECT_DOUBLE_EQ(b.entries[i].x, i + 1);
  }
  EXPECT_EQ(b.stats().line_number_errors, 1);
  EXPECT_EQ(b.stats().resends_requested, 2);
}

TEST(SimFirmware, LineNumberGap) {
  Bench b;
  b.send(framed(1, "G28"));
  EXPECT_EQ(
      b.send(framed(3, "G28")),
      (Lines{"Error:Line Number is not Last Line Number+1, Last Line: 1", "Resend: 2", "ok"}));
  // A repeated (old) line number is an error too.
  EXPECT_EQ(
      b.send(framed(1, "G28")),
      (Lines{"Error:Line Number is not Last Line Number+1, Last Line: 1", "Resend: 2", "ok"}));
}

TEST(SimFirmware, NumberWithoutChecksum) {
  Bench b;
  EXPECT_EQ(b.send("N1 G28\n"),
            (Lines{"Error:No Checksum with line number, Last Line: 0", "Resend: 1", "ok"}));
}

TEST(SimFirmware, UnnumberedLinesAreAcceptedWithoutChecks) {
  Bench b;
  EXPECT_EQ(b.send("G28\n"), Lines{"ok"});
  EXPECT_EQ(b.send("G1 X1 ; a comment\n"), Lines{"ok"});
  EXPECT_EQ(b.send("\n\n  \n"), Lines{});  // empty lines get no reply
  ASSERT_EQ(b.entries.size(), 2u);
  EXPECT_EQ(b.entries[1].command, "G1 X1");
  EXPECT_FALSE(b.entries[1].line_number.has_value());
  EXPECT_EQ(b.stats().unnumbered_lines, 2);
}

TEST(SimFirmware, M110SetsTheLineNumber) {
  Bench b;
  EXPECT_EQ(b.send("N0 M110 N0*125\n"), Lines{"ok"});
  EXPECT_EQ(b.send(framed(1, "G28")), Lines{"ok"});
  // Printrun's reset: "N-1 M110" - the next line is N0.
  EXPECT_EQ(b.send("N-1 M110*15\n"), Lines{"ok"});
  EXPECT_EQ(b.send(framed(0, "G28")), Lines{"ok"});
  // The N parameter wins over the line's own number.
  EXPECT_EQ(b.send(framed(7, "M110 N100")), Lines{"ok"});
  EXPECT_EQ(b.send(framed(101, "G28")), Lines{"ok"});
}

TEST(SimFirmware, TooLongLineIsCutAndLosesItsChecksum) {
  Bench b;
  // Marlin keeps MAX_CMD_SIZE - 1 = 95 characters; the "*<checksum>" at the end is cut off.
  const std::string cmd = "M117 " + std::string(100, 'x');
  EXPECT_EQ(b.send(framed(1, cmd)),
            (Lines{"Error:No Checksum with line number, Last Line: 0", "Resend: 1", "ok"}));
  // Cut inside the checksum digits: a wrong checksum instead.
  std::string almost = "M117 ";
  std::string line;
  do {
    almost += 'y';
    line = LineProtocol::frame(1, almost);
  } while (!(line.size() > 95 && line.rfind('*') < 94));
  EXPECT_EQ(b.send(line + "\n"),
            (Lines{"Error:checksum mismatch, Last Line: 0", "Resend: 1", "ok"}));
}

TEST(SimFirmware, RxBufferDropsBytesWhenTheQueueIsFull) {
  SimOptions o;
  o.time_scale = 1;
  o.rx_buffer_bytes = 128;
  o.bufsize = 4;
  Bench b(o);
  EXPECT_EQ(b.send(framed(1, "G4 S10")), Lines{});  // dwelling: its slot stays taken
  std::string burst;
  for (int n = 2; burst.size() < 300; ++n) burst += framed(n, "G1 X" + std::to_string(n));
  burst.resize(300);
  b.send(burst);
  // The ring holds 127 bytes (RX_BUFFER_SIZE - 1); the rest of the burst is dropped.
  EXPECT_EQ(b.stats().rx_overflow_bytes, 300 - 127);
  EXPECT_EQ(b.stats().rx_overflows, 1);
  EXPECT_EQ(b.stats().bytes_received, static_cast<std::int64_t>(framed(1, "G4 S10").size()) + 127);
  // When the dwell ends the queued lines run; the line cut by the overflow is an error.
  const auto after = b.advance_to(11);
  EXPECT_GE(count(after, "ok"), 4);
  bool error = false;
  for (const auto& l : after) error |= l.rfind("Error:", 0) == 0;
  EXPECT_FALSE(error);  // the cut line is still incomplete: no newline has arrived for it
  const auto more = b.send(framed(99, "G28"));
  ASSERT_FALSE(more.empty());
  EXPECT_EQ(more[0].rfind("Error:", 0), 0u) << more[0];
}

TEST(SimFirmware, HeatingWaitPrintsTemperaturesAndKeepalives) {
  SimOptions o;
  o.heat_time_scale = 0.01;
  o.hotend_tau_s = 12;
  Bench b(o);
  const auto first = b.send(framed(1, "M109 S210"));
  ASSERT_EQ(first.size(), 1u);  // the first temperature report, at once
  EXPECT_EQ(first[0].substr(0, 3), " T:");
  const auto rest = b.advance_to(5);
  // Simulated time to come within 1 degree of 210 from 25 with tau 12 s:
  const double wait_sim_s = 12 * std::log((210.0 - 25.0) / 1.0);
  int keepalives = 0, reports = 1;
  for (const auto& l : rest) {
    keepalives += l == "echo:busy: processing";
    reports += l.substr(0, 3) == " T:";
  }
  EXPECT_EQ(keepalives, static_cast<int>(std::floor(wait_sim_s / 2.0)));
  EXPECT_EQ(reports, static_cast<int>(std::floor(wait_sim_s)) + 1);
  EXPECT_EQ(rest.back(), "ok");
  ASSERT_EQ(b.entries.size(), 1u);
  EXPECT_GE(b.entries[0].hotend_c, 209.0);
  EXPECT_DOUBLE_EQ(b.entries[0].hotend_target_c, 210.0);
  // Every report parses as a temperature report with the target.
  for (const auto& l : rest) {
    if (l.substr(0, 3) != " T:") continue;
    const auto r = ReplyParser::parse(l);
    ASSERT_EQ(r.kind, ReplyKind::temperature) << l;
    EXPECT_DOUBLE_EQ(*r.temperatures->hotend()->target_c, 210.0);
  }
}

TEST(SimFirmware, DwellKeepalives) {
  SimOptions o;
  o.time_scale = 0.01;
  Bench b(o);
  EXPECT_EQ(b.send(framed(1, "G4 S5")), Lines{});
  EXPECT_EQ(b.advance_to(1),
            (Lines{"echo:busy: processing", "echo:busy: processing", "ok"}));  // at 2 s and 4 s
}

TEST(SimFirmware, FullPlannerDelaysTheOk) {
  SimOptions o;
  o.time_scale = 1;
  o.planner_blocks = 2;  // room for one move
  Bench b(o);
  EXPECT_EQ(b.send(framed(1, "G1 X100 F600")), Lines{"ok"});  // 10 s of motion, planned
  EXPECT_EQ(b.send(framed(2, "G1 X0")), Lines{});             // waits for the slot
  EXPECT_EQ(b.advance_to(9.9), Lines(4, "echo:busy: processing"));
  EXPECT_EQ(b.advance_to(10.1), Lines{"ok"});
  EXPECT_NEAR(b.stats().sim_motion_s, 20.0, 1e-9);
}

TEST(SimFirmware, M0WaitsForM108ThroughTheEmergencyParser) {
  Bench b;
  EXPECT_EQ(b.send(framed(1, "M0 Place the mesh")),
            (Lines{"echo:Place the mesh", "//action:prompt_end", "//action:prompt_begin M0 Stop",
                   "//action:prompt_button Continue", "//action:prompt_show"}));
  EXPECT_EQ(b.advance_to(5), Lines(2, "echo:busy: paused for user"));
  // A numbered M108 works: the emergency parser skips the N word.
  EXPECT_EQ(b.send(framed(2, "M108")), (Lines{"//action:prompt_end", "ok", "ok"}));
  ASSERT_EQ(b.entries.size(), 2u);
  EXPECT_EQ(b.entries[0].command, "M0 Place the mesh");
}

TEST(SimFirmware, M876ReleasesAPromptWait) {
  Bench b;
  b.send(framed(1, "M1"));
  EXPECT_EQ(b.send(framed(2, "M876 S0")), (Lines{"//action:prompt_end", "ok", "ok"}));
}

TEST(SimFirmware, WithoutEmergencyParserOnlyAnUnnumberedM108ReleasesM0) {
  SimOptions o;
  o.emergency_parser = false;
  Bench b(o);
  b.send(framed(1, "M0"));
  EXPECT_EQ(b.send(framed(2, "M108")), Lines{});  // queued behind M0, acted on never early
  EXPECT_EQ(b.advance_to(3), Lines{"echo:busy: paused for user"});
  EXPECT_EQ(b.send("M108\n"), (Lines{"//action:prompt_end", "ok", "ok", "ok"}));
}

TEST(SimFirmware, M112KillsAtOnce) {
  SimOptions o;
  o.heat_time_scale = 1;
  Bench b(o);
  b.send(framed(1, "M109 S200"));  // blocking for minutes
  const auto r = b.send("M112\n");
  EXPECT_EQ(r.back(), "Error:Printer halted. kill() called!");
  EXPECT_TRUE(b.stats().halted);
  EXPECT_EQ(b.send(framed(2, "G28")), Lines{"Error:Printer halted. kill() called!"});
}

TEST(SimFirmware, ResetAtLinePrintsStartAndForgets) {
  SimOptions o;
  o.reset_at_line = 3;
  Bench b(o);
  EXPECT_EQ(b.send(framed(1, "G1 X5") + framed(2, "M104 S200")), (Lines{"ok", "ok"}));
  const auto r = b.send(framed(3, "G1 X6"));
  ASSERT_FALSE(r.empty());
  EXPECT_EQ(r[0], "start");
  EXPECT_EQ(r, b.banner);
  EXPECT_EQ(b.stats().resets, 1);
  // Line numbering restarted at 0.
  EXPECT_EQ(
      b.send(framed(4, "G28")),
      (Lines{"Error:Line Number is not Last Line Number+1, Last Line: 0", "Resend: 1", "ok"}));
  EXPECT_EQ(b.send(framed(1, "M114")),
            (Lines{"X:0.00 Y:0.00 Z:0.00 E:0.00 Count X:0 Y:0 Z:0", "ok"}));
  ASSERT_FALSE(b.events.empty());
  EXPECT_EQ(b.events.back().event, "reset");
  EXPECT_EQ(b.events.back().line, 3);
}

TEST(SimFirmware, DisconnectAtLine) {
  SimOptions o;
  o.disconnect_at_line = 2;
  Bench b(o);
  EXPECT_EQ(b.send(framed(1, "G28")), Lines{"ok"});
  EXPECT_EQ(b.send(framed(2, "G28")), Lines{});
  EXPECT_TRUE(b.fw().disconnect_requested());
  EXPECT_TRUE(b.stats().disconnected);
}

TEST(SimFirmware, StallAtLine) {
  SimOptions o;
  o.stall_at_line = 2;
  o.stall_s = 3;
  Bench b(o);
  EXPECT_EQ(b.send(framed(1, "G28")), Lines{"ok"});
  EXPECT_EQ(b.send(framed(2, "G1 X1")), Lines{});
  EXPECT_EQ(b.send(framed(3, "G1 X2")), Lines{});
  EXPECT_EQ(b.advance_to(2.9), Lines{});
  EXPECT_EQ(b.advance_to(3.1), (Lines{"ok", "ok"}));
}

TEST(SimFirmware, ThermalRunawayHaltsAndOnlyAnswersWithTheHaltedError) {
  SimOptions o;
  o.thermal_runaway_at_s = 1.0;
  Bench b(o);
  EXPECT_EQ(b.send(framed(1, "M104 S200")), Lines{"ok"});
  EXPECT_EQ(b.advance_to(1.5), (Lines{"Error:Thermal Runaway, system stopped! Heater_ID: 0",
                                      "Error:Printer halted. kill() called!"}));
  EXPECT_EQ(b.send(framed(2, "M105")), Lines{"Error:Printer halted. kill() called!"});
  EXPECT_TRUE(b.stats().halted);
  const auto runaway = ReplyParser::parse("Error:Thermal Runaway, system stopped! Heater_ID: 0");
  EXPECT_EQ(runaway.error, ErrorKind::thermal_runaway);
}

TEST(SimFirmware, CorruptRateOneCorruptsEveryNumberedLine) {
  SimOptions o;
  o.corrupt_rate = 1.0;
  o.seed = 42;
  Bench b(o);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(b.send(framed(1, "G1 X10 Y20 E0.5")),
              (Lines{"Error:checksum mismatch, Last Line: 0", "Resend: 1", "ok"}));
  }
  EXPECT_EQ(b.stats().corrupted_lines, 20);
  EXPECT_EQ(b.send("G28\n"), Lines{"ok"});  // unnumbered lines are left alone
}

TEST(SimFirmware, CorruptionIsRepeatableForASeed) {
  auto run = [](std::uint64_t seed) {
    SimOptions o;
    o.corrupt_rate = 0.3;
    o.seed = seed;
    Bench b(o);
    std::vector<int> errors;
    int n = 1;
    for (int i = 0; i < 200; ++i) {
      const auto r = b.send(framed(n, "G1 X" + std::to_string(n)));
      if (r.size() == 1 && r[0] == "ok")
        ++n;
      else
        errors.push_back(i);
    }
    return errors;
  };
  const auto a = run(5), again = run(5), other = run(6);
  EXPECT_EQ(a, again);
  EXPECT_NE(a, other);
  EXPECT_GT(a.size(), 30u);  // about 30 % of 200
  EXPECT_LT(a.size(), 90u);
}

TEST(SimFirmware, DropOkExecutesWithoutOk) {
  SimOptions o;
  o.drop_ok_rate = 1.0;
  Bench b(o);
  EXPECT_EQ(b.send(framed(1, "G1 X3")), Lines{});
  ASSERT_EQ(b.entries.size(), 1u);
  EXPECT_DOUBLE_EQ(b.entries[0].x, 3);
  EXPECT_EQ(b.stats().dropped_oks, 1);
}

TEST(SimFirmware, AdvancedOkReportsPlannerAndQueueSpace) {
  SimOptions o;
  o.advanced_ok = true;
  o.time_scale = 1;
  Bench b(o);
  // Three lines at once: all three are read into the queue before the first runs.
  EXPECT_EQ(b.send(framed(1, "G1 X10 F600") + framed(2, "G1 X20") + framed(3, "G1 X30")),
            (Lines{"ok N1 P14 B1", "ok N2 P13 B2", "ok N3 P12 B3"}));
  EXPECT_EQ(b.send("M400\n"), Lines{});
  EXPECT_EQ(b.advance_to(3.1).back(), "ok P15 B3");  // unnumbered: no N
  for (const char* s : {"ok N1 P14 B1", "ok P15 B3"}) {
    const auto r = ReplyParser::parse(s);
    EXPECT_EQ(r.kind, ReplyKind::ok);
    EXPECT_TRUE(r.planner_free.has_value());
  }
}

TEST(SimFirmware, TemperatureAndPositionReportsParseBack) {
  Bench b;
  EXPECT_EQ(b.send(framed(1, "M105")), Lines{"ok T:25.00 /0.00 B:25.00 /0.00 @:0 B@:0"});
  b.send(framed(2, "M104 S200"));
  b.send(framed(3, "M140 S60"));
  const auto t = b.send(framed(4, "M105"));
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0], "ok T:200.00 /200.00 B:60.00 /60.00 @:40 B@:40");
  const auto r = ReplyParser::parse(t[0]);
  EXPECT_EQ(r.kind, ReplyKind::ok);
  EXPECT_DOUBLE_EQ(r.temperatures->bed()->current_c, 60);

  b.send(framed(5, "G1 X12.5 Y-3 Z0.2 E1.25"));
  const auto p = b.send(framed(6, "M114"));
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], "X:12.50 Y:-3.00 Z:0.20 E:1.25 Count X:1000 Y:-240 Z:80");
  const auto pos = ReplyParser::parse(p[0]);
  ASSERT_EQ(pos.kind, ReplyKind::position);
  EXPECT_DOUBLE_EQ(pos.position->x, 12.5);
  EXPECT_DOUBLE_EQ(pos.position->e, 1.25);
}

TEST(SimFirmware, M115FirmwareLineAndCaps) {
  for (bool advanced : {false, true}) {
    SimOptions o;
    o.advanced_ok = advanced;
    Bench b(o);
    const auto lines = b.send(framed(1, "M115"));
    ASSERT_GE(lines.size(), 3u);
    const auto fw = ReplyParser::parse(lines[0]);
    ASSERT_EQ(fw.kind, ReplyKind::firmware_info);
    EXPECT_EQ(fw.firmware.at("FIRMWARE_NAME").substr(0, 12), "Marlin 2.1.2");
    EXPECT_EQ(fw.firmware.at("EXTRUDER_COUNT"), "1");
    std::map<std::string, bool> caps;
    for (std::size_t i = 1; i + 1 < lines.size(); ++i) {
      const auto c = ReplyParser::parse(lines[i]);
      ASSERT_EQ(c.kind, ReplyKind::capability) << lines[i];
      caps[c.capability] = c.capability_enabled;
    }
    EXPECT_EQ(lines.back().substr(0, 2), "ok");
    EXPECT_TRUE(caps.at("EMERGENCY_PARSER"));
    EXPECT_TRUE(caps.at("AUTOREPORT_TEMP"));
    EXPECT_TRUE(caps.at("HOST_ACTION_COMMANDS"));
    EXPECT_TRUE(caps.at("PROMPT_SUPPORT"));
    EXPECT_FALSE(caps.at("EXTENDED_M20"));
    EXPECT_EQ(caps.count("ADVANCED_OK"), advanced ? 1u : 0u);
  }
  SimOptions o;
  o.emergency_parser = false;
  Bench b(o);
  const auto lines = b.send(framed(1, "M115"));
  EXPECT_EQ(count(lines, "Cap:EMERGENCY_PARSER:0"), 1);
}

TEST(SimFirmware, ExtrusionIsTrackedThroughModesAndG92) {
  Bench b;
  const char* cmds[] = {"G92 E0",   "M83", "G1 X1 E1", "G1 X2 E1", "G92 E0",  "M82",
                        "G1 X3 E5", "G91", "G1 X1 E1", "G90",      "G1 X0 E0"};
  int n = 1;
  for (const char* c : cmds) ASSERT_EQ(b.send(framed(n++, c)), Lines{"ok"}) << c;
  ASSERT_EQ(b.entries.size(), 11u);
  EXPECT_DOUBLE_EQ(b.entries[3].e, 2);  // relative E
  EXPECT_DOUBLE_EQ(b.entries[3].e_total, 2);
  EXPECT_TRUE(b.entries[3].relative_e);
  EXPECT_DOUBLE_EQ(b.entries[4].e, 0);  // G92 E0
  EXPECT_DOUBLE_EQ(b.entries[4].e_total, 2);
  EXPECT_DOUBLE_EQ(b.entries[6].e, 5);  // absolute again
  EXPECT_DOUBLE_EQ(b.entries[6].e_total, 7);
  EXPECT_DOUBLE_EQ(b.entries[8].x, 4);  // G91: relative X and E
  EXPECT_DOUBLE_EQ(b.entries[8].e, 6);
  EXPECT_DOUBLE_EQ(b.entries[10].x, 0);  // G90: absolute X and, in Marlin, E too
  EXPECT_DOUBLE_EQ(b.entries[10].e, 0);
  EXPECT_DOUBLE_EQ(b.entries[10].e_total, 2);  // the last move retracted 6 mm
  EXPECT_FALSE(b.entries[10].relative_e);
}

TEST(SimFirmware, AutoReportTemperatures) {
  Bench b;
  EXPECT_EQ(b.send(framed(1, "M155 S1")), Lines{"ok"});
  const auto r = b.advance_to(3.5);
  EXPECT_EQ(r, Lines(3, " T:25.00 /0.00 B:25.00 /0.00 @:0 B@:0"));
  b.send(framed(2, "M155 S0"));
  EXPECT_EQ(b.advance_to(10), Lines{});
}

TEST(SimFirmware, UnknownCommand) {
  Bench b;
  EXPECT_EQ(b.send(framed(1, "G999 X1")), (Lines{"echo:Unknown command: \"G999 X1\"", "ok"}));
  EXPECT_EQ(b.send("3 Y4*66\n"), (Lines{"echo:Unknown command: \"3 Y4\"", "ok"}));
}

TEST(SimFirmware, PrusaChecksFromTheStartGcodePass) {
  Bench b;
  EXPECT_EQ(b.send(framed(1, "M862.3 P \"MK4\"")), Lines{"ok"});
  EXPECT_EQ(b.send(framed(2, "M862.1 P0.4")), Lines{"ok"});
}

TEST(SimFirmware, HomingAndFanAndMessages) {
  Bench b;
  b.send(framed(1, "G1 X10 Y10 Z5"));
  b.send(framed(2, "G28 X"));
  EXPECT_DOUBLE_EQ(b.entries.back().x, 0);
  EXPECT_DOUBLE_EQ(b.entries.back().y, 10);
  b.send(framed(3, "G28"));
  EXPECT_DOUBLE_EQ(b.entries.back().z, 0);
  b.send(framed(4, "M106 S128"));
  EXPECT_EQ(b.entries.back().fan, 128);
  b.send(framed(5, "M107"));
  EXPECT_EQ(b.entries.back().fan, 0);
  EXPECT_EQ(b.send(framed(6, "M117 Layer 3")), Lines{"ok"});
  EXPECT_EQ(b.send(framed(7, "M118 A1 action:notification hi")),
            (Lines{"//action:notification hi", "ok"}));
  EXPECT_EQ(b.send(framed(8, "M25")).back(), "ok");
}

}  // namespace
}  // namespace zipfab::printer::sim
