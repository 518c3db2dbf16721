// ReplyParser: every reply kind, with the exact strings Marlin 2.x prints.
#include <gtest/gtest.h>

#include "printer/reply_parser.hpp"

namespace zipfab::printer {
namespace {

PrinterReply parse(std::string_view s) {
  return ReplyParser::parse(s);
}

TEST(ReplyParserOk, Plain) {
  for (const char* s : {"ok", "ok\n", "ok\r\n", " ok "}) {
    const auto r = parse(s);
    EXPECT_EQ(r.kind, ReplyKind::ok) << s;
    EXPECT_FALSE(r.ok_line.has_value());
    EXPECT_FALSE(r.planner_free.has_value());
    EXPECT_FALSE(r.buffer_free.has_value());
    EXPECT_FALSE(r.temperatures.has_value());
  }
  EXPECT_EQ(parse("ok\r\n").raw, "ok");
  EXPECT_NE(parse("okay").kind, ReplyKind::ok);
}

TEST(ReplyParserOk, AdvancedOk) {
  const auto r = parse("ok N12 P15 B3");
  EXPECT_EQ(r.kind, ReplyKind::ok);
  EXPECT_EQ(r.ok_line, 12);
  EXPECT_EQ(r.planner_free, 15);
  EXPECT_EQ(r.buffer_free, 3);
  // Unnumbered commands get no N.
  const auto u = parse("ok P0 B0");
  EXPECT_FALSE(u.ok_line.has_value());
  EXPECT_EQ(u.planner_free, 0);
  EXPECT_EQ(u.buffer_free, 0);
  EXPECT_EQ(parse("ok N-1 P15 B3").ok_line, -1);
}

TEST(ReplyParserOk, WithTemperatures) {
  const auto r = parse("ok T:210.00 /210.00 B:60.00 /60.00 @:127 B@:0");
  EXPECT_EQ(r.kind, ReplyKind::ok);
  ASSERT_TRUE(r.temperatures.has_value());
  ASSERT_NE(r.temperatures->hotend(), nullptr);
  EXPECT_DOUBLE_EQ(r.temperatures->hotend()->current_c, 210.0);
  EXPECT_DOUBLE_EQ(*r.temperatures->hotend()->target_c, 210.0);
  ASSERT_NE(r.temperatures->bed(), nullptr);
  EXPECT_DOUBLE_EQ(r.temperatures->bed()->current_c, 60.0);
  EXPECT_EQ(r.temperatures->power.at("@"), 127);
  EXPECT_EQ(r.temperatures->power.at("B@"), 0);
  // "B:60.00" is a temperature, never mistaken for ADVANCED_OK's B (buffer) field.
  EXPECT_FALSE(r.buffer_free.has_value());
  EXPECT_FALSE(r.planner_free.has_value());
}

TEST(ReplyParserResend, AllSpellings) {
  for (const char* s : {"Resend: 13", "Resend:13", "resend: 13", "rs 13", "rs N13", "rs: 13",
                        "Resend: N13", "rs N:13"}) {
    const auto r = parse(s);
    EXPECT_EQ(r.kind, ReplyKind::resend) << s;
    EXPECT_EQ(r.line, 13) << s;
  }
  EXPECT_NE(parse("rsync").kind, ReplyKind::resend);
}

TEST(ReplyParserError, LineProtocolErrors) {
  struct Case {
    const char* line;
    ErrorKind kind;
  };
  const Case cases[] = {
      {"Error:checksum mismatch, Last Line: 12", ErrorKind::checksum_mismatch},
      {"Error:Line Number is not Last Line Number+1, Last Line: 12", ErrorKind::line_number},
      {"Error:No Checksum with line number, Last Line: 12", ErrorKind::no_checksum},
      {"Error:No Line Number with checksum, Last Line: 12", ErrorKind::no_line_number},
  };
  for (const auto& c : cases) {
    const auto r = parse(c.line);
    EXPECT_EQ(r.kind, ReplyKind::error) << c.line;
    EXPECT_EQ(r.error, c.kind) << c.line;
    EXPECT_EQ(r.line, 12) << c.line;
    EXPECT_TRUE(r.is_protocol_error()) << c.line;
    EXPECT_FALSE(r.is_fatal_error()) << c.line;
  }
}

TEST(ReplyParserError, FatalErrors) {
  const auto halted = parse("Error:Printer halted. kill() called!");
  EXPECT_EQ(halted.error, ErrorKind::halted);
  EXPECT_TRUE(halted.is_fatal_error());
  EXPECT_FALSE(halted.line.has_value());

  const auto runaway = parse("Error:Thermal Runaway, system stopped! Heater_ID: 0");
  EXPECT_EQ(runaway.error, ErrorKind::thermal_runaway);
  EXPECT_EQ(runaway.heater_id, "0");
  EXPECT_TRUE(runaway.is_fatal_error());

  const auto e0 = parse("Error:Thermal Runaway, system stopped! Heater_ID: E0");  // 2.1.x form
  EXPECT_EQ(e0.heater_id, "E0");

  const auto mintemp = parse("Error:MINTEMP triggered, system stopped! Heater_ID: bed");
  EXPECT_EQ(mintemp.error, ErrorKind::mintemp);
  EXPECT_EQ(mintemp.heater_id, "bed");
  const auto maxtemp = parse("Error:MAXTEMP triggered, system stopped! Heater_ID: 0");
  EXPECT_EQ(maxtemp.error, ErrorKind::maxtemp);
  EXPECT_EQ(parse("Error:Heating failed, system stopped! Heater_ID: 0").error,
            ErrorKind::heating_failed);
  EXPECT_EQ(parse("Error:Thermal Malfunction, system stopped! Heater_ID: bed").error,
            ErrorKind::thermal_malfunction);
  EXPECT_EQ(parse("Error:Printer stopped due to errors. Fix the error and use M999 to restart. "
                  "(Temperature is reset. Set it after restarting)")
                .error,
            ErrorKind::stopped);
  const auto other = parse("Error:Something new");
  EXPECT_EQ(other.error, ErrorKind::other);
  EXPECT_EQ(other.text, "Something new");
  EXPECT_FALSE(other.is_fatal_error());
  EXPECT_FALSE(other.is_protocol_error());
}

TEST(ReplyParserBusy, Kinds) {
  EXPECT_EQ(parse("echo:busy: processing").busy, BusyKind::processing);
  EXPECT_EQ(parse("echo:busy: processing").kind, ReplyKind::busy);
  EXPECT_EQ(parse("echo:busy: paused for user").busy, BusyKind::paused_for_user);
  EXPECT_EQ(parse("echo:busy: paused for input").busy, BusyKind::paused_for_input);
  EXPECT_EQ(parse("echo:busy: thinking").busy, BusyKind::other);
}

TEST(ReplyParserMisc, WaitStartEchoUnknown) {
  EXPECT_EQ(parse("wait").kind, ReplyKind::wait);
  EXPECT_EQ(parse("start").kind, ReplyKind::start);
  EXPECT_EQ(parse("start\r\n").kind, ReplyKind::start);
  const auto e = parse("echo:Unknown command: \"G999\"");
  EXPECT_EQ(e.kind, ReplyKind::echo);
  EXPECT_EQ(e.text, "Unknown command: \"G999\"");
  EXPECT_EQ(parse("echo:Marlin 2.1.2").kind, ReplyKind::echo);
  const auto u = parse("  something else  ");
  EXPECT_EQ(u.kind, ReplyKind::unknown);
  EXPECT_EQ(u.text, "something else");
  EXPECT_EQ(parse("").kind, ReplyKind::unknown);
}

TEST(ReplyParserTemperature, AutoReportAndWaitLines) {
  const auto r = parse(" T:210.00 /210.00 B:60.00 /60.00 @:127 B@:0");
  EXPECT_EQ(r.kind, ReplyKind::temperature);
  ASSERT_TRUE(r.temperatures);
  EXPECT_EQ(r.temperatures->heaters.size(), 2u);
  EXPECT_EQ(r.temperatures->heaters[0].name, "T");
  EXPECT_EQ(r.temperatures->heaters[1].name, "B");
  EXPECT_FALSE(r.temperatures->wait_s.has_value());

  const auto w = parse(" T:150.12 /210.00 B:60.00 /60.00 @:127 B@:0 W:?");
  EXPECT_EQ(w.kind, ReplyKind::temperature);
  EXPECT_DOUBLE_EQ(w.temperatures->hotend()->current_c, 150.12);
  EXPECT_FALSE(w.temperatures->wait_s.has_value());
  EXPECT_EQ(parse("T:210.0 /210.0 W:5").temperatures->wait_s, 5);

  // Without targets (some firmware), and attached targets ("T:20/0").
  const auto nt = parse("T:20.5 B:21.0");
  ASSERT_TRUE(nt.temperatures);
  EXPECT_FALSE(nt.temperatures->hotend()->target_c.has_value());
  const auto attached = parse("T:20.5/200.0 B:21.0/60");
  EXPECT_DOUBLE_EQ(*attached.temperatures->hotend()->target_c, 200.0);
  EXPECT_DOUBLE_EQ(*attached.temperatures->bed()->target_c, 60.0);
}

TEST(ReplyParserTemperature, MultiExtruder) {
  const auto r = parse(
      "ok T:210.00 /210.00 B:60.00 /60.00 T0:210.00 /210.00 T1:35.50 /0.00 @:127 B@:0 @0:127 "
      "@1:0");
  ASSERT_TRUE(r.temperatures);
  const auto& t = *r.temperatures;
  ASSERT_NE(t.hotend(1), nullptr);
  EXPECT_DOUBLE_EQ(t.hotend(1)->current_c, 35.5);
  EXPECT_DOUBLE_EQ(*t.hotend(1)->target_c, 0.0);
  EXPECT_EQ(t.hotend(0)->name, "T0");
  EXPECT_EQ(t.hotend()->name, "T");
  EXPECT_EQ(t.hotend(2), nullptr);
  EXPECT_EQ(t.power.at("@1"), 0);
  EXPECT_EQ(t.power.at("@0"), 127);
  // A single-hotend report answers hotend(0) with "T".
  EXPECT_EQ(parse("T:1.0 /0.0").temperatures->hotend(0)->name, "T");
}

TEST(ReplyParserPosition, M114) {
  const auto r = parse("X:10.00 Y:20.00 Z:0.30 E:1.23 Count X:800 Y:1600 Z:120");
  EXPECT_EQ(r.kind, ReplyKind::position);
  ASSERT_TRUE(r.position);
  EXPECT_DOUBLE_EQ(r.position->x, 10.0);
  EXPECT_DOUBLE_EQ(r.position->y, 20.0);
  EXPECT_DOUBLE_EQ(r.position->z, 0.3);
  EXPECT_DOUBLE_EQ(r.position->e, 1.23);
  EXPECT_DOUBLE_EQ(parse("X:-1.50 Y:0.00 Z:5.00 E:-0.80").position->x, -1.5);
  EXPECT_NE(parse("X:10.00 Y:20.00").kind, ReplyKind::position);  // Z and E missing
}

TEST(ReplyParserFirmware, M115) {
  const auto r = parse(
      "FIRMWARE_NAME:Marlin 2.1.2 (Dec 22 2022 12:00:00) "
      "SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin PROTOCOL_VERSION:1.0 MACHINE_TYPE:3D "
      "Printer EXTRUDER_COUNT:1 UUID:cede2a2f-41a2-4748-9b12-c55c62f367ff");
  EXPECT_EQ(r.kind, ReplyKind::firmware_info);
  EXPECT_EQ(r.firmware.at("FIRMWARE_NAME"), "Marlin 2.1.2 (Dec 22 2022 12:00:00)");
  EXPECT_EQ(r.firmware.at("SOURCE_CODE_URL"), "github.com/MarlinFirmware/Marlin");
  EXPECT_EQ(r.firmware.at("PROTOCOL_VERSION"), "1.0");
  EXPECT_EQ(r.firmware.at("MACHINE_TYPE"), "3D Printer");
  EXPECT_EQ(r.firmware.at("EXTRUDER_COUNT"), "1");
  EXPECT_EQ(r.firmware.at("UUID"), "cede2a2f-41a2-4748-9b12-c55c62f367ff");
  EXPECT_EQ(r.firmware.size(), 6u);
}

TEST(ReplyParserFirmware, Capabilities) {
  const auto on = parse("Cap:EMERGENCY_PARSER:1");
  EXPECT_EQ(on.kind, ReplyKind::capability);
  EXPECT_EQ(on.capability, "EMERGENCY_PARSER");
  EXPECT_TRUE(on.capability_enabled);
  const auto off = parse("Cap:AUTOREPORT_TEMP:0");
  EXPECT_EQ(off.capability, "AUTOREPORT_TEMP");
  EXPECT_FALSE(off.capability_enabled);
  EXPECT_EQ(parse("Cap:EXTENDED_M20:1\r\n").capability, "EXTENDED_M20");
}

TEST(ReplyParserAction, HostCommandsAndPrompts) {
  struct Case {
    const char* line;
    ActionKind kind;
    const char* arg;
  };
  const Case cases[] = {
      {"//action:pause", ActionKind::pause, ""},
      {"//action:resume", ActionKind::resume, ""},
      {"//action:cancel", ActionKind::cancel, ""},
      {"//action:paused", ActionKind::paused, ""},
      {"//action:resumed", ActionKind::resumed, ""},
      {"//action:notification Heating...", ActionKind::notification, "Heating..."},
      {"//action:prompt_begin M0 Stop", ActionKind::prompt_begin, "M0 Stop"},
      {"//action:prompt_choice Continue", ActionKind::prompt_choice, "Continue"},
      {"//action:prompt_button Continue", ActionKind::prompt_choice, "Continue"},
      {"//action:prompt_show", ActionKind::prompt_show, ""},
      {"//action:prompt_end", ActionKind::prompt_end, ""},
      {"//action:disconnect", ActionKind::disconnect, ""},
      {"//action:out_of_filament T0", ActionKind::other, "out_of_filament T0"},
  };
  for (const auto& c : cases) {
    const auto r = parse(c.line);
    EXPECT_EQ(r.kind, ReplyKind::action) << c.line;
    EXPECT_EQ(r.action, c.kind) << c.line;
    EXPECT_EQ(r.action_arg, c.arg) << c.line;
  }
}

TEST(ReplyParserHelpers, NonErrorsAreNeitherFatalNorProtocol) {
  for (const char* s : {"ok", "start", "Resend: 3", "echo:busy: processing"}) {
    EXPECT_FALSE(parse(s).is_fatal_error()) << s;
    EXPECT_FALSE(parse(s).is_protocol_error()) << s;
  }
}

}  // namespace
}  // namespace zipfab::printer
