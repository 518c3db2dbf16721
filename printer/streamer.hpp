// Streamer: sends a G-code file to the firmware over a Link, owns the job's state, runs host
// pauses.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "printer/gcode_source.hpp"
#include "printer/host_pause_modes.hpp"
#include "printer/line_protocol.hpp"
#include "printer/link.hpp"
#include "printer/pause_phases.hpp"
#include "printer/planner_watch.hpp"
#include "printer/print_job_state.hpp"
#include "printer/printer_reply.hpp"
#include "printer/send_window.hpp"
#include "printer/temperature_tracker.hpp"
#include "printer/window_policy.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::printer {

struct GcodeCommand;

// The handshake failed: nothing was printed.
class StreamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What the firmware said about itself (M115 and the form of its oks).
struct FirmwareInfo {
  std::map<std::string, std::string> fields;  // FIRMWARE_NAME, PROTOCOL_VERSION, ...
  std::map<std::string, bool> capabilities;   // "AUTOREPORT_TEMP" -> true, ...
  bool advanced_ok = false;                   // oks carry N, P and B (Marlin ADVANCED_OK)
  bool capability(const std::string& name) const;
  std::string name() const;  // FIRMWARE_NAME, or "unknown firmware"
};

struct StreamerOptions {
  WindowMode window = WindowMode::automatic;
  std::uint64_t credit_clean_lines = 1000;         // credit_clean_lines (auto: back to credit)
  StrayPolicy stray_command = StrayPolicy::pause;  // stray_command
  std::size_t rx_buffer_bytes = 128;  // rx_buffer_bytes: never more bytes unacknowledged
  int command_buffer_lines = 4;       // command_buffer_lines: slots before the first B report
  std::size_t max_line_bytes = 96;    // max_line_bytes
  long baud = 115200;                 // serial_baud: for how long bytes take on the wire

  double reply_timeout_s = 6;            // silence (no ok, busy, ...) before an M105 probe
  double long_command_timeout_s = 1800;  // same while G28/G29/M109/M190/M400/M0/G4 run
  double probe_timeout_s = 4;            // after each probe
  int probe_attempts = 2;                // probes before "printer not responding"
  double connect_timeout_s = 20;         // whole handshake
  double boot_quiet_s = 1.5;             // a line this quiet counts as a booted printer
  double resend_quiet_s = 0.05;          // after a Resend: quiet that ends stale replies
  int max_resend_repeats = 12;           // requests for the same line before the job fails
  std::size_t history_lines = 512;       // lines kept for re-sending (> any window)
  int autoreport_interval_s = 2;         // M155 S<n> when the firmware offers it
  double paused_poll_s = 5;              // paused: the keep-awake command (and a heater check)
  double printing_poll_s = 5;  // printing without auto-report: M105 this often (0 = never)
  std::string keepalive_command = "M105";  // pause_keepalive_gcode, whatever the auto-report
  double bed_tolerance_c = 10;             // paused: warn when the bed falls this far below target
  bool resume_when_responding = false;     // leave "not responding" by itself when replies return

  // The printer profile's buffer sizes, line limit and baud rate.
  static StreamerOptions from_settings(const profiles::Settings& settings);
};

// A pause journalled by a host that was killed while the printer sat parked: restore_pause()
// continues it on a new Streamer without resetting the printer.
struct ResumePoint {
  PauseEvent pause;                  // as on_paused reported it (mesh or operator reason)
  std::uint64_t commands_acked = 0;  // file commands acknowledged (0: counted from the file)
};

// The firmware acknowledged a line the host never numbered (see WindowPolicy::classify).
struct StrayCommand {
  std::uint64_t count = 0;    // stray acknowledgements of this job so far, this one included
  bool ran_command = true;    // false: the firmware answered "Unknown command" (it ran nothing)
  std::string firmware_said;  // that answer, or ""
  std::string ok;             // the ok as received
  std::vector<std::int64_t> lines_in_flight;        // line numbers in flight when the ok came
  std::vector<std::uint64_t> file_lines_in_flight;  // their file lines (file commands only)
  bool pausing = false;                             // stray_command: pause, and the print will park
  std::string message;  // one line for the operator that says all of the above
};

