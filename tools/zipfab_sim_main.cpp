// zipfab-sim: the simulated Marlin printer on a pseudo terminal (see docs/protocol-sim.md).
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <exception>

#include "printer/sim/sim_printer.hpp"

namespace {

using zipfab::printer::sim::SimOptions;

zipfab::printer::sim::SimPrinter* g_sim = nullptr;

extern "C" void on_signal(int) {
  if (g_sim) g_sim->stop();  // only sets a flag and writes to a pipe
}

// What a flag sets other than a SimOptions field of its own (negations, milliseconds, "none").
struct SimFlags {
  bool no_ep = false, no_banner = false, no_prompts = false, no_actions = false;
  bool no_autoreport = false, no_arcs = false;
  std::int64_t reset_at = -1, disconnect_at = -1, stall_at = -1, plain_oks_from = -1,
               stray_tail_at = -1;
  double runaway_at = -1;
  std::string line_rules = "marlin2";
  double latency_ms = 0, poll_ms = 0;
};

// Its buffers and what it offers the host.
void add_firmware_options(CLI::App& app, SimOptions& o, SimFlags& f) {
  app.add_option("--rx-buffer", o.rx_buffer_bytes, "Serial receive buffer bytes (RX_BUFFER_SIZE)")
      ->check(CLI::Range(2, 1 << 20))
      ->capture_default_str();
  app.add_option("--bufsize", o.bufsize, "Command queue slots (BUFSIZE)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--planner-blocks", o.planner_blocks, "Planner blocks (BLOCK_BUFFER_SIZE)")
      ->check(CLI::Range(2, 256))
      ->capture_default_str();
  app.add_option("--max-cmd-size", o.max_cmd_size, "Line buffer size (MAX_CMD_SIZE)")
      ->check(CLI::Range(8, 4096))
      ->capture_default_str();
  app.add_flag("--advanced-ok", o.advanced_ok, "Answer ok N<n> P<planner> B<buffer>");
  app.add_flag("--no-emergency-parser", f.no_ep,
               "Disable the emergency parser (M108/M112/M410/M876)");
  app.add_flag("--no-prompts", f.no_prompts, "Disable //action:prompt_* (Cap:PROMPT_SUPPORT:0)");
  app.add_flag("--no-autoreport", f.no_autoreport,
               "No temperature auto-report (Cap:AUTOREPORT_TEMP:0): the host must ask M105");
  app.add_flag("--no-arcs", f.no_arcs,
               "No G2/G3 (Cap:ARCS:0; Marlin without ARC_SUPPORT answers them as unknown)");
  app.add_flag("--no-host-actions", f.no_actions, "Disable //action: lines");
  app.add_flag("--no-banner", f.no_banner, "Do not print start and the banner");
}

// How fast it moves, heats and talks (baud), and the firmware's own timers.
void add_timing_options(CLI::App& app, SimOptions& o) {
  app.add_option("--time-scale", o.time_scale, "Real s per simulated s of motion (0 = instant)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--heat-time-scale", o.heat_time_scale,
                 "Real s per simulated s of heating (0 = instant)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--baud", o.baud, "Byte rate, 10 bits per byte (0 = no delay)")
      ->check(CLI::Range(0L, 100000000L))
      ->capture_default_str();
  app.add_option("--keepalive-s", o.keepalive_s, "busy: keepalive interval")->capture_default_str();
  app.add_option("--hotend-tau-s", o.hotend_tau_s, "Hotend heating time constant")
      ->capture_default_str();
  app.add_option("--bed-tau-s", o.bed_tau_s, "Bed heating time constant")->capture_default_str();
  app.add_option("--stepper-timeout-s", o.stepper_timeout_s,
                 "Steppers off after S simulated s without motion (M84 S sets it; 0 = never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--idle-timeout-s", o.idle_timeout_s,
                 "Heaters off after S simulated s idle (M86 S / SET_IDLE_TIMEOUT; 0 = never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--idle-timeout-style", o.idle_timeout_style,
                 "marlin: hotend idle timeout (M86); klipper: idle_timeout, motors off too")
      ->check(CLI::IsMember({"marlin", "klipper"}))
      ->capture_default_str();
  app.add_option("--inactivity-shutdown-s", o.inactivity_shutdown_s,
                 "Halt after S simulated s without motion (M85 S sets it; 0 = never)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

// Faults on cue and at random.
void add_fault_options(CLI::App& app, SimOptions& o, SimFlags& f) {
  app.add_option("--seed", o.seed, "Fault injection seed")->capture_default_str();
  app.add_option("--corrupt-rate", o.corrupt_rate, "Fraction of received lines corrupted")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--drop-ok-rate", o.drop_ok_rate, "Fraction of oks not sent")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--reset-at-line", f.reset_at, "Reset (print start, forget state) at line N");
  app.add_option("--disconnect-at-line", f.disconnect_at, "Close the pty at line N");
  app.add_option("--stall-at-line", f.stall_at, "Stop answering at line N ...");
  app.add_option("--stall-s", o.stall_s, "... for S seconds")->capture_default_str();
  app.add_option("--stray-tail-at-line", f.stray_tail_at,
                 "When line N arrives, first run its command unnumbered (a flushed line's tail)");
  app.add_flag("--m105-separate-ok", o.m105_separate_ok,
               "M105's report on a line of its own, then a plain ok (Repetier's layout)");
  app.add_option("--plain-oks-from-line", f.plain_oks_from,
                 "From line N on, oks lose N, P and B although ADVANCED_OK was offered");
  app.add_option(
         "--line-rules", f.line_rules,
         "An unnumbered line with a checksum: marlin2 runs it unchecked, marlin1 refuses it")
      ->check(CLI::IsMember({"marlin1", "marlin2"}))
      ->capture_default_str();
  app.add_option("--reply-latency-ms", f.latency_ms, "Replies reach the host this much later")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  app.add_option("--serial-poll-ms", f.poll_ms,
                 "The firmware reads its RX ring once per main loop of about this long")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app.add_option("--thermal-runaway-at-s", f.runaway_at,
                 "Thermal runaway T seconds after start (then halted)");
}

void apply(const SimFlags& f, SimOptions& o) {
  o.emergency_parser = !f.no_ep;
  o.refuse_unnumbered_checksum = f.line_rules == "marlin1";
  o.reply_latency_s = f.latency_ms / 1000.0;
  o.serial_poll_s = f.poll_ms / 1000.0;
  o.banner = !f.no_banner;
  o.prompt_support = !f.no_prompts;
  o.autoreport_temp = !f.no_autoreport;
  o.arcs = !f.no_arcs;
  o.host_action_commands = !f.no_actions;
  if (f.reset_at >= 0) o.reset_at_line = f.reset_at;
  if (f.disconnect_at >= 0) o.disconnect_at_line = f.disconnect_at;
  if (f.stall_at >= 0) o.stall_at_line = f.stall_at;
  if (f.runaway_at >= 0) o.thermal_runaway_at_s = f.runaway_at;
  if (f.plain_oks_from >= 0) o.plain_oks_from_line = f.plain_oks_from;
  if (f.stray_tail_at >= 0) o.stray_tail_at_line = f.stray_tail_at;
}

int run(const SimOptions& o) {
  try {
    zipfab::printer::sim::SimPrinter sim(o);
    g_sim = &sim;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::printf("%s\n", sim.slave_path().c_str());  // scripts read the pty path from here
    std::fflush(stdout);
    sim.run();
    g_sim = nullptr;
    const auto s = sim.stats();
    std::fprintf(stderr,
                 "zipfab-sim: %lld lines executed, %lld overflows (%lld bytes), %lld checksum "
                 "errors, %lld resends requested\n",
                 static_cast<long long>(s.lines_executed), static_cast<long long>(s.rx_overflows),
                 static_cast<long long>(s.rx_overflow_bytes),
                 static_cast<long long>(s.checksum_errors),
                 static_cast<long long>(s.resends_requested));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "zipfab-sim: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  SimOptions o;
  o.record_in_memory = false;
  CLI::App app{"zipfab-sim: a Marlin-like printer on a pseudo terminal, with fault injection"};
  SimFlags f;
  app.add_option("--link", o.link_path, "Make a symlink PATH to the pty's slave end");
  app.add_option("--trace", o.trace_path, "Write every executed command as JSON lines to FILE");
  add_firmware_options(app, o, f);
  add_timing_options(app, o);
  add_fault_options(app, o, f);
  CLI11_PARSE(app, argc, argv);
  apply(f, o);
  return run(o);
}
