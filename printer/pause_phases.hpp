// PausePhases: a host pause as a state machine without a link: record the position, park,
// paused (watched), the resume check, the resume; a cancel; and, for a pause restored after a
// host restart, the check that the printer is still parked.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "printer/host_pause.hpp"
#include "printer/host_pause_modes.hpp"
#include "printer/pause_watch.hpp"
#include "printer/print_job_state.hpp"
#include "printer/printer_reply.hpp"
#include "printer/temperature_tracker.hpp"

namespace zipfab::profiles {
class Settings;
}

namespace zipfab::printer {

// A pause that waits for the operator (mesh, manual, firmware not responding).
struct PauseEvent {
  PauseReason reason = PauseReason::none;
  std::string message;
  int layer = -1;       // from "@pause mesh layer=<n>"; else the last acknowledged layer
  double marker_z = 0;  // from "z=<z>"
  PauseState recorded;  // position recorded with M114 (mesh and operator pauses)
  std::uint64_t last_acked_file_line = 0;
  // What rebuilds the resume after a host restart (Streamer::restore_pause):
  std::uint64_t marker_file_line = 0;  // the "@pause" line; 0 for a pause() (resume after the
                                       // last acknowledged line: nothing was in flight)
  double reheat_c = 0;                 // the hotend target the resume waits for (0: profile's)
  bool relative_xyz = false;           // the print was in G91
  std::vector<std::string> timers_disarmed;  // pause_disarm_gcode, as the park sent it
  // Set when on_paused comes again for the same pause because the parked printer needs
  // attention (PrintJobState::attention says the same).
  std::optional<PauseAttention> attention;
};

// A resume that got past its checks: the resume sequence ran and the file continues.
struct ResumeEvent {
  ResumeMode mode = ResumeMode::normal;
  std::vector<std::string> timers_restored;  // pause_restore_gcode, as the resume sent it
};

// What one step of the phases asks of the streamer, done in this order.
struct PhaseStep {
  std::vector<std::string> send;           // host commands, queued in order
  std::optional<std::string> attention;    // the job's attention text ("" clears it)
  std::optional<JobState> state;           // the job's new state, with:
  PauseReason reason = PauseReason::none;  //   its pause reason
  std::string state_message;               //   and its message
  std::string message;                     // a line for the operator
  bool watch_started = false;              // parked: the keep-awake timer starts now
  bool report_paused = false;              // on_paused(PausePhases::event())
  std::optional<ResumeEvent> resumed;      // on_resumed
  std::optional<JobState> finish;          // the job ends, with:
  std::string finish_message;              //   this message
};

// What the streamer knows of the printer when the phases advance (the printer is idle).
struct PrinterFacts {
  const MotionModes& modes;                // of every command sent
  const TemperatureTracker& temperatures;  // the last report and the targets sent
  std::uint64_t last_acked_file_line = 0;
  bool file_finished = false;  // every command of the file was sent
};

class PausePhases {
 public:
  enum class Phase {
    connecting,
    verifying,  // restore(): M114 must show the printer still parked
    streaming,
    recording,  // M400 + M114 before a pause
    parking,
    paused,
    resume_check,  // (rehome,) M114: the head must be at the park position
    resuming,
    cancelling,  // waiting for lines in flight
    cancel_sequence,
  };

  // `bed_tolerance_c`: StreamerOptions::bed_tolerance_c (a warning while parked).
  PausePhases(const profiles::Settings& settings, double bed_tolerance_c);

  Phase phase() const { return phase_; }
  bool streaming() const { return phase_ == Phase::streaming; }
  bool paused() const { return phase_ == Phase::paused; }
  bool cancelling() const {
    return phase_ == Phase::cancelling || phase_ == Phase::cancel_sequence;
  }
  // restore() until the park position is verified.
  bool restoring() const { return restoring_; }
  PauseReason reason() const { return reason_; }
  const PauseEvent& event() const { return event_; }
  PauseWatch& watch() { return watch_; }
  const HostPause& host_pause() const { return host_pause_; }

  void begin_connect() { phase_ = Phase::connecting; }
  void begin_streaming() { phase_ = Phase::streaming; }

  // An M114 answer counts only while a phase waits for one.
  bool wants_position() const;
  void note_position(const Position& position) { position_ = position; }

  // Stop streaming and record the position (the streamer stops the planner watch).
  PhaseStep begin_pause(PauseReason reason, int layer, double marker_z,
                        std::uint64_t marker_file_line);
  // A journalled pause continued by a new host: returns the park sequence the printer already
  // ran (its modes and targets are where that left them). The job is paused; begin_verify()
  // checks the printer once the link is up.
  const HostPause::Plan& restore(const PauseEvent& pause, const std::string& mesh_name);
  // `printer_restarted`: the firmware announced "start" while connecting.
  PhaseStep begin_verify(bool printer_restarted);
  // The printer is idle (nothing queued or in flight): the next phase, when its wait is over.
  PhaseStep advance(const PrinterFacts& facts);
  // The operator's resume; refused (a message, still paused) when the attention needs another
  // mode.
  PhaseStep resume(ResumeMode mode);
  // The operator's cancel (the streamer has dropped the file and the queue). Empty when a
  // cancel already runs.
  PhaseStep cancel();
  // The watch raised the attention while parked: on_paused again, with what needs doing.
  PhaseStep attention_step();

 private:
  // True once M114 has answered; else asks again (into `step`), or ends the job after the third
  // request.
  bool position_known(PhaseStep& step);
  void ask_position(PhaseStep& step);
  PhaseStep record(const PrinterFacts& facts);
  PhaseStep verify_parked(const PrinterFacts& facts);
  PhaseStep enter_paused(const PrinterFacts& facts);
  PhaseStep check_resume(const PrinterFacts& facts);

  HostPause host_pause_;
  std::string mesh_name_;
  double idle_timeout_s_ = 0;               // idle_timeout_s
  bool idle_timeout_stops_motors_ = false;  // idle_timeout_stops_motors
  double bed_tolerance_c_ = 10;

  Phase phase_ = Phase::connecting;
  bool restoring_ = false;
  PauseReason reason_ = PauseReason::none;
  PauseEvent event_;
  std::optional<Position> position_;
  int position_requests_ = 0;
  HostPause::Plan plan_;
  PauseWatch watch_;
  ResumeMode resume_mode_ = ResumeMode::normal;
};

}  // namespace zipfab::printer
