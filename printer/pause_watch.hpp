// PauseWatch: what the streamer watches while a print sits parked at a pause (the heaters it
// holds, the firmware's own idle timers, the park position), and what the operator must be told.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "printer/printer_reply.hpp"
#include "printer/temperature_tracker.hpp"

namespace zipfab::printer {

// How the operator resumes a pause (zipfab resume, --reheat, --rehome).
enum class ResumeMode {
  normal,  // the pause as it was: reheat the hotend, return, continue
  reheat,  // after the heaters went off: reheat the bed (and the hotend) first
  rehome,  // after the position was lost: pause_rehome_gcode, back to park, checked, then reheat
};

std::string_view to_string(ResumeMode mode);

// Something happened to the parked printer that a plain resume must not paper over.
struct PauseAttention {
  bool heaters_off = false;    // the firmware switched a heater the pause holds off or down
  bool position_lost = false;  // the motors went off, or the head is not where it was parked
  std::string message;         // what happened and what the operator can do, one line

  // Why `mode` may not resume this pause (nullopt: it may).
  std::optional<std::string> refusal(ResumeMode mode) const;
};

class PauseWatch {
 public:
  using Clock = std::chrono::steady_clock;

  // What the pause left the printer holding, and what the profile says of its firmware.
  struct Expectations {
    double bed_target_c = 0;     // the bed keeps the print's target (0: not heated)
    double hotend_target_c = 0;  // the hotend waits at standby
    double park_x = 0, park_y = 0, park_z = 0;
    double idle_timeout_s = 0;               // idle_timeout_s (0: none known)
    bool idle_timeout_stops_motors = false;  // idle_timeout_stops_motors
    double bed_tolerance_c = 10;             // warn once when the bed reads this far below
  };

  // The printer is parked: watching starts afresh.
  void begin(const Expectations& expect, Clock::time_point now = Clock::now());
  void end() { watching_ = false; }
  bool watching() const { return watching_; }

  // A temperature check (every keep-awake interval): true when it raised the attention.
  bool check_temperatures(const TemperatureTracker& temperatures,
                          Clock::time_point now = Clock::now());
  // A line from the firmware while parked: its own idle-timer messages raise the attention.
  bool check_text(const std::string& line, Clock::time_point now = Clock::now());
  // M114 before a resume: not at the park position (0.1 mm) raises the attention.
  bool check_position(const Position& position, Clock::time_point now = Clock::now());
  // A warning that needs no action (the bed cooling while its target holds), once per pause.
  std::optional<std::string> take_warning();

  // --rehome brought the head back to park and M114 confirmed it.
  void position_restored();
  // The heaters are being reheated: a heater-off attention is dealt with.
  void heaters_restored();

  const std::optional<PauseAttention>& attention() const { return attention_; }
  const Expectations& expectations() const { return expect_; }

  // How often to send the keep-awake command: every `poll_s`, or every third of the firmware's
  // idle timeout when that is shorter.
  double keepalive_interval_s(double poll_s) const;

 private:
  void raise(bool heaters_off, bool position_lost, const std::string& what, Clock::time_point now);
  std::string elapsed_text(Clock::time_point now) const;

  Expectations expect_;
  Clock::time_point since_{};
  bool watching_ = false;
  bool bed_warned_ = false;
  std::optional<std::string> warning_;
  std::optional<PauseAttention> attention_;
};

}  // namespace zipfab::printer
