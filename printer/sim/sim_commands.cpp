// SimFirmware's commands: one handler per command (or per group that behaves alike), found
// through one table by letter and number, as Marlin's GcodeSuite::process_parsed_command is one
// switch. Each handler returns what it did: done (the ok follows), waiting (a wait phase
// began; the ok comes when it ends) or answered (it sent its own reply, or none).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include "printer/sim/sim_firmware.hpp"

namespace zipfab::printer::sim {

using Begun = SimFirmware::Begun;

const std::map<std::pair<char, int>, SimFirmware::Handler>& SimFirmware::command_table() {
  static const std::map<std::pair<char, int>, Handler> table = [] {
    std::map<std::pair<char, int>, Handler> t;
    auto add = [&](char letter, std::initializer_list<int> codes, Handler handler) {
      for (const int code : codes) t[{letter, code}] = handler;
    };
    add('G', {0, 1}, &SimFirmware::g_move);
    add('G', {2, 3}, &SimFirmware::g_arc);
    add('G', {4, 28}, &SimFirmware::g_sync);
    add('G', {90}, &SimFirmware::g_absolute);
    add('G', {91}, &SimFirmware::g_relative);
    add('G', {92}, &SimFirmware::g_set_position);
    add('G', {21, 29, 80}, &SimFirmware::accept);
    add('M', {0, 1, 600, 400}, &SimFirmware::m_sync);
    add('M', {82, 83}, &SimFirmware::m_e_mode);
    add('M', {17}, &SimFirmware::m_steppers_on);
    add('M', {18, 84}, &SimFirmware::m_steppers_off);
    add('M', {85}, &SimFirmware::m_inactivity_shutdown);
    add('M', {86}, &SimFirmware::m_idle_timeout);
    add('M', {104, 140}, &SimFirmware::m_set_temperature);
    add('M', {109, 190}, &SimFirmware::m_wait_temperature);
    add('M', {105}, &SimFirmware::m_report_temperatures);
    add('M', {106, 107}, &SimFirmware::m_fan);
    add('M', {108}, &SimFirmware::m_break_wait);
    add('M', {110}, &SimFirmware::m_line_number);
    add('M', {112}, &SimFirmware::m_kill);
    add('M', {114}, &SimFirmware::m_position);
    add('M', {115}, &SimFirmware::m_capabilities);
    add('M', {118}, &SimFirmware::m_serial_print);
    add('M', {155}, &SimFirmware::m_autoreport);
    add('M', {410}, &SimFirmware::m_quickstop);
    add('M', {876}, &SimFirmware::m_prompt_response);
    add('M', {24, 25}, &SimFirmware::m_sd_print);
    add('M', {999}, &SimFirmware::m_restart);
    // Accepted without an effect on what the trace checks; M117 is an LCD message, M862.x
    // Prusa's nozzle/model/firmware checks, passed as on a matching board.
    add('M', {31,  42,  73,  75,  76,  77,  92,  117, 141, 149, 201, 203, 204, 205,
              207, 220, 221, 280, 300, 302, 500, 501, 502, 503, 862, 900, 907},
        &SimFirmware::accept);
    return t;
  }();
  return table;
}

bool SimFirmware::begin(Command& c, double now_s) {
  if (c.letter == '?' && extended_command(c, now_s)) return true;
  Begun begun = Begun::done;
  if (c.letter == 'T') {
    if (c.code != 0) print("echo:Invalid extruder " + std::to_string(c.code));
  } else if (const auto it = command_table().find({c.letter, c.code});
             it != command_table().end()) {
    begun = (this->*(it->second))(c, SimParams::parse(args_of(c.cmd)), now_s);
  } else {
    begun = unknown_command(c);
  }
  if (begun == Begun::done) finish(c, now_s);
  return begun != Begun::waiting;
}

Begun SimFirmware::unknown_command(Command& c) {
  print("echo:Unknown command: \"" + c.cmd + "\"");
  return Begun::done;
}

Begun SimFirmware::accept(Command&, const SimParams&, double) {
  return Begun::done;
}

// ---- G ---------------------------------------------------------------------------------------

Begun SimFirmware::g_move(Command& c, const SimParams&, double now_s) {
  start_wait(c, Phase::planner, now_s, opt_.time_scale, kBusyProcessing);
  return Begun::waiting;
}

Begun SimFirmware::g_arc(Command& c, const SimParams& p, double now_s) {
  if (!opt_.arcs) return unknown_command(c);  // Marlin without ARC_SUPPORT
  return g_move(c, p, now_s);
}

Begun SimFirmware::g_sync(Command& c, const SimParams&, double now_s) {
  start_wait(c, Phase::sync, now_s, opt_.time_scale, kBusyProcessing);
  return Begun::waiting;
}

Begun SimFirmware::g_absolute(Command&, const SimParams&, double) {
  relative_ = relative_e_ = false;  // Marlin's G90 also makes E absolute again
  return Begun::done;
}

Begun SimFirmware::g_relative(Command&, const SimParams&, double) {
  relative_ = relative_e_ = true;
  return Begun::done;
}

Begun SimFirmware::g_set_position(Command&, const SimParams& p, double) {
  if (p.has('X')) x_ = p.get('X');
  if (p.has('Y')) y_ = p.get('Y');
  if (p.has('Z')) z_ = p.get('Z');
  if (p.has('E')) e_ = p.get('E');
  return Begun::done;
}

// ---- M: motion and modes ---------------------------------------------------------------------

Begun SimFirmware::m_sync(Command& c, const SimParams&, double now_s) {
  start_wait(c, Phase::sync, now_s, opt_.time_scale, kBusyProcessing);
  return Begun::waiting;
}

Begun SimFirmware::m_e_mode(Command& c, const SimParams&, double) {
  relative_e_ = c.code == 83;
  return Begun::done;
}

Begun SimFirmware::m_steppers_on(Command&, const SimParams&, double) {
  steppers_on_ = true;
  return Begun::done;
}

Begun SimFirmware::m_steppers_off(Command&, const SimParams& p, double now_s) {
  // With S it only sets the stepper inactivity timeout (S0: never); it disables nothing.
  if (p.has('S'))
    timers_.set_stepper_timeout(p.get('S'), now_s);
  else
    steppers_on_ = false;
  return Begun::done;
}

Begun SimFirmware::m_inactivity_shutdown(Command&, const SimParams& p, double now_s) {
  if (p.has('S')) timers_.set_inactivity_shutdown(p.get('S'), now_s);
  return Begun::done;
}

Begun SimFirmware::m_idle_timeout(Command& c, const SimParams& p, double now_s) {
  if (timers_.klipper_style()) return unknown_command(c);
  if (p.has('T')) timers_.set_idle_trigger(p.get('T'));
  if (p.has('S')) timers_.set_idle_timeout(p.get('S'), now_s);
  return Begun::done;
}

Begun SimFirmware::m_quickstop(Command&, const SimParams&, double) {
  quickstop();
  return Begun::done;
}

// ---- M: heaters and fan ----------------------------------------------------------------------

Begun SimFirmware::m_set_temperature(Command& c, const SimParams& p, double now_s) {
  SimHeater& h = c.code == 104 ? hotend_ : bed_;
  h.set_target(p.get('S', h.target_c()), now_s);
  return Begun::done;
}

Begun SimFirmware::m_wait_temperature(Command& c, const SimParams& p, double now_s) {
  SimHeater& h = c.code == 109 ? hotend_ : bed_;
  c.heater = c.code == 109 ? 0 : 1;
  c.wait_cooling = p.has('R');
  const double target = p.has('R') ? p.get('R') : p.get('S', h.target_c());
  h.set_target(target, now_s);
  wait_for_heatup_ = target > 0;
  start_wait(c, Phase::heating, now_s, opt_.heat_time_scale, kBusyProcessing);
  return Begun::waiting;
}

Begun SimFirmware::m_report_temperatures(Command& c, const SimParams&, double now_s) {
  trace(c, now_s);
  c.phase = Phase::finish;
  if (opt_.m105_separate_ok) {
    // Repetier's layout: the report on a line of its own, then an ok like any other.
    print(heater_states(now_s));
    ok_to_send(c, now_s);
  } else if (opt_.drop_ok_rate > 0 && uniform() < opt_.drop_ok_rate) {
    ++stats_.dropped_oks;
    event("dropped_ok", c.line_number, 0, now_s);
  } else {
    print("ok" + heater_states(now_s));  // M105 answers "ok T:..." instead of a plain ok
    ++stats_.oks_sent;
  }
  return Begun::answered;
}

Begun SimFirmware::m_autoreport(Command& c, const SimParams& p, double now_s) {
  if (!opt_.autoreport_temp) return unknown_command(c);
  autoreport_s_ = p.get('S', 0);
  next_autoreport_s_ = now_s + autoreport_s_;
  return Begun::done;
}

Begun SimFirmware::m_fan(Command& c, const SimParams& p, double) {
  fan_ = c.code == 107 ? 0 : static_cast<int>(std::clamp(p.get('S', 255), 0.0, 255.0));
  return Begun::done;
}

// ---- M: the host's conversation --------------------------------------------------------------

Begun SimFirmware::m_break_wait(Command&, const SimParams&, double) {
  wait_for_user_ = wait_for_heatup_ = false;
  return Begun::done;
}

Begun SimFirmware::m_line_number(Command&, const SimParams& p, double) {
  if (p.has('N')) last_n_ = static_cast<std::int64_t>(p.get('N'));
  return Begun::done;
}

Begun SimFirmware::m_kill(Command&, const SimParams&, double now_s) {
  kill(now_s);
  return Begun::answered;
}

Begun SimFirmware::m_position(Command&, const SimParams&, double) {
  print("X:" + fixed2(x_) + " Y:" + fixed2(y_) + " Z:" + fixed2(z_) + " E:" + fixed2(e_) +
        " Count X:" + std::to_string(std::lround(x_ * 80)) + " Y:" +
        std::to_string(std::lround(y_ * 80)) + " Z:" + std::to_string(std::lround(z_ * 400)));
  return Begun::done;
}

Begun SimFirmware::m_capabilities(Command&, const SimParams&, double) {
  print("FIRMWARE_NAME:Marlin " + opt_.firmware_version +
        " (Dec 22 2022 12:00:00) SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin"
        " PROTOCOL_VERSION:1.0 MACHINE_TYPE:zipfab-sim EXTRUDER_COUNT:1"
        " UUID:cede2a2f-41a2-4748-9b12-c55c62f367ff");
  const std::pair<const char*, bool> caps[] = {
      {"SERIAL_XON_XOFF", false},
      {"BINARY_FILE_TRANSFER", false},
      {"EEPROM", false},
      {"VOLUMETRIC", true},
      {"AUTOREPORT_POS", false},
      {"AUTOREPORT_TEMP", opt_.autoreport_temp},
      {"PROGRESS", false},
      {"PRINT_JOB", true},
      {"AUTOLEVEL", false},
      {"RUNOUT", false},
      {"Z_PROBE", false},
      {"LEVELING_DATA", false},
      {"BUILD_PERCENT", false},
      {"SOFTWARE_POWER", false},
      {"TOGGLE_LIGHTS", false},
      {"CASE_LIGHT_BRIGHTNESS", false},
      {"EMERGENCY_PARSER", opt_.emergency_parser},
      {"HOST_ACTION_COMMANDS", opt_.host_action_commands},
      {"PROMPT_SUPPORT", opt_.prompt_support},
      {"SDCARD", false},
      {"REPEAT", false},
      {"SD_WRITE", false},
      {"AUTOREPORT_SD_STATUS", false},
      {"LONG_FILENAME", false},
      {"LFN_WRITE", false},
      {"CUSTOM_FIRMWARE_UPLOAD", false},
      {"EXTENDED_M20", false},
      {"THERMAL_PROTECTION", true},
      {"MOTION_MODES", false},
      {"ARCS", opt_.arcs},
      {"BABYSTEPPING", false},
      {"CHAMBER_TEMPERATURE", false},
      {"COOLER_TEMPERATURE", false},
      {"MEATPACK", false},
      {"CONFIG_EXPORT", false},
  };
  for (const auto& [name, on] : caps) print(std::string("Cap:") + name + (on ? ":1" : ":0"));
  // Not a Marlin capability line (Marlin hosts learn ADVANCED_OK from the ok format); the
  // simulator adds it so a host can also detect it from M115.
  if (opt_.advanced_ok) print("Cap:ADVANCED_OK:1");
  return Begun::done;
}

Begun SimFirmware::m_serial_print(Command& c, const SimParams&, double) {
  std::string_view text = args_of(c.cmd);
  std::string prefix;
  for (;;) {
    if (text.substr(0, 3) == "A1 ") {
      prefix = "//";
      text.remove_prefix(3);
    } else if (text.substr(0, 3) == "E1 ") {
      prefix = "echo:";
      text.remove_prefix(3);
    } else {
      break;
    }
  }
  print(prefix + std::string(text));
  return Begun::done;
}

Begun SimFirmware::m_prompt_response(Command&, const SimParams& p, double) {
  if (p.has('S')) wait_for_user_ = false;
  return Begun::done;
}

Begun SimFirmware::m_sd_print(Command& c, const SimParams&, double) {
  if (c.code == 24) {
    if (opt_.host_action_commands) print("//action:resume");
    return Begun::done;
  }
  if (opt_.prompt_support) {
    print("//action:prompt_end");
    print("//action:prompt_begin Pause SD");
    print("//action:prompt_button Resume");
    print("//action:prompt_show");
  }
  if (opt_.host_action_commands) print("//action:pause");
  return Begun::done;
}

Begun SimFirmware::m_restart(Command&, const SimParams&, double) {
  // M999: flush_and_request_resend, then the command's own ok
  print("Resend: " + std::to_string(last_n_ + 1));
  print("ok");
  ++stats_.resends_requested;
  ++stats_.oks_sent;
  return Begun::done;
}

}  // namespace zipfab::printer::sim
