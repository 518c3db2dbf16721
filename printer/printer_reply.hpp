// PrinterReply: one classified line received from the firmware (see ReplyParser).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace zipfab::printer {

enum class ReplyKind {
  ok,             // "ok", "ok N12 P15 B3" (ADVANCED_OK), "ok T:..." (M105's ok carries temps)
  resend,         // "Resend: 13", "Resend:13", "rs 13", "rs N13": send line `line` again
  error,          // "Error:..." (see ErrorKind); `line` = "Last Line:" value when given
  busy,           // "echo:busy: processing" / "paused for user" / "paused for input"
  wait,           // "wait": idle firmware with an empty queue (NO_TIMEOUTS)
  temperature,    // " T:210.00 /210.00 B:60.00 /60.00 @:127 B@:0" (M155, M109/M190 waits)
  position,       // "X:10.00 Y:20.00 Z:0.30 E:1.23 Count X:800 Y:1600 Z:120" (M114)
  firmware_info,  // "FIRMWARE_NAME:Marlin 2.1.2 ... EXTRUDER_COUNT:1 ..." (M115)
  capability,     // "Cap:AUTOREPORT_TEMP:1" (M115)
  action,         // "//action:pause" etc. (see ActionKind)
  start,          // "start": the firmware (re)booted; all its state is gone
  echo,           // any other "echo:" line (text in `text`)
  unknown,        // anything else (text in `text`)
};

enum class ErrorKind {
  none,
  checksum_mismatch,    // "Error:checksum mismatch, Last Line: 12"
  line_number,          // "Error:Line Number is not Last Line Number+1, Last Line: 12"
  no_checksum,          // "Error:No Checksum with line number, Last Line: 12"
  no_line_number,       // "Error:No Line Number with checksum, Last Line: 12"
  halted,               // "Error:Printer halted. kill() called!" (M112, thermal faults)
  stopped,              // "Error:Printer stopped due to errors. Fix the error and use M999 ..."
  thermal_runaway,      // "Error:Thermal Runaway, system stopped! Heater_ID: 0"
  heating_failed,       // "Error:Heating failed, system stopped! Heater_ID: 0"
  thermal_malfunction,  // "Error:Thermal Malfunction, system stopped! Heater_ID: bed"
  mintemp,              // "Error:MINTEMP triggered, system stopped! Heater_ID: bed"
  maxtemp,              // "Error:MAXTEMP triggered, system stopped! Heater_ID: 0"
  other,                // any other "Error:" text
};

enum class BusyKind { none, processing, paused_for_user, paused_for_input, other };

enum class ActionKind {
  none,
  pause,          // firmware asks the host to pause
  resume,         // ... to resume
  cancel,         // ... to cancel the job
  paused,         // firmware tells the host it has paused
  resumed,        // ... resumed
  start,          // ... asks the host to start a print
  disconnect,     // ... asks the host to disconnect
  notification,   // `action_arg` = message
  prompt_begin,   // `action_arg` = prompt text
  prompt_choice,  // "prompt_choice <text>" and Marlin 2.1's "prompt_button <text>"
  prompt_show,
  prompt_end,
  other,  // `action_arg` = everything after "//action:"
};

// One heater of a temperature report: "T:210.00 /215.00" or "B:60.0 /60.0" or "T1:25.0 /0.0".
struct HeaterReading {
  std::string name;  // "T" (active hotend), "T0", "T1", "B" (bed), "C" (chamber)...
  double current_c = 0;
  std::optional<double> target_c;
};

struct Temperatures {
  std::vector<HeaterReading> heaters;  // in the order reported
  std::map<std::string, int> power;    // "@" -> 127, "B@" -> 0, "@0" -> 127 ...
  std::optional<int> wait_s;           // " W:5" while M109/M190 wait out their residency

  // The active hotend ("T"), or hotend `index` ("T<index>"; falls back to "T" for index 0).
  const HeaterReading* hotend(int index = -1) const;
  const HeaterReading* bed() const;  // "B"
  const HeaterReading* find(const std::string& name) const;
};

struct Position {
  double x = 0, y = 0, z = 0, e = 0;  // logical position (mm) before " Count"
};

// A flat record: the fields that apply to `kind` are set, the others keep their defaults.
struct PrinterReply {
  ReplyKind kind = ReplyKind::unknown;
  std::string raw;   // the received line without "\r\n"
  std::string text;  // error: after "Error:"; echo/busy: after "echo:"; unknown: raw trimmed

  // ok (ADVANCED_OK): "ok N<ok_line> P<planner_free> B<buffer_free>"
  std::optional<std::int64_t> ok_line;
  std::optional<int> planner_free;
  std::optional<int> buffer_free;

  // resend: the line requested; error: the "Last Line:" value (so Marlin will want line + 1)
  std::optional<std::int64_t> line;

  ErrorKind error = ErrorKind::none;
  std::string heater_id;  // thermal errors: "0", "1", "bed", "chamber", "E0"

  BusyKind busy = BusyKind::none;

  // temperature, and an ok that carries temperatures ("ok T:...")
  std::optional<Temperatures> temperatures;

  std::optional<Position> position;

  // firmware_info: "FIRMWARE_NAME" -> "Marlin 2.1.2 (Dec 22 2022 12:00:00)", "EXTRUDER_COUNT" ->
  // "1"
  std::map<std::string, std::string> firmware;

  // capability: "Cap:<capability>:<capability_enabled>"
  std::string capability;
  bool capability_enabled = false;

  ActionKind action = ActionKind::none;
  std::string action_arg;

  // Error kinds after which the firmware no longer prints (it must be reset or sent M999).
  bool is_fatal_error() const;
  // Error kinds of the line protocol (checksum, line number): Marlin follows them with
  // "Resend: <line+1>" and "ok".
  bool is_protocol_error() const;
};

}  // namespace zipfab::printer