// What the streamer tells its user (the CLI, the daemon). Called on the streamer's thread;
// implementations must not block for long (hand the event to another thread).
class StreamerObserver {
 public:
  virtual ~StreamerObserver() = default;
  virtual void on_state(const PrintJobState& /*state*/) {}
  virtual void on_paused(const PauseEvent& /*event*/) {}
  virtual void on_temperatures(const TemperatureTracker& /*temperatures*/) {}
  virtual void on_message(const std::string& /*text*/) {}
  virtual void on_resumed(const ResumeEvent& /*event*/) {}
  virtual void on_window(const WindowChange& /*change*/) {}
  virtual void on_stray(const StrayCommand& /*stray*/) {}
  // Once per acknowledged line of the file, in file order (re-sends and host sequences are not
  // reported), after snapshot() shows it.
  virtual void on_acked(std::uint64_t /*file_line*/, int /*layer*/,
                        std::uint64_t /*commands_acked*/) {}
};

class Streamer {
 public:
  Streamer(Link& link, const profiles::Settings& settings, StreamerOptions options,
           StreamerObserver* observer = nullptr);
  ~Streamer();

  // Reads the whole file once (constant memory): line limits and host lines are checked
  // here, before anything is sent. Throws InputError (LineTooLongError) naming the line.
  // `known`: the result of GcodeSource::scan of the same file with the same line limit, when the
  // caller already ran it (it is not repeated).
  const GcodeScan& prepare(const std::filesystem::path& gcode, const GcodeScan* known = nullptr);

  // Waits for "start" or a quiet line, M110 N0, M115 (capabilities), M155 where offered.
  // Throws StreamError when the firmware does not answer.
  void connect();

  // After prepare(), before connect(): continues `point`'s pause, recorded by an earlier host
  // that was killed while the printer sat parked. The file resumes after the "@pause" line (or,
  // for a pause(), after the last acknowledged line); the modes and heater targets of every
  // command before it are replayed without sending anything, and the job is paused again.
  // run() then checks the printer was not reset (no "start" during connect(), M114 at the
  // park position): else it returns interrupted at once. Otherwise the observer gets on_state
  // and on_paused as for a pause, and resume() runs the resume sequence and the rest of the
  // file. Throws InputError when `point` does not fit the file (naming the file and line).
  void restore_pause(const ResumePoint& point);

  // Streams the prepared file until the job ends (done, cancelled, failed, interrupted), or
  // until detach().
  PrintJobState run();

  // Thread-safe requests; the streamer acts on them between lines.
  // Confirm the mesh / resume a pause / leave "not responding". Every resume of a pause first
  // checks with M114 that the head is still parked. A pause that needs attention refuses a mode
  // that does not deal with it (PauseAttention::refusal): the streamer says why and stays paused.
  void resume(ResumeMode mode = ResumeMode::normal);
  void pause();   // manual pause: park as for the mesh
  void cancel();  // stop streaming, run the profile's cancel_gcode
  // Host shutdown while paused: run() returns the state as it is (not final) and nothing more
  // is sent; the printer stays parked for restore_pause() by the next host. At other times
  // the firmware finishes what it has and the job cannot be continued.
  void detach();

  PrintJobState snapshot() const;
  TemperatureTracker temperatures() const;
  const FirmwareInfo& firmware() const { return firmware_; }
  bool credit_window() const { return window_.credit(); }
  // The firmware said "start" (booted or reset) during connect().
  bool firmware_announced_start() const { return firmware_announced_start_; }

 private:
  bool arcs_as_lines() const;
  using InFlight = SendWindow::Line;
  using HistoryEntry = SendWindow::Sent;
  using Phase = PausePhases::Phase;
  using Clock = std::chrono::steady_clock;

