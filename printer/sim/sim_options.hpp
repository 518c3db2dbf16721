// SimOptions: configuration of the simulated printer (one field per zipfab-sim flag).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace zipfab::printer::sim {

struct SimOptions {
  // ---- the firmware -------------------------------------------------------------------------
  std::size_t rx_buffer_bytes = 128;  // --rx-buffer: serial RX ring (Marlin RX_BUFFER_SIZE)
  int bufsize = 4;                    // --bufsize: command queue slots (Marlin BUFSIZE)
  int planner_blocks = 16;            // --planner-blocks: motion planner (BLOCK_BUFFER_SIZE)
  std::size_t max_cmd_size = 96;      // --max-cmd-size: line buffer (MAX_CMD_SIZE); excess dropped
  bool advanced_ok = false;           // --advanced-ok: "ok N<n> P<planner free> B<queue free>"
  bool emergency_parser = true;       // --no-emergency-parser: M108/M112/M410/M876 act on arrival
  bool host_action_commands = true;   // Cap:HOST_ACTION_COMMANDS, //action: lines
  bool prompt_support = true;         // Cap:PROMPT_SUPPORT, //action:prompt_* lines
  bool autoreport_temp = true;        // Cap:AUTOREPORT_TEMP (M155)
  bool arcs = true;    // --no-arcs: Cap:ARCS and G2/G3 (Marlin's ARC_SUPPORT, on by default)
  bool banner = true;  // print "start" and the boot banner on open and on reset
  std::string firmware_version = "2.1.2";
  // --line-rules marlin2|marlin1: what an unnumbered line with a checksum gets (the tail of a
  // line cut by a flush). Marlin 2.x runs it unchecked; Marlin 1.x refused it ("No Line Number
  // with checksum") with the same flush, Resend and ok as any bad line.
  bool refuse_unnumbered_checksum = false;

  // ---- time ---------------------------------------------------------------------------------
  double time_scale = 0.0;  // --time-scale: real s per simulated s of motion/dwell; 0 = instant
  double heat_time_scale = 0.0;  // --heat-time-scale: same for heating; 0 = heaters jump to target
  long baud = 115200;            // --baud: 10 bits per byte, both directions; 0 = no byte delay
  double reply_latency_s = 0;    // --reply-latency-ms: replies reach the host this much later
                                 // (a USB bridge's latency timer, the host's scheduling)
  // --serial-poll-ms: Marlin reads its RX ring once per main loop, and a loop while printing
  // takes a while (planner, display): after each read the next comes 0.5-1.5 times this later,
  // so a refused line's flush cuts the line behind it at any byte (0: read at once).
  double serial_poll_s = 0;
  double keepalive_s = 2.0;    // busy: keepalive interval (Marlin DEFAULT_KEEPALIVE_INTERVAL)
  double hotend_tau_s = 12.0;  // first-order heating time constant of the hotend (simulated s)
  double bed_tau_s = 25.0;     // ... of the bed
  double ambient_c = 25.0;
  double temp_window_c = 1.0;    // M109/M190 are done within this of the target (TEMP_WINDOW)
  double max_feed_mm_s = 200.0;  // moves faster than this take this feed (also G28 and G0 w/o F)

  // ---- the firmware's own idle timers (simulated s, times time_scale; 0 = off) ---------------
  double stepper_timeout_s = 0;  // --stepper-timeout-s: M84/M18 S (Marlin default 120)
  double idle_timeout_s = 0;     // --idle-timeout-s: heaters (and motors) off when idle
  std::string idle_timeout_style = "marlin";  // --idle-timeout-style: marlin (M86) | klipper
  double idle_trigger_c = 180;       // marlin style: runs while the hotend is this hot (M86 T)
  double inactivity_shutdown_s = 0;  // --inactivity-shutdown-s: M85 halts the firmware

  // ---- fault injection (deterministic for a given seed) -------------------------------------
  std::uint64_t seed = 1;                          // --seed
  double corrupt_rate = 0.0;                       // --corrupt-rate: flip a byte of a received line
  double drop_ok_rate = 0.0;                       // --drop-ok-rate: execute but send no "ok"
  std::optional<std::int64_t> reset_at_line;       // --reset-at-line N: "start", state forgotten
  std::optional<std::int64_t> disconnect_at_line;  // --disconnect-at-line N: close the pty
  std::optional<std::int64_t> stall_at_line;       // --stall-at-line N ...
  double stall_s = 5.0;                            // ... --stall-s S: answer nothing for S real s
  // --stray-tail-at-line N: when line N arrives, first run its command unnumbered, as the tail
  // of a line a flush cut right after "N<n> " would run (the hazard, on cue)
  std::optional<std::int64_t> stray_tail_at_line;
  std::optional<double> thermal_runaway_at_s;  // --thermal-runaway-at-s T: real s after start
  // --plain-oks-from-line N: from line N on, oks lose "N P B" although ADVANCED_OK was offered
  // (a firmware that stops naming its lines).
  std::optional<std::int64_t> plain_oks_from_line;
  // --m105-separate-ok: M105's report on a line of its own, then a plain ok (Repetier's layout),
  // so that its ok does not show which line it acknowledges.
  bool m105_separate_ok = false;

  // ---- outputs ------------------------------------------------------------------------------
  std::string link_path;         // --link PATH: symlink to the pty's slave end ("" = none)
  std::string trace_path;        // --trace FILE: JSON lines, see docs/protocol-sim.md ("" = none)
  bool record_in_memory = true;  // keep the trace for SimPrinter::executed() (off in zipfab-sim)

  // A Marlin 2 board on USB as the link's tests and benchmarks take it: ADVANCED_OK, paced at
  // 115200 baud, answering 4 ms after a line, its main loop reading the receive ring every 1-3
  // ms (so a flush cuts the next line at any byte), moving in real time.
  static SimOptions usb_board() {
    SimOptions o;
    o.advanced_ok = true;
    o.baud = 115200;
    o.reply_latency_s = 0.004;
    o.serial_poll_s = 0.002;
    o.time_scale = 1;
    return o;
  }
};

}  // namespace zipfab::printer::sim
