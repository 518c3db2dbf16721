// PrintJobState: where a streamed job is (state, pause reason, last acknowledged line and layer).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace zipfab::printer {

enum class JobState {
  idle,         // not started
  connecting,   // handshake with the firmware
  printing,     // lines are being sent
  pausing,      // pause sequence running (drain, record, park)
  paused,       // waiting for the operator (see PauseReason)
  resuming,     // resume sequence running (reheat, return, unretract)
  cancelling,   // cancel sequence running
  done,         // every line acknowledged: ends the job, exit 0
  cancelled,    // stopped by the operator, cancel sequence sent: ends the job
  failed,       // the firmware halted or refused a line too often: ends the job
  interrupted,  // the firmware reset or the link went away: ends the job
};

enum class PauseReason {
  none,
  mesh,              // "@pause mesh" in the file: lay the mesh, then confirm
  operator_request,  // manual pause (CLI, daemon, //action:pause)
  not_responding,  // no reply, not even to M105: nothing lost, resume re-sends from the firmware's
                   // line
  stray_command,   // the firmware ran a line the host did not number (the tail of a flushed
                   // line): look at the part, then resume or cancel
};

std::string_view to_string(JobState state);
std::string_view to_string(PauseReason reason);

// True for the states a job ends in.
bool is_final(JobState state);

struct PrintJobState {
  JobState state = JobState::idle;
  PauseReason pause_reason = PauseReason::none;
  std::string message;  // why it ended, failed or paused (one line for the operator)
  // While paused: what happened to the parked printer that a plain resume must not paper over
  // (the firmware switched the heaters or motors off, the head was moved); "" when nothing did.
  std::string attention;

  // The last line the firmware acknowledged (executed), in file terms.
  std::uint64_t last_acked_file_line = 0;  // 1-based line of the G-code file; 0: none yet
  int last_acked_layer = -1;               // ;LAYER:<n> of that line; -1: before the first layer
  std::string last_acked_command;          // its text, e.g. "G1 X10 Y5 E0.4"

  std::uint64_t commands_total = 0;  // commands in the file (from the scan)
  std::uint64_t commands_acked = 0;  // of those, acknowledged
  int layers_total = 0;
  int current_layer = -1;  // layer of the last line sent
  std::uint64_t bytes_total = 0;
  std::uint64_t bytes_acked = 0;  // file bytes up to the last acknowledged line

  // Link statistics.
  std::uint64_t lines_sent = 0;       // framed lines written, including re-sends and host sequences
  std::uint64_t lines_resent = 0;     // of those, re-sends
  std::uint64_t resend_requests = 0;  // Resend requests acted on (duplicates not counted)
  std::uint64_t timeouts = 0;         // M105 probes after silence
  std::uint64_t lines_sent_credit = 0;  // of lines_sent, written while the credit window was on
  bool credit_window = false;           // the window now: credit (true) or ping-pong
  std::uint64_t window_switches = 0;    // changes of window after the handshake
  // Oks of lines the host never numbered (the tails of flushed lines): all of them, and those
  // whose line ran as a command (not answered "Unknown command").
  std::uint64_t stray_acks = 0;
  std::uint64_t stray_commands = 0;
  // The planner (ADVANCED_OK's P, printer/planner_watch.hpp): seconds it held at most one move
  // while the file streamed, and the moves whose ok reported it.
  double planner_starved_s = 0;
  std::uint64_t arcs_as_lines = 0;  // G2/G3 sent as G1 segments: the firmware has no arcs
  std::uint64_t planner_move_oks = 0;
  std::uint64_t planner_starved_oks = 0;

  double fraction_done() const {
    return bytes_total ? static_cast<double>(bytes_acked) / static_cast<double>(bytes_total) : 0.0;
  }
  // "line 1234 (layer 5): G1 X3 Y4"
  std::string last_acked_text() const;
};

}  // namespace zipfab::printer