  // connect()'s steps: "start" or a quiet line, M110 N0, M115 (and M155).
  void wait_for_boot(Clock::time_point deadline);
  void reset_numbering(Clock::time_point deadline);
  void ask_capabilities(Clock::time_point deadline);
  void loop_once();
  void pump();
  // The pump's steps; each is false when nothing more can go now.
  bool window_takes(const std::string& command) const;  // a new line of this text fits
  bool resend_next();
  bool send_from_file();  // an arc's next G1 line, a host line (the pause), or the next command
  void take_host_line();
  bool cut_arc(const std::string& text, const SourceRef& ref);  // for a firmware without arcs
  void send_new(const std::string& command, std::optional<SourceRef> source);
  void send_new(const std::string& command, const GcodeCommand& parsed,
                std::optional<SourceRef> source);
  void send_history(const HistoryEntry& entry);
  void write_line(const std::string& framed, InFlight entry);
  void send_probe();
  void handle_line(const std::string& line);
  // A reply after silence: the stall ends (or waits for the operator's resume).
  void answered_again();
  void dispatch_reply(const PrinterReply& reply);  // by kind: ok, resend, error, busy, ...
  void handle_ok(const PrinterReply& reply);
  void poll_temperatures(Clock::time_point now);
  void watch_planner(std::int64_t ok_line, int planner_free);
  void handle_resend(std::int64_t line);
  // An ok WindowPolicy::classify found stray: counted, reported, and (stray_command: pause)
  // the print parks once the lines in flight are settled.
  void stray_ack(const PrinterReply& reply);
  void window_changed(const std::optional<WindowChange>& change);
  // Under ADVANCED_OK, a bare ok for a numbered line: true once the firmware has evidently
  // stopped naming its lines (the window falls back to plain oks and ping-pong).
  bool bare_ok_means_plain_oks();
  // Answered probes that acknowledge only each other: the oks of the lines before them were
  // lost; every line in flight is taken as acknowledged.
  void resync_lost_oks();
  void handle_error(const PrinterReply& reply);
  void handle_action(const PrinterReply& reply);
  void check_timers(Clock::time_point now);
  void handle_requests();
  void end_stall();
  void advance_phase();
  void finish_settle();
  void ack_front();
  void ack_through_number(std::int64_t n);
  void begin_pause(PauseReason reason, int layer, double marker_z, std::uint64_t marker_file_line);
  void watch_pause(std::chrono::steady_clock::time_point now);
  void begin_cancel();
  // Does what a step of the pause phases asks: sends, sets the state, reports, ends the job.
  void apply(PhaseStep step);
  PrinterFacts printer_facts() const;
  void stall(const std::string& why);
  bool idle() const;
  void finish(JobState state, const std::string& message);
  void set_state(JobState state, PauseReason reason = PauseReason::none,
                 const std::string& message = {});
  void message(const std::string& text);
  std::string where() const;  // "last acknowledged line ..."

  Link& link_;
  const profiles::Settings& settings_;
  StreamerOptions options_;
  StreamerObserver* observer_;
  LineProtocol protocol_;
  MotionModes modes_;

  mutable std::mutex mutex_;  // guards job_ and temps_ for snapshot()
  PrintJobState job_;
  TemperatureTracker temps_;

  FirmwareInfo firmware_;
  bool connected_ = false;
  bool firmware_announced_start_ = false;
  WindowPolicy window_;
  PlannerWatch planner_watch_;
  std::string unknown_command_;  // the line before this one was "echo:Unknown command ..."
  PausePhases phases_;           // the pause: record, park, paused, resume check, resume; cancel

  std::optional<std::filesystem::path> path_;
  GcodeScan scan_;
  std::unique_ptr<GcodeSource> source_;
  std::optional<SourceCommand> lookahead_;
  // An arc from the file as G1 lines, for a firmware that reports no arcs (Cap:ARCS:0); the
  // last carries the file line, so the arc counts as acknowledged when all of it is.
  std::deque<std::string> arc_lines_;
  std::optional<SourceRef> arc_ref_;
  bool source_done_ = false;

  SendWindow lines_;  // in flight, history, the firmware's queue, the resend cursor
  int bare_oks_ = 0;  // oks without N in a row under ADVANCED_OK, no unnumbered line in flight
  std::deque<std::string> queue_;  // host commands waiting to be sent

  bool settling_ = false;  // after a Resend: waiting for stale replies to end
  std::int64_t settle_line_ = 0;
  std::size_t stale_expected_ = 0;
  Clock::duration settle_quiet_{};
  Clock::time_point settle_deadline_{};
  std::int64_t repeat_line_ = -1;
  int repeats_ = 0;

  Clock::time_point last_heard_{};
  int probes_sent_ = 0;
  int probe_rounds_ = 0;  // probes sent since a line other than an M105 was acknowledged
  bool stalled_ = false;
  bool firmware_waits_user_ = false;
  bool prompt_open_ = false;  // //action:prompt_begin ... prompt_end: answered with M876

  Clock::time_point next_watch_{};
  Clock::time_point next_temperature_poll_{};

  std::atomic<bool> want_resume_{false};
  std::atomic<ResumeMode> want_resume_mode_{ResumeMode::normal};
  std::atomic<bool> want_pause_{false};
  std::atomic<bool> want_cancel_{false};
  std::atomic<bool> want_detach_{false};
};

}  // namespace zipfab::printer
