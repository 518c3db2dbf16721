// SimTrace: what the simulated printer executed, one entry per command, and its run statistics.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace zipfab::printer::sim {

// One executed command and the machine state after it. Written as one JSON object per line:
// {"type":"cmd","i":1,"n":12,"cmd":"G1 X10 Y20 E1.5","x":10,"y":20,"z":0.3,"e":1.5,"e_total":1.5,
//  "f":1800,"t_c":210,"t_target_c":210,"b_c":60,"b_target_c":60,"fan":255,"rel_e":false,"t_s":0.52}
struct TraceEntry {
  std::int64_t index = 0;                   // 1-based order of execution
  std::optional<std::int64_t> line_number;  // N of the line (absent for unnumbered lines)
  std::string command;                      // as executed: no N, no checksum, no comment
  double x = 0, y = 0, z = 0;               // mm, logical position after the command
  double e = 0;        // mm, the firmware's absolute E position (M82/M83 tracked, G92 sets it)
  double e_total = 0;  // mm of filament pushed since boot (sum of every E move; G92 does not reset)
  double feed_mm_min = 0;  // modal F after the command
  double hotend_c = 0, hotend_target_c = 0;
  double bed_c = 0, bed_target_c = 0;
  int fan = 0;  // 0..255
  bool relative_e = false;
  double t_s = 0;  // real seconds since the simulator started
};

// Events that are not commands: {"type":"event","event":"reset","line":120,"t_s":3.2}
// kinds: "boot", "reset", "disconnect", "stall_begin", "stall_end", "thermal_runaway",
//        "killed", "corrupted" (line), "dropped_ok" (line), "overflow" (bytes)
struct TraceEvent {
  std::string event;
  std::optional<std::int64_t> line;  // the line number it concerns, when there is one
  std::int64_t count = 0;            // overflow: bytes dropped by this burst
  double t_s = 0;                    // real seconds since the simulator started
};

// Last line of the trace: {"type":"stats", ...} with these fields.
struct SimStats {
  std::int64_t lines_received = 0;      // complete lines parsed (good or bad)
  std::int64_t lines_executed = 0;      // commands executed (== trace "cmd" entries)
  std::int64_t bytes_received = 0;      // bytes that reached the RX buffer
  std::int64_t rx_overflow_bytes = 0;   // bytes dropped because the RX buffer was full
  std::int64_t rx_overflows = 0;        // bursts of dropped bytes
  std::int64_t checksum_errors = 0;     // Error:checksum mismatch sent
  std::int64_t line_number_errors = 0;  // Error:Line Number is not Last Line Number+1 sent
  std::int64_t other_line_errors = 0;   // no checksum / no line number
  std::int64_t resends_requested = 0;   // Resend: lines sent
  std::int64_t corrupted_lines = 0;     // fault injection: lines corrupted on purpose
  std::int64_t dropped_oks = 0;         // fault injection: oks not sent
  std::int64_t oks_sent = 0;
  std::int64_t flushed_bytes = 0;  // RX bytes discarded by an error's flush
  std::int64_t resets = 0;
  std::int64_t unnumbered_lines =
      0;  // lines without N (also the tail of a line an error's flush cut)
  std::int64_t keepalives_sent = 0;  // "echo:busy: ..." lines
  double sim_motion_s = 0;           // simulated seconds of motion and dwell
  // Real seconds the head stood still between two moves (time_scale > 0), and how often: the
  // planner ran dry (a dwell, a heater wait or a pause between them counts too).
  double planner_gap_s = 0;
  std::int64_t planner_gaps = 0;
  std::int64_t arcs = 0;          // G2/G3 executed
  std::int64_t arc_segments = 0;  // the planner moves they were cut into (Marlin's plan_arc)
  bool halted = false;
  bool disconnected = false;
};

// One JSON line (without the newline) for each record kind, as SimPrinter writes them.
std::string trace_line(const TraceEntry& entry);
std::string trace_line(const TraceEvent& event);
std::string trace_line(const SimStats& stats);

// Reads a trace file written by SimPrinter (for tests and tools).
struct SimTrace {
  std::vector<TraceEntry> commands;
  std::vector<TraceEvent> events;
  std::optional<SimStats> stats;  // absent when the simulator did not finish cleanly

  static SimTrace read(const std::string& path);  // throws std::runtime_error
};

}  // namespace zipfab::printer::sim
